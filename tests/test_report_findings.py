"""The report's reading of the results, apart from its HTML: values with their units or
the reason they are missing, claims counted per verdict and per paper section, solver
failures, what the sequences, thresholds, critical trajectory, Hopf analysis and
calibration show, the configuration's blocks and the run's provenance; each on small
hand-made outputs and claim rows, the wording and numbers asserted."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from dualspin.model import FIELD_SPECS
from dualspin.report.calibration_findings import (calibration_outputs, fit_settings,
                                                  fitted_parameters, identifiability_checks,
                                                  residual_summary, residuals)
from dualspin.report.content import FigureInfo
from dualspin.report.findings import (critical_findings, figure_claims, figure_findings,
                                      figure_reading, sequence_findings, threshold_findings)
from dualspin.report.hopf_findings import (case_label, hopf_claims, hopf_header, hopf_rows,
                                           hopf_sentences, long_run_reading)
from dualspin.report.inputs import DatasetEntry, ReportInputs
from dualspin.report.parameter_blocks import configured_value, parameter_blocks
from dualspin.report.run_provenance import distinct, run_provenance, wall_time_text
from dualspin.report.tallies import (NOT_IN_PAPER, claim_groups, section_number,
                                     verdict_counts, verdict_tally)
from dualspin.report.trajectories import solver_failures, trajectory_counts
from dualspin.report.values import angle_text, plain_symbol, quantity_name, read_value, strings

FLAGS = {"flag_values": [0, 1, 2, 3], "flag_meanings": "settled oscillating diverged failed",
         "status_of": "trajectory"}
FAILED_NOTE = "failed (the solver could not finish them: neither bounded nor divergent)"


def claim_rows(*rows) -> pd.DataFrame:
    """A reproduction table of (claim, section, verdict, note, expect) rows."""
    return pd.DataFrame(rows, columns=["claim", "section", "verdict", "note", "expect"])


# ----------------------------------------------------------------- values

def test_a_value_reads_with_its_unit_or_the_reason_it_is_missing():
    ds = xr.Dataset({"rho": ((), 0.42131, {"units": "kg m-3"}),
                     "lost": ("k", [1.0, np.nan], {"units": "deg", "reason": ""}),
                     "lost_reason": ("k", np.array(["", "branch lost at a fold"], dtype=object)),
                     "pair": ("k", [1.0, 2.0], {"units": "s-1"})})
    assert read_value(ds, "rho").text() == "0.4213 kg m⁻³"
    assert read_value(ds, "rho").text(2) == "0.42 kg m⁻³"
    assert read_value(ds, "lost", {"k": 0}).text() == "1°"
    missing = read_value(ds, "lost", {"k": 1})
    assert not missing.found and missing.present and missing.why == "branch lost at a fold"
    assert missing.text() == "no value: branch lost at a fold"
    assert read_value(ds, "pair").text() == "no value"          # not one number
    absent = read_value(ds, "nothing")
    assert not absent.present and absent.text() == "—" and absent.missing_text() == "no value"


def test_angles_symbols_quantities_and_strings_as_the_report_writes_them():
    assert angle_text(25.6) == "25.6°" and angle_text(math.nan) == "—"
    assert angle_text(0.123456, 3) == "0.123°"
    assert plain_symbol("$w_{y2}$") == "w_y2" and plain_symbol("$\\rho$") == "ρ"
    assert plain_symbol("$\\delta_{m}$") == "δ_m"
    assert quantity_name("mass") == FIELD_SPECS["mass"].long_name != "mass"
    assert quantity_name("divergence_bound") == "divergence bound"
    ds = xr.Dataset(coords={"entry": ["a.re", "a.im"]})
    assert strings(ds, "entry") == ["a.re", "a.im"] and strings(ds, "other") == []


# ----------------------------------------------------------------- tallies

def test_verdicts_are_counted_the_four_known_first_and_tallied_most_frequent_first():
    table = claim_rows(("a", "", "pending", "", ""), ("b", "", "reproduced", "", ""),
                       ("c", "", "odd", "", ""), ("d", "", "reproduced", "", ""))
    assert verdict_counts(table) == {"reproduced": 2, "deviates": 0, "recorded": 0,
                                     "pending": 1, "odd": 1}
    assert list(verdict_counts(table)) == ["reproduced", "deviates", "recorded", "pending", "odd"]
    assert verdict_tally(table) == "2 reproduced, 1 pending, 1 odd"
    assert verdict_tally(table.iloc[:0]) == ""


def test_claims_group_by_the_papers_section_in_its_order_unlisted_last():
    table = claim_rows(("x", "4.4.1 Fig. 10", "reproduced", "", ""), ("y", "", "recorded", "", ""),
                       ("z", "4.1 Table 3", "deviates", "", ""), ("w", "4.3 Fig. 6", "pending", "", ""),
                       ("v", "4.1 Fig. 3", "reproduced", "", ""), ("u", "5.2 Fig. 13", "pending", "", ""))
    assert section_number("4.4.1 Fig. 10") == "4.4.1" and section_number("Fig. 10") == ""
    assert section_number("") == ""
    groups = claim_groups(table)
    assert [g.number for g in groups] == ["4.1", "4.3", "4.4.1", "5.2", ""]
    assert [list(g.rows["claim"]) for g in groups] == [["z", "v"], ["w"], ["x"], ["u"], ["y"]]
    assert groups[0].title.startswith("§4.1 ") and groups[2].title.startswith("§4.4.1 ")
    assert groups[3].title == "§5.2" and groups[-1].title == NOT_IN_PAPER


# ----------------------------------------------------------------- solver failures

def status(codes, **extra) -> tuple:
    return ("run", np.asarray(codes, np.int8), {**FLAGS, **extra})


def test_trajectories_are_counted_failed_of_integrated_per_status_variable():
    ds = xr.Dataset({"status": status([0, 3, 3, 2]),
                     "near_status": ("near", np.array([0, 2, 1], np.int8),
                                     {"flag_values": [0, 1, 2],
                                      "flag_meanings": "reached_end not_integrated failed",
                                      "status_of": "trajectory"}),
                     "other": ("run", [1, 2, 3, 4], {"flag_meanings": "a b c d"})})
    assert trajectory_counts(ds) == (3, 6)    # the never-integrated near run left out
    assert trajectory_counts(xr.Dataset({"other": ("run", [1, 2])})) is None


def test_solver_failures_per_study_in_the_pipelines_order():
    def entry(study, case, ds):
        return DatasetEntry(f"results/{study}/{case}.nc", study, case, ds)
    inputs = ReportInputs(claim_rows(), datasets=[
        entry("threshold", "t1", xr.Dataset({"critical": ("variant", [1.0])})),
        entry("projection_sequence", "s1", xr.Dataset({"status": status([0, 3, 1])})),
        entry("projection_sequence", "s2", xr.Dataset({"status": status([1, 1])})),
        entry("projection_sequence", "s3", xr.Dataset()),
        entry("eigenvalues", "e1", xr.Dataset()),
        entry("custom", "c1", xr.Dataset({"status": status([3])}))])
    assert solver_failures(inputs) == (
        "Solver failures (runs the integrator could not finish, for step size underflow or "
        "max_steps; counted apart from divergence, as neither bounded nor divergent motion), "
        "per study: projection_sequence: 1 of 5 trajectories (1 output(s) without a record); "
        "threshold: not recorded; custom: 1 of 1 trajectories.")
    assert solver_failures(ReportInputs(claim_rows())) == ""


# ----------------------------------------------------------------- figures

def sequence_output(transitions=True, meanings=FLAGS["flag_meanings"]) -> xr.Dataset:
    """A density sequence: oscillating below 0.5 kg m⁻³, settled above, the last run diverged."""
    ds = xr.Dataset({"projection": (("value", "sample"), np.zeros((4, 2)), {"units": "deg"}),
                     "status": ("value", np.array([1, 1, 0, 2], np.int8),
                                {**FLAGS, "flag_meanings": meanings,
                                 "flag_values": list(range(len(meanings.split())))})},
                    coords={"value": ("value", [0.3, 0.49, 0.51, 0.7], {"units": "kg m-3"})},
                    attrs={"parameter": "density", "parameter_symbol": "ρ", "figure": "fig6"})
    if transitions:
        ds["transition_lower"] = ("transition", [0.49, 0.51])
        ds["transition_upper"] = ("transition", [0.51, 0.7])
        ds["transition_from"] = ("transition", np.array([1, 0], np.int8))
        ds["transition_to"] = ("transition", np.array([0, 2], np.int8))
    return ds


def test_a_sequence_reads_as_its_class_changes_and_its_runs():
    entry = DatasetEntry("s.nc", "projection_sequence", "fp1_rho", sequence_output())
    assert sequence_findings(entry) == (
        "fp1_rho: oscillating → settled between ρ = 0.49 and 0.51 kg m⁻³; settled → diverged "
        f"between ρ = 0.51 and 0.7 kg m⁻³; 1 of 4 runs diverged, 0 {FAILED_NOTE}.")
    steady = sequence_output(transitions=False, meanings="settled oscillating diverged")
    steady.attrs["parameter_symbol"] = ""
    assert sequence_findings(DatasetEntry("s.nc", "projection_sequence", "fp1", steady)) == (
        "fp1: no change of class for ρ from 0.3 to 0.7 kg m⁻³; 1 of 4 runs diverged.")
    assert sequence_findings(DatasetEntry("s.nc", "projection_sequence", "e", xr.Dataset())) \
        == "e: no values."


def threshold_output() -> xr.Dataset:
    nan = math.nan
    return xr.Dataset(
        {"critical": ("variant", [21.5, nan], {"units": "rad-3"}),
         "critical_reason": ("variant", np.array(["", "checked end: solver failure"], dtype=object)),
         "critical_lower": ("variant", [21.49, nan]), "critical_upper": ("variant", [21.52, nan]),
         "end_time": ("variant", [14.0, 7.0]),
         "critical_by_sign": (("variant", "sign"), [[21.4, 21.6, nan], [nan, nan, nan]]),
         "variant_label": ("variant", ["w_y2 = 60 m/s", "w_z2 = 60 m/s"]),
         "swept": ("variant", ["cm_alpha3", "cm_alpha3"])})


def test_a_threshold_reads_as_its_critical_value_bracket_and_spread_or_why_it_is_missing():
    first, second = threshold_findings(DatasetEntry("t.nc", "threshold", "mz2", threshold_output()))
    assert first == ("w_y2 = 60 m s⁻¹: critical m_z2 = 21.5 rad⁻³ (bracket 21.49 – 21.52, end "
                     "time 14 s); over the 2 sign patterns of the initial state 21.4 – 21.6; 1 of 3 "
                     "sign patterns without a value.")
    assert second == ("w_z2 = 60 m s⁻¹: critical m_z2 not found: checked end: solver failure "
                      "(bracket — – —, end time 7 s); 3 of 3 sign patterns without a value: "
                      "checked end: solver failure.")


def critical_output(**values) -> xr.Dataset:
    data = {"delta_c": 25.0, "delta_m": 20.0, "t_diverged": 3.25, "near_delta_c": 25.1,
            "near_delta_m": 19.0, "near_cm_alpha3": 21.49, **values}
    return xr.Dataset({k: ((), v, {"units": "deg" if k.startswith(("delta", "near_delta"))
                                   else "s" if k.startswith("t_") else "rad-3"})
                       for k, v in data.items()}, attrs={"figure": "fig12"})


def test_the_critical_trajectory_reads_as_its_angles_and_how_the_run_ended():
    entry = DatasetEntry("c.nc", "critical_trajectory", "fp2_mz2", critical_output())
    assert critical_findings(entry) == (
        "fp2_mz2: δc = 25°, δm = 20° (δm/δc = 0.800); the run diverged at t = 3.25 s; just below "
        "this model's own threshold (m_z2 = 21.49): δc = 25.1°, δm = 19°.")
    failed = critical_output(t_diverged=math.nan, near_delta_c=math.nan, near_delta_m=math.nan,
                             t_stop=5.0)
    failed["status"] = ((), np.int8(2), {"flag_values": [0, 1, 2],
                                         "flag_meanings": "reached_end diverged failed"})
    failed["threshold_reason"] = ((), "no threshold: the bracket holds no change")
    assert critical_findings(DatasetEntry("c.nc", "critical_trajectory", "x", failed)) == (
        "x: δc = 25°, δm = 20° (δm/δc = 0.800); the solver could not finish the run (stopped at "
        "t = 5 s); no run just below this model's own threshold: no threshold: the bracket holds "
        "no change.")


def figure_inputs() -> ReportInputs:
    table = claim_rows(("a", "4.3 Fig. 6", "reproduced", "", "reproduce"),
                       ("b", "4.3 Fig. 61", "reproduced", "", "reproduce"),
                       ("c", "", "deviates", "lower by 3 m/s", "deviate"),
                       ("d", "", "reproduced", "", ""),
                       ("e", "4.3 Fig. 6", "reproduced", "", "reproduce"))
    drawn = sequence_output().assign_coords(claim=["c"])
    other = xr.Dataset(coords={"claim": ["d"]}, attrs={"figure": "fig9"})
    return ReportInputs(table, datasets=[DatasetEntry("s.nc", "projection_sequence", "fp1_rho", drawn),
                                         DatasetEntry("o.nc", "projection_sequence", "fp1_wy", other)])


FIG6 = FigureInfo("fig6", "Fig. 6 — t", "shows", "paper", r"Fig\. 6(?![0-9])", ("fig6",))


def test_a_figure_gathers_its_claims_by_section_and_by_the_outputs_drawn_in_it():
    inputs = figure_inputs()
    assert list(figure_claims(FIG6, inputs)["claim"]) == ["a", "c", "e"]
    reading = figure_reading(FIG6, inputs)
    assert reading.tally == "2 reproduced, 1 deviates"
    assert reading.deviations == [("c", "Expected to deviate. lower by 3 m s⁻¹")]
    assert reading.findings == [sequence_findings(inputs.datasets[0])]
    assert reading.findings[0].startswith("fp1_rho: oscillating → settled between ρ = 0.49")


def hopf_output(case="fp1_rho_wy20", rho=0.42, **attrs) -> xr.Dataset:
    return xr.Dataset(
        {"hopf_density": ((), rho, {"units": "kg m-3"}),
         "hopf_frequency": ((), 33.5, {"units": "rad s-1"}),
         "first_lyapunov": ((), 0.0123, {"units": "1"}),
         "cycle_amplitude": ("orbit", [0.1, 0.2, 0.3], {"units": "deg"}),
         "cycle_stable": ("orbit", np.array([0, 0, 1], np.int8)),
         "fold_density": ("fold", [0.3]),
         "amplitude_protocol": ((), 1.6, {"units": "deg"}),
         "amplitude_long": ((), 0.2, {"units": "deg"}),
         "long_time": ("time", [0.0, 100.0], {"units": "s"})},
        coords={"density": ("density", [0.1, 0.6, 1.2], {"units": "kg m-3"})},
        attrs={"criticality": "subcritical", "portrait_density": 0.35, "case": case, **attrs})


def test_the_long_run_against_the_papers_window():
    assert long_run_reading(1.6, 0.2).endswith("a transient rather than a limit cycle")
    assert long_run_reading(1.0, 0.5) == "the oscillation persists at about the window's amplitude"
    assert long_run_reading(1.0, 1.5) == "the oscillation persists at about the window's amplitude"
    assert long_run_reading(1.0, 1.51) == "the oscillation grows beyond the window"
    assert long_run_reading(0.0, 1.0) == "" and long_run_reading(math.nan, 1.0) == ""


def test_a_hopf_case_reads_as_its_crossing_orbits_and_long_run():
    entry = DatasetEntry("h.nc", "hopf", "fp1_rho_wy20", hopf_output())
    label = "fp1_rho_wy20 (w_y2 = 20 m s⁻¹)"
    assert case_label(entry) == label
    assert case_label(DatasetEntry("h.nc", "hopf", "fp1_rho", hopf_output("fp1_rho"))) == \
        "fp1_rho (no wind)"
    assert hopf_sentences(entry) == [
        f"{label}: a pair of eigenvalues of the equilibrium crosses the imaginary axis at ρ = "
        "0.42 kg m⁻³, frequency 33.5 rad s⁻¹; first Lyapunov coefficient l1 = 0.0123: the "
        "bifurcation is subcritical, so the cycle born there is unstable and no small stable "
        "oscillation exists near it.",
        f"{label}: 3 periodic orbits on the branch, 1 of them stable; 1 fold.",
        f"{label}: at ρ = 0.35 kg m⁻³ the half-range of δ1 is 1.6° in the paper's 7-s window "
        "after its transient and 0.2° at the end of the 100-s run: the oscillation of the "
        "window dies away, a transient rather than a limit cycle."]
    fig7 = FigureInfo("fig7", "Fig. 7", "", "", r"Fig\. 7", ())
    assert figure_findings(fig7, ReportInputs(claim_rows(), datasets=[entry])) == \
        hopf_sentences(entry)[2:]


def test_a_hopf_case_without_a_crossing_says_over_which_densities_and_why():
    ds = hopf_output("fp1_rho", rho=math.nan).drop_vars(["cycle_amplitude", "amplitude_protocol",
                                                         "amplitude_long"])
    entry = DatasetEntry("h.nc", "hopf", "fp1_rho", ds)
    assert hopf_sentences(entry) == [
        "fp1_rho (no wind): no eigenvalue pair of the equilibrium crosses the imaginary axis for "
        "ρ from 0.1 to 1.2 kg m⁻³; there is no Hopf point in that range."]
    ds["hopf_reason"] = ((), "the branch ends at a fold")
    assert hopf_sentences(entry) == [
        "fp1_rho (no wind): no Hopf point for ρ from 0.1 to 1.2 kg m⁻³: the branch ends at a fold."]


def test_hopf_rows_headings_and_claims():
    with_kind = DatasetEntry("h.nc", "hopf", "fp1_rho_wy20", hopf_output())
    bare = hopf_output("fp1_rho", rho=math.nan).drop_vars(["cycle_stable"])
    del bare.attrs["criticality"]
    bare["hopf_reason"] = ((), "no crossing")
    first, second = hopf_rows([with_kind, DatasetEntry("b.nc", "hopf", "fp1_rho", bare)])
    assert (first.density.value, first.kind, first.orbits, first.stable, first.folds) == \
        (0.42, "subcritical", 3, 1, 1)
    assert first.amplitude_long.text(3) == "0.2°"
    assert second.kind == "" and second.stable == 0 and second.density.why == "no crossing"
    assert second.criticality.why == "no crossing" and not second.criticality.present
    assert hopf_header(hopf_output()) == (
        "case", "Hopf point ρ [kg m⁻³]", "frequency [rad s⁻¹]", "l1", "kind",
        "periodic orbits (stable)", "folds", "half-range, 7-s window [°]",
        "half-range, long run [°]")
    assert hopf_header(xr.Dataset())[2] == "frequency [rad s⁻¹]"      # the unit by default
    table = claim_rows(("hopf.rho", "", "", "", ""), ("thr.hopf", "", "", "", ""),
                       ("hopf.cycle_amplitude", "", "", "", ""))
    assert list(hopf_claims(table)["claim"]) == ["hopf.rho", "hopf.cycle_amplitude"]


# ----------------------------------------------------------------- calibration

def calibration_output() -> xr.Dataset:
    return xr.Dataset(
        {"fitted": ("parameter", [45.92, 2.91]), "configured": ("parameter", [45.91, 2.91]),
         "refit_sd": ("parameter", [0.12, math.nan], {"reason": ""}),
         "refit_half_range": ("parameter", [0.28, 0.0006]),
         "parameter_unit": ("parameter", np.array(["kg", "m"], dtype=object)),
         "paper": ("entry", [-0.48, 33.51, 33.54]), "model": ("entry", [-0.18, 33.91, 38.54]),
         "residual": ("entry", [0.3, 0.4, 5.0]), "used_in_fit": ("entry", [1, 1, 0]),
         "check_value": ("check", [math.nan]), "check_configured": ("check", [-5.8]),
         "check_refit_sd": ("check", [0.016]),
         "check_reason": ("check", np.array(["the refit leaves the range"], dtype=object))},
        coords={"parameter": ["mass", "length"], "entry": ["e.re", "e.im", "f.im"],
                "check": ["cm_magnus.fp1"]},
        attrs={"perturbations": 200, "rounding": 0.005})


def test_the_calibration_reads_as_its_fit_residuals_and_checks():
    ds = calibration_output()
    mass, length = fitted_parameters(ds)
    assert (mass.name, mass.quantity, mass.unit) == ("mass", FIELD_SPECS["mass"].long_name, "kg")
    assert (mass.fitted.value, mass.configured.value, mass.refit_half_range.value) == \
        (45.92, 45.91, 0.28)
    assert not length.refit_sd.found and length.unit == "m"
    rows = residuals(ds)
    assert [(r.entry, r.used) for r in rows] == [("e.re", True), ("e.im", True), ("f.im", False)]
    assert (rows[2].paper, rows[2].model, rows[2].residual) == (33.54, 38.54, 5.0)
    rms, largest = residual_summary(rows)
    assert rms == pytest.approx(math.sqrt((0.3 ** 2 + 0.4 ** 2) / 2)) and largest == 0.4
    assert all(math.isnan(v) for v in residual_summary([r for r in rows if not r.used]))
    (check,) = identifiability_checks(ds)
    assert check.name == "cm_magnus.fp1" and check.value.text() == "no value: the refit leaves the range"
    assert check.configured.value == -5.8
    assert fit_settings(ds) == "perturbations = 200, rounding = 0.005"
    bare = xr.Dataset({"residual": ("entry", [0.1])}, coords={"entry": ["e.re"]})
    assert fitted_parameters(bare) == [] and identifiability_checks(bare) == []
    assert residuals(bare)[0].used and math.isnan(residuals(bare)[0].paper)
    assert fit_settings(bare) == "" and residuals(xr.Dataset()) == []
    inputs = ReportInputs(claim_rows(), datasets=[
        DatasetEntry("a.nc", "calibration", "c1", xr.Dataset()),
        DatasetEntry("b.nc", "other", "c2", ds), DatasetEntry("c.nc", "other", "c3", bare)])
    assert [e.case for e in calibration_outputs(inputs)] == ["c1", "c2"]


# ----------------------------------------------------------------- configuration, provenance

def test_the_configuration_reads_as_blocks_of_values_with_provenance():
    config = {"rocket": {"mass": {"value": 45.9123456, "unit": "kg", "provenance": "fitted",
                                  "source": "calibration to 0.005 rad/s"}},
              "feature_points": {"FP1": {"description": "end of boost",
                                         "density": {"value": 1.1, "unit": "kg m-3",
                                                     "provenance": "paper", "source": "Table 1"}},
                                 "FP2": {"speed": {"value": 328.8, "unit": "m s-1"}}},
              "initial_state": {"delta1": {"value": -1, "unit": "deg"}},
              "divergence_bound": 3.0}
    blocks = parameter_blocks(config)
    assert [b.title for b in blocks] == ["Airframe (all feature points)", "Feature point FP1: end of boost",
                                         "Feature point FP2", "Initial state", "Divergence"]
    mass = blocks[0].values[0]
    assert (mass.value, mass.unit, mass.provenance, mass.source) == \
        ("45.9123", "kg", "fitted", "calibration to 0.005 rad s⁻¹")
    assert [v.name for v in blocks[1].values] == ["density"] and blocks[1].values[0].unit == "kg m⁻³"
    assert blocks[3].values[0].value == "−1" and blocks[3].values[0].unit == "°"
    bound = blocks[4].values[0]
    assert (bound.value, bound.unit, bound.provenance) == ("3.0", "", None)
    assert configured_value("x", {"value": 2}).provenance == ""
    assert [b.title for b in parameter_blocks({})] == ["Airframe (all feature points)", "Initial state"]


def test_the_run_provenance_spans_the_outputs_time_stamps():
    def entry(path, **attrs):
        return DatasetEntry(path, "threshold", path, xr.Dataset(attrs=attrs))
    inputs = ReportInputs(claim_rows(), datasets=[
        entry("a.nc", created="2026-12-15T10:00:05Z", git_commit="c1", config_sha256="s1"),
        entry("b.nc", history="2026-12-15T10:00:47Z dualspin run", git_commit="c1"),
        entry("c.nc", git_commit="c2", package_versions="numpy=2")], config={"rocket": {}})
    built = dt.datetime(2026, 12, 15, 11, tzinfo=dt.timezone.utc)
    run = run_provenance(inputs, built)
    assert run.built == built and run.commits == ["c1", "c2"] and run.versions == ["numpy=2"]
    assert [o.config_sha256 for o in run.outputs] == ["s1", "—", "—"]
    assert run.outputs[2].created is None and len(run.config_sha256) == 64
    assert (run.last_written - run.first_written).total_seconds() == 42
    assert wall_time_text(run.first_written, run.last_written).startswith(
        "42 s between the first and the last study output")
    bare = run_provenance(ReportInputs(claim_rows(), datasets=inputs.datasets[2:]), built)
    assert bare.first_written is None and bare.last_written is None and bare.config_sha256 is None
    assert distinct(["b", "", "a", "b"]) == ["b", "a"]
