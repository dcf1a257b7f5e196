"""Stability boundaries in two parameters: the paper's paired thresholds on one boundary,
grid values the boundary does not cross kept with their reason, and the figure."""

from __future__ import annotations

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies.boundary import boundary_study
from dualspin.studies.threshold import threshold_study


@pytest.fixture(scope="module")
def mz2_vs_wy(config):
    return boundary_study(case_inputs.case_slice(config, "boundary", "mz2_vs_wy"))


def test_the_paired_thresholds_lie_on_one_boundary(config, mz2_vs_wy):
    """The critical m_z2 against the vertical wind passes through (60 m/s, thr.mz2.wy60)
    and, located along the wind at m_z2 = 30, through (thr.wy.mz2_30, 30)."""
    outputs = [mz2_vs_wy] + [threshold_study(case_inputs.case_slice(config, "threshold", case))
                             for case in ("mz2_wind60", "wind_mz2_30")]
    table = reproduction_table(collect_claims(outputs)).set_index("claim")
    for claim, other, tol in (("consistency.boundary.mz2.wy60", "thr.mz2.wy60", 0.005),
                              ("consistency.boundary.wy.mz2_30", "thr.wy.mz2_30", 0.01)):
        row = table.loc[claim]
        assert row["verdict"] == "consistent", row["note"]
        assert abs(row["reproduced"] - table.loc[other, "reproduced"]) <= tol


def test_a_grid_value_the_boundary_does_not_cross_is_nan_with_its_reason(mz2_vs_wy):
    crit = mz2_vs_wy["critical"].values
    reasons = mz2_vs_wy["critical_reason"].values
    assert np.isnan(crit[0]) and reasons[0]          # no wind: bounded up to m_z2 = 60
    found = np.isfinite(crit)
    assert found[-2:].all() and found.sum() >= 2     # the strong winds have a boundary
    assert all(bool(r) != f for r, f in zip(reasons, found))   # a reason exactly where NaN
    # Beyond the curve the motion diverges: the critical m_z2 falls as the wind grows.
    assert np.all(np.diff(crit[found]) < 0)


def test_the_boundaries_figure_draws_the_study_s_output(mz2_vs_wy, tmp_path):
    from dualspin.figures import FIGURES
    from dualspin.io import InputError

    FIGURES["boundaries"]([mz2_vs_wy], tmp_path / "b")
    assert (tmp_path / "b.png").stat().st_size > 10_000
    with pytest.raises(InputError, match="no boundary output"):
        FIGURES["boundaries"]([], tmp_path / "none")
