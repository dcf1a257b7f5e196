"""NetCDF output: units, long names, provenance, and atomic writes; NetCDF input that
names what is wrong with a file."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import xarray as xr

from dualspin.io import atomic_path, read_dataset, write_dataset
from dualspin.io import netcdf


def _ds():
    return xr.Dataset(
        {"delta1": ("time", np.linspace(0, 1, 5), {"units": "deg", "long_name": "pitch angle"}),
         "label": ((), "stable focus", {"units": "1", "long_name": "type"})},
        coords={"time": ("time", np.arange(5.0), {"units": "s", "long_name": "time"})})


def test_written_file_carries_units_and_provenance(tmp_path):
    path = write_dataset(_ds(), tmp_path / "sub" / "out.nc", title="t", config_sha256="abc")
    ds = read_dataset(path)
    for key in ("title", "source", "references", "history", "config_sha256", "git_commit",
                "package_versions"):
        assert ds.attrs[key], key
    assert "10.3390/aerospace12080675" in ds.attrs["references"]
    assert ds.attrs["config_sha256"] == "abc"
    assert ds["delta1"].attrs["units"] == "deg"
    assert str(ds["label"].values) == "stable focus"
    np.testing.assert_allclose(ds["delta1"].values, np.linspace(0, 1, 5))


def test_variables_without_units_are_refused(tmp_path):
    ds = _ds()
    ds["bare"] = ("time", np.zeros(5))
    with pytest.raises(ValueError, match="bare.units"):
        write_dataset(ds, tmp_path / "x.nc", title="t", config_sha256="abc")
    assert not list(tmp_path.iterdir())


def test_interrupted_write_leaves_no_file(tmp_path, monkeypatch):
    target = tmp_path / "out.nc"

    def explode(self, path, **kw):
        with open(path, "wb") as fh:
            fh.write(b"CDF\x01truncated")
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", explode)
    with pytest.raises(KeyboardInterrupt):
        netcdf.write_dataset(_ds(), target, title="t", config_sha256="abc")
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_keeps_previous_file(tmp_path, monkeypatch):
    target = write_dataset(_ds(), tmp_path / "out.nc", title="old", config_sha256="abc")
    monkeypatch.setattr(xr.Dataset, "to_netcdf", lambda *a, **k: (_ for _ in ()).throw(OSError))
    with pytest.raises(OSError):
        write_dataset(_ds(), target, title="new", config_sha256="abc")
    monkeypatch.undo()
    assert read_dataset(target).attrs["title"] == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.nc"]


# ------------------------------------------------------------------------ reading

def test_unreadable_files_are_input_errors_naming_the_file(tmp_path):
    good = write_dataset(_ds(), tmp_path / "good.nc", title="t", config_sha256="abc")
    data = good.read_bytes()
    cases = {"truncated.nc": data[:len(data) // 2], "empty.nc": b"", "text.nc": b"a,b\n1,2\n"}
    reasons = {"truncated.nc": "a truncated or damaged NetCDF file (NetCDF: HDF error)",
               "empty.nc": "empty file, not a NetCDF file",
               "text.nc": "not a NetCDF file (NetCDF: Unknown file format)"}
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ValueError) as info:         # an InputError
            read_dataset(tmp_path / name)
        assert type(info.value).__name__ == "InputError"
        assert str(info.value) == f"{tmp_path / name}: {reasons[name]}"
    with pytest.raises(ValueError, match="nope.nc: no such file"):
        read_dataset(tmp_path / "nope.nc")
    (tmp_path / "dir.nc").mkdir()
    with pytest.raises(ValueError, match="dir.nc: is a directory"):
        read_dataset(tmp_path / "dir.nc")
    assert read_dataset(good).encoding["source"] == str(good)


# -------------------------------------------------------------------- full disk

def _no_room(code):
    def write(self, path, **kw):
        with open(path, "wb") as fh:
            fh.write(b"CDF\x01partial")
        raise OSError(code, os.strerror(code))
    return write


@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT])
def test_no_room_is_a_disk_full_error_and_leaves_no_file(tmp_path, monkeypatch, code):
    target = tmp_path / "out.nc"
    monkeypatch.setattr(xr.Dataset, "to_netcdf", _no_room(code))
    with pytest.raises(OSError) as info:                # a DiskFullError
        write_dataset(_ds(), target, title="t", config_sha256="abc")
    assert str(info.value) == f"disk full while writing {target}: {os.strerror(code)}"
    assert type(info.value).__name__ == "DiskFullError"
    assert info.value.errno == code and isinstance(info.value.__cause__, OSError)
    assert list(tmp_path.iterdir()) == []


def test_a_writer_error_on_a_full_file_system_is_a_disk_full_error(tmp_path, monkeypatch):
    """HDF5 reports a full disk as 'NetCDF: HDF error', without an errno: the free space
    of the file system decides."""
    def hdf_error(self, path, **kw):
        Path(path).write_bytes(b"\x89HDF partial")
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    target = tmp_path / "out.nc"
    with pytest.raises(RuntimeError, match="HDF error"):      # room left: not a full disk
        write_dataset(_ds(), target, title="t", config_sha256="abc")
    full = SimpleNamespace(f_bavail=0, f_frsize=4096, f_blocks=10**6)
    monkeypatch.setattr(os, "statvfs", lambda path: full)
    with pytest.raises(OSError) as info:                        # a DiskFullError
        write_dataset(_ds(), target, title="t", config_sha256="abc")
    assert str(info.value) == (f"disk full while writing {target}: NetCDF: HDF error "
                               "(0 bytes left on the file system)")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- signals

#: A child process that writes ``argv[1]`` atomically and stalls mid-write; it reports
#: whether the SIGTERM handler it had before the write is back after it.
STALLING_WRITE = textwrap.dedent("""
    import signal, sys, time
    from dualspin.io import atomic_path

    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    try:
        with atomic_path(sys.argv[1]) as tmp:
            tmp.write_bytes(b"partial")
            print("writing", flush=True)
            time.sleep(60)
    except BaseException as exc:
        after = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
        print(type(exc).__name__, "handlers restored:", after == before, flush=True)
        sys.exit(3)
""")


def _start_writer(target: Path) -> subprocess.Popen:
    child = subprocess.Popen([sys.executable, "-c", STALLING_WRITE, str(target)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "writing", child.stderr.read()
    return child


def _parts(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.suffix == ".part")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_mid_write_removes_the_temporary_file(tmp_path, signum):
    target = tmp_path / "out.nc"
    child = _start_writer(target)
    try:
        assert len(_parts(tmp_path)) == 1
        child.send_signal(signum)
        out, err = child.communicate(timeout=30)
    finally:
        child.kill()
    assert child.returncode == 3, err
    assert out.strip() == "Interrupted handlers restored: True"
    assert list(tmp_path.iterdir()) == []


def test_a_part_file_left_by_a_kill_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / "out.nc"
    live = _start_writer(target)            # another process writing the same target now
    try:
        with atomic_path(target) as tmp:
            tmp.write_text("first")
        assert len(_parts(tmp_path)) == 1, "a running writer's file must be kept"
        live.kill()                          # SIGKILL: nothing can clean up
        live.communicate(timeout=30)
        assert len(_parts(tmp_path)) == 1
        with atomic_path(target) as tmp:
            tmp.write_text("second")
    finally:
        live.kill()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.nc"]
    assert target.read_text() == "second"


def test_only_stale_part_files_of_the_target_are_removed(tmp_path):
    target = tmp_path / "out.nc"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    names = {
        f".out.nc.{dead.stdout.strip()}.k3j9x_2a.part": True,   # its writer has exited
        ".out.nc.a8d7f6e5.part": True,                          # a name without a pid
        f".out.nc.{os.getpid()}.zz99zz99.part": True,           # ours, not being written
        f".out.nc.{os.getppid()}.q1w2e3r4.part": False,          # a running process's
        f".out.nc.x.nc.{dead.stdout.strip()}.k3j9x_2a.part": False,   # target out.nc.x.nc
        ".other.nc.a8d7f6e5.part": False,
    }
    for name in names:
        (tmp_path / name).write_text("partial")
    with atomic_path(target) as tmp:
        tmp.write_text("whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        sorted(["out.nc", *(n for n, stale in names.items() if not stale)])
