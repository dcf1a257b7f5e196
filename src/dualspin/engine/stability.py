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
    ev = np.linalg.eigvals(np.asarray(jac, dtype=float))
    order = np.lexsort((ev.real, -ev.imag), axis=-1)
    return np.take_along_axis(ev, order, axis=-1)


def oscillation_modes(eigenvalues) -> np.ndarray:
    """Upper members of the complex pairs, largest frequency first (``mode 1``)."""
    ev = np.asarray(eigenvalues)
    upper = ev[ev.imag > 0]
    return upper[np.argsort(-upper.imag)]


def classify_equilibrium(eigenvalues, tol: float = 1e-9) -> str:
    """Name the type of an equilibrium from its eigenvalues (one set, shape ``(n,)``)."""
    ev = np.asarray(eigenvalues)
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
