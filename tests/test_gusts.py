"""The rocket in a mean wind plus a gust history: no gust is the steady wind bit for bit
(against the autonomous right-hand side of eq. 17, which the variational equations keep),
and the right-hand side at time t is eq. 17 in the wind of that time."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin.engine.batch import CompiledSystem, integrate_batch
from dualspin.model import rhs as numpy_rhs
from dualspin.model import turbulence as tb
from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector
from dualspin.model.gusts import (GUST_OFFSET, gust_parameter_names, gust_parameter_vector,
                                  rocket_gust_rhs_compiled)
from dualspin.model.catalog import DEFAULT_MODEL, load_model
from dualspin.studies.common import (model_autonomous_system, rocket_compiled_system,
                                     rocket_gust_compiled_system)

WY, WZ = PARAMETER_NAMES.index("wy2"), PARAMETER_NAMES.index("wz2")


def _history(a, w, phi):
    return tb.GustHistory(np.array(a, float), np.array(w, float), np.array(phi, float))


def _runs(config, winds):
    p = parameter_vector(case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0),
                         math.radians(60.0))
    params = np.repeat(p[None], len(winds), 0)
    params[:, WY] = winds
    x0 = np.repeat(case_inputs.initial_state(config)[None], len(winds), 0)
    return params, x0


def _autonomous():
    """The rocket's autonomous system, ``rhs(x, p, out)``: the reference of the forced one."""
    return model_autonomous_system(load_model(DEFAULT_MODEL))


def _same(a, b):
    for name in ("status", "final_time", "final_state", "samples", "n_steps"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_without_gusts_the_motion_is_the_steady_wind_s(config):
    params, x0 = _runs(config, [0.0, 30.0, 45.0, 55.0, 70.0])
    still = _history([[0.0, 0.0], [0.0, 0.0]], [[0.7, 3.0], [1.1, 5.0]], [[0.1, 2.0], [3.0, 1.0]])
    gusty = np.array([gust_parameter_vector(p, still) for p in params])
    steady = integrate_batch(_autonomous(), params, x0, 14.0, sample_interval=0.1)
    moving = integrate_batch(rocket_gust_compiled_system(2), gusty, x0, 14.0, sample_interval=0.1)
    alone = integrate_batch(rocket_compiled_system(), params, x0, 14.0, sample_interval=0.1)
    assert 0 in steady.status and 1 in steady.status
    assert rocket_compiled_system().time_dependent and not _autonomous().time_dependent
    _same(steady, moving)
    _same(steady, alone)


def test_a_constant_gust_is_a_shifted_mean_wind(config):
    """A cosine of frequency 0 and phase 0 adds its amplitude: the steady wind w̄ + a,
    bit for bit."""
    params, x0 = _runs(config, [20.0, 40.0, 50.0])
    shift = _history([[5.0], [-3.0]], [[0.0], [0.0]], [[0.0], [0.0]])
    gusty = np.array([gust_parameter_vector(p, shift) for p in params])
    shifted = params.copy()
    shifted[:, WY] += 5.0
    shifted[:, WZ] += -3.0
    _same(integrate_batch(_autonomous(), shifted, x0, 14.0, sample_interval=0.1),
          integrate_batch(rocket_gust_compiled_system(1), gusty, x0, 14.0, sample_interval=0.1))


def test_the_right_hand_side_is_eq_17_in_the_wind_of_its_time(config):
    base = case_inputs.parameters_for(config, "FP2", wy2=12.0, wz2=-4.0, cm_alpha3=20.0)
    history = tb.realise(3, 9, sigma=2.0, length=tb.HIGH_ALTITUDE_SCALE, speed=base.speed)
    p = gust_parameter_vector(parameter_vector(base), history)
    assert p.size == GUST_OFFSET + 6 * 48
    rng = np.random.default_rng(2)
    for t in rng.uniform(0.0, 50.0, 20):
        x = np.concatenate([rng.uniform(-0.3, 0.3, 2), rng.uniform(-2, 2, 2)])
        out = np.empty(4)
        rocket_gust_rhs_compiled(t, x, p, out)
        gy, gz = tb.gust_velocity(history, t)
        expected = numpy_rhs(x, dataclasses.replace(base, wy2=base.wy2 + gy, wz2=base.wz2 + gz))
        np.testing.assert_allclose(out, expected, rtol=1e-11, atol=1e-13)


def test_a_gust_vector_needs_a_rocket_vector_and_two_components(config):
    p = parameter_vector(case_inputs.parameters_for(config, "FP2"))
    one = _history([[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ValueError, match="needs two components"):
        gust_parameter_vector(p, one)
    with pytest.raises(ValueError, match="rocket vector of shape"):
        gust_parameter_vector(p[:-1], _history([[1.0], [1.0]], [[1.0], [1.0]], [[0.0], [0.0]]))
    assert isinstance(rocket_gust_compiled_system(1), CompiledSystem)
    assert len(gust_parameter_names(48)) == GUST_OFFSET + 6 * 48
    assert gust_parameter_names(0) == PARAMETER_NAMES
