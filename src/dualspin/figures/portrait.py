"""Paper Fig. 7: the motion the paper calls a limit cycle, over its window and long after.

:func:`limit_cycle_portrait` draws, from the hopf study, the motion at ρ = 0.35 kg m⁻³
that the paper calls a limit cycle of amplitude ≈ 1.6°: (a) the δ1–δ2 path [deg] and
(b) the δ1–ωη path [deg, rad s⁻¹] over the paper's 7-s window, and (c) δ1 [deg] over a
long run, with the 7-s window shaded, to show whether the oscillation persists.  A note
under (a) gives the half-range of δ1 in the window (the paper's protocol), at the end of
the long run and the paper's value; one legend below the figure explains the marks.
Units are the dataset's own (``units`` of each variable).
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from ..io import scalar_value
from . import legend, style
from .inputs import input_error, require_variables
from .hopf import case_label
from .labels import axis_label, paper_value
from .quantity import DEGREE, duration_units, quantity

__all__ = ["limit_cycle_portrait"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "fig7": {
        "draws": "limit_cycle_portrait",
        "order": 4,
        "inputs": [{"study": "hopf", "model": "rocket4"}],
        "category": "4.3 Bifurcation in air density",
        "title": "Fig. 7 — the 'limit cycle' at ρ = 0.35 kg m⁻³",
        "shows": ("The motion over the paper's 7-s window beside a long run at the same "
                  "density."),
        "paper": ("At ρ = 0.35 kg m⁻³ the trajectory is a limit cycle, a periodic solution born "
                  "at the Hopf bifurcation, of the amplitude in the table."),
        "claims": r"Fig\. 7(?![0-9])",
        "caption": ("Fig. 7: the motion at the portrait density (FP1, no wind), which the paper "
                    "calls a limit cycle: δ1–δ2 and δ1–ωη over the paper's 7-s window, and δ1 "
                    "over a long run with that window shaded. The note under (a) gives the "
                    "half-range of δ1 in the window after its transient, at the end of the long "
                    "run, and the paper's value: a decaying oscillation and a limit cycle look "
                    "alike in 7 s."),
    },
}

PORTRAIT_REQUIRED = ("portrait_time", "portrait_delta1", "portrait_delta2")
PAPER_AMPLITUDE_CLAIM = "hopf.cycle_amplitude"
PORTRAIT_HEIGHT = 2.9       # [inch], top row
LONG_RUN_HEIGHT = 2.2       # [inch], bottom row


def _portrait_dataset(datasets: list[xr.Dataset], who: str) -> xr.Dataset:
    if not datasets:
        raise input_error(who, "no datasets given (need a hopf analysis with a portrait)")
    for ds in datasets:
        if "portrait_delta1" in ds.variables:
            require_variables(ds, PORTRAIT_REQUIRED, who,
                                    f"dataset {ds.attrs.get('case', '?')}")
            return ds
    raise input_error(who, f"none of the {len(datasets)} datasets has a portrait "
                            "(portrait_delta1 over portrait_time)")


def _units(ds: xr.Dataset, name: str, default: str) -> str:
    return ds[name].attrs.get("units", default) if name in ds.variables else default


def _window_name(t: np.ndarray, units: str) -> str:
    """``7-s window`` from the span of the portrait's times."""
    t = t[np.isfinite(t)]
    if not t.size:
        return "window"
    return f"{quantity(float(t.max() - t.min()), units, 3).replace(' ', '-')} window"


def amplitude_lines(ds: xr.Dataset, window: str) -> list[str]:
    """The note under panel (a): the half-range of δ1 by each protocol and the paper's."""
    units = _units(ds, "portrait_delta1", DEGREE)
    rows = [(f"{window} after the transient", scalar_value(ds, "amplitude_protocol")),
            ("end of the long run", scalar_value(ds, "amplitude_long")),
            ("paper (Fig. 7)", paper_value(PAPER_AMPLITUDE_CLAIM))]
    lines = [f"{what}: {quantity(v, units, 3)}" for what, v in rows if math.isfinite(v)]
    return [r"half-range of $\delta_1$:", *lines] if lines else []


def _start_marker(ax, x: np.ndarray, y: np.ndarray) -> None:
    """A black dot at the first finite point of a path."""
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if ok.size:
        ax.plot(x[ok[0]], y[ok[0]], marker="o", ms=3.5, color="black", linestyle="none",
                zorder=4, label="start of the window")


def limit_cycle_portrait(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 7: the motion at the portrait density (0.35 kg m⁻³) of the first hopf Dataset
    that has one.  Writes ``out_base.png`` and ``out_base.svg``."""
    who = "limit_cycle_portrait"
    ds = _portrait_dataset(datasets, who)
    has_rate = "portrait_omega_eta" in ds.variables
    has_long = "long_delta1" in ds.variables and "long_time" in ds.variables
    rho = ds.attrs.get("portrait_density", math.nan)
    t = ds["portrait_time"].values.astype(float)
    d1 = ds["portrait_delta1"].values.astype(float)
    d2 = ds["portrait_delta2"].values.astype(float)
    angle = _units(ds, "portrait_delta1", DEGREE)
    time_units = duration_units(ds["portrait_time"].attrs.get("units"))
    window = _window_name(t, time_units)
    density_units = _units(ds, "density", "kg m-3")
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
        ax.plot(d1, d2, color=colour, lw=0.7, label=f"the paper's {window}")
        _start_marker(ax, d1, d2)
        ax.set_xlabel(axis_label("pitch angle of attack", r"$\delta_1$", angle))
        ax.set_ylabel(axis_label("yaw angle of attack", r"$\delta_2$",
                                 _units(ds, "portrait_delta2", DEGREE)))
        ax.set_title(f"{ds.attrs.get('feature_point', '')}, ρ = "
                     f"{quantity(rho, density_units, 3)}, {case_label(ds)}")
        legend.note(ax, amplitude_lines(ds, window), "below")
        if has_rate:
            ax = axes[1]
            w = ds["portrait_omega_eta"].values.astype(float)
            ax.plot(d1, w, color=colour, lw=0.7, label=f"the paper's {window}")
            _start_marker(ax, d1, w)
            ax.set_xlabel(axis_label("pitch angle of attack", r"$\delta_1$", angle))
            ax.set_ylabel(axis_label("transverse rate", r"$\omega_\eta$",
                                     _units(ds, "portrait_omega_eta", "rad s-1")))
        if has_long:
            ax = fig.add_subplot(grid[1, :])
            axes.append(ax)
            lt = ds["long_time"].values.astype(float)
            ax.plot(lt, ds["long_delta1"].values.astype(float), color=style.OKABE_ITO[2],
                    lw=0.5, label=r"$\delta_1$, long run", rasterized=lt.size > 20000)
            finite_t = t[np.isfinite(t)]
            if finite_t.size:
                ax.axvspan(finite_t.min(), finite_t.max(), color="0.6", alpha=0.3, lw=0,
                           label=f"the paper's {window}, shaded")
            long_units = duration_units(ds["long_time"].attrs.get("units"))
            ax.set_xlabel(axis_label("time", "", long_units))
            ax.set_ylabel(axis_label("", r"$\delta_1$", _units(ds, "long_delta1", DEGREE)))
        for k, ax in enumerate(axes):
            style.panel_label(ax, k)
        legend.figure_legend(fig, axes, ncols=4)
        style.save(fig, out_base)
