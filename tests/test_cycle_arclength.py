"""Pseudo-arclength steps on the Bautin normal form, whose cycles are known in closed form
(:mod:`bautin_cycles`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bautin_cycles import SCALE, bautin_cycle, bautin_problem, bautin_tangent
from dualspin.engine.cycle_arclength import (GROWTH_ITERATIONS, CorrectorFailure, adapt_step,
                                             arclength_step, correct, locate_fold, predict,
                                             tangent)

def _assert_on_branch(v: np.ndarray) -> float:
    """Assert that v is a Bautin cycle; return its r²."""
    x, y, T, mu = v * SCALE
    s = x * x
    assert y == pytest.approx(0.0, abs=1e-10) and T == pytest.approx(2 * math.pi, rel=1e-9)
    assert mu == pytest.approx(s * s - s, abs=1e-9)
    return s


def test_residual_vanishes_on_a_cycle_and_its_jacobian_has_the_tangent_as_kernel():
    problem = bautin_problem()
    v = bautin_cycle(0.3)
    x_ref, f_ref = problem.phase_reference(v)
    np.testing.assert_allclose(x_ref, [math.sqrt(0.3), 0.0], rtol=1e-15)
    np.testing.assert_allclose(f_ref, [0.0, 1.0], atol=1e-15)
    R, G, flow, params = problem.residual(v, x_ref, f_ref)
    assert np.max(np.abs(R)) < 1e-10 and params == {"mu": 0.3**2 - 0.3}
    assert G.shape == (3, 4) and np.max(np.abs(G @ bautin_tangent(0.3))) < 1e-9
    orbit = problem.orbit(v, flow, params)
    np.testing.assert_allclose(orbit.amplitude, math.sqrt(0.3), rtol=1e-10)
    assert abs(orbit.nontrivial_multipliers[0] - math.exp(4 * math.pi * 0.3 * 0.4)) < 1e-7
    assert problem.divergence_states(flow).shape == (65, 2)


def test_corrector_converges_to_the_closed_form_cycle_at_the_arclength_asked_for():
    problem = bautin_problem()
    v_k, t_k = bautin_cycle(0.3), bautin_tangent(0.3)
    x_ref, f_ref = problem.phase_reference(v_k)
    v_pred = predict(v_k, t_k, 0.05)
    np.testing.assert_array_equal(v_pred, v_k + 0.05 * t_k)
    c = correct(problem, v_pred, v_k, t_k, 0.05, x_ref, f_ref)
    s = _assert_on_branch(c.v)
    assert 0.3 < s < 0.4 and 1 <= c.iterations <= 4
    assert t_k @ (c.v - v_k) == pytest.approx(0.05, abs=1e-9)
    assert c.params == {"mu": pytest.approx(s * s - s, abs=1e-9)}


def test_corrector_failures_are_reported_as_such():
    problem = bautin_problem(max_newton=1)
    v_k, t_k = bautin_cycle(0.3), bautin_tangent(0.3)
    x_ref, f_ref = problem.phase_reference(v_k)
    with pytest.raises(CorrectorFailure, match="did not converge in 1 iterations"):
        correct(problem, predict(v_k, t_k, 0.2), v_k, t_k, 0.2, x_ref, f_ref)
    bad = v_k.copy()
    bad[2] = -1.0
    with pytest.raises(CorrectorFailure, match="non-admissible iterate"):
        correct(problem, bad, v_k, t_k, 0.0, x_ref, f_ref)


def test_tangent_is_the_kernel_oriented_as_the_previous_one():
    problem = bautin_problem()
    v = bautin_cycle(0.6)
    _, G, _, _ = problem.residual(v, *problem.phase_reference(v))
    t = tangent(G, bautin_tangent(0.55))
    np.testing.assert_allclose(t, bautin_tangent(0.6), atol=1e-9)
    np.testing.assert_allclose(tangent(G, -bautin_tangent(0.55)), -t, atol=1e-14)
    assert np.linalg.norm(t) == pytest.approx(1.0, rel=1e-15)


def test_an_arclength_step_stays_on_the_branch_and_refuses_a_turn_beyond_the_limit():
    problem = bautin_problem()
    v_k, t_k = bautin_cycle(0.2), bautin_tangent(0.2)
    step = arclength_step(problem, v_k, t_k, 0.1, math.cos(math.radians(25.0)))
    s = _assert_on_branch(step.correction.v)
    np.testing.assert_allclose(step.tangent, bautin_tangent(s), atol=1e-8)
    np.testing.assert_allclose(step.x_ref, [math.sqrt(0.2), 0.0], rtol=1e-15)
    turn = math.degrees(math.acos(step.tangent @ t_k))
    assert 0.5 < turn < 25.0
    with pytest.raises(CorrectorFailure, match="tangent turned by"):
        arclength_step(problem, v_k, t_k, 0.1, math.cos(math.radians(turn / 2)))


def test_step_control_halves_after_a_failure_and_grows_after_a_quick_corrector():
    assert adapt_step(0.1, None, 1e-3, 0.4) == 0.05
    assert adapt_step(0.0015, None, 1e-3, 0.4) is None        # 0.00075 < min_step
    assert adapt_step(0.002, None, 1e-3, 0.4) == 0.001          # min_step itself is allowed
    assert adapt_step(0.1, GROWTH_ITERATIONS, 1e-3, 0.4) == pytest.approx(0.15)
    assert adapt_step(0.1, 1, 1e-3, 0.12) == 0.12               # capped at max_step
    assert adapt_step(0.1, GROWTH_ITERATIONS + 1, 1e-3, 0.4) == 0.1


def test_the_fold_of_the_bautin_cycles_is_located_inside_the_step_that_passes_it():
    problem = bautin_problem()
    v_k, t_k = bautin_cycle(0.45), bautin_tangent(0.45)
    step = arclength_step(problem, v_k, t_k, 0.15, -1.0)
    assert t_k[-1] < 0 < step.tangent[-1]                        # μ turned back
    fold = locate_fold(problem, v_k, t_k, 0.15, step.x_ref, step.f_ref, t_k[-1],
                       step.tangent[-1])
    assert fold.parameter == pytest.approx(-0.25, abs=1e-10)
    np.testing.assert_allclose(fold.amplitude, math.sqrt(0.5), rtol=1e-8)
    assert fold.period == pytest.approx(2 * math.pi, rel=1e-10)
    # No sign change of the tangent's μ-component: Brent's method has no bracket.
    assert locate_fold(problem, v_k, t_k, 0.15, step.x_ref, step.f_ref, t_k[-1], t_k[-1]) is None
