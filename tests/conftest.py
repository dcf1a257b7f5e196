"""Shared fixtures: the repository's configuration and parameter sets, and the tiny
workflow run."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from dualspin import case_inputs
from dualspin import config as cfg
from workflow_run import TINY, run_snakemake

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="session")
def config() -> dict:
    return cfg.load_config(CONFIG, SCHEMA)


@pytest.fixture(scope="session")
def fp1(config):
    return case_inputs.parameters_for(config, "FP1")


@pytest.fixture(scope="session")
def fp2(config):
    return case_inputs.parameters_for(config, "FP2")


@pytest.fixture(scope="session")
def schema_path() -> Path:
    return SCHEMA


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """A copy of the tiny configuration, taken once."""
    path = tmp_path_factory.mktemp("config") / TINY.name
    shutil.copyfile(TINY, path)
    return path


@pytest.fixture(scope="session")
def package(tmp_path_factory):
    """A copy of the package the Snakemake runs import, taken once."""
    base = tmp_path_factory.mktemp("package")
    shutil.copytree(ROOT / "src" / "dualspin", base / "dualspin",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return base


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory, tiny, package):
    """The workflow run on the tiny configuration: its working directory."""
    workdir = tmp_path_factory.mktemp("tiny")
    proc = run_snakemake(workdir, tiny, package=package)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return workdir


@pytest.fixture
def drawn(monkeypatch):
    """The figures saved during the test (``style.save`` still writes the files)."""
    from dualspin.figures import style

    figures = []
    original = style.save

    def capture(fig, out_base):
        figures.append(fig)
        original(fig, out_base)

    monkeypatch.setattr(style, "save", capture)
    return figures
