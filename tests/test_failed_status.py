"""A solver failure is neither bounded nor divergent motion, and every study output keeps
how each of its trajectories ended: the rocket studies of the tiny configuration, with
the optional setting ``max_steps`` lowered so that some runs cannot be finished."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin.io import read_dataset, write_dataset
from dualspin.studies import (critical_trajectory, hopf_study, phase_trajectories,
                              projection_sequence_study, threshold_study)

TINY = Path(__file__).resolve().parent / "data" / "tiny_config.yaml"
PLAIN = ([0, 1, 2], "reached_end diverged failed")


@pytest.fixture(scope="module")
def tiny() -> dict:
    return cfg.load_config(TINY)


def job(config: dict, study: str, case: str, *, max_steps: int | None = None, spec=None) -> dict:
    s = case_inputs.case_slice(config, study, case)
    if max_steps is not None:
        s["study"]["settings"]["max_steps"] = max_steps
    s["study"]["spec"].update(spec or {})
    return s


def through_netcdf(ds, tmp_path: Path, name: str):
    path = write_dataset(ds, tmp_path / f"{name}.nc", title="test", config_sha256="0" * 64)
    return read_dataset(path)


def flags(var) -> tuple[list[int], str]:
    assert var.dtype == np.int8 and var.attrs["units"] == "1"
    return np.asarray(var.attrs["flag_values"]).tolist(), var.attrs["flag_meanings"]


def test_sequence_study_keeps_failed_values_apart_from_divergent_ones(tiny, tmp_path):
    # Bounded runs of the 1-s window take ~35 step attempts, runs that diverge ~100:
    # with 60 the divergent half of the sweep cannot be finished.
    ds = through_netcdf(projection_sequence_study(job(tiny, "projection_sequence", "tiny_mz2",
                                                      max_steps=60)), tmp_path, "seq")
    status = ds["status"]
    assert flags(status) == ([0, 1, 2, 3], "settled oscillating diverged failed")
    assert status.attrs["status_of"] == "trajectory"
    failed = status.values == 3
    assert failed.any() and not (status.values == 2).any()
    assert np.all(ds["value"].values[failed] > ds["value"].values[~failed].max())
    assert set(ds["failure"].values[failed]) == {"max_steps"}
    assert set(ds["failure"].values[~failed]) == {""}
    t_stop = ds["t_stop"].values
    assert np.all((t_stop[failed] > 0) & (t_stop[failed] < ds.attrs["duration"]))
    assert np.all(np.isnan(t_stop[~failed])) and np.all(np.isnan(ds["t_diverged"].values))
    # The change to "failed" is reported, not bisected down to sweep.refine (2 rad-3).
    assert ds["transition_to"].values.tolist() == [3]
    width = float(ds["transition_upper"][0] - ds["transition_lower"][0])
    assert width == pytest.approx(10.0)
    (claim,) = ds["claim_value"].values
    assert np.isnan(claim) and ds["claim_pass"].values[0] == 0.0
    assert "failed (solver)" in ds["claim_note"].values[0]


def test_reaching_the_singular_bound_is_a_divergence_not_a_failure(tiny, tmp_path):
    # Eq. 17 is singular where the total angle of attack reaches the 90-deg bound: the
    # run must stop there as divergent, at the integrator's own divergence stop.
    c = copy.deepcopy(tiny)
    c["feature_points"]["FP2"]["cm_alpha3"] = {"value": 80.0, "unit": "rad-3",
                                               "provenance": "assumed", "source": "test"}
    s = job(c, "phase_trajectories", "tiny")
    s["study"]["spec"]["winds"] = [{"wy2": 60.0, "wz2": 0.0}]
    ds = through_netcdf(phase_trajectories(s), tmp_path, "phase")
    assert flags(ds["status"]) == PLAIN and ds["status"].attrs["status_of"] == "trajectory"
    assert ds["status"].values.tolist() == [0, 1]
    assert ds["diverged"].values.tolist() == [0, 1]
    t = ds["t_stop"].values
    assert np.isnan(t[0]) and 0.0 < t[1] < 0.5 and ds["t_diverged"].values[1] == t[1]
    after = ds["time"].values > t[1]
    assert np.all(np.isnan(ds["delta1"].values[1, after]))
    assert np.all(np.isfinite(ds["delta1"].values[1, ~after]))


def test_phase_runs_that_fail_are_not_divergent_and_have_no_window_statistics(tiny, tmp_path):
    ds = through_netcdf(phase_trajectories(job(tiny, "phase_trajectories", "tiny", max_steps=5)),
                        tmp_path, "phase")
    assert ds["status"].values.tolist() == [2, 2]
    assert not ds["diverged"].values.any() and np.all(np.isnan(ds["t_diverged"].values))
    assert np.all((ds["t_stop"].values > 0) & (ds["t_stop"].values < 0.5))
    assert np.all(np.isnan(ds["centre"].values)) and np.all(np.isnan(ds["half_range"].values))
    assert ds.attrs["max_steps"] == 5


def test_threshold_whose_checked_end_fails_is_nan_with_the_reason(tiny, tmp_path):
    # The bounded end m_z2 = 0 needs 60 step attempts over 2 s, the divergent end
    # m_z2 = 80 about 107: with 100 only the divergent end fails.
    ds = through_netcdf(threshold_study(job(tiny, "threshold", "tiny_mz2", max_steps=100)),
                        tmp_path, "thr")
    assert np.isnan(ds["critical"].values[0])
    reason = str(ds["critical_reason"].values[0])
    assert reason.startswith("checked end: solver failure (max_steps) at cm_alpha3 = 80 at t = ")
    assert flags(ds["critical_status"]) == ([0, 1, 2], "bracketed no_change failed")
    assert ds["critical_status"].values.tolist() == [2]
    assert ds["critical_status"].attrs["status_of"] == "threshold"
    by_sign = ds["critical_by_sign_status"].values
    assert by_sign.shape == (1, 16) and np.all(np.isnan(ds["critical_by_sign"].values[by_sign == 2]))
    assert all("solver failure" in r for r in ds["critical_by_sign_reason"].values[by_sign == 2])
    # Every run of the ladder and of the sign patterns is kept, with its status.
    runs = ds["run_status"]
    assert flags(runs) == PLAIN and runs.attrs["status_of"] == "trajectory"
    assert ds.sizes["run"] == runs.size >= 2 * 2 + 2 * 16
    assert set(ds["run_search"].values) == {"end-time ladder", "sign patterns"}
    stopped = runs.values != 0
    assert np.all(np.isfinite(ds["run_t_stop"].values[stopped]))
    assert np.all(np.isnan(ds["run_t_stop"].values[~stopped]))
    assert ds["claim_pass"].values[0] == 0.0 and reason in ds["claim_note"].values[0]


def test_threshold_study_without_failures_keeps_statuses_too(tiny, tmp_path):
    ds = through_netcdf(threshold_study(job(tiny, "threshold", "tiny_mz2")), tmp_path, "thr")
    assert np.isfinite(ds["critical"].values[0]) and ds["critical_reason"].values[0] == ""
    assert ds["critical_status"].values.tolist() == [0]
    assert set(np.unique(ds["run_status"].values)) == {0, 1}


def test_critical_trajectory_keeps_both_runs_and_the_threshold_reason(tiny, tmp_path):
    ds = through_netcdf(critical_trajectory(job(tiny, "critical_trajectory", "tiny",
                                                max_steps=40)), tmp_path, "crit")
    assert flags(ds["status"]) == PLAIN
    assert int(ds["status"]) == 2 and int(ds["diverged"]) == 0
    assert 0.0 < float(ds["t_stop"]) < 1.0 and np.isnan(float(ds["t_diverged"]))
    assert np.isnan(float(ds["delta_m"]))
    assert "checked end: solver failure (max_steps) at cm_alpha3 = " in str(ds["threshold_reason"].values)
    near = ds["near_status"]
    assert flags(near) == ([0, 1, 2, 3], "reached_end diverged failed not_integrated")
    assert int(near) == 3 and np.isnan(float(ds["near_delta_m"]))
    assert flags(ds["run_status"]) == PLAIN and 2 in ds["run_status"].values


def test_hopf_long_run_status_is_kept(tiny, tmp_path):
    ds = through_netcdf(hopf_study(job(tiny, "hopf", "tiny", max_steps=20,
                                       spec={"cycle_steps": 0})), tmp_path, "hopf")
    assert flags(ds["long_status"]) == PLAIN and int(ds["long_status"]) == 2
    assert 0.0 < float(ds["long_t_stop"]) < 1.0          # inside the paper's window
    assert np.isnan(float(ds["amplitude_protocol"])) and np.isnan(float(ds["amplitude_long"]))
    calm = hopf_study(job(tiny, "hopf", "tiny", spec={"cycle_steps": 0}))
    assert int(calm["long_status"]) == 0 and np.isnan(float(calm["long_t_stop"]))


@pytest.mark.parametrize("value", [0, 2.5, "many"])
def test_max_steps_must_be_a_positive_integer(tiny, value):
    c = copy.deepcopy(tiny)
    c["studies"]["projection_sequence"]["max_steps"] = value
    with pytest.raises(cfg.ConfigError, match="max_steps"):
        cfg.validate(c)
    s = job(tiny, "projection_sequence", "tiny_mz2", max_steps=value)
    with pytest.raises(cfg.ConfigError, match=r"studies\.projection_sequence\.max_steps' = "):
        projection_sequence_study(s)


def test_fig3_marks_a_run_the_solver_could_not_finish(tiny, tmp_path, monkeypatch):
    from dualspin.figures import phase_portraits, style

    drawn = []
    original = style.save
    monkeypatch.setattr(style, "save", lambda fig, base: (drawn.append(fig), original(fig, base)))
    failed = phase_trajectories(job(tiny, "phase_trajectories", "tiny", max_steps=5))
    finished = phase_trajectories(job(tiny, "phase_trajectories", "tiny"))
    phase_portraits([failed, finished], tmp_path / "fig3")
    ax_failed, ax_finished = [ax for ax in drawn[0].axes if ax.get_visible()]
    texts = [t.get_text() for t in ax_failed.get_legend().get_texts()]
    # the marks shared by every panel are listed once, in the figure's own legend
    shared = [t.get_text() for legend in drawn[0].legends for t in legend.get_texts()]
    assert "last point before the solver failed" in shared
    assert sum("solver failure at t = " in t for t in texts) == 2
    squares = [line for line in ax_failed.get_lines() if line.get_marker() == "s"]
    assert len(squares) == 2
    texts = [t.get_text() for t in ax_finished.get_legend().get_texts()]
    assert not any("solver" in t for t in texts)
