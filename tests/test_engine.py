"""The generic engine on systems whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from dualspin.engine import (ContinuationError, NewtonError, System, classify_equilibrium,
                             continue_equilibrium, integrate, newton_equilibrium,
                             sorted_eigenvalues)
from isolated import outcomes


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


# x' = μ − x − x³: one equilibrium for every μ, x*(μ) the real root of x³ + x = μ.
# Each Newton solve is recorded with its parameter and its starting guess.
class _RecordingCubic:
    def __init__(self):
        self.solves: list[tuple[float, float]] = []
        self._last = None
        self.system = System(self._rhs, lambda x, p: np.array([[-1.0 - 3.0 * x[0] ** 2]]),
                             _replace, ("x",))

    def _rhs(self, x, p):
        if p is not self._last:  # the first evaluation at a new parameter is the guess
            self._last = p
            self.solves.append((p["mu"], float(np.asarray(x)[0])))
        return p["mu"] - x - x ** 3


def _cubic_root(mu: float) -> float:
    roots = np.roots([1.0, 0.0, 1.0, -mu])
    return float(roots[np.argmin(np.abs(roots.imag))].real)


def test_continuation_solves_at_exactly_the_grid_values_with_a_sane_secant():
    """μ + (μ_target − μ) is not μ_target when the subtraction rounds (0.726 → 0.08 gives
    0.07999999999999996): no ulp-sized step may be inserted, and each predictor is the
    secant through the two previous grid points."""
    grids = [[0.726, 0.08, -0.6], [0.274, -0.46, -1.0, -1.3], list(0.1 + 0.1 * np.arange(3)),
             list(np.linspace(-0.46, 0.632, 7))]
    for values in grids:
        rec = _RecordingCubic()
        branch = continue_equilibrium(rec.system, {"mu": 0.0}, "mu", values, [0.0])
        mus = [mu for mu, _ in rec.solves]
        assert mus == [float(v) for v in values], f"solved at {mus} for the grid {values}"
        step = np.min(np.abs(np.diff(values)))
        assert np.all(np.abs(np.diff(mus)) > 1e-9 * step)
        x = [_cubic_root(v) for v in values]
        np.testing.assert_allclose(branch.state[:, 0], x, rtol=1e-12, atol=1e-15)
        for k in range(2, len(values)):
            secant = x[k - 1] + (x[k - 1] - x[k - 2]) / (values[k - 1] - values[k - 2]) * (
                values[k] - values[k - 1])
            assert rec.solves[k][1] == pytest.approx(secant, rel=1e-9, abs=1e-12)


def test_no_secant_over_a_spacing_far_below_the_step():
    """Two grid values 1e-15 apart: their secant is rounding noise; the predictor for the
    next step is the secant from the last point to the earlier one a step away."""
    rec = _RecordingCubic()
    values = [0.0, 0.5, 0.5 + 1e-15, 1.5]
    continue_equilibrium(rec.system, {"mu": 0.0}, "mu", values, [0.0])
    x0, x2 = _cubic_root(values[0]), _cubic_root(values[2])
    secant = x2 + (x2 - x0) / (values[2] - values[0]) * (values[3] - values[2])
    assert rec.solves[-1][0] == 1.5
    assert rec.solves[-1][1] == pytest.approx(secant, rel=1e-9)


def test_non_finite_grid_values_are_refused_with_argument_index_and_value():
    """inf once made the continuation halve an infinite step forever; NaN was reported as
    'not monotone'.  Run in a subprocess so that a regression fails instead of hanging."""
    res = outcomes("""
        import math
        from dualspin.engine import continue_equilibrium
        from systems import BRUSSELATOR
        GRIDS = {"inf last": [1.0, 1.5, math.inf], "nan first": [math.nan, 1.0, 2.0],
                 "-inf inner": [1.0, -math.inf, 2.0], "nan inner": [1.0, 1.5, math.nan, 2.0]}
        CASES = {label: (lambda v=v: continue_equilibrium(BRUSSELATOR, {"a": 1.0, "b": 1.0}, "b",
                                                          v, [1.0, 1.0]))
                 for label, v in GRIDS.items()}
        CASES["nan min_step"] = lambda: continue_equilibrium(
            BRUSSELATOR, {"a": 1.0, "b": 1.0}, "b", [1.0, 2.0], [1.0, 1.0], min_step=math.nan)
    """)
    expected = {"inf last": "values[2] = inf", "nan first": "values[0] = nan",
                "-inf inner": "values[1] = -inf", "nan inner": "values[2] = nan",
                "nan min_step": "min_step = nan"}
    for label, text in expected.items():
        kind, message = res[label]
        assert kind == "ValueError" and text in message, (label, kind, message)
        assert "monotone" not in message


def test_non_finite_parameters_and_arguments_get_messages_that_name_them():
    res = outcomes("""
        import math
        import numpy as np
        from dualspin.engine import (System, classify_equilibrium, continue_equilibrium,
                                     integrate, newton_equilibrium, sorted_eigenvalues)
        from systems import BRUSSELATOR, replace_parameter
        GROWTH = System(lambda x, p: p["a"] * x, lambda x, p: np.array([[p["a"]]]),
                        replace_parameter, ("x",), divergence=lambda x: abs(float(x[0])) - 10.0)
        nan = math.nan
        CASES = {
            "newton p": lambda: newton_equilibrium(BRUSSELATOR, {"a": nan, "b": 1.0}, [1.0, 1.0]),
            "newton x0": lambda: newton_equilibrium(BRUSSELATOR, {"a": 1.0, "b": 1.0}, [1.0, nan]),
            "newton xtol": lambda: newton_equilibrium(BRUSSELATOR, {"a": 1.0, "b": 1.0},
                                                      [1.0, 1.0], xtol=nan),
            "continue p": lambda: continue_equilibrium(BRUSSELATOR, {"a": nan, "b": 1.0}, "b",
                                                       [1.0, 1.5], [1.0, 1.0]),
            "integrate p": lambda: integrate(GROWTH, {"a": nan}, [1.0], 1.0, 0.1),
            "integrate rtol": lambda: integrate(GROWTH, {"a": 1.0}, [1.0], 1.0, 0.1, rtol=nan),
            "classify": lambda: classify_equilibrium([complex(nan, 1.0), -1.0]),
            "sorted": lambda: sorted_eigenvalues(np.array([[0.0, 1.0], [nan, 0.0]])),
        }
    """)
    expected = {"newton p": "parameter 'a' = nan", "newton x0": "component 1 (y) is nan",
                "newton xtol": "xtol = nan", "continue p": "parameter 'a' = nan",
                "integrate p": "parameter 'a' = nan", "integrate rtol": "rtol = nan",
                "classify": "eigenvalues[0] = (nan+1j)", "sorted": "jac[1, 0] = nan"}
    for label, text in expected.items():
        kind, message = res[label]
        assert kind == "ValueError" and text in message, (label, kind, message)
