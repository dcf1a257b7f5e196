"""Paper Fig. 12: the angular motion near the static-moment threshold (FP2, m_z2 = 22.7,
w_y2 = 60 m s⁻¹).

For each run one row of two panels: (a) the δ1–δ2 path [deg]
with circles of radius δc (where the total static moment m_z0 + m_z2·δ² changes sign)
and δm (the oscillation amplitude of the total angle of attack), and (b) the total
angle of attack δ [deg] against time [s] with horizontal lines at δc and δm.  Both
values are written beside their circles and lines, with the paper's where it has one:
the two can differ by less than a line width.  One legend below the figure explains the
marks.  A trajectory that diverged simply ends (its samples are NaN from there on),
with a cross at its last point, and has no δm; one the solver could not finish
(``status`` flagged ``failed``: neither bounded nor divergent) ends with a black
square and the legend says so.  Where the Dataset also holds the run just below the
model's own threshold (``near_delta1``, ``near_delta2``, ``near_total_aoa``,
``near_delta_c``, ``near_delta_m``, ``near_cm_alpha3``), it is drawn as a second row:
the motion the paper's Fig. 12 describes, at this model's threshold.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..io import flag_codes, scalar_value
from . import legend, style
from .inputs import input_error, require_variables
from .labels import axis_label, paper_value, unit_text
from .quantity import DEGREE, duration_units, quantity

__all__ = ["critical_trajectory"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "fig12": {
        "draws": "critical_trajectory",
        "order": 9,
        "inputs": [{"study": "critical_trajectory", "figure": ["fig12"]}],
        "category": "4.4.1 Static-moment nonlinearity",
        "title": "Fig. 12 — the motion near the static-moment threshold",
        "shows": ("The δ1–δ2 path and the total angle of attack at m_z2 = 22.7, w_y2 = 60 m "
                  "s⁻¹, with δc and δm."),
        "paper": ("The oscillation amplitude δm comes close to δc = sqrt(−m_z0/m_z2), where the "
                  "total static moment changes sign; a little more wind or m_z2 gives δm > δc "
                  "and the static moment stops restoring: the motion diverges."),
        "claims": r"Fig\. 12(?![0-9])",
        "caption": ("Fig. 12: the trajectory near the static-moment threshold (FP2, m_z2 = "
                    "22.7, w_y2 = 60 m s⁻¹) and, where the output holds it, just below this "
                    "model's own threshold: the δ1–δ2 path with circles at δc = "
                    "sqrt(−m_z0/m_z2), where the total static moment changes sign, and at the "
                    "oscillation amplitude δm; and the total angle of attack against time with "
                    "both levels. δc and δm can lie closer than a line width, so both values "
                    "are written beside their circles and lines, with the paper's where it "
                    "gives one."),
    },
}

REQUIRED = ("time", "delta1", "delta2", "total_aoa")
ROW_HEIGHT = 3.3  # [inch]
DELTA_C_STYLE = {"color": style.OKABE_ITO[1], "linestyle": "--", "lw": 1.0, "zorder": 4}
DELTA_M_STYLE = {"color": style.OKABE_ITO[3], "linestyle": "-.", "lw": 1.0, "zorder": 4}
#: Legend text of the two reference angles (their values are written on the panels).
DELTA_C_LABEL = r"$\delta_c$: the total static moment changes sign"
DELTA_M_LABEL = r"$\delta_m$: oscillation amplitude of $\delta$"
#: Where the values are written on the circles: angle of the point [deg] for δc, δm.
LABEL_ANGLES = (40.0, -40.0)
LABEL_OFFSET = 14.0   # [pt], from the circle outwards


def _angle_label(symbol: str, value: float, claim: str | None, units: str = DEGREE) -> str:
    """``δc = 25.6° (paper 25.6°)``; the paper's part only when ``claim`` has a value."""
    paper = paper_value(claim) if claim else math.nan
    text = f"{symbol} = {quantity(value, units, 4)}"
    return text + (f" (paper {quantity(paper, units, 6)})" if math.isfinite(paper) else "")


def _conditions(ds: xr.Dataset, overrides: dict | None = None) -> str:
    """``FP2, m_z2 = 22.7 rad⁻³, w_y2 = 60 m s⁻¹``: the non-zero fixed parameters."""
    values = {**ds.attrs, **(overrides or {})}
    parts = [str(ds.attrs.get("feature_point", "")).strip()]
    for key, symbol, units in (("cm_alpha3", r"$m_{z2}$", "rad-3"), ("cm_q3", r"$m_{zz2}$", "rad-2"),
                               ("wy2", r"$w_{y2}$", "m s-1"), ("wz2", r"$w_{z2}$", "m s-1")):
        try:
            value = float(values[key])
        except (KeyError, TypeError, ValueError):
            continue
        if math.isfinite(value) and value != 0.0:
            parts.append(f"{symbol} = {value:.4g} {unit_text(units)}")
    return ", ".join(p for p in parts if p)


@dataclass
class _Run:
    """One trajectory of the figure with its two reference angles [deg]."""

    title: str
    delta1: np.ndarray
    delta2: np.ndarray
    total: np.ndarray
    delta_c: float
    delta_m: float
    paper_claims: tuple[str | None, str | None]
    stop: str = ""     # how the run ended, from its status flags ("" if not recorded)


#: Mark at the last point of a run that stopped early: marker, size, label.
STOP_MARKS = {"diverged": ("x", 5, "last point before divergence"),
              "failed": ("s", 4, "last point before the solver failed (neither bounded "
                                 "nor divergent)")}


def _stop(ds: xr.Dataset, name: str) -> str:
    """The meaning of the status variable ``name`` (CF flags), or ``""`` without one."""
    if name not in ds.variables:
        return ""
    code = int(np.asarray(ds[name].values).ravel()[0])
    return next((m for m, c in flag_codes(ds[name]).items() if c == code), "")


def _runs(ds: xr.Dataset) -> list[_Run]:
    """The configured run and, if the Dataset has it (``near_*``), the run just below the
    model's own threshold."""
    runs = [_Run(_conditions(ds), ds["delta1"].values.astype(float),
                 ds["delta2"].values.astype(float), ds["total_aoa"].values.astype(float),
                 scalar_value(ds, "delta_c"), scalar_value(ds, "delta_m"), ("delta_c", "delta_m"),
                 _stop(ds, "status"))]
    if all(f"near_{n}" in ds.variables for n in ("delta1", "delta2", "total_aoa")):
        near = scalar_value(ds, "near_cm_alpha3")
        title = _conditions(ds, {"cm_alpha3": near} if math.isfinite(near) else None)
        runs.append(_Run(f"{title}\n(just below this model's threshold)",
                         ds["near_delta1"].values.astype(float),
                         ds["near_delta2"].values.astype(float),
                         ds["near_total_aoa"].values.astype(float),
                         scalar_value(ds, "near_delta_c"), scalar_value(ds, "near_delta_m"), (None, None),
                         _stop(ds, "near_status")))
    return runs


def _draw_row(ax_phase, ax_time, t: np.ndarray, run: _Run, units: dict[str, str]) -> None:
    """Phase portrait with δc, δm circles and total angle of attack with δc, δm levels,
    each value written beside its circle and its line."""
    d1, d2 = run.delta1, run.delta2
    colour = style.OKABE_ITO[0]
    angle = units["angle"]
    refs = [(run.delta_c, DELTA_C_STYLE, DELTA_C_LABEL,
             _angle_label(r"$\delta_c$", run.delta_c, run.paper_claims[0], angle)),
            (run.delta_m, DELTA_M_STYLE, DELTA_M_LABEL,
             _angle_label(r"$\delta_m$", run.delta_m, run.paper_claims[1], angle))]

    ax_phase.plot(d1, d2, color=colour, lw=0.6, label="trajectory")
    ok = np.flatnonzero(np.isfinite(d1) & np.isfinite(d2))
    if ok.size:
        ax_phase.plot(d1[ok[0]], d2[ok[0]], marker="o", ms=3.5, color="black",
                      linestyle="none", zorder=5, label="initial state")
        if ok[-1] < d1.size - 1:
            marker, size, label = STOP_MARKS["failed" if run.stop == "failed" else "diverged"]
            ax_phase.plot(d1[ok[-1]], d2[ok[-1]], marker=marker, ms=size, color="black",
                          linestyle="none", zorder=5, label=label)
    theta = np.linspace(0.0, 2 * np.pi, 361)
    for (radius, line, label, text), where in zip(refs, LABEL_ANGLES):
        if math.isfinite(radius):
            ax_phase.plot(radius * np.cos(theta), radius * np.sin(theta), label=label, **line)
            _mark_circle(ax_phase, radius, where, text, line["color"])
    ax_phase.set_aspect("equal", adjustable="datalim")
    ax_phase.set_xlabel(axis_label("pitch angle of attack", r"$\delta_1$", angle))
    ax_phase.set_ylabel(axis_label("yaw angle of attack", r"$\delta_2$", angle))
    ax_phase.set_title(run.title)

    ax_time.plot(t, run.total, color=colour, lw=0.6, label="trajectory")
    levels = sorted((r for r in refs if math.isfinite(r[0])), key=lambda r: r[0])
    for k, (value, line, label, text) in enumerate(levels):
        ax_time.axhline(value, label=label, **line)
        above = k == len(levels) - 1       # the larger value above its line, the other below
        ax_time.annotate(text, xy=(1.0, value), xycoords=("axes fraction", "data"),
                         xytext=(-4, 3 if above else -3), textcoords="offset points",
                         ha="right", va="bottom" if above else "top", color=line["color"],
                         fontsize=legend.NOTE_STYLE["fontsize"], zorder=6,
                         bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none",
                               "alpha": 0.8})
    ax_time.set_xlabel(axis_label("time", "", units["time"]))
    ax_time.set_ylabel(axis_label("total angle of attack", r"$\delta$", angle))


def _mark_circle(ax, radius: float, where: float, text: str, colour: str) -> None:
    """Write ``text`` outside the circle of ``radius`` at the angle ``where`` [deg], with
    a short leader to the circle."""
    phi = math.radians(where)
    x, y = radius * math.cos(phi), radius * math.sin(phi)
    ax.annotate(text, xy=(x, y), xytext=(LABEL_OFFSET * math.cos(phi),
                                         LABEL_OFFSET * math.sin(phi)),
                textcoords="offset points", ha="left" if math.cos(phi) >= 0 else "right",
                va="bottom" if math.sin(phi) >= 0 else "top", color=colour,
                fontsize=legend.NOTE_STYLE["fontsize"], zorder=6,
                bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
                arrowprops={"arrowstyle": "-", "color": colour, "lw": 0.6})


def critical_trajectory(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 12: phase portrait and total angle of attack with δc and δm, one row per run
    (the configured one, then the one just below the model's threshold if present), the
    values written on the panels, one legend.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    who = "critical_trajectory"
    if not datasets:
        raise input_error(who, "no datasets given (need at least one)")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, who, f"dataset {k}")
    rows = [(ds["time"].values.astype(float), run,
             {"angle": ds["delta1"].attrs.get("units", DEGREE),
              "time": duration_units(ds["time"].attrs.get("units"))})
            for ds in datasets for run in _runs(ds)]
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH, ROW_HEIGHT * len(rows))
        axes = fig.subplots(len(rows), 2, squeeze=False)
        for k, (pair, (t, run, units)) in enumerate(zip(axes, rows)):
            _draw_row(pair[0], pair[1], t, run, units)
            style.panel_label(pair[0], 2 * k)
            style.panel_label(pair[1], 2 * k + 1)
        legend.figure_legend(fig, axes.ravel(), ncols=3)
        style.save(fig, out_base)
