r"""The angular-motion right-hand side as a compiled kernel for batched integration.

The equations are those of :mod:`dualspin.model.equations` (``docs/model.md``, eq. 17),
written for one state at a time so that numba can compile them; the batched integrator
of the engine calls :func:`rocket_rhs_compiled` once per stage per trajectory, and the
variational equations of the periodic-orbit analysis call :func:`rocket_jacobian_compiled`
beside it.

A parameter set travels as one float64 vector ordered as :data:`PARAMETER_NAMES`:
the fields of :class:`~dualspin.model.RocketParameters` (SI units, see its table),
then ``lift_wind_axial`` (1 for ``lift_wind = "axial"``, 0 for ``"as_printed"``)
and ``divergence_bound`` [rad], the total angle of attack beyond which the motion
counts as divergent (:func:`rocket_divergence_compiled` > 0).

The kernels are plain ``@njit``, without a cache of their own: they are compiled into
the integration driver, whose on-disk cache entry is keyed by the source of this module
*and* of :mod:`~dualspin.model.parameters`, whose field order fixes the slot indices
frozen below (see :mod:`dualspin.engine._dop853`).  Numba's own cache would check this
file's stamp only.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .parameters import FIELD_SPECS, RocketParameters

__all__ = ["PARAMETER_NAMES", "parameter_vector", "rocket_rhs_compiled", "rocket_rhs_in_wind",
           "rocket_jacobian_compiled", "rocket_divergence_compiled",
           "rocket_delta1_rate_compiled", "rocket_delta2_rate_compiled"]

#: Order of the entries of a compiled parameter vector.
PARAMETER_NAMES: tuple[str, ...] = tuple(FIELD_SPECS) + ("lift_wind_axial", "divergence_bound")
_I = {name: k for k, name in enumerate(PARAMETER_NAMES)}


def parameter_vector(p: RocketParameters, divergence_bound: float = math.pi / 2) -> np.ndarray:
    """Pack ``p`` into vectors of shape ``p.shape + (len(PARAMETER_NAMES),)``.

    ``divergence_bound`` [rad] may be a number or an array broadcasting with ``p``.
    """
    shape = np.broadcast_shapes(p.shape, np.shape(divergence_bound))
    out = np.empty(shape + (len(PARAMETER_NAMES),))
    for name in FIELD_SPECS:
        out[..., _I[name]] = getattr(p, name)
    out[..., _I["lift_wind_axial"]] = 1.0 if p.lift_wind == "axial" else 0.0
    out[..., _I["divergence_bound"]] = divergence_bound
    return out


# Indices as module constants: numba freezes globals at compile time.
_SPEED, _SPIN, _CD, _CY, _RHO, _A, _CA = (_I[k] for k in (
    "speed", "spin_rate", "cd", "cl_alpha", "density", "inertia_transverse", "inertia_axial"))
_MZ0, _MZZ0, _MY, _MASS, _LEN, _DIAM, _LDAMP = (_I[k] for k in (
    "cm_alpha", "cm_q", "cm_magnus", "mass", "length", "diameter", "damping_length"))
_MZ2, _MZZ2, _CFW, _CN, _CM, _GAMMA = (_I[k] for k in (
    "cm_alpha3", "cm_q3", "canard_spin_momentum", "canard_force", "canard_moment", "canard_roll"))
_WX, _WY, _WZ, _AXIAL, _BOUND = (_I[k] for k in (
    "wx2", "wy2", "wz2", "lift_wind_axial", "divergence_bound"))


@njit
def _total_angle(c1, s1, c2, s2):
    """δ = arccos(cos δ1 cos δ2) [rad] from the cosines and sines, as atan2 (exact near 0)."""
    return math.atan2(math.sqrt(s1 * s1 + c1 * c1 * s2 * s2), c1 * c2)


@njit(inline="always")
def _shared_terms(x, p):
    """:func:`_shared_terms_in_wind` in the parameters' own wind ``(w_y2, w_z2)``."""
    return _shared_terms_in_wind(x, p, p[_WY], p[_WZ])


@njit(inline="always")
def _shared_terms_in_wind(x, p, wy2, wz2):
    """The quantities of eq. 17 that the right-hand side and its Jacobian both use, in
    the transverse wind ``(wy2, wz2)`` [m/s] (the other parameters from ``p``).

    Inlined into both (``inline="always"``): returned as a tuple from a separate
    function, they cost a third more per evaluation.

    Returns ``(c1, s1, c2, s2, t2, ωη, ωζ, w_y2, w_z2, u, v_r, q, K, P, v_rx, v_ry, v_rz,
    δ)``: ``c_i, s_i = cos δi, sin δi``, ``t2 = tan δ2``; the rates [rad/s]; the wind
    components [m/s]; ``u = V − w_x2`` and the airspeed ``v_r`` [m/s]; ``q = ρπd²/8``
    [kg/m]; ``K = q l/A`` [m⁻²] (``K v_r²`` in s⁻²); the spin coupling
    ``P = (C ω_A + C_fw)/A`` [rad/s]; the air-relative velocity ``(v_rx, v_ry, v_rz)``
    in the body frame [m/s]; the total angle of attack ``δ`` [rad].
    """
    c1, s1 = math.cos(x[0]), math.sin(x[0])
    c2, s2 = math.cos(x[1]), math.sin(x[1])
    u = p[_SPEED] - p[_WX]
    q = p[_RHO] * math.pi * p[_DIAM] ** 2 / 8.0
    return (c1, s1, c2, s2, s2 / c2, x[2], x[3], wy2, wz2, u,
            math.sqrt(u * u + wy2 * wy2 + wz2 * wz2), q, q * p[_LEN] / p[_A],
            (p[_CA] * p[_SPIN] + p[_CFW]) / p[_A],
            u * c1 * c2 - wy2 * s1 * c2 - wz2 * s2, -u * s1 - wy2 * c1,
            -u * c1 * s2 + wy2 * s1 * s2 - wz2 * c2, _total_angle(c1, s1, c2, s2))


@njit
def rocket_rhs_compiled(x, p, out):
    """Write ``dx/dt`` of the state ``x = (δ1, δ2, ωη, ωζ)`` into ``out`` (eq. 17)."""
    rocket_rhs_in_wind(x, p, p[_WY], p[_WZ], out)


@njit(inline="always")
def rocket_rhs_in_wind(x, p, wy2, wz2, out):
    """:func:`rocket_rhs_compiled` in the transverse wind ``(wy2, wz2)`` [m/s] instead of
    the parameters' own: the right-hand side of a wind that changes with time."""
    (c1, s1, c2, s2, t2, we, wz, wy2, wz2, u, vr, q, K, P, vrx, vry, vrz,
     delta) = _shared_terms_in_wind(x, p, wy2, wz2)
    mz = p[_MZ0] + p[_MZ2] * delta * delta
    mzz = p[_MZZ0] + p[_MZZ2] * delta * delta
    if p[_AXIAL] != 0.0:
        ky = vrx
        kz = vrx
    else:
        ky = vry
        kz = vrz
    cg, sg = math.cos(p[_GAMMA]), math.sin(p[_GAMMA])
    cy, cn, vr2 = p[_CY], p[_CN], vr * vr
    fy = (q * p[_CD] * vr * wy2 + q * cy * (vr2 * c2 * s1 + ky * wy2)
          + q * vr2 * cn * (c1 * cg - s1 * s2 * sg))
    fz = q * p[_CD] * vr * wz2 + q * cy * (vr2 * s2 + kz * wz2) + q * vr2 * cn * c2 * sg
    mv = p[_MASS] * p[_SPEED]
    ell, magnus = p[_LDAMP], p[_DIAM] * p[_SPIN] * p[_MY]
    out[0] = wz / c2 - fy / mv
    out[1] = -we - fz / (mv * c1)
    out[2] = (K * (vr * vrz * mz - ell * vr * we * mzz - vry * magnus)
              - P * wz + wz * wz * t2 - K * vr2 * p[_CM] * sg)
    out[3] = (K * (-vr * vry * mz - ell * vr * wz * mzz - vrz * magnus)
              + P * we - wz * we * t2 + K * vr2 * p[_CM] * cg)


@njit
def rocket_jacobian_compiled(x, p, out):
    r"""Write the Jacobian ``out[i, j] = ∂f_i/∂x_j`` of eq. 17 at the state ``x`` into ``out`` (4, 4).

    Units: row ``i`` is in the unit of ``dx_i/dt``, column ``j`` per unit of ``x_j``
    (1/s, rad/s per rad/s, 1/s², 1/s).  The terms are those of
    :func:`dualspin.model.equations.jacobian`: with ``δ = arccos(c1 c2)``,
    ``∂(δ²)/∂δ1 = 2 δ s1 c2 / sin δ`` and ``∂(δ²)/∂δ2 = 2 δ c1 s2 / sin δ``
    (``δ / sin δ → 1`` as ``δ → 0``), ``∂v_rη/∂δ2 = 0``, and the rate columns
    ``∂ω_η'/∂ω_η = −K L v_r m_zz``, ``∂ω_η'/∂ω_ζ = −P + 2 ω_ζ t2``,
    ``∂ω_ζ'/∂ω_η = P − ω_ζ t2``, ``∂ω_ζ'/∂ω_ζ = −K L v_r m_zz − ω_η t2``.
    """
    (c1, s1, c2, s2, t2, we, wz, wy2, wz2, u, vr, q, K, P, vrx, vry, vrz,
     delta) = _shared_terms(x, p)
    delta_over_sin = delta / math.sin(delta) if delta != 0.0 else 1.0
    mz3, mzz3 = p[_MZ2], p[_MZZ2]
    mz = p[_MZ0] + mz3 * delta * delta
    mzz = p[_MZZ0] + mzz3 * delta * delta
    # Partial derivatives of the air-relative velocity components (∂v_rη/∂δ2 = 0).
    vrx_1 = -u * s1 * c2 - wy2 * c1 * c2
    vrx_2 = -u * c1 * s2 + wy2 * s1 * s2 - wz2 * c2
    vry_1 = -u * c1 + wy2 * s1
    vrz_1 = u * s1 * s2 + wy2 * c1 * s2
    vrz_2 = -u * c1 * c2 + wy2 * s1 * c2 + wz2 * s2
    dsq_1 = 2.0 * s1 * c2 * delta_over_sin
    dsq_2 = 2.0 * c1 * s2 * delta_over_sin
    if p[_AXIAL] != 0.0:
        kz = vrx
        ky_1, ky_2, kz_1, kz_2 = vrx_1, vrx_2, vrx_1, vrx_2
    else:
        kz = vrz
        ky_1, ky_2, kz_1, kz_2 = vry_1, 0.0, vrz_1, vrz_2
    cg, sg = math.cos(p[_GAMMA]), math.sin(p[_GAMMA])
    cy, cn, vr2 = p[_CY], p[_CN], vr * vr
    fz = q * p[_CD] * vr * wz2 + q * cy * (vr2 * s2 + kz * wz2) + q * vr2 * cn * c2 * sg
    fy_1 = q * cy * (vr2 * c2 * c1 + ky_1 * wy2) + q * vr2 * cn * (-s1 * cg - c1 * s2 * sg)
    fy_2 = q * cy * (-vr2 * s2 * s1 + ky_2 * wy2) + q * vr2 * cn * (-s1 * c2 * sg)
    fz_1 = q * cy * (kz_1 * wz2)
    fz_2 = q * cy * (vr2 * c2 + kz_2 * wz2) - q * vr2 * cn * s2 * sg
    mv = p[_MASS] * p[_SPEED]
    ell, magnus = p[_LDAMP], p[_DIAM] * p[_SPIN] * p[_MY]
    out[0, 0] = -fy_1 / mv
    out[0, 1] = wz * s2 / (c2 * c2) - fy_2 / mv
    out[0, 2] = 0.0
    out[0, 3] = 1.0 / c2
    out[1, 0] = -(fz_1 * c1 + fz * s1) / (mv * c1 * c1)
    out[1, 1] = -fz_2 / (mv * c1)
    out[1, 2] = -1.0
    out[1, 3] = 0.0
    out[2, 0] = K * (vr * (vrz_1 * mz + vrz * mz3 * dsq_1) - ell * vr * we * mzz3 * dsq_1
                     - vry_1 * magnus)
    out[3, 0] = K * (-vr * (vry_1 * mz + vry * mz3 * dsq_1) - ell * vr * wz * mzz3 * dsq_1
                     - vrz_1 * magnus)
    out[2, 1] = (K * (vr * (vrz_2 * mz + vrz * mz3 * dsq_2) - ell * vr * we * mzz3 * dsq_2)
                 + wz * wz / (c2 * c2))
    out[3, 1] = (K * (-vr * vry * mz3 * dsq_2 - ell * vr * wz * mzz3 * dsq_2 - vrz_2 * magnus)
                 - wz * we / (c2 * c2))
    out[2, 2] = -K * ell * vr * mzz
    out[2, 3] = -P + 2.0 * wz * t2
    out[3, 2] = P - wz * t2
    out[3, 3] = -K * ell * vr * mzz - we * t2


@njit
def rocket_divergence_compiled(x, p):
    """Total angle of attack minus the divergence bound [rad]; > 0 means divergent."""
    return _total_angle(math.cos(x[0]), math.sin(x[0]), math.cos(x[1]), math.sin(x[1])) - p[_BOUND]


@njit
def rocket_delta1_rate_compiled(x, p):
    """dδ1/dt [rad/s]: crossed from positive to negative at the maxima of δ1.

    The surface dδ1/dt = 0 is the Poincaré section of the δ1 sequences: a limit cycle
    crosses it at one point per turn (its upper extreme), a decaying motion at a
    sequence of points that closes on the equilibrium, and it needs no knowledge of
    where the equilibrium lies.
    """
    out = np.empty(4)
    rocket_rhs_compiled(x, p, out)
    return out[0]


@njit
def rocket_delta2_rate_compiled(x, p):
    """dδ2/dt [rad/s]: the section of the δ2 sequences (maxima of δ2)."""
    out = np.empty(4)
    rocket_rhs_compiled(x, p, out)
    return out[1]
