r"""§4.3 by rigorous methods: the Hopf bifurcation of the equilibrium in air density.

The equilibrium of the case (feature point, wind) is followed in ρ over the configured
branch; along it the eigenvalues of the Jacobian are stored.  Where a complex pair
crosses the imaginary axis the Hopf point is refined by solving Re λ(ρ) = 0, and its
first Lyapunov coefficient l1 decides the criticality: l1 < 0 (supercritical) gives
small *stable* cycles where the equilibrium is unstable, l1 > 0 (subcritical) small
*unstable* cycles where it is stable.  The cycles born at the Hopf point are
continued by shooting (Floquet multipliers give their stability) through any fold.

Beside the rigorous answer the study runs the paper's own protocol at the density of
its Fig. 7: the 7-s window from the configured initial state, the transient dropped,
sampled at the paper's interval; and a long run from the same state, to see where the
motion actually goes.  How that run ended is kept (``long_status``: reached the end,
diverged, or the solver failed — step size underflow, or the optional setting
``max_steps`` reached — with the stop time ``long_t_stop``); a run that failed inside
the paper's window gives no protocol amplitude.

Where the model gives no answer the study records one all the same: an equilibrium
branch lost (Newton fails at the first density, or the continuation cannot go on) is
NaN from there on with the reason in ``equilibrium_reason``, and the Hopf point is
sought on the part found; a Hopf point that is not found, or could not be refined,
is NaN with ``hopf_reason`` (likewise the one without wind, ``calm_hopf_reason``); an
equilibrium not found at the portrait density leaves its eigenvalues NaN
(``portrait_equilibrium_reason``).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine import ContinuationError, NewtonError, oscillation_modes
from ..engine.batch import integrate_batch, sample_grid
from ..engine.cycle_continuation import continue_cycles_from_hopf
from ..engine.equilibria import EquilibriumBranch
from ..engine.hopf import HopfError, detect_hopf, hopf_points_on_branch
from ..engine.outcomes import failure_causes
from ..engine.shooting import ShootingError
from ..model.compiled import parameter_vector
from . import outcomes
from .common import (DEG, ClaimSet, attrs, branch_eigenvalues, case_parameters, field_attrs,
                     find_equilibrium, follow_branch, parameter_grid, reason_variable,
                     rocket_compiled_system, rocket_system, time_attrs)
from .outcomes import DIVERGED, FAILED

__all__ = ["hopf_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "hopf",
    "runs": "hopf_study",
    "order": 6,
    "title": ("Hopf bifurcation in air density: equilibrium branch, Lyapunov coefficient, "
              "cycles"),
    "setting_units": {"portrait_density": "kg m-3", "protocol_duration": "s",
                      "protocol_transient": "s", "protocol_sample_interval": "s",
                      "long_duration": "s"},
}

#: Dense sampling of the Fig. 7 portrait and of the long run [s].
PORTRAIT_DT, LONG_DT = 0.001, 0.02
#: Window at the end of the long run over which its amplitude is measured [s].
LONG_TAIL = 7.0
#: Cycle continuation in the scaled variables (δ/0.6 rad, T/T_H, ρ/0.1 kg m-3): the
#: branch is nearly vertical in ρ, so steps are sized for the amplitude.
CYCLE_STEP, CYCLE_MAX_STEP, CYCLE_STATE_SCALE, CYCLE_PARAMETER_SCALE = 0.3, 2.0, 0.6, 0.1


def _half_range(x: np.ndarray) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float((np.nanmax(x) - np.nanmin(x)) / 2.0)


def hopf_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one Hopf-analysis case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    log = progress or (lambda _msg: None)
    p = case_parameters(slice_, spec.get("fixed"))
    bound = case_inputs.divergence_bound(slice_)
    system = rocket_system(bound)
    br = settings["branch"]
    rho = parameter_grid(br["start"], br["stop"], br["step"])

    branch, eq_reason = _equilibrium_branch(system, p, rho)
    found = eq_reason == ""
    ev = _eigenvalues(system, p, branch)
    modes = np.full((rho.size, 2), np.nan + 0j)
    for k in np.flatnonzero(found):
        up = oscillation_modes(ev[k])[:2]
        modes[k, :up.size] = up
    log(f"equilibrium followed over {int(found.sum())} of {rho.size} densities"
        + (f"; largest Re(lambda) {np.max(ev[found].real):.4g} 1/s" if found.any() else "")
        + ("" if found.all() else f"; {eq_reason[~found][0]}"))

    hopf, hopf_reason = _hopf_point(system, p, branch, ev, eq_reason)
    calm_hopf, calm_reason = None, ""
    if "wind_shift" in spec.get("claims", {}):
        calm = p.replace(wx2=0.0, wy2=0.0, wz2=0.0)
        try:
            calm_hopfs = detect_hopf(system, calm, "density", rho, np.zeros(4), lyapunov=False)
        except (ContinuationError, NewtonError, HopfError) as exc:
            calm_hopfs, calm_reason = [], f"no Hopf point without the wind: {exc}"
        calm_hopf = max(calm_hopfs, key=lambda h: h.value) if calm_hopfs else None
        if calm_hopf is None and not calm_reason:
            calm_reason = "no complex pair crosses the imaginary axis without the wind"
    cycles = None
    n_cycles = int(spec.get("cycle_steps", settings["cycle_steps"]))
    if hopf is not None and n_cycles > 0:
        log(f"Hopf point at rho = {hopf.value:.6f} kg/m3, omega = {hopf.omega:.4f} rad/s, "
            f"l1 = {hopf.l1:.4g} ({hopf.criticality})")
        try:
            cycles = continue_cycles_from_hopf(
                system, p, hopf, steps=n_cycles, step_size=CYCLE_STEP, max_step=CYCLE_MAX_STEP,
                parameter_bounds=(float(rho.min()), float(rho.max())),
                max_amplitude=[bound, bound, np.inf, np.inf], state_scale=CYCLE_STATE_SCALE,
                parameter_scale=CYCLE_PARAMETER_SCALE)
            log(f"{len(cycles)} cycles continued ({cycles.stop_reason}: {cycles.stop_message}); "
                f"{len(cycles.folds)} fold(s)")
        except (ShootingError, HopfError, NewtonError) as exc:
            log(f"cycles could not be continued from the Hopf point: {exc}")

    # The paper's protocol and a long run at the density of its Fig. 7.
    rho_p = float(settings["portrait_density"]["value"])
    t_win, t_tr = (float(settings[k]["value"]) for k in ("protocol_duration", "protocol_transient"))
    dt_paper = float(settings["protocol_sample_interval"]["value"])
    t_long = float(settings["long_duration"]["value"])
    x0 = case_inputs.initial_state(slice_)
    pv = parameter_vector(p.replace(density=rho_p), outcomes.detection_bound(slice_))
    csys = rocket_compiled_system()
    # One run serves all three views: the long run, and within its first seconds the
    # dense portrait and the paper's stroboscopic samples.
    portrait_time = sample_grid(PORTRAIT_DT, 0.0, t_win)
    strobe_time = sample_grid(dt_paper, t_tr, t_win)
    max_steps = outcomes.max_steps(slice_)
    long = integrate_batch(csys, pv, x0, t_long, sample_interval=LONG_DT,
                           save_times=np.concatenate([portrait_time, strobe_time]),
                           max_steps=max_steps)
    portrait, strobe = long.saved[0, :portrait_time.size], long.saved[0, portrait_time.size:]
    failed_in_window = long.status[0] == FAILED and long.final_time[0] < t_win
    amp_protocol = math.nan if failed_in_window else _half_range(strobe[:, 0]) * DEG
    tail = long.sample_time >= t_long - LONG_TAIL
    amp_long = math.nan if long.diverged[0] else _half_range(long.samples[0, tail, 0]) * DEG
    p_rho = p.replace(density=rho_p)
    eq_p = find_equilibrium(system, p_rho, branch.state[0] if found[0] else np.zeros(4))
    lam_p = (oscillation_modes(np.linalg.eigvals(system.jacobian(eq_p.state, p_rho)))
             if eq_p.found else np.full(2, np.nan + 1j * np.nan))
    lam_text = (f"Re(lambda) at rho = {rho_p:g}: {', '.join(f'{lam.real:.3g}' for lam in lam_p)} 1/s"
                if eq_p.found else f"no Re(lambda) at rho = {rho_p:g}: {eq_p.reason}")
    log(f"rho = {rho_p:g}: half-range of delta1 {amp_protocol:.3f} deg in the paper's window, "
        f"{amp_long:.3g} deg at the end of {t_long:g} s; {lam_text}")

    ds = _dataset(rho, branch, modes, hopf, cycles, portrait_time, portrait, long, rho_p,
                  amp_protocol, amp_long, spec, case, x0)
    ds["equilibrium_reason"] = reason_variable("density", eq_reason, "why the equilibrium is "
                                               "NaN (empty where it was found)")
    ds["hopf_reason"] = reason_variable((), hopf_reason, "why there is no Hopf point (empty "
                                        "where there is one)")
    ds["portrait_equilibrium_reason"] = reason_variable(
        (), eq_p.reason, "why the equilibrium at the portrait density is NaN (empty where it "
        "was found)")
    claims = _claims(spec.get("claims", {}), hopf, hopf_reason, cycles, rho_p, amp_protocol,
                     amp_long, lam_text, t_win, t_tr, dt_paper, t_long, long,
                     failure_causes(long, max_steps)[0])
    if "wind_shift" in spec.get("claims", {}):
        ds["calm_hopf_reason"] = reason_variable((), calm_reason, "why there is no Hopf point "
                                                 "without the wind (empty where there is one)")
        shift = (hopf.value / calm_hopf.value - 1.0) if hopf and calm_hopf else math.nan
        missing = "; ".join(r for r in (hopf_reason, calm_reason) if r)
        claims.add(spec["claims"]["wind_shift"], shift, "1",
                   passed=None if np.isfinite(shift) else False,
                   note=(f"Hopf point {hopf.value:.6f} kg/m3 with this wind against "
                         f"{calm_hopf.value:.6f} kg/m3 without") if np.isfinite(shift) else
                   f"a Hopf point is missing with or without the wind: {missing}")
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


def _equilibrium_branch(system, p, rho: np.ndarray) -> tuple[EquilibriumBranch, np.ndarray]:
    """The equilibrium followed in density from Newton's solution at ``rho[0]``; NaN with
    (K,) reasons where it was not found (everywhere, if Newton fails at ``rho[0]``)."""
    start = find_equilibrium(system, p.replace(density=float(rho[0])),
                             np.zeros(system.dimension))
    if start.found:
        return follow_branch(system, p, "density", rho, start.state)
    nan = np.full((rho.size, system.dimension), np.nan)
    return (EquilibriumBranch("density", rho, nan, np.zeros(rho.size, dtype=int)),
            np.full(rho.size, f"at density = {rho[0]:.10g}: {start.reason}", dtype=object))


def _eigenvalues(system, p, branch: EquilibriumBranch) -> np.ndarray:
    """(K, n) Jacobian eigenvalues along ``branch`` (decreasing imaginary part); NaN where
    the branch was not found."""
    with np.errstate(invalid="ignore"):
        jac = np.stack([system.jacobian(np.asarray(x, float),
                                        system.with_parameter(p, branch.name, mu))
                        for mu, x in zip(branch.parameter, branch.state)])
    return branch_eigenvalues(jac)


def _hopf_point(system, p, branch: EquilibriumBranch, ev: np.ndarray,
                eq_reason: np.ndarray) -> tuple:
    """The Hopf point of largest density on the part of ``branch`` found (a leading run
    of its points), or None, with the reason there is none (``""`` when there is one)."""
    lost_at = np.flatnonzero(eq_reason != "")
    n_found = int(lost_at[0]) if lost_at.size else eq_reason.size
    lost = f"; {eq_reason[n_found]}" if lost_at.size else ""
    if n_found == 0:
        return None, f"no equilibrium branch to look on: {eq_reason[0]}"
    found = EquilibriumBranch(branch.name, branch.parameter[:n_found], branch.state[:n_found],
                              branch.iterations[:n_found])
    try:
        hopfs = hopf_points_on_branch(system, p, found, ev[:n_found])
    except (HopfError, NewtonError, ContinuationError) as exc:
        return None, f"the Hopf point could not be refined: {exc}{lost}"
    if hopfs:
        return max(hopfs, key=lambda h: h.value), ""
    where = ("on the branch" if not lost else
             f"on the part of the branch found ({branch.name} = {found.parameter[0]:.6g} to "
             f"{found.parameter[-1]:.6g})")
    return None, f"no complex pair crosses the imaginary axis {where}{lost}"


def _cycle_amplitude_at(cycles, rho_p: float) -> tuple[float, str]:
    """Half-range of δ1 [deg] of the cycle branch at ``rho_p`` (first pass), with stability."""
    if cycles is None or len(cycles) < 2:
        return math.nan, ""
    r, a = cycles.parameter, cycles.amplitude[:, 0] * DEG
    for k in range(len(r) - 1):
        if (r[k] - rho_p) * (r[k + 1] - rho_p) <= 0 and r[k] != r[k + 1]:
            w = (rho_p - r[k]) / (r[k + 1] - r[k])
            stable = "stable" if cycles.stable[k] and cycles.stable[k + 1] else "unstable"
            return float(a[k] + w * (a[k + 1] - a[k])), stable
    return math.nan, ""


def _claims(wanted, hopf, hopf_reason, cycles, rho_p, amp_protocol, amp_long, lam_text, t_win,
            t_tr, dt_paper, t_long, long, cause="") -> ClaimSet:
    claims = ClaimSet()
    if "hopf_point" in wanted:
        if hopf is None:
            claims.add(wanted["hopf_point"], math.nan, "kg m-3", passed=False, note=hopf_reason)
        else:
            claims.add(wanted["hopf_point"], hopf.value, "kg m-3",
                       note=f"Re(lambda) = 0 solved along the equilibrium branch: omega = "
                            f"{hopf.omega:.4f} rad/s, dRe(lambda)/drho = {hopf.crossing_speed:.4g}, "
                            f"first Lyapunov coefficient {hopf.l1:.3g}: {hopf.criticality}")
    if "lyapunov" in wanted:
        claims.add(wanted["lyapunov"], hopf.l1 if hopf else math.nan, "1",
                   passed=None if hopf else False,
                   note=(f"{hopf.criticality} Hopf bifurcation (l1 = {hopf.l1:.4g} +- "
                         f"{hopf.l1_error:.2g}, Kuznetsov's normalisation)") if hopf else
                   f"no Hopf point: {hopf_reason}")
    if "cycle_amplitude" in wanted:
        amp_c, kind = _cycle_amplitude_at(cycles, rho_p)
        if np.isfinite(amp_c):
            cyc = (f"the cycle born at the Hopf point has a delta1 half-range of {amp_c:.3g} deg "
                   f"at rho = {rho_p:g} and is {kind}")
        elif cycles is not None and len(cycles):
            k = int(np.argmax(cycles.amplitude[:, 0]))
            cyc = (f"no cycle of the Hopf branch reaches rho = {rho_p:g}: its cycles "
                   f"({'stable' if cycles.stable[k] else 'unstable'}) grow to a delta1 half-range "
                   f"of {cycles.amplitude[k, 0] * DEG:.3g} deg by rho = {cycles.parameter[k]:.5g}")
        else:
            cyc = "no cycles were continued"
        end = (f"diverged at t = {long.final_time[0]:.4g} s" if long.status[0] == DIVERGED else
               f"solver failure ({cause}) at t = {long.final_time[0]:.4g} s"
               if long.status[0] == FAILED else
               f"half-range over the last {LONG_TAIL:g} s of a {t_long:g}-s run")
        claims.add(wanted["cycle_amplitude"], amp_long, "degree",
                   passed=None if np.isfinite(amp_long) else False,
                   note=f"{end}; {lam_text}; {cyc}")
    if "fold" in wanted:
        folds = cycles.folds if cycles is not None else []
        f = folds[0] if folds else None
        claims.add(wanted["fold"], f.parameter if f else math.nan, "kg m-3",
                   passed=None if f else False,
                   note=(f"the unstable cycles born at the Hopf point turn back at a fold into "
                         f"stable cycles of delta1 half-range {f.amplitude[0] * DEG:.3g} deg: "
                         f"between the Hopf point and the fold a stable equilibrium, an unstable "
                         f"and a stable cycle coexist") if f else
                   (f"no fold of cycles within {len(cycles)} continuation steps "
                    f"({cycles.stop_reason})" if cycles is not None else "no cycles continued"))
    if "protocol_amplitude" in wanted:
        lasting = np.isfinite(amp_long) and amp_long >= 0.5 * amp_protocol
        lost = long.status[0] == FAILED and not np.isfinite(amp_protocol)
        claims.add(wanted["protocol_amplitude"], amp_protocol, "degree",
                   passed=False if lost else None,
                   note=f"half-range of delta1 sampled every {dt_paper:.4g} s between {t_tr:g} s "
                        f"and {t_win:g} s; "
                        + (f"none: solver failure ({cause}) at t = {long.final_time[0]:.4g} s "
                           "inside the window" if lost else
                           "the long run keeps an oscillation of this size" if lasting else
                           f"a transient: {amp_long:.3g} deg are left after {t_long:g} s"))
    return claims


def _dataset(rho, branch, modes, hopf, cycles, portrait_time, portrait, long, rho_p, amp_protocol,
             amp_long, spec, case, x0) -> xr.Dataset:
    n_cyc = len(cycles) if cycles is not None else 0
    folds = cycles.folds if cycles is not None else []
    nan = math.nan
    data = {
        "equilibrium_delta1": ("density", branch.state[:, 0] * DEG, attrs("equilibrium delta1", "degree")),
        "equilibrium_delta2": ("density", branch.state[:, 1] * DEG, attrs("equilibrium delta2", "degree")),
        "eig_real": (("density", "mode"), modes.real,
                     attrs("real part of the eigenvalue pair (decay rate if < 0)", "s-1")),
        "eig_imag": (("density", "mode"), modes.imag, attrs("frequency of the eigenvalue pair", "rad s-1")),
        "hopf_density": ((), hopf.value if hopf else nan, attrs("density at the Hopf point", "kg m-3")),
        "hopf_frequency": ((), hopf.omega if hopf else nan, attrs("frequency at the Hopf point", "rad s-1")),
        "first_lyapunov": ((), hopf.l1 if hopf else nan,
                           attrs("first Lyapunov coefficient (Kuznetsov's normalisation)", "1")),
        "crossing_speed": ((), hopf.crossing_speed if hopf else nan,
                           attrs("dRe(lambda)/drho at the Hopf point", "m3 kg-1 s-1")),
        "cycle_density": ("cycle", cycles.parameter if n_cyc else np.zeros(0),
                          attrs("density of the periodic orbit", "kg m-3")),
        "cycle_period": ("cycle", cycles.period if n_cyc else np.zeros(0), attrs("period", "s")),
        "cycle_amplitude": ("cycle", cycles.amplitude[:, 0] * DEG if n_cyc else np.zeros(0),
                            attrs("half-range of delta1 on the orbit", "degree")),
        "cycle_stable": ("cycle", cycles.stable.astype(np.int8) if n_cyc else np.zeros(0, np.int8),
                         attrs("1 if every non-trivial Floquet multiplier is inside the unit circle", "1")),
        "cycle_max_multiplier": ("cycle",
                                 np.abs(cycles.multipliers).max(axis=1) if n_cyc else np.zeros(0),
                                 attrs("largest Floquet multiplier modulus", "1")),
        "fold_density": ("fold", np.array([f.parameter for f in folds]),
                         attrs("density at a fold of cycles", "kg m-3")),
        "fold_amplitude": ("fold", np.array([f.amplitude[0] * DEG for f in folds]),
                           attrs("delta1 half-range at a fold of cycles", "degree")),
        "portrait_delta1": ("portrait_time", portrait[:, 0] * DEG, attrs("delta1", "degree")),
        "portrait_delta2": ("portrait_time", portrait[:, 1] * DEG, attrs("delta2", "degree")),
        "portrait_omega_eta": ("portrait_time", portrait[:, 2], attrs("omega_eta", "rad s-1")),
        "portrait_omega_zeta": ("portrait_time", portrait[:, 3], attrs("omega_zeta", "rad s-1")),
        "long_delta1": ("long_time", long.samples[0, :, 0] * DEG,
                        attrs("delta1 over the long run", "degree")),
        "amplitude_protocol": ((), amp_protocol,
                               attrs("half-range of delta1 in the paper's window, its sampling", "degree")),
        "amplitude_long": ((), amp_long, attrs("half-range of delta1 at the end of the long run", "degree")),
        "long_status": outcomes.trajectory_status((), long.status[0],
                                                  "how the run at the portrait density ended"),
        "long_t_stop": outcomes.stop_time((), long.status[0], long.final_time[0],
                                          "time the run at the portrait density stopped "
                                          "(divergence or solver failure; NaN if it reached "
                                          "the end)"),
    }
    coords = {
        "density": ("density", rho, field_attrs("density", "air density rho", "kg m-3")),
        "mode": ("mode", [1, 2], {"long_name": "eigenvalue pair (1: larger frequency)"}),
        "portrait_time": ("portrait_time", portrait_time, time_attrs("time in the paper's window")),
        "long_time": ("long_time", long.sample_time, time_attrs("time of the long run")),
    }
    return xr.Dataset(data, coords=coords, attrs={
        "feature_point": spec["feature_point"], "case": case,
        "criticality": hopf.criticality if hopf else "none",
        "portrait_density": rho_p, "initial_state": str(x0.tolist()),
        "cycle_stop_reason": cycles.stop_reason if cycles is not None else "not continued",
        "wy2": case_inputs.overrides(spec.get("fixed")).get("wy2", 0.0),
        "wz2": case_inputs.overrides(spec.get("fixed")).get("wz2", 0.0)})
