"""An installed dualspin is complete: its wheel carries the configuration schema."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
SCHEMA = "dualspin/data/config.schema.yaml"

# Validate the repository's configuration with the schema the package itself ships.
LOAD = textwrap.dedent('''
    import sys
    from pathlib import Path
    from dualspin import config as cfg
    config = cfg.load_config(sys.argv[1])
    schema = cfg.default_schema_path().resolve()
    assert schema.is_relative_to(Path(sys.argv[2]).resolve()), schema
    assert schema.is_file(), schema
    print(sorted(config["feature_points"]))
''')


def test_wheel_ships_the_schema_and_validates_a_config_without_a_schema_argument(tmp_path):
    # Build from a copy, so that the checkout gets no build/ or egg-info of this run.
    project = tmp_path / "project"
    shutil.copytree(ROOT / "src", project / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, project / name)
    wheels = tmp_path / "wheels"
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", str(project), "--no-deps",
                            "--no-build-isolation", "-q", "-w", str(wheels)],
                           capture_output=True, text=True, timeout=300)
    assert built.returncode == 0, built.stderr
    (wheel,) = wheels.glob("dualspin-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        assert SCHEMA in archive.namelist()
        site = tmp_path / "site"
        archive.extractall(site)

    # The unpacked wheel, not the checkout, is what the new process imports.
    env = dict(os.environ, PYTHONPATH=str(site))
    done = subprocess.run([sys.executable, "-c", LOAD, str(CONFIG), str(site)], env=env,
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "FP1" in done.stdout
