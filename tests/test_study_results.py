"""Values the model cannot give are results with a reason, never exceptions."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin.engine import (ContinuationError, NewtonError, System, continue_equilibrium,
                             equilibria, newton_equilibrium)
from dualspin.engine.batch import integrate_batch
from dualspin.engine.outcomes import DIVERGED, FAILED, REACHED_END
from dualspin.engine.stability import sorted_eigenvalues
from dualspin.io import read_dataset, write_dataset
from dualspin.model import ParameterError
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector
from dualspin.studies import (calibrate, common, critical_trajectory, equilibrium_branch,
                              equilibrium_eigenvalues, hopf_study, outcomes, phase_trajectories)
from dualspin.studies.equilibrium import line_through_origin


@pytest.fixture(scope="module")
def fp2_wind(config):
    return case_inputs.parameters_for(config, "FP2", wy2=60.0, cm_alpha3=10.0)


def test_rows_with_a_nan_parameter_are_not_integrated_but_reported(config, fp2_wind):
    system = common.rocket_compiled_system()
    pv = parameter_vector(fp2_wind, case_inputs.divergence_bound(config))
    nan_row = pv.copy()
    nan_row[PARAMETER_NAMES.index("cm_alpha3")] = np.nan     # a threshold that was not found
    x0 = case_inputs.initial_state(config)
    with pytest.raises(ValueError, match="params must be finite"):
        integrate_batch(system, np.stack([pv, nan_row]), x0, 1.0, sample_interval=0.1)
    sol, reasons = common.integrate_finite(system, np.stack([pv, nan_row, pv]), x0, 1.0,
                                           sample_interval=0.1, why="no threshold")
    alone = integrate_batch(system, pv, x0, 1.0, sample_interval=0.1)
    for k in (0, 2):
        np.testing.assert_array_equal(sol.samples[k], alone.samples[0])
        assert sol.status[k] == alone.status[0] and reasons[k] == ""
    assert sol.status[1] == common.NOT_INTEGRATED
    assert np.all(np.isnan(sol.samples[1])) and np.isnan(sol.final_time[1])
    assert sol.n_steps[1] == 0
    assert reasons[1] == "not integrated: no threshold: cm_alpha3 = nan"
    assert sol.sample_time.size == 11


def test_a_nan_initial_state_is_reported_and_no_row_at_all_is_fine(config, fp2_wind):
    system = common.rocket_compiled_system()
    pv = parameter_vector(fp2_wind, case_inputs.divergence_bound(config))
    sol, reasons = common.integrate_finite(system, pv, [np.nan, 0.0, 0.0, 0.0], 1.0,
                                           sample_interval=0.5)
    assert sol.status.tolist() == [common.NOT_INTEGRATED]
    assert reasons[0] == "not integrated: initial state delta1 = nan"
    assert sol.samples.shape == (1, 3, 4) and np.all(np.isnan(sol.samples))


def test_newton_failure_is_a_nan_equilibrium_with_its_reason(fp2_wind):
    system = common.rocket_system()
    found = common.find_equilibrium(system, fp2_wind, np.zeros(4))
    x, it = newton_equilibrium(system, fp2_wind, np.zeros(4))
    np.testing.assert_array_equal(found.state, x)
    assert found.found and found.iterations == it and found.reason == ""
    failed = common.find_equilibrium(system, fp2_wind, np.zeros(4), max_iter=1)
    assert not failed.found and np.all(np.isnan(failed.state)) and failed.iterations == 0
    assert "no equilibrium from the guess [0.0, 0.0, 0.0, 0.0]: Newton did not converge" \
        in failed.reason
    lost = common.find_equilibrium(system, fp2_wind, np.full(4, np.nan))
    assert "is not 4 finite numbers" in lost.reason


# x' = mu - x^2: equilibria x = ±sqrt(mu), a fold at mu = 0 where the branch is lost.
FOLD = System(rhs=lambda x, p: np.array([p["mu"] - x[0] ** 2]),
              jacobian=lambda x, p: np.array([[-2.0 * x[0]]]),
              with_parameter=lambda p, name, value: {**p, name: value}, state_names=("x",))


def test_a_branch_lost_at_a_fold_is_kept_up_to_the_fold():
    mu = np.linspace(1.0, -1.0, 8)
    with pytest.raises(ContinuationError):
        continue_equilibrium(FOLD, {"mu": 1.0}, "mu", mu, [1.0])
    branch, reasons = common.follow_branch(FOLD, {"mu": 1.0}, "mu", mu, [1.0])
    alive = mu > 0
    np.testing.assert_allclose(branch.state[alive, 0], np.sqrt(mu[alive]), rtol=1e-9)
    assert np.all(np.isnan(branch.state[~alive]))
    assert all(r == "" for r in reasons[alive])
    lost = f"equilibrium branch lost before mu = {mu[~alive][0]:.10g}: "
    assert all(r.startswith(lost) for r in reasons[~alive])
    whole, none = common.follow_branch(FOLD, {"mu": 1.0}, "mu", mu[:4], [1.0])
    reference = continue_equilibrium(FOLD, {"mu": 1.0}, "mu", mu[:4], [1.0])
    np.testing.assert_array_equal(whole.state, reference.state)
    assert list(none) == [""] * 4


def test_eigenvalues_are_nan_where_the_branch_was_lost(fp2_wind):
    system = common.rocket_system()
    x, _ = newton_equilibrium(system, fp2_wind, np.zeros(4))
    jac = np.stack([system.jacobian(x, fp2_wind), np.full((4, 4), np.nan)])
    with pytest.raises((np.linalg.LinAlgError, ValueError)):
        sorted_eigenvalues(jac)
    ev = common.branch_eigenvalues(jac)
    np.testing.assert_array_equal(ev[0], sorted_eigenvalues(jac[0]))
    assert np.all(np.isnan(ev[1]))
    name, values, attrs = common.reason_variable("wind", ["", "lost"])
    assert name == "wind" and list(values) == ["", "lost"] and attrs["units"] == "1"


# -- the studies: a value the model cannot give is NaN with its reason in the output -----------

TINY = Path(__file__).resolve().parent / "data" / "tiny_config.yaml"


@pytest.fixture(scope="module")
def tiny() -> dict:
    return cfg.load_config(TINY)


def job(config: dict, study: str, case: str, *, spec=None, settings=None) -> dict:
    s = case_inputs.case_slice(config, study, case)
    s["study"]["spec"].update(copy.deepcopy(spec or {}))
    s["study"]["settings"].update(copy.deepcopy(settings or {}))
    return s


def through_netcdf(ds, tmp_path: Path, name: str):
    path = write_dataset(ds, tmp_path / f"{name}.nc", title="test", config_sha256="0" * 64)
    return read_dataset(path)


#: What the engine says when Newton's method fails where the tests make it fail.
SINGULAR = "singular Jacobian at the equilibrium guess"


@pytest.fixture
def newton_fails(monkeypatch):
    """``newton_fails(where)``: Newton's method raises :class:`NewtonError` for every
    parameter set ``p`` with ``where(p)`` true, in the engine's continuation and in the
    studies' equilibrium search alike; elsewhere it is the engine's own."""
    real = equilibria.newton_equilibrium

    def install(where):
        def newton(system, p, x0, **kw):
            if where(p):
                raise NewtonError(SINGULAR)
            return real(system, p, x0, **kw)
        monkeypatch.setattr(equilibria, "newton_equilibrium", newton)
        monkeypatch.setattr(common, "newton_equilibrium", newton)
    return install


def test_one_set_of_trajectory_status_codes():
    engine_codes = {REACHED_END: "reached_end", DIVERGED: "diverged", FAILED: "failed"}
    assert common.NOT_INTEGRATED == outcomes.NOT_INTEGRATED
    assert outcomes.NOT_INTEGRATED not in engine_codes
    codes = {**engine_codes, outcomes.NOT_INTEGRATED: "not_integrated"}
    assert {k: outcomes.TRAJECTORY_MEANINGS[k] for k in codes} == codes
    assert len(outcomes.TRAJECTORY_MEANINGS) == len(set(outcomes.TRAJECTORY_MEANINGS)) == 4
    # A status that holds the code says what it means, whether or not it was declared.
    for skippable in (False, True):
        _, values, attrs = outcomes.trajectory_status(
            "run", [REACHED_END, outcomes.NOT_INTEGRATED], "how the run ended",
            skippable=skippable)
        meanings = dict(zip(attrs["flag_values"].tolist(), attrs["flag_meanings"].split()))
        assert meanings == codes and values.dtype == np.int8
    _, _, plain = outcomes.trajectory_status("run", [REACHED_END, FAILED], "how the run ended")
    assert plain["flag_meanings"] == "reached_end diverged failed"


def test_eigenvalues_without_an_equilibrium_are_nan_with_the_reason(tiny, tmp_path,
                                                                    newton_fails):
    s = job(tiny, "eigenvalues", "fp2_wy40")
    found = equilibrium_eigenvalues(s)
    assert str(found["equilibrium_reason"].values) == ""
    newton_fails(lambda p: p.wy2 == 40.0)
    ds = through_netcdf(equilibrium_eigenvalues(s), tmp_path, "eig")
    reason = str(ds["equilibrium_reason"].values)
    assert reason.startswith("no equilibrium from the guess [0.0, 0.0, 0.0, 0.0]: ")
    assert reason.endswith(SINGULAR)
    for name in ("equilibrium_angle", "equilibrium_rate", "eig_real", "eig_imag", "mode_damping",
                 "mode_frequency"):
        assert np.all(np.isnan(ds[name].values)), name
        assert ds[name].shape == found[name].shape
    assert str(ds["classification"].values) == "not found"
    assert int(ds["newton_iterations"]) == 0
    assert list(ds["claim"].values) == list(found["claim"].values)
    assert np.all(np.isnan(ds["claim_value"].values))
    assert all(note == reason for note in ds["claim_note"].values)
    assert ds["claim_pass"].values[-1] == 0.0


def test_equilibrium_branch_lost_on_the_way_is_nan_beyond_and_fitted_before(tiny, tmp_path,
                                                                            newton_fails):
    spec = {"compare": {"feature_point": "FP2", "claim": "equilibrium.ratio"}}
    whole = equilibrium_branch(job(tiny, "equilibrium_branch", "tiny", spec=spec))
    assert list(whole["equilibrium_reason"].values) == ["", "", ""]
    newton_fails(lambda p: abs(p.wz2) > 7.0)           # the branch is lost before 10 m/s
    ds = through_netcdf(equilibrium_branch(job(tiny, "equilibrium_branch", "tiny", spec=spec)),
                        tmp_path, "branch")
    w = ds["wind"].values
    assert w.tolist() == [0.0, 5.0, 10.0]
    kept = w < 7.0
    for name in ("delta1_eq", "delta2_eq", "omega_eta_eq", "total_aoa_eq"):
        np.testing.assert_array_equal(ds[name].values[kept], whole[name].values[kept])
        assert np.isnan(ds[name].values[~kept]).all(), name
    assert np.isnan(ds["eig_real"].values[~kept]).all()
    assert np.isfinite(ds["eig_real"].values[kept]).all()
    assert list(ds["classification"].values) == [*whole["classification"].values[kept],
                                                 "not found"]
    reasons = ds["equilibrium_reason"].values
    assert list(reasons[kept]) == ["", ""]
    assert reasons[2].startswith("equilibrium branch lost before wz2 = 10: ")
    assert ds["newton_iterations"].values[2] == 0
    # The line is fitted over the one point found besides calm air.
    slope, departure = line_through_origin(w[1:2], whole["delta2_eq"].values[1:2])
    assert float(ds["slope"].sel(angle="delta2")) == pytest.approx(slope, rel=1e-12)
    assert float(ds["max_departure"].sel(angle="delta2")) == pytest.approx(departure, abs=1e-12)
    notes = dict(zip(ds["claim"].values, ds["claim_note"].values))
    assert "fitted over the 1 of 2 points found in wind" in notes["equilibrium.slope.fp2.wz"]
    assert reasons[2] in notes["equilibrium.slope.fp2.wz"]
    assert reasons[2] in notes["equilibrium.ratio"]


def test_equilibrium_branch_not_found_at_all_has_no_slope(tiny, newton_fails):
    newton_fails(lambda p: True)
    ds = equilibrium_branch(job(tiny, "equilibrium_branch", "tiny"))
    assert np.isnan(ds["delta2_eq"].values).all() and np.isnan(ds["slope"].values).all()
    assert all(r.startswith("equilibrium branch lost before wz2 = 0: no equilibrium from "
                            "the guess") for r in ds["equilibrium_reason"].values)
    assert set(ds["classification"].values) == {"not found"}
    assert np.isnan(ds["claim_value"].values[0]) and ds["claim_pass"].values[0] == 0.0


def test_phase_equilibrium_not_found_is_nan_with_the_reason(tiny, tmp_path, newton_fails):
    newton_fails(lambda p: p.wy2 == 20.0)
    ds = through_netcdf(phase_trajectories(job(tiny, "phase_trajectories", "tiny")), tmp_path,
                        "phase")
    reasons = ds["equilibrium_reason"].values
    assert reasons[0] == "" and np.isfinite(ds["delta1_eq"].values[0])
    assert np.isnan(ds["delta1_eq"].values[1]) and np.isnan(ds["delta2_eq"].values[1])
    assert reasons[1] == f"no equilibrium from the guess [0.0, 0.0, 0.0, 0.0]: {SINGULAR}"
    assert ds["status"].values.tolist() == [REACHED_END, REACHED_END]    # the runs are made


HOPF = {"cycle_steps": 0}


def test_hopf_branch_lost_is_nan_beyond_and_the_hopf_point_says_why(tiny, tmp_path,
                                                                   newton_fails):
    whole = hopf_study(job(tiny, "hopf", "tiny", spec=HOPF))
    assert str(whole["hopf_reason"].values) == "" and np.isfinite(float(whole["hopf_density"]))
    newton_fails(lambda p: p.density < 0.22)            # lost before 0.2, the portrait density
    ds = through_netcdf(hopf_study(job(tiny, "hopf", "tiny", spec=HOPF)), tmp_path, "hopf")
    rho = ds["density"].values
    kept = rho > 0.22
    assert kept.sum() == 4 and not kept[-1]
    np.testing.assert_array_equal(ds["equilibrium_delta1"].values[kept],
                                  whole["equilibrium_delta1"].values[kept])
    np.testing.assert_array_equal(ds["eig_real"].values[kept], whole["eig_real"].values[kept])
    assert np.isnan(ds["equilibrium_delta1"].values[~kept]).all()
    assert np.isnan(ds["eig_real"].values[~kept]).all()
    reasons = ds["equilibrium_reason"].values
    assert set(reasons[kept]) == {""}
    assert all(r.startswith("equilibrium branch lost before density = 0.2: ")
               for r in reasons[~kept])
    # The Hopf point of the whole branch lies where the branch is lost.
    assert float(whole["hopf_density"]) < 0.2 and np.isnan(float(ds["hopf_density"]))
    why = str(ds["hopf_reason"].values)
    assert why.startswith("no complex pair crosses the imaginary axis on the part of the "
                          "branch found (density = 0.4 to 0.25)") and reasons[-1] in why
    assert ds["claim_value"].isnull().all() and ds["claim_note"].values[0] == why
    assert str(ds["portrait_equilibrium_reason"].values).endswith(SINGULAR)
    assert int(ds["long_status"]) == REACHED_END                 # the long run is made


def test_hopf_without_an_equilibrium_anywhere_is_nan_with_the_reason(tiny, newton_fails):
    newton_fails(lambda p: True)
    ds = hopf_study(job(tiny, "hopf", "tiny", spec=HOPF))
    assert np.isnan(ds["equilibrium_delta1"].values).all() and np.isnan(float(ds["hopf_density"]))
    start = "at density = 0.4: no equilibrium from the guess [0.0, 0.0, 0.0, 0.0]: " + SINGULAR
    assert set(ds["equilibrium_reason"].values) == {start}
    assert str(ds["hopf_reason"].values) == f"no equilibrium branch to look on: {start}"


def test_hopf_point_without_wind_not_found_is_a_missing_shift_with_the_reason(tiny,
                                                                             newton_fails):
    spec = {**HOPF, "fixed": {"wy2": {"value": 10.0, "unit": "m s-1"}},
            "claims": {"hopf_point": "hopf.rho", "wind_shift": "hopf.wind_shift"}}
    newton_fails(lambda p: p.wy2 == 0.0)                 # only the calm-air branch is lost
    ds = hopf_study(job(tiny, "hopf", "tiny", spec=spec))
    assert np.isfinite(float(ds["hopf_density"])) and str(ds["hopf_reason"].values) == ""
    calm = str(ds["calm_hopf_reason"].values)
    assert calm.startswith("no Hopf point without the wind: ") and SINGULAR in calm
    claims = ds.set_coords("claim")
    shift = claims.sel(claim="hopf.wind_shift")
    assert np.isnan(float(shift["claim_value"])) and float(shift["claim_pass"]) == 0.0
    assert calm in str(shift["claim_note"].values)


def test_critical_run_below_a_missing_threshold_is_not_integrated_with_the_reason(tiny,
                                                                                 tmp_path):
    # With 40 step attempts the threshold search's divergent end fails: no threshold.
    s = job(tiny, "critical_trajectory", "tiny")
    s["study"]["settings"]["max_steps"] = 40
    ds = through_netcdf(critical_trajectory(s), tmp_path, "crit")
    assert np.isnan(float(ds["near_cm_alpha3"]))
    assert int(ds["near_status"]) == outcomes.NOT_INTEGRATED
    assert str(ds["near_reason"].values) == "not integrated: no threshold: cm_alpha3 = nan"
    assert ds["near_status"].attrs["flag_meanings"] == " ".join(outcomes.TRAJECTORY_MEANINGS)
    assert np.isnan(ds["near_delta1"].values).all() and np.isnan(float(ds["near_t_stop"]))


def _magnus_1p8(config) -> dict:
    c = copy.deepcopy(config)
    c["feature_points"]["FP1"]["cm_magnus"]["value"] = -1.8      # as Table 1 prints it
    s = case_inputs.case_slice(c, "calibration", "table3")
    s["study"]["spec"]["perturbations"] = 5
    return s


def test_calibration_check_that_leaves_the_model_range_is_a_failed_check(config, tmp_path):
    # With FP1's m_y = -1.8 the refit with d free drives the length below zero.
    ds = through_netcdf(calibrate(_magnus_1p8(config)), tmp_path, "cal")
    assert list(ds["check"].values) == ["cm_magnus.fp1", "diameter"]
    assert np.isfinite(ds["fitted"].values).all()
    reasons = ds["check_reason"].values
    assert reasons[0] == "" and np.isfinite(ds["check_value"].values[0])
    assert reasons[1].startswith("the refit with diameter free left the model's range at "
                                 "mass = ")
    assert "parameter 'length' = -" in reasons[1] and "must be a finite number > 0 [m]" \
        in reasons[1]
    for name in ("check_value", "check_refit_sd", "check_refit_half_range"):
        assert np.isnan(ds[name].values[1]), name
    assert float(ds["check_configured"].values[1]) == pytest.approx(0.122)
    claims = ds.set_coords("claim").sel(claim="calibration.check.diameter")
    assert np.isnan(float(claims["claim_value"])) and float(claims["claim_pass"]) == 0.0
    assert reasons[1] in str(claims["claim_note"].values)


def test_calibration_main_fit_that_leaves_the_model_range_names_its_parameters(config):
    s = _magnus_1p8(config)
    s["study"]["spec"]["fit"] = ["mass", "length", "diameter"]
    s["study"]["spec"]["checks"] = []
    with pytest.raises(ParameterError, match=r"calibration case 'table3': the least-squares "
                       r"fit of mass, length, diameter to Table 3 left the model's range at "
                       r"mass = \S+ kg, length = -\S+ m, diameter = \S+ m .*parameter 'length'"):
        calibrate(s)
