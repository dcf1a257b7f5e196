"""Periodic orbits, Floquet multipliers and cycle continuation on systems with known answers."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate

from dualspin.engine import (ShootingError, System, continue_cycles_from_hopf, detect_hopf,
                             monodromy, periodic, refine_hopf, sample_orbit, shoot_periodic_orbit)
from dualspin.engine._dop853 import driver_key
from dualspin.engine.variational import (variational_parameters, variational_start,
                                         variational_system)
from dualspin.model import jacobian, rhs
from dualspin.model.classic import lorenz_hopf_r
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector, rocket_jacobian_compiled
from dualspin.studies.common import rocket_compiled_system, rocket_system
from isolated import outcomes
from systems import BAUTIN, BRUSSELATOR, LORENZ

ROCKET = rocket_system()
#: The rocket without its compiled counterpart: the SciPy fallback of the periodic analysis.
ROCKET_SCIPY = dataclasses.replace(ROCKET, compiled=None, jacobian_compiled=None, pack=None)


def _brusselator_divergence(x, p):
    X, Y = x[..., 0], x[..., 1]
    return -(p["b"] + 1.0) + 2.0 * X * Y - X * X


@pytest.fixture(scope="module")
def bautin_branch():
    h = refine_hopf(BAUTIN, {"mu": -0.1}, "mu", (-0.1, 0.1), [0.0, 0.0])
    return continue_cycles_from_hopf(BAUTIN, {"mu": 0.0}, h, steps=200, step_size=0.05,
                                     amplitude0=0.05, parameter_bounds=(-1.0, 0.5))


@pytest.mark.parametrize("a", [1.0, 2.0])
def test_brusselator_cycle_just_above_the_hopf_point(a):
    h = detect_hopf(BRUSSELATOR, {"a": a, "b": 0.5}, "b", np.linspace(0.5, 1 + a * a + 1, 31),
                    [a, 0.5 / a])[0]
    periods = []
    for delta in (1e-3, 1e-4):
        b = h.value + delta
        p = {"a": a, "b": b}
        guess = h.state + 2 * h.normal_form_radius(b) * h.eigenvector.real
        orbit = shoot_periodic_orbit(BRUSSELATOR, p, guess, h.period, parameter=b)
        assert orbit.stable and orbit.parameter == b
        assert orbit.residual < 1e-9
        periods.append(orbit.period)
        mult = orbit.multipliers
        assert abs(mult[orbit.trivial_index] - 1) < 1e-6
        # Liouville: det M = exp(∫ div f dt); in 2-D that fixes the non-trivial multiplier.
        t, x = orbit.sample(2000)
        flux = np.trapezoid(_brusselator_divergence(x, p), t)
        assert np.linalg.det(orbit.monodromy) == pytest.approx(math.exp(flux), rel=1e-6)
        assert orbit.nontrivial_multipliers[0].real == pytest.approx(math.exp(flux), rel=1e-6)
        # Amplitude growth ~ sqrt(b − b_H) as predicted by l1 and d Re λ/db.
        np.testing.assert_allclose(orbit.amplitude, h.predicted_amplitude(b), rtol=10 * delta)
    # T → 2π/a linearly in b − b_H.
    err = [abs(T - 2 * math.pi / a) for T in periods]
    assert err[1] < 2e-3 and err[1] == pytest.approx(err[0] / 10, rel=0.05)


def test_monodromy_of_the_bautin_cycles_matches_the_closed_form():
    for mu, sign in ((-0.2, +1), (-0.2, -1), (0.3, +1)):
        s = (1 + sign * math.sqrt(1 + 4 * mu)) / 2
        x0 = [math.sqrt(s), 0.0]
        xT, M = monodromy(BAUTIN, {"mu": mu}, x0, 2 * math.pi)
        np.testing.assert_allclose(xT, x0, atol=1e-9)
        mult = np.sort(np.linalg.eigvals(M).real)
        expected = np.sort([1.0, math.exp(2 * math.pi * 2 * s * (1 - 2 * s))])
        np.testing.assert_allclose(mult, expected, rtol=1e-7, atol=1e-12)


def test_shooting_reports_failure_where_no_cycle_exists():
    a, b = 1.0, 1.5  # below b_H = 2: the equilibrium is a stable focus, no cycle
    x_h = np.array([a, b / a])
    with pytest.raises(ShootingError):
        shoot_periodic_orbit(BRUSSELATOR, {"a": a, "b": b}, x_h + [0.05, 0.0], 2 * math.pi,
                             max_iter=15)
    with pytest.raises(ValueError, match="equilibrium"):
        shoot_periodic_orbit(BRUSSELATOR, {"a": a, "b": b}, x_h, 2 * math.pi)
    with pytest.raises(ValueError, match="T ="):
        shoot_periodic_orbit(BRUSSELATOR, {"a": a, "b": b}, x_h + 0.1, -1.0)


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


@pytest.fixture
def no_scipy_integration(monkeypatch):
    """Make any call of SciPy's solve_ivp an error: the compiled path must not use it."""
    def refuse(*args, **kwargs):
        raise AssertionError("solve_ivp called on a system with a compiled counterpart")

    monkeypatch.setattr(scipy.integrate, "solve_ivp", refuse)
    monkeypatch.setattr(periodic, "solve_ivp", refuse, raising=False)   # a name bound at import


@pytest.fixture(scope="module")
def rocket_hopf(fp1):
    return refine_hopf(ROCKET, fp1, "density", (0.25, 0.33), np.zeros(4))


def test_variational_system_is_the_model_s_and_keeps_an_on_disk_cache_key(fp1):
    """z = (x, vec Φ, y): x' = f, Φ' = J Φ, y' = J y + (f(p₊) − f(p₋))/(2h), against the
    NumPy model; built once per kernel pair, and tied to source files so that its driver
    can be loaded from Numba's cache in a later process."""
    ext = variational_system(rocket_compiled_system(), rocket_jacobian_compiled)
    assert variational_system(rocket_compiled_system(), rocket_jacobian_compiled) is ext
    assert driver_key(ext.rhs) is not None
    assert ext.dimension == 4 + 16 + 4 and ext.n_parameters == 3 * len(PARAMETER_NAMES) + 1
    rng = np.random.default_rng(3)
    p = fp1.replace(wy2=20.0, cm_alpha3=15.0, cm_q3=-4.0, density=0.4)
    h = 1e-4
    p_plus, p_minus = p.replace(density=0.4 + h), p.replace(density=0.4 - h)
    x = rng.uniform(-0.3, 0.3, 4) * [1, 1, 5, 5]
    phi, y = rng.normal(size=(4, 4)), rng.normal(size=4)
    z = np.concatenate([x, phi.ravel(), y])
    J = jacobian(x, p)
    for P, fmu in ((variational_parameters(parameter_vector(p), parameter_vector(p_plus),
                                           parameter_vector(p_minus), h),
                    (rhs(x, p_plus) - rhs(x, p_minus)) / (2 * h)),
                   (variational_parameters(parameter_vector(p)), np.zeros(4))):
        out = np.full(24, np.nan)
        ext.rhs(z, P, out)
        np.testing.assert_allclose(out[:4], rhs(x, p), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(out[4:20].reshape(4, 4), J @ phi, rtol=1e-12, atol=1e-11)
        np.testing.assert_allclose(out[20:], J @ y + fmu, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(variational_start(x), np.concatenate([x, np.eye(4).ravel(),
                                                                        np.zeros(4)]))


def test_rocket_flow_is_the_same_by_the_compiled_integrator_and_by_scipy(rocket_hopf, fp1,
                                                                         monkeypatch):
    """The state, monodromy, ∂φ_T/∂μ and dense samples near the rocket's Hopf cycle: the
    compiled path (which never calls solve_ivp) against SciPy's DOP853 on the NumPy model."""
    h = rocket_hopf
    p = fp1.replace(density=h.value)
    x0, T = h.state + 0.05 * h.eigenvector.real, h.period
    dmu = 1e-7
    param = (p.replace(density=h.value + dmu), p.replace(density=h.value - dmu), dmu)
    times = np.linspace(0.0, T, 33)
    results = {}
    for label, system in (("compiled", ROCKET), ("scipy", ROCKET_SCIPY)):
        with monkeypatch.context() as m:
            if label == "compiled":                             # a call would fail
                m.setattr(scipy.integrate, "solve_ivp", None)
                m.setattr(periodic, "solve_ivp", None, raising=False)
            xT, M = monodromy(system, p, x0, T)
            flow = periodic._flow(system, p, x0, T, param=param)
            _, xs = sample_orbit(system, p, x0, T, num=32)
            results[label] = xT, M, flow.dmu, xs, periodic._flow(system, p, x0, T, times=times)
    (xT, M, dmu_c, xs, fl), (xT_s, M_s, dmu_s, xs_s, fl_s) = results["compiled"], results["scipy"]
    scale = np.max(np.abs(x0))
    np.testing.assert_allclose(xT, xT_s, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(M, M_s, rtol=0, atol=1e-8 * np.max(np.abs(M_s)))
    np.testing.assert_allclose(dmu_c, dmu_s, rtol=0, atol=1e-7 * np.max(np.abs(dmu_s)))
    np.testing.assert_allclose(xs, xs_s, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(fl.saved, fl_s.saved, rtol=0, atol=1e-9 * scale)
    np.testing.assert_array_equal(fl.saved[-1], fl.xT)
    assert np.max(np.abs(dmu_c)) > 0


def test_rocket_cycles_from_the_hopf_point_obey_liouville(rocket_hopf, fp1,
                                                         no_scipy_integration):
    """Cycles continued from the rocket's Hopf point with the compiled integrator: the
    trivial multiplier is 1 and det M = exp(∫_0^T tr J dt) (Liouville)."""
    br = continue_cycles_from_hopf(ROCKET, fp1, rocket_hopf, steps=4, step_size=0.3,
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


def test_a_failed_compiled_integration_is_a_shooting_error(fp1, monkeypatch, no_scipy_integration):
    monkeypatch.setattr(periodic, "MAX_STEPS", 100)
    with pytest.raises(ShootingError, match=r"integration over T = 5 failed: the limit of 100 "
                                            r"steps reached at t = "):
        monodromy(ROCKET, fp1.replace(density=0.3), [1.5, 0.0, 0.0, 80.0], 5.0)


def test_the_compiled_counterpart_of_a_system_is_checked(fp1):
    base = dict(rhs=rhs, jacobian=jacobian, with_parameter=lambda p, n, v: p.replace(**{n: v}),
                state_names=ROCKET.state_names)
    with pytest.raises(ValueError, match="without System.pack"):
        System(**base, compiled=rocket_compiled_system(),
               jacobian_compiled=rocket_jacobian_compiled)
    with pytest.raises(ValueError, match="compiled.state_names"):
        System(**{**base, "state_names": ("a", "b", "c", "d")}, compiled=rocket_compiled_system(),
               jacobian_compiled=rocket_jacobian_compiled, pack=parameter_vector)
    with pytest.raises(TypeError, match="jacobian_compiled"):
        System(**base, compiled=rocket_compiled_system(), jacobian_compiled=jacobian,
               pack=parameter_vector)
    short = System(**base, compiled=rocket_compiled_system(),
                   jacobian_compiled=rocket_jacobian_compiled,
                   pack=lambda p: parameter_vector(p)[:-1])
    with pytest.raises(ValueError, match=r"System.pack\(p\) has shape"):
        monodromy(short, fp1, [0.01, 0.0, 0.0, 0.0], 0.3)


def test_scipy_integrate_is_imported_only_for_the_fallback():
    """The compiled path is the rule for the rocket: periodic.py loads SciPy's integrators
    only inside the fallback, not when it is imported."""
    tree = ast.parse(Path(periodic.__file__).read_text())
    top = [node for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in top if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.startswith("scipy.integrate")], names
