r"""The angular-motion right-hand side in ``jax.numpy``, for the diffrax peer of the benchmark.

A line-by-line port of :func:`dualspin.model.compiled.rocket_rhs_compiled` (``docs/model.md``,
eq. 17): the same state ``x = (δ1, δ2, ωη, ωζ)`` [rad, rad, rad/s, rad/s], the same parameter
vector (ordered as :data:`dualspin.model.compiled.PARAMETER_NAMES`, SI units), the same
``dx/dt`` [rad/s, rad/s, rad/s², rad/s²].  With

    q = ρ π d² / 8,  K = q l / A,  P = (C_a ω_aξ + C_f ω_fξ) / A,
    u = v − w_x2,  v_r = √(u² + w_y2² + w_z2²),
    δ = atan2(√(sin²δ1 + cos²δ1 sin²δ2), cos δ1 cos δ2),
    m_z = m_z0 + m_z2 δ²,  m_zz = m_zz0 + m_zz2 δ²,

the forces ``f_y, f_z`` and the moments are those of the compiled kernel, term for term.
The benchmark checks the port against the model's kernel before it times anything.

This module imports JAX: import it only when JAX is installed, after
``jax.config.update("jax_enable_x64", True)``.
"""

from __future__ import annotations

import jax.numpy as jnp

from dualspin.model.compiled import PARAMETER_NAMES

_I = {name: k for k, name in enumerate(PARAMETER_NAMES)}


def rocket_rhs_jax(t, x, p):
    """``dx/dt`` of one state ``x`` (4,) for one parameter vector ``p``; ``t`` [s] is unused.

    The signature is diffrax's ``f(t, y, args)``.
    """
    c1, s1 = jnp.cos(x[0]), jnp.sin(x[0])
    c2, s2 = jnp.cos(x[1]), jnp.sin(x[1])
    t2 = s2 / c2
    we, wz = x[2], x[3]
    wy2, wz2 = p[_I["wy2"]], p[_I["wz2"]]
    u = p[_I["speed"]] - p[_I["wx2"]]
    vr = jnp.sqrt(u * u + wy2 * wy2 + wz2 * wz2)
    q = p[_I["density"]] * jnp.pi * p[_I["diameter"]] ** 2 / 8.0
    K = q * p[_I["length"]] / p[_I["inertia_transverse"]]
    P = (p[_I["inertia_axial"]] * p[_I["spin_rate"]] + p[_I["canard_spin_momentum"]]) \
        / p[_I["inertia_transverse"]]
    vrx = u * c1 * c2 - wy2 * s1 * c2 - wz2 * s2
    vry = -u * s1 - wy2 * c1
    vrz = -u * c1 * s2 + wy2 * s1 * s2 - wz2 * c2
    delta = jnp.arctan2(jnp.sqrt(s1 * s1 + c1 * c1 * s2 * s2), c1 * c2)
    mz = p[_I["cm_alpha"]] + p[_I["cm_alpha3"]] * delta * delta
    mzz = p[_I["cm_q"]] + p[_I["cm_q3"]] * delta * delta
    axial = p[_I["lift_wind_axial"]] != 0.0
    ky = jnp.where(axial, vrx, vry)
    kz = jnp.where(axial, vrx, vrz)
    gamma = p[_I["canard_roll"]]
    cg, sg = jnp.cos(gamma), jnp.sin(gamma)
    cy, cn, cd, vr2 = p[_I["cl_alpha"]], p[_I["canard_force"]], p[_I["cd"]], vr * vr
    fy = q * cd * vr * wy2 + q * cy * (vr2 * c2 * s1 + ky * wy2) + q * vr2 * cn * (c1 * cg - s1 * s2 * sg)
    fz = q * cd * vr * wz2 + q * cy * (vr2 * s2 + kz * wz2) + q * vr2 * cn * c2 * sg
    mv = p[_I["mass"]] * p[_I["speed"]]
    ell = p[_I["damping_length"]]
    magnus = p[_I["diameter"]] * p[_I["spin_rate"]] * p[_I["cm_magnus"]]
    cm = p[_I["canard_moment"]]
    return jnp.stack([
        wz / c2 - fy / mv,
        -we - fz / (mv * c1),
        K * (vr * vrz * mz - ell * vr * we * mzz - vry * magnus) - P * wz + wz * wz * t2
        - K * vr2 * cm * sg,
        K * (-vr * vry * mz - ell * vr * wz * mzz - vrz * magnus) + P * we - wz * we * t2
        + K * vr2 * cm * cg,
    ])
