r"""The studies' numbers against computations that share only the configuration and the
model's equations with them.

* the Hopf point without wind against the Routh–Hurwitz condition on the characteristic
  polynomial of the linearisation, written out by hand;
* trajectories of the compiled DOP853 kernel against SciPy's DOP853 on the NumPy
  right-hand side of ``dualspin.model`` (the paper's 7-s protocol window, the two ends of
  a threshold bracket, the motion just below the threshold of Fig. 12).

Divergence follows the protocol of ``docs/protocols.md``: the total angle of attack
reaches the configured bound before the end time.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bifurcation_data import hopf_dataset
from dualspin import case_inputs
from dualspin.engine.hopf import hopf_points_on_branch
from dualspin.model import rhs, total_angle_of_attack
from dualspin.report.inputs import DatasetEntry, ReportInputs
from dualspin.report.sections import hopf as hopf_section
from dualspin.studies import critical_trajectory, hopf_study, threshold_study
from dualspin.studies.common import case_parameters, rocket_system

#: SciPy's tolerances: tighter than the kernel's (rtol 1e-10, atol 1e-12), so that the
#: difference measures the kernel's error.
RTOL, ATOL = 1e-11, 1e-13
#: A run that stops within this of the bound [rad] has reached it: at δ1 = ±90° the
#: total angle is 90° and the δ2 equation is singular (1/cos δ1), so SciPy's step
#: size collapses there instead of stepping across.
AT_BOUND = 1e-6


# ----------------------------------------------------------------- linear theory

def calm_characteristic_coefficients(p) -> np.ndarray:
    """``(1, a3, a2, a1, a0)`` of det(λI − J) at the origin without wind (test below)."""
    if np.any(np.asarray([p.wx2, p.wy2, p.wz2, p.canard_force, p.canard_moment]) != 0):
        raise ValueError("the closed form holds without wind and without canard deflection")
    q = p.density * math.pi * p.diameter ** 2 / 8.0
    v, A = p.speed, p.inertia_transverse
    b = q * p.cl_alpha * v / p.mass
    k = q * p.length * p.damping_length * v * p.cm_q / A
    M = q * p.length * v * v * p.cm_alpha / A
    G = q * p.length * p.diameter * v * p.spin_rate * p.cm_magnus / A
    P = (p.inertia_axial * p.spin_rate + p.canard_spin_momentum) / A
    s, r, g = b + k, b * k - M, G - b * P
    return np.array([1.0, 2 * s, s * s + P * P + 2 * r, 2 * (s * r - P * g), r * r + g * g])


def hurwitz_delta3(p) -> float:
    """Δ3 = a3 a2 a1 − a1² − a3² a0, the third Hurwitz determinant of the quartic."""
    _, a3, a2, a1, a0 = calm_characteristic_coefficients(p)
    return a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0


@pytest.mark.parametrize("fp, density", [("fp1", 0.35), ("fp2", 0.26)])
def test_calm_characteristic_polynomial_in_closed_form(fp, density, request):
    r"""The linearisation at the zero-wind equilibrium, by hand (``docs/model.md``, eq. 17).

    Without wind ``v_r = v`` and the origin is the equilibrium.  To first order in
    ``x = (δ1, δ2, ωη, ωζ)``: ``v_rη = −v δ1``, ``v_rζ = −v δ2``, the δ² terms of m_z, m_zz
    and the lift's wind terms drop, and ``F_y2 = q c_y v² δ1``, ``F_z2 = q c_y v² δ2``
    (``q = ρS/2``, ``S = πd²/4``).  With

    * ``b = q c_y v / m`` [1/s] (lift),           ``k = q l L v m_zz / A`` [1/s] (damping),
    * ``M = q l v² m_z / A`` [1/s²] (static),      ``G = q l d v ω_aξ m_y / A`` [1/s²] (Magnus),
    * ``P = (C_a ω_aξ + C_f ω_fξ) / A`` [1/s] (gyroscopic coupling),

    the linear system is ``δ1' = −b δ1 + ωζ``, ``δ2' = −b δ2 − ωη``,
    ``ωη' = G δ1 − M δ2 − k ωη − P ωζ``, ``ωζ' = M δ1 + G δ2 + P ωη − k ωζ``.  In the complex
    variables ``z = δ1 + iδ2``, ``Ω = ωζ − iωη`` it is C-linear:
    ``z' = −b z + Ω``, ``Ω' = (M − iG) z + (iP − k) Ω``, so every eigenvalue solves
    ``λ² + (s − iP) λ + (r + i g) = 0`` with ``s = b + k``, ``r = bk − M``, ``g = G − bP``,
    and the real quartic is that quadratic times its conjugate:

    .. math::

        λ^4 + a_3 λ^3 + a_2 λ^2 + a_1 λ + a_0,\quad a_3 = 2s,\ a_2 = s^2 + P^2 + 2r,\
        a_1 = 2(s r − P g),\ a_0 = r^2 + g^2.

    This checks only the algebra: the closed form against ``np.poly`` of the engine's
    analytic Jacobian at one density.
    """
    p = request.getfixturevalue(fp).replace(density=density)
    J = rocket_system().jacobian(np.zeros(4), p)
    np.testing.assert_allclose(calm_characteristic_coefficients(p), np.poly(J), rtol=1e-10)


def _short_hopf_slice(config) -> dict:
    """The fp1_rho Hopf case over 0.5..0.2 kg/m³, three cycle steps, a 60-s long run."""
    s = case_inputs.case_slice(config, "hopf", "fp1_rho")
    s["study"]["spec"]["cycle_steps"] = 3
    s["study"]["settings"].update({
        "branch": {"start": 0.5, "stop": 0.2, "step": 0.02, "unit": "kg m-3"},
        "long_duration": {"value": 60.0, "unit": "s"}})
    return s


@pytest.fixture(scope="module")
def short_hopf(config):
    s = _short_hopf_slice(config)
    return s, hopf_study(s)


def test_hopf_density_is_the_root_of_the_hurwitz_determinant(short_hopf):
    """Without wind all a_i > 0 on the branch, so the origin is stable exactly where
    Δ3 > 0 and a complex pair crosses the imaginary axis where Δ3 = 0, at λ = ±iω with
    ω² = a1/a3.  The root is found by Brent's method on the closed form; the study must
    agree within its own root tolerance (the ``rtol`` of the Hopf refinement it calls)."""
    s, ds = short_hopf
    p = case_parameters(s, s["study"]["spec"].get("fixed"))
    rho = ds["density"].values

    def delta3(r):
        return hurwitz_delta3(p.replace(density=float(r)))

    d3 = np.array([delta3(r) for r in rho])
    changes = np.flatnonzero(np.sign(d3[:-1]) != np.sign(d3[1:]))
    assert changes.size == 1, d3
    k = int(changes[0])
    root = brentq(delta3, rho[k], rho[k + 1], xtol=1e-15, rtol=1e-15)
    rtol = inspect.signature(hopf_points_on_branch).parameters["rtol"].default
    assert ds["hopf_density"].item() == pytest.approx(root, rel=rtol)
    _, a3, _, a1, _ = calm_characteristic_coefficients(p.replace(density=root))
    assert ds["hopf_frequency"].item() == pytest.approx(math.sqrt(a1 / a3), rel=1e-9)
    # Routh–Hurwitz stability at every density of the branch, against the eigenvalues.
    coeffs = np.array([calm_characteristic_coefficients(p.replace(density=float(r))) for r in rho])
    hurwitz_stable = (d3 > 0) & np.all(coeffs > 0, axis=1)
    np.testing.assert_array_equal(np.nanmax(ds["eig_real"].values, axis=1) < 0, hurwitz_stable)


def test_first_lyapunov_coefficient_is_judged_by_its_sign_and_its_normalisation_is_stated(
        short_hopf):
    """l1 > 0 (subcritical) is the result; its magnitude scales with |q|², so the report
    says how q and p are normalised."""
    _, ds = short_hopf
    assert ds["first_lyapunov"].item() > 0 and ds.attrs["criticality"] == "subcritical"
    table = pd.DataFrame({"claim": pd.Series([], dtype=str), "verdict": pd.Series([], dtype=str)})
    html = hopf_section(ReportInputs(table=table, datasets=[
        DatasetEntry("results/hopf/fp1_rho.nc", "hopf", "fp1_rho", hopf_dataset())]))
    assert "⟨q, q⟩ = q̄ᵀq = 1" in html and "⟨p, q⟩ = 1" in html
    assert "(rad, rad, rad s⁻¹, rad s⁻¹)" in html and "its sign" in html


# ----------------------------------------------------------------- SciPy trajectories

def _scipy_run(p, x0, t_end, bound, t_eval=None):
    """SciPy's DOP853 on ``dualspin.model.rhs`` to ``t_end`` [s]: ``(outcome, samples)``.

    ``outcome`` is ``"bounded"`` (reached ``t_end``), ``"diverged"`` (reached the bound)
    or ``"failed"`` (stopped short of both); ``samples`` (4, len(t_eval)) is the dense
    output at ``t_eval`` of a bounded run, else None.
    """
    def crossing(t, x):
        return float(total_angle_of_attack(x[0], x[1])) - bound
    crossing.terminal, crossing.direction = True, 1
    sol = solve_ivp(lambda t, x: rhs(x, p), (0.0, t_end), np.asarray(x0, float),
                    method="DOP853", rtol=RTOL, atol=ATOL, events=crossing,
                    dense_output=t_eval is not None)
    if sol.status == 0:
        return "bounded", (sol.sol(t_eval) if t_eval is not None else None)
    last = float(total_angle_of_attack(sol.y[0, -1], sol.y[1, -1]))
    return ("diverged" if sol.status == 1 or last >= bound - AT_BOUND else "failed"), None


def test_protocol_amplitude_matches_an_independent_integration(short_hopf):
    """The half-range of δ1 at the paper's stroboscopic samples, recomputed by SciPy."""
    s, ds = short_hopf
    settings = s["study"]["settings"]
    rho_p = settings["portrait_density"]["value"]
    t_tr, t_win = settings["protocol_transient"]["value"], settings["protocol_duration"]["value"]
    dt = settings["protocol_sample_interval"]["value"]
    times = np.minimum(t_tr + dt * np.arange(int(math.floor((t_win - t_tr) / dt + 1e-9)) + 1),
                       t_win)
    p = case_parameters(s, s["study"]["spec"].get("fixed")).replace(density=rho_p)
    outcome, y = _scipy_run(p, case_inputs.initial_state(s), t_win, case_inputs.divergence_bound(s),
                            t_eval=times)
    assert outcome == "bounded"
    half_range = np.degrees(np.ptp(y[0])) / 2.0
    assert ds["amplitude_protocol"].item() == pytest.approx(half_range, abs=1e-6)


def test_threshold_brackets_hold_in_an_independent_integration(config):
    """At the ends of each bracket SciPy finds the same outcome: bounded to the end time
    on the bounded side, at the bound before it on the divergent side."""
    s = case_inputs.case_slice(config, "threshold", "mz2_wind60")
    s["study"]["settings"]["max_end_time"] = {"value": 7.0, "unit": "s"}
    ds = threshold_study(s)
    x0, bound = case_inputs.initial_state(s), case_inputs.divergence_bound(s)
    for i, var in enumerate(s["study"]["spec"]["variants"]):
        rungs = int(np.sum(np.isfinite(ds["ladder_lower"].values[i])))
        t_end = float(ds["ladder_end_time"].values[rungs - 1])
        p = case_parameters(s, var.get("fixed"))
        name = var["sweep"]["parameter"]
        lo, hi = float(ds["critical_lower"][i]), float(ds["critical_upper"][i])
        bounded, divergent = (lo, hi) if ds["diverges"].values[i] == "above" else (hi, lo)
        for value, expected in ((bounded, "bounded"), (divergent, "diverged")):
            outcome, _ = _scipy_run(p.replace(**{name: value}), x0, t_end, bound)
            assert outcome == expected, (var["claim"], value)


def test_motion_near_the_threshold_matches_an_independent_integration(config):
    """Fig. 12: the configured case ends the same way in SciPy's integration (it diverges
    in this model), and the largest total angle of attack just below the model's
    threshold is the same."""
    s = case_inputs.case_slice(config, "critical_trajectory", "fp2_mz2_22p7")
    ds = critical_trajectory(s)
    spec = s["study"]["spec"]
    p = case_parameters(s, spec.get("fixed"))
    x0, bound = case_inputs.initial_state(s), case_inputs.divergence_bound(s)
    t_end = spec["duration"]["value"]
    outcome, _ = _scipy_run(p, x0, t_end, bound)
    assert outcome == ("diverged" if ds["diverged"].item() else "bounded")
    near = p.replace(cm_alpha3=ds["near_cm_alpha3"].item())
    outcome, y = _scipy_run(near, x0, t_end, bound, t_eval=ds["time"].values)
    assert outcome == "bounded"
    largest = np.degrees(np.max(total_angle_of_attack(y[0], y[1])))
    assert ds["near_delta_m"].item() == pytest.approx(largest, abs=1e-5)
