"""The benchmark of record runs on its cheapest path and skips peers that are not installed.

Nothing is timed here: the benchmark runs in a child process on a few trajectories, with
numbalsoda, JAX and diffrax hidden behind packages that fail to import, so that the test
behaves alike whether the peers are installed or not.  What the output says is checked
against the engine and SciPy run in this process.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from dualspin import case_inputs
from dualspin.engine.batch import integrate_batch
from dualspin.model import rhs
from dualspin.model.compiled import parameter_vector
from dualspin.studies.common import rocket_compiled_system

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "bench_integrators.py"


def _accuracy() -> float:
    """The benchmark's accuracy criterion, read from its workload module [rad, rad/s]."""
    spec = importlib.util.spec_from_file_location("bench_workload", ROOT / "benchmarks" / "workload.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module       # its dataclasses look their module up there
    try:
        spec.loader.exec_module(module)
    finally:
        del sys.modules[spec.name]
    return module.ACCURACY
PEERS = ("numbalsoda", "jax", "diffrax")
N = 4


def _run_hidden_peers(tmp_path, *args):
    """Run the benchmark with every peer package replaced by one that fails to import."""
    for name in PEERS:
        (tmp_path / name).mkdir()
        (tmp_path / name / "__init__.py").write_text(
            f"raise ImportError('{name} hidden by the test')\n")
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=120)


def _row(out: str, name: str) -> list[str] | None:
    for line in out.splitlines():
        cells = line.split("  ")
        if cells and cells[0].strip() == name:
            return [c.strip() for c in cells if c.strip()]
    return None


def test_cheapest_path_reports_engine_and_skips_missing_peers(tmp_path, config):
    done = _run_hidden_peers(tmp_path, "--quick", "--only", "engine,numbalsoda,diffrax",
                             "--n", str(N), "--repeats", "1", "--sizes", "2")
    assert done.returncode == 0, done.stderr
    out = done.stdout
    for method in ("numbalsoda-dop853", "numbalsoda-lsoda", "diffrax-dopri8"):
        assert re.search(rf"^- {method}: skipped, \w+ is not installed", out, re.M), out
        assert _row(out, method) is None

    # The engine's error against a reference computed here with the NumPy rhs.
    base = case_inputs.parameters_for(config, "FP2")
    x0 = case_inputs.initial_state(config)
    winds = np.linspace(0.0, 60.0, N)
    sol = integrate_batch(rocket_compiled_system(),
                          parameter_vector(base.replace(wy2=winds), case_inputs.divergence_bound(config)),
                          x0, 7.0, rtol=1e-10, atol=1e-12)
    ref = np.array([solve_ivp(lambda _t, x, p=base.replace(wy2=float(w)): rhs(x, p), (0.0, 7.0),
                              x0, method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]
                    for w in winds])
    expected = np.max(np.abs(sol.final_state - ref))
    row = _row(out, "engine-1t")
    assert row is not None, out
    error, compared = float(row[-3]), int(row[-2])
    assert compared == N
    assert abs(error - expected) <= 0.01 * expected + 1e-14, (error, expected)
    assert row[-1] == ("yes" if error <= _accuracy() else "no")
    assert _row(out, "engine-2t") is not None or "engine-2t: skipped" in out

    # The evaluation count is the method's 12 per step attempt plus 2, from the engine's counts.
    evals = 12 * (sol.n_steps + sol.n_rejected) + 2
    assert (f"evaluations per trajectory: mean {evals.mean():.1f}, min {evals.min()}, "
            f"max {evals.max()}") in out
    scaling = _row(out, "2")
    assert scaling is not None and scaling[1] == "1", out
    assert out.count("load average") == 2


def test_unknown_method_is_refused_with_the_allowed_names(tmp_path):
    done = _run_hidden_peers(tmp_path, "--only", "engine,rk45")
    assert done.returncode == 2
    assert "'rk45'" in done.stderr and "engine-2t" in done.stderr and "scipy-numba" in done.stderr


def test_the_atlas_benchmark_runs_and_its_loop_agrees_with_the_engine():
    """bench_atlas.py on a 3 x 3 grid: nothing timed here, only that it runs, that its
    hand-written bisection over solve_ivp finds the engine's brackets, and its table."""
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_atlas.py"),
                          "--side", "3", "--repeats", "1", "--sample", "2"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "9 problems" in out.stdout and "| engine (2 numba threads) |" in out.stdout
    diff = float(re.search(r"critical values on the sample: (\S+) rad-3", out.stdout)[1])
    assert diff <= 0.005


def test_the_turbulence_benchmark_runs_and_its_loop_agrees_with_the_engine():
    """bench_turbulence.py on 40 trajectories: nothing timed here, only that it runs, that
    solve_ivp over the same gust histories gives the engine's outcomes and final states,
    and its table."""
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_turbulence.py"),
                          "-n", "40", "--repeats", "1", "--sample", "2"],
                         capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "40 trajectories of 7 s" in out.stdout and "| engine (2 numba threads) |" in out.stdout
    assert "outcomes equal" in out.stdout
    diff = float(re.search(r"difference of the final states (\S+)", out.stdout)[1])
    assert diff <= 1e-6
