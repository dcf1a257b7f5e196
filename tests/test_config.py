"""Configuration validation: every bad input is named with its value and allowed range."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from dualspin import case_inputs
from config_edits import edited
from dualspin import config as cfg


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
        cfg.validate(edited(config, (path, value)), schema_path)
    assert expected in str(info.value)


def test_calibration_check_of_a_flight_coefficient_needs_its_feature_point(config, schema_path):
    c = copy.deepcopy(config)
    c["studies"]["calibration"]["cases"]["table3"]["checks"] = [{"free": "cm_magnus"}]
    with pytest.raises(cfg.ConfigError, match="freeing 'cm_magnus' needs a feature_point"):
        cfg.validate(c, schema_path)


def test_unknown_keys_are_named_with_the_allowed_ones(config, schema_path):
    c = edited(config, (("feature_points", "FP1", "densty"), {"value": 1.0}))
    with pytest.raises(cfg.ConfigError, match=r"'feature_points.FP1': unknown key\(s\) \['densty'\]"):
        cfg.validate(c, schema_path)
    c = edited(config, (("colour",), "blue"))
    with pytest.raises(cfg.ConfigError, match=r"unknown key\(s\) \['colour'\]"):
        cfg.validate(c, schema_path)


def test_missing_keys_are_named(config, schema_path):
    c = copy.deepcopy(config)
    del c["feature_points"]["FP2"]["cm_q"]
    with pytest.raises(cfg.ConfigError, match="'feature_points.FP2': 'cm_q' is a required property"):
        cfg.validate(c, schema_path)


def test_initial_state_units(config, schema_path):
    x0 = case_inputs.initial_state(config)
    np.testing.assert_allclose(x0, [-np.pi / 180, np.pi / 180, 0.5, -0.5])
    c = edited(config, (("initial_state", "delta1", "unit"), "grad"))
    with pytest.raises(cfg.ConfigError, match="'initial_state.delta1.unit' = 'grad'"):
        cfg.validate(c, schema_path)


def test_swept_length_is_refused(config, schema_path):
    sweep = {"parameter": "length", "start": 2.0, "stop": 3.0, "step": 0.1, "refine": 0.01,
             "unit": "m"}
    bad = edited(config, (("studies", "projection_sequence", "cases", "fp1_rho", "sweep"), sweep))
    with pytest.raises(cfg.ConfigError, match="sweep.parameter' = 'length': must be a field other"):
        cfg.validate(bad, schema_path)


# -- inputs that must stop before any job -------------------------------------------------

def _write_config_with(tmp_path, old: str, new: str):
    """The repository configuration as a file with one line replaced."""
    from conftest import CONFIG

    text = CONFIG.read_text()
    assert text.count(old) == 1
    path = tmp_path / "config.yaml"
    path.write_text(text.replace(old, new))
    return path, text[:text.index(old)].count("\n") + 1


def test_duplicate_top_level_key_is_refused_with_both_lines(tmp_path, schema_path):
    old = "divergence_bound: {value: 90.0"
    path, line = _write_config_with(tmp_path, old, old.replace("90.0", "45.0") + ", unit: deg}\n"
                                    + old)
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load_config(path, schema_path)
    msg = str(info.value)
    assert f"{path}: key 'divergence_bound' appears twice (lines {line} and {line + 1})" in msg


def test_duplicate_nested_key_is_refused_with_its_path(tmp_path, schema_path):
    old = "  threshold:\n    end_time: {value: 7.0, unit: s}\n    max_end_time: {value: 896.0, unit: s}"
    path, line = _write_config_with(tmp_path, old, old + "\n    max_end_time: {value: 14.0, unit: s}")
    line += 2                         # the first line of `old` is two above max_end_time
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load_config(path, schema_path)
    assert (f"key 'studies.threshold.max_end_time' appears twice (lines {line} and {line + 1})"
            in str(info.value))
    # Inside a flow mapping, on one line: the columns tell the two apart.
    old = "fp1_calm:     {feature_point: FP1, wy2: 0, wz2: 0}"
    path, line = _write_config_with(tmp_path, old, old.replace("wz2: 0", "wz2: 0, wy2: 3"))
    with pytest.raises(cfg.ConfigError,
                       match=rf"key 'studies.eigenvalues.cases.fp1_calm.wy2' appears twice "
                             rf"\(line {line}, columns \d+ and \d+\)"):
        cfg.load_config(path, schema_path)


def test_billion_point_sweep_is_refused_with_its_estimate_and_nothing_written(
        config, schema_path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    c = copy.deepcopy(config)
    c["studies"]["projection_sequence"]["cases"]["fp1_rho"]["sweep"].update(step=1.1e-9,
                                                                             refine=1e-10)
    with pytest.raises(cfg.ConfigError) as info:
        cfg.validate(c, schema_path)
    msg = str(info.value)
    assert "config key 'studies.projection_sequence.cases.fp1_rho': estimated wall time" in msg
    assert "exceeds budget.max_job_time = 2 h" in msg
    assert "estimated peak memory" in msg and "exceeds budget.max_job_memory = 4 GiB" in msg
    assert "1e+09 trajectories, 7e+09 trajectory-seconds" in msg
    assert list(tmp_path.iterdir()) == []


def test_budget_comes_from_the_config_with_its_unit(config, schema_path):
    from dualspin import cost

    c = copy.deepcopy(config)
    worst = max(cost.estimate(c).cases, key=lambda k: k.wall_time)
    c["budget"] = {"max_job_time": {"value": worst.wall_time / 2, "unit": "s"}}
    with pytest.raises(cfg.ConfigError, match=rf"config key '{worst.key}': estimated wall time"):
        cfg.validate(c, schema_path)
    c["budget"] = {"max_job_memory": {"value": 4.0, "unit": "GB"}}
    with pytest.raises(cfg.ConfigError, match="'budget.max_job_memory.unit' = 'GB': must be 'GiB'"):
        cfg.validate(c, schema_path)


@pytest.mark.parametrize("path", ["config/config.yaml", "tests/data/tiny_config.yaml"])
def test_repository_configs_pass_the_budget_with_margin(path, schema_path):
    from conftest import ROOT

    from dualspin import cost

    c = cfg.load_config(ROOT / path, schema_path)
    limit, estimate = cost.budget(c, schema_path), cost.estimate(c)
    assert {k.study for k in estimate.cases} >= {"projection_sequence", "threshold", "hopf"}
    assert max(k.wall_time for k in estimate.cases) < limit.max_job_time / 10
    assert estimate.wall_time < limit.max_total_time / 10
    assert estimate.memory < limit.max_job_memory / 100
    assert "whole configuration" in str(estimate)


def test_estimate_bounds_what_the_studies_integrate(schema_path, monkeypatch):
    """The trajectories and simulated time counted are at least what the studies run,
    as a study job runs them by default: on one thread."""
    from conftest import ROOT

    from dualspin import cost
    from dualspin.engine import batch, sequences, thresholds
    from dualspin.studies import STUDY_FUNCTIONS

    c = cfg.load_config(ROOT / "tests/data/tiny_config.yaml", schema_path)
    estimates = {(k.study, k.case): k for k in cost.estimate(c).cases}
    runs = []

    def counting(system, params, x0, t_end, **kw):
        sol = batch.integrate_batch(system, params, x0, t_end, **kw)
        runs.append((sol.final_time.size, sol.final_time.size * t_end, sol.samples.shape[1]))
        return sol

    for module in (sequences, thresholds):
        monkeypatch.setattr(module, "integrate_batch", counting)
    monkeypatch.setattr(thresholds.numba, "get_num_threads", lambda: 1)
    for study in ("projection_sequence", "threshold"):
        for case in c["studies"][study]["cases"]:
            runs.clear()
            STUDY_FUNCTIONS[study](case_inputs.case_slice(c, study, case))
            est = estimates[(study, case)]
            assert runs
            assert sum(r[0] for r in runs) <= est.trajectories
            assert sum(r[1] for r in runs) <= est.trajectory_seconds * (1 + 1e-12)
            assert sum(r[0] * r[2] for r in runs) <= est.samples


@pytest.mark.parametrize("value, unit, allowed", [(200.0, "deg", "(-90, 90) deg"),
                                                  (-90.0, "deg", "(-90, 90) deg"),
                                                  (1.6, "rad", "(-1.5708, 1.5708) rad")])
def test_initial_angle_outside_the_model_is_refused(config, schema_path, value, unit, allowed):
    c = edited(config, (("initial_state", "delta1"), {"value": value, "unit": unit,
                                                        "provenance": "assumed", "source": "test"}))
    with pytest.raises(cfg.ConfigError) as info:
        cfg.validate(c, schema_path)
    assert (f"config key 'initial_state.delta1.value' = {value!r} {unit}: must be in {allowed}"
            in str(info.value))
    assert "divides by cos delta1" in str(info.value)


def test_initial_state_beyond_the_divergence_bound_is_refused(config, schema_path):
    c = edited(config, (("divergence_bound", "value"), 1.0))
    with pytest.raises(cfg.ConfigError, match=r"'initial_state' = \(delta1 -1.0 deg, delta2 1.0 deg\)"
                                              r": the total angle of attack .* = 1.41\d* deg must "
                                              r"be < divergence_bound \(1 deg\)"):
        cfg.validate(c, schema_path)


def test_case_parameters_outside_the_model_are_refused(config, schema_path):
    c = copy.deepcopy(config)
    c["studies"]["projection_sequence"]["cases"]["fp2_mz2_wy60"]["sweep"].update(
        parameter="wx2", start=0.0, stop=400.0, step=10.0, refine=1.0, unit="m s-1")
    c["studies"]["critical_trajectory"]["cases"]["fp2_mz2_22p7"]["fixed"]["cm_alpha3"]["value"] = -1.0
    c["studies"]["hopf"]["cases"]["fp1_rho"]["fixed"] = {"mass": {"value": -4.0, "unit": "kg"}}
    with pytest.raises(cfg.ConfigError) as info:
        cfg.validate(c, schema_path)
    msg = str(info.value)
    assert ("'studies.projection_sequence.cases.fp2_mz2_wy60.sweep.stop' = 400.0 (case "
            "'fp2_mz2_wy60'): parameter 'wx2' = 400.0: must be < speed (328.8 m/s)") in msg
    assert "'studies.projection_sequence.cases.fp2_mz2_wy60.sweep.start'" not in msg
    assert ("'studies.critical_trajectory.cases.fp2_mz2_22p7.fixed.cm_alpha3' = -1.0: must be > 0"
            in msg)
    assert "parameter 'mass' = -4.0: must be a finite number > 0 [kg]" in msg


def test_the_full_resolution_preset_is_an_overlay_that_validates_merged(schema_path):
    """config/full.yaml holds only the keys it changes: read strictly as an overlay, and
    valid once merged into config/config.yaml (as the workflow merges --configfile)."""
    from conftest import ROOT
    from snakemake.utils import update_config

    base = cfg.load_config_or_overlay(ROOT / "config" / "config.yaml", schema_path)
    overlay = cfg.load_config_or_overlay(ROOT / "config" / "full.yaml", schema_path)
    assert set(overlay) == {"studies"}
    update_config(base, overlay)
    merged = cfg.validate(base, schema_path)
    case = merged["studies"]["wind_direction"]["cases"]["fp2_mz2_30"]
    assert case["directions"]["step"] == 5.0 and case["speed"]["upper"] == 120.0
