"""Configuration validation: every bad input is named with its value and allowed range."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from dualspin import config as cfg


def _broken(config, path, value):
    c = copy.deepcopy(config)
    node = c
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return c


def test_repository_config_is_valid(config):
    assert set(config["feature_points"]) == {"FP1", "FP2"}


@pytest.mark.parametrize("path, value, expected", [
    (("feature_points", "FP1", "density", "value"), -0.5,
     "'feature_points.FP1.density.value' = -0.5: must be > 0"),
    (("feature_points", "FP2", "density", "value"), 0.0,
     "'feature_points.FP2.density.value' = 0.0: must be > 0"),
    (("rocket", "mass", "value"), 0, "'rocket.mass.value' = 0: must be > 0"),
    (("rocket", "mass", "value"), -45.9, "'rocket.mass.value' = -45.9: must be > 0"),
    (("studies", "eigenvalues", "cases", "fp1_wy10", "wy2"), math.nan,
     "'studies.eigenvalues.cases.fp1_wy10.wy2' = nan: must be a finite number"),
    (("studies", "phase_trajectories", "cases", "fp1_wy", "winds", 0, "wz2"), math.inf,
     "'studies.phase_trajectories.cases.fp1_wy.winds.0.wz2' = inf: must be a finite number"),
    (("rocket", "length", "value"), "long", "'rocket.length.value' = 'long': must be of type number"),
    (("options", "lift_wind"), "sideways", "'options.lift_wind' = 'sideways': must be one of"),
    (("feature_points", "FP1", "speed", "unit"), "km/h",
     "'feature_points.FP1.speed.unit' = 'km/h': must be 'm s-1'"),
    (("studies", "eigenvalues", "cases", "fp1_wy10", "feature_point"), "FP9",
     "'studies.eigenvalues.cases.fp1_wy10.feature_point' = 'FP9': must be one of"),
    (("divergence_bound", "value"), 270.0, "'divergence_bound.value' = 270.0: must be <= 180"),
    # Sweeps, brackets and windows of the section 4.3-4.4 studies.
    (("studies", "projection_sequence", "cases", "fp1_rho", "sweep", "start"), -0.1,
     "'studies.projection_sequence.cases.fp1_rho.sweep.start' = -0.1: must be > 0"),
    (("studies", "projection_sequence", "cases", "fp1_rho", "sweep", "refine"), 0.5,
     "'studies.projection_sequence.cases.fp1_rho.sweep.refine' = 0.5: must be <= sweep.step"),
    (("studies", "projection_sequence", "cases", "fp1_rho", "fixed"),
     {"density": {"value": 0.3, "unit": "kg m-3"}},
     "'studies.projection_sequence.cases.fp1_rho.fixed.density'"),
    (("studies", "projection_sequence", "transient", "value"), 9.0,
     "'studies.projection_sequence.cases.fp1_rho.transient' = 9.0: must be < duration"),
    (("studies", "threshold", "cases", "mz2_wind60", "variants", 0, "sweep", "upper"), -1.0,
     "'studies.threshold.cases.mz2_wind60.variants.0.sweep.upper' = -1.0: must be > lower"),
    (("studies", "threshold", "cases", "mz2_wind60", "variants", 0, "sweep", "unit"), "1",
     "'studies.threshold.cases.mz2_wind60.variants.0.sweep.unit' = '1': must be 'rad-3'"),
    (("studies", "hopf", "protocol_sample_interval", "value"), 10.0,
     "'studies.hopf.protocol_sample_interval.value' = 10.0: must be <= protocol_duration"),
    (("studies", "critical_trajectory", "cases", "fp2_mz2_22p7", "sample_interval", "value"), 8.0,
     "sample_interval.value' = 8.0: must be <= duration"),
    (("studies", "calibration", "cases", "table3", "exclude", 0), "eig.fp1.wy10wz1.mode1.re",
     "exclude.0' = 'eig.fp1.wy10wz1.mode1.re': must be a Table 3 claim id"),
    (("studies", "hopf", "cases", "fp1_rho_wy20", "claims", "hopf_point"), "hopf.rho",
     "claim 'hopf.rho': already computed by 'studies.hopf.cases.fp1_rho'"),
])
def test_bad_values_are_named(config, schema_path, path, value, expected):
    with pytest.raises(cfg.ConfigError) as info:
        cfg.validate(_broken(config, path, value), schema_path)
    assert expected in str(info.value)


def test_calibration_check_of_a_flight_coefficient_needs_its_feature_point(config, schema_path):
    c = copy.deepcopy(config)
    c["studies"]["calibration"]["cases"]["table3"]["checks"] = [{"free": "cm_magnus"}]
    with pytest.raises(cfg.ConfigError, match="freeing 'cm_magnus' needs a feature_point"):
        cfg.validate(c, schema_path)


def test_unknown_keys_are_named_with_the_allowed_ones(config, schema_path):
    c = _broken(config, ("feature_points", "FP1", "densty"), {"value": 1.0})
    with pytest.raises(cfg.ConfigError, match=r"'feature_points.FP1': unknown key\(s\) \['densty'\]"):
        cfg.validate(c, schema_path)
    c = _broken(config, ("colour",), "blue")
    with pytest.raises(cfg.ConfigError, match=r"unknown key\(s\) \['colour'\]"):
        cfg.validate(c, schema_path)


def test_missing_keys_are_named(config, schema_path):
    c = copy.deepcopy(config)
    del c["feature_points"]["FP2"]["cm_q"]
    with pytest.raises(cfg.ConfigError, match="'feature_points.FP2': 'cm_q' is a required property"):
        cfg.validate(c, schema_path)


def test_initial_state_units(config, schema_path):
    x0 = cfg.initial_state(config)
    np.testing.assert_allclose(x0, [-np.pi / 180, np.pi / 180, 0.5, -0.5])
    c = _broken(config, ("initial_state", "delta1", "unit"), "grad")
    with pytest.raises(cfg.ConfigError, match="'initial_state.delta1.unit' = 'grad'"):
        cfg.validate(c, schema_path)


def test_slice_is_self_contained_and_hash_is_stable(config):
    s = cfg.case_slice(config, "eigenvalues", "fp2_wy40")
    assert list(s["feature_points"]) == ["FP2"]
    assert s["study"]["spec"]["wy2"] == 40
    assert cfg.slice_sha256(s) == cfg.slice_sha256(copy.deepcopy(s))
    other = cfg.case_slice(config, "eigenvalues", "fp2_wz40")
    assert cfg.slice_sha256(s) != cfg.slice_sha256(other)
    with pytest.raises(cfg.ConfigError, match="case 'nope'"):
        cfg.case_slice(config, "eigenvalues", "nope")


def test_damping_length_option(config):
    c = _broken(config, ("options", "damping_length"), "length_times_diameter")
    p = cfg.parameters_for(c, "FP1")
    assert p.damping_length == pytest.approx(p.length * p.diameter)
    assert cfg.parameters_for(config, "FP1").damping_length == p.length


def test_swept_length_is_refused(config, schema_path):
    sweep = {"parameter": "length", "start": 2.0, "stop": 3.0, "step": 0.1, "refine": 0.01,
             "unit": "m"}
    bad = _broken(config, ("studies", "projection_sequence", "cases", "fp1_rho", "sweep"), sweep)
    with pytest.raises(cfg.ConfigError, match="sweep.parameter' = 'length': must be a field other"):
        cfg.validate(bad, schema_path)
