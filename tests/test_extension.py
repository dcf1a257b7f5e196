"""A new study type and a new figure are one module each plus configuration: dropped into
a copy of the package, they are validated by the schema the study declares, listed by the
command line, scheduled by the workflow (with the compiled driver they integrate with),
run, drawn, and their claim reaches the reproduction table."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from workflow_run import TINY, run_snakemake

ROOT = Path(__file__).resolve().parents[1]

STUDY = r'''"""How long the total angle of attack takes to settle below a tolerance [s]."""

import numpy as np
import xarray as xr

from ..engine.batch import integrate_batch
from .common import ClaimSet, attrs, case_model, time_attrs

STUDY_DECLARATION = {
    "name": "settling",
    "runs": "settling_study",
    "order": 9,
    "title": "Settling time of the total angle of attack",
    "setting_units": {"duration": "s", "tolerance": "deg"},
    "integrates": ["trajectories"],
    "schema": {
        "settings": {"duration": {"$ref": "#/$defs/positive_setting"},
                     "tolerance": {"$ref": "#/$defs/positive_setting"}},
        "required": ["duration", "tolerance"],
        "case": {"required": ["feature_point"],
                 "properties": {"feature_point": {"type": "string"}, "figure": {"type": "string"},
                                "claims": {"type": "object", "additionalProperties": False,
                                           "properties": {"settling_time": {"type": "string"}}}}},
    },
}


def settling_study(slice_, progress=None):
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    cm = case_model(slice_)
    tolerance = np.radians(settings["tolerance"]["value"])
    sol = integrate_batch(cm.compiled(), cm.vector(), cm.initial_state,
                          settings["duration"]["value"], sample_interval=0.01)
    total = cm.model.observables["total_aoa"][0](sol.samples[0], cm.parameters)
    above = np.flatnonzero(total > tolerance)
    t_settle = float(sol.sample_time[above[-1]]) if above.size else 0.0
    claims = ClaimSet()
    if "settling_time" in spec.get("claims", {}):
        claims.add(spec["claims"]["settling_time"], t_settle, "s",
                   note="last sample above the tolerance")
    ds = xr.Dataset(
        {"total_aoa": ("time", np.degrees(total), attrs("total angle of attack", "degree")),
         "settling_time": ((), t_settle, attrs("settling time", "s"))},
        coords={"time": ("time", sol.sample_time, time_attrs())},
        attrs={"feature_point": spec["feature_point"], "case": slice_["study"]["case"],
               "figure": spec.get("figure", "")})
    return xr.merge([ds, claims.to_dataset()], combine_attrs="override") if claims.ids else ds
'''

FIGURE = r'''"""The total angle of attack of the settling study against time."""

import numpy as np

from . import style

FIGURE_DECLARATIONS = {
    "settling": {
        "draws": "settling_figure",
        "order": 30,
        "inputs": [{"study": "settling", "figure": ["settling"]}],
        "category": "Extensions",
        "title": "Settling of the total angle of attack",
        "shows": "The total angle of attack against time, and when it settles.",
        "paper": "Not in the paper.",
        "claims": "^settling\\.",
        "caption": "The total angle of attack of each settling case against time.",
    },
}


def settling_figure(datasets, out_base):
    with style.styled():
        fig = style.new_figure(4.0, 3.0)
        ax = fig.subplots()
        for ds in datasets:
            ax.plot(np.asarray(ds["time"].values, float), ds["total_aoa"].values,
                    label=ds.attrs["case"])
        ax.set_xlabel("time [s]")
        ax.set_ylabel("total angle of attack [°]")
        ax.legend()
        style.save(fig, out_base)
'''

BLOCK = {"duration": {"value": 0.5, "unit": "s"}, "tolerance": {"value": 0.5, "unit": "deg"},
         "cases": {"fp2": {"feature_point": "FP2", "figure": "settling",
                           "claims": {"settling_time": "settling.fp2"}}}}


@pytest.fixture(scope="module")
def extended(tmp_path_factory):
    """A copy of the package with the new study and figure modules, and the tiny
    configuration with the study's block."""
    base = tmp_path_factory.mktemp("extended")
    package = base / "dualspin"
    import shutil

    shutil.copytree(ROOT / "src" / "dualspin", package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "studies" / "settling.py").write_text(STUDY, encoding="utf-8")
    (package / "figures" / "settling.py").write_text(FIGURE, encoding="utf-8")
    config = yaml.safe_load(TINY.read_text())
    config["studies"]["settling"] = BLOCK
    path = base / "config.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return base, path


def _dualspin(base: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(base)}
    return subprocess.run([sys.executable, "-m", "dualspin", *args], cwd=base, env=env,
                          capture_output=True, text=True, timeout=600)


def test_a_new_study_runs_from_its_module_and_its_config(extended):
    base, config = extended
    helped = _dualspin(base, "run", "--help")
    assert "settling" in helped.stdout and "Settling time of the total angle" in helped.stdout
    out = base / "fp2.nc"
    run = _dualspin(base, "run", "settling", "fp2", "--config", str(config), "--out", str(out))
    assert run.returncode == 0, run.stderr[-3000:]
    assert "settling.fp2 = " in run.stdout
    drawn = _dualspin(base, "figure", "settling", str(out), "--out", str(base / "settling"))
    assert drawn.returncode == 0, drawn.stderr[-3000:]
    assert (base / "settling.png").stat().st_size > 5000
    table = _dualspin(base, "reproduction", str(out), "--out", str(base / "table.csv"))
    assert table.returncode == 0, table.stderr[-3000:]
    assert "settling.fp2" in (base / "table.csv").read_text()


def test_a_new_study_s_block_is_validated_by_the_schema_it_declares(extended, tmp_path):
    base, config = extended
    bad = yaml.safe_load(config.read_text())
    bad["studies"]["settling"]["cases"]["fp2"]["colour"] = "red"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(bad), encoding="utf-8")
    out = _dualspin(base, "run", "settling", "fp2", "--config", str(path), "--out",
                    str(tmp_path / "x.nc"))
    assert out.returncode != 0
    assert "studies.settling.cases.fp2': unknown key(s) ['colour']" in out.stderr
    assert not (tmp_path / "x.nc").exists()


def test_the_workflow_schedules_the_new_study_its_driver_and_its_figure(extended, tmp_path):
    base, config = extended
    proc = run_snakemake(tmp_path, config, "-n", package=base)
    assert proc.returncode == 0, proc.stderr[-4000:]
    out = proc.stdout + proc.stderr
    assert "study=settling, case=fp2" in out
    assert "kernel=rocket4," in out or "kernel=rocket4\n" in out
    assert "reports/figures/settling.png" in out
