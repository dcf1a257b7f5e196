"""The critical wind speed against the direction of the wind: the search along a ray of
parameter space, the polar study, its 90° symmetry and its agreement with §4.4."""

from __future__ import annotations

import numpy as np
import pytest

from config_edits import edited
from dualspin import case_inputs
from dualspin.config import validate
from dualspin.engine.thresholds import critical_values
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies.common import rocket_compiled_system
from dualspin.studies.threshold import threshold_study
from dualspin.studies.wind_direction import _directions, wind_direction_study


def test_a_search_along_one_parameter_s_axis_is_the_plain_search(config):
    p = case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0)
    pv = parameter_vector(p, np.pi / 2 - 1e-6)
    x0 = case_inputs.initial_state(config)
    system = rocket_compiled_system()
    axis = np.zeros(pv.size)
    axis[PARAMETER_NAMES.index("wz2")] = 1.0
    plain = critical_values(system, pv, "wz2", 0.0, 120.0, x0, 7.0, tolerance=0.05)
    ray = critical_values(system, pv, "wind speed", 0.0, 120.0, x0, 7.0, tolerance=0.05,
                          direction=axis)
    np.testing.assert_array_equal(ray.lower, plain.lower)
    np.testing.assert_array_equal(ray.upper, plain.upper)
    with pytest.raises(ValueError, match="direction must be finite and non-zero"):
        critical_values(system, pv, "w", 0.0, 120.0, x0, 7.0, tolerance=0.05,
                        direction=np.zeros(pv.size))


def test_the_direction_grid_omits_the_end_of_a_full_turn():
    assert _directions({"directions": {"start": 0.0, "stop": 360.0, "step": 90.0}}).tolist() \
        == [0.0, 90.0, 180.0, 270.0]
    assert _directions({"directions": {"start": 0.0, "stop": 90.0, "step": 45.0}}).tolist() \
        == [0.0, 45.0, 90.0]


@pytest.fixture(scope="module")
def polar(config):
    c = edited(config, (("studies", "wind_direction", "cases", "fp2_mz2_30", "directions"),
                        {"start": 0.0, "stop": 360.0, "step": 90.0, "unit": "deg"}))
    return wind_direction_study(case_inputs.case_slice(validate(c), "wind_direction",
                                                       "fp2_mz2_30"))


def test_the_axes_of_the_polar_curve_are_the_section_4_4_thresholds(config, polar):
    """Consistency rows of the reproduction table: the polar curve at 0° and 90° against
    thr.wy.mz2_30 and thr.wz.mz2_30, within the bisection tolerance."""
    thresholds = threshold_study(case_inputs.case_slice(config, "threshold", "wind_mz2_30"))
    table = reproduction_table(collect_claims([polar, thresholds])).set_index("claim")
    for axis in ("wy", "wz"):
        row = table.loc[f"consistency.polar.{axis}.mz2_30"]
        assert row["verdict"] == "consistent", row["note"]
        ref = table.loc[f"thr.{axis}.mz2_30", "reproduced"]
        assert abs(row["reproduced"] - ref) <= 0.01
    assert np.all(polar["critical_lower"].values <= polar["critical_speed"].values)


def test_the_band_repeats_every_quarter_turn(polar):
    """A quarter turn of the wind is a quarter turn of the initial state, and the 16 sign
    patterns of equal angles and equal rates are closed under it: the band over them
    repeats every 90° (to the bisection tolerance)."""
    low, high = polar["band_lower"].values, polar["band_upper"].values
    for shift in (1, 2, 3):
        assert np.max(np.abs(np.roll(low, shift) - low)) <= 0.02
        assert np.max(np.abs(np.roll(high, shift) - high)) <= 0.02
    crit = polar["critical_speed"].values
    assert np.all((low - 0.01 <= crit) & (crit <= high + 0.01))


def test_a_missing_threshold_leaves_the_consistency_row_pending(polar):
    table = reproduction_table(collect_claims([polar])).set_index("claim")
    assert table.loc["consistency.polar.wy.mz2_30", "verdict"] == "pending"
    assert "thr.wy.mz2_30 not computed" in table.loc["consistency.polar.wy.mz2_30", "note"]


def test_the_polar_figure_draws_the_study_s_output(polar, tmp_path):
    from dualspin.figures import FIGURES

    FIGURES["wind_polar"]([polar], tmp_path / "wp")
    assert (tmp_path / "wp.png").stat().st_size > 10_000
