r"""§4.3 by rigorous methods: the Hopf bifurcation of the equilibrium in a parameter.

The equilibrium of the case (its model's parameters: for the rocket a feature point and
a wind) is followed in the branch parameter μ (``branch.parameter``; air density ρ by
default) over the configured branch, the study's or the case's own; along it the
eigenvalues of the Jacobian are stored.  Where a complex pair crosses the imaginary
axis the Hopf point is refined by solving Re λ(μ) = 0, and its
first Lyapunov coefficient l1 decides the criticality: l1 < 0 (supercritical) gives
small *stable* cycles where the equilibrium is unstable, l1 > 0 (subcritical) small
*unstable* cycles where it is stable.  The cycles born at the Hopf point are
continued by shooting (Floquet multipliers give their stability) through any fold.

Beside the rigorous answer the study runs the paper's own protocol at the density of
its Fig. 7 (``portrait_density``, or a case's ``portrait_value`` in the unit of its
branch parameter): the 7-s window from the configured initial state, the transient
dropped, sampled at the paper's interval; and a long run from the same state, to see
where the motion actually goes.  How that run ended is kept (``long_status``: reached the end,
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

The study works on any model of the catalog (:mod:`dualspin.model.catalog`): the
variables are named after the branch parameter and the model's states
(``hopf_<μ>``, ``cycle_<μ>``, ``equilibrium_<state>`` of the states a projection may
show, ``portrait_<state>``, ``long_<first state>``); the cycle amplitude is that of
the first state.  Angles are written in degrees.  Where the model has a closed form of its
Hopf point (``closed_forms["hopf"]``) the study writes it (``closed_form_<μ>``), and
the claim ``closed_form`` compares the Hopf point found with it and with the closed
forms of its frequency and l1 where the model has them, passing when the value and the
frequency agree within :data:`CLOSED_FORM_TOLERANCE` and l1 within its error;
``wind_shift`` compares it with the Hopf point of the model's baseline (the rocket
without wind).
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
from . import outcomes
from .common import (ClaimSet, attrs, branch_eigenvalues, case_model, field_attrs,
                     find_equilibrium, follow_branch, parameter_grid, reason_variable,
                     time_attrs)
from .outcomes import DIVERGED, FAILED

__all__ = ["hopf_study"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "hopf",
    "runs": "hopf_study",
    "order": 6,
    "title": ("Hopf bifurcation in air density (or a model's parameter): equilibrium branch, "
              "Lyapunov coefficient, cycles"),
    "setting_units": {"branch": "kg m-3", "portrait_density": "kg m-3", "protocol_duration": "s",
                      "protocol_transient": "s", "protocol_sample_interval": "s",
                      "long_duration": "s"},
    "integrates": ["trajectories", "variational"],
    # Its configuration block: the settings (JSON schemas, their $refs to the definitions
    # of dualspin/data/config.schema.yaml), those required, and one case's keys.
    "schema": {
        "settings": {
            "branch": {
                "type": "object",
                "additionalProperties": False,
                "required": ["start", "stop", "step", "unit"],
                "properties": {
                    "start": {"type": "number", "exclusiveMinimum": 0},
                    "stop": {"type": "number", "exclusiveMinimum": 0},
                    "step": {"type": "number", "exclusiveMinimum": 0},
                    "unit": {"type": "string"},
                    "parameter": {"const": "density"},
                },
            },
            "portrait_density": {"$ref": "#/$defs/positive_setting"},
            "protocol_duration": {"$ref": "#/$defs/positive_setting"},
            "protocol_transient": {"$ref": "#/$defs/nonnegative_setting"},
            "protocol_sample_interval": {"$ref": "#/$defs/positive_setting"},
            "long_duration": {"$ref": "#/$defs/positive_setting"},
            "cycle_steps": {"type": "integer", "minimum": 0, "maximum": 10000},
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": [
            "branch", "portrait_density", "protocol_duration", "protocol_transient",
            "protocol_sample_interval", "long_duration", "cycle_steps",
        ],
        "case": {
            "required": [],
            "properties": {
                "model": {"$ref": "#/$defs/model_name"},
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "fixed": {"$ref": "#/$defs/model_overrides"},
                "branch": {
                    "type": "object",
                    "additionalProperties": False,
                    "required": ["parameter", "start", "stop", "step", "unit"],
                    "properties": {
                        "parameter": {"$ref": "#/$defs/parameter_name"},
                        "start": {"type": "number"},
                        "stop": {"type": "number"},
                        "step": {"type": "number", "exclusiveMinimum": 0},
                        "unit": {"type": "string"},
                    },
                },
                "portrait_value": {"$ref": "#/$defs/setting"},
                "cycle_steps": {"type": "integer", "minimum": 0, "maximum": 10000},
                "claims": {
                    "type": "object",
                    "additionalProperties": False,
                    "properties": {
                        "hopf_point": {"type": "string"},
                        "closed_form": {"type": "string"},
                        "cycle_amplitude": {"type": "string"},
                        "protocol_amplitude": {"type": "string"},
                        "lyapunov": {"type": "string"},
                        "fold": {"type": "string"},
                        "wind_shift": {"type": "string"},
                    },
                },
            },
        },
    },
}

#: Dense sampling of the Fig. 7 portrait and of the long run [s].
PORTRAIT_DT, LONG_DT = 0.001, 0.02
#: Window at the end of the long run over which its amplitude is measured [s].
LONG_TAIL = 7.0
#: Cycle continuation in the scaled variables (δ/0.6 rad, T/T_H, ρ/0.1 kg m-3): the
#: branch is nearly vertical in ρ, so steps are sized for the amplitude.
CYCLE_STEP, CYCLE_MAX_STEP, CYCLE_STATE_SCALE, CYCLE_PARAMETER_SCALE = 0.3, 2.0, 0.6, 0.1
#: Relative agreement of the Hopf point with the model's closed form for ``closed_form``
#: to pass: the point is refined to Newton's tolerance, far tighter.
CLOSED_FORM_TOLERANCE = 1e-6


def _half_range(x: np.ndarray) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float((np.nanmax(x) - np.nanmin(x)) / 2.0)


def _powers(unit: str) -> dict[str, int]:
    """A UDUNITS product as ``{base: power}``: ``kg m-3`` -> ``{kg: 1, m: -3}``; ``1`` -> ``{}``."""
    out: dict[str, int] = {}
    for token in unit.split():
        if token == "1":
            continue
        base = token.rstrip("-0123456789")
        out[base] = out.get(base, 0) + int(token[len(base):] or 1)
    return {base: power for base, power in out.items() if power}


def _plain_unit(unit: str) -> str:
    """A UDUNITS product as notes write it: ``kg m-3`` -> ``kg/m3``, ``1`` -> ``""``."""
    powers = _powers(unit)
    up = " ".join(b + (str(p) if p != 1 else "") for b, p in powers.items() if p > 0)
    down = " ".join(b + (str(-p) if p != -1 else "") for b, p in powers.items() if p < 0)
    return (up or "1") + "/" + down if down else up


def _per_unit(unit: str) -> str:
    """The UDUNITS unit of a rate per ``unit``, positive powers first
    (``kg m-3`` -> ``m3 kg-1 s-1``, ``1`` -> ``s-1``, ``m s-1`` -> ``m-1``)."""
    powers = {base: -power for base, power in _powers(unit).items()}
    powers["s"] = powers.get("s", 0) - 1
    ordered = [(b, p) for b, p in powers.items() if p > 0] + \
              [(b, p) for b, p in powers.items() if p < 0]
    return " ".join(b + ("" if p == 1 else str(p)) for b, p in ordered) or "1"


def hopf_study(slice_: dict, progress=None) -> xr.Dataset:
    """Run one Hopf-analysis case of the configuration slice."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    case = slice_["study"]["case"]
    log = progress or (lambda _msg: None)
    cm = case_model(slice_)
    model, p, bound = cm.model, cm.parameters, cm.bound
    system = cm.system()
    br = spec.get("branch", settings["branch"])
    name = br.get("parameter", "density")
    par = model.parameter(name)
    mu = parameter_grid(br["start"], br["stop"], br["step"])

    branch, eq_reason = _equilibrium_branch(system, model, p, name, mu)
    found = eq_reason == ""
    ev = _eigenvalues(system, p, branch)
    modes = np.full((mu.size, 2), np.nan + 0j)
    for k in np.flatnonzero(found):
        up = oscillation_modes(ev[k])[:2]
        modes[k, :up.size] = up
    log(f"equilibrium followed over {int(found.sum())} of {mu.size} values of {name}"
        + (f"; largest Re(lambda) {np.max(ev[found].real):.4g} 1/s" if found.any() else "")
        + ("" if found.all() else f"; {eq_reason[~found][0]}"))

    hopf, hopf_reason = _hopf_point(system, p, branch, ev, eq_reason)
    calm_hopf, calm_reason = None, ""
    if "wind_shift" in spec.get("claims", {}):
        calm = model.baseline(p) if model.baseline is not None else None
        try:
            calm_hopfs = (detect_hopf(system, calm, name, mu, model.guess(calm), lyapunov=False)
                          if calm is not None else [])
        except (ContinuationError, NewtonError, HopfError) as exc:
            calm_hopfs, calm_reason = [], f"no Hopf point without the wind: {exc}"
        calm_hopf = max(calm_hopfs, key=lambda h: h.value) if calm_hopfs else None
        if calm is None:
            calm_reason = f"model {model.name!r} has no baseline to compare with"
        elif calm_hopf is None and not calm_reason:
            calm_reason = "no complex pair crosses the imaginary axis without the wind"
    cycles = None
    n_cycles = int(spec.get("cycle_steps", settings["cycle_steps"]))
    if hopf is not None and n_cycles > 0:
        log(f"Hopf point at {par.plain()} = {hopf.value:.6f} {_plain_unit(par.unit)}, "
            f"omega = {hopf.omega:.4f} rad/s, l1 = {hopf.l1:.4g} ({hopf.criticality})")
        try:
            cycles = continue_cycles_from_hopf(
                system, p, hopf, steps=n_cycles, step_size=CYCLE_STEP, max_step=CYCLE_MAX_STEP,
                parameter_bounds=(float(mu.min()), float(mu.max())),
                max_amplitude=[bound if s in model.bounded_states else np.inf
                               for s in model.state_names],
                state_scale=CYCLE_STATE_SCALE, parameter_scale=CYCLE_PARAMETER_SCALE)
            log(f"{len(cycles)} cycles continued ({cycles.stop_reason}: {cycles.stop_message}); "
                f"{len(cycles.folds)} fold(s)")
        except (ShootingError, HopfError, NewtonError) as exc:
            log(f"cycles could not be continued from the Hopf point: {exc}")

    # The paper's protocol and a long run at the density of its Fig. 7.
    mu_p = float(spec.get("portrait_value", settings["portrait_density"])["value"])
    t_win, t_tr = (float(settings[k]["value"]) for k in ("protocol_duration", "protocol_transient"))
    dt_paper = float(settings["protocol_sample_interval"]["value"])
    t_long = float(settings["long_duration"]["value"])
    x0 = cm.initial_state
    p_mu = model.with_parameter(p, name, mu_p)
    # One run serves all three views: the long run, and within its first seconds the
    # dense portrait and the paper's stroboscopic samples.
    portrait_time = sample_grid(PORTRAIT_DT, 0.0, t_win)
    strobe_time = sample_grid(dt_paper, t_tr, t_win)
    max_steps = outcomes.max_steps(slice_)
    long = integrate_batch(cm.compiled(), cm.vector(p_mu), x0, t_long, sample_interval=LONG_DT,
                           save_times=np.concatenate([portrait_time, strobe_time]),
                           max_steps=max_steps)
    portrait, strobe = long.saved[0, :portrait_time.size], long.saved[0, portrait_time.size:]
    first = model.states[0]
    scale = model.display(first.name)[0]
    failed_in_window = long.status[0] == FAILED and long.final_time[0] < t_win
    amp_protocol = math.nan if failed_in_window else _half_range(strobe[:, 0]) * scale
    tail = long.sample_time >= t_long - LONG_TAIL
    amp_long = math.nan if long.diverged[0] else _half_range(long.samples[0, tail, 0]) * scale
    eq_p = find_equilibrium(system, p_mu, branch.state[0] if found[0] else model.guess(p_mu))
    lam_p = (oscillation_modes(np.linalg.eigvals(system.jacobian(eq_p.state, p_mu)))
             if eq_p.found else np.full(2, np.nan + 1j * np.nan))
    at = f"{par.plain()} = {mu_p:g}"
    lam_text = (f"Re(lambda) at {at}: {', '.join(f'{lam.real:.3g}' for lam in lam_p)} 1/s"
                if eq_p.found else f"no Re(lambda) at {at}: {eq_p.reason}")
    shown = _plain_unit(model.display(first.name)[1].replace("degree", "deg"))
    log(f"{at}: half-range of {first.name} {amp_protocol:.3f}{' ' + shown if shown else ''} "
        f"in the paper's window, {amp_long:.3g} at the end of {t_long:g} s; {lam_text}")

    ds = _dataset(model, name, mu, branch, modes, hopf, cycles, portrait_time, portrait, long,
                  mu_p, amp_protocol, amp_long, spec, case, x0)
    if "hopf" in model.closed_forms:
        ds[f"closed_form_{name}"] = ((), float(model.closed_forms["hopf"](p, name)),
                                     attrs(f"{name} at the Hopf point in closed form",
                                           par.unit))
    ds["equilibrium_reason"] = reason_variable(name, eq_reason, "why the equilibrium is "
                                               "NaN (empty where it was found)")
    ds["hopf_reason"] = reason_variable((), hopf_reason, "why there is no Hopf point (empty "
                                        "where there is one)")
    ds["portrait_equilibrium_reason"] = reason_variable(
        (), eq_p.reason, f"why the equilibrium at the portrait {name} is NaN (empty where it "
        "was found)")
    claims = _claims(spec.get("claims", {}), model, par, p, hopf, hopf_reason, cycles, mu_p,
                     amp_protocol, amp_long, lam_text, t_win, t_tr, dt_paper, t_long, long,
                     failure_causes(long, max_steps)[0])
    if "wind_shift" in spec.get("claims", {}):
        ds["calm_hopf_reason"] = reason_variable((), calm_reason, "why there is no Hopf point "
                                                 "without the wind (empty where there is one)")
        shift = (hopf.value / calm_hopf.value - 1.0) if hopf and calm_hopf else math.nan
        missing = "; ".join(r for r in (hopf_reason, calm_reason) if r)
        unit = _plain_unit(par.unit)
        claims.add(spec["claims"]["wind_shift"], shift, "1",
                   passed=None if np.isfinite(shift) else False,
                   note=(f"Hopf point {hopf.value:.6f} {unit} with this wind against "
                         f"{calm_hopf.value:.6f} {unit} without") if np.isfinite(shift) else
                   f"a Hopf point is missing with or without the wind: {missing}")
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds


def _equilibrium_branch(system, model, p, name: str,
                        mu: np.ndarray) -> tuple[EquilibriumBranch, np.ndarray]:
    """The equilibrium followed in parameter ``name`` from Newton's solution at ``mu[0]``
    (from the model's guess); NaN with (K,) reasons where it was not found (everywhere,
    if Newton fails at ``mu[0]``)."""
    p0 = model.with_parameter(p, name, float(mu[0]))
    start = find_equilibrium(system, p0, model.guess(p0))
    if start.found:
        return follow_branch(system, p, name, mu, start.state)
    nan = np.full((mu.size, system.dimension), np.nan)
    return (EquilibriumBranch(name, mu, nan, np.zeros(mu.size, dtype=int)),
            np.full(mu.size, f"at {name} = {mu[0]:.10g}: {start.reason}", dtype=object))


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


def _cycle_amplitude_at(cycles, mu_p: float, scale: float) -> tuple[float, str]:
    """Half-range of the first state (times ``scale``: degrees for an angle) of the cycle
    branch at ``mu_p`` (first pass), with its stability."""
    if cycles is None or len(cycles) < 2:
        return math.nan, ""
    r, a = cycles.parameter, cycles.amplitude[:, 0] * scale
    for k in range(len(r) - 1):
        if (r[k] - mu_p) * (r[k + 1] - mu_p) <= 0 and r[k] != r[k + 1]:
            w = (mu_p - r[k]) / (r[k + 1] - r[k])
            stable = "stable" if cycles.stable[k] and cycles.stable[k + 1] else "unstable"
            return float(a[k] + w * (a[k + 1] - a[k])), stable
    return math.nan, ""


def _closed_form(model, par, p, hopf, hopf_reason) -> tuple[bool, str]:
    """Whether the Hopf point found agrees with the model's closed forms: its value and
    frequency within the relative :data:`CLOSED_FORM_TOLERANCE`, its l1 within its
    error, each where the model gives one; and how."""
    forms = model.closed_forms
    if "hopf" not in forms:
        return False, f"model {model.name!r} has no closed form of its Hopf point"
    exact = float(forms["hopf"](p, par.name))
    if hopf is None:
        return False, f"closed form {par.plain()} = {exact:.10g}; no Hopf point found: " \
                      f"{hopf_reason}"
    checks = [(f"{par.plain()} = {hopf.value:.10g}", hopf.value, exact,
               CLOSED_FORM_TOLERANCE * abs(exact))]
    if "hopf_frequency" in forms:
        omega = float(forms["hopf_frequency"](p, par.name))
        checks.append((f"omega = {hopf.omega:.10g} rad/s", hopf.omega, omega,
                       CLOSED_FORM_TOLERANCE * abs(omega)))
    if "first_lyapunov" in forms:
        checks.append((f"l1 = {hopf.l1:.10g} +- {hopf.l1_error:.2g}", hopf.l1,
                       float(forms["first_lyapunov"](p, par.name)), hopf.l1_error))
    held = [abs(found - want) <= limit for _, found, want, limit in checks]
    parts = [f"{text} against {want:.10g} ({'holds' if ok else 'fails'})"
             for (text, _, want, _), ok in zip(checks, held)]
    return all(held), (f"the Hopf point found on the equilibrium branch against the model's "
                       f"closed forms: {'; '.join(parts)} ({hopf.criticality})")


def _claims(wanted, model, par, p, hopf, hopf_reason, cycles, mu_p, amp_protocol, amp_long,
            lam_text, t_win, t_tr, dt_paper, t_long, long, cause="") -> ClaimSet:
    claims = ClaimSet()
    first = model.states[0].name
    scale, shown = model.display(first)
    unit_text = shown.replace("degree", "deg")
    at = f"{par.plain()} = {mu_p:g}"
    if "hopf_point" in wanted:
        if hopf is None:
            claims.add(wanted["hopf_point"], math.nan, par.unit, passed=False, note=hopf_reason)
        else:
            claims.add(wanted["hopf_point"], hopf.value, par.unit,
                       note=f"Re(lambda) = 0 solved along the equilibrium branch: omega = "
                            f"{hopf.omega:.4f} rad/s, dRe(lambda)/d{par.plain()} = "
                            f"{hopf.crossing_speed:.4g}, first Lyapunov coefficient "
                            f"{hopf.l1:.3g}: {hopf.criticality}")
    if "closed_form" in wanted:
        passed, note = _closed_form(model, par, p, hopf, hopf_reason)
        claims.add(wanted["closed_form"], hopf.value if hopf else math.nan, par.unit,
                   passed=passed, note=note)
    if "lyapunov" in wanted:
        claims.add(wanted["lyapunov"], hopf.l1 if hopf else math.nan, "1",
                   passed=None if hopf else False,
                   note=(f"{hopf.criticality} Hopf bifurcation (l1 = {hopf.l1:.4g} +- "
                         f"{hopf.l1_error:.2g}, Kuznetsov's normalisation)") if hopf else
                   f"no Hopf point: {hopf_reason}")
    if "cycle_amplitude" in wanted:
        amp_c, kind = _cycle_amplitude_at(cycles, mu_p, scale)
        if np.isfinite(amp_c):
            cyc = (f"the cycle born at the Hopf point has a {first} half-range of {amp_c:.3g} "
                   f"{unit_text} at {at} and is {kind}")
        elif cycles is not None and len(cycles):
            k = int(np.argmax(cycles.amplitude[:, 0]))
            cyc = (f"no cycle of the Hopf branch reaches {at}: its cycles "
                   f"({'stable' if cycles.stable[k] else 'unstable'}) grow to a {first} "
                   f"half-range of {cycles.amplitude[k, 0] * scale:.3g} {unit_text} by "
                   f"{par.plain()} = {cycles.parameter[k]:.5g}")
        else:
            cyc = "no cycles were continued"
        end = (f"diverged at t = {long.final_time[0]:.4g} s" if long.status[0] == DIVERGED else
               f"solver failure ({cause}) at t = {long.final_time[0]:.4g} s"
               if long.status[0] == FAILED else
               f"half-range over the last {LONG_TAIL:g} s of a {t_long:g}-s run")
        claims.add(wanted["cycle_amplitude"], amp_long, shown,
                   passed=None if np.isfinite(amp_long) else False,
                   note=f"{end}; {lam_text}; {cyc}")
    if "fold" in wanted:
        folds = cycles.folds if cycles is not None else []
        f = folds[0] if folds else None
        claims.add(wanted["fold"], f.parameter if f else math.nan, par.unit,
                   passed=None if f else False,
                   note=(f"the unstable cycles born at the Hopf point turn back at a fold into "
                         f"stable cycles of {first} half-range {f.amplitude[0] * scale:.3g} "
                         f"{unit_text}: between the Hopf point and the fold a stable "
                         f"equilibrium, an unstable and a stable cycle coexist") if f else
                   (f"no fold of cycles within {len(cycles)} continuation steps "
                    f"({cycles.stop_reason})" if cycles is not None else "no cycles continued"))
    if "protocol_amplitude" in wanted:
        lasting = np.isfinite(amp_long) and amp_long >= 0.5 * amp_protocol
        lost = long.status[0] == FAILED and not np.isfinite(amp_protocol)
        claims.add(wanted["protocol_amplitude"], amp_protocol, shown,
                   passed=False if lost else None,
                   note=f"half-range of {first} sampled every {dt_paper:.4g} s between {t_tr:g} "
                        f"s and {t_win:g} s; "
                        + (f"none: solver failure ({cause}) at t = {long.final_time[0]:.4g} s "
                           "inside the window" if lost else
                           "the long run keeps an oscillation of this size" if lasting else
                           f"a transient: {amp_long:.3g} {unit_text} are left after "
                           f"{t_long:g} s"))
    return claims


def _dataset(model, name, mu, branch, modes, hopf, cycles, portrait_time, portrait, long, mu_p,
             amp_protocol, amp_long, spec, case, x0) -> xr.Dataset:
    n_cyc = len(cycles) if cycles is not None else 0
    folds = cycles.folds if cycles is not None else []
    nan = math.nan
    par = model.parameter(name)
    first = model.states[0].name
    scale, shown = model.display(first)
    data = {}
    for state in model.projection_states:
        k, (factor, unit) = model.index(state), model.display(state)
        data[f"equilibrium_{state}"] = (name, branch.state[:, k] * factor,
                                        attrs(f"equilibrium {state}", unit))
    data.update({
        "eig_real": ((name, "mode"), modes.real,
                     attrs("real part of the eigenvalue pair (decay rate if < 0)", "s-1")),
        "eig_imag": ((name, "mode"), modes.imag,
                     attrs("frequency of the eigenvalue pair", "rad s-1")),
        f"hopf_{name}": ((), hopf.value if hopf else nan,
                         attrs(f"{name} at the Hopf point", par.unit)),
        "hopf_frequency": ((), hopf.omega if hopf else nan,
                           attrs("frequency at the Hopf point", "rad s-1")),
        "first_lyapunov": ((), hopf.l1 if hopf else nan,
                           attrs("first Lyapunov coefficient (Kuznetsov's normalisation)", "1")),
        "crossing_speed": ((), hopf.crossing_speed if hopf else nan,
                           attrs(f"dRe(lambda)/d{par.plain()} at the Hopf point",
                                 _per_unit(par.unit))),
        f"cycle_{name}": ("cycle", cycles.parameter if n_cyc else np.zeros(0),
                          attrs(f"{name} of the periodic orbit", par.unit)),
        "cycle_period": ("cycle", cycles.period if n_cyc else np.zeros(0), attrs("period", "s")),
        "cycle_amplitude": ("cycle", cycles.amplitude[:, 0] * scale if n_cyc else np.zeros(0),
                            attrs(f"half-range of {first} on the orbit", shown)),
        "cycle_stable": ("cycle", cycles.stable.astype(np.int8) if n_cyc else np.zeros(0, np.int8),
                         attrs("1 if every non-trivial Floquet multiplier is inside the unit "
                               "circle", "1")),
        "cycle_max_multiplier": ("cycle",
                                 np.abs(cycles.multipliers).max(axis=1) if n_cyc else np.zeros(0),
                                 attrs("largest Floquet multiplier modulus", "1")),
        f"fold_{name}": ("fold", np.array([f.parameter for f in folds]),
                         attrs(f"{name} at a fold of cycles", par.unit)),
        "fold_amplitude": ("fold", np.array([f.amplitude[0] * scale for f in folds]),
                           attrs(f"{first} half-range at a fold of cycles", shown)),
    })
    for k, state in enumerate(model.state_names):
        factor, unit = model.display(state)
        data[f"portrait_{state}"] = ("portrait_time", portrait[:, k] * factor,
                                     attrs(state, unit))
    data.update({
        f"long_{first}": ("long_time", long.samples[0, :, 0] * scale,
                          attrs(f"{first} over the long run", shown)),
        "amplitude_protocol": ((), amp_protocol,
                               attrs(f"half-range of {first} in the paper's window, its "
                                     "sampling", shown)),
        "amplitude_long": ((), amp_long,
                           attrs(f"half-range of {first} at the end of the long run", shown)),
        "long_status": outcomes.trajectory_status((), long.status[0],
                                                  f"how the run at the portrait {name} ended"),
        "long_t_stop": outcomes.stop_time((), long.status[0], long.final_time[0],
                                          f"time the run at the portrait {name} stopped "
                                          "(divergence or solver failure; NaN if it reached "
                                          "the end)"),
    })
    coords = {
        name: (name, mu, field_attrs(name, par.long_name, par.unit)),
        "mode": ("mode", [1, 2], {"long_name": "eigenvalue pair (1: larger frequency)"}),
        "portrait_time": ("portrait_time", portrait_time, time_attrs("time in the paper's window")),
        "long_time": ("long_time", long.sample_time, time_attrs("time of the long run")),
    }
    fixed = case_inputs.overrides(spec.get("fixed"))
    extra = ({"wy2": fixed.get("wy2", 0.0), "wz2": fixed.get("wz2", 0.0)}
             if "wy2" in model.parameters else {})
    return xr.Dataset(data, coords=coords, attrs={
        "model": model.name, "parameter": name,
        "feature_point": spec.get("feature_point", ""), "case": case,
        "figure": spec.get("figure", ""),
        "criticality": hopf.criticality if hopf else "none",
        f"portrait_{name}": mu_p, "initial_state": str(x0.tolist()),
        "cycle_stop_reason": cycles.stop_reason if cycles is not None else "not continued",
        **extra})
