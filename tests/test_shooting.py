"""Shooting, monodromy and Floquet multipliers on systems with known answers."""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate

from compiled_path import refuse_scipy_integration
from dualspin.engine import (ShootingError, System, detect_hopf, monodromy, refine_hopf,
                             sample_orbit, shoot_periodic_orbit, shooting)
from dualspin.engine._dop853 import driver_key
from dualspin.engine.shooting import (AMPLITUDE_SAMPLES, describe_orbit, orbit_amplitude,
                                      period_grid, variational_flow)
from dualspin.engine.variational import (variational_parameters, variational_start,
                                         variational_system)
from dualspin.model import jacobian, rhs
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector, rocket_jacobian_compiled
from dualspin.studies.common import rocket_autonomous_system, rocket_compiled_system, rocket_system
from systems import BAUTIN, BRUSSELATOR

ROCKET = rocket_system()
#: The rocket without its compiled counterpart: the SciPy fallback of the periodic analysis.
ROCKET_SCIPY = dataclasses.replace(ROCKET, compiled=None, jacobian_compiled=None, pack=None)


def _brusselator_divergence(x, p):
    X, Y = x[..., 0], x[..., 1]
    return -(p["b"] + 1.0) + 2.0 * X * Y - X * X


def _bautin_cycle(s: float) -> np.ndarray:
    """The point (sqrt(s), 0) of the Bautin cycle r² = s, which lies at μ = s² − s."""
    return np.array([math.sqrt(s), 0.0])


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


def test_period_grid_spans_one_period_in_equal_steps():
    t = period_grid(2.5, 8)
    assert t.shape == (9,) and t[0] == 0.0 and t[-1] == 2.5
    np.testing.assert_allclose(np.diff(t), 2.5 / 8, rtol=1e-14)


@pytest.mark.parametrize("num", [16, 32, 64, 128])
def test_orbit_amplitude_refines_the_extrema_to_fourth_order(num):
    """A cosine of amplitude A whose extrema fall midway between samples (offset δ = h/2,
    h = 2π/num): the parabola's vertex is cos δ + sin²δ cos²(h/2)/(2 cos δ) =
    A(1 − 3h⁴/128 + O(h⁶)), where the largest sample is off by A h²/8."""
    A, h = 1.3, 2 * math.pi / num
    t = np.linspace(0.0, 1.0, num + 1)
    x = np.stack([A * np.cos(2 * math.pi * t - math.pi / num), np.full(num + 1, 0.7)], axis=-1)
    amp = orbit_amplitude(x)
    assert amp[0] - A == pytest.approx(-3 * A * h**4 / 128, rel=4 * h**2 / 10)
    assert amp[1] == 0.0                           # a constant component: no parabola


def test_describe_orbit_tells_the_trivial_multiplier_by_the_flow_direction():
    """On the Bautin cycle r² = s the flow at (√s, 0) is (0, √s): of a monodromy whose
    multiplier along e1 is nearer 1 than the one along e2 = f, the trivial one is e2's."""
    s = 0.7
    x0 = _bautin_cycle(s)
    p = {"mu": s * s - s}
    M = np.diag([1.0 - 1e-9, 1.0 - 1e-3])
    t = period_grid(2 * math.pi, AMPLITUDE_SAMPLES)
    xs = math.sqrt(s) * np.stack([np.cos(t), np.sin(t)], axis=-1)
    xT = x0 + [0.0, 3e-10]
    orbit = describe_orbit(BAUTIN, p, x0, 2 * math.pi, M, xs, xT, 0.25)
    assert orbit.multipliers[orbit.trivial_index] == pytest.approx(1.0 - 1e-3)
    assert orbit.nontrivial_multipliers == pytest.approx([1.0 - 1e-9])
    assert orbit.stable and orbit.parameter == 0.25 and orbit.period == 2 * math.pi
    assert orbit.residual == pytest.approx(3e-10, rel=1e-6)
    np.testing.assert_allclose(orbit.amplitude, math.sqrt(s), rtol=1e-9)
    unstable = describe_orbit(BAUTIN, p, x0, 2 * math.pi, np.diag([1.5, 1.0]), xs, xT, 0.25)
    assert unstable.trivial_index == 1 and not unstable.stable


def test_variational_flow_gives_the_derivatives_of_the_flow():
    """∂φ_T/∂x0 and ∂φ_T/∂μ against central differences of the flow, on the SciPy path;
    the saved states end at φ_T(x0), and without the variational equations M is None."""
    s, T, eps = 0.3, 5.0, 1e-5
    x0, mu, dmu = _bautin_cycle(s) + [0.05, -0.02], 0.1, 1e-6
    p = {"mu": mu}
    param = ({"mu": mu + dmu}, {"mu": mu - dmu}, dmu)
    fl = variational_flow(BAUTIN, p, x0, T, param=param, times=[0.0, 2.0, T])

    def end(x, m):
        return variational_flow(BAUTIN, {"mu": m}, x, T, variational=False).xT

    M_fd = np.column_stack([(end(x0 + e, mu) - end(x0 - e, mu)) / (2 * eps)
                            for e in np.eye(2) * eps])
    np.testing.assert_allclose(fl.M, M_fd, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(fl.dmu, (end(x0, mu + eps) - end(x0, mu - eps)) / (2 * eps),
                               rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(fl.saved[0], x0)
    np.testing.assert_allclose(fl.saved[-1], fl.xT, atol=1e-12)
    plain = variational_flow(BAUTIN, p, x0, T, variational=False)
    assert plain.M is None and plain.dmu is None and plain.saved is None
    assert variational_flow(BAUTIN, p, x0, T).dmu is None


@pytest.fixture
def no_scipy_integration(monkeypatch):
    refuse_scipy_integration(monkeypatch)


@pytest.fixture(scope="module")
def rocket_hopf(fp1):
    return refine_hopf(ROCKET, fp1, "density", (0.25, 0.33), np.zeros(4))


def test_variational_system_is_the_model_s_and_keeps_an_on_disk_cache_key(fp1):
    """z = (x, vec Φ, y): x' = f, Φ' = J Φ, y' = J y + (f(p₊) − f(p₋))/(2h), against the
    NumPy model; built once per kernel pair, and tied to source files so that its driver
    can be loaded from Numba's cache in a later process."""
    ext = variational_system(rocket_autonomous_system(), rocket_jacobian_compiled)
    assert variational_system(rocket_autonomous_system(), rocket_jacobian_compiled) is ext
    with pytest.raises(ValueError, match="depends on time"):
        variational_system(rocket_compiled_system(), rocket_jacobian_compiled)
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
                m.setattr(shooting, "solve_ivp", None, raising=False)
            xT, M = monodromy(system, p, x0, T)
            flow = variational_flow(system, p, x0, T, param=param)
            _, xs = sample_orbit(system, p, x0, T, num=32)
            results[label] = xT, M, flow.dmu, xs, variational_flow(system, p, x0, T, times=times)
    (xT, M, dmu_c, xs, fl), (xT_s, M_s, dmu_s, xs_s, fl_s) = results["compiled"], results["scipy"]
    scale = np.max(np.abs(x0))
    np.testing.assert_allclose(xT, xT_s, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(M, M_s, rtol=0, atol=1e-8 * np.max(np.abs(M_s)))
    np.testing.assert_allclose(dmu_c, dmu_s, rtol=0, atol=1e-7 * np.max(np.abs(dmu_s)))
    np.testing.assert_allclose(xs, xs_s, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(fl.saved, fl_s.saved, rtol=0, atol=1e-9 * scale)
    np.testing.assert_array_equal(fl.saved[-1], fl.xT)
    assert np.max(np.abs(dmu_c)) > 0


def test_a_failed_compiled_integration_is_a_shooting_error(fp1, monkeypatch, no_scipy_integration):
    monkeypatch.setattr(shooting, "MAX_STEPS", 100)
    with pytest.raises(ShootingError, match=r"integration over T = 5 failed: the limit of 100 "
                                            r"steps reached at t = "):
        monodromy(ROCKET, fp1.replace(density=0.3), [1.5, 0.0, 0.0, 80.0], 5.0)


def test_the_compiled_counterpart_of_a_system_is_checked(fp1):
    base = dict(rhs=rhs, jacobian=jacobian, with_parameter=lambda p, n, v: p.replace(**{n: v}),
                state_names=ROCKET.state_names)
    with pytest.raises(ValueError, match="without System.pack"):
        System(**base, compiled=rocket_autonomous_system(),
               jacobian_compiled=rocket_jacobian_compiled)
    with pytest.raises(ValueError, match="its right-hand side depends on time"):
        System(**base, compiled=rocket_compiled_system(),
               jacobian_compiled=rocket_jacobian_compiled, pack=parameter_vector)
    with pytest.raises(ValueError, match="compiled.state_names"):
        System(**{**base, "state_names": ("a", "b", "c", "d")}, compiled=rocket_autonomous_system(),
               jacobian_compiled=rocket_jacobian_compiled, pack=parameter_vector)
    with pytest.raises(TypeError, match="jacobian_compiled"):
        System(**base, compiled=rocket_autonomous_system(), jacobian_compiled=jacobian,
               pack=parameter_vector)
    short = System(**base, compiled=rocket_autonomous_system(),
                   jacobian_compiled=rocket_jacobian_compiled,
                   pack=lambda p: parameter_vector(p)[:-1])
    with pytest.raises(ValueError, match=r"System.pack\(p\) has shape"):
        monodromy(short, fp1, [0.01, 0.0, 0.0, 0.0], 0.3)


@pytest.mark.parametrize("module", ["shooting", "cycle_arclength", "cycle_branch",
                                    "cycle_continuation"])
def test_scipy_integrate_is_imported_only_for_the_fallback(module):
    """The compiled path is the rule for the rocket: the periodic-orbit modules load SciPy's
    integrators only inside the fallback, not when they are imported."""
    path = Path(shooting.__file__).with_name(f"{module}.py")
    tree = ast.parse(path.read_text())
    top = [node for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in top if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in top if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.startswith("scipy.integrate")], names
    assert names                                   # the module was read

