"""Paper Fig. 7 and the rigorous Hopf analysis behind §4.3, from the hopf study.

Fig. 7 (:func:`limit_cycle_portrait`) is the motion at ρ = 0.35 kg/m³ that the paper
calls a limit cycle of amplitude ≈ 1.6°: (a) the δ1–δ2 path [deg] and (b) the δ1–ωη
path [deg, rad/s] over the paper's 7-s window, and (c) δ1 [deg] over a long run, with
the 7-s window shaded, to show whether the oscillation persists.  The legend gives the
half-range of δ1 in the window (the paper's protocol), at the end of the long run and
the paper's value.

The Hopf figure (:func:`hopf_analysis`) shows what decides the question: (a) the real
parts of both eigenvalue pairs of the equilibrium [1/s] along ρ [kg/m³], the Hopf point
where one crosses zero, and the paper's ρ ≈ 0.5 kg/m³; (b) the bifurcation diagram —
amplitude (half-range of δ1) [deg] against ρ of the equilibrium (zero amplitude) and of
the periodic orbits continued from the Hopf point, solid where stable and dashed where
unstable, folds marked, with the amplitudes of Fig. 7 and the paper's 1.6°.  One colour
per hopf Dataset (wind case).
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr
from matplotlib.lines import Line2D

from ..io import scalar_value
from . import style
from .labels import case_wind, fmt, paper_value
from .phase import wind_label

__all__ = ["limit_cycle_portrait", "hopf_analysis", "case_label"]

PORTRAIT_REQUIRED = ("portrait_time", "portrait_delta1", "portrait_delta2")
ANALYSIS_REQUIRED = ("density", "eig_real")
PAPER_HOPF_CLAIM = "hopf.rho"
PAPER_AMPLITUDE_CLAIM = "hopf.cycle_amplitude"
PAPER_LINE = {"color": "black", "linestyle": ":", "lw": 1.1, "zorder": 4}
MODE_STYLES = {1: "-", 2: "--"}
PORTRAIT_HEIGHT = 2.9       # [inch], top row
LONG_RUN_HEIGHT = 2.2       # [inch], bottom row
ANALYSIS_SIZE = (style.PAGE_WIDTH, 3.6)


def case_label(ds: xr.Dataset) -> str:
    """Legend text of a hopf case: its wind (attributes ``wy2``/``wz2``, else read from the
    case name, e.g. ``fp1_rho_wy20``)."""
    return wind_label(*case_wind(ds.attrs))


# ----------------------------------------------------------------- Fig. 7

def _portrait_dataset(datasets: list[xr.Dataset], who: str) -> xr.Dataset:
    if not datasets:
        raise style.input_error(who, "no datasets given (need a hopf analysis with a portrait)")
    for ds in datasets:
        if "portrait_delta1" in ds.variables:
            style.require_variables(ds, PORTRAIT_REQUIRED, who,
                                    f"dataset {ds.attrs.get('case', '?')}")
            return ds
    raise style.input_error(who, f"none of the {len(datasets)} datasets has a portrait "
                     "(portrait_delta1 over portrait_time)")


def _amplitude_handles(ds: xr.Dataset) -> list[Line2D]:
    """Legend rows (no line) giving the half-range of δ1 by each protocol and the paper's."""
    rows = [("7-s window after the transient", scalar_value(ds, "amplitude_protocol")),
            ("end of the long run", scalar_value(ds, "amplitude_long")),
            ("paper (Fig. 7)", paper_value(PAPER_AMPLITUDE_CLAIM))]
    return [Line2D([], [], linestyle="none", label=f"{what}: {fmt(v, 3)}°")
            for what, v in rows if math.isfinite(v)]


def limit_cycle_portrait(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 7: the motion at the portrait density (0.35 kg/m³) of the first hopf Dataset
    that has one.  Writes ``out_base.png`` and ``out_base.svg``."""
    who = "limit_cycle_portrait"
    ds = _portrait_dataset(datasets, who)
    has_rate = "portrait_omega_eta" in ds.variables
    has_long = "long_delta1" in ds.variables and "long_time" in ds.variables
    rho = ds.attrs.get("portrait_density", math.nan)
    t = ds["portrait_time"].values.astype(float)
    d1 = ds["portrait_delta1"].values.astype(float)
    d2 = ds["portrait_delta2"].values.astype(float)
    ncols = 2 if has_rate else 1
    with style.styled():
        height = PORTRAIT_HEIGHT + (LONG_RUN_HEIGHT if has_long else 0.0)
        fig = style.new_figure(style.PAGE_WIDTH if ncols == 2 else style.COLUMN_WIDTH * 1.4,
                               height)
        grid = fig.add_gridspec(2 if has_long else 1, ncols,
                                height_ratios=[PORTRAIT_HEIGHT, LONG_RUN_HEIGHT]
                                if has_long else None)
        axes = [fig.add_subplot(grid[0, k]) for k in range(ncols)]
        colour = style.OKABE_ITO[0]
        ax = axes[0]
        ax.plot(d1, d2, color=colour, lw=0.7, label="7-s window")
        _start_marker(ax, d1, d2)
        ax.set_xlabel(r"pitch angle of attack $\delta_1$ [deg]")
        ax.set_ylabel(r"yaw angle of attack $\delta_2$ [deg]")
        ax.set_title(f"{ds.attrs.get('feature_point', '')}, ρ = {fmt(rho, 3)} kg/m³, "
                     f"{case_label(ds)}")
        ax.legend(handles=[*ax.get_legend_handles_labels()[0], *_amplitude_handles(ds)],
                  loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=1,
                  title=r"half-range of $\delta_1$", title_fontsize="small")
        if has_rate:
            ax = axes[1]
            w = ds["portrait_omega_eta"].values.astype(float)
            ax.plot(d1, w, color=colour, lw=0.7, label="7-s window")
            _start_marker(ax, d1, w)
            ax.set_xlabel(r"pitch angle of attack $\delta_1$ [deg]")
            ax.set_ylabel(r"transverse rate $\omega_\eta$ [rad/s]")
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2))
        if has_long:
            ax = fig.add_subplot(grid[1, :])
            axes.append(ax)
            lt = ds["long_time"].values.astype(float)
            ax.plot(lt, ds["long_delta1"].values.astype(float), color=colour, lw=0.5,
                    label=r"$\delta_1$, long run", rasterized=lt.size > 20000)
            finite_t = t[np.isfinite(t)]
            if finite_t.size:
                ax.axvspan(finite_t.min(), finite_t.max(), color="0.6", alpha=0.3, lw=0,
                           label="the paper's 7-s window")
            ax.set_xlabel("time [s]")
            ax.set_ylabel(r"$\delta_1$ [deg]")
            ax.legend(loc="upper right")
        for k, ax in enumerate(axes):
            style.panel_label(ax, k)
        style.save(fig, out_base)


def _start_marker(ax, x: np.ndarray, y: np.ndarray) -> None:
    """A black dot at the first finite point of a path."""
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if ok.size:
        ax.plot(x[ok[0]], y[ok[0]], marker="o", ms=3.5, color="black", linestyle="none",
                zorder=4, label="start of the window")


# ----------------------------------------------------------------- Hopf analysis

def _validate_analysis(datasets: list[xr.Dataset], who: str) -> None:
    if not datasets:
        raise style.input_error(who, "no datasets given (need at least one hopf analysis)")
    for k, ds in enumerate(datasets):
        style.require_variables(ds, ANALYSIS_REQUIRED, who, f"dataset {k}")
        if "density" not in ds["eig_real"].dims:
            raise style.input_error(who, f"dataset {k}: eig_real must be over density, "
                                    f"has dims {ds['eig_real'].dims}", ds)


def _modes(ds: xr.Dataset) -> list:
    """Mode labels of eig_real (coordinate ``mode``, else 1, 2, ...)."""
    other = [d for d in ds["eig_real"].dims if d != "density"]
    if not other:
        return [None]
    dim = other[0]
    if dim in ds.coords:
        return [v.item() for v in ds[dim].values]
    return list(range(1, ds.sizes[dim] + 1))


def _real_part(ds: xr.Dataset, mode) -> np.ndarray:
    var = ds["eig_real"]
    other = [d for d in var.dims if d != "density"]
    if not other:
        return var.values.astype(float)
    if other[0] in ds.coords:
        return var.sel({other[0]: mode}).values.astype(float)
    return var.isel({other[0]: int(mode) - 1}).values.astype(float)


def _draw_eigenvalues(ax, ds: xr.Dataset, colour: str) -> None:
    """Real parts of each mode along ρ and the Hopf point on the zero line."""
    rho = ds["density"].values.astype(float)
    for mode in _modes(ds):
        ax.plot(rho, _real_part(ds, mode), color=colour, lw=1.0,
                linestyle=MODE_STYLES.get(mode, "-."))
    hopf = scalar_value(ds, "hopf_density")
    if math.isfinite(hopf):
        ax.plot(hopf, 0.0, marker="o", ms=5, mfc=colour, mec="black", mew=0.6,
                linestyle="none", zorder=5)


def _draw_branches(ax, ds: xr.Dataset, colour: str) -> None:
    """Equilibrium (zero amplitude) and cycle branch, solid where stable, dashed where not."""
    rho = ds["density"].values.astype(float)
    real = ds["eig_real"].transpose("density", ...).values.astype(float)
    growth = np.nanmax(real.reshape(rho.size, -1), axis=1) if rho.size else np.zeros(0)
    zero = np.zeros_like(rho)
    ax.plot(rho, zero, color=colour, lw=0.9, linestyle="--", zorder=2)
    ax.plot(rho, np.where(growth < 0, zero, np.nan), color=colour, lw=1.8, zorder=3)
    if "cycle_amplitude" in ds.variables and "cycle_density" in ds.variables:
        x = ds["cycle_density"].values.astype(float)
        y = ds["cycle_amplitude"].values.astype(float)
        ax.plot(x, y, color=colour, lw=0.9, linestyle="--", zorder=2)
        if "cycle_stable" in ds.variables:
            stable = np.asarray(ds["cycle_stable"].values).astype(float) == 1
            ax.plot(x, np.where(stable, y, np.nan), color=colour, lw=1.8, zorder=3)
    if "fold_density" in ds.variables and "fold_amplitude" in ds.variables:
        ax.plot(ds["fold_density"].values.astype(float), ds["fold_amplitude"].values.astype(float),
                marker="s", ms=4.5, mfc="white", mec=colour, mew=1.0, linestyle="none", zorder=5)
    portrait = ds.attrs.get("portrait_density")
    for name, marker in (("amplitude_protocol", "^"), ("amplitude_long", "v")):
        value = scalar_value(ds, name)
        if math.isfinite(value) and portrait is not None:
            ax.plot(float(portrait), value, marker=marker, ms=5, color=colour, mec="black",
                    mew=0.5, linestyle="none", zorder=6)


def _case_summary(ds: xr.Dataset) -> str:
    """``wind: Hopf point ρ = .. kg/m³, l1 = .. (criticality)`` or ``wind: no Hopf point``."""
    rho = scalar_value(ds, "hopf_density")
    if not math.isfinite(rho):
        return f"{case_label(ds)}: no Hopf point"
    text = f"{case_label(ds)}: Hopf point ρ = {fmt(rho, 3)} kg/m³"
    l1 = scalar_value(ds, "first_lyapunov")
    if math.isfinite(l1):
        text += f", $l_1$ = {fmt(l1, 2)}"
    kind = str(ds.attrs.get("criticality", "")).strip()
    return text + (f" ({kind})" if kind else "")


def _portrait_density(datasets) -> float:
    """The density of the Fig. 7 portrait [kg/m³] (NaN if no Dataset has one)."""
    return next((float(d.attrs["portrait_density"]) for d in datasets
                 if "portrait_density" in d.attrs), math.nan)


def _analysis_legend(fig, datasets, colours) -> None:
    """One legend below both panels: cases by colour, then line and marker meanings."""
    handles = [Line2D([], [], color=c, lw=1.8, label=_case_summary(ds))
               for ds, c in zip(datasets, colours)]
    grey = "0.25"
    handles += [
        Line2D([], [], color=grey, lw=1.0, linestyle="-", label="(a) mode 1 (faster pair)"),
        Line2D([], [], color=grey, lw=1.0, linestyle="--", label="(a) mode 2 (slower pair)"),
        Line2D([], [], marker="o", ms=5, mfc=grey, mec="black", linestyle="none",
               label="Hopf point (Re λ = 0)"),
        Line2D([], [], color=grey, lw=1.8, label="(b) stable"),
        Line2D([], [], color=grey, lw=0.9, linestyle="--", label="(b) unstable"),
        Line2D([], [], marker="s", ms=4.5, mfc="white", mec=grey, linestyle="none",
               label="fold of the cycle branch"),
        Line2D([], [], marker="^", ms=5, color=grey, mec="black", linestyle="none",
               label="Fig. 7: 7-s window (paper's protocol)"),
        Line2D([], [], marker="v", ms=5, color=grey, mec="black", linestyle="none",
               label="Fig. 7: end of the long run"),
    ]
    rho, amplitude = paper_value(PAPER_HOPF_CLAIM), paper_value(PAPER_AMPLITUDE_CLAIM)
    if math.isfinite(rho):
        handles.append(Line2D([], [], label=f"paper: Hopf point ρ ≈ {rho:g} kg/m³", **PAPER_LINE))
    if math.isfinite(amplitude):
        handles.append(Line2D([], [], marker="*", ms=7, color="black", linestyle="none",
                              label=f"paper: limit cycle {amplitude:g}° at ρ = "
                                    f"{_portrait_density(datasets):g} kg/m³"))
    fig.legend(handles=handles, loc="outside lower center", ncols=3)


def hopf_analysis(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """The Hopf analysis: (a) eigenvalue real parts [1/s] and (b) branch amplitudes [deg]
    against air density [kg/m³], one colour per hopf Dataset.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    who = "hopf_analysis"
    _validate_analysis(datasets, who)
    colours = [style.OKABE_ITO[k % len(style.OKABE_ITO)] for k in range(len(datasets))]
    with style.styled():
        fig = style.new_figure(*ANALYSIS_SIZE)
        ax_eig, ax_amp = fig.subplots(1, 2)
        for ds, colour in zip(datasets, colours):
            _draw_eigenvalues(ax_eig, ds, colour)
            _draw_branches(ax_amp, ds, colour)
        ax_eig.axhline(0.0, color="0.4", lw=0.6, zorder=1)
        rho = paper_value(PAPER_HOPF_CLAIM)
        amplitude = paper_value(PAPER_AMPLITUDE_CLAIM)
        for ax in (ax_eig, ax_amp):
            if math.isfinite(rho):
                ax.axvline(rho, **PAPER_LINE)
            ax.set_xlabel(r"air density $\rho$ [kg/m³]")
        portrait = _portrait_density(datasets)
        if math.isfinite(amplitude) and math.isfinite(portrait):
            ax_amp.plot(portrait, amplitude, marker="*", ms=7, color="black",
                        linestyle="none", zorder=6)
        ax_eig.set_ylabel(r"real part of the eigenvalue pair Re $\lambda$ [1/s]")
        ax_eig.set_title("equilibrium eigenvalues")
        ax_amp.set_ylabel(r"amplitude (half-range of $\delta_1$) [deg]")
        ax_amp.set_title("equilibrium and periodic orbits")
        for k, ax in enumerate((ax_eig, ax_amp)):
            style.panel_label(ax, k)
        _analysis_legend(fig, datasets, colours)
        style.save(fig, out_base)
