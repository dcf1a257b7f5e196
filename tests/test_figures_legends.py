"""What the figures say: one legend per figure, listing only marks that are drawn;
classes named for what they measure, with the linearly stable densities shown beside
them; coinciding curves told apart; narrow bands on a written scale; δc and δm written
on Fig. 12; units and numbers spelled one way in every figure and in Table 3."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.collections import Collection
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

from bifurcation_data import (critical_dataset, fig10_sequences, fig10_thresholds,
                              hopf_dataset, sequence_dataset, threshold_dataset)
from dualspin.figures import (critical_trajectory, damping_moment_sequences,
                              density_sequence, equilibrium_branches, hopf_analysis,
                              limit_cycle_portrait, phase_portraits, static_moment_sequences,
                              table3_comparison, wind_density_sequences, wind_sequence)
from dualspin.figures.labels import unit_text
from test_figures import branch_dataset, phase_dataset, reproduction_frame

SUPERSCRIPT_DIGITS = str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")
TO_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def with_unit(value: str, cf: str) -> str:
    """``value`` with the figures' spelling of the CF unit ``cf`` (no space before °)."""
    unit = unit_text(cf)
    return f"{value}{unit}" if unit == "°" else f"{value} {unit}"


def times_ten(value: float) -> str:
    """``4.0×10⁻⁵``: two significant digits and a written power of ten."""
    mantissa, exponent = f"{value:.1e}".split("e")
    return f"{mantissa}×10{str(int(exponent)).translate(TO_SUPERSCRIPT)}"


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def legends(fig):
    return [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]


def legend_texts(fig) -> list[str]:
    return [t.get_text() for lg in legends(fig) for t in lg.get_texts()]


def note_text(ax) -> str:
    return "\n".join(t.get_text() for t in ax.texts)


def has_points(line: Line2D) -> bool:
    x = np.asarray(line.get_xdata(), float)
    y = np.asarray(line.get_ydata(), float)
    return bool(x.size and y.size and np.any(np.isfinite(x) & np.isfinite(y)))


def undrawn_entries(fig) -> list[str]:
    """Legend entries of ``fig`` whose mark is nowhere on its axes: a line entry needs a
    drawn line with a finite point and the same line style (and the same marker, if the
    entry shows one; a line-style key stands for curves of any marker), a patch entry a
    drawn patch or collection of the same face colour."""
    lines = [line for ax in fig.axes for line in ax.lines if has_points(line)]
    faces = [np.asarray(a.get_facecolor(), float).ravel()[:3]
             for ax in fig.axes for a in (*ax.patches, *ax.collections)]
    missing = []
    for lg in legends(fig):
        for handle, text in zip(lg.legend_handles, lg.get_texts()):
            if isinstance(handle, Line2D):
                marker = handle.get_marker()
                ok = any(line.get_linestyle() == handle.get_linestyle()
                         and (marker in ("None", "", None) and handle.get_linestyle() != "None"
                              or line.get_marker() == marker) for line in lines)
            elif isinstance(handle, (Patch, Collection)):
                face = np.asarray(handle.get_facecolor(), float).ravel()[:3]
                ok = any(np.allclose(face, f) for f in faces)
            else:
                ok = False
            if not ok:
                missing.append(text.get_text())
    return missing


def fig11_narrow(values) -> list:
    """A Fig. 11 (b)-like panel whose δ1 samples are ``values`` (one row per value)."""
    ds = sequence_dataset("fp2_mzz2_wz60", parameter="cm_q3", symbol="m_zz2", units="rad-2",
                          start=-30, stop=0, kind="none", panel="b", fixed={"wz2": 60.0},
                          fp="FP2", figure="fig11", section=False)
    ds["projection"].values[:] = values(ds["value"].values[:, None],
                                        np.arange(ds.sizes["sample"])[None, :])
    return [ds]


def every_figure(tmp_path):
    """Each figure drawn from synthetic inputs that leave some marks out: no class change,
    no Hopf point, no fold, no portrait, a threshold lost to a solver failure."""
    quiet = sequence_dataset("fp1_wy_linear", parameter="wy2", symbol="w_y2", units="m s-1",
                             start=0, stop=60, kind="none", figure="fig9")
    a, b, c, d = fig10_sequences()
    calls = [
        (phase_portraits, [phase_dataset(), phase_dataset("FP2", "fp2_wy",
                                                          winds=((0, 0), (20, 0)))]),
        (equilibrium_branches, [branch_dataset(), branch_dataset("FP1", "wz2")]),
        (density_sequence, [sequence_dataset(), hopf_dataset(hopf_density=np.nan,
                                                             cycles=False)]),
        (wind_density_sequences, [sequence_dataset(), sequence_dataset(
            "fp1_rho_wy20", fixed={"wy2": 20.0}, figure="fig8"), hopf_dataset()]),
        (wind_sequence, [quiet]),
        (static_moment_sequences, [a, b, c, d, threshold_dataset(lost=(1,)),
                                   fig10_thresholds()[1]]),
        (damping_moment_sequences, fig11_narrow(lambda v, k: -1.35e-4 + 1e-6 * np.sin(k))),
        (limit_cycle_portrait, [hopf_dataset().drop_vars(["long_delta1", "long_time"])]),
        (hopf_analysis, [hopf_dataset(portrait=False, cycles=False)]),
        (critical_trajectory, [critical_dataset(diverge=True, near=True)]),
    ]
    for k, (func, inputs) in enumerate(calls):
        func(inputs, tmp_path / f"figure{k}")
    return [func.__name__ for func, _ in calls]


# ----------------------------------------------------------------- legends

@pytest.mark.parametrize("func, inputs", [
    (wind_density_sequences, lambda: [sequence_dataset(), sequence_dataset(
        "fp1_rho_wy20", fixed={"wy2": 20.0}, figure="fig8"), sequence_dataset(
        "fp1_rho_wy40", fixed={"wy2": 40.0}, figure="fig8"), hopf_dataset(),
        hopf_dataset("fp1_rho_wy20", portrait=False), hopf_dataset("fp1_rho_wy40")]),
    (static_moment_sequences, lambda: fig10_sequences() + fig10_thresholds()),
    (critical_trajectory, lambda: [critical_dataset(diverge=True, near=True)]),
    (limit_cycle_portrait, lambda: [hopf_dataset()]),
], ids=["fig8", "fig10", "fig12", "fig7"])
def test_one_legend_per_figure_lists_each_mark_once(tmp_path, drawn, func, inputs):
    func(inputs(), tmp_path / "figure")
    fig = drawn[0]
    assert len(fig.legends) == 1
    assert not [ax for ax in fig.axes if ax.get_legend()]
    texts = legend_texts(fig)
    assert len(texts) == len(set(texts)) > 0


def test_no_figure_lists_a_mark_it_does_not_draw(tmp_path, drawn):
    names = every_figure(tmp_path)
    missing = {name: undrawn_entries(fig) for name, fig in zip(names, drawn)}
    assert {name: m for name, m in missing.items() if m} == {}


def test_what_a_panel_lacks_is_a_note_not_a_legend_entry(tmp_path, drawn):
    quiet = sequence_dataset("fp1_wy_linear", parameter="wy2", symbol="w_y2", units="m s-1",
                             start=0, stop=60, kind="none", figure="fig9")
    wind_sequence([quiet], tmp_path / "fig9")
    density_sequence([sequence_dataset(), hopf_dataset(hopf_density=np.nan)], tmp_path / "f6")
    (ax9,), (ax6,) = visible_axes(drawn[0]), visible_axes(drawn[1])
    assert "no change of class over the sweep" in note_text(ax9)
    assert "no Hopf point on the equilibrium branch" in note_text(ax6)
    assert not [t for fig in drawn for t in legend_texts(fig) if t.startswith("no ")]


# ----------------------------------------------------------------- classes and stability

def test_sequence_classes_are_named_for_what_they_measure(tmp_path, drawn):
    density_sequence([sequence_dataset(), hopf_dataset()], tmp_path / "fig6")
    texts = legend_texts(drawn[0])
    limit = with_unit("0.01", "deg")
    assert [t for t in texts if t.startswith("not settled in the window t = 3.5–")
            and t.endswith(f"half-range of $\\delta_1$ > {limit}")]
    assert [t for t in texts if t.startswith("settled in the window t = 3.5–")
            and t.endswith(f"half-range of $\\delta_1$ ≤ {limit}")]
    words = " ".join(texts) + note_text(visible_axes(drawn[0])[0])
    assert "oscillating" not in words


def test_fig6_and_fig8_shade_where_the_equilibrium_is_linearly_stable(tmp_path, drawn):
    # Re λ of mode 1 is 0.8 (0.42 − ρ): stable above ρ = 0.42; the ρ grid ends at 1.2.
    # Without a Hopf point mode 1 is −0.5 − 0.1 ρ: stable over the whole grid 0.1..1.2.
    density_sequence([sequence_dataset(), hopf_dataset()], tmp_path / "fig6")
    wind_density_sequences([sequence_dataset(), hopf_dataset(),
                            sequence_dataset("fp1_rho_wy20", fixed={"wy2": 20.0}),
                            hopf_dataset("fp1_rho_wy20", hopf_density=np.nan)],
                           tmp_path / "fig8")

    def bands(ax):
        """(lo, hi) of the patches in the colour of the stable-equilibrium entry."""
        labelled = [q for q in ax.patches
                    if q.get_label().startswith("equilibrium linearly stable")]
        if not labelled:
            return []
        face = labelled[0].get_facecolor()[:3]
        return [(p.get_x(), p.get_x() + p.get_width()) for p in ax.patches
                if p.get_facecolor()[:3] == pytest.approx(face)]

    (ax6,), (calm, windy) = visible_axes(drawn[0]), visible_axes(drawn[1])
    assert bands(ax6) == [pytest.approx((0.42, 1.2))]
    assert bands(calm) == [pytest.approx((0.42, 1.2))]
    assert bands(windy) == [pytest.approx((0.1, 1.2))]
    assert "equilibrium linearly stable: every Re λ < 0 (hopf study)" in \
        legend_texts(drawn[1])


def test_stable_intervals_end_at_the_zero_of_the_growth_rate_or_at_a_gap():
    from dualspin.figures.stability import stable_intervals

    x = np.array([5.0, 0.0, 1.0, 2.0, 3.0, 4.0, 6.0])        # unsorted on purpose
    g = np.array([-1.0, 1.0, -1.0, -3.0, 1.0, np.nan, -2.0])
    # sorted: x 0..6, g 1, -1, -3, 1, nan, -1, -2: zeros at 0.5 and 2.75; after the gap
    # the growth is known negative from x = 5 to the end of the grid
    assert stable_intervals(x, g) == [pytest.approx((0.5, 2.75)), pytest.approx((5.0, 6.0))]
    assert stable_intervals([0.0, 1.0], [1.0, 2.0]) == []
    assert stable_intervals([0.0, 1.0, 2.0], [-1.0, 0.0, -1.0]) == \
        [pytest.approx((0.0, 1.0)), pytest.approx((1.0, 2.0))]     # touches zero at 1


# ----------------------------------------------------------------- coinciding curves

def test_fig4_coinciding_branches_keep_their_marks_and_are_named(tmp_path, drawn):
    # the w_y2 branch moves δ1 as the w_z2 branch moves δ2, exactly: two pairs coincide
    equilibrium_branches([branch_dataset("FP1", "wy2"), branch_dataset("FP1", "wz2")],
                         tmp_path / "fig4")
    (ax,) = visible_axes(drawn[0])
    curves = [line for line in ax.get_lines() if line.get_label().startswith("$\\delta")]
    assert len(curves) == 4 and all(line.get_marker() not in ("None", "", None)
                                    for line in curves)
    by_name = {line.get_label().split(":")[0]: line for line in curves}

    def marked_x(line):
        x = np.asarray(line.get_xdata(), float)
        start, step = line.get_markevery()
        return set(x[start::step])

    for a, b in (("$\\delta_1^*$ ($w_{y2}$)", "$\\delta_2^*$ ($w_{z2}$)"),
                 ("$\\delta_2^*$ ($w_{y2}$)", "$\\delta_1^*$ ($w_{z2}$)")):
        assert marked_x(by_name[a]).isdisjoint(marked_x(by_name[b]))
        assert f"{a}, {b}: coincide within {with_unit('0', 'deg')}" in note_text(ax)


def test_hopf_cases_that_coincide_are_marked_in_turn_and_noted(tmp_path, drawn):
    hopf_analysis([hopf_dataset(), hopf_dataset("fp1_rho_wy20", wy2=20.0, portrait=False)],
                  tmp_path / "hopf")
    eig, _ = visible_axes(drawn[0])
    curves = [line for line in eig.get_lines() if np.asarray(line.get_xdata()).size > 2]
    assert len(curves) == 4                                    # 2 cases × 2 modes
    markers = {line.get_marker() for line in curves}
    assert len(markers) == 2 and "None" not in markers

    def marked_x(line):
        x = np.asarray(line.get_xdata(), float)
        start, step = line.get_markevery()
        return set(x[start::step])

    calm, windy = curves[0], curves[2]                         # mode 1 of each case
    assert marked_x(calm).isdisjoint(marked_x(windy))
    for mode in (1, 2):
        assert f"mode {mode}: the 2 cases coincide within {with_unit('0', 's-1')}" in \
            note_text(eig)


# ----------------------------------------------------------------- scales

def exponent_and_reference(label: str) -> tuple[int, float]:
    """The power of ten and the subtracted reference written in an axis label."""
    power = re.search(r"\[10([⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)", label)
    assert power, f"no power of ten in {label!r}"
    reference = re.search(r"− \((−?[\d.]+)", label)
    value = float(reference[1].replace("−", "-")) if reference else 0.0
    return int(power[1].translate(SUPERSCRIPT_DIGITS)), value


@pytest.mark.parametrize("centre", [-1.35e-4, 10.34])
def test_narrow_band_ticks_in_a_written_power_of_ten(tmp_path, drawn, centre):
    # δ1 drifts by 4e-5 across the sweep: a band far narrower than the tick spacing in deg
    damping_moment_sequences(fig11_narrow(lambda v, k: centre + 4e-5 * (v / 30)
                                          + 2e-6 * np.sin(k)), tmp_path / "fig11")
    fig = drawn[0]
    fig.canvas.draw()
    (ax,) = visible_axes(fig)
    assert ax.yaxis.get_offset_text().get_text() == ""          # nothing hidden in a corner
    label = ax.get_ylabel()
    exponent, reference = exponent_and_reference(label)
    band = np.ptp(fig11_narrow(lambda v, k: centre + 4e-5 * (v / 30)
                               + 2e-6 * np.sin(k))[0]["projection"].values)
    assert f"all values in a band {with_unit(times_ten(band), 'deg')} wide" in label
    assert (reference != 0.0) == (abs(centre) > 1.0)
    ticks = [(loc, t.get_text()) for loc, t in zip(ax.get_yticks(), ax.get_yticklabels())
             if ax.get_ylim()[0] <= loc <= ax.get_ylim()[1]]
    assert len(ticks) >= 3
    for loc, text in ticks:
        assert reference + float(text.replace("−", "-")) * 10.0 ** exponent == \
            pytest.approx(loc, abs=1e-3 * band)


def test_a_wide_band_keeps_plain_ticks_without_offset(tmp_path, drawn):
    damping_moment_sequences(fig11_narrow(lambda v, k: 1000.0 + 0.05 * np.sin(k)),
                             tmp_path / "fig11")
    fig = drawn[0]
    fig.canvas.draw()
    (ax,) = visible_axes(fig)
    assert ax.yaxis.get_offset_text().get_text() == ""
    assert ax.get_ylabel() == \
        rf"sampled pitch angle of attack $\delta_1$ [{unit_text('deg')}]"
    for loc, t in zip(ax.get_yticks(), ax.get_yticklabels()):
        if ax.get_ylim()[0] <= loc <= ax.get_ylim()[1]:
            assert float(t.get_text().replace("−", "-")) == pytest.approx(loc)


# ----------------------------------------------------------------- Fig. 12

def test_fig12_writes_delta_c_and_delta_m_on_both_panels(tmp_path, drawn):
    ds = critical_dataset(near=True)
    ds["near_delta_c"] = ds["near_delta_c"].copy(data=26.23)
    ds["near_delta_m"] = ds["near_delta_m"].copy(data=26.21)     # 0.02° apart: one line
    critical_trajectory([ds], tmp_path / "fig12")
    axes = visible_axes(drawn[0])
    for ax in axes[2:]:
        notes = note_text(ax)
        assert f"$\\delta_c$ = {with_unit('26.23', 'deg')}" in notes
        assert f"$\\delta_m$ = {with_unit('26.21', 'deg')}" in notes
    time_panel = axes[3]
    above, below = sorted(time_panel.texts, key=lambda t: t.get_text())
    assert above.get_va() == "bottom" and below.get_va() == "top"   # δc above, δm below


# ----------------------------------------------------------------- units and numbers

def spellings_not_used() -> dict[str, str]:
    """Pattern -> what it is, for every spelling of a unit other than the CF powers the
    figures share with the report (``s⁻¹``, ``m s⁻¹``, ``kg m⁻³``, ``°/(m s⁻¹)``), and for
    numbers in exponent form."""
    return {
        r"\d[eE][+-]?\d": "a number in exponent form",
        r"(?<![\w/])1/s\b": "1/s (a power: s⁻¹)",
        r"\b(?:rad|m)/s\b": "a speed or rate as a fraction (m s⁻¹, rad s⁻¹)",
        r"\bkg/m": "a density as a fraction (kg m⁻³)",
        r"°/\(m/s\)": "a slope with a fraction (°/(m s⁻¹))",
        r"\b(?:kg|m|rad|s)·": "a product with a dot (kg m², not kg·m²)",
        r"(?<![A-Za-z])deg(?![A-Za-z])": "deg (the degree sign °)",
        r"\bkg m-3\b": "a CF unit string", r"\brad-\d": "a CF unit string",
        r"\bm s-1\b": "a CF unit string", r"(?<![\w])s-1\b": "a CF unit string",
    }


def test_units_and_numbers_are_spelled_one_way(tmp_path, drawn):
    every_figure(tmp_path)
    table3_comparison(reproduction_frame(), tmp_path / "table3")
    texts = [t.get_text() for fig in drawn for t in fig.findobj(Text)]
    texts += [(tmp_path / f"table3.{ext}").read_text(encoding="utf-8") for ext in ("md", "csv")]
    found = {what: sorted({m[0] for t in texts for m in re.finditer(pattern, t)})
             for pattern, what in spellings_not_used().items()}
    assert {what: hits for what, hits in found.items() if hits} == {}
    shown = "\n".join(texts)
    for power in ("s⁻¹", "m s⁻¹", "kg m⁻³", "°/(m s⁻¹)"):      # each is drawn at least once
        assert power in shown, power


def test_table3_says_the_class_checks_in_words_and_units_through_unit_text(tmp_path):
    from dualspin.figures.table3 import tolerance_text

    table3_comparison(reproduction_frame(), tmp_path / "table3")
    md = (tmp_path / "table3.md").read_text(encoding="utf-8")
    assert "| fp1_wy10 | stable focus | stable focus: yes | pass |" in md
    assert f"Real parts (re) in {unit_text('s-1')}, imaginary parts (im) in " \
           f"{unit_text('rad s-1')}" in md
    assert tolerance_text("±0.01 s-1") == f"±0.01 {unit_text('s-1')}"
    assert tolerance_text("±0.03 rad s-1") == f"±0.03 {unit_text('rad s-1')}"
    assert tolerance_text("±10 %") == "±10 %" and tolerance_text("check") == "check"


# ----------------------------------------------------------------- captions

def test_captions_name_the_classes_as_the_figures_do_and_type_no_paper_number():
    from dualspin.figures.catalog import figure_catalog
    from dualspin.paper import paper_claims

    captions = {name: " ".join(decl.caption.replace("−", "-").split())
                for name, decl in figure_catalog().items()}
    assert set(captions) >= {"fig3", "fig6", "fig8", "fig9", "fig10", "table3", "hopf"}
    for name in ("fig6", "fig8", "fig9", "fig10"):
        assert "not settled" in captions[name] and "oscillating" not in captions[name]
    for name in ("fig6", "fig8"):
        assert "linearly stable" in captions[name] and "Re λ < 0" in captions[name]
    # the paper's numbers live in its data file only (0 and ±1 are sign and check codes)
    values = {f"{float(v):g}" for v in paper_claims()["paper"]
              if np.isfinite(float(v)) and abs(float(v)) not in (0.0, 1.0)}
    typed = {name: sorted(v for v in values
                          if re.search(rf"(?<![\d.]){re.escape(v)}(?![\d])", text))
             for name, text in captions.items()}
    assert {name: v for name, v in typed.items() if v} == {}
