"""Small synthetic Datasets in the schemas of the projection-sequence, threshold, hopf
and critical-trajectory studies (for the figure and report tests)."""

from __future__ import annotations

import numpy as np
import xarray as xr

STATUS_ATTRS = {"units": "1", "long_name": "class of the motion", "flag_values": [0, 1, 2, 3],
                "flag_meanings": "settled oscillating diverged failed", "status_of": "trajectory"}
RUN_STATUS_ATTRS = {"units": "1", "long_name": "how the run ended", "flag_values": [0, 1, 2],
                    "flag_meanings": "reached_end diverged failed", "status_of": "trajectory"}
FAILED = 3
FIXED_DEFAULTS = {"wy2": 0.0, "wz2": 0.0, "cm_alpha3": 0.0, "cm_q3": 0.0}
#: Time axes as the studies write them: seconds from the start of the run, with a
#: nominal reference time (CF §4.4).
TIME_UNITS = "s since 2000-01-01 00:00:00"


def _var(dims, data, units, long_name, **extra):
    return (dims, data, {"units": units, "long_name": long_name, **extra})


def claims(ids, values, units=None, passes=None) -> dict:
    """The claim_* variables of a study (ClaimSet's layout)."""
    n = len(ids)
    return {
        "claim_value": _var("claim", np.asarray(values, float), "see claim_unit",
                            "reproduced value of the claim"),
        "claim_unit": _var("claim", np.array(units or ["1"] * n, dtype=object), "1",
                           "unit of claim_value"),
        "claim_pass": _var("claim", np.asarray(passes if passes is not None else [np.nan] * n,
                                               float), "1", "qualitative check"),
        "claim_note": _var("claim", np.array(["synthetic"] * n, dtype=object), "1",
                           "how the claim was evaluated"),
    }


def _transitions(values, status):
    change = np.flatnonzero(np.diff(status) != 0)
    return (values[change], values[change + 1], status[change].astype(np.int8),
            status[change + 1].astype(np.int8))


def sequence_dataset(case="fp1_rho", *, parameter="density", symbol="ρ", units="kg m-3",
                     start=0.1, stop=1.2, n=45, critical=0.5, kind="hopf", fp="FP1",
                     figure="fig6", panel="", fixed=None, section=True, n_samples=30,
                     seed=0, failed=()) -> xr.Dataset:
    """A projection sequence: ``kind`` "hopf" (oscillates below ``critical``), "diverge"
    (diverges above it) or "none" (always settles).  The values nearest those in
    ``failed`` are runs the solver could not finish (class 3), stopped half-way."""
    rng = np.random.default_rng(seed)
    values = np.sort(np.unique(np.r_[np.linspace(start, stop, n),
                                     critical + np.array([-0.004, -0.001, 0.001, 0.004])
                                     * (stop - start)]))
    t = 3.5 + 0.1167 * np.arange(n_samples)
    phase = rng.uniform(0, 2 * np.pi, n_samples)
    status = np.zeros(values.size, np.int8)
    t_div = np.full(values.size, np.nan)
    proj = np.empty((values.size, n_samples))
    for i, v in enumerate(values):
        if kind == "hopf" and v < critical:
            status[i] = 1
            proj[i] = 2.5 * np.sqrt((critical - v) / (stop - start)) * np.sin(phase)
        elif kind == "diverge" and v > critical:
            status[i] = 2
            cut = max(1, int(n_samples * (1 - (v - critical) / (stop - critical + 1e-9))) - 1)
            proj[i] = 3.0 * np.exp(0.2 * np.arange(n_samples)) * np.sin(phase)
            proj[i, cut:] = np.nan
            t_div[i] = t[min(cut, n_samples - 1)]
        elif kind == "diverge":
            status[i] = 1
            proj[i] = -2.0 + 0.5 * np.sin(phase) * v / critical
        else:
            proj[i] = -0.02 * v + 1e-4 * np.sin(phase)
    if kind == "diverge":
        proj[values > critical + 0.9 * (stop - critical)] = np.nan    # fully NaN runs
    t_stop = t_div.copy()
    cause = np.full(values.size, "", dtype=object)
    for v in failed:
        i = int(np.argmin(np.abs(values - v)))
        status[i], t_div[i], cause[i] = FAILED, np.nan, "max_steps"
        proj[i, n_samples // 2:] = np.nan
        t_stop[i] = t[n_samples // 2]
    lower, upper, frm, to = _transitions(values, status)
    amp = (np.nanmax(proj, 1, initial=-np.inf) - np.nanmin(proj, 1, initial=np.inf)) / 2
    amp[~np.isfinite(amp)] = np.nan
    fixed = {**FIXED_DEFAULTS, **(fixed or {})}
    data = {
        "projection": _var(("value", "sample"), proj, "deg", "delta1 sampled after the transient"),
        "status": ("value", status, STATUS_ATTRS),
        "amplitude": _var("value", amp, "deg", "half-range of the projection"),
        "t_diverged": _var("value", t_div, "s", "time of divergence"),
        "t_stop": _var("value", t_stop, "s", "time the integration stopped"),
        "failure": _var("value", cause, "1", "cause of the solver failure"),
        "transition_lower": _var("transition", lower, units, "lower end of the bracket"),
        "transition_upper": _var("transition", upper, units, "upper end of the bracket"),
        "transition_from": _var("transition", frm, "1", "status below"),
        "transition_to": _var("transition", to, "1", "status above"),
        **claims([f"seq.{case}.x"], [1.0]),
    }
    if section:
        sec = np.where(np.isfinite(proj[:, :8]), proj[:, :8] * 0.9, np.nan)
        data["section"] = _var(("value", "crossing"), sec, "deg", "delta1 at section crossings")
    return xr.Dataset(
        data,
        coords={"value": ("value", values, {"units": units, "long_name": parameter}),
                "sample_time": ("sample", t, {"units": "s", "long_name": "sample time"}),
                "claim": ("claim", np.array([f"seq.{case}.x"], dtype=object),
                          {"units": "1", "long_name": "claim id"})},
        attrs={"parameter": parameter, "parameter_symbol": symbol, "component": "delta1",
               "feature_point": fp, "case": case, "figure": figure, "panel": panel,
               **fixed, "duration": 7.0, "transient": 3.5, "sample_interval": 0.1167,
               "settle_tolerance_deg": 0.01,
               "history": "2026-01-01T10:00:05Z created by dualspin 0.1.0: dualspin run",
               "config_sha256": "a" * 64, "git_commit": "0123abcd",
               "package_versions": "python=3.11 numpy=2.0"},
    )


def fig10_sequences():
    """The four panels of Fig. 10."""
    common = {"fp": "FP2", "figure": "fig10", "kind": "diverge"}
    return [
        sequence_dataset("fp2_mz2_wy60", parameter="cm_alpha3", symbol="m_z2", units="rad-3",
                         start=0, stop=30, critical=22.8, panel="a", fixed={"wy2": 60.0}, **common),
        sequence_dataset("fp2_mz2_wz60", parameter="cm_alpha3", symbol="m_z2", units="rad-3",
                         start=0, stop=30, critical=18.7, panel="b", fixed={"wz2": 60.0}, **common),
        sequence_dataset("fp2_wy_mz2_30", parameter="wy2", symbol="w_y2", units="m s-1",
                         start=0, stop=60, critical=51.5, panel="c", fixed={"cm_alpha3": 30.0},
                         **common),
        sequence_dataset("fp2_wz_mz2_30", parameter="wz2", symbol="w_z2", units="m s-1",
                         start=0, stop=60, critical=44.8, panel="d", fixed={"cm_alpha3": 30.0},
                         **common),
    ]


def threshold_dataset(case="mz2_wind60", *, figure="fig10", variants=None, lost=()) -> xr.Dataset:
    """A threshold set; ``variants`` is a list of (label, claim, swept, panel, critical, unit).
    The variants indexed in ``lost`` have no critical value: a checked end failed."""
    variants = variants or [("w_y2 = 60 m/s", "thr.mz2.wy60", "cm_alpha3", "a", 22.9, "rad-3"),
                            ("w_z2 = 60 m/s", "thr.mz2.wz60", "cm_alpha3", "b", 18.5, "rad-3")]
    crit = np.array([v[4] for v in variants])
    ladder = np.array([7.0, 14.0, 28.0])
    signs = np.array([f"{a}{b}{c}{d}" for a in "+-" for b in "+-" for c in "+-" for d in "+-"],
                     dtype=object)
    rng = np.random.default_rng(1)
    by_sign = crit[:, None] * (1 + 0.02 * rng.standard_normal((crit.size, signs.size)))
    unit = variants[0][5]
    code = np.zeros(crit.size, np.int8)
    reason = np.full(crit.size, "", dtype=object)
    for i in lost:
        crit[i], code[i] = np.nan, 2
        reason[i] = f"checked end: solver failure (max_steps) at {variants[i][2]} = 80 at t = 0.4 s"
    return xr.Dataset(
        {
            "critical": _var("variant", crit, unit, "critical value"),
            "critical_lower": _var("variant", crit - 0.01, unit, "lower end of the bracket"),
            "critical_upper": _var("variant", crit + 0.01, unit, "upper end of the bracket"),
            "end_time": _var("variant", np.full(crit.size, 28.0), "s", "end time used"),
            "ladder_lower": _var(("variant", "ladder"), crit[:, None] - 1 / ladder, unit, "lower"),
            "ladder_upper": _var(("variant", "ladder"), crit[:, None] + 1 / ladder, unit, "upper"),
            "critical_by_sign": _var(("variant", "sign"), by_sign, unit, "critical by sign"),
            "critical_status": ("variant", code, {
                "units": "1", "long_name": "outcome of the search", "flag_values": [0, 1, 2],
                "flag_meanings": "bracketed no_change failed", "status_of": "threshold"}),
            "critical_reason": _var("variant", reason, "1", "why the critical value is NaN"),
            **claims([v[1] for v in variants], crit, [v[5] for v in variants]),
        },
        coords={
            "variant_label": ("variant", np.array([v[0] for v in variants], dtype=object),
                              {"units": "1", "long_name": "variant"}),
            "claim_id": ("variant", np.array([v[1] for v in variants], dtype=object),
                         {"units": "1", "long_name": "claim id"}),
            "swept": ("variant", np.array([v[2] for v in variants], dtype=object),
                      {"units": "1", "long_name": "swept field"}),
            "panel": ("variant", np.array([v[3] for v in variants], dtype=object),
                      {"units": "1", "long_name": "panel"}),
            "ladder_end_time": ("ladder", ladder, {"units": "s", "long_name": "end time"}),
            "sign_pattern": ("sign", signs, {"units": "1", "long_name": "signs"}),
            "claim": ("claim", np.array([v[1] for v in variants], dtype=object),
                      {"units": "1", "long_name": "claim id"}),
        },
        attrs={"feature_point": "FP2", "case": case, "figure": figure,
               "history": "2026-01-01T10:00:20Z created by dualspin 0.1.0: dualspin run",
               "config_sha256": "b" * 64, "git_commit": "0123abcd",
               "package_versions": "python=3.11 numpy=2.0"},
    )


def fig10_thresholds():
    return [threshold_dataset(),
            threshold_dataset("wind_mz2_30", variants=[
                ("m_z2 = 30", "thr.wy.mz2_30", "wy2", "c", 51.0, "m s-1"),
                ("m_z2 = 30", "thr.wz.mz2_30", "wz2", "d", 44.1, "m s-1")])]


def hopf_dataset(case="fp1_rho", *, hopf_density=0.42, portrait=True, cycles=True,
                 wy2=None) -> xr.Dataset:
    """A hopf analysis: eigenvalues along ρ, a subcritical cycle branch with one fold and,
    if ``portrait``, the ρ = 0.35 kg m⁻³ portrait and long run."""
    rho = np.linspace(1.2, 0.1, 56)
    re1 = 0.8 * (hopf_density - rho) if np.isfinite(hopf_density) else -0.5 - 0.1 * rho
    re2 = -1.5 * rho
    data = {
        "equilibrium_delta1": _var("density", -0.01 * rho, "deg", "equilibrium delta1"),
        "equilibrium_delta2": _var("density", 0.001 * rho, "deg", "equilibrium delta2"),
        "eig_real": _var(("density", "mode"), np.stack([re1, re2], 1), "s-1", "real part"),
        "eig_imag": _var(("density", "mode"), np.stack([33 + rho, 30 + rho], 1), "rad s-1",
                         "imaginary part"),
        "hopf_density": _var((), hopf_density, "kg m-3", "Hopf point"),
        "hopf_frequency": _var((), 33.4, "rad s-1", "frequency at the Hopf point"),
        "first_lyapunov": _var((), 0.7, "1", "first Lyapunov coefficient"),
        **claims([hopf_claim_id(case)], [hopf_density], ["kg m-3"]),
    }
    coords = {"density": ("density", rho, {"units": "kg m-3", "long_name": "air density"}),
              "mode": ("mode", [1, 2], {"units": "1", "long_name": "mode"})}
    if cycles:
        s = np.linspace(0, 1, 30)
        dens = hopf_density + 0.1 * s - 0.25 * s ** 2 if np.isfinite(hopf_density) else s
        amp = 8.0 * s
        stable = (s > 0.2).astype(np.int8)
        data.update({
            "cycle_density": _var("cycle", dens, "kg m-3", "density of the cycle"),
            "cycle_period": _var("cycle", np.full(30, 0.19), "s", "period"),
            "cycle_amplitude": _var("cycle", amp, "deg", "half-range of delta1"),
            "cycle_stable": _var("cycle", stable, "1", "1 if stable"),
            "fold_density": _var("fold", dens[[6]], "kg m-3", "fold density"),
            "fold_amplitude": _var("fold", amp[[6]], "deg", "fold amplitude"),
        })
    else:
        data.update({"fold_density": _var("fold", np.zeros(0), "kg m-3", "fold density"),
                     "fold_amplitude": _var("fold", np.zeros(0), "deg", "fold amplitude")})
    attrs = {"feature_point": "FP1", "case": case, "criticality": "subcritical",
             "portrait_density": 0.35,
             "history": "2026-01-01T10:01:40Z created by dualspin 0.1.0: dualspin run",
             "config_sha256": "c" * 64, "git_commit": "0123abcd",
             "package_versions": "python=3.11 numpy=2.0"}
    if wy2 is not None:
        attrs["wy2"] = wy2
    if portrait:
        t = np.linspace(0, 7, 700)
        lt = np.linspace(0, 300, 3000)
        d1 = np.exp(-0.3 * t) * np.cos(33 * t)
        data.update({
            "portrait_delta1": _var("portrait_time", d1, "deg", "delta1"),
            "portrait_delta2": _var("portrait_time", np.exp(-0.3 * t) * np.sin(33 * t), "deg",
                                    "delta2"),
            "portrait_omega_eta": _var("portrait_time", -33 * np.exp(-0.3 * t) * np.sin(33 * t)
                                       * np.pi / 180, "rad s-1", "omega_eta"),
            "portrait_omega_zeta": _var("portrait_time", np.zeros_like(t), "rad s-1",
                                        "omega_zeta"),
            "long_delta1": _var("long_time", np.exp(-0.02 * lt) * np.cos(33 * lt), "deg", "delta1"),
            "amplitude_protocol": _var((), 0.3, "deg", "half-range in the 7-s window"),
            "amplitude_long": _var((), 0.002, "deg", "half-range at the end of the long run"),
        })
        coords["portrait_time"] = ("portrait_time", t, {"units": TIME_UNITS, "long_name": "time"})
        coords["long_time"] = ("long_time", lt, {"units": TIME_UNITS, "long_name": "time"})
    coords["claim"] = ("claim", np.array([hopf_claim_id(case)], dtype=object),
                       {"units": "1", "long_name": "claim id"})
    return xr.Dataset(data, coords=coords, attrs=attrs)


def hopf_claim_id(case: str) -> str:
    """The Hopf-point claim of a hopf case: hopf.rho, hopf.rho.wy20, ..."""
    return "hopf.rho" if case == "fp1_rho" else f"hopf.rho.{case.split('_')[-1]}"


def critical_dataset(*, diverge=False, near=False, failed=False) -> xr.Dataset:
    """The Fig. 12 trajectory: a wind-offset oscillation of amplitude near δc; with
    ``near`` also the run just below the model's own threshold (``near_*``).  With
    ``diverge`` the run stops at t = 5 s by divergence, with ``failed`` by a solver
    failure (``status`` 1 or 2)."""
    t = np.linspace(0, 7, 1400)
    d1 = -12 + 12 * np.cos(8.5 * t) * (1 - np.exp(-t))
    d2 = 12 * np.sin(8.5 * t) * (1 - np.exp(-t))
    if diverge or failed:
        d1[1000:] = np.nan
        d2[1000:] = np.nan
    status = 2 if failed else 1 if diverge else 0
    total = np.hypot(d1, d2)
    extra = {}
    if near:
        extra = {"near_delta1": _var("time", 0.9 * d1, "deg", "delta1 near the threshold"),
                 "near_delta2": _var("time", 0.9 * d2, "deg", "delta2 near the threshold"),
                 "near_total_aoa": _var("time", 0.9 * total, "deg", "total angle near it"),
                 "near_cm_alpha3": _var((), 21.5, "rad-3", "largest bounded m_z2"),
                 "near_delta_c": _var((), 26.2, "deg", "delta_c there"),
                 "near_delta_m": _var((), 0.9 * float(np.nanmax(total)), "deg", "delta_m there")}
    return xr.Dataset(
        {
            "delta1": _var("time", d1, "deg", "pitch angle of attack"),
            "delta2": _var("time", d2, "deg", "yaw angle of attack"),
            "omega_eta": _var("time", np.gradient(d1, t) * np.pi / 180, "rad s-1", "rate"),
            "omega_zeta": _var("time", np.gradient(d2, t) * np.pi / 180, "rad s-1", "rate"),
            "total_aoa": _var("time", total, "deg", "total angle of attack"),
            "delta_c": _var((), 25.6, "deg", "sqrt(-mz0/mz2)"),
            "delta_m": _var((), float(np.nanmax(total)) / 1.0, "deg", "oscillation amplitude"),
            "status": ((), np.int8(status), RUN_STATUS_ATTRS),
            "t_stop": _var((), t[999] if status else np.nan, "s", "time the run stopped"),
            **claims(["delta_c", "delta_m"], [25.6, float(np.nanmax(total))], ["deg", "deg"]),
            **extra,
        },
        coords={"time": ("time", t, {"units": TIME_UNITS, "long_name": "time"}),
                "claim": ("claim", np.array(["delta_c", "delta_m"], dtype=object),
                          {"units": "1", "long_name": "claim id"})},
        attrs={"feature_point": "FP2", "case": "fp2_mz2_22p7", "figure": "fig12",
               "cm_alpha3": 22.7, "wy2": 60.0,
               "history": "2026-01-01T10:00:30Z created by dualspin 0.1.0: dualspin run",
               "config_sha256": "d" * 64, "git_commit": "0123abcd",
               "package_versions": "python=3.11 numpy=2.0"},
    )
