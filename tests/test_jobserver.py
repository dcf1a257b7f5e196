"""The job server: a command run in a forked copy of the server is the command run alone."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from dualspin import jobserver

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "tests" / "data" / "tiny_config.yaml"


def _wait_for(predicate, timeout=60.0, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


@pytest.fixture
def server(tmp_path):
    """A running server (its socket named in the environment) and its log file."""
    log = tmp_path / "server.log"
    before = os.environ.get(jobserver.SOCKET_ENV)
    process = jobserver.start(log)
    path = os.environ[jobserver.SOCKET_ENV]
    try:
        _wait_for(lambda: os.path.exists(path) or process.poll() is not None, what="the socket")
        assert process.poll() is None, log.read_text()
        yield process, path, log
    finally:
        jobserver.stop(process)
        if before is not None:
            os.environ[jobserver.SOCKET_ENV] = before


def _dualspin(*args, env=None, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dualspin", *map(str, args)], capture_output=True,
                          text=True, timeout=300, env=env, **kwargs)


def _eigenvalues(out: Path, env, cwd=None) -> subprocess.CompletedProcess:
    return _dualspin("run", "eigenvalues", "fp2_wy40", "--config", TINY, "--out", out,
                     "--log", out.with_suffix(".log"), env=env, cwd=cwd)


def _alone() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k != jobserver.SOCKET_ENV}


def _job_env(**extra) -> dict[str, str]:
    """The environment of a one-thread Snakemake job: its pool sizes are 1."""
    return {**os.environ, **dict.fromkeys(jobserver.POOL_VARIABLES, "1"), **extra}


def test_a_command_run_by_the_server_writes_what_it_writes_alone(server, tmp_path):
    _, _, log = server
    umask = os.umask(0o027)            # the job's umask and working directory: the command's
    try:
        served = _eigenvalues(Path("served.nc"), _job_env(), cwd=tmp_path)
    finally:
        os.umask(umask)
    assert (tmp_path / "served.nc").stat().st_mode & 0o777 == 0o640
    alone = _eigenvalues(tmp_path / "alone.nc", _alone())
    assert served.returncode == alone.returncode == 0, served.stderr + alone.stderr
    assert served.stdout.split(" in ")[0] == alone.stdout.split(" in ")[0]   # the result line
    a, b = xr.open_dataset(tmp_path / "served.nc"), xr.open_dataset(tmp_path / "alone.nc")
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        if a[name].dtype.kind in "fc":
            np.testing.assert_array_equal(a[name].values, b[name].values)
        else:
            assert (a[name].values == b[name].values).all(), name
    text = log.read_text()
    assert "listening on" in text and "declined" not in text
    assert re.search(r"process \d+: dualspin run eigenvalues fp2_wy40 ", text)
    assert "exit status 0" in text


def test_the_exit_status_and_the_error_message_come_back(server, tmp_path):
    _, _, log = server
    missing = tmp_path / "nowhere.yaml"
    proc = _dualspin("run", "eigenvalues", "fp2_wy40", "--config", missing,
                     "--out", tmp_path / "x.nc", env=_job_env())
    assert proc.returncode == 2
    assert str(missing) in proc.stderr              # written by the child to our stderr
    assert not (tmp_path / "x.nc").exists()
    assert "exit status 2" in log.read_text()


def test_another_import_time_environment_runs_the_command_itself(server, tmp_path):
    _, _, log = server
    env = _job_env(NUMBA_CACHE_DIR=str(tmp_path / "other-cache"))
    proc = _eigenvalues(tmp_path / "own.nc", env)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "own.nc").is_file()
    assert "declined dualspin run eigenvalues" in log.read_text()
    assert "NUMBA_CACHE_DIR" in log.read_text()


def test_without_a_reachable_server_the_command_runs_itself(tmp_path):
    env = dict(_alone(), **{jobserver.SOCKET_ENV: str(tmp_path / "no-server.sock")})
    proc = _eigenvalues(tmp_path / "own.nc", env)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "own.nc").is_file()


def test_a_command_started_while_the_server_imports_waits_for_it(tmp_path):
    """The first jobs of a run start while the server is still importing: they are
    served by it once it listens, instead of importing in processes of their own."""
    log = tmp_path / "server.log"
    before = os.environ.get(jobserver.SOCKET_ENV)
    process = jobserver.start(log)
    try:
        assert not os.path.exists(os.environ[jobserver.SOCKET_ENV])   # still importing
        proc = _eigenvalues(tmp_path / "early.nc", _job_env())
        assert proc.returncode == 0, proc.stderr
        assert re.search(r"process \d+: dualspin run eigenvalues fp2_wy40 ", log.read_text())
    finally:
        jobserver.stop(process)
        if before is not None:
            os.environ[jobserver.SOCKET_ENV] = before


def test_a_server_that_is_gone_is_not_waited_for(tmp_path):
    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    (tmp_path / jobserver.PID_FILE).write_text(gone)
    env = dict(_alone(), **{jobserver.SOCKET_ENV: str(tmp_path / "server.sock")})
    start = time.monotonic()
    proc = _eigenvalues(tmp_path / "own.nc", env)
    assert proc.returncode == 0, proc.stderr
    assert time.monotonic() - start < jobserver.STARTUP_WAIT


def test_sigterm_to_the_command_stops_its_job_without_output(server, tmp_path):
    _, _, log = server
    config = yaml.safe_load(TINY.read_text())
    # 0 to 60 m/s in steps of 1 mm/s: 60 001 continuation points, minutes of work.
    config["studies"]["equilibrium_branch"]["cases"]["tiny"].update(
        max={"value": 60.0, "unit": "m s-1"}, step={"value": 0.001, "unit": "m s-1"})
    slow = tmp_path / "slow.yaml"
    slow.write_text(yaml.safe_dump(config))
    out = tmp_path / "branch.nc"
    proc = subprocess.Popen([sys.executable, "-m", "dualspin", "run", "equilibrium_branch",
                             "tiny", "--config", str(slow), "--out", str(out), "--log",
                             str(tmp_path / "branch.log")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_job_env())
    _wait_for(lambda: re.search(r"process \d+: dualspin run equilibrium_branch", log.read_text()),
              what="the job")
    _wait_for(lambda: "start" in (tmp_path / "branch.log").read_text()
              if (tmp_path / "branch.log").exists() else False, what="the study")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert not out.exists() and not list(tmp_path.glob("branch*.nc*"))
    assert f"exit status {128 + signal.SIGTERM}" in log.read_text()


def test_stop_ends_the_server_and_removes_its_socket(server):
    process, path, _ = server
    jobserver.stop(process)
    assert process.poll() is not None
    assert not os.path.exists(path) and not os.path.exists(os.path.dirname(path))
    assert jobserver.SOCKET_ENV not in os.environ


def test_the_server_ends_with_the_run_that_started_it(tmp_path):
    script = ("import sys, os, time\nfrom dualspin import jobserver\n"
              f"p = jobserver.start({str(tmp_path / 'server.log')!r})\n"
              "print(p.pid, os.environ[jobserver.SOCKET_ENV], flush=True)\n"
              "while not os.path.exists(os.environ[jobserver.SOCKET_ENV]): time.sleep(0.05)\n"
              "os._exit(0)\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=120, env=_alone())
    pid, path = out.stdout.split()

    def gone() -> bool:              # exited: no such process, or a zombie not yet reaped
        try:
            return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
        except FileNotFoundError:
            return True

    _wait_for(gone, timeout=30, what="the orphaned server to exit")
    assert not os.path.exists(path)


def test_the_preload_imports_numba_s_target_without_starting_its_thread_pool():
    """What a child would import when it loads its first compiled driver is imported by
    the server, which starts no thread pool (a pool does not survive a fork)."""
    code = ("from dualspin.jobserver import preload; preload()\n"
            "import sys\n"
            "from numba.np.ufunc import parallel\n"
            "print(parallel._is_initialized, 'numba.np.linalg' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=_job_env())
    assert out.stdout.split() == ["False", "True"]
