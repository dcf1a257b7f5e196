"""The rocket's point symmetry (a 180° roll reverses the state and the transverse wind)
and the threshold search that runs a problem and its reflection once."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin.engine.symmetry import image_sources
from dualspin.engine.thresholds import critical_values
from dualspin.model.catalog import load_model
from dualspin.model.compiled import (PARAMETER_NAMES, parameter_vector,
                                     rocket_divergence_compiled, rocket_rhs_compiled)
from dualspin.studies.common import rocket_compiled_system, sign_combinations

WIND = [PARAMETER_NAMES.index("wy2"), PARAMETER_NAMES.index("wz2")]


def _reflect(v):
    r = v.copy()
    r[WIND] *= -1.0
    return r


def _rhs(x, v):
    out = np.empty(4)
    rocket_rhs_compiled(x, v, out)
    return out


@pytest.mark.parametrize("point", ["FP1", "FP2"])
def test_the_right_hand_side_is_odd_under_a_half_roll(config, point):
    """f(−x, R p) = −f(x, p) and the divergence function is even, at random states and
    winds, with cubic coefficients: exactly, bit for bit (cos is even, sin odd)."""
    rng = np.random.default_rng(7)
    model = load_model("rocket4")
    for _ in range(50):
        p = case_inputs.parameters_for(config, point, cm_alpha3=rng.uniform(0, 40),
                                       cm_q3=rng.uniform(-40, 0),
                                       wy2=rng.uniform(-60, 60), wz2=rng.uniform(-60, 60))
        v = parameter_vector(p)
        assert model.odd_parameters(v) == ("wy2", "wz2")
        x = np.concatenate([rng.uniform(-1.2, 1.2, 2), rng.uniform(-5, 5, 2)])
        np.testing.assert_array_equal(_rhs(-x, _reflect(v)), -_rhs(x, v))
        assert rocket_divergence_compiled(-x, _reflect(v)) == rocket_divergence_compiled(x, v)


@pytest.mark.parametrize("breaker", [{"canard_force": 0.01}, {"canard_moment": 0.01},
                                     {"lift_wind": "as_printed"}])
def test_canards_and_the_printed_lift_wind_break_the_symmetry(config, breaker):
    """Where the model declares no symmetry it indeed has none."""
    p = dataclasses.replace(case_inputs.parameters_for(config, "FP2", wy2=30.0, wz2=10.0),
                            canard_roll=0.3, **breaker)
    v = parameter_vector(p)
    assert load_model("rocket4").odd_parameters(v) is None
    x = np.array([0.05, -0.03, 0.4, 0.2])
    assert not np.allclose(_rhs(-x, _reflect(v)), -_rhs(x, v), rtol=1e-6, atol=0)


def test_reflections_and_copies_are_found_to_rounding(config):
    system = rocket_compiled_system()
    base = parameter_vector(case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0))
    phi = np.radians([0.0, 90.0, 180.0, 270.0, 90.0])
    d = np.zeros((5, base.size))
    d[:, WIND[0]], d[:, WIND[1]] = np.cos(phi), np.sin(phi)
    x0 = np.array([[-0.01, 0.01, 0.5, -0.5]] * 2 + [[0.01, -0.01, -0.5, 0.5]] * 2
                  + [[-0.01, 0.01, 0.5, -0.5]])
    ones = np.ones(5)
    source = image_sources(system, np.repeat(base[None], 5, 0), x0, 0 * ones, 120 * ones,
                           0.01 * ones, direction=d)
    # 180° on −x0 is 0° on x0; 270° on −x0 is 90° on x0; the last is a copy of the second.
    assert source.tolist() == [0, 1, 0, 1, 1]
    # A different bracket, or an initial state not reversed, is a problem of its own.
    source = image_sources(system, np.repeat(base[None], 2, 0), x0[[0, 0]], np.zeros(2),
                           np.array([120.0, 100.0]), 0.01 * np.ones(2), direction=d[[0, 2]])
    assert source.tolist() == [0, 1]
    # Searching an odd parameter itself: no image.
    source = image_sources(system, np.repeat(base[None], 2, 0), x0[[0, 2]], np.zeros(2),
                           np.full(2, 120.0), np.full(2, 0.01),
                           index=PARAMETER_NAMES.index("wy2"))
    assert source.tolist() == [0, 1]


def test_a_reflected_problem_shares_the_bracket_it_would_have_found(config):
    """The 16 sign patterns at 0° and at 180°: the 180° half comes from the 0° half, and
    equals a search of all 32 with the symmetry switched off, bit for bit."""
    system = rocket_compiled_system()
    plain = dataclasses.replace(system, odd_parameters=None)
    base = parameter_vector(case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0),
                            np.pi / 2)
    signs, _ = sign_combinations(case_inputs.initial_state(config))
    d = np.zeros((32, base.size))
    d[:16, WIND[0]], d[16:, WIND[0]] = 1.0, np.cos(np.pi)
    d[16:, WIND[1]] = np.sin(np.pi)
    x0 = np.vstack([signs, signs])
    kw = dict(tolerance=0.05, direction=d)
    once = critical_values(system, base, "wind speed", 0.0, 120.0, x0, 7.0, **kw)
    every = critical_values(plain, base, "wind speed", 0.0, 120.0, x0, 7.0, **kw)
    np.testing.assert_array_equal(once.lower, every.lower)
    np.testing.assert_array_equal(once.upper, every.upper)
    assert np.all(once.searched_as[:16] == np.arange(16))
    assert np.all(once.searched_as[16:] < 16)
    assert set(np.unique(once.probe_problem)) == set(range(16))
    assert 2 * once.evaluations == every.evaluations
