r"""McCoy's linear theory of the angular motion: the stability factors Sg and Sd from
the rocket's Jacobian (docs/linear_theory.md).

Without wind the linearised motion about the undisturbed flight is rotationally
symmetric, and with the complex angle of attack and the complex transverse rate

.. math::  z = δ_1 + i δ_2, \qquad w = ω_ζ − i ω_η

the four real equations are two complex ones, ``(z, w)' = C (z, w)`` with a complex
2×2 matrix ``C`` (:func:`complex_form`).  Eliminating ``w`` gives one complex
second-order equation, in McCoy's form (Modern Exterior Ballistics, ch. 9–10, written
in time rather than in arc length)

.. math::  z'' + (H − iP) z' − (M + iPT) z = 0,

so that ``H − iP = −tr C`` and ``M + iPT = −det C``: ``H`` [s⁻¹] the damping sum,
``P`` [s⁻¹] the gyroscopic (spin) coupling, ``M`` [s⁻²] the static moment (negative for
a statically stable rocket) and ``T`` [s⁻¹] the lift and Magnus coupling.  The modes are
the roots of λ² + (H − iP)λ − (M + iPT) = 0, each a mode of the real system with its
conjugate; the gyroscopic and dynamic stability factors

.. math::  S_g = P^2 / (4M), \qquad S_d = 2T / H

are ratios, the same in time as in arc length.  A root crosses the imaginary axis,
λ = iω, exactly where ``−ω² + Pω − M = 0`` and ``Hω = PT``, i.e. where

.. math::  1/S_g = S_d (2 − S_d),

at the frequency ω = PT/H: the classical stability boundary is the locus of the Hopf
points of the equilibrium.  Both modes decay iff ``H > 0`` and ``1/S_g < S_d(2 − S_d)``.

Nothing here needs the rocket's equations beyond the Jacobian and the state order
``(δ1, δ2, ωη, ωζ)``; :func:`complex_form` reports how far a Jacobian is from the
symmetric form (``asymmetry``: zero without wind, growing with it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["LinearTheory", "complex_form", "linear_theory"]


def _complex(y: np.ndarray) -> tuple[complex, complex]:
    """A real state (δ1, δ2, ωη, ωζ) as (z, w) = (δ1 + iδ2, ωζ − iωη)."""
    return complex(y[0], y[1]), complex(y[3], -y[2])


#: The real states of z = 1, z = i, w = 1 and w = i.
_BASIS = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                   [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, -1.0, 0.0]])


def complex_form(jac) -> tuple[np.ndarray, float]:
    """The complex 2×2 matrix ``C`` of the real 4×4 Jacobian ``jac`` in (z, w), and its
    asymmetry: the largest difference between ``jac`` applied to ``i·v`` and ``i`` times
    ``jac`` applied to ``v``, over the basis, relative to the largest entry of ``jac``
    (zero for a rotationally symmetric Jacobian, rounding aside)."""
    J = np.asarray(jac, dtype=float)
    if J.shape != (4, 4) or not np.all(np.isfinite(J)):
        raise ValueError(f"Jacobian of shape {J.shape}: must be a finite 4x4 matrix in the "
                         "state (delta1, delta2, omega_eta, omega_zeta)")
    images = [_complex(J @ e) for e in _BASIS]
    C = np.array([[images[0][0], images[2][0]], [images[0][1], images[2][1]]])
    off = max(abs(images[1][k] - 1j * images[0][k]) for k in range(2))
    off = max(off, max(abs(images[3][k] - 1j * images[2][k]) for k in range(2)))
    scale = float(np.max(np.abs(J))) or 1.0
    return C, off / scale


@dataclass(frozen=True)
class LinearTheory:
    """McCoy's coefficients, stability factors and modes of one linearised motion.

    ``H``, ``P``, ``T`` [s⁻¹], ``M`` [s⁻²]; ``Sg``, ``Sd`` dimensionless; ``modes`` the two
    complex roots λ [s⁻¹] (real part: the damping rate, negative when decaying;
    imaginary part: the frequency of the complex angle, its sign the sense of rotation),
    the fast one (larger |Im λ|) first.  ``asymmetry`` is :func:`complex_form`'s.
    """

    H: float
    P: float
    M: float
    T: float
    modes: tuple[complex, complex]
    asymmetry: float

    @property
    def Sg(self) -> float:
        """Gyroscopic stability factor P²/(4M) (NaN where M = 0)."""
        return self.P ** 2 / (4.0 * self.M) if self.M else math.nan

    @property
    def Sd(self) -> float:
        """Dynamic stability factor 2T/H (NaN where H = 0)."""
        return 2.0 * self.T / self.H if self.H else math.nan

    @property
    def margin(self) -> float:
        """``Sd(2 − Sd) − 1/Sg``: positive where both modes decay (with H > 0), zero on the
        stability boundary."""
        return self.Sd * (2.0 - self.Sd) - 4.0 * self.M / self.P ** 2 if self.P else math.nan

    @property
    def boundary_frequency(self) -> float:
        """ω = PT/H [rad s⁻¹]: the frequency of the mode that crosses at the boundary."""
        return self.P * self.T / self.H if self.H else math.nan

    @property
    def stable(self) -> bool:
        """Whether both modes decay (both damping rates negative)."""
        return all(lam.real < 0 for lam in self.modes)


def linear_theory(jac) -> LinearTheory:
    """McCoy's linear theory of the 4×4 Jacobian ``jac`` (module notes).

    ``T`` needs ``P ≠ 0``: without spin coupling it is NaN (and so are Sd and the
    margin), while the modes stay defined.
    """
    C, asymmetry = complex_form(jac)
    trace = C[0, 0] + C[1, 1]
    det = C[0, 0] * C[1, 1] - C[0, 1] * C[1, 0]
    H, P = -trace.real, trace.imag
    M = -det.real
    T = -det.imag / P if P else math.nan
    root = np.sqrt(trace * trace - 4.0 * det + 0j)
    modes = sorted(((trace + root) / 2.0, (trace - root) / 2.0), key=lambda lam: -abs(lam.imag))
    return LinearTheory(float(H), float(P), float(M), float(T), (complex(modes[0]),
                        complex(modes[1])), float(asymmetry))
