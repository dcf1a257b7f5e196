"""The batched DOP853 integrator against SciPy and against closed-form solutions."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
from numba import njit
from scipy.integrate import solve_ivp

from dualspin.engine import BatchSolution, CompiledSystem, batch, integrate_batch
from dualspin.engine._dop853 import build_driver, driver_key
from dualspin.model.classic import (BRUSSELATOR_PARAMETERS, LORENZ_PARAMETERS, brusselator_rhs,
                                    brusselator_rhs_compiled, lorenz_rhs, lorenz_rhs_compiled)

LORENZ = CompiledSystem(lorenz_rhs_compiled, ("x", "y", "z"), LORENZ_PARAMETERS)
BRUSSELATOR = CompiledSystem(brusselator_rhs_compiled, ("x", "y"), BRUSSELATOR_PARAMETERS)


# Two decoupled problems with closed-form solutions in one system, so that the tests
# compile one kernel with both a divergence bound and a section:
#   x'' = −ω²x as x' = v, v' = −ω²x:  x = x0 cos ωt + (v0/ω) sin ωt, watched by s = x;
#   u' = a u + c u² (Bernoulli):       u = a u0 e^{at} / (a + c u0 (1 − e^{at})),
#   divergent once u > X, and with a NaN right-hand side once u ≥ L.
@njit
def pair_rhs(x, p, out):
    out[0] = x[1]
    out[1] = -p[0] * p[0] * x[0]
    if x[2] < p[4]:
        out[2] = p[1] * x[2] + p[2] * x[2] * x[2]
    else:
        out[2] = np.nan


@njit
def u_above_bound(x, p):
    return x[2] - p[3]


@njit
def position(x, p):
    return x[0]


PAIR = CompiledSystem(pair_rhs, ("x", "v", "u"), ("omega", "a", "c", "X", "L"),
                      divergence=u_above_bound)
FAR = 1e300   # a bound or limit that is never reached


def _scipy(rhs, p, x0, t_end, t_eval, rtol=1e-12, atol=1e-14):
    return solve_ivp(lambda _t, x: rhs(x, p), (0.0, t_end), x0, method="DOP853", t_eval=t_eval,
                     rtol=rtol, atol=atol)


# -- agreement with SciPy ------------------------------------------------------------------
def test_lorenz_matches_scipy():
    x0 = np.array([[1.0, 1.0, 1.0], [-3.0, 2.0, 20.0], [0.5, -0.5, 10.0]])
    r = np.array([28.0, 24.0, 15.0])
    params = np.column_stack([np.full(3, 10.0), r, np.full(3, 8.0 / 3.0)])
    sol = integrate_batch(LORENZ, params, x0, 2.0, sample_interval=0.05)
    assert isinstance(sol, BatchSolution)
    assert np.all(sol.status == 0) and not np.any(sol.diverged)
    np.testing.assert_allclose(sol.final_time, 2.0)
    for i in range(3):
        ref = _scipy(lorenz_rhs, dict(sigma=10.0, r=r[i], b=8.0 / 3.0), x0[i], 2.0,
                     sol.sample_time)
        np.testing.assert_allclose(sol.samples[i], ref.y.T, rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(sol.final_state[i], ref.y[:, -1], rtol=1e-8, atol=1e-8)


def test_same_tolerances_reproduce_scipy_steps():
    # Same method, controller and initial step: the same accepted steps and the
    # same answer up to rounding.
    p = dict(sigma=10.0, r=28.0, b=8.0 / 3.0)
    ref = solve_ivp(lambda _t, x: lorenz_rhs(x, p), (0.0, 1.0), [1.0, 1.0, 1.0],
                    method="DOP853", rtol=1e-9, atol=1e-12)
    sol = integrate_batch(LORENZ, [10.0, 28.0, 8.0 / 3.0], [1.0, 1.0, 1.0], 1.0, rtol=1e-9)
    assert abs(int(sol.n_steps[0]) - (ref.t.size - 1)) <= 1
    np.testing.assert_allclose(sol.final_state[0], ref.y[:, -1], rtol=1e-11, atol=1e-11)


def test_brusselator_matches_scipy():
    x0 = np.array([[1.0, 1.0], [0.5, 3.0]])
    params = np.array([[1.0, 3.0], [1.0, 1.5]])
    sol = integrate_batch(BRUSSELATOR, params, x0, 15.0, sample_interval=0.5)
    for i in range(2):
        ref = _scipy(brusselator_rhs, dict(a=params[i, 0], b=params[i, 1]), x0[i], 15.0,
                     sol.sample_time)
        np.testing.assert_allclose(sol.samples[i], ref.y.T, rtol=1e-8, atol=1e-8)
        np.testing.assert_allclose(sol.final_state[i], ref.y[:, -1], rtol=1e-8, atol=1e-8)


def test_per_trajectory_parameters_equal_separate_calls():
    b = np.linspace(1.5, 3.5, 7)
    params = np.column_stack([np.ones_like(b), b])
    batch = integrate_batch(BRUSSELATOR, params, [1.2, 2.0], 8.0, sample_interval=0.25,
                            chunk_size=3)
    for i, bi in enumerate(b):
        one = integrate_batch(BRUSSELATOR, [1.0, bi], [1.2, 2.0], 8.0, sample_interval=0.25)
        np.testing.assert_array_equal(batch.samples[i], one.samples[0])
        np.testing.assert_array_equal(batch.final_state[i], one.final_state[0])
        assert batch.n_steps[i] == one.n_steps[0]


def test_progress_is_reported_per_chunk():
    calls = []
    integrate_batch(BRUSSELATOR, [1.0, 2.0], np.ones((5, 2)), 0.5, chunk_size=2,
                    progress=lambda done, total: calls.append((done, total)))
    assert calls == [(2, 5), (4, 5), (5, 5)]


# -- closed-form solutions -----------------------------------------------------------------
def _params(omega=1.0, a=0.0, c=0.0, X=FAR, L=FAR):
    return np.stack(np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float))
                                          for v in (omega, a, c, X, L))), axis=-1)


def _states(x=1.0, v=0.0, u=0.0):
    return np.stack(np.broadcast_arrays(*(np.atleast_1d(np.asarray(w, dtype=float))
                                          for w in (x, v, u))), axis=-1)


def _run(params, x0, t_end, **kw):
    # Always with the section, so that every test uses the same compiled kernel.
    kw.setdefault("section", position)
    kw.setdefault("max_crossings", 1)
    return integrate_batch(PAIR, params, x0, t_end, **kw)


def test_bernoulli_equation_against_closed_form():
    a = np.array([-1.0, -0.5, 0.7, 1.0])
    c = np.array([0.0, 0.3, -0.4, -1.0])
    u0 = np.array([2.0, 1.0, 0.3, 0.1])
    sol = _run(_params(a=a, c=c), _states(u=u0), 5.0, sample_interval=0.1)
    t = sol.sample_time
    e = np.exp(a[:, None] * t)
    exact = a[:, None] * u0[:, None] * e / (a[:, None] + c[:, None] * u0[:, None] * (1.0 - e))
    np.testing.assert_allclose(sol.samples[:, :, 2], exact, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sol.samples[:, :, 0], np.broadcast_to(np.cos(t), exact.shape),
                               atol=1e-9)
    assert np.all(sol.status == 0)


def test_oscillator_against_closed_form_with_save_times():
    omega = np.array([1.0, 2.0, 0.5])
    x0 = _states(x=[1.0, 0.0, 0.3], v=[0.0, 1.0, -0.2])
    save = [1.5, 0.0, 0.7, 1.5, 3.0]          # any order, repeats allowed
    sol = _run(_params(omega=omega), x0, 3.0, save_times=save)
    np.testing.assert_array_equal(sol.save_time, save)
    t = np.asarray(save)[None, :]
    w = omega[:, None]
    exact_x = x0[:, :1] * np.cos(w * t) + x0[:, 1:2] / w * np.sin(w * t)
    exact_v = -x0[:, :1] * w * np.sin(w * t) + x0[:, 1:2] * np.cos(w * t)
    np.testing.assert_allclose(sol.saved[:, :, 0], exact_x, atol=1e-9)
    np.testing.assert_allclose(sol.saved[:, :, 1], exact_v, atol=1e-9)
    np.testing.assert_array_equal(sol.saved[:, 1], x0)   # t = 0 is the initial state


def test_sample_grid_starts_after_the_transient_and_ends_at_t_end():
    decay = _params(a=-1.0)
    sol = _run(decay, _states(u=1.0), 2.0, sample_interval=0.5, transient=0.25)
    np.testing.assert_allclose(sol.sample_time, [0.25, 0.75, 1.25, 1.75])
    np.testing.assert_allclose(sol.samples[0, :, 2], np.exp(-sol.sample_time), rtol=1e-9)
    sol = _run(decay, _states(u=1.0), 2.0, sample_interval=0.1)
    assert sol.sample_time.size == 21 and sol.sample_time[-1] == 2.0
    np.testing.assert_array_equal(sol.samples[0, -1], sol.final_state[0])
    none = _run(decay, _states(u=1.0), 2.0)
    assert none.sample_time.shape == (0,) and none.samples.shape == (1, 0, 3)


# -- stop events ---------------------------------------------------------------------------
def test_exponential_growth_crosses_the_bound_at_log_ratio():
    u0 = np.array([1.0, 0.5, 2.0])
    sol = _run(_params(a=1.0, X=10.0), _states(u=u0), 5.0, sample_interval=0.1)
    expected = np.log(10.0 / u0)
    np.testing.assert_array_equal(sol.status, 1)
    np.testing.assert_allclose(sol.t_diverged, expected, rtol=1e-9)
    np.testing.assert_allclose(sol.final_time, expected, rtol=1e-9)
    np.testing.assert_allclose(sol.final_state[:, 2], 10.0, rtol=1e-9)
    for i in range(3):
        before = sol.sample_time <= expected[i]
        np.testing.assert_allclose(sol.samples[i, before, 2],
                                   u0[i] * np.exp(sol.sample_time[before]), rtol=1e-9)
        assert np.all(np.isnan(sol.samples[i, ~before]))


def test_quadratic_blow_up_stops_at_the_bound_or_fails_at_the_singularity():
    T = 2.0
    sol = _run(_params(c=1.0, X=[1e6, FAR]), _states(u=1.0 / T), 5.0, save_times=[1.0, 4.0])
    # u = 1/(T − t) reaches X = 1e6 at T − 1e−6; without a bound the step underflows.
    assert sol.status[0] == 1
    assert sol.t_diverged[0] == pytest.approx(T - 1e-6, rel=1e-9)
    assert sol.final_state[0, 2] == pytest.approx(1e6, rel=1e-9)
    assert sol.status[1] == 2 and sol.diverged[1]
    assert sol.t_diverged[1] == pytest.approx(T, abs=1e-6)
    np.testing.assert_allclose(sol.saved[:, 0, 2], 1.0 / (T - 1.0), rtol=1e-9)
    assert np.all(np.isnan(sol.saved[:, 1]))


def test_non_finite_state_is_a_divergence_at_the_last_finite_step():
    # u = e^t; the right-hand side is NaN once u ≥ e, i.e. from t = 1 on.
    sol = _run(_params(a=1.0, L=math.e), _states(u=1.0), 3.0, sample_interval=0.5)
    assert sol.status[0] == 1
    t_stop = sol.final_time[0]
    assert sol.t_diverged[0] == t_stop == pytest.approx(1.0, abs=1e-6)
    assert np.all(np.isfinite(sol.final_state[0])) and sol.final_state[0, 2] <= math.e
    assert sol.final_state[0, 2] == pytest.approx(math.exp(t_stop), rel=1e-9)
    before = sol.sample_time <= t_stop
    np.testing.assert_allclose(sol.samples[0, before, 2], np.exp(sol.sample_time[before]),
                               rtol=1e-9)
    assert np.all(np.isnan(sol.samples[0, ~before])) and np.count_nonzero(~before) >= 4


def test_initial_state_beyond_the_bound_diverges_at_zero():
    sol = _run(_params(a=1.0, X=10.0), _states(u=[20.0, 1.0]), 1.0, sample_interval=0.5)
    assert sol.status.tolist() == [1, 0]
    assert sol.t_diverged[0] == 0.0 and np.isnan(sol.t_diverged[1])
    assert sol.final_state[0, 2] == 20.0
    assert sol.samples[0, 0, 2] == 20.0 and np.all(np.isnan(sol.samples[0, 1:]))


def test_max_steps_is_a_solver_failure():
    sol = integrate_batch(LORENZ, [10.0, 28.0, 8.0 / 3.0], [1.0, 1.0, 1.0], 10.0,
                          max_steps=20, sample_interval=1.0)
    assert sol.status[0] == 2
    assert sol.n_steps[0] + sol.n_rejected[0] == 20
    assert 0.0 < sol.final_time[0] < 10.0 and sol.t_diverged[0] == sol.final_time[0]
    assert np.all(np.isnan(sol.samples[0, sol.sample_time > sol.final_time[0]]))


# -- Poincaré section ----------------------------------------------------------------------
@pytest.mark.parametrize("direction, first", [(1, 1.5 * np.pi), (-1, 0.5 * np.pi),
                                              (0, 0.5 * np.pi)])
def test_section_crossings_of_the_harmonic_oscillator(direction, first):
    # x = cos t crosses 0 upwards at 3π/2 + 2πk and downwards at π/2 + 2πk.
    sol = _run(_params(), _states(), 20.0, section_direction=direction, max_crossings=10)
    step = np.pi if direction == 0 else 2.0 * np.pi
    expected = first + step * np.arange(10)
    expected = expected[expected <= 20.0]
    k = expected.size
    assert sol.n_crossings[0] == k
    np.testing.assert_allclose(sol.crossing_time[0, :k], expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sol.crossing_state[0, :k, 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(sol.crossing_state[0, :k, 1], -np.sin(expected), atol=1e-9)
    assert np.all(np.isnan(sol.crossing_time[0, k:]))


def test_crossings_are_recorded_after_the_transient_up_to_max_crossings():
    sol = _run(_params(omega=[1.0, 2.0]), _states(), 30.0, max_crossings=2, transient=6.0)
    # ω = 1: upward crossings 3π/2 + 2πk ≥ 6 → 3π/2 + 2π, 3π/2 + 4π.
    np.testing.assert_allclose(sol.crossing_time[0], 1.5 * np.pi + 2 * np.pi * np.array([1, 2]),
                               rtol=1e-9)
    # ω = 2: upward crossings (3π/2 + 2πk)/2 ≥ 6.
    up = (1.5 * np.pi + 2 * np.pi * np.arange(12)) / 2.0
    np.testing.assert_allclose(sol.crossing_time[1], up[up >= 6.0][:2], rtol=1e-9)
    assert sol.n_crossings.tolist() == [2, 2]


def test_no_crossings_are_recorded_after_a_divergence():
    # u = e^{t/4} reaches e² at t = 8 s, between the crossings at 3π/2 and 7π/2.
    sol = _run(_params(a=0.25, X=math.exp(2.0)), _states(u=1.0), 20.0, max_crossings=5)
    assert sol.status[0] == 1 and sol.t_diverged[0] == pytest.approx(8.0, rel=1e-9)
    assert sol.n_crossings[0] == 1
    assert sol.crossing_time[0, 0] == pytest.approx(1.5 * np.pi, rel=1e-9)


@njit
def velocity(x, p):
    return x[1]


def test_a_system_s_sections_share_one_driver_and_match_a_driver_per_section():
    """A system declaring its sections runs its plain trajectories and each section on
    one driver, the section chosen at run time; the results equal those of a driver
    built for one section alone, bit for bit."""
    both = CompiledSystem(pair_rhs, PAIR.state_names, PAIR.parameter_names,
                          divergence=u_above_bound, sections=(position, velocity))
    p, x = _params(omega=[1.0, 1.7]), _states()
    kw = dict(sample_interval=0.5, max_crossings=6)
    before = set(batch._DRIVERS)
    on_x = integrate_batch(both, p, x, 12.0, section=position, **kw)
    on_v = integrate_batch(both, p, x, 12.0, section=velocity, **kw)
    plain = integrate_batch(both, p, x, 12.0, sample_interval=0.5)
    assert len(set(batch._DRIVERS) - before) == 1
    for shared, alone_section in ((on_x, position), (on_v, velocity)):
        alone = integrate_batch(PAIR, p, x, 12.0, section=alone_section, **kw)
        for name in ("samples", "final_state", "crossing_time", "crossing_state", "n_steps"):
            np.testing.assert_array_equal(getattr(shared, name), getattr(alone, name))
    np.testing.assert_array_equal(plain.samples, on_x.samples)
    assert plain.crossing_time.shape == (2, 0)
    # x = cos ωt: first upward crossing of x at 3π/(2ω), of v = −ω sin ωt at π/ω.
    np.testing.assert_allclose(on_x.crossing_time[:, 0], 1.5 * np.pi / np.array([1.0, 1.7]),
                               rtol=1e-9)
    np.testing.assert_allclose(on_v.crossing_time[:, 0], np.pi / np.array([1.0, 1.7]),
                               rtol=1e-9)


@pytest.mark.parametrize("sections, message", [
    ((position,) * 2, "each once"),
    ((position, velocity, u_above_bound, pair_rhs, lorenz_rhs_compiled), "at most 4"),
])
def test_a_system_s_sections_are_checked(sections, message):
    with pytest.raises(ValueError, match=message):
        CompiledSystem(pair_rhs, PAIR.state_names, PAIR.parameter_names, sections=sections)


# -- a bound on the divergence function's growth ------------------------------------------
@njit
def u_above_bound_or_trap(x, p):
    """``u − X``, except ``+1`` wherever ``x < −0.5``, which its declared bound (it
    depends on ``u`` alone) says it cannot be: a trap for evaluations the bound rules out."""
    if x[0] < -0.5:
        return 1.0
    return x[2] - p[3]


TRAPPED = CompiledSystem(pair_rhs, ("x", "v", "u"), ("omega", "a", "c", "X", "L"),
                         divergence=u_above_bound_or_trap)


def trapped_bounded() -> CompiledSystem:
    """:data:`TRAPPED` with the bound ``|Δg| ≤ |Δu|`` declared."""
    return CompiledSystem(pair_rhs, TRAPPED.state_names, TRAPPED.parameter_names,
                          divergence=u_above_bound_or_trap, divergence_lipschitz=(0.0, 0.0, 1.0))


def test_a_bound_on_the_divergence_function_leaves_every_result_unchanged():
    # |Δ(u − X)| = |Δu|: the bound holds while x stays above −0.5 (amplitudes 0.3).
    # Growing u crosses X = 2 or 3 (or not, a < 0 or X far), at a point found by
    # root-finding; the section and the samples run up to it.
    a = np.array([0.3, 0.5, -0.4, 0.2, 0.8, 0.0])
    X = np.array([2.0, 3.0, 2.0, FAR, 2.0, 2.0])
    params, x0 = _params(omega=1.3, a=a, X=X), _states(x=0.3, u=[1.0, 0.5, 1.5, 1.0, 1.9, 1.0])
    kw = dict(sample_interval=0.05, section=position, section_direction=0, max_crossings=8)
    every = integrate_batch(TRAPPED, params, x0, 12.0, **kw)
    bounded = integrate_batch(trapped_bounded(), params, x0, 12.0, **kw)
    assert list(every.status) == [1, 1, 0, 0, 1, 0]
    assert every.t_diverged[4] < every.t_diverged[0] < every.t_diverged[1]
    for name in ("status", "final_time", "final_state", "samples", "n_steps", "n_rejected",
                 "crossing_time", "crossing_state", "n_crossings"):
        np.testing.assert_array_equal(getattr(bounded, name), getattr(every, name), err_msg=name)


def test_the_divergence_function_is_not_evaluated_where_its_bound_shows_it_negative():
    # u stays 0 (a = c = 0), so g(x_ref) = −1 and the bound keeps g ≤ 0 everywhere: the
    # trap at x < −0.5 (first at t = 2π/3) is never met, while evaluating g at every
    # step meets it in the step that reaches it.
    params, x0 = _params(X=1.0), _states(x=1.0, u=0.0)
    every = integrate_batch(TRAPPED, params, x0, 5.0)
    bounded = integrate_batch(trapped_bounded(), params, x0, 5.0)
    assert every.status[0] == 1 and 2.0 * np.pi / 3.0 <= every.t_diverged[0] < 2.5
    assert bounded.status[0] == 0 and bounded.final_time[0] == 5.0


def test_the_rocket_divergence_function_keeps_its_declared_bound():
    from dualspin.studies.common import rocket_compiled_system

    rocket = rocket_compiled_system()
    w = np.asarray(rocket.divergence_lipschitz)
    p = np.zeros(rocket.n_parameters)
    rng = np.random.default_rng(7)
    for spread in (3.0, 0.1, 1e-4):
        a = rng.uniform(-3.2, 3.2, (2000, 4))
        b = a + rng.normal(0.0, spread, a.shape)
        change = np.abs([rocket.divergence(x, p) - rocket.divergence(y, p) for x, y in zip(a, b)])
        assert np.all(change <= np.sqrt(np.sum((w * (a - b)) ** 2, axis=1)) * (1 + 1e-12))


def test_divergence_bounds_are_checked():
    with pytest.raises(ValueError, match="divergence_lipschitz = .* but no divergence"):
        CompiledSystem(pair_rhs, ("x", "v", "u"), (), divergence_lipschitz=(0, 0, 1))
    for weights in ((0, 1), (0, -1, 1), (0, np.nan, 1), "abc"):
        with pytest.raises(ValueError, match=r"divergence_lipschitz = .*: must be 3 finite "
                                             r"numbers >= 0, one per state \(x, v, u\)"):
            CompiledSystem(pair_rhs, ("x", "v", "u"), (), divergence=u_above_bound,
                           divergence_lipschitz=weights)


# -- the driver and its coefficients -------------------------------------------------------
def test_the_tableau_is_scipys_to_the_last_bit():
    from scipy.integrate._ivp import dop853_coefficients as scipy_tableau

    from dualspin.engine import _dop853_tableau as tableau

    arrays = {"A": np.zeros((16, 16)), "B": np.zeros(12), "E5_": np.zeros(13),
              "E3_": np.zeros(13), "D": np.zeros((4, 16)), "C": np.zeros(16)}
    pattern = re.compile(r"(A|B|E5_|E3_|D|C)(\d+)(?:_(\d+))?")
    floats = {name: value for name, value in vars(tableau).items() if isinstance(value, float)}
    for name, value in floats.items():
        prefix, first, second = pattern.fullmatch(name).groups()
        if prefix == "A":
            arrays["A"][int(first) - 1, int(second) - 1] = value
        elif prefix == "D":
            arrays["D"][int(first) - 4, int(second) - 1] = value
        else:
            arrays[prefix][int(first) - 1] = value
    arrays["A"][12, :12] = arrays["B"]          # row 13 of SciPy's tableau is b
    arrays["C"][12] = 1.0                       # stage 13 is f(y_{n+1}), at t + h
    expected = {"A": scipy_tableau.A, "B": scipy_tableau.B, "E5_": scipy_tableau.E5,
                "E3_": scipy_tableau.E3, "D": scipy_tableau.D, "C": scipy_tableau.C}
    for key, ours in arrays.items():
        theirs = np.asarray(expected[key], dtype=np.float64)
        assert ours.shape == theirs.shape, key
        np.testing.assert_array_equal(ours.view(np.int64), theirs.view(np.int64), err_msg=key)


def test_the_engine_is_imported_without_scipy_integrate():
    done = subprocess.run([sys.executable, "-c", "import sys, dualspin.engine.batch; "
                           "print(sorted(m for m in sys.modules if m.startswith('scipy.integrate')))"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_a_driver_is_built_for_one_dimension():
    def name(**kw):
        return build_driver(lorenz_rhs_compiled, **kw)[0].py_func.__qualname__

    assert "_n3_" in name(dimension=3) and "_n0_" in name()
    assert len({name(dimension=3), name(dimension=4), name()}) == 3
    assert driver_key(lorenz_rhs_compiled, dimension=3) != driver_key(lorenz_rhs_compiled)
    assert driver_key(pair_rhs, u_above_bound, lipschitz=True) != driver_key(pair_rhs, u_above_bound)
    for bad in (0, -2, 2.5, True, "3"):
        with pytest.raises(ValueError, match=rf"dimension = {re.escape(repr(bad))}: must be None "
                                             r"or an integer >= 1"):
            build_driver(lorenz_rhs_compiled, dimension=bad)


# -- contract and validation ---------------------------------------------------------------
def test_system_properties_and_names():
    assert LORENZ.dimension == 3 and LORENZ.n_parameters == 3
    assert LORENZ.index("z") == 2 and LORENZ.parameter_index("r") == 1
    with pytest.raises(ValueError, match="x, y, z"):
        LORENZ.index("q")
    with pytest.raises(ValueError, match="sigma, r, b"):
        LORENZ.parameter_index("rho")
    with pytest.raises(ValueError, match="rhs must be a numba @njit"):
        CompiledSystem(lambda x, p, out: None, ("x",), ())
    with pytest.raises(ValueError, match="divergence must be a numba @njit"):
        CompiledSystem(pair_rhs, ("x", "v", "u"), (), divergence=lambda x, p: 0.0)
    with pytest.raises(ValueError, match="state_names"):
        CompiledSystem(pair_rhs, ("x", "x", "u"), ())


@pytest.mark.parametrize("kwargs, message", [
    (dict(t_end=-1), r"t_end = -1: must be a finite number > 0 \[s\]"),
    (dict(t_end="2"), "t_end = '2'"),
    (dict(t_end=float("nan")), "t_end"),
    (dict(x0=[1.0, np.nan]), "x0 must be finite"),
    (dict(x0=[1.0, 2.0, 3.0]), r"x0 has 3 columns, system has 2 states \(x, y\)"),
    (dict(params=[1.0, 2.0, 3.0]), r"params has 3 columns, system has 2 parameters \(a, b\)"),
    (dict(params=np.ones((2, 2)), x0=np.ones((3, 2))), "params has 2 rows but x0 has 3 rows"),
    (dict(params=np.ones((2, 2, 2))), r"params has shape \(2, 2, 2\)"),
    (dict(rtol=0.0), "rtol = 0.0"),
    (dict(atol=-1.0), "atol = -1.0"),
    (dict(atol=[1e-9, 1e-9, 1e-9]), "atol"),
    (dict(sample_interval=0.0), "sample_interval = 0.0"),
    (dict(transient=5.0), r"transient = 5.0: must be a finite number in \[0, t_end = 2.0\]"),
    (dict(save_times=[0.5, -1.0]), r"save_times = \[-1.0\]"),
    (dict(section=position, section_direction=2), "section_direction = 2"),
    (dict(max_crossings=3), "max_crossings = 3 but no section"),
    (dict(section=position), "max_crossings = 0"),
    (dict(section=lambda x, p: x[0], max_crossings=1), "section must be a numba @njit"),
    (dict(max_steps=0), "max_steps = 0"),
    (dict(chunk_size=0), "chunk_size = 0"),
    (dict(progress=5), "progress must be"),
])
def test_invalid_arguments_name_themselves(kwargs, message):
    args = dict(params=[1.0, 2.0], x0=[1.0, 1.0], t_end=2.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        integrate_batch(BRUSSELATOR, args.pop("params"), args.pop("x0"), args.pop("t_end"),
                        **args)


def test_empty_batch_returns_empty_arrays():
    sol = integrate_batch(BRUSSELATOR, np.empty((0, 2)), [1.0, 1.0], 1.0, sample_interval=0.5)
    assert sol.samples.shape == (0, 3, 2) and sol.status.shape == (0,)


def test_disk_cache_is_bypassed_for_closures():
    scale = 2.0

    @njit
    def scaled(x, p, out):
        out[0] = scale * x[0]

    # Building is lazy: nothing is compiled here.
    assert build_driver(pair_rhs, u_above_bound, position)[1]
    assert not build_driver(scaled)[1]
