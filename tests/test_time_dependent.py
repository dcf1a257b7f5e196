"""Right-hand sides that depend on time, x' = f(t, x, p): the batched integrator against
closed forms, and an autonomous system written as a time-dependent one unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from dualspin import case_inputs
from dualspin.engine.batch import CompiledSystem, integrate_batch
from dualspin.engine.variational import variational_system
from dualspin.model.compiled import (PARAMETER_NAMES, parameter_vector,
                                     rocket_divergence_compiled, rocket_jacobian_compiled,
                                     rocket_rhs_compiled)
from dualspin.studies.common import rocket_compiled_system


@njit
def forced_oscillator(t, x, p, out):
    """x'' + 2ζω x' + ω² x = F cos(Ω t), p = (ω, ζ, F, Ω)."""
    omega, zeta, force, drive = p[0], p[1], p[2], p[3]
    out[0] = x[1]
    out[1] = -2.0 * zeta * omega * x[1] - omega * omega * x[0] + force * math.cos(drive * t)


@njit
def ramp(t, x, p, out):
    """x' = p0 t² + p1 sin(t): x(t) = x0 + p0 t³/3 + p1 (1 − cos t)."""
    out[0] = p[0] * t * t + p[1] * math.sin(t)


def _oscillator_response(t, omega, zeta, force, drive, x0, v0):
    """Closed form of the forced, underdamped oscillator from (x0, v0) at t = 0."""
    amplitude = force / math.hypot(omega ** 2 - drive ** 2, 2 * zeta * omega * drive)
    lag = math.atan2(2 * zeta * omega * drive, omega ** 2 - drive ** 2)
    damped = omega * math.sqrt(1 - zeta ** 2)
    xp0 = amplitude * math.cos(-lag)
    vp0 = -amplitude * drive * math.sin(-lag)
    a = x0 - xp0
    b = (v0 - vp0 + zeta * omega * a) / damped
    decay = np.exp(-zeta * omega * t)
    return (amplitude * np.cos(drive * t - lag)
            + decay * (a * np.cos(damped * t) + b * np.sin(damped * t)))


def test_a_forced_oscillator_follows_its_closed_form():
    system = CompiledSystem(rhs=forced_oscillator, state_names=("x", "v"),
                            parameter_names=("omega", "zeta", "force", "drive"),
                            time_dependent=True)
    params = np.array([[2.0, 0.05, 1.0, 1.3], [2.0, 0.2, 0.5, 2.0], [3.0, 0.01, 2.0, 0.7]])
    x0 = np.array([[0.0, 0.0], [0.3, -0.1], [-0.2, 0.4]])
    times = np.linspace(0.0, 20.0, 401)
    sol = integrate_batch(system, params, x0, 20.0, save_times=times)
    assert np.all(sol.status == 0)
    for k in range(3):
        exact = _oscillator_response(times, *params[k], *x0[k])
        np.testing.assert_allclose(sol.saved[k, :, 0], exact, rtol=0, atol=1e-8)


def test_the_stages_see_their_own_times():
    """A polynomial and a sine in t alone: the solution is exact to the tolerance, which
    it would not be with the stages evaluated at the start of the step."""
    system = CompiledSystem(rhs=ramp, state_names=("x",), parameter_names=("a", "b"),
                            time_dependent=True)
    sol = integrate_batch(system, np.array([[0.3, 2.0]]), np.array([[1.0]]), 10.0,
                          save_times=np.array([2.5, 10.0]))
    t = np.array([2.5, 10.0])
    np.testing.assert_allclose(sol.saved[0, :, 0], 1.0 + 0.1 * t ** 3 + 2.0 * (1 - np.cos(t)),
                               rtol=1e-10)


@njit
def rocket_with_time(t, x, p, out):
    rocket_rhs_compiled(x, p, out)


def test_a_steady_wind_as_a_time_dependent_system_gives_today_s_results(config):
    """The rocket written as f(t, x, p) that ignores t: the same trajectories, samples
    and divergence times as the autonomous driver, bit for bit."""
    steady = rocket_compiled_system()
    timed = CompiledSystem(rhs=rocket_with_time, state_names=steady.state_names,
                           parameter_names=steady.parameter_names,
                           divergence=rocket_divergence_compiled,
                           divergence_lipschitz=steady.divergence_lipschitz,
                           time_dependent=True)
    p = parameter_vector(case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0),
                         math.radians(60.0))
    params = np.repeat(p[None], 5, 0)
    params[:, PARAMETER_NAMES.index("wy2")] = [0.0, 20.0, 40.0, 55.0, 70.0]
    x0 = np.repeat(case_inputs.initial_state(config)[None], 5, 0)
    a = integrate_batch(steady, params, x0, 14.0, sample_interval=0.1)
    b = integrate_batch(timed, params, x0, 14.0, sample_interval=0.1)
    assert 1 in a.status and 0 in a.status           # bounded and divergent runs both
    for name in ("status", "final_time", "final_state", "samples", "n_steps"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_periodic_orbits_need_an_autonomous_system():
    system = CompiledSystem(rhs=rocket_with_time, state_names=("a", "b", "c", "d"),
                            parameter_names=PARAMETER_NAMES, time_dependent=True)
    with pytest.raises(ValueError, match="depends on time"):
        variational_system(system, rocket_jacobian_compiled)
