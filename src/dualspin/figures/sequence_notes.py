"""The note beside each projection-sequence panel: the values of its marks, what it lacks.

Input: a :class:`~dualspin.figures.sequence_panels.SequencePanel`.  Output: the lines of
its note (:func:`panel_notes`), plain text with every number joined to its unit
(:mod:`dualspin.figures.quantity`), in this order:

* where the class changes, as ``not settled → settled at 0.4995 kg m⁻³`` (the middle of
  the refined bracket, at most :data:`MAX_LABELLED_TRANSITIONS` named, the rest counted),
  or ``no change of class over the sweep``;
* Figs. 6 and 8: the Hopf point with its criticality, or that there is none or no hopf
  analysis of the case, and the paper's Hopf point;
* Figs. 10 and 11: the critical value of every threshold variant with the end time of
  its bisection (or that there is none in the bracket, or that a solver failure lost
  it), its range over the sign patterns of the initial state and the paper's value.

A value outside the swept range is said to be :data:`OUTSIDE` the axis, since its mark
is clipped there.  No Matplotlib; raises nothing.
"""

from __future__ import annotations

import math

from .quantity import quantity, times_ten, with_unit
from .sequence_marks import CriticalValue, HopfMarks
from .sequence_panels import ClassChange, SequencePanel

__all__ = ["panel_notes", "change_lines", "hopf_lines", "critical_lines", "off_axis",
           "CLASS_NAMES", "OUTSIDE", "MAX_LABELLED_TRANSITIONS"]

#: The study's class names as the figures say them: what the class measures.
CLASS_NAMES = {"settled": "settled", "oscillating": "not settled", "diverged": "diverged",
               "failed": "solver failure"}
OUTSIDE = ", off the axis"
MAX_LABELLED_TRANSITIONS = 3


def off_axis(x: float, span: tuple[float, float]) -> str:
    """:data:`OUTSIDE` if ``x`` lies outside the swept range ``span`` (the mark is clipped)."""
    lo, hi = span
    return OUTSIDE if math.isfinite(lo) and not lo <= x <= hi else ""


def _class_name(name: str) -> str:
    """A study class as the figures say it (:data:`CLASS_NAMES`)."""
    return CLASS_NAMES.get(name, name)


def change_lines(changes: tuple[ClassChange, ...] | None, units: str) -> list[str]:
    """Each class change and where it is [``units``]; nothing where the sequence carries
    no transitions (``changes`` None)."""
    if changes is None:
        return []
    if not changes:
        return ["no change of class over the sweep"]
    lines = []
    for change in changes[:MAX_LABELLED_TRANSITIONS]:
        what = (f"{_class_name(change.before)} → {_class_name(change.after)}"
                if change.before is not None and change.after is not None else "class change")
        lines.append(f"{what} at {quantity(change.centre, units)}")
    if len(changes) > MAX_LABELLED_TRANSITIONS:
        lines.append(f"and {len(changes) - MAX_LABELLED_TRANSITIONS} more class changes")
    return lines


def hopf_lines(marks: HopfMarks, span: tuple[float, float]) -> list[str]:
    """The Hopf point of the case (or what is missing) and the paper's."""
    if not marks.analysed:
        lines = ["no hopf analysis of this case among the inputs"]
    elif math.isfinite(marks.density):
        lines = [f"Hopf point ρ = {quantity(marks.density, marks.units, 3)}"
                 + (f", {marks.criticality}" if marks.criticality else "")
                 + off_axis(marks.density, span)]
    else:
        lines = ["no Hopf point on the equilibrium branch"]
    if math.isfinite(marks.paper):
        lines.append(f"paper: Hopf point at ρ ≈ {quantity(marks.paper, marks.units, 6)}"
                     + off_axis(marks.paper, span))
    return lines


def _critical_line(critical: CriticalValue, symbol: str, units: str,
                   span: tuple[float, float]) -> str:
    """``critical m_z2 = 22.9 rad⁻³, bisection to 28 s`` or why there is none."""
    if math.isfinite(critical.value):
        end = critical.end_time
        note = f", bisection to {with_unit(f'{end:g}', critical.end_time_units)}" \
            if math.isfinite(end) else ""
        return f"critical {symbol} = {quantity(critical.value, units)}{note}" \
            + off_axis(critical.value, span)
    if critical.lost:
        return f"no critical {symbol}: lost to a solver failure"
    return f"no critical {symbol} in the bracket"


def critical_lines(critical: tuple[CriticalValue, ...], symbol: str, units: str,
                   span: tuple[float, float]) -> list[str]:
    """The critical values [``units``] of the panel's threshold variants, each variant's
    first; then the range of each over the sign patterns and the paper's value."""
    lines = []
    for c in critical:
        if c.sign_range is not None:
            lo, hi = c.sign_range
            lines.append(f"over the {c.by_sign.size} sign patterns: "
                         f"{times_ten(lo, 4)} to {quantity(hi, units)}")
        lines.insert(0, _critical_line(c, symbol, units, span))
        if math.isfinite(c.paper):
            lines.append(f"paper: {quantity(c.paper, units, 6)}" + off_axis(c.paper, span))
    return lines


def panel_notes(panel: SequencePanel) -> list[str]:
    """The note lines of ``panel``: its class changes, its Hopf marks (where asked for)
    and its critical values (where it has threshold variants)."""
    lines = change_lines(panel.changes, panel.units)
    if panel.hopf is not None:
        lines += hopf_lines(panel.hopf, panel.span)
    return lines + critical_lines(panel.critical, panel.symbol, panel.units, panel.span)
