"""Cycles continued from a Hopf point, on systems whose cycles are known."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bautin_cycles import bautin_problem
from compiled_path import refuse_scipy_integration
from dualspin.engine import continue_cycles_from_hopf, cycle_continuation, refine_hopf
from dualspin.engine.cycle_arclength import CorrectorFailure
from dualspin.engine.cycle_continuation import first_cycle, first_cycle_parameters, hopf_start
from dualspin.engine.shooting import ShootingError
from dualspin.model import jacobian
from dualspin.model.classic import lorenz_hopf_r
from dualspin.studies.common import rocket_system
from isolated import outcomes
from systems import BAUTIN, LORENZ

ROCKET = rocket_system()


@pytest.fixture(scope="module")
def bautin_hopf():
    return refine_hopf(BAUTIN, {"mu": -0.1}, "mu", (-0.1, 0.1), [0.0, 0.0])


@pytest.fixture(scope="module")
def bautin_branch(bautin_hopf):
    return continue_cycles_from_hopf(BAUTIN, {"mu": 0.0}, bautin_hopf, steps=200, step_size=0.05,
                                     amplitude0=0.05, parameter_bounds=(-1.0, 0.5))


def test_continuation_passes_the_fold_of_cycles(bautin_branch):
    br = bautin_branch
    assert len(br.folds) == 1
    fold = br.folds[0]
    assert fold.parameter == pytest.approx(-0.25, abs=1e-5)
    np.testing.assert_allclose(fold.amplitude, math.sqrt(0.5), rtol=1e-5)
    assert fold.period == pytest.approx(2 * math.pi, rel=1e-8)
    # Inner (unstable) branch from the Hopf point down to the fold, outer (stable) beyond.
    k = int(np.argmin(br.parameter))
    assert np.all(np.diff(br.parameter[:k + 1]) < 0) and np.all(np.diff(br.parameter[k:]) > 0)
    assert not br.stable[:k].any() and br.stable[k + 1:].all()
    r2 = br.amplitude[:, 0] ** 2
    root = np.sqrt(1 + 4 * br.parameter)
    expected = np.where(br.stable, (1 + root) / 2, (1 - root) / 2)
    np.testing.assert_allclose(r2, expected, atol=1e-7)
    np.testing.assert_allclose(br.period, 2 * math.pi, rtol=1e-8)
    nontrivial = np.array([np.delete(m, np.argmin(np.abs(m - 1))) for m in br.multipliers])[:, 0]
    np.testing.assert_allclose(nontrivial.real, np.exp(4 * math.pi * r2 * (1 - 2 * r2)),
                               rtol=1e-6, atol=1e-9)
    assert br.stop_reason == "parameter_bounds" and br.parameter[-1] <= 0.5
    assert [kind for _, kind in br.stability_changes] == ["fold"]
    assert br.stability_changes[0][0] == pytest.approx(-0.25, abs=0.02)


def test_first_cycle_agrees_with_the_normal_form(bautin_branch):
    h = bautin_branch.hopf
    assert h.criticality == "subcritical"
    # First cycle: amplitude0·|q_i| with μ ≈ −r² (normal-form prediction μ = −ω l1 ρ²/β').
    np.testing.assert_allclose(bautin_branch.amplitude[0], 0.05 / math.sqrt(2), rtol=1e-6)
    assert bautin_branch.parameter[0] == pytest.approx(-0.05**2 / 2, rel=2e-3)
    t, x = bautin_branch.sample(0, num=64)
    np.testing.assert_allclose(np.hypot(x[:, 0], x[:, 1]), 0.05 / math.sqrt(2), rtol=1e-8)


def test_lorenz_unstable_cycles_towards_the_homoclinic_orbit():
    sigma, b = 10.0, 8.0 / 3.0
    p = {"sigma": sigma, "r": 24.0, "b": b}
    x0 = [math.sqrt(b * 23.0), math.sqrt(b * 23.0), 23.0]
    h = refine_hopf(LORENZ, p, "r", (24.0, 25.0), x0)
    assert h.value == pytest.approx(lorenz_hopf_r(sigma, b), rel=1e-9)
    br = continue_cycles_from_hopf(LORENZ, p, h, steps=100, step_size=0.1, amplitude0=0.1,
                                   parameter_bounds=(10.0, 30.0), max_period=1.5)
    assert br.stop_reason == "period" and "max_period" in br.stop_message
    assert br.period[-1] > 1.5 and 13.926 < br.parameter[-1] < 16.0
    # The cycles are born below r_H (subcritical) and exist down towards the homoclinic value.
    assert np.all(br.parameter < h.value)
    assert np.all(np.diff(br.parameter) < 0) and np.all(np.diff(br.period) > 0)
    assert not br.stable.any()
    assert np.all(np.abs(br.multipliers[:, 0]) > 1.0)
    assert br.folds == [] and br.stability_changes == []
    # The smallest cycle matches the normal form to leading order (checks the size of l1).
    np.testing.assert_allclose(br.amplitude[0], h.predicted_amplitude(br.parameter[0]), rtol=0.05)


def test_non_finite_parameters_and_arguments_get_messages_that_name_them():
    """A NaN parameter was reported as 'x_guess is an equilibrium' by the shooting and made
    the monodromy integration run on without end; NaN limits of the cycle continuation were
    ignored.  Run in a subprocess with a time limit."""
    res = outcomes("""
        import math
        import numpy as np
        from dualspin.engine import (continue_cycles_from_hopf, floquet_multipliers, monodromy,
                                     refine_hopf, sample_orbit, shoot_periodic_orbit)
        from systems import BRUSSELATOR
        nan = math.nan
        bad = {"a": 1.0, "b": nan}
        good = {"a": 1.0, "b": 2.0}
        h = refine_hopf(BRUSSELATOR, {"a": 1.0, "b": 1.5}, "b", (1.5, 2.5), [1.0, 1.5])

        def cycles(**kw):
            return continue_cycles_from_hopf(BRUSSELATOR, good, h, steps=3, **kw)

        CASES = {
            "shoot p": lambda: shoot_periodic_orbit(BRUSSELATOR, bad, [1.1, 2.0], 6.0),
            "shoot x": lambda: shoot_periodic_orbit(BRUSSELATOR, good, [1.1, nan], 6.0),
            "shoot tol": lambda: shoot_periodic_orbit(BRUSSELATOR, good, [1.1, 2.0], 6.0, tol=nan),
            "monodromy p": lambda: monodromy(BRUSSELATOR, bad, [1.1, 2.0], 6.0),
            "monodromy T": lambda: monodromy(BRUSSELATOR, good, [1.1, 2.0], math.inf),
            "sample p": lambda: sample_orbit(BRUSSELATOR, bad, [1.1, 2.0], 6.0),
            "floquet": lambda: floquet_multipliers(np.array([[1.0, nan], [0.0, 1.0]])),
            "bounds": lambda: cycles(parameter_bounds=(nan, 3.0)),
            "max_period": lambda: cycles(max_period=nan),
            "max_amplitude": lambda: cycles(max_amplitude=nan),
            "min_step": lambda: cycles(min_step=nan),
            "tol": lambda: cycles(tol=nan),
            "max_turn_deg": lambda: cycles(max_turn_deg=nan),
            "trivial_tol": lambda: cycles(trivial_tol=nan),
            "cycles p": lambda: continue_cycles_from_hopf(BRUSSELATOR, {"a": nan, "b": 2.0}, h,
                                                          steps=3),
        }
    """)
    expected = {"shoot p": "parameter 'b' = nan", "shoot x": "component 1 (y) is nan",
                "shoot tol": "tol = nan", "monodromy p": "parameter 'b' = nan",
                "monodromy T": "T = inf", "sample p": "parameter 'b' = nan",
                "floquet": "non-finite entries", "bounds": "parameter_bounds = (nan, 3.0)",
                "max_period": "max_period = nan", "max_amplitude": "max_amplitude = nan",
                "min_step": "min_step = nan", "tol": "tol = nan",
                "max_turn_deg": "max_turn_deg = nan", "trivial_tol": "trivial_tol = nan",
                "cycles p": "parameter 'a' = nan"}
    for label, text in expected.items():
        kind, message = res[label]
        assert kind == "ValueError" and text in message, (label, kind, message)
        assert "is an equilibrium" not in message


def test_rocket_cycles_from_the_hopf_point_obey_liouville(fp1, monkeypatch):
    """Cycles continued from the rocket's Hopf point with the compiled integrator: the
    trivial multiplier is 1 and det M = exp(∫_0^T tr J dt) (Liouville)."""
    refuse_scipy_integration(monkeypatch)
    hopf = refine_hopf(ROCKET, fp1, "density", (0.25, 0.33), np.zeros(4))
    br = continue_cycles_from_hopf(ROCKET, fp1, hopf, steps=4, step_size=0.3,
                                   max_step=2.0, parameter_bounds=(0.1, 1.2), state_scale=0.6,
                                   parameter_scale=0.1)
    assert len(br) == 4
    for k in range(len(br)):
        mult = br.multipliers[k]
        assert np.min(np.abs(mult - 1.0)) < 1e-6
        p = fp1.replace(density=float(br.parameter[k]))
        t, x = br.sample(k, num=4000)
        flux = np.trapezoid(np.trace(jacobian(x, p), axis1=-2, axis2=-1), t)
        assert np.prod(mult).real == pytest.approx(math.exp(flux), rel=1e-6)
        np.testing.assert_allclose(x[-1], x[0], atol=1e-8)
    assert np.all(br.amplitude[:, 0] > 0)


def test_the_first_cycle_is_tried_at_the_normal_form_parameter_first(bautin_hopf):
    """Subcritical (l1 = 2, ω = 1, dRe λ/dμ = 1): μ_nf = μ_H − ω l1 ρ²/(dRe λ/dμ) = −2ρ²,
    then μ_H and the mirror 2μ_H − μ_nf; a degenerate point has only μ_H to offer."""
    h = bautin_hopf
    mu_nf, mu_h, mirror = first_cycle_parameters(h, h.value, 0.025)
    assert mu_nf == pytest.approx(-2 * 0.025**2, rel=1e-6) and mu_h == h.value
    assert mirror == 2 * h.value - mu_nf
    assert first_cycle_parameters(dataclasses.replace(h, criticality="degenerate"), h.value,
                                  0.025) == [h.value]


def test_the_first_cycle_has_the_amplitude_asked_for_on_the_hopf_eigenvector(bautin_hopf):
    h = bautin_hopf
    start = hopf_start(BAUTIN, {"mu": 0.0}, h)
    first = first_cycle(bautin_problem(), start, 0.05, [0.0])
    r = 0.05 / math.sqrt(2)                          # amplitude0·|q_i|, ‖q‖ = 1
    np.testing.assert_allclose(first.orbit.amplitude, r, rtol=1e-6)
    assert first.orbit.parameter == pytest.approx(r**4 - r**2, abs=1e-9)   # on μ = s² − s
    assert np.linalg.norm(first.tangent) == pytest.approx(1.0) and first.arclength > 0
    with pytest.raises(ShootingError, match=r"no cycle of amplitude 0.05 near the Hopf point "
                                            r"mu = .*mu = 0.3: .*; mu = -0.3: "):
        first_cycle(bautin_problem(max_newton=1), start, 0.05, [0.3, -0.3])


def test_a_step_that_keeps_failing_is_halved_down_to_min_step(bautin_hopf, monkeypatch):
    """Every step after the first cycle fails: it is retried at half the arclength until
    the next would fall below min_step, and the branch ends there."""
    tried = []

    def failing(problem, v_k, t_k, h, cos_turn):
        tried.append(h)
        raise CorrectorFailure("no cycle here")

    monkeypatch.setattr(cycle_continuation, "arclength_step", failing)
    br = continue_cycles_from_hopf(BAUTIN, {"mu": 0.0}, bautin_hopf, steps=10, step_size=0.05,
                                   amplitude0=0.05, min_step=0.05 / 8)
    assert tried == [0.05, 0.025, 0.0125, 0.00625]
    assert len(br) == 1 and br.stop_reason == "shooting_failed"
    assert br.stop_message.startswith("step fell below min_step = 0.00625 at mu = ")
    assert br.stop_message.endswith(": no cycle here")


def test_the_branch_stops_at_the_first_cycle_beyond_max_amplitude(bautin_hopf):
    br = continue_cycles_from_hopf(BAUTIN, {"mu": 0.0}, bautin_hopf, steps=200, step_size=0.05,
                                   amplitude0=0.05, parameter_bounds=(-1.0, 0.5),
                                   max_amplitude=0.6)
    assert br.stop_reason == "amplitude" and "exceeds [0.6, 0.6]" in br.stop_message
    assert np.all(br.amplitude[:-1] <= 0.6) and np.any(br.amplitude[-1] > 0.6)
    np.testing.assert_allclose(br.parameter, br.amplitude[:, 0]**4 - br.amplitude[:, 0]**2,
                               atol=1e-7)
