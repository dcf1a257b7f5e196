"""The linear studies against the paper: Table 3, equilibrium slopes, calibration, trajectories."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin.paper import paper_claims
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies import (calibrate, equilibrium_branch, equilibrium_eigenvalues,
                              phase_trajectories)
from dualspin.studies.calibration import (_fit, _fit_with_spread, _Model, sensitivity,
                                          table3_entries)


@pytest.fixture(scope="module")
def table3_rows(config):
    datasets = [equilibrium_eigenvalues(case_inputs.case_slice(config, "eigenvalues", case))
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
        ds = equilibrium_branch(case_inputs.case_slice(config, "equilibrium_branch", case))
        slope = float(ds["slope"][acted])
        assert slope < 0
        assert float(ds["max_departure"][acted]) < 0.01 * abs(slope) * float(ds.wind.max())
        assert set(ds["classification"].values) == {"stable focus"}
        assert float(ds["claim_pass"][0]) == 1.0
        # Weathercocking: the air-relative angle of attack stays far below the body angle.
        assert float(ds["air_relative_aoa_eq"].max()) < 0.05 * float(ds["total_aoa_eq"].max())


def test_equilibrium_slope_matches_the_small_angle_estimate(config):
    """At small angles δ* ≈ −w/v (air-relative angle zero): −57.3/v deg per m/s."""
    ds = equilibrium_branch(case_inputs.case_slice(config, "equilibrium_branch", "fp1_wy"))
    v = config["feature_points"]["FP1"]["speed"]["value"]
    assert float(ds["slope"][0]) == pytest.approx(-np.degrees(1.0 / v), rel=1e-3)


@pytest.fixture(scope="module")
def calibration(config):
    return calibrate(case_inputs.case_slice(config, "calibration", "table3"))


def test_regression_pin_configured_mass_and_length_are_the_fit(calibration, config):
    """Regression pin: the configured m and l were copied from this fit, so agreement
    only shows that configuration and fit have not drifted apart.  That the fit finds
    the right values is tested on synthesised tables below."""
    for name in ("mass", "length"):
        fitted = float(calibration["fitted"].sel(parameter=name))
        sd = float(calibration["refit_sd"].sel(parameter=name))
        configured = config["rocket"][name]["value"]
        assert abs(fitted - configured) <= 3 * sd, (name, fitted, configured, sd)


def test_regression_pin_identifiability_checks_land_on_the_configured_values(calibration):
    """Regression pin: the configured FP1 Magnus coefficient was copied from its free fit
    (the diameter is assumed); the three-parameter fit itself is tested below."""
    for check in calibration["check"].values:
        value = float(calibration["check_value"].sel(check=check))
        sd = float(calibration["check_refit_sd"].sel(check=check))
        assert abs(value - float(calibration["check_configured"].sel(check=check))) <= 3 * sd


def _used(spec, entries) -> np.ndarray:
    return np.array([e.claim not in set(spec["exclude"]) for e in entries])


def test_refit_spread_is_the_rounding_noise_carried_through_the_sensitivity(calibration, config):
    """Errors uniform in ±r (variance r²/3) give the least-squares fit the covariance
    (SᵀS)⁻¹ r²/3; the spread of the n perturbed refits must match it to their sampling
    error (1/√(2n) on a standard deviation, 5 % for the configured 200; 20 % allowed)."""
    s = case_inputs.case_slice(config, "calibration", "table3")
    spec = s["study"]["spec"]
    entries = table3_entries(s["feature_points"])
    model = _Model(s, entries, [(name, None) for name in spec["fit"]])
    S = sensitivity(model, calibration["fitted"].values)[_used(spec, entries)]
    expected = np.sqrt(np.diag(np.linalg.inv(S.T @ S)) * spec["rounding"] ** 2 / 3.0)
    np.testing.assert_allclose(calibration["refit_sd"].values, expected, rtol=0.2)


@pytest.mark.parametrize("free, truth", [
    ([("mass", None), ("length", None)], [40.0, 2.6]),
    ([("mass", None), ("length", None), ("cm_magnus", "FP1")], [50.0, 3.1, -4.0]),
])
def test_calibration_recovers_known_parameters_from_a_synthesised_table3(config, free, truth):
    """Table 3 computed from the model at chosen parameters away from the configured ones
    and printed like the paper (rounded to the digit whose half-unit is ``rounding``):
    the fit returns those parameters exactly from the unrounded table, and within the
    spread that the rounding induces (3 sd of the perturbed refits) from the printed one."""
    s = case_inputs.case_slice(config, "calibration", "table3")
    spec = s["study"]["spec"]
    entries = table3_entries(s["feature_points"])
    model = _Model(s, entries, free)
    truth, start = np.array(truth), 0.8 * model.default()
    assert np.all(np.abs(truth / model.default() - 1.0) > 0.05)
    exact = model.predict(truth)
    decimals = round(-math.log10(2 * spec["rounding"]))
    printed = [dataclasses.replace(e, value=float(np.round(v, decimals)))
               for e, v in zip(entries, exact)]
    used = _used(spec, entries)
    np.testing.assert_allclose(_fit(model, exact, used, start), truth, rtol=1e-8)
    best, refits = _fit_with_spread(model, printed, used, start, spec["rounding"],
                                    spec["perturbations"], np.random.default_rng(spec["seed"]))
    sd = refits.std(axis=0, ddof=1)
    assert np.all(np.abs(best - truth) <= 3 * sd), (best, truth, sd)


def test_calibration_residuals_cover_every_table3_number(calibration, config):
    paper = paper_claims()
    numeric = [c for c in paper.index if c.startswith("eig.") and c.endswith((".re", ".im"))
               and np.isfinite(paper.loc[c, "paper"])]
    assert sorted(calibration["entry"].values) == sorted(numeric)
    used = calibration["used_in_fit"].values == 1
    # Every fitted entry within the tolerance the paper file gives its claim.
    tolerance = paper.loc[calibration["entry"].values, "tolerance"].values
    assert np.all(np.abs(calibration["residual"].values[used]) <= tolerance[used])
    excluded = set(calibration["entry"].values[~used])
    assert excluded == set(config["studies"]["calibration"]["cases"]["table3"]["exclude"])


def test_linearised_refits_agree_with_full_refits(config):
    s = case_inputs.case_slice(config, "calibration", "table3")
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
    ds = phase_trajectories(case_inputs.case_slice(config, "phase_trajectories", "fp1_wy"))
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
    s = case_inputs.case_slice(c, "phase_trajectories", "fp2_wy")
    s["study"]["spec"]["winds"] = [{"wy2": 60.0, "wz2": 0.0}]
    ds = phase_trajectories(s)
    assert int(ds["diverged"][1]) == 1
    t = float(ds["t_diverged"][1])
    assert 0 < t < 7.0
    assert np.all(np.isnan(ds["delta1"][1].values[ds.time.values > t + 0.01]))


# -- section 4.3-4.4 studies on shortened cases ------------------------------------------

def _slice(config, study, case, **changes):
    s = case_inputs.case_slice(config, study, case)
    s["study"]["spec"].update(changes.pop("spec", {}))
    s["study"]["settings"].update(changes.pop("settings", {}))
    return s


def test_static_moment_threshold_study_brackets_and_orders(config):
    from dualspin.studies import threshold_study

    s = _slice(config, "threshold", "mz2_wind60",
               settings={"max_end_time": {"value": 7.0, "unit": "s"}})
    ds = threshold_study(s)
    tolerance = np.array([v["sweep"]["tolerance"] for v in s["study"]["spec"]["variants"]])
    lo, hi = ds["critical_lower"].values, ds["critical_upper"].values
    assert np.all(hi - lo <= tolerance * (1 + 1e-12)) and np.all(lo < hi)
    # Against the paper's values and tolerances (paper_claims.csv), even at a 7-s end time.
    table = reproduction_table(collect_claims([ds])).set_index("claim")
    assert set(table.loc[list(ds["claim_id"].values), "verdict"]) == {"reproduced"}
    assert ds["critical_by_sign"].shape == (2, 16)
    default = ds.attrs["default_sign_pattern"]
    k = list(ds["sign_pattern"].values).index(default)
    # The default sign pattern is the configured state: the same motion, the same bracket.
    np.testing.assert_allclose(ds["critical_by_sign"].values[:, k], ds["critical"].values,
                               atol=1.2 * tolerance.max())
    order = ds.sel(claim="thr.mz2_wind60.wz_first")
    assert order["claim_pass"].item() == 1.0


def test_sequence_study_finds_the_divergence_edge_of_its_threshold(config):
    """The edge read from the refined sequence (the paper's method) against the threshold
    bisected directly at the same parameters, initial state, end time and bound."""
    from dualspin.engine.thresholds import critical_values
    from dualspin.model.compiled import parameter_vector
    from dualspin.studies import projection_sequence_study
    from dualspin.studies.common import case_parameters, rocket_compiled_system

    sweep = {"parameter": "cm_alpha3", "start": 18.0, "stop": 24.0, "step": 1.0, "refine": 0.05,
             "unit": "rad-3"}
    s = _slice(config, "projection_sequence", "fp2_mz2_wy60", spec={"sweep": sweep})
    ds = projection_sequence_study(s)
    assert ds["projection"].attrs["units"] == "degree"
    edge = ds.sel(claim="thr.mz2.wy60.sequence")["claim_value"].item()
    # 1e-6 rad short of the bound: at 90° eq. 17 is singular, so a runaway motion stalls
    # on the bound instead of crossing it (docs/protocols.md); stopping just short makes
    # it a divergence stop whatever the integrator's rule for stalls.
    pv = parameter_vector(case_parameters(s, s["study"]["spec"].get("fixed")),
                          case_inputs.divergence_bound(s) - 1e-6)
    duration = case_inputs.setting(s["study"]["settings"], s["study"]["spec"], "duration")
    direct = critical_values(rocket_compiled_system(), pv, sweep["parameter"], sweep["start"],
                             sweep["stop"], case_inputs.initial_state(s), duration,
                             tolerance=sweep["refine"] / 10)
    assert direct.bracketed[0]
    assert abs(edge - direct.critical[0]) <= sweep["refine"]
    into = ds["transition_to"].values == 2
    assert into.sum() == 1
    assert ds["transition_lower"].values[into][0] <= direct.upper[0]
    assert direct.lower[0] <= ds["transition_upper"].values[into][0]
    assert set(np.unique(ds["status"].values)) <= {0, 1, 2}
    diverged = ds["status"].values == 2
    assert np.all(np.isnan(ds["projection"].values[diverged][:, -1]))
    assert np.all(ds["value"].values[diverged] > edge)


def test_critical_trajectory_reports_delta_c_and_the_near_threshold_amplitude(config):
    from dualspin.studies import critical_trajectory

    s = case_inputs.case_slice(config, "critical_trajectory", "fp2_mz2_22p7")
    ds = critical_trajectory(s)
    m_z0 = config["feature_points"][s["study"]["spec"]["feature_point"]]["cm_alpha"]["value"]
    m_z2 = s["study"]["spec"]["fixed"]["cm_alpha3"]["value"]
    assert ds["delta_c"].item() == pytest.approx(np.degrees(np.sqrt(-m_z0 / m_z2)))
    assert ds["near_delta_c"].item() == pytest.approx(
        np.degrees(np.sqrt(-m_z0 / ds["near_cm_alpha3"].item())))
    # Near the threshold δm stays close to δc, within the paper file's tolerance.
    near = ds["near_delta_m"].item()
    tol = paper_claims().loc["delta_m.near_threshold"]
    assert tol["tolerance_kind"] == "rel"
    assert np.isfinite(near) and abs(near / ds["near_delta_c"].item() - 1) <= tol["tolerance"]


def test_hopf_study_finds_a_subcritical_point_and_unstable_cycles(config):
    """Qualitative results; the numbers (Hopf density, frequency, stability along the
    branch, protocol amplitude) are checked independently in test_independent.py."""
    from dualspin.studies import hopf_study

    s = _slice(config, "hopf", "fp1_rho", spec={"cycle_steps": 3},
               settings={"branch": {"start": 0.5, "stop": 0.2, "step": 0.02, "unit": "kg m-3"},
                         "long_duration": {"value": 60.0, "unit": "s"}})
    ds = hopf_study(s)
    assert np.isfinite(ds["hopf_density"].item())
    assert ds.attrs["criticality"] == "subcritical" and ds["first_lyapunov"].item() > 0
    # Subcritical: the cycles born at the Hopf point are unstable.
    assert ds["cycle_stable"].size >= 2 and not ds["cycle_stable"].values.any()
    assert np.isfinite(ds["amplitude_protocol"].item())
