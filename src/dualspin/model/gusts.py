r"""The rocket in a wind that changes with time: a mean wind plus a gust history.

The transverse wind of trajectory k at time t is

.. math::  w_{y2}(t) = \bar w_{y2} + \sum_j a^y_j \cos(ω^y_j t + φ^y_j), \qquad
           w_{z2}(t) = \bar w_{z2} + \sum_j a^z_j \cos(ω^z_j t + φ^z_j),

the mean ``(w̄_y2, w̄_z2)`` the parameter vector's own wind and the cosines a
:class:`~dualspin.model.turbulence.GustHistory` (a Dryden realisation, say).  The
right-hand side :func:`rocket_gust_rhs_compiled` is eq. 17 in that wind
(:func:`~dualspin.model.compiled.rocket_rhs_in_wind`); it takes the time first, for the
engine's ``CompiledSystem(time_dependent=True)``.

Its parameter vector is the rocket's (:data:`~dualspin.model.compiled.PARAMETER_NAMES`,
the divergence bound last) followed by the ``6K`` coefficients of ``K`` cosines per
component: ``a^y, ω^y, φ^y, a^z, ω^z, φ^z`` (:func:`gust_parameter_vector`); ``K`` is read
from the vector's length, so that the divergence function and the sections of the steady
rocket read it unchanged, and the rocket's own vector (``K = 0``) is the steady wind,
bit for bit (``w + 0.0 = w``).  This one right-hand side is therefore the rocket's
trajectory driver for every study, steady or gusty (:attr:`dualspin.model.Model.forced_rhs_compiled`):
a gust study compiles nothing new.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .compiled import PARAMETER_NAMES, rocket_rhs_in_wind
from .turbulence import GustHistory

__all__ = ["GUST_OFFSET", "gust_parameter_names", "gust_parameter_vector",
           "gust_parameter_vectors", "rocket_gust_rhs_compiled"]

#: Index of the first cosine coefficient in a gust parameter vector: the rocket's
#: parameters come first.
GUST_OFFSET = len(PARAMETER_NAMES)
_WY = PARAMETER_NAMES.index("wy2")
_WZ = PARAMETER_NAMES.index("wz2")


def gust_parameter_names(terms: int) -> tuple[str, ...]:
    """The names of the entries of a gust parameter vector with ``terms`` cosines per
    component: the rocket's, then ``gust_<a|omega|phase>_<y|z>_<j>``."""
    if not (isinstance(terms, int) and terms >= 0):
        raise ValueError(f"terms = {terms!r}: must be an integer >= 0")
    cosines = tuple(f"gust_{what}_{axis}_{j}" for axis in ("y", "z")
                    for what in ("a", "omega", "phase") for j in range(terms))
    return PARAMETER_NAMES + cosines


def gust_parameter_vector(rocket: np.ndarray, history: GustHistory) -> np.ndarray:
    """The parameter vector of :func:`rocket_gust_rhs_compiled`: ``rocket`` (a packed
    rocket vector, its wind the mean) followed by the history's ``K`` cosines of ``w_y2``
    and ``w_z2``."""
    rocket = np.asarray(rocket, dtype=float)
    if rocket.shape != (GUST_OFFSET,):
        raise ValueError(f"rocket vector of shape {rocket.shape}: must be ({GUST_OFFSET},), "
                         "ordered as dualspin.model.compiled.PARAMETER_NAMES")
    a, w, phi = history.amplitude, history.frequency, history.phase
    if a.ndim != 2 or a.shape[0] != 2 or w.shape != a.shape or phi.shape != a.shape:
        raise ValueError(f"gust history of shape {a.shape}: needs two components (w_y2, "
                         "w_z2) with amplitude, frequency and phase alike")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(w)) and np.all(np.isfinite(phi))):
        raise ValueError("gust history: amplitudes, frequencies and phases must be finite")
    return np.concatenate([rocket, a[0], w[0], phi[0], a[1], w[1], phi[1]])


def gust_parameter_vectors(rocket: np.ndarray, histories: GustHistory) -> np.ndarray:
    """The vectors (N, m) of N histories realised together (arrays (N, 2, K), as
    :func:`~dualspin.model.turbulence.realise_many` gives them) on one rocket vector:
    row n is :func:`gust_parameter_vector` of history n, bit for bit."""
    rocket = np.asarray(rocket, dtype=float)
    a, w, phi = histories.amplitude, histories.frequency, histories.phase
    if a.ndim != 3:
        raise ValueError(f"histories of shape {a.shape}: must be (N, 2, K)")
    return np.array([gust_parameter_vector(rocket, GustHistory(a[n], w[n], phi[n]))
                     for n in range(a.shape[0])]).reshape(a.shape[0], -1)


@njit
def rocket_gust_rhs_compiled(t, x, p, out):
    """Write ``dx/dt`` at time ``t`` [s] of the rocket in the mean wind plus its gusts
    (module notes) into ``out``."""
    k = (p.shape[0] - GUST_OFFSET) // 6
    y = GUST_OFFSET
    z = y + 3 * k
    gy = 0.0
    gz = 0.0
    for j in range(k):
        gy += p[y + j] * math.cos(p[y + k + j] * t + p[y + 2 * k + j])
        gz += p[z + j] * math.cos(p[z + k + j] * t + p[z + 2 * k + j])
    rocket_rhs_in_wind(x, p, p[_WY] + gy, p[_WZ] + gz, out)
