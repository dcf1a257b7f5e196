"""Values the model cannot give are results with a reason, never exceptions."""

from __future__ import annotations

import numpy as np
import pytest

from dualspin import config as cfg
from dualspin.engine import ContinuationError, System, continue_equilibrium, newton_equilibrium
from dualspin.engine.batch import integrate_batch
from dualspin.engine.stability import sorted_eigenvalues
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector
from dualspin.studies import common


@pytest.fixture(scope="module")
def fp2_wind(config):
    return cfg.parameters_for(config, "FP2", wy2=60.0, cm_alpha3=10.0)


def test_rows_with_a_nan_parameter_are_not_integrated_but_reported(config, fp2_wind):
    system = common.rocket_compiled_system()
    pv = parameter_vector(fp2_wind, cfg.divergence_bound(config))
    nan_row = pv.copy()
    nan_row[PARAMETER_NAMES.index("cm_alpha3")] = np.nan     # a threshold that was not found
    x0 = cfg.initial_state(config)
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
    pv = parameter_vector(fp2_wind, cfg.divergence_bound(config))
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
    with pytest.raises(np.linalg.LinAlgError):
        sorted_eigenvalues(jac)
    ev = common.branch_eigenvalues(jac)
    np.testing.assert_array_equal(ev[0], sorted_eigenvalues(jac[0]))
    assert np.all(np.isnan(ev[1]))
    name, values, attrs = common.reason_variable("wind", ["", "lost"])
    assert name == "wind" and list(values) == ["", "lost"] and attrs["units"] == "1"
