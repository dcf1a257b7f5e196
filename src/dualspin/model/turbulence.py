r"""Dryden turbulence for the transverse wind, realised as smooth functions of time.

The spectrum (MIL-F-8785C, §3.7.2; MIL-HDBK-1797, Dryden form)
-----------------------------------------------------------------
A transverse gust component (lateral ``v`` or vertical ``w``; in this package ``w_y2``
and ``w_z2``) of intensity σ [m/s] and scale length ``L`` [m] has, over the spatial
frequency Ω [rad/m], the one-sided power spectral density

.. math::  Φ(Ω) = σ^2 \frac{L}{π} \frac{1 + 3 (LΩ)^2}{(1 + (LΩ)^2)^2},
           \qquad \int_0^∞ Φ(Ω)\,dΩ = σ^2 .

*Frozen turbulence.*  The field does not change while the rocket crosses it at the
speed ``V``: distance ``x = V t``, so ``ω = V Ω`` [rad/s] and the spectrum over time is
``Φ_t(ω) = Φ(ω/V)/V`` [m² s⁻² per rad s⁻¹], with the same variance σ².  (Valid while
σ and the mean wind are small against ``V``: 329 m/s at the apex, 995 m/s at burnout.)

Its share of the variance below ``u = LΩ`` has the closed form

.. math::  S(u) = \frac{σ^2}{π} \left(2 \arctan u − \frac{u}{1 + u^2}\right),
           \qquad S(∞) = σ^2 .

*Scale length* (MIL-F-8785C, for the transverse components): above 2000 ft
``L = 1750 ft`` (533.4 m); below 1000 ft ``L = h/(0.177 + 0.000823 h)^{1.2}`` (``h`` in
ft, at least 10 ft); linear in ``h`` between.  *Intensity* above 2000 ft: σ by the
probability of exceedance, from the standard's high-altitude chart
(:data:`HIGH_ALTITUDE_INTENSITY`; light turbulence is 10⁻², moderate 10⁻³, severe
10⁻⁵), linear in altitude between its rows.  Both feature points lie above 2000 ft
(about 1 km and 13 km); a configuration may set σ and ``L`` directly.

The realisation (spectral representation)
-----------------------------------------
A gust history is a sum of ``K`` cosines per component,

.. math::  w(t) = \sum_{k=1}^{K} a_k \cos(ω_k t + φ_k),

with the spectrum cut into ``K`` bands of ``u``: ``[0, u_1), [u_1, u_2), …,
[u_{K−1}, ∞)``, the inner edges log-spaced between ``u_min`` and ``u_max``.  Band ``k``
carries exactly its share of the variance, ``a_k² / 2 = S(u_k) − S(u_{k−1})``, so that
the variance of the realised process is σ² whatever ``K``; its frequency ``ω_k`` is drawn
inside the band with the density of the spectrum there (a uniform share of the band's
variance, inverted through ``S``), so that the expected spectrum of the realisations is
Dryden's exactly up to ``u_max``, and its phase ``φ_k`` uniformly on [0, 2π).  The last
band carries the whole tail above ``u_max`` (a share ``≈ 1/(π u_max)`` of σ², 0.3 % at the
default 100) at a frequency in [u_max, 2 u_max]: the highest frequency, which sets the
smallest step of the integration, stays bounded.

The history is smooth, so that the integrator stays adaptive, and it is a deterministic
function of (seed, index): the generator is NumPy's PCG64 seeded with
``SeedSequence([seed, index])``, so that a trajectory's gusts depend on its index alone,
never on how the trajectories are chunked.  One history resolves the spectrum only as
finely as its bands; an ensemble of them has Dryden's spectrum
(``tests/test_turbulence.py``: Welch estimates over many seeds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["FEET", "HIGH_ALTITUDE_SCALE", "HIGH_ALTITUDE_INTENSITY", "SEVERITY",
           "scale_length", "intensity", "dryden_psd", "dryden_variance_below",
           "GustHistory", "realise", "realise_many", "gust_velocity"]

FEET = 0.3048                       # metres per foot
HIGH_ALTITUDE_SCALE = 1750.0 * FEET  # transverse scale length above 2000 ft [m]

#: σ [ft/s] of MIL-F-8785C's high-altitude chart (Figure 7): altitudes [ft] and, per
#: probability of exceedance, the intensity at each (0 where the chart has none).
HIGH_ALTITUDE_INTENSITY = {
    "altitude_ft": (500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0,
                    55000.0, 65000.0, 75000.0, 80000.0),
    2e-1: (3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    1e-1: (4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    1e-2: (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    1e-3: (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    1e-4: (11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1),
    1e-5: (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
    1e-6: (18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2),
}

#: The probabilities of exceedance the standard names.
SEVERITY = {"light": 1e-2, "moderate": 1e-3, "severe": 1e-5}


def scale_length(altitude: float) -> float:
    """Transverse scale length ``L`` [m] at ``altitude`` [m] (MIL-F-8785C, module notes)."""
    if not (math.isfinite(altitude) and altitude >= 0.0):
        raise ValueError(f"altitude = {altitude!r} m: must be a finite number >= 0")
    h = max(altitude / FEET, 10.0)
    if h >= 2000.0:
        return HIGH_ALTITUDE_SCALE
    low = min(h, 1000.0) / (0.177 + 0.000823 * min(h, 1000.0)) ** 1.2 * FEET
    if h <= 1000.0:
        return low
    return low + (HIGH_ALTITUDE_SCALE - low) * (h - 1000.0) / 1000.0


def intensity(altitude: float, severity: str | float) -> float:
    """σ [m/s] of the high-altitude chart at ``altitude`` [m] (at least 2000 ft) for a
    severity (``"light"``, ``"moderate"``, ``"severe"``) or a probability of exceedance
    of the chart (2e-1 … 1e-6)."""
    p = SEVERITY.get(severity, severity) if isinstance(severity, str) else severity
    if p not in HIGH_ALTITUDE_INTENSITY:
        allowed = ", ".join([*SEVERITY, *(f"{k:g}" for k in HIGH_ALTITUDE_INTENSITY
                                          if k != "altitude_ft")])
        raise ValueError(f"severity = {severity!r}: must be one of {allowed}")
    h = altitude / FEET
    heights = HIGH_ALTITUDE_INTENSITY["altitude_ft"]
    if not (2000.0 <= h <= heights[-1]):
        raise ValueError(f"altitude = {altitude!r} m: the high-altitude chart covers "
                         f"{2000 * FEET:.0f} to {heights[-1] * FEET:.0f} m")
    return float(np.interp(h, heights, HIGH_ALTITUDE_INTENSITY[p])) * FEET


def _check(sigma: float, length: float, speed: float) -> None:
    for name, value in (("sigma", sigma), ("scale_length", length), ("speed", speed)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"{name} = {value!r}: must be a finite number >= 0")
    if length <= 0.0 or speed <= 0.0:
        raise ValueError(f"scale_length = {length!r} m and speed = {speed!r} m/s must be > 0")


def dryden_psd(omega, sigma: float, length: float, speed: float) -> np.ndarray:
    """One-sided Dryden PSD over time, ``Φ_t(ω) = Φ(ω/V)/V`` [m² s⁻² / (rad s⁻¹)], at the
    angular frequencies ``omega`` [rad/s]."""
    _check(sigma, length, speed)
    u = np.asarray(omega, dtype=float) * length / speed
    return sigma ** 2 * length / (math.pi * speed) * (1.0 + 3.0 * u * u) / (1.0 + u * u) ** 2


def dryden_variance_below(omega, sigma: float, length: float, speed: float) -> np.ndarray:
    """The variance [m²/s²] of the Dryden process at angular frequencies below ``omega``
    [rad/s] (``S(u)`` of the module notes, ``u = ωL/V``); σ² at ∞."""
    _check(sigma, length, speed)
    u = np.asarray(omega, dtype=float) * length / speed
    with np.errstate(invalid="ignore"):
        tail = np.where(np.isinf(u), 0.0, u / (1.0 + u * u))
    return sigma ** 2 / math.pi * (2.0 * np.arctan(u) - tail)


@dataclass(frozen=True)
class GustHistory:
    """The cosines of one trajectory's gusts: ``amplitude``, ``frequency`` [rad/s] and
    ``phase`` [rad], each (components, K); the gust of component c at time t is
    ``Σ_k amplitude[c, k] cos(frequency[c, k] t + phase[c, k])`` [m/s]."""

    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray


def realise(seed: int, index: int, *, sigma: float, length: float, speed: float,
            components: int = 2, terms: int = 48, u_min: float = 1e-2,
            u_max: float = 1e2) -> GustHistory:
    """The gust history of trajectory ``index`` under ``seed`` (module notes): ``terms``
    cosines per component, the inner band edges log-spaced over ``u = ωL/V`` in
    [``u_min``, ``u_max``]."""
    many = realise_many(seed, [index], sigma=sigma, length=length, speed=speed,
                        components=components, terms=terms, u_min=u_min, u_max=u_max)
    return GustHistory(many.amplitude[0], many.frequency[0], many.phase[0])


def realise_many(seed: int, indices, *, sigma: float, length: float, speed: float,
                 components: int = 2, terms: int = 48, u_min: float = 1e-2,
                 u_max: float = 1e2) -> GustHistory:
    """The histories of trajectories ``indices`` (a :class:`GustHistory` of arrays
    (N, components, terms)); each is :func:`realise`'s for its index, bit for bit,
    whichever other indices it is realised with."""
    if not (isinstance(terms, int) and terms >= 2):
        raise ValueError(f"terms = {terms!r}: must be an integer >= 2")
    if not (0.0 < u_min < u_max and math.isfinite(u_max)):
        raise ValueError(f"u_min = {u_min!r}, u_max = {u_max!r}: need 0 < u_min < u_max < inf")
    if not (isinstance(components, int) and components >= 1):
        raise ValueError(f"components = {components!r}: must be an integer >= 1")
    indices = [int(k) for k in np.atleast_1d(indices)]
    if int(seed) < 0 or any(k < 0 for k in indices):
        raise ValueError(f"seed = {seed!r} and the indices must be integers >= 0")
    _check(sigma, length, speed)
    to_omega = speed / length
    edges = np.concatenate([[0.0], np.geomspace(u_min, u_max, terms - 1), [np.inf]]) * to_omega
    share = np.diff(dryden_variance_below(edges, sigma, length, speed))
    amplitude = np.sqrt(2.0 * np.maximum(share, 0.0))
    draws = np.empty((2, len(indices), components, terms))
    for n, index in enumerate(indices):
        rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([int(seed), index])))
        draws[0, n] = rng.random((components, terms))
        draws[1, n] = rng.random((components, terms))
    # The frequency of band k at the variance fraction `draw` inside it: distributed as
    # the spectrum over the band, so that the expected spectrum is Dryden's exactly.
    below = dryden_variance_below(edges[:-1], sigma, length, speed)
    # The last band, [u_max, ∞), keeps the whole tail's variance but its frequency is
    # drawn as the spectrum over [u_max, 2 u_max]: a bounded highest frequency, which
    # bounds the step the integrator needs.
    top = dryden_variance_below(2.0 * edges[-2], sigma, length, speed)
    span = np.concatenate([share[:-1], [top - below[-1]]])
    target = (below + draws[0] * span) / sigma ** 2 if sigma > 0 else draws[0] * 0.0
    frequency = _invert_variance(target, edges[:-1] * length / speed,
                                 np.minimum(edges[1:], 2.0 * edges[-2]) * length / speed) * to_omega
    phase = 2.0 * math.pi * draws[1]
    shape = (len(indices), components, terms)
    return GustHistory(np.broadcast_to(amplitude, shape).copy(), frequency, phase)


def _invert_variance(fraction: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``u`` in [lo, hi] (broadcast) with ``S(u)/σ² = fraction``: a fixed 100 steps of
    bisection (on log u; the first band's, from 0, plain), each element on its own, so
    that the result of one does not depend on the others."""
    lo = np.broadcast_to(lo, fraction.shape).astype(float)
    hi = np.broadcast_to(hi, fraction.shape).astype(float)
    for _ in range(100):
        mid = np.where(lo > 0.0, np.sqrt(lo * hi), 0.5 * (lo + hi))
        low = (2.0 * np.arctan(mid) - mid / (1.0 + mid * mid)) / math.pi < fraction
        lo, hi = np.where(low, mid, lo), np.where(low, hi, mid)
    return 0.5 * (lo + hi)


def gust_velocity(history: GustHistory, t) -> np.ndarray:
    """The gust [m/s] of each component at the times ``t`` [s]: shape ``(components,) +
    shape(t)``."""
    t = np.asarray(t, dtype=float)
    arg = history.frequency[..., None] * t.ravel()[None, None, :] + history.phase[..., None]
    out = np.einsum("ck,ckt->ct", history.amplitude, np.cos(arg))
    return out.reshape((history.amplitude.shape[0],) + t.shape)
