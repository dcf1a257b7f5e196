"""What a person sees of a command: one result line, notices, a progress bar, the log.

A study job prints one line on standard output with its key result (the first claim
of the Dataset it wrote) and its wall time; with ``--log`` its details go to that file
and standard error stays quiet; a failure is one paragraph that points to the log.
The integrator says before a compile that it compiles (once per machine, with NUMBA's
on-disk cache) and after a load that it loaded; a run by hand in a terminal gets a
progress bar, a workflow job's log never does.
"""

from __future__ import annotations

import fcntl
import os
import pty
import re
import shutil
import struct
import subprocess
import sys
import termios
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from dualspin import console
from dualspin.cli import main
from dualspin.io import read_dataset
from dualspin.units import unit_label

ROOT = Path(__file__).resolve().parents[1]
CONFIG = str(ROOT / "config" / "config.yaml")
TINY = str(ROOT / "tests" / "data" / "tiny_config.yaml")
#: ``label: result in 1.2 s``
LINE = re.compile(r"^(?P<label>[\w/-]+): (?P<what>.+) in (?P<seconds>\d+\.\d) s$")


def _expected_claim(path: Path) -> str:
    """The first claim of a written Dataset as the result line should state it."""
    ds = read_dataset(path)
    value = float(ds["claim_value"].values[0])
    unit = unit_label(str(ds["claim_unit"].values[0]))
    return (f"{ds['claim'].values[0]} = {value:.4g} {unit} "
            f"(1 of {ds.sizes['claim']} claims)")


def test_a_run_prints_one_line_with_its_first_claim_and_wall_time(tmp_path, capsys):
    out = tmp_path / "eig.nc"
    before = time.perf_counter()
    assert main(["run", "eigenvalues", "fp2_wy40", "--config", CONFIG, "--out", str(out)]) == 0
    elapsed = time.perf_counter() - before
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1, lines
    match = LINE.match(lines[0])
    assert match, lines[0]
    assert match["label"] == "eigenvalues/fp2_wy40"
    assert match["what"] == _expected_claim(out)
    assert 0.0 <= float(match["seconds"]) <= elapsed + 0.05


def test_with_a_log_file_the_details_go_there_and_the_console_keeps_the_line(tmp_path, capsys):
    out, log = tmp_path / "eig.nc", tmp_path / "logs" / "eigenvalues" / "fp2_wy40.log"
    assert main(["run", "eigenvalues", "fp2_wy40", "--config", CONFIG, "--out", str(out),
                 "--log", str(log)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    line = captured.out.strip()
    assert LINE.match(line) and "\n" not in line
    text = log.read_text()
    # the study's own progress message, then what was written, then the same line
    assert re.search(r"^\d\d:\d\d:\d\d dualspin INFO eigenvalues/fp2_wy40: FP2 wy2=40 wz2=0 m/s: ",
                     text, re.M), text
    assert f"wrote {out}" in text
    assert text.rstrip().endswith(line)


def test_a_failed_job_shows_one_paragraph_and_points_to_its_log(tmp_path, capsys):
    out, log = tmp_path / "x.nc", tmp_path / "x.log"
    with pytest.raises(SystemExit) as info:
        main(["run", "eigenvalues", "nope", "--config", CONFIG, "--out", str(out),
              "--log", str(log)])
    assert info.value.code == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert lines[0].startswith("dualspin run eigenvalues/nope: error: case 'nope' of study "
                               "'eigenvalues'"), lines
    assert lines[1:] == [f"see {log}"]
    assert "ERROR case 'nope' of study 'eigenvalues'" in log.read_text()
    assert not out.exists()


def test_an_unexpected_error_keeps_its_traceback_in_the_log(tmp_path, capsys, monkeypatch):
    import dualspin.studies

    def broken(slice_, progress=None):
        raise ZeroDivisionError("a bug in a study")

    monkeypatch.setitem(dualspin.studies.STUDY_FUNCTIONS, "eigenvalues", broken)
    log = tmp_path / "x.log"
    with pytest.raises(SystemExit) as info:
        main(["run", "eigenvalues", "fp2_wy40", "--config", CONFIG,
              "--out", str(tmp_path / "x.nc"), "--log", str(log)])
    assert info.value.code == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert "unexpected error (a bug): ZeroDivisionError: a bug in a study" in err
    assert err.rstrip().endswith(f"see {log}")
    text = log.read_text()
    assert "Traceback (most recent call last)" in text and "in broken" in text


def test_the_result_of_a_dataset_without_claims_counts_how_its_runs_ended():
    status = xr.DataArray(np.array([0, 1, 0, 2], dtype=np.int8), dims="run",
                          attrs={"flag_values": np.array([0, 1, 2], dtype=np.int8),
                                 "flag_meanings": "reached_end diverged failed"})
    ds = xr.Dataset({"status": status, "t_stop": ("run", [np.nan, 1.0, np.nan, 2.0])})
    assert console.result_summary(ds) == "4 runs: 2 reached end, 1 diverged, 1 failed"
    assert console.result_summary(xr.Dataset({"x": ("time", [1.0, 2.0])})) == \
        "no claims (time 2)"


def test_a_claim_without_a_value_says_why():
    ds = xr.Dataset({"claim_value": ("claim", [np.nan]), "claim_unit": ("claim", ["kg m-3"]),
                     "claim_pass": ("claim", [np.nan]),
                     "claim_note": ("claim", ["no Hopf point on the branch found; rest"])},
                    coords={"claim": ["hopf.rho"]})
    assert console.result_summary(ds) == "hopf.rho = nan kg m⁻³ (no Hopf point on the branch found)"


# ------------------------------------------------------------------ compile notices

#: A one-state system of its own (so its driver is not in any cache yet), integrated
#: through the engine in a process whose console is a workflow job's (notices only).
DECAY = textwrap.dedent('''
    import sys
    import numpy as np
    from numba import njit
    from dualspin import console
    from dualspin.engine.batch import CompiledSystem, integrate_batch

    @njit
    def decay_rhs(x, p, out):
        out[0] = -p[0] * x[0]

    console.configure_logging(label="decay", details_to_console=False)
    sol = integrate_batch(CompiledSystem(decay_rhs, ("x",), ("k",)), [[1.0], [2.0]], [1.0], 1.0)
    print(sol.final_state[:, 0].tolist())
''')


def test_a_compile_is_announced_before_and_a_cache_load_after(tmp_path):
    module = tmp_path / "decay.py"
    module.write_text(DECAY, encoding="utf-8")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))

    def run():
        proc = subprocess.run([sys.executable, str(module)], capture_output=True, text=True,
                              env=env, timeout=600, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        values = eval(proc.stdout)                      # the list printed above
        assert np.allclose(values, np.exp([-1.0, -2.0]), rtol=1e-8)
        return proc.stderr.splitlines()

    first = run()
    assert len(first) == 2, first
    assert re.fullmatch(r"decay: compiling integration kernels for decay_rhs, once per machine, "
                        r"about \d+ s", first[0]), first
    seconds = float(re.fullmatch(r"decay: compiled integration kernels for decay_rhs in "
                                 r"(\d+\.\d) s", first[1])[1])
    assert seconds > 0.0
    assert any(p.suffix == ".nbi" for p in (tmp_path / "numba").rglob("*"))
    second = run()
    assert len(second) == 1, second
    assert re.fullmatch(r"decay: loaded integration kernels for decay_rhs from the cache "
                        r"\(\d+\.\d s\)", second[0]), second


def test_a_workflow_job_keeps_cache_loads_off_the_console():
    def record(kernels):
        return logging_record(console.ENGINE_LOGGER, 20, kernels=kernels)

    assert console.is_notice(record("loaded")) and not console.is_notice(record("loaded"),
                                                                          loads=False)
    assert console.is_notice(record("compiling"), loads=False)
    assert not console.is_notice(logging_record("dualspin", 20))
    assert console.is_notice(logging_record("dualspin", 30))
    assert not console.is_notice(logging_record("py.warnings", 30))


def logging_record(name: str, level: int, **extra):
    import logging

    record = logging.LogRecord(name, level, __file__, 0, "message", (), None)
    record.__dict__.update(extra)
    return record


# --------------------------------------------------------------------- progress bar

def _run_on_a_terminal(*args: str) -> tuple[str, str]:
    """``dualspin run ARGS`` with standard error on a pseudo-terminal: (stdout, the terminal)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "dualspin", "run", *args],
                            stdout=subprocess.PIPE, stderr=slave, cwd=ROOT)
    os.close(slave)
    screen = b""
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:                     # the child closed the terminal
            break
        if not data:
            break
        screen += data
    out = proc.communicate(timeout=600)[0]
    os.close(master)
    assert proc.returncode == 0, screen.decode(errors="replace")
    return out.decode(), screen.decode(errors="replace")


def test_a_run_on_a_terminal_shows_a_bar_with_the_time_left(tmp_path):
    out, screen = _run_on_a_terminal("phase_trajectories", "tiny", "--config", TINY,
                                     "--out", str(tmp_path / "p.nc"))
    assert re.search(r"phase_trajectories/tiny +\d+%\|.*\| [\d.]+/[\d.]+ traj-s "
                     r"\[[\d:]+, at most [\d:?]+ left", screen), screen
    assert LINE.match(out.strip())
    # with a log file the terminal gets no bar, and no details either
    out, screen = _run_on_a_terminal("phase_trajectories", "tiny", "--config", TINY,
                                     "--out", str(tmp_path / "q.nc"),
                                     "--log", str(tmp_path / "q.log"))
    assert "traj-s" not in screen and "\r" not in screen.replace("\r\n", "\n"), screen
    assert "traj-s" not in (tmp_path / "q.log").read_text()


def test_the_bar_appears_with_progress_and_not_without_a_terminal(tmp_path, capsys):
    args = ["run", "phase_trajectories", "tiny", "--config", TINY]
    assert main([*args, "--out", str(tmp_path / "a.nc")]) == 0
    err = capsys.readouterr().err
    assert "traj-s" not in err and "\r" not in err
    assert main([*args, "--out", str(tmp_path / "b.nc"), "--progress"]) == 0
    err = capsys.readouterr().err
    assert "phase_trajectories/tiny" in err and "traj-s" in err and "\r" in err


def test_the_bar_counts_what_the_integrator_runs(config):
    from dualspin.engine.batch import integrate_batch
    from dualspin.model.compiled import parameter_vector
    from dualspin.studies.common import rocket_compiled_system
    from dualspin import case_inputs

    p = parameter_vector(case_inputs.parameters_for(config, "FP2"))
    x0 = case_inputs.initial_state(config)
    with console.ProgressBar("count", 10.0, enabled=True) as bar:
        integrate_batch(rocket_compiled_system(), np.tile(p, (5, 1)), x0, 0.3, chunk_size=2)
        assert bar.bar.n == pytest.approx(5 * 0.3)
        assert bar.bar.total == 10.0
        integrate_batch(rocket_compiled_system(), np.tile(p, (40, 1)), x0, 0.3)
        # past the estimate, the total grows with the work instead of overflowing
        assert bar.bar.n == pytest.approx(45 * 0.3) and bar.bar.total == pytest.approx(45 * 0.3)
    with console.ProgressBar("off", 10.0, enabled=False) as bar:
        integrate_batch(rocket_compiled_system(), p, x0, 0.1)
        assert bar.bar is None


# ------------------------------------------------------------------------ workflow

def test_a_workflow_job_prints_its_line_and_snakemake_its_header_only(tmp_path):
    """One job of the tiny configuration through the default profile: the console has the
    job's result line and Snakemake's header, not its per-job blocks or step counts."""
    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    target = "results/eigenvalues/fp2_wy40.nc"
    proc = subprocess.run([exe, "-s", str(ROOT / "Snakefile"), "--directory", str(tmp_path),
                           target, "--configfile", TINY], capture_output=True, text=True,
                          env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    lines = proc.stdout.splitlines()
    assert len(lines) == 1 and lines[0].startswith("eigenvalues/fp2_wy40: "), proc.stdout
    assert lines[0].split(": ", 1)[1].rsplit(" in ", 1)[0] == _expected_claim(tmp_path / target)
    for noise in ("rule run_study:", "wildcards:", "steps (", "Finished jobid", "dualspin INFO"):
        assert noise not in proc.stderr, (noise, proc.stderr)
    log = (tmp_path / "results" / "logs" / "eigenvalues" / "fp2_wy40.log").read_text()
    assert "dualspin INFO eigenvalues/fp2_wy40: start" in log
