"""Stability boundaries in two parameters, from the boundary study.

One panel per ``panel`` key of the cases (a: the critical m_z2 against the wind speed,
b: the critical m_zz2 against the wind speed, c: the bounded region in (m_z2, m_zz2) at a
wind of 60 m/s): each case is a curve of its critical value [its unit] against its
varied parameter, from brackets of batched bisection (the midpoints drawn; grid values
without a change of the motion in the search range are left out).  A circle marks where
the boundary, located along the varied parameter, crosses the level the case checks
against the paper's paired threshold (m_z2 = 30, m_zz2 = −25).
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from ..io import scalar_value
from . import style
from .inputs import input_error, require_variables
from .labels import FIELD_SYMBOLS, axis_label

__all__ = ["boundaries"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "boundaries": {
        "draws": "boundaries",
        "order": 23,
        "inputs": [{"study": "boundary", "figure": ["boundaries"]}],
        "category": "Beyond the paper: stability maps",
        "title": "Stability boundaries in two parameters",
        "shows": ("Not a figure of the paper: (a) the critical m_z2 and (b) the critical m_zz2 "
                  "against the wind speed, vertical and lateral, and (c) the boundary of bounded "
                  "motion in the (m_z2, m_zz2) plane at a wind of 60 m/s, each point a bracket "
                  "from batched bisection with the threshold study's end-time ladder. The "
                  "paper's paired thresholds (its wind threshold at m_z2 = 30 or m_zz2 = −25 and "
                  "its coefficient threshold at 60 m/s) lie on one boundary: consistency rows."),
        "paper": "The paper gives single points of these curves (§4.4, Tables 4–5).",
        "claims": r"^consistency\.(boundary|plane)\.",
        "caption": ("Stability boundaries (not a figure of the paper): (a) the critical m_z2 "
                    "and (b) the critical m_zz2 against the wind speed (w_y2 solid, w_z2 dashed), "
                    "(c) the critical m_zz2 against m_z2 at 60 m/s; the motion diverges beyond "
                    "each curve. Circles: where the boundary crosses m_z2 = 30 or m_zz2 = −25, "
                    "located along the wind speed."),
    },
}

SIZE = (style.PAGE_WIDTH, 3.3)
WHO = "boundaries"
REQUIRED = ("critical", "crossing_value")


def _symbol(name: str) -> str:
    return FIELD_SYMBOLS.get(name, (name, ""))[0]


def boundaries(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """The boundary curves, one panel per ``panel`` attribute; writes ``out_base.png``
    and ``out_base.svg``."""
    if not datasets:
        raise input_error(WHO, "no boundary output to draw")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, WHO, f"input {k}")
    panels = sorted({str(ds.attrs.get("panel", "")) for ds in datasets})
    with style.styled():
        fig = style.new_figure(*SIZE)
        axes = np.atleast_1d(fig.subplots(1, len(panels)))
        for ax, panel in zip(axes, panels):
            members = [ds for ds in datasets if str(ds.attrs.get("panel", "")) == panel]
            for k, ds in enumerate(members):
                lateral = "wz" in str(ds.attrs.get("case", ""))   # a lateral wind: dashed
                colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
                ax.plot(ds["grid"].values, ds["critical"].values, "--" if lateral else "-",
                        marker="o", ms=3, color=colour, label=ds.attrs.get("case", ""))
                level, cross = ds.attrs.get("crossing_level", math.nan), \
                    scalar_value(ds, "crossing_value")
                if math.isfinite(cross) and math.isfinite(level):
                    ax.plot([cross], [level], "o", ms=8, mfc="none", mec="black", zorder=5)
            first = members[0]
            varied = sorted({str(ds.attrs["varied"]) for ds in members})
            unit = first.attrs.get("varied_units", "")
            if len(varied) > 1:
                ax.set_xlabel(axis_label("wind speed (solid " + ", dashed ".join(
                    _symbol(v) for v in varied) + ")", "", unit))
            else:
                ax.set_xlabel(axis_label("", _symbol(varied[0]), unit))
            ax.set_ylabel(axis_label("critical", _symbol(first.attrs["searched"]),
                                     first.attrs.get("searched_units", "")))
            ax.legend(fontsize="x-small", frameon=False)
        for k, ax in enumerate(axes):
            style.panel_label(ax, k)
        style.save(fig, out_base)
