"""The generic engine on systems whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from dualspin.engine import (ContinuationError, NewtonError, System, classify_equilibrium,
                             continue_equilibrium, integrate, newton_equilibrium,
                             sorted_eigenvalues)


def _replace(p, name, value):
    return {**p, name: value}


# x' = y, y' = μ − x²: equilibria (±sqrt μ, 0); a fold at μ = 0.
FOLD = System(
    rhs=lambda x, p: np.stack([x[..., 1], p["mu"] - x[..., 0] ** 2], axis=-1),
    jacobian=lambda x, p: np.array([[0.0, 1.0], [-2.0 * x[0], 0.0]]),
    with_parameter=_replace, state_names=("x", "y"))

# x' = a x (scalar growth), diverges once |x| > 10.
GROWTH = System(
    rhs=lambda x, p: p["a"] * x,
    jacobian=lambda x, p: np.array([[p["a"]]]),
    with_parameter=_replace, state_names=("x",),
    divergence=lambda x: abs(float(x[0])) - 10.0)


def test_newton_finds_the_equilibrium():
    x, it = newton_equilibrium(FOLD, {"mu": 4.0}, [1.0, 0.3])
    np.testing.assert_allclose(x, [2.0, 0.0], atol=1e-12)
    assert it < 10


def test_newton_reports_failure():
    with pytest.raises(NewtonError):
        newton_equilibrium(FOLD, {"mu": -1.0}, [1.0, 0.0], max_iter=30)


def test_continuation_follows_the_branch_and_stops_at_the_fold():
    mu = np.linspace(4.0, 0.25, 16)
    branch = continue_equilibrium(FOLD, {"mu": 4.0}, "mu", mu, [2.0, 0.0])
    np.testing.assert_allclose(branch.state[:, 0], np.sqrt(mu), rtol=1e-10)
    with pytest.raises(ContinuationError, match="mu"):
        continue_equilibrium(FOLD, {"mu": 1.0}, "mu", [1.0, 0.5, -0.5], [1.0, 0.0])


def test_continuation_rejects_non_monotone_values():
    with pytest.raises(ValueError, match="monotone"):
        continue_equilibrium(FOLD, {"mu": 1.0}, "mu", [1.0, 2.0, 1.5], [1.0, 0.0])


@pytest.mark.parametrize("matrix, kind", [
    ([[-1, 5], [-5, -1]], "stable focus"),
    ([[-1, 0], [0, -2]], "stable node"),
    ([[1, 5], [-5, 1]], "unstable focus"),
    ([[1, 0], [0, 2]], "unstable node"),
    ([[1, 0], [0, -2]], "saddle"),
    ([[0, 1], [-1, 0]], "non-hyperbolic"),
])
def test_classification(matrix, kind):
    assert classify_equilibrium(sorted_eigenvalues(np.array(matrix, float))) == kind


def test_eigenvalues_sorted_by_decreasing_imaginary_part():
    J = np.array([[-1, 3, 0, 0], [-3, -1, 0, 0], [0, 0, -2, 7], [0, 0, -7, -2]], float)
    ev = sorted_eigenvalues(J)
    np.testing.assert_allclose(ev.imag, [7, 3, -3, -7])


def test_integration_matches_the_exact_solution():
    traj = integrate(GROWTH, {"a": -0.5}, [2.0], 4.0, 0.5)
    np.testing.assert_allclose(traj.state[:, 0], 2.0 * np.exp(-0.5 * traj.time), rtol=1e-9)
    assert not traj.diverged and np.isnan(traj.t_diverged)


def test_divergence_is_a_result_with_its_time():
    """x = e^t crosses 10 at t = ln 10; samples after that are NaN."""
    traj = integrate(GROWTH, {"a": 1.0}, [1.0], 5.0, 0.01)
    assert traj.diverged
    assert traj.t_diverged == pytest.approx(np.log(10.0), rel=1e-8)
    assert np.all(np.isnan(traj.state[traj.time > traj.t_diverged + 0.01]))
    assert np.all(np.isfinite(traj.state[traj.time < traj.t_diverged]))


@pytest.mark.parametrize("kw, msg", [({"t_end": -1.0}, "t_end"), ({"dt": 0.0}, "dt"),
                                     ({"x0": [np.nan]}, "x0")])
def test_integration_arguments_are_checked(kw, msg):
    args = {"x0": [1.0], "t_end": 1.0, "dt": 0.1} | kw
    with pytest.raises(ValueError, match=msg):
        integrate(GROWTH, {"a": 1.0}, args["x0"], args["t_end"], args["dt"])
