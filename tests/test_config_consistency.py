"""The settings consistent with each other: each broken rule named with its key, value and rule."""

from __future__ import annotations

import pytest

from config_edits import edited
from dualspin.config_consistency import FEATURE_POINT_KEYS, consistency_errors
from dualspin.model import FIELD_SPECS
from dualspin.paper import paper_claims

SEQ = ("studies", "projection_sequence", "cases", "fp1_rho")
THR = ("studies", "threshold", "cases", "mz2_wind60")
HOPF = ("studies", "hopf")


def test_the_repository_configuration_is_consistent(config):
    assert consistency_errors(config) == []


def test_a_configuration_without_studies_has_nothing_to_check():
    assert consistency_errors({}) == []
    assert consistency_errors({"feature_points": {"A": {}}, "studies": {}}) == []


def test_the_feature_points_are_those_of_the_model_that_belong_to_a_flight_condition():
    assert set(FEATURE_POINT_KEYS) <= set(FIELD_SPECS)
    assert not {"mass", "length", "diameter", "inertia_axial"} & set(FEATURE_POINT_KEYS)


@pytest.mark.parametrize("edits, message", [
    ([(("studies", "eigenvalues", "cases", "fp1_calm", "feature_point"), "FP9")],
     "'studies.eigenvalues.cases.fp1_calm.feature_point' = 'FP9': must be one of the feature "
     "points ['FP1', 'FP2']"),
    ([(("studies", "equilibrium_branch", "cases", "fp2_wy", "compare", "feature_point"), "FP7")],
     "'studies.equilibrium_branch.cases.fp2_wy.compare.feature_point' = 'FP7': must be one of"),
    ([(("studies", "calibration", "cases", "table3", "checks", 0), {"free": "cm_magnus"})],
     "'studies.calibration.cases.table3.checks.0' = {'free': 'cm_magnus'}: freeing 'cm_magnus' "
     "needs a feature_point (one of ['FP1', 'FP2'])"),
    ([(("studies", "equilibrium_branch", "cases", "fp1_wy", "step", "value"), 11.0)],
     "'studies.equilibrium_branch.cases.fp1_wy.step.value' = 11.0: must be <= max (10.0)"),
])
def test_references_and_the_branch_step_are_checked(config, edits, message):
    errors = consistency_errors(edited(config, *edits))
    assert len(errors) == 1 and errors[0].startswith(f"config key {message}")


def test_an_excluded_claim_must_be_of_table_3_of_the_paper_file(config):
    table3 = sorted(c for c in paper_claims().index
                    if c.startswith("eig.") and c.endswith((".re", ".im")))
    bad = edited(config, (("studies", "calibration", "cases", "table3", "exclude", 1), "eig.x.re"))
    assert consistency_errors(bad) == [
        f"config key 'studies.calibration.cases.table3.exclude.1' = 'eig.x.re': must be a Table 3 "
        f"claim id of the paper file (e.g. {table3[0]!r})"]
    fine = edited(config, (("studies", "calibration", "cases", "table3", "exclude"), table3[-2:]))
    assert consistency_errors(fine) == []


@pytest.mark.parametrize("edits, messages", [
    ([(SEQ + ("sweep", "parameter"), "length")],
     ["sweep.parameter' = 'length': must be a field other than ['length', 'diameter'] (others "
      "derive from them)"]),
    ([(SEQ + ("fixed",), {"density": {"value": 0.5, "unit": "kg m-3"}})],
     ["fixed.density' = {'value': 0.5, 'unit': 'kg m-3'}: must be absent: the parameter is swept"]),
    ([(SEQ + ("sweep", "start"), 0.0)], ["sweep.start' = 0.0: must be > 0 (density must be positive)"]),
    ([(SEQ + ("sweep", "stop"), 0.05)],
     ["sweep.stop' = 0.05: must be > sweep.start (0.1)",
      "sweep.step' = 0.02: must be <= stop - start (-0.05)"]),
    ([(SEQ + ("sweep", "refine"), 0.05)], ["sweep.refine' = 0.05: must be <= sweep.step (0.02)"]),
    ([(SEQ + ("transient",), {"value": 8.0, "unit": "s"})],
     ["transient' = 8.0: must be < duration (7.0 s)",
      "sample_interval' = 0.11666666666666667: must be <= duration - transient (-1 s)"]),
])
def test_a_projection_sequence_sweep_and_window_are_ordered(config, edits, messages):
    errors = consistency_errors(edited(config, *edits))
    assert errors == [f"config key 'studies.projection_sequence.cases.fp1_rho.{m}" for m in messages]


@pytest.mark.parametrize("edits, messages", [
    ([(("studies", "threshold", "end_time", "value"), 1000.0)],
     ["'studies.threshold.end_time.value' = 1000.0: must be <= max_end_time (896.0 s)"]),
    ([(THR + ("variants", 1, "fixed"), {"wy2": {"value": 60.0, "unit": "m s-1"}})],
     ["'studies.threshold.cases.mz2_wind60.order_claim' = 'thr.mz2_wind60.wz_first': must be "
      "given only for a case with one lateral-wind (w_z2) and one other variant"]),
    ([(THR + ("variants", 0, "sweep", "upper"), 0.0)],
     ["'studies.threshold.cases.mz2_wind60.variants.0.sweep.upper' = 0.0: must be > lower (0.0)",
      "'studies.threshold.cases.mz2_wind60.variants.0.sweep.tolerance' = 0.005: must be < upper - "
      "lower (0)"]),
    ([(THR + ("variants", 0, "sweep", "parameter"), "speed"),
      (THR + ("variants", 0, "sweep", "lower"), -5.0)],
     ["'studies.threshold.cases.mz2_wind60.variants.0.sweep.lower' = -5.0: must be > 0 (speed "
      "must be positive)"]),
    ([(THR + ("variants", 0, "fixed", "cm_alpha3"), {"value": 1.0})],
     ["'studies.threshold.cases.mz2_wind60.variants.0.fixed.cm_alpha3' = {'value': 1.0}: must be "
      "absent: the parameter is swept"]),
])
def test_a_threshold_ladder_brackets_and_order_claim_are_checked(config, edits, messages):
    assert consistency_errors(edited(config, *edits)) == [f"config key {m}" for m in messages]


@pytest.mark.parametrize("edits, messages", [
    ([(HOPF + ("branch", "step"), 2.0)],
     ["'studies.hopf.branch.step' = 2.0: must be <= |stop - start| (1.1)"]),
    ([(HOPF + ("branch", "stop"), 1.2)],
     ["'studies.hopf.branch.stop' = 1.2: must be different from start (1.2)",
      "'studies.hopf.branch.step' = 0.01: must be <= |stop - start| (0)"]),
    ([(HOPF + ("protocol_sample_interval", "value"), 4.0)],
     ["'studies.hopf.protocol_sample_interval.value' = 4.0: must be <= protocol_duration - "
      "protocol_transient (3.5 s)"]),
    ([(HOPF + ("long_duration", "value"), 5.0)],
     ["'studies.hopf.long_duration.value' = 5.0: must be >= protocol_duration (7.0 s): the window "
      "is the start of the long run"]),
    ([(HOPF + ("cases", "fp1_rho_wy20", "fixed", "density"), {"value": 0.5})],
     ["'studies.hopf.cases.fp1_rho_wy20.fixed.density' = {'value': 0.5}: must be absent: the "
      "branch sweeps the density"]),
    ([(("studies", "critical_trajectory", "cases", "fp2_mz2_22p7", "sample_interval", "value"),
       8.0)],
     ["'studies.critical_trajectory.cases.fp2_mz2_22p7.sample_interval.value' = 8.0: must be <= "
      "duration (7.0 s)"]),
    ([(("studies", "phase_trajectories", "sample_interval", "value"), 8.0)],
     ["'studies.phase_trajectories.sample_interval.value' = 8.0: must be <= duration (7.0 s)"]),
])
def test_the_hopf_branch_and_the_sampling_windows_are_checked(config, edits, messages):
    assert consistency_errors(edited(config, *edits)) == [f"config key {m}" for m in messages]


def test_a_claim_computed_by_two_cases_is_named_with_the_first(config):
    bad = edited(config, (HOPF + ("cases", "fp1_rho_wy40", "claims", "hopf_point"), "hopf.rho.wy20"))
    assert consistency_errors(bad) == [
        "config key 'studies.hopf.cases.fp1_rho_wy40' claim 'hopf.rho.wy20': already computed by "
        "'studies.hopf.cases.fp1_rho_wy20'; claim ids must be unique"]


def test_all_problems_come_together_references_first_the_phase_window_last(config):
    bad = edited(config,
                  (("studies", "phase_trajectories", "sample_interval", "value"), 8.0),
                  (HOPF + ("cases", "fp1_rho_wy40", "claims", "hopf_point"), "hopf.rho.wy20"),
                  (HOPF + ("long_duration", "value"), 5.0),
                  (("studies", "threshold", "end_time", "value"), 1000.0),
                  (SEQ + ("sweep", "refine"), 0.05),
                  (("studies", "eigenvalues", "cases", "fp1_calm", "feature_point"), "FP9"))
    keys = [e.split("'")[1] for e in consistency_errors(bad)]
    assert keys == ["studies.eigenvalues.cases.fp1_calm.feature_point",
                    "studies.projection_sequence.cases.fp1_rho.sweep.refine",
                    "studies.threshold.end_time.value", "studies.hopf.long_duration.value",
                    "studies.hopf.cases.fp1_rho_wy40",
                    "studies.phase_trajectories.sample_interval.value"]
