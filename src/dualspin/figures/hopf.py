"""The Hopf analysis behind §4.3, from the hopf study, and the stability of its
equilibrium along the air density.

The Hopf figure (:func:`hopf_analysis`) shows what decides the question: (a) the real
parts of both eigenvalue pairs of the equilibrium [s⁻¹] along ρ [kg m⁻³], the Hopf point
where one crosses zero, and the paper's ρ ≈ 0.5 kg m⁻³; (b) the bifurcation diagram —
amplitude (half-range of δ1) [deg] against ρ of the equilibrium (zero amplitude) and of
the periodic orbits continued from the Hopf point, solid where stable and dashed where
unstable, folds marked, with the amplitudes of Fig. 7 and the paper's 1.6°.  One colour
and one marker per hopf Dataset (wind case): the wind cases lie on top of each other,
so their markers are placed in turn along the curves, and a note in each panel says
which cases coincide at the panel's scale and by how much they differ at most.  Units
are the datasets' own (``units`` of ``density``, ``eig_real``, ``cycle_amplitude``).

Where the equilibrium is linearly stable (max Re λ < 0) comes from
:mod:`dualspin.figures.stability`, as for the shading of Figs. 6 and 8.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
import xarray as xr
from matplotlib.lines import Line2D

from ..io import scalar_value
from . import legend, style
from .inputs import input_error, require_variables
from .labels import axis_label, case_wind, paper_value
from .phase import wind_label
from .quantity import DEGREE, quantity, times_ten
from .stability import growth_rate

__all__ = ["hopf_analysis", "case_label"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "hopf": {
        "draws": "hopf_analysis",
        "order": 10,
        "inputs": [{"study": "hopf", "model": "rocket4"}],
        "category": "4.3 Bifurcation in air density",
        "title": "Hopf analysis — eigenvalues and periodic orbits along ρ",
        "shows": ("Not a figure of the paper: the real parts of the equilibrium's eigenvalues "
                  "along ρ, and the amplitude of the equilibrium and of the periodic orbits "
                  "continued from the Hopf point, solid where stable."),
        "paper": ("The paper reads a Hopf bifurcation with a stable limit cycle off its "
                  "projection sequences; it reports no eigenvalue crossing or Lyapunov "
                  "coefficient."),
        "claims": r"^hopf\.",
        "caption": ("The Hopf analysis behind §4.3 (not a figure of the paper): (a) the real "
                    "parts of both eigenvalue pairs of the equilibrium along the air density, "
                    "with the Hopf point where one crosses zero; (b) the bifurcation diagram, "
                    "the amplitude of the equilibrium (zero) and of the periodic orbits "
                    "continued from the Hopf point (shooting, Floquet multipliers), solid where "
                    "stable and dashed where unstable, with folds, the amplitudes of Fig. 7 and "
                    "the paper's claims (dotted line, star). The wind cases lie on top of each "
                    "other; each has its own colour and marker, the markers placed in turn "
                    "along the curves, and the note in (a) says by how much their eigenvalues "
                    "differ at most."),
        "figures": [],
    },
}

ANALYSIS_REQUIRED = ("density", "eig_real")
PAPER_HOPF_CLAIM = "hopf.rho"
PAPER_AMPLITUDE_CLAIM = "hopf.cycle_amplitude"
PAPER_LINE = {"color": "black", "linestyle": ":", "lw": 1.1, "zorder": 4}
MODE_STYLES = {1: "-", 2: "--"}
#: One marker per wind case (the Hopf point is a large circle, a fold a pentagon).
CASE_MARKERS = ["s", "D", "P", "h", "X", "d"]
MARKERS_PER_CURVE = 12
#: Curves closer than this fraction of their span everywhere are said to coincide.
COINCIDE_FRACTION = 0.01
ANALYSIS_SIZE = (style.PAGE_WIDTH, 4.0)


def case_label(ds: xr.Dataset) -> str:
    """Legend text of a hopf case: its wind (attributes ``wy2``/``wz2``, else read from the
    case name, e.g. ``fp1_rho_wy20``)."""
    return wind_label(*case_wind(ds.attrs))


# ----------------------------------------------------------------- Hopf analysis

def _validate_analysis(datasets: list[xr.Dataset], who: str) -> None:
    if not datasets:
        raise input_error(who, "no datasets given (need at least one hopf analysis)")
    for k, ds in enumerate(datasets):
        require_variables(ds, ANALYSIS_REQUIRED, who, f"dataset {k}")
        if "density" not in ds["eig_real"].dims:
            raise input_error(who, f"dataset {k}: eig_real must be over density, "
                                    f"has dims {ds['eig_real'].dims}", ds)


def _modes(ds: xr.Dataset) -> list:
    """Mode labels of eig_real (coordinate ``mode``, else 1, 2, ...)."""
    other = [d for d in ds["eig_real"].dims if d != "density"]
    if not other:
        return [None]
    dim = other[0]
    if dim in ds.coords:
        return [v.item() for v in ds[dim].values]
    return list(range(1, ds.sizes[dim] + 1))


def _real_part(ds: xr.Dataset, mode) -> np.ndarray:
    var = ds["eig_real"]
    other = [d for d in var.dims if d != "density"]
    if not other:
        return var.values.astype(float)
    if other[0] in ds.coords:
        return var.sel({other[0]: mode}).values.astype(float)
    return var.isel({other[0]: int(mode) - 1}).values.astype(float)


@dataclass
class _Look:
    """How one wind case is drawn: colour, marker, and where along a curve of n points
    its markers go (every ``step``-th point from ``start``, the cases in turn)."""

    colour: str
    marker: str
    index: int
    cases: int

    def marks(self, n: int) -> dict:
        step = max(self.cases, n // MARKERS_PER_CURVE)      # room for every case
        return {"color": self.colour, "marker": self.marker, "ms": 3.5, "mec": "black",
                "mew": 0.3, "markevery": (int(self.index * step / self.cases) % step, step)}


def _draw_eigenvalues(ax, ds: xr.Dataset, look: _Look) -> dict:
    """Real parts of each mode along ρ and the Hopf point on the zero line; returns
    mode -> (ρ, Re λ) of the curves drawn."""
    rho = ds["density"].values.astype(float)
    curves = {}
    for mode in _modes(ds):
        real = _real_part(ds, mode)
        ax.plot(rho, real, lw=1.0, linestyle=MODE_STYLES.get(mode, "-."), **look.marks(rho.size))
        curves[mode] = (rho, real)
    hopf = scalar_value(ds, "hopf_density")
    if math.isfinite(hopf):
        ax.plot(hopf, 0.0, marker="o", ms=5, mfc=look.colour, mec="black", mew=0.6,
                linestyle="none", zorder=5)
    return curves


def _draw_branches(ax, ds: xr.Dataset, look: _Look) -> None:
    """Equilibrium (zero amplitude) and cycle branch, solid where stable, dashed where not."""
    rho = ds["density"].values.astype(float)
    growth = growth_rate(ds)
    zero = np.zeros_like(rho)
    ax.plot(rho, np.where(growth < 0, np.nan, zero), lw=0.9, linestyle="--", zorder=2,
            **look.marks(rho.size))
    ax.plot(rho, np.where(growth < 0, zero, np.nan), lw=1.8, zorder=3, **look.marks(rho.size))
    if "cycle_amplitude" in ds.variables and "cycle_density" in ds.variables:
        x = ds["cycle_density"].values.astype(float)
        y = ds["cycle_amplitude"].values.astype(float)
        ax.plot(x, y, color=look.colour, lw=0.9, linestyle="--", zorder=2)
        if "cycle_stable" in ds.variables:
            stable = np.asarray(ds["cycle_stable"].values).astype(float) == 1
            ax.plot(x, np.where(stable, y, np.nan), color=look.colour, lw=1.8, zorder=3)
    if "fold_density" in ds.variables and "fold_amplitude" in ds.variables:
        ax.plot(ds["fold_density"].values.astype(float), ds["fold_amplitude"].values.astype(float),
                marker="p", ms=5.5, mfc="white", mec=look.colour, mew=1.0, linestyle="none",
                zorder=5)
    portrait = ds.attrs.get("portrait_density")
    for name, marker in (("amplitude_protocol", "^"), ("amplitude_long", "v")):
        value = scalar_value(ds, name)
        if math.isfinite(value) and portrait is not None:
            ax.plot(float(portrait), value, marker=marker, ms=5, color=look.colour,
                    mec="black", mew=0.5, linestyle="none", zorder=6)


def _has_cycles(ds: xr.Dataset) -> bool:
    return "cycle_amplitude" in ds.variables and bool(
        np.isfinite(np.asarray(ds["cycle_amplitude"].values, float)).any())


def _case_summary(ds: xr.Dataset) -> str:
    """``wind: Hopf point ρ = .. kg m⁻³, l1 = .. (criticality)`` or ``wind: no Hopf point``;
    ``; no cycle branch`` when the case has no periodic orbits."""
    rho = scalar_value(ds, "hopf_density")
    cycles = "" if _has_cycles(ds) else "; no cycle branch"
    if not math.isfinite(rho):
        return f"{case_label(ds)}: no Hopf point{cycles}"
    units = ds["density"].attrs.get("units", "kg m-3")
    text = f"{case_label(ds)}: Hopf point ρ = {quantity(rho, units, 3)}"
    l1 = scalar_value(ds, "first_lyapunov")
    if math.isfinite(l1):
        text += f", $l_1$ = {times_ten(l1, 2)}"
    kind = str(ds.attrs.get("criticality", "")).strip()
    return text + (f" ({kind})" if kind else "") + cycles


def _portrait_density(datasets) -> float:
    """The density of the Fig. 7 portrait [kg m⁻³] (NaN if no Dataset has one)."""
    return next((float(d.attrs["portrait_density"]) for d in datasets
                 if "portrait_density" in d.attrs), math.nan)


def _analysis_legend(fig, axes, datasets, looks) -> None:
    """One legend below both panels: the cases by colour and marker, then the meaning of
    each line style and marker that is drawn."""
    ax_eig, ax_amp = axes
    density = datasets[0]["density"].attrs.get("units", "kg m-3")
    handles = [Line2D([], [], color=look.colour, marker=look.marker, ms=3.5, mec="black",
                      mew=0.3, lw=1.0, label=_case_summary(ds))
               for ds, look in zip(datasets, looks)]
    grey = "0.25"
    styles = [
        (ax_eig, {"linestyle": "-"}, Line2D([], [], color=grey, lw=1.0, linestyle="-",
                                            label="(a) mode 1 (faster pair)")),
        (ax_eig, {"linestyle": "--"}, Line2D([], [], color=grey, lw=1.0, linestyle="--",
                                             label="(a) mode 2 (slower pair)")),
        (ax_eig, {"marker": "o"}, Line2D([], [], marker="o", ms=5, mfc=grey, mec="black",
                                         linestyle="none", label="Hopf point (Re λ = 0)")),
        (ax_amp, {"linestyle": "-"}, Line2D([], [], color=grey, lw=1.8, label="(b) stable")),
        (ax_amp, {"linestyle": "--"}, Line2D([], [], color=grey, lw=0.9, linestyle="--",
                                             label="(b) unstable")),
        (ax_amp, {"marker": "p"}, Line2D([], [], marker="p", ms=5.5, mfc="white", mec=grey,
                                         linestyle="none", label="fold of the cycle branch")),
        (ax_amp, {"marker": "^"}, Line2D([], [], marker="^", ms=5, color=grey, mec="black",
                                         linestyle="none",
                                         label="Fig. 7: 7-s window (paper's protocol)")),
        (ax_amp, {"marker": "v"}, Line2D([], [], marker="v", ms=5, color=grey, mec="black",
                                         linestyle="none", label="Fig. 7: end of the long run")),
    ]
    handles += [h for ax, kw, h in styles if legend.style_drawn([ax], **kw)]
    rho, amplitude = paper_value(PAPER_HOPF_CLAIM), paper_value(PAPER_AMPLITUDE_CLAIM)
    if math.isfinite(rho) and legend.style_drawn(axes, linestyle=":"):
        handles.append(Line2D([], [], **PAPER_LINE,
                              label=f"paper: Hopf point ρ ≈ {quantity(rho, density, 6)}"))
    if math.isfinite(amplitude) and legend.style_drawn([ax_amp], marker="*"):
        handles.append(Line2D([], [], marker="*", ms=7, color="black", linestyle="none",
                              label=f"paper: limit cycle {quantity(amplitude, DEGREE, 6)} at "
                                    f"ρ = {quantity(_portrait_density(datasets), density, 6)}"))
    legend.figure_legend(fig, [], proxies=handles, ncols=2)


def _coincidence_notes(eigen_curves: list[dict], datasets, units: str) -> list[str]:
    """Per mode, which wind cases' Re λ coincide at the scale of panel (a)."""
    if len(datasets) < 2:
        return []
    lines = []
    for mode in eigen_curves[0]:
        curves = [(case_label(ds), *curves[mode]) for ds, curves in zip(datasets, eigen_curves)
                  if mode in curves]
        pairs = legend.coinciding_curves(curves, COINCIDE_FRACTION)
        if not pairs:
            continue
        largest = quantity(max(d for _, _, d in pairs), units, 2)
        n = len(curves)
        if len(pairs) == n * (n - 1) // 2:
            lines.append(f"mode {mode}: the {n} cases coincide within {largest}")
        else:
            names = "; ".join(f"{a} and {b}" for a, b, _ in pairs)
            lines.append(f"mode {mode}: {names} coincide within {largest}")
    return lines


def hopf_analysis(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """The Hopf analysis: (a) eigenvalue real parts [s⁻¹] and (b) branch amplitudes [deg]
    against air density [kg m⁻³], one colour and marker per hopf Dataset.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    who = "hopf_analysis"
    _validate_analysis(datasets, who)
    looks = [_Look(style.OKABE_ITO[k % len(style.OKABE_ITO)],
                   CASE_MARKERS[k % len(CASE_MARKERS)], k, len(datasets))
             for k in range(len(datasets))]
    first = datasets[0]
    density_units = first["density"].attrs.get("units", "kg m-3")
    rate_units = first["eig_real"].attrs.get("units", "s-1")
    amplitude_units = (first["cycle_amplitude"].attrs.get("units", DEGREE)
                       if "cycle_amplitude" in first.variables else DEGREE)
    with style.styled():
        fig = style.new_figure(*ANALYSIS_SIZE)
        ax_eig, ax_amp = fig.subplots(1, 2)
        eigen_curves = []
        for ds, look in zip(datasets, looks):
            eigen_curves.append(_draw_eigenvalues(ax_eig, ds, look))
            _draw_branches(ax_amp, ds, look)
        ax_eig.axhline(0.0, color="0.4", lw=0.6, zorder=1)
        rho = paper_value(PAPER_HOPF_CLAIM)
        amplitude = paper_value(PAPER_AMPLITUDE_CLAIM)
        for ax in (ax_eig, ax_amp):
            if math.isfinite(rho):
                ax.axvline(rho, **PAPER_LINE)
            ax.set_xlabel(axis_label("air density", r"$\rho$", density_units))
        portrait = _portrait_density(datasets)
        if math.isfinite(amplitude) and math.isfinite(portrait):
            ax_amp.plot(portrait, amplitude, marker="*", ms=7, color="black",
                        linestyle="none", zorder=6)
        ax_eig.set_ylabel(axis_label("real part of the eigenvalue pair", r"Re $\lambda$",
                                     rate_units))
        ax_eig.set_title("equilibrium eigenvalues")
        ax_amp.set_ylabel(axis_label(r"amplitude (half-range of $\delta_1$)", "",
                                     amplitude_units))
        ax_amp.set_title("equilibrium and periodic orbits")
        legend.note(ax_eig, _coincidence_notes(eigen_curves, datasets, rate_units),
                    "lower left")
        if len(datasets) > 1:
            legend.note(ax_amp, [f"equilibrium: zero amplitude in all {len(datasets)} cases"],
                        "upper right")
        for k, ax in enumerate((ax_eig, ax_amp)):
            style.panel_label(ax, k)
        _analysis_legend(fig, (ax_eig, ax_amp), datasets, looks)
        style.save(fig, out_base)
