"""Output files that appear whole or not at all.

:func:`atomic_path` hands out a temporary path ``.<name>.<pid>.<random>.part`` in the
target's directory and moves it onto the target with :func:`os.replace` when the
block succeeds.  What happens otherwise:

* an exception in the block: the temporary file is removed and the target is left as
  it was (an earlier version stays);
* SIGINT or SIGTERM while the block runs in the main thread: the signal is turned
  into :class:`~dualspin.io.errors.Interrupted`, so the same clean-up runs; the
  previous handlers are restored when the block ends, and a signal that was being
  ignored stays ignored;
* a kill that cannot be caught (SIGKILL, a crash): the temporary file stays behind,
  and is removed the next time the same target is written, once the process named
  by its ``<pid>`` is no longer running (or is a later process with a reused id);
* no room left (``ENOSPC``, ``EDQUOT``, or a writer's own error while the file system
  has almost no free space, as the HDF5 library reports a full disk):
  :class:`~dualspin.io.errors.DiskFullError`, and no partial file.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import tempfile
import threading
from pathlib import Path

from .errors import DISK_FULL_ERRNOS, DiskFullError, Interrupted

__all__ = ["atomic_path", "stale_parts", "SIGNALS"]

#: Signals turned into :class:`Interrupted` while an output is written.
SIGNALS = (signal.SIGINT, signal.SIGTERM)

#: Free space [bytes] below which a writer's failure is put down to a full disk (the
#: smaller of this and 5 % of the file system's size).
LOW_SPACE = 8 * 2**20

#: Temporary files this process is writing now (never stale, whatever their pid says).
_ACTIVE: set[str] = set()


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike):
    """Yield a temporary path beside ``target``; move it onto ``target`` on success.

    On any exception, and on SIGINT/SIGTERM (raised as :class:`Interrupted`), the
    temporary file is removed and ``target`` is left untouched.  Stale temporary files
    of the same target left by killed writers are removed first.  A full disk raises
    :class:`DiskFullError` naming ``target``.
    """
    target = Path(target)
    with _signals_as_exceptions():
        tmp = None
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            for stale in stale_parts(target):
                with contextlib.suppress(OSError):
                    stale.unlink()
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.", suffix=".part",
                                       dir=target.parent)
            _ACTIVE.add(tmp)
            os.close(fd)
            yield Path(tmp)
            os.chmod(tmp, 0o666 & ~_umask())    # mkstemp makes 0600; give the usual permissions
            os.replace(tmp, target)
        except BaseException as exc:
            detail = _disk_full_detail(exc, target.parent)
            if tmp is not None:
                with contextlib.suppress(FileNotFoundError):
                    os.remove(tmp)
            if detail is not None:
                raise DiskFullError(target, exc, detail) from exc
            raise
        finally:
            _ACTIVE.discard(tmp)


def stale_parts(target: str | os.PathLike) -> list[Path]:
    """Temporary files ``.<name>.[<pid>.]<random>.part`` of ``target`` whose writer is gone."""
    target = Path(target)
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.(?:(\d+)\.)?[a-z0-9_]+\.part$")
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return []
    out = []
    for entry in entries:
        match = pattern.match(entry.name)
        if match and not _writer_running(match[1], entry.path):
            out.append(Path(entry.path))
    return out


def _writer_running(pid_text: str | None, path: str) -> bool:
    """Whether the process that names itself in a temporary file may still write it."""
    if pid_text is None or int(pid_text) <= 0:    # no writer claims the file
        return False
    pid = int(pid_text)
    if pid == os.getpid():
        return path in _ACTIVE
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except OSError:                      # exists, owned by someone else
        pass
    started = _process_start(pid)
    try:
        modified = os.stat(path).st_mtime
    except OSError:
        return True
    # A process started after the file was last written cannot be its writer.
    return started is None or started <= modified + 2.0


def _process_start(pid: int) -> float | None:
    """Start time of process ``pid`` [s since the epoch] from /proc; None where unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        boot = next(float(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
        ticks = float(stat.rsplit(")", 1)[1].split()[19])     # field 22: starttime
        return boot + ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, StopIteration):
        return None


def _disk_full_detail(exc: BaseException, directory: Path) -> str | None:
    """None unless ``exc`` means a full disk; else a detail for the message ('' if none).

    An ``OSError`` with ``ENOSPC``/``EDQUOT`` anywhere in the exception chain is a full
    disk; one with another positive errno is not; any other failure of the writer is,
    when the file system has less than :data:`LOW_SPACE` (or 5 %) left.
    """
    if not isinstance(exc, Exception):    # KeyboardInterrupt, Interrupted, SystemExit
        return None
    chain, seen = [exc], set()
    while chain:
        e = chain.pop()
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        code = getattr(e, "errno", None)
        if isinstance(e, OSError) and code in DISK_FULL_ERRNOS:
            return ""
        if isinstance(e, OSError) and isinstance(code, int) and code > 0:
            return None
        chain += [e.__cause__, e.__context__]
    try:
        fs = os.statvfs(directory)
    except OSError:
        return None
    free, size = fs.f_bavail * fs.f_frsize, fs.f_blocks * fs.f_frsize
    if free < min(LOW_SPACE, 0.05 * size):
        return f"{free} bytes left on the file system"
    return None


@contextlib.contextmanager
def _signals_as_exceptions():
    """Turn SIGINT/SIGTERM into :class:`Interrupted` for the block (main thread only).

    Only the first signal raises: a second one during the clean-up is not allowed to
    interrupt the removal of the temporary file.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired: list[int] = []

    def handler(signum, frame):
        if not fired:
            fired.append(signum)
            raise Interrupted(signum)

    previous = {}
    try:
        for sig in SIGNALS:
            old = signal.getsignal(sig)
            if old is signal.SIG_IGN or old is None:   # ignored, or set outside Python
                continue
            previous[sig] = signal.signal(sig, handler)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
