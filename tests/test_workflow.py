"""Snakemake end to end on a tiny configuration, in a temporary directory."""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from dualspin.io import read_dataset

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"

pytestmark = pytest.mark.workflow


def _snakemake(workdir: Path, configfile: Path, *extra: str) -> subprocess.CompletedProcess:
    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
    cmd = [exe, "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
           "--configfile", str(configfile), "--cores", "2", "--scheduler", "greedy", *extra]
    # The rules call the `dualspin` console script of this interpreter's environment.
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("tiny")
    proc = _snakemake(workdir, TINY)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return workdir


def test_every_job_writes_its_netcdf_with_provenance(tiny_run):
    files = sorted((tiny_run / "results").glob("*/*.nc"))
    assert [f.parent.name for f in files] == ["calibration", "critical_trajectory", "eigenvalues",
                                              "equilibrium_branch", "hopf", "phase_trajectories",
                                              "projection_sequence", "threshold"]
    for f in files:
        ds = read_dataset(f)
        assert len(ds.attrs["config_sha256"]) == 64
        assert "dualspin" in ds.attrs["source"]
        for name, var in ds.variables.items():
            assert "units" in var.attrs and "long_name" in var.attrs, (f.name, name)


def test_reproduction_table_and_figures_are_made(tiny_run):
    table = pd.read_csv(tiny_run / "results" / "reproduction.csv")
    row = table.set_index("claim").loc["eig.fp2.wy40.mode1.im"]
    assert row["verdict"] == "reproduced"
    for name in ("reports/figures/fig3.png", "reports/figures/fig4.svg", "reports/table3.md",
                 "reports/figures/fig7.png", "reports/figures/fig10.png",
                 "reports/figures/fig12.svg", "reports/figures/hopf.png", "reports/report.html"):
        assert (tiny_run / name).stat().st_size > 0, name


def test_nothing_reruns_when_nothing_changed(tiny_run):
    proc = _snakemake(tiny_run, TINY, "-n")
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr


def test_config_change_reruns_only_the_affected_job(tiny_run, tmp_path):
    config = yaml.safe_load(TINY.read_text())
    config["studies"]["eigenvalues"]["cases"]["fp2_wy40"]["wz2"] = 1.0
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump(config))
    proc = _snakemake(tiny_run, changed, "-n", "--quiet", "rules")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    counts = {line.split()[0]: line.split()[1] for line in out.splitlines()
              if len(line.split()) == 2 and line.split()[1].isdigit()}
    assert counts.get("run_study") == "1", out          # only the edited case
    assert "reproduction_table" in counts and "table3_comparison" in counts
    assert "fig3_phase_trajectories" not in counts and "fig4_equilibrium_branches" not in counts


@pytest.mark.parametrize("path, value, message", [
    (("feature_points", "FP2", "density", "value"), -0.26,
     "feature_points.FP2.density.value' = -0.26: must be > 0"),
    (("rocket", "mass", "value"), 0.0, "rocket.mass.value' = 0.0: must be > 0"),
    (("studies", "eigenvalues", "cases", "fp2_wy40", "wy2"), float("inf"), "must be a finite number"),
    (("feature_points", "FP2", "spin", ), {"value": 1}, "unknown key(s) ['spin']"),
    (("rocket", "length", "value"), "long", "must be of type number"),
])
def test_invalid_config_stops_before_any_job(tmp_path, path, value, message):
    config = copy.deepcopy(yaml.safe_load(TINY.read_text()))
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    workdir = tmp_path / "work"
    workdir.mkdir()
    proc = _snakemake(workdir, bad)
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr
    assert not (workdir / "results").exists()
