"""Joining study outputs into the panels of the projection-sequence figures: small
hand-made Datasets in the studies' layout (projection sequence, hopf analysis, threshold
set), the panel data asserted value by value, and the input errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from dualspin.figures.inputs import input_error, require_variables
from dualspin.figures.labels import paper_value, unit_text
from dualspin.figures.quantity import with_unit
from dualspin.figures.sequence_marks import (PAPER_HOPF_CLAIM, critical_value, finite, hopf_marks,
                                             match_hopf, panel_thresholds)
from dualspin.figures.sequence_panels import (ClassChange, class_labels, panels_by_letter,
                                              panels_by_wind, panels_in_order, sequence_panel,
                                              split_inputs)
from dualspin.figures.stability import growth_rate, sign_change, stable_intervals
from dualspin.io import InputError
from dualspin.sources import source_closure
from test_imports import _fresh

NAN = math.nan
STATUS = {"units": "1", "long_name": "class of the motion",
          "flag_values": np.array([0, 1, 2, 3], np.int8),
          "flag_meanings": "settled oscillating diverged failed", "status_of": "trajectory"}
SEARCH = {"units": "1", "long_name": "outcome of the search",
          "flag_values": np.array([0, 1, 2], np.int8),
          "flag_meanings": "bracketed no_change failed", "status_of": "threshold"}


def sequence(case="fp2_mz2_wy60", *, panel="a", parameter="cm_alpha3", fixed=None,
             feature_point="FP2") -> xr.Dataset:
    """Five values of m_z2 [rad⁻³], three samples each: 0 and 5 not settled, 10 settled,
    15 diverged after one sample, 20 failed after two; brackets at 7.4–7.6 (not settled
    -> settled), 12–13 (settled -> diverged), one unrefined (NaN) and 17–18."""
    fixed = {"wy2": 60.0, "wz2": 0.0, "cm_alpha3": 0.0, "cm_q3": 0.0, **(fixed or {})}
    fixed[parameter] = NAN
    projection = [[-2.0, -1.0, 0.5], [-1.5, -1.2, -1.1], [-0.3, -0.3, -0.3],
                  [1.0, NAN, NAN], [0.4, 0.6, NAN]]
    section = [[-1.0, NAN], [NAN, NAN], [NAN, NAN], [2.0, NAN], [NAN, NAN]]
    deg = {"units": "degree", "long_name": "delta1 sampled after the transient"}
    return xr.Dataset(
        {"projection": (("value", "sample"), np.array(projection), deg),
         "section": (("value", "crossing"), np.array(section), deg),
         "status": ("value", np.array([1, 1, 0, 2, 3], np.int8), STATUS),
         "transition_lower": ("transition", [7.4, 12.0, NAN, 17.0], {"units": "rad-3"}),
         "transition_upper": ("transition", [7.6, 13.0, NAN, 18.0], {"units": "rad-3"}),
         "transition_from": ("transition", np.array([1, 0, 0, 2], np.int8), {"units": "1"}),
         "transition_to": ("transition", np.array([0, 2, 2, 3], np.int8), {"units": "1"})},
        coords={"value": ("value", [0.0, 5.0, 10.0, 15.0, 20.0],
                          {"units": "rad-3", "long_name": "cubic static-moment coefficient"}),
                "sample_time": ("sample", [3.5, 5.25, 7.0],
                                {"units": "s since 2000-01-01 00:00:00"})},
        attrs={"parameter": parameter, "parameter_symbol": "m_z2", "component": "delta1",
               "feature_point": feature_point, "case": case, "figure": "fig10",
               "panel": panel, **fixed, "settle_tolerance_deg": 0.01})


def hopf_analysis(case="fp1_rho", *, hopf_density=0.6, **attrs) -> xr.Dataset:
    """Re λ of two modes at ρ = 1.2, 0.8, 0.4, 0.1 kg m⁻³: mode 1 is 0.5 (ρ − 0.6) s⁻¹,
    mode 2 stays at −1 s⁻¹, so the equilibrium is stable for ρ < 0.6 kg m⁻³."""
    rho = np.array([1.2, 0.8, 0.4, 0.1])
    real = np.stack([0.5 * (rho - 0.6), np.full(4, -1.0)], axis=1)
    return xr.Dataset(
        {"eig_real": (("density", "mode"), real, {"units": "s-1"}),
         "hopf_density": ((), hopf_density, {"units": "kg m-3"})},
        coords={"density": ("density", rho, {"units": "kg m-3"}), "mode": [1, 2]},
        attrs={"case": case, "feature_point": "FP1", "criticality": "subcritical", **attrs})


def threshold_set() -> xr.Dataset:
    """Panel a: m_z2 critical at 12.5 rad⁻³ (bracket 12.45–12.55, 28 s, three sign patterns
    found, one not); panel b: lost to a solver failure; panel c: a wind speed."""
    return xr.Dataset(
        {"critical": ("variant", [12.5, NAN, 51.0], {"units": "rad-3"}),
         "critical_lower": ("variant", [12.45, NAN, 50.9], {"units": "rad-3"}),
         "critical_upper": ("variant", [12.55, NAN, 51.1], {"units": "rad-3"}),
         "end_time": ("variant", [28.0, 7.0, 14.0], {"units": "s"}),
         "critical_by_sign": (("variant", "sign"),
                              [[12.1, 12.5, NAN, 13.0], [NAN] * 4, [51.0] * 4]),
         "critical_status": ("variant", np.array([0, 2, 0], np.int8), SEARCH)},
        coords={"claim_id": ("variant", ["thr.mz2.wy60", "thr.mz2.wz60", "thr.wy.mz2_30"]),
                "swept": ("variant", ["cm_alpha3", "cm_alpha3", "wy2"]),
                "panel": ("variant", ["a", "b", "c"])},
        attrs={"case": "mz2_wind60", "feature_point": "FP2"})


# ----------------------------------------------------------------- one panel

def test_a_sequence_becomes_its_samples_by_class_with_units():
    panel = sequence_panel(sequence())
    assert (panel.parameter, panel.parameter_name, panel.symbol, panel.units, panel.span) == \
        ("cm_alpha3", "cubic static-moment coefficient", "$m_{z2}$", "rad-3", (0.0, 20.0))
    assert (panel.component_name, panel.component_symbol, panel.sample_units) == \
        ("pitch angle of attack", r"$\delta_1$", "degree")
    assert panel.panel == "a"
    assert panel.conditions == f"FP2, $w_{{y2}}$ = 60 {unit_text('m s-1')}"
    classes = {c.name: c for c in panel.classes}
    assert [c.name for c in panel.classes] == ["settled", "oscillating", "diverged", "failed"]
    np.testing.assert_array_equal(classes["oscillating"].points.value, [0, 0, 0, 5, 5, 5])
    np.testing.assert_array_equal(classes["oscillating"].points.sample,
                                  [-2.0, -1.0, 0.5, -1.5, -1.2, -1.1])
    np.testing.assert_array_equal(classes["diverged"].points.value, [15.0])   # NaN dropped
    np.testing.assert_array_equal(classes["failed"].points.sample, [0.4, 0.6])
    assert {k: v.tolist() for k, v in panel.stopped.items()} == {"diverged": [15.0],
                                                                 "failed": [20.0]}
    assert panel.section.value.tolist() == [0.0, 15.0]
    assert panel.section.sample.tolist() == [-1.0, 2.0]
    assert panel.sample_count == 12
    shown = panel.axis_samples[np.isfinite(panel.axis_samples)]
    assert sorted(shown) == sorted([-2.0, -1.0, 0.5, -1.5, -1.2, -1.1, -0.3, -0.3, -0.3, 1.0,
                                    0.4, 0.6, -1.0, 2.0])
    assert panel.hopf is None and panel.critical == ()


def test_class_changes_keep_their_refined_brackets_and_skip_unrefined_ones():
    changes = sequence_panel(sequence()).changes
    assert changes == (ClassChange(7.4, 7.6, "oscillating", "settled"),
                       ClassChange(12.0, 13.0, "settled", "diverged"),
                       ClassChange(17.0, 18.0, "diverged", "failed"))
    assert changes[0].centre == pytest.approx(7.5)
    no_ends = sequence().drop_vars(["transition_from", "transition_to"])
    assert [(c.before, c.after) for c in sequence_panel(no_ends).changes] == [(None, None)] * 3
    assert sequence_panel(sequence().drop_vars(["transition_lower"])).changes is None
    assert sequence_panel(sequence().isel(transition=slice(0, 0))).changes == ()


def test_class_labels_say_the_window_and_the_settle_tolerance():
    labels = class_labels(sequence())
    window = f"t = 3.5–{with_unit('7', 's')}"
    assert labels["settled"] == \
        rf"settled in the window {window}: half-range of $\delta_1$ ≤ {with_unit('0.01', 'degree')}"
    assert labels["oscillating"].startswith(f"not settled in the window {window}: half-range")
    bare = sequence().drop_vars("sample_time")
    bare.attrs.pop("settle_tolerance_deg")
    assert class_labels(bare)["settled"] == "settled in the sampling window"
    bare.attrs.update(transient=3.5, duration=7.0)
    assert class_labels(bare)["oscillating"] == f"not settled in the window {window}"


def test_linear_aerodynamics_is_named_when_both_cubic_coefficients_are_zero():
    ds = sequence(parameter="wy2", fixed={"wy2": 0.0})
    ds["value"].attrs["units"] = "m s-1"
    panel = sequence_panel(ds)
    assert panel.conditions == "FP2, linear aerodynamics"      # the wind is swept
    assert panel.parameter_name == "vertical wind speed" and panel.units == "m s-1"


# ----------------------------------------------------------------- marks of other studies

def test_hopf_marks_give_the_stable_densities_and_the_hopf_point():
    marks = sequence_panel(sequence(), hopf=hopf_analysis(), mark_hopf=True).hopf
    assert marks.analysed and marks.criticality == "subcritical"
    assert marks.stable == (pytest.approx((0.1, 0.6)),)
    assert marks.density == 0.6 and marks.units == "kg m-3"
    paper = paper_value(PAPER_HOPF_CLAIM)
    assert marks.paper == paper and math.isfinite(paper)
    missing = hopf_marks(None)
    assert not missing.analysed and missing.stable == () and math.isnan(missing.density)
    assert missing.paper == paper
    no_point = hopf_marks(hopf_analysis(hopf_density=NAN).drop_vars("eig_real"))
    assert no_point.analysed and no_point.stable == () and math.isnan(no_point.density)


def test_hopf_analyses_are_matched_by_case_then_by_feature_point_and_wind():
    calm, windy = hopf_analysis(), hopf_analysis("fp1_rho_wy20", wy2=20.0)
    seq = sequence("fp1_rho", feature_point="FP1", fixed={"wy2": 0.0})
    assert match_hopf(seq, [windy, calm]) is calm
    other = sequence("another", feature_point="FP1", fixed={"wy2": 20.0})
    assert match_hopf(other, [calm, windy]) is windy
    assert match_hopf(sequence("x", feature_point="FP1", fixed={"wy2": 10.0}),
                      [calm, windy]) is None


def test_critical_values_keep_bracket_sign_range_end_time_and_paper():
    thresholds = threshold_set()
    assert panel_thresholds(sequence(panel="a"), [thresholds]) == [(thresholds, 0)]
    assert panel_thresholds(sequence(panel="c"), [thresholds]) == []   # c sweeps w_y2
    found = critical_value(thresholds, 0)
    assert (found.value, found.bracket, found.end_time, found.end_time_units, found.lost) == \
        (12.5, (12.45, 12.55), 28.0, "s", False)
    assert found.by_sign.tolist() == [12.1, 12.5, 13.0] and found.sign_range == (12.1, 13.0)
    assert found.paper == paper_value("thr.mz2.wy60")
    lost = critical_value(thresholds, 1)
    assert lost.lost and math.isnan(lost.value) and lost.bracket is None
    assert lost.sign_range is None and lost.by_sign.size == 0
    assert critical_value(thresholds, 2).sign_range is None              # all patterns equal
    bare = critical_value(thresholds[["critical"]].drop_vars(["claim_id", "swept", "panel"]), 0)
    assert bare.bracket is None and math.isnan(bare.end_time) and not bare.lost
    assert math.isnan(bare.paper) and bare.by_sign.size == 0


def test_finite_turns_what_is_not_a_finite_number_into_nan():
    assert finite("2.5") == 2.5 and finite(np.float32(1.0)) == 1.0
    assert all(math.isnan(finite(v)) for v in (None, "x", np.inf, NAN))


# ----------------------------------------------------------------- figures' panels

def test_grid_panels_are_ordered_by_letter_with_their_thresholds():
    d, a = sequence("fp2_wz", panel="d"), sequence("fp2_wy", panel="a")
    unlabelled = sequence("fp2_free", panel="")
    panels = panels_by_letter([unlabelled, d, threshold_set(), a], "static_moment_sequences")
    assert [p.panel for p in panels] == ["a", "d", ""]
    assert [c.value for c in panels[0].critical] == [12.5]
    assert panels[1].critical == () and panels[2].critical == ()
    assert all(p.hopf is None for p in panels)


def test_a_panel_letter_without_a_sequence_is_left_out_with_its_thresholds():
    panels = panels_by_letter([sequence(panel="b"), threshold_set()], "static_moment_sequences")
    assert [p.panel for p in panels] == ["b"]
    assert [c.lost for c in panels[0].critical] == [True]      # a and c have no sequence


def test_rows_are_ordered_by_wind_and_carry_their_hopf_marks():
    sequences = [sequence(f"fp1_rho_wy{w}", feature_point="FP1", fixed={"wy2": float(w)})
                 for w in (40, 0, 20)]
    hopf = [hopf_analysis("fp1_rho_wy20", hopf_density=0.5), hopf_analysis("fp1_rho_wy0")]
    panels = panels_by_wind(sequences + hopf, "wind_density_sequences")
    assert [p.conditions for p in panels] == [
        "FP1, no wind", f"FP1, $w_{{y2}}$ = 20 {unit_text('m s-1')}",
        f"FP1, $w_{{y2}}$ = 40 {unit_text('m s-1')}"]
    assert [p.hopf.density if p.hopf.analysed else None for p in panels] == [0.6, 0.5, None]


def test_panels_in_order_mark_hopf_only_when_asked():
    inputs = [sequence("b", panel=""), sequence("a", panel=""), hopf_analysis("a")]
    marked = panels_in_order(inputs, "density_sequence", mark_hopf=True)
    assert [p.hopf.analysed for p in marked] == [False, True]
    assert all(p.hopf is None for p in panels_in_order(inputs, "wind_sequence",
                                                       mark_hopf=False))


# ----------------------------------------------------------------- input errors

def test_inputs_are_sorted_by_what_they_hold():
    seq, hopf, thresholds = sequence(), hopf_analysis(), threshold_set()
    assert split_inputs([thresholds, hopf, seq], "fig") == ([seq], [hopf], [thresholds])


@pytest.mark.parametrize("edit, message", [
    (lambda ds: ds.drop_vars("status"), r"fig: dataset 0 \(case fp2_mz2_wy60\) lacks status"),
    (lambda ds: ds.drop_vars(["status", "value"]),
     r"dataset 0 \(case fp2_mz2_wy60\) lacks value, status"),
    (lambda ds: ds.drop_attrs(), r"dataset 0 \(case \?\) lacks attribute parameter"),
])
def test_a_sequence_lacking_a_variable_is_named(edit, message):
    with pytest.raises(InputError, match=message):
        panels_by_letter([edit(sequence()), threshold_set()], "fig")


def test_inputs_of_no_known_kind_or_without_a_sequence_are_refused():
    with pytest.raises(InputError, match="fig: dataset 1 is neither a projection sequence"):
        split_inputs([sequence(), threshold_set().drop_vars("critical")], "fig")
    with pytest.raises(InputError, match="no projection-sequence dataset given"):
        panels_by_letter([threshold_set(), hopf_analysis()], "fig")
    with pytest.raises(InputError, match="no projection-sequence dataset given"):
        panels_in_order([], "fig", mark_hopf=True)


def test_input_errors_open_with_the_file_they_came_from():
    ds = sequence().drop_vars("projection")
    ds.encoding["source"] = "results/projection_sequence/fp2_mz2_wy60.nc"
    with pytest.raises(InputError, match=r"^results/projection_sequence/fp2_mz2_wy60\.nc: "
                                         r"fig10: sequence lacks projection, attribute panel2$"):
        require_variables(ds, ("projection", "status", "attrs:panel", "attrs:panel2"), "fig10",
                          "sequence")
    require_variables(ds, ("status", "attrs:panel"), "fig10", "sequence")      # all there
    assert str(input_error("fig10", "no datasets given", ds)) == \
        "results/projection_sequence/fp2_mz2_wy60.nc: fig10: no datasets given"
    assert str(input_error("fig10", "no datasets given")) == "fig10: no datasets given"


# ----------------------------------------------------------------- stability

def test_growth_rate_and_stable_intervals_of_the_equilibrium():
    ds = hopf_analysis()
    np.testing.assert_allclose(growth_rate(ds), [0.3, 0.1, -0.1, -0.25])
    x, g = np.array([0.4, 0.8]), np.array([-0.1, 0.1])
    assert sign_change(x, g, 1) == pytest.approx(0.6)
    assert stable_intervals(ds["density"].values, growth_rate(ds)) == [pytest.approx((0.1, 0.6))]
    ds["eig_real"][1, :] = np.nan                     # no equilibrium found at 0.8 kg m⁻³
    assert np.isnan(growth_rate(ds)[1])


# ----------------------------------------------------------------- no Matplotlib

def test_joining_and_notes_import_no_matplotlib_and_the_figures_digest_them():
    modules = ["dualspin.figures.sequence_panels", "dualspin.figures.sequence_marks",
               "dualspin.figures.sequence_notes", "dualspin.figures.stability",
               "dualspin.figures.inputs"]
    out = _fresh(f"import importlib\nfor m in {modules!r}: importlib.import_module(m)\n"
                 "result = None")
    assert "matplotlib" not in out["heavy"]
    # The drawing module's code digest, which reruns a figure job, covers them all.
    assert set(modules) <= set(source_closure("dualspin.figures.sequences"))
