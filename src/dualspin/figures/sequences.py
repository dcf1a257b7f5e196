"""Paper Figs. 6, 8, 9, 10 and 11: phase-trajectory projection sequences.

A projection sequence (paper §4.2) shows, for every value of a swept parameter (x
axis, in the parameter's unit), the samples of one state component — δ1 [deg] —
taken at a fixed interval in the sampling window after the transient (y axis): one
point where the motion has settled, a vertical spread where it has not.  Samples are
coloured by the class the study gave the run, named for what it measures: *settled in
the window* (half-range of the samples at most the settle tolerance), *not settled in
the window* (bounded, wider; the study's ``oscillating``), diverged, failed.  "Not
settled" is not "unstable": a stable equilibrium approached slowly is not settled at
the end of a 7-s run.  Where the hopf analysis of the same case is among the inputs
(Figs. 6, 8), the densities at which the equilibrium is linearly stable (every
Re λ < 0) are shaded, so the two can be told apart.

A run that diverged gets a triangle at the top of the panel, since its samples stop
(NaN) at divergence, and a run the solver could not finish (class ``failed``: step size
underflow or ``max_steps``; neither bounded nor divergent) a black cross there, its
samples before the stop in grey.  Poincaré-section crossings, where the Dataset has
them, are drawn as open grey rings.

Marks on the sequence:

* grey dashed lines (and bands): the refined brackets where the class changes
  (``transition_lower`` .. ``transition_upper``);
* Figs. 6 and 8: the Hopf point of the equilibrium from its eigenvalues (hopf study,
  matched to the sequence by case name) and the paper's ρ ≈ 0.5 kg m⁻³ (dotted);
* Figs. 10 and 11: the critical value found by bisection (threshold study, matched by
  panel and swept parameter), the range of that value over the sign patterns of the
  initial state (light band), and the paper's value (dotted).

Each figure has one legend, of the marks drawn in it; the values of the marks of each
panel (where the class changes, the Hopf point, the critical value, the paper's value)
and what a panel lacks (no class change, no Hopf point, a critical value lost to a
solver failure) are in a note beside that panel.  A panel whose samples span less than
0.01 of their unit is ticked in an explicit power of ten with the band's width in the
axis label (:mod:`dualspin.figures.ticks`).

Inputs are study Datasets in any order: projection sequences (variable
``projection``), hopf analyses (``hopf_density``) and thresholds (``critical`` over
``variant``); :mod:`.sequence_panels` joins them into one
:class:`~dualspin.figures.sequence_panels.SequencePanel` per sequence (raising an input
error, before anything is drawn, for an input that lacks what it needs), and
:mod:`.sequence_notes` writes each panel's note.  This module draws: :func:`draw_panel`
puts one panel's samples and marks on an axes, the figure functions lay the panels out
and write ``out_base.png`` and ``out_base.svg``.
"""


from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from . import legend, style
from .labels import axis_label
from .sequence_marks import CriticalValue, HopfMarks
from .sequence_notes import panel_notes
from .sequence_panels import (ClassChange, SequencePanel, panels_by_letter, panels_by_wind,
                              panels_in_order)
from .ticks import band_axis

__all__ = ["density_sequence", "wind_density_sequences", "wind_sequence",
           "static_moment_sequences", "damping_moment_sequences", "draw_panel",
           "STATUS_COLOURS", "TOP_MARKS"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "fig6": {
        "draws": "density_sequence",
        "order": 3,
        "inputs": [{"study": "projection_sequence", "figure": ["fig6"]}, {"study": "hopf"}],
        "category": "4.3 Bifurcation in air density",
        "title": "Fig. 6 — δ1–ρ projection sequence",
        "shows": ("δ1 sampled after the transient (the paper's 7-s protocol) for every air "
                  "density, with the Hopf point from the eigenvalues and the paper's reading."),
        "paper": ("Above the critical density the projection collapses to a point near δ1 = 0; "
                  "below it the projection spreads further as ρ falls, which the paper reads as "
                  "a Hopf bifurcation in ρ."),
        "claims": r"Fig\. 6(?![0-9])",
        "caption": ("Fig. 6: δ1–ρ phase-trajectory projection sequence at FP1 without wind. For "
                    "every air density the trajectory from the default initial state is "
                    "integrated, the transient dropped and δ1 sampled at a fixed interval in "
                    "the window the legend gives (the paper's protocol). Each density is "
                    "classed by what the samples show within that window: *settled* (their "
                    "half-range within the settle tolerance) or *not settled* (wider, bounded); "
                    "\"not settled\" is not \"unstable\": a stable equilibrium approached slowly is "
                    "still moving at the end of a 7-s run. The light blue band is where the "
                    "hopf study finds the equilibrium linearly stable (every Re λ < 0), so "
                    "points that have not settled inside it belong to a decaying motion. Purple "
                    "line: the Hopf point from the eigenvalues; dotted: the paper's reading; "
                    "dashed grey: the refined brackets where the class changes. The note under "
                    "the axis gives each mark's value, or says that the class never changes."),
    },
    "fig8": {
        "draws": "wind_density_sequences",
        "order": 5,
        "inputs": [{"study": "projection_sequence", "figure": ["fig6", "fig8"]},
                   {"study": "hopf"}],
        "category": "4.3 Bifurcation in air density",
        "title": "Fig. 8 — δ1–ρ sequences under wind",
        "shows": ("The sequence of Fig. 6 at w_y2 = 0, 20 and 40 m s⁻¹, each with its own Hopf "
                  "point."),
        "paper": "The three sequences look alike: the wind does not move the critical density.",
        "claims": r"Fig\. 8(?![0-9])",
        "caption": ("Fig. 8: the δ1–ρ projection sequence of Fig. 6 at each vertical wind speed "
                    "of the configuration (FP1), one row per wind, each with its own "
                    "equilibrium's linearly stable densities (light blue, every Re λ < 0), its "
                    "Hopf point (purple) and the paper's reading (dotted); the values are in "
                    "the note to the right of each row, and one legend below explains the "
                    "marks. A density classed \"not settled\" has a motion still wider than the "
                    "settle tolerance at the end of the window, which inside the blue band is a "
                    "decaying oscillation, not an instability. The paper claims the critical "
                    "density does not move with the wind."),
    },
    "fig9": {
        "draws": "wind_sequence",
        "order": 6,
        "inputs": [{"study": "projection_sequence", "figure": ["fig9"]}],
        "category": "4.3 Bifurcation in air density",
        "title": "Fig. 9 — δ1–w_y2 projection sequence, linear aerodynamics",
        "shows": "δ1 sampled after the transient for every vertical wind speed at FP1.",
        "paper": ("No wind speed makes the sequence diverge: with geometric nonlinearity only, "
                  "wind alone does not cause a bifurcation."),
        "claims": r"Fig\. 9(?![0-9])",
        "caption": ("Fig. 9: δ1–w_y2 projection sequence at FP1 with linear aerodynamics (m_z2 "
                    "= m_zz2 = 0). Each wind speed is classed by what the samples of δ1 show "
                    "within the window the legend gives: settled, or not settled (still wider "
                    "than the settle tolerance at the end of the window: a slow decay reads so "
                    "too; no eigenvalues are among this figure's inputs). The paper claims no "
                    "wind speed makes the motion diverge; a divergence would show as marks "
                    "along the top, and the note under the axis says whether the class changes "
                    "anywhere along the sweep."),
    },
    "fig10": {
        "draws": "static_moment_sequences",
        "order": 7,
        "inputs": [{"study": "projection_sequence", "figure": ["fig10"]},
                   {"study": "threshold", "figure": ["fig10"]}],
        "category": "4.4.1 Static-moment nonlinearity",
        "title": "Fig. 10 — instability from the cubic static moment",
        "shows": ("Sequences in m_z2 at 60 m s⁻¹ wind (a, b) and in the wind at m_z2 = 30 (c, "
                  "d), with the critical values found by bisection and the paper's."),
        "paper": ("Beyond a critical m_z2 (or wind speed) the amplitude grows rapidly and the "
                  "motion diverges; the lateral wind w_z2 destabilises at a lower value than "
                  "the vertical wind w_y2."),
        "claims": r"Fig\. 10(?![0-9])",
        "caption": ("Fig. 10: projection sequences at FP2 with the cubic static moment m_z = "
                    "m_z0 + m_z2·δ²: δ1 against m_z2 at w_y2 = 60 m s⁻¹ (a) and w_z2 = 60 m s⁻¹ "
                    "(b), against w_y2 (c) and w_z2 (d) at m_z2 = 30. Classes as the legend "
                    "names them: settled or not settled within the sampling window, diverged "
                    "(marks along the top). Purple: the critical value found by bisection "
                    "(threshold study), the light band its range over the sign patterns of the "
                    "initial state; dotted: the paper's value; dashed grey: the refined class "
                    "changes. The values of every mark are in the note under each panel."),
    },
    "fig11": {
        "draws": "damping_moment_sequences",
        "order": 8,
        "inputs": [{"study": "projection_sequence", "figure": ["fig11"]},
                   {"study": "threshold", "figure": ["fig11"]}],
        "category": "4.4.2 Damping nonlinearity",
        "title": "Fig. 11 — instability from the cubic damping moment",
        "shows": ("Sequences in m_zz2 at 60 m s⁻¹ wind (a, b) and in the wind at m_zz2 = −25 "
                  "(c, d), with the critical values found by bisection and the paper's."),
        "paper": ("A negative cubic damping term makes the motion diverge beyond a critical "
                  "value; again w_z2 destabilises before w_y2."),
        "claims": r"Fig\. 11(?![0-9])",
        "caption": ("Fig. 11: projection sequences at FP2 with the cubic damping moment m_zz = "
                    "m_zz0 + m_zz2·δ²: δ1 against m_zz2 at w_y2 = 60 m s⁻¹ (a) and w_z2 = 60 m "
                    "s⁻¹ (b), against w_y2 (c) and w_z2 (d) at m_zz2 = −25, sampled in the last "
                    "7 s of a long run. Purple: the critical value found by bisection, the "
                    "light band its range over the sign patterns of the initial state; dotted: "
                    "the paper's value; the values are in the note under each panel. With the "
                    "lateral wind, (b) and (d), δ1 barely moves (the wind acts on δ2, which the "
                    "sequence outputs do not hold): those panels are ticked in the power of ten "
                    "their axis label writes out, with the width of the whole band, so that a "
                    "drift of a small fraction of a degree is not read as a trend over degrees."),
    },
}

STATUS_COLOURS = {"settled": style.OKABE_ITO[0], "oscillating": style.OKABE_ITO[2],
                  "diverged": style.OKABE_ITO[1], "failed": style.REFERENCE_GREY}
#: The marks at the top of the panel for stopped runs: label, marker, colour.
TOP_MARKS = {"diverged": ("diverged (mark at top)", "v", style.OKABE_ITO[1]),
             "failed": ("solver failure, neither bounded nor divergent (mark at top)", "X",
                        "black")}
MARK_COLOUR = style.OKABE_ITO[3]
PAPER_LINE = {"color": "black", "linestyle": ":", "lw": 1.1, "zorder": 4}
TRANSITION_LINE = {"color": "0.3", "linestyle": "--", "lw": 0.7, "zorder": 2}
STABLE_BAND = {"color": style.OKABE_ITO[5], "alpha": 0.16, "lw": 0, "zorder": 0}

#: Legend labels of the marks (the same on every panel; values go into the notes).
SECTION_LABEL = "Poincaré-section crossings (maxima)"
TRANSITION_LABEL = "class change (refined bracket)"
STABLE_LABEL = "equilibrium linearly stable: every Re λ < 0 (hopf study)"
HOPF_LABEL = "Hopf point from the eigenvalues (hopf study)"
CRITICAL_LABEL = "critical value by bisection (threshold study)"
SIGN_RANGE_LABEL = "critical value over the sign patterns of the initial state"
PAPER_LABEL = "paper's value"

X_MARGIN = 0.03               # of the swept range, on each side
TOP = 0.965                   # height of the marks of stopped runs, in axes fraction
RASTER_POINTS = 20000           # point clouds larger than this are rasterised in the SVG
SINGLE_PANEL = (style.PAGE_WIDTH, 3.3)      # [inch]
STACKED_PANEL_HEIGHT = 2.4                  # [inch], Fig. 8 rows
GRID_PANEL_HEIGHT = 3.5                     # [inch], Figs. 10, 11 (2 x 2)


# ----------------------------------------------------------------- one panel

def _draw_samples(ax, panel: SequencePanel) -> None:
    """The section crossings, the samples of every class in its colour, and the top
    marks of stopped runs."""
    section = panel.section
    if section is not None:
        ax.plot(section.value, section.sample, linestyle="none", marker="o", ms=2.2,
                mfc="none", mec=style.REFERENCE_GREY, mew=0.4, zorder=2,
                rasterized=section.value.size > RASTER_POINTS, label=SECTION_LABEL)
    for samples in panel.classes:
        ax.plot(samples.points.value, samples.points.sample, linestyle="none", marker="o",
                ms=1.3, mew=0, color=STATUS_COLOURS.get(samples.name, "black"), zorder=3,
                label=samples.label, rasterized=panel.sample_count > RASTER_POINTS)
    for name, values in panel.stopped.items():
        label, marker, colour = TOP_MARKS[name]
        ax.plot(values, np.full(values.size, TOP), transform=ax.get_xaxis_transform(),
                linestyle="none", marker=marker, ms=3.0, mew=0, zorder=5, color=colour,
                label=label)


def _draw_changes(ax, changes: tuple[ClassChange, ...]) -> None:
    """Grey band and dashed line at every bracket where the class changes."""
    for k, change in enumerate(changes):
        ax.axvspan(change.lower, change.upper, color="0.6", alpha=0.3, lw=0, zorder=1)
        ax.axvline(change.centre, label=TRANSITION_LABEL if k == 0 else None,
                   **TRANSITION_LINE)


def _draw_hopf(ax, marks: HopfMarks) -> None:
    """The stable densities, the Hopf point of the equilibrium and the paper's."""
    for k, (lo, hi) in enumerate(marks.stable):
        ax.axvspan(lo, hi, label=STABLE_LABEL if k == 0 else None, **STABLE_BAND)
    if math.isfinite(marks.density):
        ax.axvline(marks.density, color=MARK_COLOUR, lw=1.2, zorder=4, label=HOPF_LABEL)
    if math.isfinite(marks.paper):
        ax.axvline(marks.paper, label=PAPER_LABEL, **PAPER_LINE)


def _draw_critical(ax, critical: CriticalValue) -> None:
    """A critical value by bisection, its bracket and sign-pattern range, the paper's."""
    if critical.sign_range is not None:
        ax.axvspan(*critical.sign_range, color=MARK_COLOUR, alpha=0.13, lw=0, zorder=1,
                   label=SIGN_RANGE_LABEL)
    if critical.bracket is not None:
        ax.axvspan(*critical.bracket, color=MARK_COLOUR, alpha=0.35, lw=0, zorder=1)
    if math.isfinite(critical.value):
        ax.axvline(critical.value, color=MARK_COLOUR, lw=1.2, zorder=4, label=CRITICAL_LABEL)
    if math.isfinite(critical.paper):
        ax.axvline(critical.paper, label=PAPER_LABEL, **PAPER_LINE)


def draw_panel(ax, panel: SequencePanel, *, xlabel: bool = True) -> list[str]:
    """``panel`` on ``ax``: its samples and marks, axis labels with their units and its
    title; the x axis spans the swept range with a margin of :data:`X_MARGIN` on each
    side.  Returns the panel's note lines (:func:`~.sequence_notes.panel_notes`)."""
    _draw_samples(ax, panel)
    _draw_changes(ax, panel.changes or ())
    if panel.hopf is not None:
        _draw_hopf(ax, panel.hopf)
    for critical in panel.critical:
        _draw_critical(ax, critical)
    lo, hi = panel.span
    if hi > lo:
        margin = X_MARGIN * (hi - lo)
        ax.set_xlim(lo - margin, hi + margin)
    if xlabel:
        ax.set_xlabel(axis_label(panel.parameter_name, panel.symbol, panel.units))
    band_axis(ax, panel.axis_samples,
              f"sampled {panel.component_name} {panel.component_symbol}".strip(),
              panel.sample_units)
    ax.set_title(panel.conditions)
    return panel_notes(panel)


def _panel_letter(ax, panel: SequencePanel, index: int) -> None:
    """``(a)``.. from the panel's letter, else from its position."""
    ax.set_title(f"({panel.panel or chr(ord('a') + index)})", loc="left", fontweight="bold")


# ----------------------------------------------------------------- layouts

def _single(panels: list[SequencePanel], out_base) -> None:
    """One full-width panel per sequence, stacked (Figs. 6 and 9), one legend below."""
    with style.styled():
        fig = style.new_figure(SINGLE_PANEL[0], SINGLE_PANEL[1] * len(panels))
        axes = fig.subplots(len(panels), 1, squeeze=False).ravel()
        for k, (ax, panel) in enumerate(zip(axes, panels)):
            legend.note(ax, draw_panel(ax, panel), "below")
            if len(panels) > 1:
                _panel_letter(ax, panel, k)
        legend.figure_legend(fig, axes)
        style.save(fig, out_base)


def _rows(panels: list[SequencePanel], out_base) -> None:
    """One row per sequence sharing the x axis (Fig. 8), notes to the right."""
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH, STACKED_PANEL_HEIGHT * len(panels) + 0.6)
        axes = fig.subplots(len(panels), 1, squeeze=False, sharex=True).ravel()
        for k, (ax, panel) in enumerate(zip(axes, panels)):
            legend.note(ax, draw_panel(ax, panel, xlabel=k == len(panels) - 1), "right")
            style.panel_label(ax, k)
        legend.figure_legend(fig, axes)
        style.save(fig, out_base)


def _grid(panels: list[SequencePanel], out_base) -> None:
    """Panels (a)–(d) in a 2 × 2 grid (Figs. 10 and 11), unused cells hidden."""
    ncols = min(2, len(panels))
    nrows = math.ceil(len(panels) / ncols)
    with style.styled():
        fig = style.new_figure(style.PAGE_WIDTH if ncols == 2 else style.COLUMN_WIDTH * 1.4,
                               GRID_PANEL_HEIGHT * nrows)
        axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
        for k, (ax, panel) in enumerate(zip(axes, panels)):
            legend.note(ax, draw_panel(ax, panel), "below")
            _panel_letter(ax, panel, k)
        for ax in axes[len(panels):]:
            ax.set_visible(False)
        legend.figure_legend(fig, axes[:len(panels)])
        style.save(fig, out_base)


# ----------------------------------------------------------------- the figures

def density_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 6: δ1 [deg] sampled after the transient versus air density ρ [kg m⁻³] (FP1).

    Inputs: the projection sequence(s) in ρ and, optionally, the hopf analyses; the
    densities where the matching analysis finds the equilibrium linearly stable are
    shaded, its Hopf point and the paper's ρ ≈ 0.5 kg m⁻³ marked.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _single(panels_in_order(datasets, "density_sequence", mark_hopf=True), out_base)


def wind_density_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 8: the δ1–ρ sequence at w_y2 = 0, 20, 40 m s⁻¹, one row each (ordered by wind),
    sharing the ρ axis, each with its stable densities, its Hopf point and the paper's;
    the values in a note to the right of each row, one legend below.

    Writes ``out_base.png`` and ``out_base.svg``.
    """
    _rows(panels_by_wind(datasets, "wind_density_sequences"), out_base)


def wind_sequence(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 9: δ1 [deg] sampled after the transient versus w_y2 [m s⁻¹] with linear
    aerodynamics (FP1).  Writes ``out_base.png`` and ``out_base.svg``."""
    _single(panels_in_order(datasets, "wind_sequence", mark_hopf=False), out_base)


def static_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 10 (FP2, cubic static moment): δ1 [deg] versus m_z2 at w_y2 = 60 m s⁻¹ (a) and
    w_z2 = 60 m s⁻¹ (b), versus w_y2 (c) and w_z2 (d) [m s⁻¹] at m_z2 = 30.

    Inputs: the four sequences (attribute ``panel``) and the threshold sets whose
    critical values are marked on the panel of the same letter.  Writes
    ``out_base.png`` and ``out_base.svg``.
    """
    _grid(panels_by_letter(datasets, "static_moment_sequences"), out_base)


def damping_moment_sequences(datasets: list[xr.Dataset], out_base: str | os.PathLike) -> None:
    """Fig. 11 (FP2, cubic damping moment): δ1 [deg] versus m_zz2 at w_y2 = 60 m s⁻¹ (a) and
    w_z2 = 60 m s⁻¹ (b), versus w_y2 (c) and w_z2 (d) [m s⁻¹] at m_zz2 = −25.

    Inputs as for Fig. 10.  Writes ``out_base.png`` and ``out_base.svg``.
    """
    _grid(panels_by_letter(datasets, "damping_moment_sequences"), out_base)
