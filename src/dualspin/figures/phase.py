"""Paper Fig. 3: δ1–δ2 phase trajectories under steady winds.

Each panel is one phase-trajectory Dataset (one study case): the path of the pitch
and yaw angles of attack (δ1, δ2) [deg] of every run, the no-wind reference run in
grey dashes, a cross at the equilibrium each run settles towards and a dot at the
common initial state.  A run the solver could not finish (``status`` flagged
``failed``: neither bounded nor divergent) ends in a black square, and its legend text
says when; that entry appears only when such a run is drawn.  Each panel's legend
sits below it, clear of the data.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr
from matplotlib.lines import Line2D

from . import style

__all__ = ["phase_portraits", "wind_label"]

REQUIRED = ("delta1", "delta2", "delta1_eq", "delta2_eq", "diverged", "t_diverged",
            "wy2", "wz2", "attrs:feature_point", "attrs:case")

PANEL_HEIGHT = 3.6  # [inch]
FAILED_MARK = {"marker": "s", "ms": 4, "color": "black", "linestyle": "none", "zorder": 5}
FAILED_LABEL = "last point before the solver failed"


def wind_label(wy2: float, wz2: float) -> str:
    """Legend text of a steady wind [m/s], e.g. ``$w_{y2}$ = 10 m/s``."""
    if wy2 and wz2:
        if wy2 == wz2:
            return f"$w_{{y2}}$ = $w_{{z2}}$ = {wy2:g} m/s"
        return f"$w_{{y2}}$ = {wy2:g} m/s, $w_{{z2}}$ = {wz2:g} m/s"
    if wz2:
        return f"$w_{{z2}}$ = {wz2:g} m/s"
    if wy2:
        return f"$w_{{y2}}$ = {wy2:g} m/s"
    return "no wind"


def _failed(ds: xr.Dataset, run: int) -> bool:
    """Whether the solver failed on ``run`` (its ``status`` flagged ``failed``)."""
    if "status" not in ds.variables:
        return False
    var = ds["status"]
    meanings = str(var.attrs.get("flag_meanings", "")).split()
    values = np.atleast_1d(var.attrs.get("flag_values", np.arange(len(meanings))))
    codes = [int(v) for v, m in zip(values, meanings) if m == "failed"]
    return int(var.values[run]) in codes


def _run_label(ds: xr.Dataset, run: int) -> str:
    """Legend text of one run: its wind, ``(reference)`` for run 0, how it stopped."""
    text = wind_label(float(ds.wy2[run]), float(ds.wz2[run]))
    if run == 0:
        text += " (reference)"
    if int(ds.diverged[run]) == 1:
        text += f", diverged at t = {float(ds.t_diverged[run]):.2f} s"
    elif _failed(ds, run):
        when = float(ds.t_stop[run]) if "t_stop" in ds.variables else math.nan
        text += ", solver failure" + (f" at t = {when:.2f} s" if math.isfinite(when) else "")
    return text


def _draw_panel(ax, ds: xr.Dataset) -> None:
    """Trajectories δ2 against δ1 [deg] of every run and each run's equilibrium [deg]."""
    any_failed = False
    for run in range(ds.sizes["run"]):
        if run == 0:
            kw = {"color": style.REFERENCE_GREY, "linestyle": "--", "zorder": 1}
        else:
            kw = {"color": style.OKABE_ITO[(run - 1) % len(style.OKABE_ITO)],
                  "linestyle": "-", "zorder": 2}
        ax.plot(ds.delta1[run], ds.delta2[run], label=_run_label(ds, run), lw=0.7, **kw)
        ax.plot(float(ds.delta1_eq[run]), float(ds.delta2_eq[run]), marker="X", ms=6,
                mec="black", mew=0.6, color=kw["color"], linestyle="none", zorder=4)
        ax.plot(float(ds.delta1[run, 0]), float(ds.delta2[run, 0]), marker="o", ms=3.5,
                color="black", linestyle="none", zorder=4)
        if _failed(ds, run):
            d1, d2 = ds.delta1[run].values, ds.delta2[run].values
            ok = np.flatnonzero(np.isfinite(d1) & np.isfinite(d2))
            if ok.size:
                ax.plot(d1[ok[-1]], d2[ok[-1]], **FAILED_MARK)
                any_failed = True
    ax.set_xlabel(r"pitch angle of attack $\delta_1$ [deg]")
    ax.set_ylabel(r"yaw angle of attack $\delta_2$ [deg]")
    ax.set_title(f"{ds.attrs['feature_point']}, case {ds.attrs['case']}")
    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], marker="X", ms=6, mec="black", mew=0.6, color="white",
                       linestyle="none", label="equilibrium"),
                Line2D([], [], marker="o", ms=3.5, color="black", linestyle="none",
                       label="initial state")]
    if any_failed:
        handles.append(Line2D([], [], label=FAILED_LABEL, **FAILED_MARK))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2)


def _validate(datasets: list[xr.Dataset]) -> None:
    """Raise an input error unless ``datasets`` is a non-empty list of phase-trajectory sets."""
    if not datasets:
        raise style.input_error("phase_portraits", "no datasets given (need at least one)")
    for k, ds in enumerate(datasets):
        style.require_variables(ds, REQUIRED, "phase_portraits", f"dataset {k}")
        if ds.sizes["run"] == 0:
            raise style.input_error("phase_portraits", f"dataset {k} has no runs", ds)


def phase_portraits(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 3: one δ1–δ2 phase portrait per Dataset, two panels per row, labelled (a), (b), ...

    Axes: δ1 [deg] (x) and δ2 [deg] (y).  Writes ``out_base.png`` and ``out_base.svg``.
    """
    _validate(datasets)
    ncols = min(2, len(datasets))
    nrows = math.ceil(len(datasets) / ncols)
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH if ncols == 2 else style.COLUMN_WIDTH,
                               PANEL_HEIGHT * nrows)
        axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
        for k, (ax, ds) in enumerate(zip(axes, datasets)):
            _draw_panel(ax, ds)
            style.panel_label(ax, k)
        for ax in axes[len(datasets):]:
            ax.set_visible(False)
        style.save(fig, out_base)
