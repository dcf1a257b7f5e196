"""Snakemake on the repository's Snakefile, for the tests that run the workflow.

The tiny run itself (fixture ``tiny_run`` in ``conftest.py``) is made once per test
session: the workflow tests and the CF-conformance tests of its NetCDF outputs share it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"


def run_snakemake(workdir: Path | None, configfile, *extra: str, package: Path | None = None,
               cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run Snakemake on the repository's Snakefile; ``configfile`` is one path or a list."""
    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
    # The default profile keeps Snakemake's per-job blocks off the console; these tests
    # read them (jobs, wildcards, commands), so they ask for all but the header (a later
    # --quiet among ``extra`` replaces this one).
    cmd = [exe, "-s", str(ROOT / "Snakefile"), "--quiet", "host"]
    if workdir is not None:
        cmd += ["--directory", str(workdir)]
    files = configfile if isinstance(configfile, list | tuple) else [configfile]
    cmd += ["--configfile", *map(str, files)]       # one option: a repeated one replaces
    cmd += ["--cores", "2", "--scheduler", "greedy", *extra]
    # The rules call the `dualspin` console script of this interpreter's environment.
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    if package is not None:
        env["PYTHONPATH"] = str(package)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env, cwd=cwd)

