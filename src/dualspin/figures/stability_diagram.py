"""The classical Sg–Sd stability diagram of the undisturbed flight, from the
stability_factors study.

Axes: the dynamic stability factor Sd = 2T/H (x) and the reciprocal 1/Sg = 4M/P² of the
gyroscopic one (y): the stability boundary 1/Sg = Sd(2 − Sd) is then a parabola, with
the motion stable below it (where H > 0).  Drawn: the boundary, the stable side shaded,
every feature point (its factors without wind), the path of the sweep (the density,
labelled at a few of its values) and the engine's Hopf point, where the path meets the
boundary.  The factors are dimensionless; the sweep's unit is the Dataset's own.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from ..io import scalar_value
from . import style
from .inputs import input_error, require_variables
from .labels import fmt, unit_text

__all__ = ["stability_diagram"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "stability_diagram": {
        "draws": "stability_diagram",
        "order": 21,
        "inputs": [{"study": "stability_factors", "figure": ["stability_diagram"]}],
        "category": "Beyond the paper: stability maps",
        "title": "The classical Sg–Sd stability diagram",
        "shows": ("Not a figure of the paper: McCoy's gyroscopic and dynamic stability "
                  "factors of the undisturbed flight at both feature points and along the air "
                  "density, against the classical boundary 1/Sg = Sd(2 − Sd). The path of the "
                  "density sweep meets the boundary at the engine's Hopf point."),
        "paper": "The paper uses no stability factors; its §4.3 studies the density by "
                 "projection sequences.",
        "claims": r"^consistency\.mccoy\.",
        "caption": ("The Sg–Sd stability diagram of the undisturbed flight (not a figure of the "
                    "paper): the dynamic stability factor Sd = 2T/H against 1/Sg = 4M/P², the "
                    "boundary 1/Sg = Sd(2 − Sd) (stable below, shaded), the feature points, the "
                    "path of the density sweep (labelled in kg m⁻³) and the Hopf point found "
                    "by the engine, which lies on the boundary."),
    },
}

SIZE = (style.PAGE_WIDTH * 0.62, 3.8)
WHO = "stability_diagram"
REQUIRED = ("Sg", "Sd", "Sg_at_point", "Sd_at_point", "hopf_value")
#: How many values of the sweep are written beside its path.
LABELS = 6


def _at(ds: xr.Dataset, value: float) -> tuple[float, float]:
    """(Sd, 1/Sg) interpolated along the sweep at ``value`` of its parameter."""
    v = ds["value"].values.astype(float)
    order = np.argsort(v)
    inv = 1.0 / ds["Sg"].values.astype(float)
    return (float(np.interp(value, v[order], ds["Sd"].values.astype(float)[order])),
            float(np.interp(value, v[order], inv[order])))


def stability_diagram(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """The Sg–Sd diagram of the stability_factors outputs; writes ``out_base.png`` and
    ``out_base.svg``."""
    if not datasets:
        raise input_error(WHO, "no stability_factors output to draw")
    for k, ds in enumerate(datasets):
        require_variables(ds, REQUIRED, WHO, f"input {k}")
    sd_all = np.concatenate([np.ravel(ds[n].values) for ds in datasets
                             for n in ("Sd", "Sd_at_point")])
    sd_all = sd_all[np.isfinite(sd_all)]
    if not sd_all.size:
        raise input_error(WHO, "no finite dynamic stability factor in the inputs")
    with style.styled():
        fig = style.new_figure(*SIZE)
        ax = fig.subplots()
        x = np.linspace(min(0.0, sd_all.min()), 1.15 * sd_all.max(), 400)
        boundary = x * (2.0 - x)
        ax.plot(x, boundary, color="black", lw=1.3, label="boundary 1/Sg = Sd(2 − Sd)")
        low = min(boundary.min(), *(np.nanmin(1.0 / ds["Sg"].values) for ds in datasets))
        ax.fill_between(x, 1.15 * low, boundary, color="0.9", zorder=0, label="stable (H > 0)")
        for k, ds in enumerate(datasets):
            colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
            name = ds.attrs.get("parameter", "value")
            unit = unit_text(ds["value"].attrs.get("units", ""))
            ax.plot(ds["Sd"].values, 1.0 / ds["Sg"].values, color=colour, lw=1.2,
                    label=f"{ds.attrs.get('case', '')}: {name} sweep at "
                          f"{ds.attrs.get('feature_point', '')}")
            values = ds["value"].values.astype(float)
            for v in values[np.linspace(0, values.size - 1, LABELS).astype(int)]:
                sd, inv = _at(ds, v)
                ax.annotate(fmt(v, 3), (sd, inv), xytext=(4, 0), textcoords="offset points",
                            fontsize="x-small", color=colour, va="center")
            hopf = scalar_value(ds, "hopf_value")
            if math.isfinite(hopf):
                sd, inv = _at(ds, hopf)
                ax.plot([sd], [inv], "*", ms=11, color=colour, mec="black", zorder=6,
                        label=f"Hopf point, {name} = {fmt(hopf, 4)} {unit}")
            for fp, sd, sg in zip(ds["feature_point"].values, ds["Sd_at_point"].values,
                                  ds["Sg_at_point"].values):
                ax.plot([sd], [1.0 / sg], "o", ms=6, mfc="white", mec="black", zorder=5)
                ax.annotate(str(fp), (sd, 1.0 / sg), xytext=(-6, 6), textcoords="offset points",
                            ha="right", fontsize="small")
        ax.set_xlabel("dynamic stability factor Sd = 2T/H")
        ax.set_ylabel("1/Sg = 4M/P²")
        ax.set_ylim(1.15 * low, max(0.0, 0.05 * abs(low)))
        ax.set_xlim(x[0], x[-1])
        ax.legend(loc="lower left", fontsize="x-small", frameon=False)
        style.save(fig, out_base)
