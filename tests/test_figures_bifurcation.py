"""Figures of §4.3–4.4 (Figs. 6–12 and the Hopf analysis) on small synthetic Datasets in
the schemas of their studies: files written, PNG decodes, panels, marks drawn, and no
crash on diverged runs, empty transition lists or absent optional variables."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import matplotlib.image as mpimg
import numpy as np
import pytest

from bifurcation_data import (critical_dataset, fig10_sequences, fig10_thresholds,
                              hopf_dataset, sequence_dataset, threshold_dataset)
from dualspin.cli import main
from dualspin.figures import (FIGURES, critical_trajectory, damping_moment_sequences,
                              density_sequence, hopf_analysis, limit_cycle_portrait,
                              static_moment_sequences, wind_density_sequences, wind_sequence)
from dualspin.figures.critical import DELTA_C_LABEL, DELTA_M_LABEL
from dualspin.figures.labels import fixed_conditions, symbol_tex, unit_text
from dualspin.figures.quantity import with_unit
from dualspin.figures.sequence_marks import match_hopf, panel_thresholds
from dualspin.io import write_dataset


def assert_png_svg(base) -> None:
    png, svg = base.with_suffix(".png"), base.with_suffix(".svg")
    image = mpimg.imread(png)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert ET.parse(svg).getroot().tag.endswith("svg")


def visible_axes(fig):
    return [ax for ax in fig.axes if ax.get_visible()]


def note_text(ax) -> str:
    """Every note and annotation written on or beside ``ax``, one string."""
    return "\n".join(t.get_text() for t in ax.texts)


def legend_texts(fig) -> list[str]:
    """The texts of every legend of ``fig`` (figure legends and axes legends)."""
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
    return [t.get_text() for lg in legends for t in lg.get_texts()]


def vertical_lines(ax) -> dict[str, float]:
    """Label -> x of every labelled vertical line (axvline) of an axes."""
    out = {}
    for line in ax.get_lines():
        x = np.asarray(line.get_xdata(), float)
        if x.size == 2 and x[0] == x[1] and not line.get_label().startswith("_"):
            out[line.get_label()] = float(x[0])
    return out


def fig8_inputs():
    return [sequence_dataset("fp1_rho_wy40", fixed={"wy2": 40.0}, figure="fig8"),
            sequence_dataset("fp1_rho"),
            sequence_dataset("fp1_rho_wy20", fixed={"wy2": 20.0}, figure="fig8", section=False),
            hopf_dataset(), hopf_dataset("fp1_rho_wy20", hopf_density=np.nan, portrait=False),
            hopf_dataset("fp1_rho_wy40", portrait=False, cycles=False, hopf_density=0.45)]


def fig11_inputs():
    common = {"fp": "FP2", "figure": "fig11", "kind": "diverge"}
    sequences = [
        sequence_dataset("fp2_mzz2_wy60", parameter="cm_q3", symbol="m_zz2", units="rad-2",
                         start=-30, stop=0, critical=-22.0, panel="a", fixed={"wy2": 60.0},
                         **common),
        sequence_dataset("fp2_wz_mzz2_m25", parameter="wz2", symbol="w_z2", units="m s-1",
                         start=0, stop=60, critical=44.0, panel="d", fixed={"cm_q3": -25.0},
                         **common),
    ]
    thresholds = [threshold_dataset("mzz2_wind60", figure="fig11", variants=[
        ("w_y2 = 60 m/s", "thr.mzz2.wy60", "cm_q3", "a", -22.3, "rad-2"),
        ("w_z2 = 60 m/s", "thr.mzz2.wz60", "cm_q3", "b", -14.0, "rad-2")])]
    return sequences + thresholds


# ----------------------------------------------------------------- registry, labels

def test_registry_names_every_figure():
    assert {k: FIGURES[k] for k in ("fig6", "fig7", "fig8", "fig9", "fig10", "fig11", "fig12",
                                    "hopf")} == {
        "fig6": density_sequence, "fig7": limit_cycle_portrait, "fig8": wind_density_sequences,
        "fig9": wind_sequence, "fig10": static_moment_sequences,
        "fig11": damping_moment_sequences, "fig12": critical_trajectory, "hopf": hopf_analysis}


@pytest.mark.parametrize("units, text", [("kg m-3", "kg m⁻³"), ("m s-1", "m s⁻¹"), ("s-1", "s⁻¹"),
                                         ("rad s-1", "rad s⁻¹"), ("rad-3", "rad⁻³"),
                                         ("deg", "°"), ("1", ""),
                                         ("deg/(m s-1)", "°/(m s⁻¹)")])
def test_unit_text(units, text):
    assert unit_text(units) == text


def test_symbols_and_fixed_conditions():
    assert symbol_tex("w_y2") == "$w_{y2}$" and symbol_tex("ρ") == r"$\rho$"
    assert symbol_tex("m_zz2") == "$m_{zz2}$"
    assert fixed_conditions({"wy2": 60.0, "wz2": 0.0, "cm_alpha3": 0.0}, "cm_alpha3") == \
        "$w_{y2}$ = 60 m s⁻¹"
    assert fixed_conditions({"wy2": 0.0, "wz2": 0.0, "cm_alpha3": 30.0}, "wz2") == \
        "$m_{z2}$ = 30 rad⁻³"
    assert fixed_conditions({"wy2": 0.0, "wz2": 0.0}, "density") == "no wind"


# ----------------------------------------------------------------- Fig. 6, 8, 9

def test_fig6_marks_transition_hopf_point_and_paper(tmp_path, drawn):
    base = tmp_path / "fig6"
    density_sequence([sequence_dataset(), hopf_dataset()], base)
    assert_png_svg(base)
    (ax,) = visible_axes(drawn[0])
    lines = vertical_lines(ax)
    hopf = [x for label, x in lines.items() if label.startswith("Hopf point")]
    assert hopf == [pytest.approx(0.42)]
    assert lines["paper's value"] == 0.5
    note = note_text(ax)
    assert f"not settled → settled at {with_unit('0.4995', 'kg m-3')}" in note   # refined
    assert f"Hopf point ρ = {with_unit('0.42', 'kg m-3')}, subcritical" in note
    assert f"paper: Hopf point at ρ ≈ {with_unit('0.5', 'kg m-3')}" in note


def test_fig6_without_hopf_datasets_or_optional_variables(tmp_path, drawn):
    ds = sequence_dataset().drop_vars(["section", "amplitude", "t_diverged", "transition_lower",
                                       "transition_upper", "transition_from", "transition_to"])
    density_sequence([ds], tmp_path / "fig6")
    assert_png_svg(tmp_path / "fig6")
    assert len(visible_axes(drawn[0])) == 1


def test_fig8_one_row_per_wind_in_wind_order(tmp_path, drawn):
    base = tmp_path / "fig8"
    wind_density_sequences(fig8_inputs(), base)
    assert_png_svg(base)
    axes = visible_axes(drawn[0])
    assert len(axes) == 3
    assert [ax.get_title() for ax in axes] == ["FP1, no wind, linear aerodynamics",
                                               "FP1, $w_{y2}$ = 20 m s⁻¹, linear aerodynamics",
                                               "FP1, $w_{y2}$ = 40 m s⁻¹, linear aerodynamics"]
    assert "Hopf point from the eigenvalues (hopf study)" in vertical_lines(axes[0])
    assert "Hopf point ρ = " in note_text(axes[0])
    assert "no Hopf point on the equilibrium branch" in note_text(axes[1])   # NaN density
    assert "Hopf point from the eigenvalues (hopf study)" not in vertical_lines(axes[1])


def test_hopf_datasets_are_matched_by_case():
    hopf = [hopf_dataset(), hopf_dataset("fp1_rho_wy20"), hopf_dataset("fp1_rho_wy40")]
    seq = sequence_dataset("fp1_rho_wy20", fixed={"wy2": 20.0})
    assert match_hopf(seq, hopf).attrs["case"] == "fp1_rho_wy20"
    calm = sequence_dataset("another_case")                     # same feature point and wind
    assert match_hopf(calm, hopf).attrs["case"] == "fp1_rho"
    assert match_hopf(sequence_dataset("x", fixed={"wy2": 10.0}), hopf) is None


def test_fig9_sequence_without_any_transition(tmp_path, drawn):
    ds = sequence_dataset("fp1_wy_linear", parameter="wy2", symbol="w_y2", units="m s-1",
                          start=0, stop=60, kind="none", figure="fig9")
    assert ds.sizes["transition"] == 0
    wind_sequence([ds], tmp_path / "fig9")
    assert_png_svg(tmp_path / "fig9")
    (ax,) = visible_axes(drawn[0])
    assert "no change of class over the sweep" in note_text(ax)
    assert ax.get_xlabel() == f"vertical wind speed $w_{{y2}}$ [{unit_text('m s-1')}]"
    assert ax.get_ylabel() == rf"sampled pitch angle of attack $\delta_1$ [{unit_text('deg')}]"


# ----------------------------------------------------------------- Fig. 10, 11

def test_fig10_four_panels_with_thresholds(tmp_path, drawn):
    base = tmp_path / "fig10"
    sequences = fig10_sequences()
    static_moment_sequences(list(reversed(sequences)) + fig10_thresholds(), base)
    assert_png_svg(base)
    axes = visible_axes(drawn[0])
    assert len(axes) == 4
    assert [ax.get_title(loc="left") for ax in axes] == ["(a)", "(b)", "(c)", "(d)"]
    expected = {"(a)": (22.9, 22.78), "(b)": (18.5, 18.66), "(c)": (51.0, 51.53),
                "(d)": (44.1, 44.77)}
    for ax in axes:
        lines = vertical_lines(ax)
        critical = [x for label, x in lines.items() if label.startswith("critical")]
        paper = [x for label, x in lines.items() if label.startswith("paper")]
        mine, theirs = expected[ax.get_title(loc="left")]
        assert critical == [pytest.approx(mine)] and paper == [pytest.approx(theirs)]
    assert "rad⁻³" in axes[0].get_xlabel() and "[m s⁻¹]" in axes[2].get_xlabel()


def test_threshold_variants_are_matched_by_panel_and_parameter():
    seq_a, seq_b, seq_c, _ = fig10_sequences()
    thresholds = fig10_thresholds()
    assert [ds["claim_id"].values[i] for ds, i in panel_thresholds(seq_a, thresholds)] == \
        ["thr.mz2.wy60"]
    assert [ds["claim_id"].values[i] for ds, i in panel_thresholds(seq_c, thresholds)] == \
        ["thr.wy.mz2_30"]
    wrong = seq_b.assign_attrs(parameter="wy2")
    assert panel_thresholds(wrong, thresholds) == []


def test_fig11_missing_panels_and_threshold_without_sequence(tmp_path, drawn):
    base = tmp_path / "fig11"
    damping_moment_sequences(fig11_inputs(), base)
    assert_png_svg(base)
    axes = visible_axes(drawn[0])
    assert [ax.get_title(loc="left") for ax in axes] == ["(a)", "(d)"]
    critical = [x for label, x in vertical_lines(axes[0]).items() if label.startswith("critical")]
    assert critical == [pytest.approx(-22.3)]
    assert not [label for label in vertical_lines(axes[1]) if label.startswith("critical")]


def test_marks_outside_the_sweep_keep_the_axis_and_say_so(tmp_path, drawn):
    sequences = fig10_sequences()[:1]
    threshold = threshold_dataset(variants=[("w_y2 = 60 m/s", "thr.mz2.wy60", "cm_alpha3", "a",
                                             48.0, "rad-3")])
    static_moment_sequences(sequences + [threshold], tmp_path / "fig10")
    (ax,) = visible_axes(drawn[0])
    assert ax.get_xlim()[1] < 31.0
    assert any(line.startswith("critical") and line.endswith(", off the axis")
               for line in note_text(ax).splitlines())


def test_sequences_survive_all_nan_and_empty_inputs(tmp_path, drawn):
    ds = sequence_dataset("fp2_mz2_wy60", parameter="cm_alpha3", symbol="m_z2", units="rad-3",
                          start=0, stop=30, critical=10, kind="diverge", panel="a",
                          figure="fig10", fp="FP2")
    ds["projection"][:] = np.nan
    ds["section"][:] = np.nan
    ds["status"][:] = 2
    empty = ds.isel(transition=slice(0, 0))
    threshold = threshold_dataset()
    threshold["critical"][:] = np.nan
    threshold["critical_by_sign"][:] = np.nan
    static_moment_sequences([empty, threshold], tmp_path / "nan")
    assert_png_svg(tmp_path / "nan")
    assert "no critical $m_{z2}$ in the bracket" in note_text(visible_axes(drawn[0])[0])


@pytest.mark.parametrize("func", [density_sequence, static_moment_sequences])
def test_sequence_figures_refuse_bad_input(tmp_path, func):
    with pytest.raises(ValueError, match="no projection-sequence dataset"):
        func([hopf_dataset()], tmp_path / "x")
    with pytest.raises(ValueError, match=r"dataset 0 \(case fp1_rho\) lacks status"):
        func([sequence_dataset().drop_vars("status")], tmp_path / "x")
    with pytest.raises(ValueError, match="dataset 0 is neither"):
        func([critical_dataset()], tmp_path / "x")
    assert not list(tmp_path.iterdir())


# ----------------------------------------------------------------- Fig. 7, Hopf analysis

def test_fig7_three_panels_from_the_portrait_dataset(tmp_path, drawn):
    base = tmp_path / "fig7"
    limit_cycle_portrait([hopf_dataset("fp1_rho_wy20", portrait=False), hopf_dataset()], base)
    assert_png_svg(base)
    axes = visible_axes(drawn[0])
    assert len(axes) == 3
    note = note_text(axes[0])
    assert f"7-s window after the transient: {with_unit('0.3', 'deg')}" in note
    assert f"paper (Fig. 7): {with_unit('1.6', 'deg')}" in note
    assert axes[2].get_xlabel() == "time [s]"


def test_fig7_without_long_run_or_rates(tmp_path, drawn):
    ds = hopf_dataset().drop_vars(["long_delta1", "long_time", "portrait_omega_eta",
                                   "amplitude_long"])
    limit_cycle_portrait([ds], tmp_path / "fig7")
    assert len(visible_axes(drawn[0])) == 1


def test_fig7_needs_a_portrait(tmp_path):
    with pytest.raises(ValueError, match="none of the 1 datasets has a portrait"):
        limit_cycle_portrait([hopf_dataset(portrait=False)], tmp_path / "x")


def test_hopf_analysis_two_panels_with_folds_and_missing_hopf_point(tmp_path, drawn):
    base = tmp_path / "hopf"
    hopf_analysis([hopf_dataset(), hopf_dataset("fp1_rho_wy20", hopf_density=np.nan,
                                                portrait=False, cycles=False)], base)
    assert_png_svg(base)
    fig = drawn[0]
    eig, amp = visible_axes(fig)
    assert eig.get_xlabel() == amp.get_xlabel() == \
        rf"air density $\rho$ [{unit_text('kg m-3')}]"
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(t.startswith(f"no wind: Hopf point ρ = {with_unit('0.42', 'kg m-3')}")
               and "subcritical" in t for t in texts)
    assert f"$w_{{y2}}$ = {with_unit('20', 'm s-1')}: no Hopf point; no cycle branch" in texts
    folds = [line for line in amp.get_lines() if line.get_marker() == "p"]
    assert sum(len(line.get_xdata()) for line in folds) == 1


def test_hopf_analysis_refuses_eigenvalues_not_over_density(tmp_path):
    ds = hopf_dataset().rename({"density": "rho"})
    with pytest.raises(ValueError, match="lacks density"):
        hopf_analysis([ds], tmp_path / "x")


# ----------------------------------------------------------------- Fig. 12

@pytest.mark.parametrize("diverge", [False, True])
def test_fig12_phase_and_total_angle_with_delta_c_and_delta_m(tmp_path, drawn, diverge):
    base = tmp_path / "fig12"
    ds = critical_dataset(diverge=diverge)
    critical_trajectory([ds], base)
    assert_png_svg(base)
    phase, total = visible_axes(drawn[0])
    levels = {line.get_label(): float(line.get_ydata()[0]) for line in total.get_lines()
              if line.get_label().startswith(r"$\delta")}
    assert levels[DELTA_C_LABEL] == pytest.approx(25.6)
    assert levels[DELTA_M_LABEL] == pytest.approx(float(ds["delta_m"]))
    assert rf"$\delta_c$ = {with_unit('25.6', 'deg')} (paper {with_unit('25.6', 'deg')})" \
        in note_text(total)
    assert phase.get_title() == f"FP2, $m_{{z2}}$ = 22.7 {unit_text('rad-3')}, " \
                                f"$w_{{y2}}$ = 60 {unit_text('m s-1')}"


def test_fig12_second_row_for_the_run_below_the_model_threshold(tmp_path, drawn):
    critical_trajectory([critical_dataset(diverge=True, near=True)], tmp_path / "fig12")
    axes = visible_axes(drawn[0])
    assert len(axes) == 4
    assert [ax.get_title(loc="left") for ax in axes] == ["(a)", "(b)", "(c)", "(d)"]
    assert axes[2].get_title() == (f"FP2, $m_{{z2}}$ = 21.5 {unit_text('rad-3')}, "
                                   f"$w_{{y2}}$ = 60 {unit_text('m s-1')}\n"
                                   "(just below this model's threshold)")
    values = note_text(axes[3]).splitlines()
    assert rf"$\delta_c$ = {with_unit('26.2', 'deg')}" in values   # no paper value beside it


def test_fig12_refuses_missing_total_angle(tmp_path):
    with pytest.raises(ValueError, match="dataset 0 lacks total_aoa"):
        critical_trajectory([critical_dataset().drop_vars("total_aoa")], tmp_path / "x")


# ----------------------------------------------------------------- through NetCDF and the CLI

def test_cli_draws_fig10_from_netcdf_files(tmp_path):
    paths = []
    for k, ds in enumerate(fig10_sequences() + fig10_thresholds()):
        path = tmp_path / f"in{k}.nc"
        write_dataset(ds, path, title="synthetic", config_sha256="0" * 64)
        paths.append(str(path))
    base = tmp_path / "out" / "fig10"
    assert main(["-q", "figure", "fig10", "--out", str(base), *paths]) == 0
    assert_png_svg(base)


# ----------------------------------------------------------------- solver failures

FAILED_MARK = "solver failure, neither bounded nor divergent (mark at top)"


def labelled_lines(ax) -> dict:
    return {line.get_label(): line for line in ax.get_lines()}


def test_failed_values_get_their_own_mark_and_legend_entry_only_when_present(tmp_path, drawn):
    ds = sequence_dataset(failed=(0.3, 0.9))
    failed = ds["value"].values[ds["status"].values == 3]
    assert failed.size == 2
    density_sequence([ds, hopf_dataset()], tmp_path / "fig6")
    assert_png_svg(tmp_path / "fig6")
    density_sequence([sequence_dataset()], tmp_path / "clean")
    (ax,), (clean,) = visible_axes(drawn[0]), visible_axes(drawn[1])
    lines = labelled_lines(ax)
    mark = lines[FAILED_MARK]
    assert mark.get_marker() == "X"
    np.testing.assert_array_equal(np.sort(mark.get_xdata()), np.sort(failed))
    assert "diverged (mark at top)" not in lines        # this sequence diverges nowhere
    cloud = lines["failed: samples before the solver stopped"]
    assert set(np.unique(cloud.get_xdata())) == set(failed)
    legend = legend_texts(drawn[0])
    assert FAILED_MARK in legend and "failed: samples before the solver stopped" in legend
    legend = legend_texts(drawn[1])
    assert FAILED_MARK not in labelled_lines(clean) and not any("solver" in t for t in legend)


def test_grid_shares_the_failure_mark_and_names_a_threshold_lost_to_it(tmp_path, drawn):
    a, b, c, d = fig10_sequences()
    a = sequence_dataset("fp2_mz2_wy60", parameter="cm_alpha3", symbol="m_z2", units="rad-3",
                         start=0, stop=30, critical=22.8, panel="a", fixed={"wy2": 60.0},
                         fp="FP2", figure="fig10", kind="diverge", failed=(26.0,))
    thresholds = [threshold_dataset(lost=(1,)), fig10_thresholds()[1]]
    static_moment_sequences([a, b, c, d] + thresholds, tmp_path / "fig10")
    fig = drawn[0]
    shared = [t.get_text() for t in fig.legends[0].get_texts()]
    assert FAILED_MARK in shared and "diverged (mark at top)" in shared
    panel_b = visible_axes(fig)[1]
    assert "no critical $m_{z2}$: lost to a solver failure" in note_text(panel_b)
    assert "no critical $m_{z2}$ in the bracket" not in note_text(panel_b)


def test_fig12_marks_how_the_run_stopped(tmp_path, drawn):
    critical_trajectory([critical_dataset(failed=True)], tmp_path / "failed")
    critical_trajectory([critical_dataset(diverge=True)], tmp_path / "diverged")
    ends = [{line.get_label(): line.get_marker() for line in visible_axes(fig)[0].get_lines()
             if line.get_label().startswith("last point")} for fig in drawn]
    assert ends == [{"last point before the solver failed (neither bounded nor divergent)": "s"},
                    {"last point before divergence": "x"}]
