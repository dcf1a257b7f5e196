r"""Right-hand side and analytic Jacobian of the angular-motion ODE (docs/model.md, 'Equations of motion').

State ``x = (δ1, δ2, ωη, ωζ)`` [rad, rad, rad/s, rad/s] in the last axis of an array
of any leading shape; parameter fields broadcast against the leading shape.

With ``c_i = cos δ_i``, ``s_i = sin δ_i``, ``t2 = tan δ2``, ``u = v − w_x2``,
``q = ρS/2`` and ``K = q l / A``:

.. math::

    v_{rξ} &= u c_1 c_2 − w_{y2} s_1 c_2 − w_{z2} s_2 \\
    v_{rη} &= −u s_1 − w_{y2} c_1 \\
    v_{rζ} &= −u c_1 s_2 + w_{y2} s_1 s_2 − w_{z2} c_2 \\
    F_{y2} &= q c_x v_r w_{y2} + q c_y (v_r^2 c_2 s_1 + K_y w_{y2})
              + q v_r^2 C_{Nδ}δ_C (c_1 \cos γ_f − s_1 s_2 \sin γ_f) \\
    F_{z2} &= q c_x v_r w_{z2} + q c_y (v_r^2 s_2 + K_z w_{z2})
              + q v_r^2 C_{Nδ}δ_C c_2 \sin γ_f \\
    δ_1' &= ω_ζ / c_2 − F_{y2}/(m v) \\
    δ_2' &= −ω_η − F_{z2}/(m v c_1) \\
    ω_η' &= K[v_r v_{rζ} m_z − L v_r ω_η m_{zz} − d v_{rη} ω_{aξ} m_y]
            − P ω_ζ + ω_ζ^2 t_2 − K v_r^2 C_{Mδ}δ_C \sin γ_f \\
    ω_ζ' &= K[−v_r v_{rη} m_z − L v_r ω_ζ m_{zz} − d v_{rζ} ω_{aξ} m_y]
            + P ω_η − ω_ζ ω_η t_2 + K v_r^2 C_{Mδ}δ_C \cos γ_f

with ``m_z = m_z0 + m_z2 δ²``, ``m_zz = m_zz0 + m_zz2 δ²`` and the total angle of attack
``δ = arccos(c1 c2)``, computed as ``atan2(sqrt(s1² + c1² s2²), c1 c2)`` so that it
keeps full precision near zero.  ``K_y = K_z = v_rξ`` by default; ``lift_wind =
"as_printed"`` takes ``K_y = v_rη``, ``K_z = v_rζ``.
"""

from __future__ import annotations

import numpy as np

from .parameters import RocketParameters

__all__ = ["rhs", "jacobian", "total_angle_of_attack", "air_relative_velocity",
           "air_relative_angle_of_attack", "STATE_NAMES", "STATE_UNITS"]

STATE_NAMES = ("delta1", "delta2", "omega_eta", "omega_zeta")
STATE_UNITS = ("rad", "rad", "rad s-1", "rad s-1")


def total_angle_of_attack(delta1, delta2):
    """Total angle of attack δ = arccos(cos δ1 cos δ2) [rad], accurate near zero."""
    c1, s1, s2, c2 = np.cos(delta1), np.sin(delta1), np.sin(delta2), np.cos(delta2)
    return np.arctan2(np.sqrt(s1 * s1 + c1 * c1 * s2 * s2), c1 * c2)


def air_relative_velocity(c1, s1, c2, s2, p: RocketParameters):
    """Components (v_rξ, v_rη, v_rζ) of the air-relative velocity in the axis frame [m/s]."""
    u, wy, wz = p.speed - p.wx2, p.wy2, p.wz2
    return (u * c1 * c2 - wy * s1 * c2 - wz * s2,
            -u * s1 - wy * c1,
            -u * c1 * s2 + wy * s1 * s2 - wz * c2)


def air_relative_angle_of_attack(x, p: RocketParameters):
    """Angle between the rocket axis and the air-relative velocity, arccos(v_rξ / v_r) [rad]."""
    x = np.asarray(x, dtype=float)
    d1, d2 = x[..., 0], x[..., 1]
    vrx, _, _ = air_relative_velocity(np.cos(d1), np.sin(d1), np.cos(d2), np.sin(d2), p)
    return np.arccos(np.clip(vrx / p.airspeed, -1.0, 1.0))


class _Terms:
    """Intermediate quantities shared by the right-hand side and its Jacobian."""

    def __init__(self, x: np.ndarray, p: RocketParameters):
        x = np.asarray(x, dtype=float)
        if x.shape[-1:] != (4,):
            raise ValueError(f"state x must have last axis of length 4, got shape {x.shape}")
        d1, d2, self.we, self.wz = np.moveaxis(x, -1, 0)
        self.c1, self.s1 = np.cos(d1), np.sin(d1)
        self.c2, self.s2 = np.cos(d2), np.sin(d2)
        self.t2 = self.s2 / self.c2
        self.u = p.speed - p.wx2
        self.vr = p.airspeed
        self.q = p.dynamic_factor
        self.K = self.q * p.length / p.inertia_transverse
        self.P = p.spin_coupling
        c1, s1, c2, s2 = self.c1, self.s1, self.c2, self.s2
        self.vrx, self.vry, self.vrz = air_relative_velocity(c1, s1, c2, s2, p)
        sin_delta = np.sqrt(s1 * s1 + c1 * c1 * s2 * s2)
        self.delta = np.arctan2(sin_delta, c1 * c2)
        self.delta_over_sin = 1.0 / np.sinc(self.delta / np.pi)
        self.mz = p.cm_alpha + p.cm_alpha3 * self.delta ** 2
        self.mzz = p.cm_q + p.cm_q3 * self.delta ** 2
        if p.lift_wind == "axial":
            self.Ky = self.Kz = self.vrx
        else:
            self.Ky, self.Kz = self.vry, self.vrz


def rhs(x, p: RocketParameters) -> np.ndarray:
    """Time derivative of the state ``x`` (shape ``(..., 4)``) [rad/s, rad/s²]."""
    T = _Terms(x, p)
    q, vr, K = T.q, T.vr, T.K
    cg, sg = np.cos(p.canard_roll), np.sin(p.canard_roll)
    fy = (q * p.cd * vr * p.wy2 + q * p.cl_alpha * (vr**2 * T.c2 * T.s1 + T.Ky * p.wy2)
          + q * vr**2 * p.canard_force * (T.c1 * cg - T.s1 * T.s2 * sg))
    fz = (q * p.cd * vr * p.wz2 + q * p.cl_alpha * (vr**2 * T.s2 + T.Kz * p.wz2)
          + q * vr**2 * p.canard_force * T.c2 * sg)
    mv = p.mass * p.speed
    ell = p.damping_length
    dd1 = T.wz / T.c2 - fy / mv
    dd2 = -T.we - fz / (mv * T.c1)
    dwe = (K * (vr * T.vrz * T.mz - ell * vr * T.we * T.mzz - p.diameter * T.vry * p.spin_rate * p.cm_magnus)
           - T.P * T.wz + T.wz**2 * T.t2 - K * vr**2 * p.canard_moment * sg)
    dwz = (K * (-vr * T.vry * T.mz - ell * vr * T.wz * T.mzz - p.diameter * T.vrz * p.spin_rate * p.cm_magnus)
           + T.P * T.we - T.wz * T.we * T.t2 + K * vr**2 * p.canard_moment * cg)
    shape = np.broadcast_shapes(np.shape(dd1), np.shape(dd2), np.shape(dwe), np.shape(dwz))
    return np.stack([np.broadcast_to(a, shape) for a in (dd1, dd2, dwe, dwz)], axis=-1)


def jacobian(x, p: RocketParameters) -> np.ndarray:
    """Analytic Jacobian ∂f/∂x, shape ``(..., 4, 4)``; row i is ∂f_i/∂x_j."""
    T = _Terms(x, p)
    q, vr, K = T.q, T.vr, T.K
    u, wy, wz = T.u, p.wy2, p.wz2
    c1, s1, c2, s2, t2 = T.c1, T.s1, T.c2, T.s2, T.t2
    we, wzr = T.we, T.wz
    cg, sg = np.cos(p.canard_roll), np.sin(p.canard_roll)

    # Partial derivatives of the air-relative velocity components.
    vrx_1 = -u * s1 * c2 - wy * c1 * c2
    vrx_2 = -u * c1 * s2 + wy * s1 * s2 - wz * c2
    vry_1 = -u * c1 + wy * s1
    vry_2 = 0.0
    vrz_1 = u * s1 * s2 + wy * c1 * s2
    vrz_2 = -u * c1 * c2 + wy * s1 * c2 + wz * s2
    # d(δ²)/dδ1 = 2 δ s1 c2 / sin δ,  d(δ²)/dδ2 = 2 δ c1 s2 / sin δ.
    dsq_1 = 2.0 * s1 * c2 * T.delta_over_sin
    dsq_2 = 2.0 * c1 * s2 * T.delta_over_sin
    if p.lift_wind == "axial":
        ky_1, ky_2, kz_1, kz_2 = vrx_1, vrx_2, vrx_1, vrx_2
    else:
        ky_1, ky_2, kz_1, kz_2 = vry_1, vry_2, vrz_1, vrz_2

    fz = (q * p.cd * vr * wz + q * p.cl_alpha * (vr**2 * s2 + T.Kz * wz)
          + q * vr**2 * p.canard_force * c2 * sg)
    fy_1 = (q * p.cl_alpha * (vr**2 * c2 * c1 + ky_1 * wy)
            + q * vr**2 * p.canard_force * (-s1 * cg - c1 * s2 * sg))
    fy_2 = q * p.cl_alpha * (-vr**2 * s2 * s1 + ky_2 * wy) + q * vr**2 * p.canard_force * (-s1 * c2 * sg)
    fz_1 = q * p.cl_alpha * (kz_1 * wz)
    fz_2 = q * p.cl_alpha * (vr**2 * c2 + kz_2 * wz) - q * vr**2 * p.canard_force * s2 * sg

    mv = p.mass * p.speed
    ell, d, wa, my = p.damping_length, p.diameter, p.spin_rate, p.cm_magnus
    mz3, mzz3 = p.cm_alpha3, p.cm_q3

    J = {}
    J[0, 0] = -fy_1 / mv
    J[0, 1] = wzr * s2 / c2**2 - fy_2 / mv
    J[0, 2] = 0.0
    J[0, 3] = 1.0 / c2
    J[1, 0] = -(fz_1 * c1 + fz * s1) / (mv * c1**2)
    J[1, 1] = -fz_2 / (mv * c1)
    J[1, 2] = -1.0
    J[1, 3] = 0.0
    for k, (vry_k, vrz_k, dsq_k) in enumerate(((vry_1, vrz_1, dsq_1), (vry_2, vrz_2, dsq_2))):
        J[2, k] = K * (vr * (vrz_k * T.mz + T.vrz * mz3 * dsq_k)
                       - ell * vr * we * mzz3 * dsq_k - d * vry_k * wa * my)
        J[3, k] = K * (-vr * (vry_k * T.mz + T.vry * mz3 * dsq_k)
                       - ell * vr * wzr * mzz3 * dsq_k - d * vrz_k * wa * my)
    J[2, 1] = J[2, 1] + wzr**2 / c2**2
    J[3, 1] = J[3, 1] - wzr * we / c2**2
    J[2, 2] = -K * ell * vr * T.mzz
    J[2, 3] = -T.P + 2.0 * wzr * t2
    J[3, 2] = T.P - wzr * t2
    J[3, 3] = -K * ell * vr * T.mzz - we * t2

    shape = np.broadcast_shapes(*(np.shape(v) for v in J.values()))
    out = np.empty(shape + (4, 4))
    for (i, j), val in J.items():
        out[..., i, j] = val
    return out
