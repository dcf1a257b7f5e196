"""Shared fixtures: the repository's configuration and parameter sets."""

from __future__ import annotations

from pathlib import Path

import pytest

from dualspin import config as cfg

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="session")
def config() -> dict:
    return cfg.load_config(CONFIG, SCHEMA)


@pytest.fixture(scope="session")
def fp1(config):
    return cfg.parameters_for(config, "FP1")


@pytest.fixture(scope="session")
def fp2(config):
    return cfg.parameters_for(config, "FP2")


@pytest.fixture(scope="session")
def schema_path() -> Path:
    return SCHEMA
