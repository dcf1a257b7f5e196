"""Paper Fig. 4: the equilibrium angles of attack versus the steady wind speed.

One panel per feature point.  In each panel, for every wind component studied there,
both equilibrium angles δ1* and δ2* [deg] against the wind speed [m s⁻¹]: solid for
the angle the wind acts on (δ1 for w_y2, δ2 for w_z2), dashed for the cross-coupled
one.  The legend, below each panel, gives the least-squares slope through the origin
of every curve [deg/(m s⁻¹)].

The w_y2 and w_z2 branches mirror each other, so their curves lie on top of each other.
Each curve keeps its own look where they do: w_y2 a broad line with squares, w_z2 a
thin line with circles placed between the squares; and a note in the panel names every
pair of curves that coincide at the panel's scale (differ by less than
:data:`COINCIDE_FRACTION` of the angle axis) and by how much they differ at most.
Units are the datasets' own (``units`` of ``wind``, ``delta1_eq``, ``slope``).
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from . import legend, style
from .inputs import input_error, require_variables
from .labels import axis_label, unit_text
from .quantity import DEGREE, quantity

__all__ = ["equilibrium_branches", "format_slope"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "fig4": {
        "draws": "equilibrium_branches",
        "order": 1,
        "inputs": [{"study": "equilibrium_branch"}],
        "category": "4.1 Equilibria",
        "title": "Fig. 4 — equilibrium angles of attack versus wind speed",
        "shows": ("The equilibrium followed by Newton continuation in each wind component, with "
                  "the least-squares slope through the origin."),
        "paper": ("The equilibrium moves about linearly with the wind speed (FP1 up to 10 m "
                  "s⁻¹, FP2 up to 40 m s⁻¹): w_y2 > 0 moves δ1 negative, w_z2 > 0 moves δ2 "
                  "negative."),
        "claims": r"Fig\. 4(?![0-9])",
        "caption": ("Fig. 4: equilibrium angles of attack versus wind speed, solved by Newton "
                    "continuation in the wind speed at FP1 and FP2. The slopes of the "
                    "least-squares lines through the origin are in the legend; the departures "
                    "from those lines are in ``results/reproduction.csv``. The w_y2 and w_z2 "
                    "branches mirror each other, so their curves lie on top of one another: "
                    "w_y2 is drawn broad with squares, w_z2 thin with circles between them, and "
                    "the note in each panel names the curves that coincide and by how much they "
                    "differ at most."),
    },
}

REQUIRED = ("wind", "delta1_eq", "delta2_eq", "slope",
            "attrs:feature_point", "attrs:wind_component")

#: Wind component -> (the angle it acts on, its mathtext symbol, its line style, the
#: first marked point as a fraction of the marker spacing).  The w_y2 and w_z2 branches
#: mirror each other, so w_y2 is drawn as a broad line with squares and w_z2 as a thin
#: line with circles between them: both stay visible where they coincide.
COMPONENTS = {
    "wy2": ("delta1", r"$w_{y2}$", {"color": style.OKABE_ITO[0], "lw": 2.2, "zorder": 2,
                                    "marker": "s", "ms": 4.0}, 0.0),
    "wz2": ("delta2", r"$w_{z2}$", {"color": style.OKABE_ITO[1], "lw": 0.9, "zorder": 3,
                                    "marker": "o", "mfc": "white", "ms": 3.5}, 0.5),
}
ANGLE_SYMBOL = {"delta1": r"$\delta_1^*$", "delta2": r"$\delta_2^*$"}

PANEL_HEIGHT = 3.4  # [inch]
MARKERS_PER_CURVE = 10
#: Two curves closer than this fraction of the angle axis everywhere are said to coincide.
COINCIDE_FRACTION = 0.01


def format_slope(k: float) -> str:
    """A slope [deg/(m s⁻¹)] to three significant digits, powers of ten in mathtext."""
    mantissa, _, exponent = f"{k:.3g}".partition("e")
    if not exponent:
        return f"${mantissa}$"
    return rf"${mantissa}\times10^{{{int(exponent)}}}$"


def _group(datasets: list[xr.Dataset]) -> dict[str, list[xr.Dataset]]:
    """Datasets by feature point (FP1 first), each group ordered w_y2 before w_z2."""
    groups: dict[str, list[xr.Dataset]] = {}
    for ds in datasets:
        groups.setdefault(ds.attrs["feature_point"], []).append(ds)
    order = list(COMPONENTS)
    return {fp: sorted(groups[fp], key=lambda d: order.index(d.attrs["wind_component"]))
            for fp in sorted(groups, key=style.feature_point_key)}


def _curve_name(angle: str, symbol: str) -> str:
    return f"{ANGLE_SYMBOL[angle]} ({symbol})"


def _draw_branch(ax, ds: xr.Dataset) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """δ1* and δ2* [deg] of one branch against its wind speed [m s⁻¹]; returns each curve
    as (name, wind, angle)."""
    component = ds.attrs["wind_component"]
    acted, symbol, line, first = COMPONENTS[component]
    step = max(2, ds.sizes["wind"] // MARKERS_PER_CURVE)     # at least 2: room between
    markevery = (int(first * step), step)
    curves = []
    for angle in ("delta1", "delta2"):
        slope = float(ds.slope.sel(angle=angle))
        wind = ds["wind"].values.astype(float)
        value = ds[f"{angle}_eq"].values.astype(float)
        ax.plot(wind, value, linestyle="-" if angle == acted else "--",
                markevery=markevery, **line,
                label=f"{_curve_name(angle, symbol)}: {format_slope(slope)}")
        curves.append((_curve_name(angle, symbol), wind, value))
    return curves


def _draw_panel(ax, fp: str, group: list[xr.Dataset]) -> None:
    """All branches of one feature point, with axis labels, legend and the note of the
    curves that coincide."""
    curves = []
    for ds in group:
        curves += _draw_branch(ax, ds)
    ax.axhline(0.0, color="0.5", lw=0.5, zorder=0)
    first = group[0]
    angle_units = first["delta1_eq"].attrs.get("units", DEGREE)
    ax.set_xlabel(axis_label("wind speed", "", first["wind"].attrs.get("units", "m s-1")))
    ax.set_ylabel(axis_label("equilibrium angle of attack", "", angle_units))
    ax.set_title(fp)
    slope_units = unit_text(first["slope"].attrs.get("units", ""))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncols=2,
              title="fitted slope" + (f" [{slope_units}]" if slope_units else ""),
              title_fontsize="small")
    pairs = legend.coinciding_curves(curves, COINCIDE_FRACTION)
    legend.note(ax, [f"{a}, {b}: coincide within {quantity(d, angle_units, 2)}"
                     for a, b, d in pairs], "lower left")


def _validate(datasets: list[xr.Dataset]) -> None:
    """Raise an input error unless ``datasets`` are equilibrium branches, one per (FP, component)."""
    if not datasets:
        raise input_error("equilibrium_branches", "no datasets given (need at least one)")
    seen = set()
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, "equilibrium_branches", f"dataset {k}")
        key = (ds.attrs["feature_point"], ds.attrs["wind_component"])
        if key[1] not in COMPONENTS:
            raise input_error("equilibrium_branches", f"dataset {k} has wind_component "
                                    f"{key[1]!r}; expected one of {sorted(COMPONENTS)}", ds)
        if key in seen:
            raise input_error("equilibrium_branches", f"two datasets for {key[0]} {key[1]}", ds)
        seen.add(key)


def equilibrium_branches(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 4: equilibrium angles [deg] versus wind speed [m s⁻¹], one panel per feature point.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    _validate(datasets)
    groups = _group(datasets)
    with style.styled():
        width = style.PAGE_WIDTH if len(groups) > 1 else style.COLUMN_WIDTH
        fig = style.new_figure(width, PANEL_HEIGHT)
        axes = fig.subplots(1, len(groups), squeeze=False).ravel()
        for k, (ax, (fp, group)) in enumerate(zip(axes, groups.items())):
            _draw_panel(ax, fp, group)
            style.panel_label(ax, k)
        style.save(fig, out_base)
