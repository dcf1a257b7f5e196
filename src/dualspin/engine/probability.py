r"""Probabilities estimated from Bernoulli trials: Wilson intervals, sample sizes, quantiles.

A Monte Carlo estimate of a probability is a count: ``k`` of ``n`` independent trials
(trajectories) had the event (divergence).  Its 95 % interval is Wilson's score
interval,

.. math::  \frac{\hat p + z^2/2n}{1 + z^2/n} \pm
           \frac{z}{1 + z^2/n} \sqrt{\frac{\hat p (1 - \hat p)}{n} + \frac{z^2}{4 n^2}},
           \qquad \hat p = k/n,

with ``z`` the normal quantile (1.96 for 95 %).  Unlike the normal (Wald) interval it
stays inside [0, 1] and does not shrink to nothing at ``k = 0`` or ``k = n``.  Its width
is largest at ``p̂ = 1/2``, where it is ``z / sqrt(n + z²)``; the smallest ``n`` whose
every interval is at most ``w`` wide is therefore ``ceil(z² (1/w² − 1))``
(:func:`samples_for_width`): 381 trials for ``w = 0.1``, 1 533 for ``w = 0.05``.

A quantile of the distribution the trials sample (the mean wind at which P = 1 %, say)
is estimated by an order statistic, and its interval is distribution-free: the r-th
smallest of ``n`` values lies below the q-quantile with probability ``P(B ≥ r)``,
``B ~ Binomial(n, q)`` (:func:`quantile_interval`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import binom

__all__ = ["Z95", "wilson_interval", "samples_for_width", "largest_width",
           "empirical_quantile", "quantile_ranks", "quantile_interval"]

#: The two-sided 95 % quantile of the standard normal distribution.
Z95 = 1.959963984540054


def wilson_interval(k, n, z: float = Z95) -> tuple[np.ndarray, np.ndarray]:
    """Wilson's interval ``(lower, upper)`` of the probability estimated by ``k`` events in
    ``n`` trials (arrays broadcast; ``n`` ≥ 1, 0 ≤ ``k`` ≤ ``n``)."""
    k = np.asarray(k, dtype=float)
    n = np.asarray(n, dtype=float)
    if np.any(n < 1) or np.any(k < 0) or np.any(k > n):
        raise ValueError(f"wilson_interval: need n >= 1 and 0 <= k <= n, got k = {k!r}, "
                         f"n = {n!r}")
    p = k / n
    scale = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / scale
    half = z / scale * np.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n))
    # exact where rounding would not be: [0, .] at k = 0, [., 1] at k = n, p̂ inside
    lower = np.where(k == 0, 0.0, np.minimum(np.clip(centre - half, 0.0, 1.0), p))
    upper = np.where(k == n, 1.0, np.maximum(np.clip(centre + half, 0.0, 1.0), p))
    return lower, upper


def largest_width(n: int, z: float = Z95) -> float:
    """The widest Wilson interval of ``n`` trials (at ``p̂ = 1/2``): ``z / sqrt(n + z²)``."""
    return z / math.sqrt(n + z * z)


def samples_for_width(width: float, z: float = Z95) -> int:
    """The fewest trials whose every Wilson interval is at most ``width`` wide (module notes)."""
    if not (isinstance(width, int | float) and 0.0 < width < 1.0):
        raise ValueError(f"width = {width!r}: must be a number in (0, 1)")
    n = max(1, math.ceil(z * z * (1.0 / (width * width) - 1.0) - 1e-9))
    while largest_width(n, z) > width:      # guard the rounding of the closed form
        n += 1
    return n


def empirical_quantile(values: np.ndarray, q: float) -> float:
    """The q-quantile of a sample as its order statistic ``⌈q n⌉`` (1-based): the smallest
    value at or below which at least a share ``q`` of the sample lies.  ``values`` may hold
    ±inf (below or above a searched range); NaN (unknown) is not allowed."""
    v = np.sort(np.asarray(values, dtype=float))
    if v.size == 0 or np.isnan(v).any():
        raise ValueError("empirical_quantile: needs a non-empty sample without NaN")
    if not 0.0 < q < 1.0:
        raise ValueError(f"q = {q!r}: must be in (0, 1)")
    return float(v[max(1, math.ceil(q * v.size - 1e-12)) - 1])


def quantile_ranks(n: int, q: float, level: float = 0.95) -> tuple[int, int]:
    """The 1-based ranks ``(r, s)`` of the order statistics that bound the q-quantile of
    ``n`` values with probability at least ``level``, from the Binomial(n, q) tails of
    ``(1 − level)/2`` each: ``P(B ≤ r − 1) ≤ tail`` and ``P(B ≥ s) ≤ tail``.  ``r = 0``
    or ``s = n + 1`` where ``n`` values are too few to bound that side."""
    tail = (1.0 - level) / 2.0
    return int(binom.ppf(tail, n, q)), int(binom.ppf(1.0 - tail, n, q)) + 1


def quantile_interval(values: np.ndarray, q: float, level: float = 0.95) -> tuple[float, float]:
    """A distribution-free interval ``[v_(r), v_(s)]`` of order statistics that holds the
    q-quantile with probability at least ``level`` (:func:`quantile_ranks`); −inf or +inf
    where the sample is too small to bound that side."""
    v = np.sort(np.asarray(values, dtype=float))
    n = v.size
    if n == 0 or np.isnan(v).any():
        raise ValueError("quantile_interval: needs a non-empty sample without NaN")
    r, s = quantile_ranks(n, q, level)
    lower = v[r - 1] if r >= 1 else -math.inf
    upper = v[s - 1] if s <= n else math.inf
    return float(lower), float(upper)
