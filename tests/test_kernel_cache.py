"""The on-disk cache of compiled integration kernels is never stale.

Each scenario runs in a copy of the package in a temporary directory, in fresh
processes (``PYTHONPATH`` = the copy, ``NUMBA_CACHE_DIR`` = a directory of its own),
so that editing the copy exercises exactly what a new process finds on disk.  The
compiled driver reproduces ``solve_ivp(method="DOP853")`` step for step, so the
integrated rocket must agree with the NumPy model integrated by SciPy to rounding
(measured: about 1e-14 relative over 0.2 s); a driver built from stale code is off by
orders of magnitude more.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "dualspin"
CONFIG = ROOT / "config" / "config.yaml"

# One trajectory of the rocket with wind and δ² moment terms, through the batched
# driver, beside the NumPy model integrated by SciPy; argv[2] scales the δ² terms of
# the NumPy reference (an edited kernel helper may square a doubled angle).
PROBE = textwrap.dedent('''
    import json, sys
    import numpy as np
    from scipy.integrate import solve_ivp
    import dualspin
    from dualspin import case_inputs
    from dualspin import config as cfg
    from dualspin.engine import batch
    from dualspin.engine.batch import CompiledSystem, integrate_batch
    from dualspin.model import STATE_NAMES, rhs
    from dualspin.model.compiled import (PARAMETER_NAMES, parameter_vector,
                                         rocket_divergence_compiled, rocket_rhs_compiled)

    config = cfg.load_config(sys.argv[1])
    p = case_inputs.parameters_for(config, "FP1", wy2=20.0, cm_alpha3=-30.0, cm_q3=5.0)
    x0 = case_inputs.initial_state(config)
    t_end = 0.2
    system = CompiledSystem(rocket_rhs_compiled, STATE_NAMES, PARAMETER_NAMES,
                            divergence=rocket_divergence_compiled)
    sol = integrate_batch(system, parameter_vector(p), x0, t_end, rtol=1e-10, atol=1e-12)
    refs = {}
    for scale in (1.0, float(sys.argv[2])):
        q = p.replace(cm_alpha3=scale * p.cm_alpha3, cm_q3=scale * p.cm_q3)
        ref = solve_ivp(lambda t, x: rhs(x, q), (0.0, t_end), x0, method="DOP853",
                        rtol=1e-10, atol=1e-12)
        refs[scale] = ref.y[:, -1].tolist()
    stats = next(iter(batch._DRIVERS.values())).stats    # the one driver of this process
    print(json.dumps({
        "package": dualspin.__file__,
        "status": int(sol.status[0]),
        "compiled": sol.final_state[0].tolist(),
        "unscaled": refs[1.0],
        "reference": refs[float(sys.argv[2])],
        "cache_hits": sum(stats.cache_hits.values()),
        "cache_misses": sum(stats.cache_misses.values()),
    }))
''')


@pytest.fixture()
def package_copy(tmp_path):
    """A copy of ``dualspin`` under ``tmp_path/src`` and a process environment for it."""
    src = tmp_path / "src"
    shutil.copytree(PACKAGE, src / "dualspin", ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "probe.py").write_text(PROBE, encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    return tmp_path, env


def run_probe(tmp_path: Path, env: dict, scale: float = 1.0) -> dict:
    done = subprocess.run([sys.executable, str(tmp_path / "probe.py"), str(CONFIG), str(scale)],
                          env=env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert Path(out["package"]).resolve().is_relative_to(tmp_path.resolve())
    assert out["status"] == 0
    return out


def assert_matches_model(out: dict) -> None:
    compiled, reference = np.array(out["compiled"]), np.array(out["reference"])
    np.testing.assert_allclose(compiled, reference, rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(reference)))


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{path.name}: {old!r} not found exactly once"
    path.write_text(text.replace(old, new), encoding="utf-8")


def swap_lines(path: Path, first: str, second: str) -> None:
    """Exchange the lines of ``path`` that start with ``first`` and with ``second``."""
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    i = [k for k, line in enumerate(lines) if line.startswith(first)]
    j = [k for k, line in enumerate(lines) if line.startswith(second)]
    assert len(i) == 1 and len(j) == 1, f"{path.name}: {first!r}/{second!r} not found once"
    lines[i[0]], lines[j[0]] = lines[j[0]], lines[i[0]]
    path.write_text("".join(lines), encoding="utf-8")


def double_return(path: Path, function: str) -> None:
    """Make the one-line ``return`` of ``function`` in ``path`` return twice the value."""
    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    start = next(k for k, line in enumerate(lines) if line.startswith(f"def {function}("))
    k = next(k for k in range(start + 1, len(lines)) if lines[k].lstrip().startswith("return "))
    indent, expr = lines[k].split("return ", 1)
    lines[k] = f"{indent}return 2.0 * ({expr.rstrip()})\n"
    path.write_text("".join(lines), encoding="utf-8")


def test_compiled_kernels_follow_every_source_they_depend_on(package_copy):
    tmp_path, env = package_copy
    model = tmp_path / "src" / "dualspin" / "model"

    # (a) The first process compiles, and the compiled rocket is the NumPy model.
    first = run_probe(tmp_path, env)
    assert first["cache_misses"] >= 1 and first["cache_hits"] == 0
    assert_matches_model(first)

    # (d) An unchanged second process loads the driver from the cache.
    again = run_probe(tmp_path, env)
    assert again["cache_hits"] >= 1 and again["cache_misses"] == 0
    assert again["compiled"] == first["compiled"]

    # Comments and docstrings are not code: still served from the cache.
    edit(model / "compiled.py", '"""Total angle of attack', '"""The total angle of attack')
    with (model / "compiled.py").open("a", encoding="utf-8") as fh:
        fh.write("\n# a comment at the end of the file\n")
    touched = run_probe(tmp_path, env)
    assert touched["cache_hits"] >= 1 and touched["cache_misses"] == 0

    # (b) Reordering the parameter slots (another file than the kernel's) rebuilds.
    swap_lines(model / "parameters.py", '    "speed": FieldSpec(', '    "spin_rate": FieldSpec(')
    reordered = run_probe(tmp_path, env)
    assert reordered["cache_misses"] >= 1
    assert_matches_model(reordered)

    # (c) A changed helper of the kernel rebuilds it, and the result follows the edit:
    # the doubled total angle δ enters m_z2 δ² and m_zz2 δ² four times over.
    double_return(model / "compiled.py", "_total_angle")
    doubled = run_probe(tmp_path, env, scale=4.0)
    assert doubled["cache_misses"] >= 1
    assert_matches_model(doubled)
    assert np.max(np.abs(np.subtract(doubled["compiled"], doubled["unscaled"]))) > 1e-6


# A system defined outside any package whose right-hand side calls the package's kernel.
OUTSIDE = textwrap.dedent('''
    from numba import njit
    from dualspin.engine._dop853 import build_driver
    from dualspin.model.compiled import rocket_rhs_compiled

    @njit
    def wrapped_rhs(x, p, out):
        rocket_rhs_compiled(x, p, out)

    driver, disk_cached = build_driver(wrapped_rhs)
    print(disk_cached, driver.py_func.__qualname__)
''')


def driver_name(tmp_path: Path, env: dict) -> str:
    """Name of the cache entry of the ``outside.py`` system's driver (nothing is compiled)."""
    done = subprocess.run([sys.executable, str(tmp_path / "outside.py")], env=env, cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    disk_cached, name = done.stdout.split()
    assert disk_cached == "True"
    return name


def test_driver_name_follows_the_kernels_called_from_another_file(package_copy):
    tmp_path, env = package_copy
    (tmp_path / "outside.py").write_text(OUTSIDE, encoding="utf-8")
    model = tmp_path / "src" / "dualspin" / "model"
    first = driver_name(tmp_path, env)
    assert driver_name(tmp_path, env) == first          # the same in every process

    with (model / "compiled.py").open("a", encoding="utf-8") as fh:
        fh.write("\n# a comment at the end of the file\n")
    assert driver_name(tmp_path, env) == first

    double_return(model / "compiled.py", "_total_angle")
    helper = driver_name(tmp_path, env)
    assert helper != first

    swap_lines(model / "parameters.py", '    "mass": FieldSpec(', '    "length": FieldSpec(')
    assert driver_name(tmp_path, env) not in (first, helper)


# x' = −k x for any number of states, outside the package, integrated with argv[1] states.
DECAY = textwrap.dedent('''
    import json, sys
    import numpy as np
    from numba import njit
    from dualspin.engine import batch
    from dualspin.engine.batch import CompiledSystem, integrate_batch

    @njit
    def decay(x, p, out):
        for i in range(x.size):
            out[i] = -p[0] * x[i]

    n = int(sys.argv[1])
    system = CompiledSystem(decay, tuple(f"x{i}" for i in range(n)), ("k",))
    sol = integrate_batch(system, [0.5], np.arange(1.0, n + 1.0), 2.0)
    stats = next(iter(batch._DRIVERS.values())).stats
    print(json.dumps({"final": sol.final_state[0].tolist(),
                      "hits": sum(stats.cache_hits.values()),
                      "misses": sum(stats.cache_misses.values())}))
''')


def test_a_driver_cached_for_one_dimension_is_not_loaded_for_another(package_copy):
    tmp_path, env = package_copy
    (tmp_path / "decay.py").write_text(DECAY, encoding="utf-8")

    def run(n: int) -> dict:
        done = subprocess.run([sys.executable, str(tmp_path / "decay.py"), str(n)], env=env,
                              cwd=tmp_path, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        out = json.loads(done.stdout.strip().splitlines()[-1])
        np.testing.assert_allclose(out["final"], np.arange(1.0, n + 1.0) * np.exp(-1.0),
                                   rtol=1e-9)
        return out

    three = run(3)
    assert three["misses"] >= 1 and three["hits"] == 0
    five = run(5)                     # same functions, another dimension: compiled anew
    assert five["misses"] >= 1 and five["hits"] == 0
    again = run(3)
    assert again["hits"] >= 1 and again["misses"] == 0


def test_driver_name_follows_the_globals_numba_freezes(monkeypatch):
    from dualspin.engine._dop853 import build_driver
    from dualspin.model import compiled

    def name():
        driver, _ = build_driver(compiled.rocket_rhs_compiled, compiled.rocket_divergence_compiled)
        return driver.py_func.__qualname__

    before = name()
    assert name() == before
    # A slot index changed in memory only (the file on disk is as it was).
    monkeypatch.setattr(compiled, "_SPEED", compiled._SPIN)
    assert name() != before
