"""Where the equilibrium of a hopf analysis is linearly stable along the air density.

Input: a hopf-study Dataset with ``eig_real`` [s⁻¹], the real parts of the eigenvalues
of the equilibrium over the dimension ``density`` [kg m⁻³] (and any number of modes).
Output: the growth rate g(ρ) = max Re λ [s⁻¹] over the modes (:func:`growth_rate`) and
the intervals of ρ where g < 0 (:func:`stable_intervals`), in the unit of the grid.
The equilibrium is linearly stable where every Re λ < 0, that is where g < 0.

Used by the Hopf figure (its stable and unstable equilibrium branch) and by the
projection-sequence panels of Figs. 6 and 8 (the shaded stable densities).  Raises
nothing of its own: a Dataset without ``eig_real`` over ``density`` is the caller's to
refuse.  No Matplotlib.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

__all__ = ["growth_rate", "stable_intervals", "sign_change"]


def growth_rate(ds: xr.Dataset) -> np.ndarray:
    """max Re λ [s⁻¹] over the modes of ``eig_real`` at each density of ``ds`` (NaN where
    no mode has a value): the equilibrium is linearly stable where it is negative."""
    real = ds["eig_real"].transpose("density", ...).values.astype(float)
    real = real.reshape(ds.sizes["density"], -1)
    finite = np.isfinite(real).any(axis=1)
    out = np.full(real.shape[0], np.nan)
    out[finite] = np.max(np.where(np.isfinite(real[finite]), real[finite], -np.inf), axis=1)
    return out


def sign_change(x: np.ndarray, g: np.ndarray, i: int) -> float:
    """The zero of ``g`` between grid values ``i − 1`` and ``i`` (both finite, of opposite
    sign) by linear interpolation: x₀ = x[i−1] + (x[i] − x[i−1]) g[i−1] / (g[i−1] − g[i])."""
    return float(x[i - 1] + (x[i] - x[i - 1]) * g[i - 1] / (g[i - 1] - g[i]))


def stable_intervals(x, growth) -> list[tuple[float, float]]:
    """The intervals of ``x`` where ``growth`` < 0, in increasing order.

    An end between two grid values where ``growth`` changes sign is put at its zero by
    linear interpolation (:func:`sign_change`); next to a NaN (no equilibrium found) or
    at the end of the grid the interval ends at the last grid value where it is known
    to be negative.
    """
    x = np.asarray(x, float)
    g = np.asarray(growth, float)
    order = np.argsort(x)
    x, g = x[order], g[order]
    out, start = [], None
    for i in range(x.size):
        stable = bool(np.isfinite(g[i]) and g[i] < 0 and np.isfinite(x[i]))
        known = i > 0 and np.isfinite(g[i - 1]) and np.isfinite(g[i])
        if stable and start is None:
            start = sign_change(x, g, i) if known else float(x[i])
        elif not stable and start is not None:
            out.append((start, sign_change(x, g, i) if known and g[i] >= 0 else float(x[i - 1])))
            start = None
    if start is not None:
        out.append((start, float(x[-1])))
    return out
