"""Paper Fig. 3: δ1–δ2 phase trajectories under steady winds.

Each panel is one phase-trajectory Dataset (one study case): the path of the pitch
and yaw angles of attack (δ1, δ2) [deg] of every run, the no-wind reference run in
grey dashes, a cross at the equilibrium each run settles towards and a dot at the
common initial state.  A run the solver could not finish (``status`` flagged
``failed``: neither bounded nor divergent) ends in a black square, and its legend text
says when; that entry appears only when such a run is drawn.  Each panel's legend,
below it, lists that panel's runs; what all panels share (the reference run when it is
the same in each, equilibrium, initial state, solver failure) is explained once, in a
legend below the figure.
Units are the dataset's own (``units`` of ``delta1``, ``delta2``, ``wy2``).
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr
from matplotlib.lines import Line2D

from . import legend, style
from .inputs import input_error, require_variables
from .labels import axis_label
from ..io import flag_codes
from .quantity import DEGREE, duration_units, with_unit

__all__ = ["phase_portraits", "wind_label"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "fig3": {
        "draws": "phase_portraits",
        "order": 0,
        "inputs": [{"study": "phase_trajectories"}],
        "category": "4.1 Phase trajectories",
        "title": "Fig. 3 — phase trajectories under steady wind",
        "shows": ("δ1–δ2 paths over 7 s from the default initial state for the four wind sets "
                  "of the paper, each against the no-wind path."),
        "paper": ("The vertical wind w_y2 shifts the centre of the trajectory along δ1 and "
                  "shrinks the δ1 amplitude; the lateral wind w_z2 shifts it along δ2 and grows "
                  "the δ2 amplitude; the shift is about proportional to the wind speed; the "
                  "rocket resists the same wind better at FP1 than at FP2."),
        "claims": r"Fig\. 3(?![0-9])",
        "caption": ("Fig. 3: phase trajectories (δ1, δ2) over 7 s from the default initial "
                    "state, for the four wind sets of the paper, each against the no-wind "
                    "trajectory (grey dashes). Markers: the equilibrium each run settles "
                    "towards and the initial state, explained once below the figure; each "
                    "panel's legend lists its runs. The vertical wind w_y2 shifts the centre "
                    "along δ1, the lateral wind w_z2 along δ2."),
    },
}

REQUIRED = ("delta1", "delta2", "delta1_eq", "delta2_eq", "diverged", "t_diverged",
            "wy2", "wz2", "attrs:feature_point", "attrs:case")

PANEL_HEIGHT = 3.6  # [inch]
FAILED_MARK = {"marker": "s", "ms": 4, "color": "black", "linestyle": "none", "zorder": 5}
FAILED_LABEL = "last point before the solver failed"


def wind_label(wy2: float, wz2: float, units: str = "m s-1") -> str:
    """Legend text of a steady wind in ``units`` (CF), e.g. ``$w_{y2}$ = 10 m s⁻¹``."""
    def speed(value: float) -> str:
        return with_unit(f"{value:g}".replace("-", "\N{MINUS SIGN}"), units)

    if wy2 and wz2:
        if wy2 == wz2:
            return f"$w_{{y2}}$ = $w_{{z2}}$ = {speed(wy2)}"
        return f"$w_{{y2}}$ = {speed(wy2)}, $w_{{z2}}$ = {speed(wz2)}"
    if wz2:
        return f"$w_{{z2}}$ = {speed(wz2)}"
    if wy2:
        return f"$w_{{y2}}$ = {speed(wy2)}"
    return "no wind"


def _failed(ds: xr.Dataset, run: int) -> bool:
    """Whether the solver failed on ``run`` (its ``status`` flagged ``failed``)."""
    if "status" not in ds.variables:
        return False
    code = flag_codes(ds["status"]).get("failed")
    return code is not None and int(ds["status"].values[run]) == code


def _run_label(ds: xr.Dataset, run: int) -> str:
    """Legend text of one run: its wind, ``(reference)`` for run 0, how it stopped."""
    text = wind_label(float(ds.wy2[run]), float(ds.wz2[run]),
                      ds["wy2"].attrs.get("units", "m s-1"))
    if run == 0:
        text += " (reference)"
    if int(ds.diverged[run]) == 1:
        when = with_unit(f"{float(ds.t_diverged[run]):.2f}",
                         duration_units(ds["t_diverged"].attrs.get("units")))
        text += f", diverged at t = {when}"
    elif _failed(ds, run):
        when = float(ds.t_stop[run]) if "t_stop" in ds.variables else math.nan
        units = duration_units(ds["t_stop"].attrs.get("units") if "t_stop" in ds.variables
                               else None)
        text += ", solver failure" + (f" at t = {with_unit(f'{when:.2f}', units)}"
                                      if math.isfinite(when) else "")
    return text


def _draw_panel(ax, ds: xr.Dataset, shared_reference: str | None = None) -> bool:
    """Trajectories δ2 against δ1 [deg] of every run and each run's equilibrium [deg];
    whether a run ended in a solver failure.  A reference run labelled
    ``shared_reference`` is left out of the panel's legend (the figure's lists it)."""
    any_failed = False
    for run in range(ds.sizes["run"]):
        if run == 0:
            kw = {"color": style.REFERENCE_GREY, "linestyle": "--", "zorder": 1}
        else:
            kw = {"color": style.OKABE_ITO[(run - 1) % len(style.OKABE_ITO)],
                  "linestyle": "-", "zorder": 2}
        label = _run_label(ds, run)
        ax.plot(ds.delta1[run], ds.delta2[run], lw=0.7, **kw,
                label=f"_{label}" if label == shared_reference else label)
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
    ax.set_xlabel(axis_label("pitch angle of attack", r"$\delta_1$",
                             ds["delta1"].attrs.get("units", DEGREE)))
    ax.set_ylabel(axis_label("yaw angle of attack", r"$\delta_2$",
                             ds["delta2"].attrs.get("units", DEGREE)))
    ax.set_title(f"{ds.attrs['feature_point']}, case {ds.attrs['case']}")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2)
    return any_failed


def _marks_legend(fig, axes, any_failed: bool, reference: str | None) -> None:
    """The legend of the marks every panel shares, once for the figure: the reference
    run (when every panel's is the same), equilibrium, initial state, solver failure."""
    handles = []
    if reference is not None:
        handles.append(Line2D([], [], color=style.REFERENCE_GREY, linestyle="--", lw=0.7,
                              label=reference))
    if legend.style_drawn(axes, marker="X"):
        handles.append(Line2D([], [], marker="X", ms=6, mec="black", mew=0.6, color="white",
                              linestyle="none", label="equilibrium"))
    if legend.style_drawn(axes, marker="o"):
        handles.append(Line2D([], [], marker="o", ms=3.5, color="black", linestyle="none",
                              label="initial state"))
    if any_failed:
        handles.append(Line2D([], [], label=FAILED_LABEL, **FAILED_MARK))
    legend.figure_legend(fig, [], proxies=handles, ncols=3)


def _validate(datasets: list[xr.Dataset]) -> None:
    """Raise an input error unless ``datasets`` is a non-empty list of phase-trajectory sets."""
    if not datasets:
        raise input_error("phase_portraits", "no datasets given (need at least one)")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, "phase_portraits", f"dataset {k}")
        if ds.sizes["run"] == 0:
            raise input_error("phase_portraits", f"dataset {k} has no runs", ds)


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
        failed = False
        references = {_run_label(ds, 0) for ds in datasets}
        reference = references.pop() if len(references) == 1 else None
        for k, (ax, ds) in enumerate(zip(axes, datasets)):
            failed |= _draw_panel(ax, ds, reference)
            style.panel_label(ax, k)
        for ax in axes[len(datasets):]:
            ax.set_visible(False)
        _marks_legend(fig, axes[:len(datasets)], failed, reference)
        style.save(fig, out_base)
