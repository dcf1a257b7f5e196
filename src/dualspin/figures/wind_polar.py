"""The critical wind speed against the direction of the wind, from the wind_direction study.

A polar plot: the angle is the direction φ of the wind in (w_y2, w_z2), measured from the
vertical wind w_y2 (φ = 0°, drawn at the top) towards the lateral w_z2 (φ = 90°, to the
right); the radius is the critical wind speed [m s⁻¹] from the configured initial
state (line and points), with the band of the 16 sign patterns of the initial state
shaded.  One colour per case (a coefficient); the §4.4 thresholds on the axes are the
study's consistency claims.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from . import style
from .inputs import input_error, require_variables
from .labels import unit_text

__all__ = ["wind_polar"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "wind_polar": {
        "draws": "wind_polar",
        "order": 22,
        "inputs": [{"study": "wind_direction", "figure": ["wind_polar"]}],
        "category": "Beyond the paper: stability maps",
        "title": "Critical wind speed against the wind direction",
        "shows": ("Not a figure of the paper: the wind speed at which the angular motion "
                  "diverges, for a wind from any direction in the plane (w_y2, w_z2), at FP2 "
                  "with m_z2 = 30 and with m_zz2 = −25, and its band over the 16 sign patterns "
                  "of the initial state. Each point is a bracket found by batched bisection "
                  "along that direction, with the threshold study's end-time ladder."),
        "paper": "The paper applies the wind along w_y2 or w_z2 only (§4.4).",
        "claims": r"^consistency\.polar\.",
        "caption": ("The critical wind speed against the direction of the wind (not a figure "
                    "of the paper): φ = 0° is the vertical wind w_y2, φ = 90° the lateral w_z2; "
                    "the line is the threshold from the configured initial state, the shaded "
                    "band its range over the 16 sign patterns of the initial state."),
    },
}

SIZE = (style.PAGE_WIDTH * 0.55, 4.2)
WHO = "wind_polar"
REQUIRED = ("critical_speed", "band_lower", "band_upper")


def _closed(values: np.ndarray) -> np.ndarray:
    """A periodic series with its first value appended, so that the curve closes."""
    return np.append(values, values[:1])


def _label(ds: xr.Dataset) -> str:
    parts = []
    if np.isfinite(ds.attrs.get("cm_alpha3", np.nan)) and ds.attrs.get("cm_alpha3"):
        parts.append(f"m_z2 = {ds.attrs['cm_alpha3']:g}")
    if np.isfinite(ds.attrs.get("cm_q3", np.nan)) and ds.attrs.get("cm_q3"):
        parts.append(f"m_zz2 = {ds.attrs['cm_q3']:g}")
    return f"{ds.attrs.get('feature_point', '')}, " + (", ".join(parts) or "linear")


def wind_polar(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Polar plot of the wind_direction outputs; writes ``out_base.png`` and ``.svg``."""
    if not datasets:
        raise input_error(WHO, "no wind_direction output to draw")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, WHO, f"input {k}")
    with style.styled():
        fig = style.new_figure(*SIZE)
        ax = fig.add_subplot(projection="polar")
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(-1)
        for k, ds in enumerate(datasets):
            colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
            theta = np.radians(_closed(ds["direction"].values.astype(float)))
            ax.fill_between(theta, _closed(ds["band_lower"].values),
                            _closed(ds["band_upper"].values), color=colour, alpha=0.2, lw=0)
            ax.plot(theta, _closed(ds["critical_speed"].values), "-o", ms=3, color=colour,
                    lw=1.3, label=_label(ds))
        unit = unit_text(datasets[0]["critical_speed"].attrs.get("units", "m s-1"))
        ax.set_rlabel_position(135)
        ax.set_xticks(np.radians([0, 90, 180, 270]))
        ax.set_xticklabels(["0° (+w_y2)", "90° (+w_z2)", "180°", "270°"])
        ax.set_title(f"critical wind speed [{unit}]; band: 16 initial-state sign patterns",
                     fontsize="small")
        # A figure legend "outside": the layout makes room for it below the polar axes.
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center",
                   fontsize="small", frameon=False, ncols=2)
        style.save(fig, out_base)
