"""How large a disturbance the rocket survives, from the disturbance study, with the
periodic orbits of the hopf study beside it.

(a) The critical disturbance amplitude [deg] against the air density across the Hopf
point: the smallest over the phases of the disturbance (line), the range over them
(band), and the half-range of δ1 on the periodic orbits the hopf study continued from
its Hopf point (dashed where unstable, solid where stable), with the Hopf point.  Near
the Hopf point the unstable cycle is the edge of the basin of the equilibrium, so the
critical amplitude of a disturbance along the critical mode follows it where the motion
is fast enough to decide within the run.  (b) The critical amplitude against the wind
speed below the §4.4 thresholds, one curve per case.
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

__all__ = ["disturbance_margin"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "disturbance": {
        "draws": "disturbance_margin",
        "order": 24,
        "inputs": [{"study": "disturbance", "figure": ["disturbance"]},
                   {"study": "hopf", "model": "rocket4"}],
        "category": "Beyond the paper: stability maps",
        "title": "How large a disturbance the rocket survives",
        "shows": ("Not a figure of the paper: the smallest initial angle of attack from which "
                  "the motion escapes (diverges, or leaves for the large coning cycle) within "
                  "the run, over the phase of the disturbance, (a) across the Hopf point in "
                  "air density beside the amplitudes of the periodic orbits of the Hopf "
                  "analysis, (b) against the wind speed at m_z2 = 30 and m_zz2 = −25. Each "
                  "value is a bracket from batched bisection along a ray of initial states. "
                  "Between the Hopf point and the fold of cycles the unstable cycle is the "
                  "edge of the equilibrium's basin: a disturbance along the critical mode "
                  "escapes from just above the cycle's amplitude, so the margin shrinks to zero "
                  "at the Hopf point, where the cycle is born, and grows to the fold, beyond "
                  "which no cycle bounds it. Near the Hopf point the critical mode's damping "
                  "vanishes and a run of finite length cannot see the escape: there the curve "
                  "lies above the cycle, and below the Hopf point (an unstable equilibrium) it "
                  "measures how far a disturbance grows within the run."),
        "paper": "The paper starts every run from one initial state.",
        "claims": r"(?!)",
        "caption": ("The critical disturbance amplitude (not a figure of the paper): (a) "
                    "against the air density, a disturbance along the critical mode, with the "
                    "periodic orbits of the Hopf analysis (dashed: unstable, solid: stable) and "
                    "the Hopf point; (b) against the wind speed, a displacement at rest. Line: "
                    "the smallest over the phases; band: their range."),
    },
}

SIZE = (style.PAGE_WIDTH, 3.4)
WHO = "disturbance_margin"


def _draw(ax, ds: xr.Dataset, colour) -> None:
    name = ds.attrs["varied"]
    x = ds[name].values.astype(float)
    ax.fill_between(x, ds["critical"].values, ds["critical_largest"].values, color=colour,
                    alpha=0.2, lw=0)
    ax.plot(x, ds["critical"].values, "-o", ms=3, color=colour,
            label=f"{ds.attrs.get('case', '')} ({ds.attrs.get('feature_point', '')})")


def _cycles(ax, hopf: xr.Dataset, lo: float, hi: float) -> None:
    if "cycle_density" not in hopf.variables or not hopf["cycle_density"].size:
        return
    rho = hopf["cycle_density"].values.astype(float)
    amp = hopf["cycle_amplitude"].values.astype(float)
    stable = np.asarray(hopf["cycle_stable"].values) == 1
    inside = (rho >= lo) & (rho <= hi)
    for flag, line, text in ((False, "--", "unstable cycles (hopf)"),
                             (True, "-", "stable cycles (hopf)")):
        y = np.where((stable == flag) & inside, amp, np.nan)
        if np.isfinite(y).any():
            ax.plot(rho, y, line, color="black", lw=1.0, label=text)
    h = scalar_value(hopf, "hopf_density")
    if math.isfinite(h):
        ax.axvline(h, color="0.5", lw=0.8, linestyle=":", label="Hopf point")


def disturbance_margin(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Critical disturbance amplitudes; writes ``out_base.png`` and ``out_base.svg``."""
    margins = [ds for ds in datasets if "critical_by_phase" in ds.variables]
    hopfs = [ds for ds in datasets if "eig_real" in ds.variables
             and "cycle_amplitude" in ds.variables and ds["cycle_amplitude"].size]
    if not margins:
        raise input_error(WHO, "no disturbance output to draw")
    for k, ds in enumerate(margins):
        require_variables(ds, ("critical", "critical_largest"), WHO, f"input {k}")
    density = [ds for ds in margins if ds.attrs.get("varied") == "density"]
    other = [ds for ds in margins if ds.attrs.get("varied") != "density"]
    groups = [g for g in (density, other) if g]
    with style.styled():
        fig = style.new_figure(*SIZE)
        axes = np.atleast_1d(fig.subplots(1, len(groups)))
        for ax, group in zip(axes, groups):
            for k, ds in enumerate(group):
                _draw(ax, ds, style.OKABE_ITO[k % len(style.OKABE_ITO)])
            name = group[0].attrs["varied"]
            if name == "density" and hopfs:
                x = group[0][name].values.astype(float)
                _cycles(ax, hopfs[0], float(x.min()), float(x.max()))
            symbol, _ = FIELD_SYMBOLS.get(name, (name, ""))
            ax.set_xlabel(axis_label(group[0][name].attrs.get("long_name", name), symbol,
                                     group[0][name].attrs.get("units", "")))
            ax.set_ylabel(axis_label("critical disturbance amplitude", "", "degree"))
            ax.legend(fontsize="x-small", frameon=False)
        for k, ax in enumerate(axes):
            style.panel_label(ax, k)
        style.save(fig, out_base)
