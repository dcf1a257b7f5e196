"""Projection sequences and thresholds on systems whose answers are known in closed form."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numba import njit

from dualspin.engine.batch import CompiledSystem
from dualspin.engine.sequences import DIVERGED, FAILED, OSCILLATING, SETTLED, projection_sequence
from dualspin.engine.thresholds import (converged_critical_values, critical_values,
                                        probes_per_round)


@njit
def _growth_rhs(x, p, out):
    out[0] = p[0] * x[0]


@njit
def _growth_bound(x, p):
    return abs(x[0]) - p[1]


@njit
def _hopf_rhs(x, p, out):
    r2 = x[0] * x[0] + x[1] * x[1]
    out[0] = p[0] * x[0] - x[1] - x[0] * r2
    out[1] = x[0] + p[0] * x[1] - x[1] * r2


@njit
def _never(x, p):
    return -1.0


#: x' = μ x with the bound |x| = X: from x0 the motion diverges by T iff μ > ln(X/x0)/T.
GROWTH = CompiledSystem(rhs=_growth_rhs, state_names=("x",), parameter_names=("mu", "bound"),
                        divergence=_growth_bound)
#: Supercritical Hopf normal form: a stable cycle of radius sqrt(μ) for μ > 0.
HOPF = CompiledSystem(rhs=_hopf_rhs, state_names=("x", "y"), parameter_names=("mu",),
                      divergence=_never)


def test_critical_value_of_exponential_growth_matches_closed_form():
    bound, x0 = 100.0, np.array([[1.0], [2.0], [0.5]])
    T = 3.0
    res = critical_values(GROWTH, np.array([0.0, bound]), "mu", -1.0, 5.0, x0, T, tolerance=1e-7)
    exact = np.log(bound / x0[:, 0]) / T
    assert res.bracketed.all()
    assert np.all(res.lower <= exact + 1e-12) and np.all(exact <= res.upper + 1e-12)
    assert np.all(res.upper - res.lower <= 1e-7 * (1 + 1e-9))
    assert np.all(res.divergent_side > res.bounded_side)


def test_default_probes_match_the_threads_and_bisection_does_least_work():
    assert [probes_per_round(k, threads=1) for k in (1, 2, 16)] == [1, 1, 1]
    assert [probes_per_round(k, threads=2) for k in (1, 2, 3)] == [2, 1, 1]
    assert probes_per_round(3, threads=8) == 3
    bound, x0, T = 100.0, np.array([1.0]), 3.0
    exact = math.log(bound) / T
    runs = {}
    for points in (1, 7):
        res = critical_values(GROWTH, np.array([0.0, bound]), "mu", -1.0, 5.0, x0, T,
                              tolerance=1e-7, points=points)
        assert res.lower[0] <= exact <= res.upper[0] and res.upper[0] - res.lower[0] <= 1e-7
        runs[points] = res.evaluations
    # log2(6e7) = 25.8 rounds of one run against log8(6e7) = 8.6 rounds of seven
    assert runs[1] == 2 + 26 and runs[7] == 2 + 9 * 7


def test_threshold_with_the_divergent_side_below_is_found_too():
    # Sweeping the bound X at μ = 1, T = 2: divergent for X < e², bounded above.
    res = critical_values(GROWTH, np.array([1.0, 0.0]), "bound", 1.0, 20.0, np.array([1.0]), 2.0,
                          tolerance=1e-8)
    assert res.divergent_side[0] < res.bounded_side[0]
    assert res.lower[0] <= math.exp(2.0) <= res.upper[0]


def test_unbracketed_problem_is_reported_not_raised():
    res = critical_values(GROWTH, np.array([0.0, 10.0]), "mu", -2.0, -1.0, np.array([1.0]), 2.0,
                          tolerance=1e-3)
    assert not res.bracketed[0] and np.isnan(res.critical[0])


def test_end_time_ladder_runs_to_its_limit_when_the_threshold_keeps_moving():
    # The critical μ = ln(X)/T halves at every doubling of T, so a 1 % convergence is
    # never met: the ladder must run to max_end_time with every rung exact.
    lad = converged_critical_values(GROWTH, np.array([0.0, 100.0]), "mu", 0.0, 10.0,
                                    np.array([1.0]), end_time=1.0, max_end_time=8.0,
                                    convergence=0.01, tolerance=1e-6)
    ends = [r.t_end for r in lad.rungs]
    assert ends == [1.0, 2.0, 4.0, 8.0]
    crit = np.array([r.critical[0] for r in lad.rungs])
    assert np.allclose(crit, np.log(100.0) / np.array(ends), atol=1e-6)
    assert not lad.converged[0]


def test_ladder_stops_once_the_threshold_stops_moving():
    # A halving moves the value by 100 % of the new one: accepted by convergence = 1.
    lad = converged_critical_values(GROWTH, np.array([0.0, 100.0]), "mu", 0.0, 10.0,
                                    np.array([1.0]), end_time=1.0, max_end_time=64.0,
                                    convergence=1.0, tolerance=1e-6)
    assert lad.converged[0] and len(lad.rungs) == 2 and lad.end_time_used[0] == 2.0


@njit
def _saturating_rhs(x, p, out):
    out[0] = p[0] * x[0] - x[0] * x[0] * x[0]


#: x' = μx − x³ from x0 < √μ rises towards √μ: it crosses the bound X (by a time that
#: grows without bound as μ ↓ X²) iff μ > X², so the critical μ at end time T falls
#: to X² as T grows and converges.
SATURATING = CompiledSystem(rhs=_saturating_rhs, state_names=("x",),
                            parameter_names=("mu", "bound"), divergence=_growth_bound)


def test_ladder_rungs_start_from_the_last_and_converged_problems_are_not_run_again():
    bounds = np.array([0.5, 1.0, 1.5])
    params = np.column_stack([np.zeros(3), bounds])
    tol = 1e-6
    lad = converged_critical_values(SATURATING, params, "mu", 0.0, 10.0, np.array([0.1]),
                                    end_time=2.0, max_end_time=256.0, convergence=1e-4,
                                    tolerance=tol)
    assert lad.converged.all() and len(set(lad.end_time_used.tolist())) > 1
    crit, lower, upper, used, _ = lad.converged_values()
    # The warm-started bracket at its end time holds the critical value found by a
    # search over the whole bracket at that end time, and tends to X².
    for k in range(3):
        alone = critical_values(SATURATING, params[k], "mu", 0.0, 10.0, np.array([0.1]), used[k],
                                tolerance=tol)
        assert upper[k] - lower[k] <= tol * (1 + 1e-9)
        assert abs(crit[k] - alone.critical[0]) <= tol
        assert bounds[k] ** 2 - tol < crit[k] < bounds[k] ** 2 * (1 + 2e-4) + tol
    # A problem converged at an earlier end time is not run on later rungs.
    for rung in lad.rungs:
        late = used < rung.t_end
        assert not np.isin(np.flatnonzero(late), rung.probe_problem).any()
    # Once the brackets stop moving, a rung costs about one run per open problem.
    last = lad.rungs[-1]
    assert last.evaluations <= 3 * np.count_nonzero(used == last.t_end) + 2 * 8
    first = lad.rungs[0]
    assert first.evaluations >= 3 * 20


def test_bad_bracket_is_a_clear_error():
    with pytest.raises(ValueError, match="upper"):
        critical_values(GROWTH, np.array([0.0, 10.0]), "mu", 1.0, 1.0, np.array([1.0]), 1.0,
                        tolerance=1e-3)
    with pytest.raises(ValueError, match="mu|nu"):
        critical_values(GROWTH, np.array([0.0, 10.0]), "nu", 0.0, 1.0, np.array([1.0]), 1.0,
                        tolerance=1e-3)


def test_sequence_of_the_hopf_normal_form_has_amplitude_sqrt_mu():
    mu = np.linspace(-0.2, 0.25, 10)
    seq = projection_sequence(HOPF, np.array([0.0]), "mu", mu, np.array([0.3, 0.0]),
                              component="x", t_end=150.0, transient=120.0, sample_interval=0.05,
                              settle_tolerance=1e-3)
    pos = seq.values > 0.02
    assert np.allclose(seq.amplitude[pos], np.sqrt(seq.values[pos]), rtol=2e-3)
    assert np.all(seq.status[seq.values < -0.05] == SETTLED)
    assert np.all(seq.status[pos] == OSCILLATING)


def test_sequence_refines_the_divergence_edge_to_its_closed_form():
    T, bound = 2.0, 50.0
    seq = projection_sequence(GROWTH, np.array([0.0, bound]), "mu", np.linspace(0.5, 4.0, 8),
                              np.array([1.0]), component=0, t_end=T, transient=0.0,
                              sample_interval=0.1, settle_tolerance=1e-6, refine_tolerance=1e-4)
    edge = seq.transitions_between(OSCILLATING, DIVERGED)
    assert seq.refined and len(edge) == 1
    assert edge[0].lower <= math.log(bound) / T <= edge[0].upper
    assert edge[0].width <= 1e-4 * (1 + 1e-9)
    assert np.all(np.isnan(seq.projection[seq.status == DIVERGED][:, -1]))


def test_poincare_section_points_lie_on_the_cycle():
    @njit
    def on_axis(x, p):          # the section y = 0, crossed upwards (x > 0 there)
        return x[1]

    seq = projection_sequence(HOPF, np.array([0.0]), "mu", np.array([0.09, 0.16]),
                              np.array([0.1, 0.0]), component="x", t_end=200.0, transient=150.0,
                              sample_interval=0.5, settle_tolerance=1e-4, section=on_axis,
                              section_direction=1, max_crossings=8)
    pts = seq.section[np.isfinite(seq.section)].reshape(2, -1)
    assert np.allclose(pts, np.sqrt([[0.09], [0.16]]), rtol=1e-4)


def test_a_tolerance_below_floating_point_spacing_still_ends():
    res = critical_values(GROWTH, np.array([0.0, 10.0]), "mu", 0.0, 5.0, np.array([1.0]), 1.0,
                          tolerance=1e-17)
    assert res.bracketed[0] and np.nextafter(res.lower[0], np.inf) >= res.upper[0]
    # What is left is the integration error of a trajectory at rtol 1e-10.
    assert res.critical[0] == pytest.approx(math.log(10.0), abs=1e-9)


def test_points_per_round_must_be_positive():
    with pytest.raises(ValueError, match="points_per_round"):
        projection_sequence(GROWTH, np.array([0.0, 10.0]), "mu", [0.0, 1.0], np.array([1.0]),
                            component=0, t_end=1.0, transient=0.0, sample_interval=0.5,
                            settle_tolerance=1e-3, refine_tolerance=1e-3, points_per_round=0)


# -- solver failures: neither bounded nor divergent ------------------------------------------

@njit
def _blow_up_rhs(x, p, out):
    out[0] = p[0] * x[0] * x[0]


@njit
def _spin_growth_rhs(x, p, out):
    w = p[2] / p[0]
    out[0] = p[0] * x[0]
    out[1] = w * x[2]
    out[2] = -w * x[1]


@njit
def _fast_band_rhs(x, p, out):
    w = p[3] if p[2] <= p[1] <= p[2] + 2.0 else 1.0
    out[0] = x[0]
    out[1] = w * x[2]
    out[2] = -w * x[1]


@njit
def _first_bound(x, p):
    return abs(x[0]) - p[1]


#: x' = μ x² from x0 = 1 blows up at t = 1/μ; with no bound the step size underflows
#: there while x is still finite (~1e14): a solver failure, not a divergence.
BLOW_UP = CompiledSystem(rhs=_blow_up_rhs, state_names=("x",), parameter_names=("mu",))
#: x' = μ x (bound |x| = X) beside a rotation (y, z) at c/μ rad/s: the step count of a
#: bounded run grows like c·T/μ, so a small max_steps fails the small μ only.
SPIN_GROWTH = CompiledSystem(rhs=_spin_growth_rhs, state_names=("x", "y", "z"),
                             parameter_names=("mu", "bound", "c"), divergence=_first_bound)
#: x' = x with the bound X swept (divergent by T iff X < e^T) beside a rotation that is
#: fast (w rad/s) only for X in [band, band + 2]: there a small max_steps fails.
FAST_BAND = CompiledSystem(rhs=_fast_band_rhs, state_names=("x", "y", "z"),
                           parameter_names=("unused", "bound", "band", "w"),
                           divergence=_first_bound)


def test_a_step_size_underflow_is_the_class_failed_never_diverged():
    seq = projection_sequence(BLOW_UP, np.array([0.0]), "mu", np.linspace(0.1, 1.0, 10),
                              np.array([1.0]), component=0, t_end=2.0, transient=0.0,
                              sample_interval=0.1, settle_tolerance=1e-6, refine_tolerance=1e-3)
    blows = seq.values > 0.5 + 1e-12              # blow-up time 1/μ < t_end
    assert np.all(seq.status[blows] == FAILED) and np.all(seq.status[~blows] == OSCILLATING)
    assert not np.any(seq.status == DIVERGED) and np.all(np.isnan(seq.t_diverged))
    np.testing.assert_allclose(seq.t_stop[blows], 1.0 / seq.values[blows], rtol=1e-6)
    assert set(seq.failure[blows]) == {"step size underflow"} and set(seq.failure[~blows]) == {""}
    # The change to FAILED is reported, not bisected: no value was added.
    (edge,) = seq.transitions
    assert (edge.from_status, edge.to_status) == (OSCILLATING, FAILED) and edge.involves_failure
    assert edge.width > 1e-3 and seq.rounds == 0 and seq.values.size == 10


def test_max_steps_fails_part_of_a_sweep_and_the_divergence_edge_is_still_refined():
    T, bound = 2.0, 50.0
    seq = projection_sequence(SPIN_GROWTH, np.array([0.0, bound, 20.0]), "mu",
                              np.linspace(0.25, 4.0, 16), np.array([1.0, 1.0, 0.0]), component=0,
                              t_end=T, transient=0.0, sample_interval=0.1, settle_tolerance=1e-6,
                              refine_tolerance=1e-3, max_steps=150)
    failed = seq.status == FAILED
    assert failed.any() and set(seq.failure[failed]) == {"max_steps"}
    assert np.all(seq.values[failed] < 1.0)          # the runs that need most steps
    assert np.all(seq.status[seq.values > math.log(bound) / T] == DIVERGED)
    assert not np.any(np.isfinite(seq.t_diverged[failed]))
    assert np.all((seq.t_stop[failed] > 0) & (seq.t_stop[failed] < T))
    (to_failed,) = seq.transitions_between(FAILED, OSCILLATING)
    assert to_failed.width == pytest.approx(0.25)                 # left as it was
    (edge,) = seq.transitions_between(OSCILLATING, DIVERGED)
    assert seq.refined and edge.width <= 1e-3 * (1 + 1e-9)
    assert edge.lower <= math.log(bound) / T <= edge.upper


def test_a_failed_checked_end_gives_nan_with_the_reason():
    res = critical_values(BLOW_UP, np.array([0.0]), "mu", 0.1, 1.0, np.array([1.0]), 2.0,
                          tolerance=1e-3)
    assert np.isnan(res.critical[0]) and res.failed[0] and not res.bracketed[0]
    assert res.reason[0] == ("checked end: solver failure (step size underflow) at mu = 1 "
                             "at t = 1 s")
    assert res.probe_status.tolist() == [0, 2] and res.probe_value.tolist() == [0.1, 1.0]
    lad = converged_critical_values(BLOW_UP, np.array([0.0]), "mu", 0.1, 1.0, np.array([1.0]),
                                    end_time=2.0, max_end_time=4.0, convergence=0.01,
                                    tolerance=1e-3)
    assert np.isnan(lad.final.critical[0]) and not lad.converged[0]
    assert "solver failure (step size underflow) at mu = 1 at t = 1 s" in lad.final.reason[0]


def test_a_failed_probe_the_bisection_needs_stops_it_with_nan_and_the_reason():
    # Bounded end X = 20, divergent end X = 1; the band [8, 10] above e² = 7.39 fails.
    # Counting all stops as divergence would put the threshold at the band's top.
    res = critical_values(FAST_BAND, np.array([0.0, 0.0, 8.0, 2000.0]), "bound", 1.0, 20.0,
                          np.array([1.0, 1.0, 0.0]), 2.0, tolerance=1e-6, max_steps=400)
    assert res.bracketed[0] and res.failed[0] and np.isnan(res.critical[0])
    assert res.reason[0].startswith("solver failure (max_steps) at bound = ")
    assert "the search needs this run" in res.reason[0]
    lo, hi = (float(v) for v in re.findall(r"lies in \[(\S+), (\S+)\]", res.reason[0])[0])
    assert lo <= math.exp(2.0) <= hi
    assert (res.probe_status == 2).sum() >= 1


def test_a_failed_probe_beyond_the_first_divergent_one_is_not_needed():
    # The failing band [3, 5] lies inside the divergent side: the threshold e² stands.
    # Seven probes a round, so that some land in the band beyond the first divergent one.
    res = critical_values(FAST_BAND, np.array([0.0, 0.0, 3.0, 2000.0]), "bound", 1.0, 20.0,
                          np.array([1.0, 1.0, 0.0]), 2.0, tolerance=1e-6, max_steps=400,
                          points=7)
    assert (res.probe_status == 2).any()
    assert res.bracketed[0] and not res.failed[0] and res.reason[0] == ""
    assert res.lower[0] <= math.exp(2.0) <= res.upper[0]
