"""The probability of divergence in a turbulent wind, from the monte_carlo study.

One column per case and mean-wind axis (w_y2, then w_z2).  Top row: the probability that
the motion diverges within the study's end time against the mean wind, one colour per
turbulence intensity σ, the shaded band its Wilson 95 % interval (at σ = 0 the motion is
deterministic: a step at the critical wind).  Bottom row: the same probability as a map
over (mean wind, σ), with the mean winds at which it reaches 1 % (triangles) and 50 %
(circles) and their distribution-free 95 % intervals.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from . import style
from .inputs import input_error, require_variables
from .labels import unit_text

__all__ = ["monte_carlo"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "monte_carlo": {
        "draws": "monte_carlo",
        "order": 25,
        "inputs": [{"study": "monte_carlo", "figure": ["monte_carlo"]}],
        "category": "Beyond the paper: turbulence",
        "title": "Probability of divergence in a turbulent wind",
        "shows": ("Not a figure of the paper: the probability that the angular motion diverges "
                  "within the study's end time, at FP2 with m_z2 = 30 and with m_zz2 = −25, "
                  "in a mean wind along w_y2 or w_z2 plus Dryden turbulence (MIL-F-8785C) of "
                  "intensity σ, from a Monte Carlo over gust histories with Wilson 95 % "
                  "intervals; each trajectory's critical mean wind is a bracket from batched "
                  "bisection. At σ = 0 the critical wind is the §4.4 threshold: consistency "
                  "rows."),
        "paper": "The paper names turbulence as future work (§5).",
        "claims": r"^consistency\.monte_carlo\.",
        "caption": ("Probability of divergence in a turbulent wind (not a figure of the paper). "
                    "Top: against the mean wind, one line per turbulence intensity σ, the band "
                    "its Wilson 95 % interval. Bottom: the map over mean wind and σ; triangles "
                    "and circles mark the mean winds of P = 1 % and 50 % with their 95 % "
                    "intervals."),
    },
}

SIZE = (style.PAGE_WIDTH, 4.6)
WHO = "monte_carlo"
REQUIRED = ("probability", "probability_lower", "probability_upper", "wind_at_level",
            "wind_at_level_lower", "wind_at_level_upper")
_AXIS_TEXT = {"wy2": "vertical mean wind w_y2", "wz2": "lateral mean wind w_z2"}
_MARKERS = {0.01: "^", 0.5: "o"}


def _label(ds: xr.Dataset) -> str:
    parts = []
    if ds.attrs.get("cm_alpha3"):
        parts.append(f"m_z2 = {ds.attrs['cm_alpha3']:g}")
    if ds.attrs.get("cm_q3"):
        parts.append(f"m_zz2 = {ds.attrs['cm_q3']:g}")
    return f"{ds.attrs.get('feature_point', '')}, " + (", ".join(parts) or "linear")


def _axes(ds: xr.Dataset) -> list[str]:
    return [str(a) for a in ds["axis"].values]


def _edges(sigma: np.ndarray) -> np.ndarray:
    """Cell edges of the map's σ rows: halfway between neighbours, from 0 below the first
    (σ ≥ 0) and as far above the last as its half gap (or its own size for one row)."""
    if sigma.size == 1:
        return np.array([0.0, max(2.0 * sigma[0], 1.0)])
    mid = (sigma[1:] + sigma[:-1]) / 2.0
    first = max(0.0, sigma[0] - (mid[0] - sigma[0]))
    return np.concatenate([[first], mid, [sigma[-1] + (sigma[-1] - mid[-1])]])


def _sigma_text(ds: xr.Dataset, i: int, unit: str) -> str:
    s = float(ds["sigma"].values[i])
    label = str(ds["sigma_label"].values[i]) if "sigma_label" in ds else ""
    named = f" ({label})" if label and not label[0].isdigit() else ""
    return f"σ = {s:.3g} {unit}{named}"


def monte_carlo(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Probability curves and maps of the monte_carlo outputs; writes ``out_base.png`` and
    ``.svg``."""
    if not datasets:
        raise input_error(WHO, "no monte_carlo output to draw")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, WHO, f"input {k}")
    columns = [(ds, a) for ds in datasets for a in range(len(_axes(ds)))]
    unit = unit_text(datasets[0]["mean_wind"].attrs.get("units", "m s-1"))
    with style.styled():
        fig = style.new_figure(*SIZE)
        grid = fig.subplots(2, len(columns), sharex=True, squeeze=False)
        mesh = None
        for c, (ds, a) in enumerate(columns):
            top, bottom = grid[0, c], grid[1, c]
            wind = ds["mean_wind"].values
            sigma = ds["sigma"].values
            for i, s in enumerate(sigma):
                colour = style.OKABE_ITO[i % len(style.OKABE_ITO)]
                p = ds["probability"].values[i, a]
                top.fill_between(wind, ds["probability_lower"].values[i, a],
                                 ds["probability_upper"].values[i, a], step="post",
                                 color=colour, alpha=0.2, lw=0)
                top.step(wind, p, where="post", color=colour, lw=1.2,
                         label=_sigma_text(ds, i, unit))
            step = wind[1] - wind[0] if wind.size > 1 else 1.0
            x_edges = np.concatenate([wind - step / 2.0, [wind[-1] + step / 2.0]])
            mesh = bottom.pcolormesh(x_edges, _edges(sigma), ds["probability"].values[:, a, :],
                                     shading="flat", vmin=0.0, vmax=1.0, cmap="viridis")
            for j, q in enumerate(ds["level"].values):
                at = ds["wind_at_level"].values[:, a, j]
                lo = ds["wind_at_level_lower"].values[:, a, j]
                hi = ds["wind_at_level_upper"].values[:, a, j]
                err = np.vstack([np.where(np.isfinite(lo), at - lo, 0.0),
                                 np.where(np.isfinite(hi), hi - at, 0.0)])
                bottom.errorbar(at, sigma, xerr=err, fmt=_MARKERS.get(float(q), "s"), ms=4,
                                color="white", mec="black", ecolor="white", lw=1.0,
                                capsize=2, label=f"P = {q:g}", zorder=3)
            axis = _axes(ds)[a]
            top.text(0.04, 0.96, f"{_label(ds)}\n{_AXIS_TEXT.get(axis, axis)}",
                     transform=top.transAxes, va="top", ha="left", fontsize="x-small")
            top.set_ylim(-0.02, 1.02)
            bottom.set_xlabel(f"mean wind [{unit}]")
            bottom.set_xlim(wind[0], wind[-1])
            edges = _edges(sigma)
            # a margin below σ = 0, so that its markers show whole
            bottom.set_ylim(edges[0] - 0.04 * (edges[-1] - edges[0]), edges[-1])
            style.panel_label(top, c)
            style.panel_label(bottom, len(columns) + c)
            if c == 0:
                top.set_ylabel("P(divergence)")
                bottom.set_ylabel(f"σ [{unit}]")
        handles, labels = grid[0, 0].get_legend_handles_labels()
        marks, names = grid[1, 0].get_legend_handles_labels()
        fig.legend(handles + marks, labels + names, loc="outside lower center",
                   fontsize="small", frameon=False, ncols=min(4, len(handles) + len(marks)))
        if mesh is not None:
            fig.colorbar(mesh, ax=grid[1, :].tolist(), label="P(divergence)", shrink=0.9)
        style.save(fig, out_base)
