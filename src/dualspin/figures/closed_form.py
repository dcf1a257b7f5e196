"""The Hopf point of a second model against its closed form, through the rocket's studies.

The figure reads the hopf and projection-sequence outputs of the cases whose ``figure``
key names ``closed_form`` (the Brusselator in the default configuration) and draws,
against the branch parameter μ (the Datasets' ``parameter`` attribute and its
coordinate):

(a) the real part of the leading eigenvalue pair of the equilibrium [s⁻¹], with the Hopf
    point the hopf study found (circle) and the model's closed form (dotted line: the
    variable ``closed_form_<μ>`` the study writes from
    :attr:`dualspin.model.base.Model.closed_forms`);
(b) the amplitude of the first state on the periodic orbits continued from the Hopf
    point, solid where stable, dashed where not, with the half-ranges the projection
    sequence measured after its transient (squares: oscillating; crosses: settled), and
    its onset bracket.

Nothing here knows the model: its names, symbols and units come from the Datasets.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from ..io import scalar_value
from . import style
from .inputs import input_error, require_variables
from .labels import axis_label

__all__ = ["closed_form_check"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`.
FIGURE_DECLARATIONS = {
    "closed_form": {
        "draws": "closed_form_check",
        "order": 20,
        "inputs": [{"study": "hopf", "figure": ["closed_form"]},
                   {"study": "projection_sequence", "figure": ["closed_form"]}],
        "category": "Beyond the paper: another model through the same studies",
        "title": "A second model — the Hopf point against its closed form",
        "shows": ("Not a figure of the paper: a model other than the rocket (the Brusselator) "
                  "run through the same hopf and projection-sequence studies. Its Hopf point, "
                  "found on the equilibrium branch, is compared with the closed form; its "
                  "cycles and the sequence's amplitudes are drawn against the parameter."),
        "paper": "The paper studies the rocket only; this figure checks the method.",
        "claims": r"^brusselator\.",
        "caption": ("A second model through the rocket's studies (not a figure of the paper): "
                    "(a) the real part of the leading eigenvalue pair of the equilibrium along "
                    "the branch parameter, the Hopf point found (circle) and the closed form "
                    "(dotted); (b) the amplitude of the first state on the periodic orbits "
                    "continued from the Hopf point (solid: stable, dashed: unstable) and the "
                    "half-ranges measured by the projection sequence after its transient."),
    },
}

SIZE = (style.PAGE_WIDTH, 3.6)
WHO = "closed_form_check"


def _parameter(ds: xr.Dataset, label: str) -> str:
    name = str(ds.attrs.get("parameter", ""))
    if not name or name not in ds.coords:
        raise input_error(WHO, f"{label}: no branch parameter (attribute 'parameter' naming a "
                               f"coordinate; have {sorted(ds.coords)})", ds)
    return name


def _closed_form(ds: xr.Dataset, name: str) -> float:
    """The model's closed-form Hopf value the study wrote (``closed_form_<μ>``), or NaN."""
    return scalar_value(ds, f"closed_form_{name}") if f"closed_form_{name}" in ds.variables \
        else math.nan


def _eigen_panel(ax, ds: xr.Dataset, name: str, colour) -> None:
    mu = ds[name].values.astype(float)
    real = np.asarray(ds["eig_real"].values, dtype=float)
    lead = np.nanmax(real, axis=1) if real.ndim == 2 else real
    ax.plot(mu, lead, color=colour, lw=1.3, label=f"{ds.attrs.get('case', '')}: max Re λ")
    hopf = scalar_value(ds, f"hopf_{name}")
    if math.isfinite(hopf):
        ax.plot([hopf], [0.0], "o", ms=6, mfc="none", color=colour, label="Hopf point found")
    exact = _closed_form(ds, name)
    if math.isfinite(exact):
        ax.axvline(exact, color="black", linestyle=":", lw=1.1, label="closed form")
    ax.axhline(0.0, color="0.4", lw=0.6)
    units = ds["eig_real"].attrs.get("units", "s-1")
    ax.set_ylabel(axis_label("leading real part", r"Re $\lambda$", units))


def _cycle_panel(ax, ds: xr.Dataset, name: str, colour) -> None:
    if f"cycle_{name}" not in ds.variables or not ds[f"cycle_{name}"].size:
        return
    mu = ds[f"cycle_{name}"].values.astype(float)
    amp = ds["cycle_amplitude"].values.astype(float)
    stable = np.asarray(ds["cycle_stable"].values) == 1
    for flag, line in ((True, "-"), (False, "--")):
        if not np.any(stable == flag):
            continue
        y = np.where(stable == flag, amp, np.nan)
        ax.plot(mu, y, color=colour, linestyle=line, lw=1.3,
                label=f"cycles ({'stable' if flag else 'unstable'})")


def _sequence_panel(ax, ds: xr.Dataset) -> None:
    values = ds["value"].values.astype(float)
    amp = ds["amplitude"].values.astype(float)
    status = np.asarray(ds["status"].values)
    for code, marker, text in ((1, "s", "sequence: oscillating"), (0, "x", "sequence: settled")):
        sel = status == code
        if sel.any():
            ax.plot(values[sel], amp[sel], marker, ms=3.5, color="0.25", linestyle="none",
                    label=text)


def closed_form_check(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """(a) leading Re λ and (b) cycle and sequence amplitudes against the branch
    parameter of a model's hopf and projection-sequence outputs; writes
    ``out_base.png`` and ``out_base.svg``."""
    hopfs = [ds for ds in datasets if "eig_real" in ds.variables]
    sequences = [ds for ds in datasets if "projection" in ds.variables]
    if not hopfs:
        raise input_error(WHO, "no hopf output among the inputs (a variable 'eig_real')")
    for k, ds in enumerate(hopfs):
        require_variables(ds, ("eig_real", "cycle_amplitude", "cycle_stable"), WHO,
                          f"hopf input {k}")
    first = hopfs[0]
    name = _parameter(first, "hopf input 0")
    units = first[name].attrs.get("units", "1")
    long_name = first[name].attrs.get("long_name", name)
    amp_units = first["cycle_amplitude"].attrs.get("units", "1")
    model = first.attrs.get("model", "")
    with style.styled():
        fig = style.new_figure(*SIZE)
        ax_eig, ax_amp = fig.subplots(1, 2)
        for k, ds in enumerate(hopfs):
            colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
            _eigen_panel(ax_eig, ds, _parameter(ds, f"hopf input {k}"), colour)
            _cycle_panel(ax_amp, ds, _parameter(ds, f"hopf input {k}"), colour)
        for ds in sequences:
            _sequence_panel(ax_amp, ds)
        for ax in (ax_eig, ax_amp):
            ax.set_xlabel(axis_label(f"{model}: {long_name}", "", units))
        ax_eig.set_title("equilibrium: Hopf point and closed form")
        ax_amp.set_ylabel(axis_label("amplitude (half-range of the first state)", "",
                                     amp_units))
        ax_amp.set_title("periodic orbits and projection sequence")
        for k, ax in enumerate((ax_eig, ax_amp)):
            style.panel_label(ax, k)
            ax.legend(loc="best", fontsize="small", frameon=False)
        style.save(fig, out_base)
