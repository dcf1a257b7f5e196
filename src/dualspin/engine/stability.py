"""Eigenvalues of a Jacobian and the classification of an equilibrium.

Classification by Lyapunov's first method (linearisation):

* all ``Re λ < 0``: stable — a *focus* if any eigenvalue is complex, else a *node*;
* all ``Re λ > 0``: unstable focus / node;
* real parts of both signs: *saddle* (saddle-focus if complex eigenvalues occur);
* any ``|Re λ| ≤ tol``: *non-hyperbolic* (linearisation undecided, e.g. a Hopf point).
"""

from __future__ import annotations

import numpy as np

__all__ = ["sorted_eigenvalues", "oscillation_modes", "classify_equilibrium", "CLASSES"]

CLASSES = ("stable focus", "stable node", "unstable focus", "unstable node",
           "saddle", "saddle-focus", "non-hyperbolic")


def sorted_eigenvalues(jac) -> np.ndarray:
    """Eigenvalues of ``jac`` (shape ``(..., n, n)``), ordered by decreasing imaginary part.

    For a real matrix with complex pairs this puts the upper halves of the pairs
    first, the one of larger frequency leading; pair ``k`` is then
    ``(λ[k], λ[n-1-k])`` for pairs ordered from the largest frequency.
    """
    J = np.asarray(jac, dtype=float)
    if J.ndim < 2 or J.shape[-1] != J.shape[-2]:
        raise ValueError(f"jac must have shape (..., n, n), got {J.shape}")
    bad = np.argwhere(~np.isfinite(J))
    if bad.size:
        where = tuple(int(i) for i in bad[0])
        raise ValueError(f"jac{list(where)} = {float(J[where])!r}: the Jacobian must be finite "
                         f"({bad.shape[0]} non-finite entries)")
    ev = np.linalg.eigvals(J)
    order = np.lexsort((ev.real, -ev.imag), axis=-1)
    return np.take_along_axis(ev, order, axis=-1)


def oscillation_modes(eigenvalues) -> np.ndarray:
    """Upper members of the complex pairs, largest frequency first (``mode 1``)."""
    ev = np.asarray(eigenvalues)
    upper = ev[ev.imag > 0]
    return upper[np.argsort(-upper.imag)]


def classify_equilibrium(eigenvalues, tol: float = 1e-9) -> str:
    """Name the type of an equilibrium from its eigenvalues (one set, shape ``(n,)``).

    ``tol`` (relative to ``max(1, max|λ|)``) is the band around the imaginary axis
    counted as non-hyperbolic, and around the real axis counted as real.
    """
    ev = np.asarray(eigenvalues, dtype=complex)
    if ev.ndim != 1 or ev.size < 1:
        raise ValueError(f"eigenvalues must be one non-empty set, shape (n,), got {ev.shape}")
    bad = np.flatnonzero(~np.isfinite(ev))
    if bad.size:
        raise ValueError(f"eigenvalues[{int(bad[0])}] = {complex(ev[bad[0]])!r}: every "
                         "eigenvalue must be finite to classify the equilibrium")
    if not (np.isfinite(tol) and 0 <= tol < 1):
        raise ValueError(f"tol = {tol!r}: must be a number in [0, 1)")
    re = ev.real
    scale = max(1.0, float(np.max(np.abs(ev))))
    if np.any(np.abs(re) <= tol * scale):
        return "non-hyperbolic"
    complex_ = bool(np.any(np.abs(ev.imag) > tol * scale))
    if np.all(re < 0):
        return "stable focus" if complex_ else "stable node"
    if np.all(re > 0):
        return "unstable focus" if complex_ else "unstable node"
    return "saddle-focus" if complex_ else "saddle"
