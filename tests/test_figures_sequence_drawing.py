"""Drawing and noting the panels of the projection-sequence figures from small panel data
built by hand: the artists present, where they are, the labels with their units, and
the note lines in their order."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from matplotlib.colors import to_hex

from dualspin.figures import style
from dualspin.figures.labels import unit_text
from dualspin.figures.quantity import with_unit
from dualspin.figures.sequence_marks import CriticalValue, HopfMarks
from dualspin.figures.sequence_notes import (OUTSIDE, change_lines, critical_lines, hopf_lines,
                                             off_axis, panel_notes)
from dualspin.figures.sequence_panels import ClassChange, ClassSamples, Points, SequencePanel
from dualspin.figures.sequences import (CRITICAL_LABEL, HOPF_LABEL, PAPER_LABEL, RASTER_POINTS,
                                        SECTION_LABEL, SIGN_RANGE_LABEL, STABLE_LABEL,
                                        STATUS_COLOURS, TOP, TOP_MARKS, TRANSITION_LABEL,
                                        X_MARGIN, draw_panel)

NAN = math.nan
RAD3 = "rad-3"


def points(value, sample) -> Points:
    return Points(np.asarray(value, float), np.asarray(sample, float))


def panel(**changes) -> SequencePanel:
    """m_z2 from 0 to 20 rad⁻³: not settled at 0 and 5, settled at 10, diverged at 15;
    one class change at 7.4–7.6 rad⁻³; no Hopf marks, no critical values."""
    base = SequencePanel(
        parameter="cm_alpha3", parameter_name="cubic static-moment coefficient",
        symbol="$m_{z2}$", units=RAD3, span=(0.0, 20.0),
        component_name="pitch angle of attack", component_symbol=r"$\delta_1$",
        sample_units="degree", panel="a", conditions="FP2, $w_{y2}$ = 60 m s⁻¹",
        section=points([0.0, 15.0], [-1.0, 2.0]),
        classes=(ClassSamples("settled", "settled label", points([10, 10], [-0.3, -0.3])),
                 ClassSamples("oscillating", "not settled label",
                              points([0, 0, 5, 5], [-2.0, 0.5, -1.5, -1.1])),
                 ClassSamples("diverged", "diverged label", points([15], [1.0]))),
        stopped={"diverged": np.array([15.0])}, sample_count=7,
        axis_samples=np.array([-2.0, 0.5, -1.5, -1.1, -0.3, -0.3, 1.0, NAN, -1.0, 2.0]),
        changes=(ClassChange(7.4, 7.6, "oscillating", "settled"),), hopf=None, critical=())
    return dataclasses.replace(base, **changes)


def critical(value=12.5, **changes) -> CriticalValue:
    base = CriticalValue(value, 12.45, 12.55, np.array([12.1, 12.5, 13.0]), 28.0, "s", False, 18.0)
    return dataclasses.replace(base, **changes)


HOPF = HopfMarks(True, ((0.1, 0.6),), 0.55, "subcritical", 0.5, "kg m-3")


def drawn(data: SequencePanel, **kwargs):
    """``data`` drawn on a fresh axes: (axes, note lines)."""
    with style.styled():
        ax = style.new_figure(4.0, 3.0).subplots()
        return ax, draw_panel(ax, data, **kwargs)


def labelled(ax) -> dict:
    """Label -> line of every labelled line of ``ax``."""
    return {line.get_label(): line for line in ax.get_lines()
            if not line.get_label().startswith("_")}


def spans(ax) -> list[tuple[float, float]]:
    """(x0, x1) of every vertical band (axvspan) of ``ax``."""
    return [(patch.get_x(), patch.get_x() + patch.get_width()) for patch in ax.patches]


# ----------------------------------------------------------------- drawing

def test_samples_are_drawn_by_class_in_their_colours_with_top_marks():
    ax, _ = drawn(panel())
    lines = labelled(ax)
    assert set(lines) == {SECTION_LABEL, "settled label", "not settled label", "diverged label",
                          TOP_MARKS["diverged"][0], TRANSITION_LABEL}
    cloud = lines["not settled label"]
    assert cloud.get_xdata().tolist() == [0, 0, 5, 5]
    assert cloud.get_ydata().tolist() == [-2.0, 0.5, -1.5, -1.1]
    assert to_hex(cloud.get_color()) == to_hex(STATUS_COLOURS["oscillating"])
    assert cloud.get_linestyle() == "None" and not cloud.get_rasterized()
    ring = lines[SECTION_LABEL]
    assert ring.get_marker() == "o" and ring.get_markerfacecolor() == "none"
    top = lines[TOP_MARKS["diverged"][0]]
    assert top.get_marker() == TOP_MARKS["diverged"][1]
    assert top.get_xdata().tolist() == [15.0] and top.get_ydata().tolist() == [TOP]
    assert top.get_transform() == ax.get_xaxis_transform()       # y in axes fraction
    assert TOP_MARKS["failed"][0] not in lines                     # no failed run


def test_axes_are_labelled_with_their_units_and_span_the_sweep():
    ax, _ = drawn(panel())
    assert ax.get_xlabel() == f"cubic static-moment coefficient $m_{{z2}}$ [{unit_text(RAD3)}]"
    assert ax.get_ylabel() == rf"sampled pitch angle of attack $\delta_1$ [{unit_text('degree')}]"
    assert ax.get_title() == "FP2, $w_{y2}$ = 60 m s⁻¹"
    assert ax.get_xlim() == pytest.approx((-X_MARGIN * 20, 20 + X_MARGIN * 20))
    assert not ax.get_autoscalex_on()
    bare, _ = drawn(panel(span=(NAN, NAN)), xlabel=False)       # no finite value swept
    assert bare.get_xlabel() == "" and bare.get_autoscalex_on()


def test_large_clouds_are_rasterised():
    ax, _ = drawn(panel(sample_count=RASTER_POINTS + 1))
    assert labelled(ax)["not settled label"].get_rasterized()
    assert not labelled(ax)[SECTION_LABEL].get_rasterized()       # two crossings


def test_class_changes_get_a_band_and_one_labelled_line_each():
    changes = (ClassChange(7.4, 7.6, "oscillating", "settled"),
               ClassChange(12.0, 13.0, "settled", "diverged"))
    ax, _ = drawn(panel(changes=changes))
    assert spans(ax) == [pytest.approx((7.4, 7.6)), pytest.approx((12.0, 13.0))]
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert [line.get_xdata()[0] for line in dashed] == [pytest.approx(7.5), pytest.approx(12.5)]
    assert [line.get_label() for line in dashed][0] == TRANSITION_LABEL
    assert not [line for line in dashed[1:] if not line.get_label().startswith("_")]
    none, _ = drawn(panel(changes=None))
    assert spans(none) == [] and TRANSITION_LABEL not in labelled(none)


def test_hopf_marks_shade_the_stable_densities_and_mark_both_hopf_points():
    ax, _ = drawn(panel(hopf=HOPF))
    lines = labelled(ax)
    assert lines[HOPF_LABEL].get_xdata()[0] == 0.55 and lines[PAPER_LABEL].get_xdata()[0] == 0.5
    stable = [p for p in ax.patches if p.get_label() == STABLE_LABEL]
    assert len(stable) == 1 and spans(ax)[-1] == pytest.approx((0.1, 0.6))
    none, _ = drawn(panel(hopf=HopfMarks(False, (), NAN, "", NAN, "kg m-3")))
    assert HOPF_LABEL not in labelled(none) and PAPER_LABEL not in labelled(none)


def test_critical_values_are_marked_with_bracket_sign_range_and_paper():
    ax, _ = drawn(panel(critical=(critical(),)))
    lines = labelled(ax)
    assert lines[CRITICAL_LABEL].get_xdata()[0] == 12.5
    assert lines[PAPER_LABEL].get_xdata()[0] == 18.0
    assert [p.get_label() for p in ax.patches].count(SIGN_RANGE_LABEL) == 1
    assert pytest.approx((12.1, 13.0)) in spans(ax) and pytest.approx((12.45, 12.55)) in spans(ax)
    lost, _ = drawn(panel(critical=(critical(NAN, lower=NAN, by_sign=np.empty(0), paper=NAN,
                                             lost=True),)))
    assert CRITICAL_LABEL not in labelled(lost) and PAPER_LABEL not in labelled(lost)
    assert spans(lost) == [pytest.approx((7.4, 7.6))]             # the class change only


def test_the_panel_returns_its_notes():
    data = panel(hopf=HOPF, critical=(critical(),))
    _, lines = drawn(data)
    assert lines == panel_notes(data) and lines


# ----------------------------------------------------------------- notes

def test_class_change_notes_name_each_change_and_count_the_rest():
    assert change_lines(None, RAD3) == []
    assert change_lines((), RAD3) == ["no change of class over the sweep"]
    changes = tuple(ClassChange(x, x + 1, "oscillating", "settled") for x in (1, 3, 5, 7))
    lines = change_lines(changes, RAD3)
    assert lines == [f"not settled → settled at {with_unit(v, RAD3)}" for v in ("1.5", "3.5", "5.5")] \
        + ["and 1 more class changes"]
    assert change_lines((ClassChange(1, 2, None, None),), RAD3) == \
        [f"class change at {with_unit('1.5', RAD3)}"]
    assert change_lines((ClassChange(1, 2, "settled", "failed"),), RAD3) == \
        [f"settled → solver failure at {with_unit('1.5', RAD3)}"]


def test_hopf_notes_say_the_point_its_criticality_and_what_is_missing():
    rho = "kg m-3"
    assert hopf_lines(HOPF, (0.1, 1.2)) == [
        f"Hopf point ρ = {with_unit('0.55', rho)}, subcritical",
        f"paper: Hopf point at ρ ≈ {with_unit('0.5', rho)}"]
    assert hopf_lines(HOPF, (0.6, 1.2))[0].endswith(OUTSIDE)
    assert hopf_lines(HopfMarks(False, (), NAN, "", NAN, rho), (0.1, 1.2)) == \
        ["no hopf analysis of this case among the inputs"]
    assert hopf_lines(HopfMarks(True, (), NAN, "", NAN, rho), (0.1, 1.2)) == \
        ["no Hopf point on the equilibrium branch"]


def test_critical_notes_put_each_value_first_then_ranges_and_papers():
    lost = critical(NAN, by_sign=np.array([9.0, 9.0]), paper=NAN, lost=True)
    lines = critical_lines((critical(), lost, critical(NAN, paper=NAN)), "$m_{z2}$", RAD3,
                           (0.0, 20.0))
    assert lines == [
        "no critical $m_{z2}$ in the bracket",
        "no critical $m_{z2}$: lost to a solver failure",
        f"critical $m_{{z2}}$ = {with_unit('12.5', RAD3)}, bisection to {with_unit('28', 's')}",
        f"over the 3 sign patterns: 12.1 to {with_unit('13', RAD3)}",
        f"paper: {with_unit('18', RAD3)}",
        f"over the 3 sign patterns: 12.1 to {with_unit('13', RAD3)}"]
    far = critical_lines((critical(48.0, end_time=NAN, by_sign=np.empty(0), paper=NAN),),
                         "$m_{z2}$", RAD3, (0.0, 20.0))
    assert far == [f"critical $m_{{z2}}$ = {with_unit('48', RAD3)}{OUTSIDE}"]


def test_off_axis_only_for_values_outside_a_known_span():
    assert off_axis(21.0, (0.0, 20.0)) == OUTSIDE and off_axis(-1.0, (0.0, 20.0)) == OUTSIDE
    assert off_axis(20.0, (0.0, 20.0)) == "" and off_axis(5.0, (NAN, NAN)) == ""


def test_panel_notes_join_changes_hopf_and_critical_values_in_that_order():
    data = panel(hopf=HOPF, critical=(critical(),))
    assert panel_notes(data) == change_lines(data.changes, RAD3) \
        + hopf_lines(HOPF, data.span) + critical_lines(data.critical, "$m_{z2}$", RAD3, data.span)
    assert panel_notes(panel(changes=None)) == []
