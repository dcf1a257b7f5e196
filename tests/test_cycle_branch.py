"""The records of a branch of cycles: folds, stability changes and the stacked branch."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from bautin_cycles import bautin_cycle, bautin_problem, bautin_tangent
from dualspin.engine import cycle_branch
from dualspin.engine.cycle_arclength import arclength_step
from dualspin.engine.cycle_branch import assemble_branch, cycle_fold, stability_change
from dualspin.engine.shooting import PeriodicOrbit
from systems import BAUTIN

PROBLEM = bautin_problem()


def _orbit(parameter: float, nontrivial, amplitude: float = 1.0) -> PeriodicOrbit:
    """An orbit of the plane with the trivial multiplier 1 first and the others given."""
    mult = np.array([1.0, *nontrivial], dtype=complex)
    return PeriodicOrbit(parameter=parameter, x0=np.array([amplitude, 0.0]), period=2 * math.pi,
                         multipliers=mult, trivial_index=0,
                         stable=bool(np.all(np.abs(mult[1:]) < 1)),
                         amplitude=np.full(2, amplitude), monodromy=np.eye(2), residual=0.0,
                         system=BAUTIN, params={"mu": parameter})


def test_a_real_multiplier_through_plus_one_is_a_fold_interpolated_in_log_modulus():
    mu, kind = stability_change(_orbit(0.0, [0.5]), _orbit(1.0, [2.0]))
    assert kind == "fold" and mu == pytest.approx(0.5, rel=1e-14)   # log 0.5 = −log 2
    mu, kind = stability_change(_orbit(0.0, [0.5]), _orbit(1.0, [4.0]))
    assert mu == pytest.approx(1 / 3, rel=1e-14)


def test_through_minus_one_is_a_period_doubling_and_a_complex_pair_a_torus():
    assert stability_change(_orbit(0.0, [-0.9]), _orbit(1.0, [-1.1]))[1] == "period-doubling"
    inside, outside = 0.9 * cmath.exp(0.7j), 1.2 * cmath.exp(0.7j)
    pair_in, pair_out = [inside, inside.conjugate()], [outside, outside.conjugate()]
    mu, kind = stability_change(_orbit(2.0, pair_in), _orbit(3.0, pair_out))
    w = -math.log(0.9) / (math.log(1.2) - math.log(0.9))
    assert kind == "torus" and mu == pytest.approx(2.0 + w, rel=1e-14)


def test_no_stability_change_while_as_many_multipliers_lie_outside_the_circle():
    assert stability_change(_orbit(0.0, [0.5]), _orbit(1.0, [0.9])) is None
    assert stability_change(_orbit(0.0, [2.0]), _orbit(1.0, [3.0])) is None


def test_a_step_past_the_fold_gives_the_fold_and_a_step_before_it_none():
    v_k, t_k = bautin_cycle(0.45), bautin_tangent(0.45)
    step = arclength_step(PROBLEM, v_k, t_k, 0.15, -1.0)
    before = _orbit(0.45**2 - 0.45, [2.0])
    after = PROBLEM.orbit(step.correction.v, step.correction.flow, step.correction.params)
    fold = cycle_fold(PROBLEM, v_k, t_k, 0.15, step, before, after)
    assert fold.parameter == pytest.approx(-0.25, abs=1e-10)
    np.testing.assert_allclose(fold.amplitude, math.sqrt(0.5), rtol=1e-8)
    assert fold.period == pytest.approx(2 * math.pi, rel=1e-10)
    short = arclength_step(PROBLEM, bautin_cycle(0.2), bautin_tangent(0.2), 0.05, -1.0)
    assert cycle_fold(PROBLEM, bautin_cycle(0.2), bautin_tangent(0.2), 0.05, short, before, after) is None


def test_a_fold_that_cannot_be_located_is_taken_at_the_end_nearer_the_turning_point(monkeypatch):
    """μ decreasing into the fold (the tangent's μ-component < 0 before it): the fold is a
    minimum of μ, so of the two ends the one of smaller μ."""
    monkeypatch.setattr(cycle_branch, "locate_fold", lambda *args: None)
    v_k, t_k = bautin_cycle(0.45), bautin_tangent(0.45)
    step = arclength_step(PROBLEM, v_k, t_k, 0.15, -1.0)
    low, high = _orbit(-0.249, [1.01], 0.7), _orbit(-0.2, [0.9], 0.8)
    fold = cycle_fold(PROBLEM, v_k, t_k, 0.15, step, high, low)
    assert (fold.parameter, fold.period, fold.amplitude.tolist()) == (-0.249, 2 * math.pi,
                                                                      [0.7, 0.7])
    flipped = step._replace(tangent=-step.tangent)
    fold = cycle_fold(PROBLEM, v_k, -t_k, 0.15, flipped, high, low)
    assert fold.parameter == -0.2                                # μ increasing: the maximum


def test_the_branch_stacks_its_cycles_in_order_and_samples_each():
    orbits = [PROBLEM.orbit(v, *PROBLEM.residual(v, *PROBLEM.phase_reference(v))[2:])
              for v in (bautin_cycle(0.2), bautin_cycle(0.3))]
    br = assemble_branch(PROBLEM, None, orbits, [0.1, 0.2], [], [(0.1, "fold")],
                         ("steps", "reached steps = 2"))
    assert len(br) == 2 and br.name == "mu" and br.stop_reason == "steps"
    np.testing.assert_allclose(br.parameter, [0.2**2 - 0.2, 0.3**2 - 0.3], atol=1e-15)
    np.testing.assert_allclose(br.amplitude[:, 0], np.sqrt([0.2, 0.3]), rtol=1e-9)
    assert br.multipliers.shape == (2, 2) and br.state0.shape == (2, 2)
    assert not br.stable.any() and br.arclength.tolist() == [0.1, 0.2]
    t, x = br.sample(1, num=16)
    np.testing.assert_allclose(np.hypot(x[:, 0], x[:, 1]), math.sqrt(0.3), rtol=1e-8)
