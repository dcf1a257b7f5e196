"""What a case runs with: parameter sets, initial state, bound, settings and the slice."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from config_edits import edited
from dualspin import case_inputs
from dualspin.model import FIELD_SPECS, ParameterError


# -- parameter sets ---------------------------------------------------------------------

def test_a_feature_point_overrides_the_rocket_block_and_overrides_come_last(config):
    c = edited(config, (("rocket", "cm_magnus"), {"value": 123.0, "unit": "1"}))
    p = case_inputs.parameters_for(c, "FP2")
    fp2, rocket = c["feature_points"]["FP2"], c["rocket"]
    assert p.cm_magnus == fp2["cm_magnus"]["value"] != 123.0
    assert p.mass == rocket["mass"]["value"] and p.density == fp2["density"]["value"]
    q = case_inputs.parameters_for(c, "FP2", density=0.5, wy2=12.5)
    assert (q.density, q.wy2, q.wz2) == (0.5, 12.5, 0.0)
    assert q.replace(density=p.density, wy2=0.0) == p


def test_a_fixed_block_gives_overrides_in_the_units_it_was_checked_in(config):
    fixed = {"wy2": {"value": 20, "unit": FIELD_SPECS["wy2"].unit},
             "cm_q3": {"value": -2.5, "unit": FIELD_SPECS["cm_q3"].unit}}
    over = case_inputs.overrides(fixed)
    assert over == {"wy2": 20.0, "cm_q3": -2.5}
    assert all(type(v) is float for v in over.values())
    assert case_inputs.overrides(None) == {} == case_inputs.overrides({})
    p = case_inputs.parameters_for(config, "FP1", **over)
    assert (p.wy2, p.cm_q3) == (20.0, -2.5)


@pytest.mark.parametrize("option", ["length", "length_times_diameter"])
def test_the_damping_arm_follows_the_option_unless_given(config, option):
    c = edited(config, (("options", "damping_length"), option))
    p = case_inputs.parameters_for(c, "FP1")
    want = p.length if option == "length" else p.length * p.diameter
    assert p.damping_length == want
    assert case_inputs.parameters_for(c, "FP1", damping_length=1.5).damping_length == 1.5


def test_the_lift_wind_option_reaches_the_parameters(config):
    c = edited(config, (("options", "lift_wind"), "as_printed"))
    assert case_inputs.parameters_for(c, "FP1").lift_wind == "as_printed"
    assert case_inputs.parameters_for(config, "FP1").lift_wind == config["options"]["lift_wind"]


def test_an_unknown_feature_point_is_named_with_those_defined(config):
    with pytest.raises(case_inputs.ConfigError,
                       match=r"^feature point 'FP9': must be one of \['FP1', 'FP2'\]$"):
        case_inputs.parameters_for(config, "FP9")


def test_a_parameter_set_outside_the_model_raises_the_models_error(config):
    with pytest.raises(ParameterError, match=r"parameter 'density' = -1.0: must be"):
        case_inputs.parameters_for(config, "FP1", density=-1.0)


# -- initial state, bound, settings -------------------------------------------------------

def test_the_initial_state_is_in_radians_whatever_unit_the_angles_are_given_in(config):
    c = edited(config, (("initial_state", "delta1"), {"value": 0.02, "unit": "rad"}),
               (("initial_state", "delta2"), {"value": -3.0, "unit": "deg"}),
               (("initial_state", "omega_zeta"), {"value": 0.25, "unit": "rad s-1"}))
    x0 = case_inputs.initial_state(c)
    assert x0.dtype == np.float64 and x0.shape == (4,)
    np.testing.assert_allclose(
        x0, [0.02, math.radians(-3.0), c["initial_state"]["omega_eta"]["value"], 0.25],
        rtol=1e-15, atol=0.0)


def test_the_divergence_bound_is_converted_to_radians(config):
    c = edited(config, (("divergence_bound", "value"), 45.0))
    assert case_inputs.divergence_bound(c) == pytest.approx(math.pi / 4, rel=1e-15)


def test_a_case_setting_overrides_the_studys(config):
    block = config["studies"]["projection_sequence"]
    plain = next(s for s in block["cases"].values() if "duration" not in s)
    own = next(s for s in block["cases"].values() if "duration" in s)
    assert case_inputs.setting(block, plain, "duration") == block["duration"]["value"]
    assert case_inputs.setting(block, own, "duration") == own["duration"]["value"]
    assert own["duration"]["value"] != block["duration"]["value"]
    assert type(case_inputs.setting(block, plain, "duration")) is float


@pytest.mark.parametrize("variant, lateral", [
    ({"sweep": {"parameter": "wz2"}}, True),
    ({"sweep": {"parameter": "cm_alpha3"}, "fixed": {"wz2": {"value": 60.0}}}, True),
    ({"sweep": {"parameter": "cm_alpha3"}, "fixed": {"wz2": {"value": 0.0}}}, False),
    ({"sweep": {"parameter": "cm_alpha3"}, "fixed": {"wy2": {"value": 60.0}}}, False),
    ({"sweep": {"parameter": "wy2"}}, False),
])
def test_a_variants_wind_is_lateral_when_w_z2_is_swept_or_fixed_non_zero(variant, lateral):
    assert case_inputs.lateral_wind(variant) is lateral


# -- slices --------------------------------------------------------------------------------

def test_a_slice_keeps_the_shared_blocks_and_only_the_feature_points_its_case_reads(config):
    s = case_inputs.case_slice(config, "eigenvalues", "fp2_wy40")
    assert sorted(s) == ["divergence_bound", "feature_points", "initial_state", "options",
                         "rocket", "study"]
    assert list(s["feature_points"]) == ["FP2"]
    assert s["study"] == {"name": "eigenvalues", "case": "fp2_wy40", "settings": {},
                          "spec": config["studies"]["eigenvalues"]["cases"]["fp2_wy40"]}
    compared = case_inputs.case_slice(config, "equilibrium_branch", "fp2_wy")
    assert list(compared["feature_points"]) == ["FP1", "FP2"]
    calibration = case_inputs.case_slice(config, "calibration", "table3")
    assert sorted(calibration["feature_points"]) == sorted(config["feature_points"])


def test_a_slice_builds_the_same_inputs_as_the_configuration_and_is_a_copy(config):
    s = case_inputs.case_slice(config, "projection_sequence", "fp1_rho")
    assert s["study"]["settings"]["duration"] == config["studies"]["projection_sequence"]["duration"]
    assert "cases" not in s["study"]["settings"]
    assert case_inputs.parameters_for(s, "FP1") == case_inputs.parameters_for(config, "FP1")
    np.testing.assert_array_equal(case_inputs.initial_state(s), case_inputs.initial_state(config))
    assert case_inputs.divergence_bound(s) == case_inputs.divergence_bound(config)
    before = copy.deepcopy(config)
    s["rocket"]["mass"]["value"] = -1.0
    s["study"]["spec"]["sweep"]["start"] = -1.0
    assert config == before


@pytest.mark.parametrize("study, case, message", [
    ("nope", "x", r"^study 'nope': not in the configuration \(have \['boundary', 'calibration', "),
    ("eigenvalues", "nope", r"^case 'nope' of study 'eigenvalues': not in the configuration "
                            r"\(have \['fp1_calm', "),
])
def test_a_slice_of_an_unknown_study_or_case_is_refused_with_those_defined(config, study, case,
                                                                         message):
    with pytest.raises(case_inputs.ConfigError, match=message):
        case_inputs.case_slice(config, study, case)


def test_the_numeric_slice_drops_only_the_documenting_texts_at_any_depth():
    slice_ = {"rocket": {"mass": {"value": 1.0, "unit": "kg", "provenance": "p", "source": "s"}},
              "feature_points": {"A": {"description": "d", "speed": {"value": 2.0}}},
              "study": {"spec": {"checks": [{"free": "x", "source": "s"}], "figure": "f"}}}
    kept = copy.deepcopy(slice_)
    assert case_inputs.numeric_slice(slice_) == {
        "rocket": {"mass": {"value": 1.0, "unit": "kg"}},
        "feature_points": {"A": {"speed": {"value": 2.0}}},
        "study": {"spec": {"checks": [{"free": "x"}], "figure": "f"}}}
    assert slice_ == kept


def test_the_slice_digest_is_of_its_content_not_its_key_order(config):
    s = case_inputs.case_slice(config, "eigenvalues", "fp2_wy40")
    digest = case_inputs.slice_sha256(s)
    assert len(digest) == 64 and int(digest, 16) >= 0
    reordered = {key: s[key] for key in reversed(list(s))}
    assert case_inputs.slice_sha256(reordered) == digest
    changed = edited(s, (("study", "spec", "wy2"), s["study"]["spec"]["wy2"] + 1))
    assert case_inputs.slice_sha256(changed) != digest
    with pytest.raises(ValueError):
        case_inputs.slice_sha256(edited(s, (("study", "spec", "wy2"), float("nan"))))
