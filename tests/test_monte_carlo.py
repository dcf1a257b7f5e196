"""The Monte Carlo probability of divergence in turbulence: Wilson intervals and sample
sizes, quantile intervals, chunks merged bit for bit whatever their number, the
probabilities against direct integration, and the consistency with §4.4 at σ = 0."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from config_edits import edited
from dualspin import case_inputs
from dualspin.config import validate
from dualspin.engine.batch import integrate_batch
from dualspin.engine.probability import (empirical_quantile, largest_width, quantile_interval,
                                         samples_for_width, wilson_interval)
from dualspin.model import turbulence as tb
from dualspin.model.gusts import gust_parameter_vectors
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies.common import case_model, rocket_gust_compiled_system
from dualspin.studies.monte_carlo import (AXES, chunk_indices, merge_monte_carlo,
                                          monte_carlo_study, sample_count)
from dualspin.studies.threshold import threshold_study

CASE = "fp2_mz2_30"
CONFIG = str(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


def test_wilson_intervals_are_those_of_the_closed_form():
    lo, hi = wilson_interval([0, 5, 10], 10)
    # 0 of n: [0, z²/(n + z²)]; n of n its mirror image; 5 of 10: [0.2366, 0.7634]
    top = 1.959963984540054 ** 2 / (10 + 1.959963984540054 ** 2)
    np.testing.assert_allclose(lo, [0.0, 0.236593, 1.0 - top], atol=1e-6)
    np.testing.assert_allclose(hi, [top, 0.763407, 1.0], atol=1e-6)
    with pytest.raises(ValueError, match="0 <= k <= n"):
        wilson_interval(11, 10)


def test_the_sample_size_is_the_fewest_trials_within_the_target_width():
    for width in (0.4, 0.2, 0.1, 0.05):
        n = samples_for_width(width)
        widest = max(float(np.subtract(*wilson_interval(k, n)[::-1])) for k in range(n + 1))
        assert widest <= width < largest_width(n - 1)
        assert widest == pytest.approx(largest_width(n), abs=1e-3)
    assert samples_for_width(0.1) == 381
    with pytest.raises(ValueError, match=r"width = 1.5: must be a number in \(0, 1\)"):
        samples_for_width(1.5)


def test_the_quantile_interval_covers_the_quantile_at_least_as_often_as_it_says():
    rng = np.random.default_rng(7)
    for n, q in ((21, 0.5), (60, 0.1), (200, 0.01)):
        hits = 0
        for _ in range(2000):
            lo, hi = quantile_interval(rng.uniform(size=n), q)
            hits += lo <= q <= hi
        assert hits / 2000 >= 0.94, (n, q, hits)
    assert empirical_quantile(np.arange(1.0, 11.0), 0.5) == 5.0
    assert quantile_interval(np.arange(1.0, 22.0), 0.01)[0] == -math.inf


def test_chunks_are_consecutive_ranges_covering_every_trajectory_once():
    parts = [chunk_indices(10, k, 3) for k in range(3)]
    assert np.concatenate(parts).tolist() == list(range(10))
    assert [p.size for p in parts] == [4, 3, 3]
    with pytest.raises(ValueError, match="more chunks than the 2 trajectories"):
        chunk_indices(2, 0, 3)


@pytest.fixture(scope="module")
def small(config):
    """The m_z2 = 30 case on 7 trajectories (target width 0.6), σ = 0 and severe, 7-s runs."""
    c = edited(config, (("studies", "monte_carlo", "target_width"), 0.6),
               (("studies", "monte_carlo", "end_time"), {"value": 7.0, "unit": "s"}),
               (("studies", "monte_carlo", "search"),
                {"lower": 20.0, "upper": 80.0, "tolerance": 0.2, "unit": "m s-1"}),
               (("studies", "monte_carlo", "mean_wind"),
                {"start": 20.0, "stop": 80.0, "step": 0.5, "unit": "m s-1"}))
    return case_inputs.case_slice(validate(c), "monte_carlo", CASE)


@pytest.fixture(scope="module")
def whole(small):
    return monte_carlo_study(small)


def _data(ds: xr.Dataset) -> xr.Dataset:
    return ds.drop_vars([v for v in ds.data_vars if v.startswith("claim_")])


def test_the_merged_result_is_the_same_bit_for_bit_whatever_the_chunking(small, whole):
    assert sample_count(small["study"]["settings"]) == 7
    parts = [monte_carlo_study(small, chunk=(k, 3)) for k in range(3)]
    assert [p.sizes["sample"] for p in parts] == [3, 2, 2]
    merged = merge_monte_carlo(small, parts[::-1])        # in any order
    xr.testing.assert_identical(_data(merged.drop_attrs()), _data(whole.drop_attrs()))
    with pytest.raises(case_inputs.ConfigError, match="more chunks than the 7 trajectories"):
        monte_carlo_study(small, chunk=(0, 8))
    with pytest.raises(ValueError, match=r"missing \[5, 6\]"):
        merge_monte_carlo(small, parts[:2])
    with pytest.raises(ValueError, match=r"twice \[0, 1, 2\]"):
        merge_monte_carlo(small, parts + parts[:1])


def test_the_probability_is_the_share_of_trajectories_divergent_by_direct_integration(small,
                                                                                   whole):
    """At mean winds on the grid, each trajectory integrated with its own gusts diverges
    exactly when its critical mean wind is below that wind (the bisection's assumption
    that divergence persists above the threshold, checked away from the brackets)."""
    settings = small["study"]["settings"]
    cm = case_model(small)
    calm = cm.model.baseline(cm.parameters)
    sigma = float(whole["sigma"].values[1])
    gusts = tb.realise_many(settings["seed"], np.arange(7), sigma=sigma,
                            length=whole.attrs["scale_length_m"], speed=calm.speed,
                            terms=settings["turbulence"]["terms"],
                            u_min=settings["turbulence"]["u_min"],
                            u_max=settings["turbulence"]["u_max"])
    params = gust_parameter_vectors(cm.vector(calm), gusts)
    system = rocket_gust_compiled_system(settings["turbulence"]["terms"])
    checked = 0
    for a, axis in enumerate(AXES):
        crit = whole["critical_mean_wind"].values[1, a]
        for w in (35.0, 45.0, 50.0, 55.0, 60.0):
            far = np.abs(crit - w) > 0.2
            run = params.copy()
            run[:, system.parameter_index(axis)] = w
            sol = integrate_batch(system, run, cm.initial_state, 7.0)
            np.testing.assert_array_equal(sol.diverged[far], (crit <= w)[far])
            j = int(np.flatnonzero(np.isclose(whole["mean_wind"].values, w))[0])
            assert whole["divergent_count"].values[1, a, j] == int(np.sum(crit <= w))
            checked += int(far.sum())
    assert checked >= 60
    p = whole["probability"].values
    assert np.all((whole["probability_lower"].values <= p) & (p <= whole["probability_upper"].values))
    assert np.all(np.diff(p, axis=-1) >= 0)                 # a distribution function


def test_at_sigma_0_the_critical_mean_wind_is_the_section_4_4_threshold(config):
    """The repository's case (14-s runs, the threshold study's converged end time): the
    consistency rows against thr.wy.mz2_30 and thr.wz.mz2_30 within the tolerance, and
    the P = 1 % and 50 % winds both equal to it at σ = 0."""
    c = edited(config, (("studies", "monte_carlo", "cases", CASE, "sigma", "values"), [0.0]))
    ds = monte_carlo_study(case_inputs.case_slice(validate(c), "monte_carlo", CASE))
    thresholds = threshold_study(case_inputs.case_slice(config, "threshold", "wind_mz2_30"))
    table = reproduction_table(collect_claims([ds, thresholds])).set_index("claim")
    for key, axis in (("wy", 0), ("wz", 1)):
        row = table.loc[f"consistency.monte_carlo.{key}.mz2_30"]
        assert row["verdict"] == "consistent", row["note"]
        levels = ds["wind_at_level"].values[0, axis]
        assert levels[0] == levels[1] == row["reproduced"]
        assert ds["probability_lower"].values[0, axis].tolist() == \
            ds["probability"].values[0, axis].tolist()             # exact at sigma = 0


def test_intensities_must_differ_and_a_chunk_needs_a_chunked_study(config, tmp_path):
    from dualspin.cli import main

    c = edited(config, (("studies", "monte_carlo", "cases", CASE, "sigma", "values"),
                        [0.0, 0.0]))
    with pytest.raises(case_inputs.ConfigError, match="the intensities must differ"):
        monte_carlo_study(case_inputs.case_slice(validate(c), "monte_carlo", CASE))
    c = edited(config, (("studies", "monte_carlo", "search", "lower"), 10.0))
    with pytest.raises(case_inputs.ConfigError, match="the search must cover the grid"):
        monte_carlo_study(case_inputs.case_slice(validate(c), "monte_carlo", CASE))
    with pytest.raises(SystemExit) as exc:
        main(["run", "threshold", "wind_mz2_30", "--config", CONFIG,
              "--chunk", "1/2", "--out", str(tmp_path / "t.nc")])
    assert exc.value.code == 2 and not (tmp_path / "t.nc").exists()


def test_the_figure_draws_the_study_s_output(whole, tmp_path):
    from dualspin.figures import FIGURES

    FIGURES["monte_carlo"]([whole], tmp_path / "mc")
    assert (tmp_path / "mc.png").stat().st_size > 10_000


def test_the_report_reads_the_winds_of_each_probability_level(whole):
    from dualspin.report.findings import monte_carlo_findings
    from dualspin.report.inputs import DatasetEntry

    lines = monte_carlo_findings(DatasetEntry("mc.nc", "monte_carlo", CASE, whole))
    assert len(lines) == 2 and all("7 trajectories per point, within 7 s" in s for s in lines)
    calm = float(whole["wind_at_level"].values[0, 0, 0])
    assert f"σ = 0: deterministic, divergent from {calm:.4g}" in lines[0]
    assert "P = 50 % at" in lines[0] and "(severe)" in lines[0]


def test_a_wind_outside_the_searched_range_is_named_so_not_given_a_number():
    """Three of 40 histories divergent already at the lower end of the search: the 1 %
    wind is below the range (NaN with the reason), the median a number; and the ranks of
    the median's interval for 21 values are the 6th and the 16th."""
    from dualspin.engine.probability import quantile_ranks
    from dualspin.studies.monte_carlo import _quantiles

    value = np.full((1, 1, 40), 50.0)
    value[0, 0, :3] = -np.inf
    at, lo, hi, why = _quantiles(value, np.array([0.01, 0.5]), 0.0, 120.0, np.array([False]))
    assert np.isnan(at[0, 0, 0]) and "value below the searched range [0, 120]" in why[0, 0, 0]
    assert at[0, 0, 1] == 50.0 and why[0, 0, 1] == ""
    assert quantile_ranks(21, 0.5) == (6, 16)


def test_the_command_line_runs_the_chunks_and_merges_them(small, whole, tmp_path):
    """`dualspin run --chunk K/N` twice and `dualspin merge`: the case's probabilities,
    bit for bit; a chunk written under another configuration is refused (exit 2)."""
    import json

    from dualspin.cli import main
    from dualspin.io import read_dataset

    text = json.dumps(case_inputs.numeric_slice(small))
    parts = []
    for k in (1, 2):
        parts.append(str(tmp_path / f"{k}-of-2.nc"))
        main(["-q", "run", "monte_carlo", CASE, "--slice", text, "--chunk", f"{k}/2",
              "--out", parts[-1]])
    main(["-q", "merge", "monte_carlo", CASE, "--slice", text, "--out", str(tmp_path / "m.nc"),
          *parts])
    merged = read_dataset(tmp_path / "m.nc")
    for name in ("probability", "critical_lower", "critical_upper", "wind_at_level"):
        np.testing.assert_array_equal(merged[name].values, whole[name].values, err_msg=name)
    other = dict(small, study=dict(small["study"], settings=dict(small["study"]["settings"],
                                                                  seed=1)))
    with pytest.raises(SystemExit) as exc:
        main(["-q", "merge", "monte_carlo", CASE, "--slice",
              json.dumps(case_inputs.numeric_slice(other)), "--out", str(tmp_path / "x.nc"),
              *parts])
    assert exc.value.code == 2 and not (tmp_path / "x.nc").exists()
