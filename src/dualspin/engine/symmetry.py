r"""Problems that are images of one another under a system's point symmetry.

A system is *point-symmetric* at a parameter vector ``p`` when reversing the state
together with some of the parameters reverses the motion:

.. math::  f(−x, R p) = −f(x, p), \qquad g(−x, R p) = g(x, p),

where ``R`` negates the parameters the system names (``CompiledSystem.odd_parameters``)
and ``g`` is the divergence function.  The trajectory from ``−x0`` under ``R p`` is then
the reflection of the one from ``x0`` under ``p``, with the same stop time and status:
the two runs are one.  For the rocket, an axisymmetric body rolled through 180° about
its axis, ``R`` reverses the transverse wind (``w_y2``, ``w_z2``) while the canards are
undeflected (:mod:`dualspin.model.rocket4`): the wind from ``φ + 180°`` acting on the
initial state ``−x0`` is the wind from ``φ`` acting on ``x0``.

A search along a ray (:func:`dualspin.engine.thresholds.critical_values`) is a problem
``(p, x0, d_p, d_x, [lower, upper], τ)``: the run at μ has the parameters ``p + μ d_p``
and starts from ``x0 + μ d_x``.  Its image ``(R p, −x0, R d_p, −d_x, [lower, upper], τ)``
has the same outcome at every μ, hence the same critical value; so does an identical
problem.  :func:`image_sources` finds, among K problems, those that are the image of (or
identical to) an earlier one, so that each is searched once.

The set of parameter vectors where the symmetry holds is, for the rocket, a linear
subspace (no canard force or moment, the axial lift-wind model), so that it holds along
a ray if it holds at both of the ray's ends, which is what is checked.  Problems match
to rounding: each number within :data:`MATCH_RTOL` of its image's, relative to the
largest magnitude among the problem's parameters, its states or its bracket, so that the
direction ``(cos(φ + 180°), sin(φ + 180°))`` counts as the reverse of ``(cos φ, sin φ)``
and an equilibrium found at 1e-20 rad as the reverse of itself.  A difference of that
size moves a critical value by far less than any bracket tolerance.
"""

from __future__ import annotations

import numpy as np

__all__ = ["image_sources", "MATCH_RTOL"]

MATCH_RTOL = 1e-12   # relative difference below which two problems' numbers are one
_KEY_DECIMALS = 9    # rounding of the lookup key (the match is then checked to MATCH_RTOL)


def _close(a: np.ndarray, b: np.ndarray, groups: list[slice]) -> bool:
    """Each number of ``a`` within ``MATCH_RTOL`` of ``b``'s, relative to the largest
    magnitude of its group (parameters, states, bracket): an equilibrium at 1e-20 rad
    and its reversal are one state where the disturbance is of order 1."""
    for g in groups:
        scale = max(float(np.max(np.abs(a[g]), initial=0.0)),
                    float(np.max(np.abs(b[g]), initial=0.0)))
        if np.any(np.abs(a[g] - b[g]) > MATCH_RTOL * scale):
            return False
    return True


def _key(vector: np.ndarray) -> tuple:
    # + 0.0 turns −0.0 into 0.0, so that a zero and its reversal share a key.
    return tuple((np.round(vector, _KEY_DECIMALS) + 0.0).tolist())


def image_sources(system, params: np.ndarray, x0: np.ndarray, lo: np.ndarray,
                  hi: np.ndarray, tol: np.ndarray, *, index: int = -1, direction=None,
                  state_direction=None) -> np.ndarray:
    """For each of K problems, the problem whose search gives its result: itself, or an
    earlier problem of which it is the image under the system's point symmetry or a copy.

    ``params`` (K, m), ``x0`` (K, n), ``lo``/``hi``/``tol`` (K,) as broadcast by the
    threshold search; ``index`` the parameter searched when neither ``direction`` (K, m)
    nor ``state_direction`` (K, n) is given (its value then enters unreversed, so a
    problem searching an odd parameter has no image).  Returns ``source`` (K,) int with
    ``source[j] <= j``; ``source[j] == j`` where problem j is searched.
    """
    k = params.shape[0]
    dp = np.zeros_like(params) if direction is None else direction
    dx = np.zeros_like(x0) if state_direction is None else state_direction
    m, n = params.shape[1], x0.shape[1]
    whole = np.concatenate([params, dp, x0, dx, np.stack([lo, hi, tol], axis=1)], axis=1)
    groups = [slice(0, 2 * m), slice(2 * m, 2 * m + 2 * n), slice(2 * m + 2 * n, None)]
    odd_names = getattr(system, "odd_parameters", None)
    seen: dict[tuple, int] = {}
    source = np.arange(k)
    for j in range(k):
        own = _key(whole[j])
        candidates = [(own, whole[j])]
        reflected = _reflected(system, odd_names, params[j], x0[j], dp[j], dx[j], lo[j],
                               hi[j], index)
        if reflected is not None:
            image = np.concatenate([*reflected, [lo[j], hi[j], tol[j]]])
            candidates.append((_key(image), image))
        for key, vector in candidates:
            i = seen.get(key)
            if i is not None and _close(whole[i], vector, groups):
                source[j] = i
                break
        else:
            seen.setdefault(own, j)
    return source


def _reflected(system, odd_names, p, x0, dp, dx, lo, hi, index):
    """``(R p, R d_p, −x0, −d_x)`` of one problem, or None where the symmetry does not
    hold at both ends of its ray (or the searched parameter is odd)."""
    if odd_names is None:
        return None
    ends = (p + lo * dp, p + hi * dp)
    names = [odd_names(end) for end in ends]
    if names[0] is None or names[1] is None or set(names[0]) != set(names[1]):
        return None
    odd = np.array([system.parameter_index(name) for name in names[0]], dtype=int)
    if index >= 0 and index in odd:
        return None
    sign = np.ones_like(p)
    sign[odd] = -1.0
    return sign * p, sign * dp, -x0, -dx
