"""The linear studies against the paper: Table 3, equilibrium slopes, calibration, trajectories."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from dualspin import config as cfg
from dualspin.paper import paper_claims
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies import (calibrate, equilibrium_branch, equilibrium_eigenvalues,
                              phase_trajectories)
from dualspin.studies.calibration import _fit, _Model, sensitivity, table3_entries


@pytest.fixture(scope="module")
def table3_rows(config):
    datasets = [equilibrium_eigenvalues(cfg.case_slice(config, "eigenvalues", case))
                for case in config["studies"]["eigenvalues"]["cases"]]
    table = reproduction_table(collect_claims(datasets))
    return table[table["claim"].str.match(r"eig\.fp\d\.(wy|wz)")]


def test_table3_reproduced_where_the_model_is_expected_to_fit(table3_rows):
    expected = table3_rows[table3_rows["expect"] == "reproduce"]
    numeric = expected[expected["claim"].str.endswith((".re", ".im"))]
    assert len(numeric) == 18
    re = numeric[numeric["claim"].str.endswith(".re")]
    im = numeric[numeric["claim"].str.endswith(".im")]
    assert np.all(np.abs(re["abs_diff"]) <= 0.01), re[["claim", "abs_diff"]]
    assert np.all(np.abs(im["abs_diff"]) <= 0.03), im[["claim", "abs_diff"]]
    assert set(expected["verdict"]) == {"reproduced"}


def test_every_table3_equilibrium_is_a_stable_focus(table3_rows):
    classes = table3_rows[table3_rows["claim"].str.endswith(".class")]
    assert len(classes) == 6 and set(classes["verdict"]) == {"reproduced"}


def test_equilibrium_branch_is_linear_and_into_the_wind(config):
    for case, acted in (("fp1_wy", 0), ("fp2_wz", 1)):
        ds = equilibrium_branch(cfg.case_slice(config, "equilibrium_branch", case))
        slope = float(ds["slope"][acted])
        assert slope < 0
        assert float(ds["max_departure"][acted]) < 0.01 * abs(slope) * float(ds.wind.max())
        assert set(ds["classification"].values) == {"stable focus"}
        assert float(ds["claim_pass"][0]) == 1.0
        # Weathercocking: the air-relative angle of attack stays far below the body angle.
        assert float(ds["air_relative_aoa_eq"].max()) < 0.05 * float(ds["total_aoa_eq"].max())


def test_equilibrium_slope_matches_the_small_angle_estimate(config):
    """At small angles δ* ≈ −w/v (air-relative angle zero): −57.3/v deg per m/s."""
    ds = equilibrium_branch(cfg.case_slice(config, "equilibrium_branch", "fp1_wy"))
    v = config["feature_points"]["FP1"]["speed"]["value"]
    assert float(ds["slope"][0]) == pytest.approx(-np.degrees(1.0 / v), rel=1e-3)


@pytest.fixture(scope="module")
def calibration(config):
    return calibrate(cfg.case_slice(config, "calibration", "table3"))


def test_calibration_recovers_the_configured_mass_and_length(calibration, config):
    for name in ("mass", "length"):
        fitted = float(calibration["fitted"].sel(parameter=name))
        sd = float(calibration["refit_sd"].sel(parameter=name))
        configured = config["rocket"][name]["value"]
        assert abs(fitted - configured) <= 3 * sd, (name, fitted, configured, sd)
    # The rounding of Table 3 bounds the mass to a few tenths of a kilogram.
    assert 0.02 < float(calibration["refit_sd"].sel(parameter="mass")) < 0.5
    assert float(calibration["refit_sd"].sel(parameter="length")) < 0.005


def test_calibration_checks_land_on_the_defaults(calibration):
    for check in calibration["check"].values:
        value = float(calibration["check_value"].sel(check=check))
        sd = float(calibration["check_refit_sd"].sel(check=check))
        assert abs(value - float(calibration["check_configured"].sel(check=check))) <= 3 * sd


def test_calibration_residuals_cover_every_table3_number(calibration):
    paper = paper_claims()
    numeric = [c for c in paper.index if c.startswith("eig.") and c.endswith((".re", ".im"))
               and np.isfinite(paper.loc[c, "paper"])]
    assert sorted(calibration["entry"].values) == sorted(numeric)
    used = calibration["used_in_fit"].values == 1
    assert np.all(np.abs(calibration["residual"].values[used]) < 0.03)
    excluded = set(calibration["entry"].values[~used])
    assert excluded == {"eig.fp1.wy10wz10.mode1.re", "eig.fp1.wy10wz10.mode1.im"}


def test_linearised_refits_agree_with_full_refits(config):
    s = cfg.case_slice(config, "calibration", "table3")
    entries = table3_entries(s["feature_points"])
    model = _Model(s, entries, [("mass", None), ("length", None)])
    target = np.array([e.value for e in entries])
    used = np.ones(len(entries), bool)
    best = _fit(model, target, used, model.default())
    S = sensitivity(model, best)
    rng = np.random.default_rng(3)
    for _ in range(3):
        eps = rng.uniform(-0.005, 0.005, target.size)
        full = _fit(model, target + eps, used, best)
        linear = best + np.linalg.lstsq(S, eps, rcond=None)[0]
        np.testing.assert_allclose(linear, full, rtol=2e-4)


def test_phase_trajectories_shift_and_amplitude(config):
    ds = phase_trajectories(cfg.case_slice(config, "phase_trajectories", "fp1_wy"))
    assert ds.sizes["run"] == 4 and not ds["diverged"].any()
    centre = ds["centre"].sel(angle="delta1").values
    half = ds["half_range"].sel(angle="delta1").values
    # w_y2 moves the centre of the motion to negative δ1, in proportion to the wind...
    assert np.all(np.diff(centre) < 0)
    np.testing.assert_allclose(np.diff(centre), np.diff(centre)[0], rtol=0.1)
    # ...and shrinks the δ1 amplitude (the paper's Fig. 3a reading).
    assert np.all(np.diff(half) < 0)
    # The same readings as claims, judged against the paper's directions.
    table = reproduction_table(collect_claims([ds])).set_index("claim")
    rows = table.loc[["phase.fp1_wy.delta1_centre_shift", "phase.fp1_wy.delta1_amplitude_change",
                      "phase.fp1_wy.shift_linearity"]]
    assert set(rows["verdict"]) == {"reproduced"}
    assert rows.loc["phase.fp1_wy.delta1_centre_shift", "reproduced"] == pytest.approx(
        (centre[-1] - centre[0]) / 15.0, rel=0.05)
    # The motion converges towards the equilibrium of its wind.
    last = ds["delta1"].isel(time=slice(-500, None)).mean("time").values
    np.testing.assert_allclose(last, ds["delta1_eq"].values, atol=0.3)


def test_divergent_trajectory_is_a_result_not_an_error(config):
    c = copy.deepcopy(config)
    c["feature_points"]["FP2"]["cm_alpha3"] = {"value": 60.0, "unit": "rad-3",
                                               "provenance": "assumed", "source": "test"}
    s = cfg.case_slice(c, "phase_trajectories", "fp2_wy")
    s["study"]["spec"]["winds"] = [{"wy2": 60.0, "wz2": 0.0}]
    ds = phase_trajectories(s)
    assert int(ds["diverged"][1]) == 1
    t = float(ds["t_diverged"][1])
    assert 0 < t < 7.0
    assert np.all(np.isnan(ds["delta1"][1].values[ds.time.values > t + 0.01]))


# -- section 4.3-4.4 studies on shortened cases ------------------------------------------

def _slice(config, study, case, **changes):
    s = cfg.case_slice(config, study, case)
    s["study"]["spec"].update(changes.pop("spec", {}))
    s["study"]["settings"].update(changes.pop("settings", {}))
    return s


def test_static_moment_threshold_study_brackets_and_orders(config):
    from dualspin.studies import threshold_study

    s = _slice(config, "threshold", "mz2_wind60",
               settings={"max_end_time": {"value": 7.0, "unit": "s"}})
    ds = threshold_study(s)
    lo, hi = ds["critical_lower"].values, ds["critical_upper"].values
    assert np.all(hi - lo <= 0.005 + 1e-12) and np.all(lo < hi)
    # Paper: 22.78 (wy2) and 18.66 (wz2); this model lands within 10 %.
    np.testing.assert_allclose(ds["critical"].values, [22.78, 18.66], rtol=0.10)
    assert ds["critical_by_sign"].shape == (2, 16)
    default = ds.attrs["default_sign_pattern"]
    k = list(ds["sign_pattern"].values).index(default)
    np.testing.assert_allclose(ds["critical_by_sign"].values[:, k], ds["critical"].values,
                               atol=0.006)
    order = ds.sel(claim="thr.mz2_wind60.wz_first")
    assert order["claim_pass"].item() == 1.0


def test_sequence_study_finds_the_divergence_edge_of_its_threshold(config):
    from dualspin.studies import projection_sequence_study

    sweep = {"parameter": "cm_alpha3", "start": 18.0, "stop": 24.0, "step": 1.0, "refine": 0.05,
             "unit": "rad-3"}
    ds = projection_sequence_study(_slice(config, "projection_sequence", "fp2_mz2_wy60",
                                          spec={"sweep": sweep}))
    assert ds["projection"].attrs["units"] == "deg"
    edge = ds.sel(claim="thr.mz2.wy60.sequence")["claim_value"].item()
    assert 21.0 < edge < 22.0
    assert set(np.unique(ds["status"].values)) <= {0, 1, 2}
    diverged = ds["status"].values == 2
    assert np.all(np.isnan(ds["projection"].values[diverged][:, -1]))
    assert np.all(ds["value"].values[diverged] > edge)


def test_critical_trajectory_reports_delta_c_and_the_near_threshold_amplitude(config):
    from dualspin.studies import critical_trajectory

    ds = critical_trajectory(cfg.case_slice(config, "critical_trajectory", "fp2_mz2_22p7"))
    assert ds["delta_c"].item() == pytest.approx(np.degrees(np.sqrt(4.51 / 22.7)))
    near = ds["near_delta_m"].item()
    assert np.isfinite(near) and abs(near - ds["near_delta_c"].item()) < 2.0


def test_hopf_study_finds_the_subcritical_point_and_the_protocol_amplitude(config):
    from dualspin.studies import hopf_study

    s = _slice(config, "hopf", "fp1_rho", spec={"cycle_steps": 3},
               settings={"branch": {"start": 0.5, "stop": 0.2, "step": 0.02, "unit": "kg m-3"},
                         "long_duration": {"value": 60.0, "unit": "s"}})
    ds = hopf_study(s)
    assert ds["hopf_density"].item() == pytest.approx(0.28907, abs=1e-4)
    assert ds.attrs["criticality"] == "subcritical"
    eig = ds["eig_real"].values
    assert np.nanmax(eig[ds["density"].values > 0.3]) < 0 < np.nanmax(eig[ds["density"].values < 0.28])
    assert ds["cycle_stable"].size >= 2 and not ds["cycle_stable"].values.any()
    assert ds["amplitude_protocol"].item() == pytest.approx(1.53, abs=0.05)
