"""Layer 5, under the command line: a job server that runs each ``dualspin`` command of a
workflow run in a forked copy of one process that has already imported the package.

A study job of the workflow computes for a few tenths of a second, and its process
spends about as long again importing xarray, pandas, SciPy, Numba and, for a figure,
Matplotlib (0.8 to 1 s of CPU per process on the reference machine, for fifty-odd jobs).
The server pays for those imports once: it imports every study, figure, table and
report module, then listens on a Unix socket.  A ``dualspin`` command started with
:data:`SOCKET_ENV` naming that socket (what the workflow's jobs are) sends its
arguments, working directory, environment and its standard input, output and error
(the file descriptors themselves, ``SCM_RIGHTS``) to the server, which forks; the child
takes them over and runs :func:`dualspin.cli.main` exactly as the command would, and
the command exits with the child's exit status.  Each job is still its own process
with its own outputs, log and exit status, and the Snakemake DAG is unchanged: one
NetCDF file per job.

What makes the fork safe and the result the same as a fresh process:

* the server only imports; it computes nothing, starts no thread pool (Numba's pool
  and the BLAS pools start in the child) and opens no output, so a child starts from
  the state of a fresh process that has executed the same imports;
* settings read at import time must be the server's: when the command's environment
  differs from the server's in a variable of :data:`IMPORT_TIME_PREFIXES`
  (``NUMBA_CACHE_DIR``, ``PYTHONPATH``, ``MPLBACKEND`` and the like), or the command
  runs another copy of the package, the server declines and the command runs in its
  own process.  ``NUMBA_NUM_THREADS`` (the size of a job's pool, which the workflow
  sets per job) is applied in the child with :func:`numba.set_num_threads`, up to the
  server's own maximum (the number of cores unless the server was given fewer);
* the child runs in the command's working directory, environment (``TZ`` and
  ``TMPDIR`` included) and umask, with its standard streams;
* a termination signal sent to the command is passed on to the child, which removes
  the file it was writing and exits with 128 + the signal number, as the command
  would; the server runs in a session of its own, so a Ctrl-C at the terminal reaches
  the child through its command only;
* the server exits when the workflow run that started it ends (:func:`stop`), when that
  process is gone, or after :data:`IDLE_SECONDS` without a request; its children then
  receive SIGTERM.

A command started while the server is still importing waits for it (at most
:data:`STARTUP_WAIT`): the first jobs of a run would otherwise import in their own
processes, as long as the server does and on the same cores.  Without the variable, or
when the server cannot be reached, is gone or declines, the command runs in its own
process as before.  ``python -m
dualspin.jobserver --socket PATH`` runs a server by hand.
"""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import struct
import sys
import time
from pathlib import Path

__all__ = ["SOCKET_ENV", "delegate", "start", "spawn", "publish", "stop", "serve", "preload"]

#: The environment variable that names the server's socket.
SOCKET_ENV = "DUALSPIN_JOB_SERVER"

#: Prefixes of the environment variables read when the package and its dependencies are
#: imported; a command whose values differ from the server's runs in its own process.
IMPORT_TIME_PREFIXES = ("NUMBA_", "PYTHON", "MPL", "OMP_", "OPENBLAS_", "MKL_", "GOTO_",
                        "VECLIB_", "NUMEXPR_", "HDF5_", "NETCDF", "LD_", "DUALSPIN_")

#: The sizes of the BLAS and OpenMP pools, read when NumPy is imported, which Snakemake
#: sets to a job's thread count.  The server imports with 1: it serves the jobs of one
#: thread (all but a study given more with ``--set-threads``, which then runs in its own
#: process with pools of its size).
POOL_VARIABLES = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                  "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")

#: Variables of those prefixes that a child applies itself, or that do not matter.
CHILD_VARIABLES = ("NUMBA_NUM_THREADS", SOCKET_ENV)

#: What a child runs with the command's arguments: the command line's entry point, named
#: rather than imported (the command line imports this module to hand its work over).
COMMAND_ENTRY = "dualspin.cli:main"

#: The server exits after this long without a request [s].
IDLE_SECONDS = 3600.0

#: How long a command waits for the server to accept and answer its request [s].
CONNECT_TIMEOUT = 5.0

#: How long a command waits for a server that is still importing [s].
STARTUP_WAIT = 30.0

#: The file beside the socket that holds the server's process id (written by :func:`start`).
PID_FILE = "server.pid"

# Largest request accepted [bytes]: arguments, working directory and environment.
_MAX_REQUEST = 1 << 22
_HEADER = struct.Struct("!I")


# --- the command's side -------------------------------------------------------------


def delegate(argv: list[str]) -> int | None:
    """Run ``dualspin ARGV`` in the server named by :data:`SOCKET_ENV`; its exit status.

    ``None`` when there is no server to use: the variable is unset, the socket cannot
    be reached, or the server declines the request (another environment or package);
    the caller then runs the command itself.  While the child runs, SIGINT, SIGTERM and
    SIGHUP sent to this process are passed on to it.
    """
    path = os.environ.get(SOCKET_ENV)
    if not path:
        return None
    sock = _connect(path)
    if sock is None:
        return None
    try:
        mask = os.umask(0o022)
        os.umask(mask)
        request = json.dumps({"argv": list(argv), "cwd": os.getcwd(), "env": dict(os.environ),
                              "umask": mask, "package": _package_dir()}).encode()
        socket.send_fds(sock, [_HEADER.pack(len(request)), request], [0, 1, 2])
        reader = sock.makefile("r", encoding="utf-8")
        first = json.loads(reader.readline() or "{}")
    except (OSError, ValueError):
        sock.close()
        return None
    if "pid" not in first:
        sock.close()
        return None
    child = int(first["pid"])

    def forward(signum, _frame):
        try:
            os.kill(child, signum)
        except ProcessLookupError:
            pass

    previous = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    try:
        sock.settimeout(None)
        line = reader.readline()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        sock.close()
    try:
        return int(json.loads(line)["status"])
    except (ValueError, KeyError, TypeError):
        print(f"dualspin: error: the job server's process {child} for this command ended "
              "without an exit status", file=sys.stderr)
        return 1


def _connect(path: str) -> socket.socket | None:
    """A socket connected to the server at ``path``, or None where there is none.

    A server that :func:`start` started and that is still importing (its process alive,
    its socket not yet listening) is waited for, at most :data:`STARTUP_WAIT` seconds:
    importing in this process instead would take as long and compete with the server
    for the cores.
    """
    deadline = time.monotonic() + STARTUP_WAIT
    while True:
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.settimeout(CONNECT_TIMEOUT)
        try:
            sock.connect(path)
            return sock
        except (FileNotFoundError, ConnectionRefusedError):
            sock.close()
            if time.monotonic() > deadline or not _starting(path):
                return None
            time.sleep(0.02)
        except OSError:
            sock.close()
            return None


def _starting(path: str) -> bool:
    """Whether the server :func:`start` started for the socket ``path`` is still running
    (its process id in :data:`PID_FILE` beside the socket, not a zombie)."""
    try:
        pid = int(Path(path).with_name(PID_FILE).read_text())
        os.kill(pid, 0)
    except (OSError, ValueError):
        return False
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return True
    return state != "Z"


def _package_dir() -> str:
    return str(Path(__file__).resolve().parent)


# --- the workflow's side ----------------------------------------------------------------


def start(log_path: str | os.PathLike | None = None):
    """Start a server (:func:`spawn`) and name it in :data:`SOCKET_ENV` (:func:`publish`),
    so that the jobs this process starts afterwards use it; returns the process."""
    process, path = spawn(log_path)
    publish(path)
    return process


def publish(path: str) -> None:
    """Name the server listening (or about to) at ``path`` in :data:`SOCKET_ENV`."""
    os.environ[SOCKET_ENV] = path


def spawn(log_path: str | os.PathLike | None = None):
    """Start a server for this process's workflow run: ``(process, socket path)``.

    Nothing uses it until :func:`publish` names it in :data:`SOCKET_ENV`: the workflow
    spawns it while Snakemake is still reading the workflow (its imports then overlap
    with the building of the DAG) and publishes it once the run turns out to execute its
    jobs on this machine.  The server's socket is in a new private directory under the system's temporary
    directory; ``log_path`` (default: none) receives the server's own messages.  The
    server runs in a session of its own, so that a Ctrl-C at the terminal reaches each
    job once, through its command, and not a second time directly.  The
    jobs this process starts after :func:`publish` inherit the variable.  Returns at once: the
    server imports for a second or two before it listens, and the commands started
    meanwhile wait for it (:data:`STARTUP_WAIT`); its process id is in :data:`PID_FILE`
    beside the socket, by which they tell a server importing from one that is gone.
    """
    import subprocess
    import tempfile

    directory = tempfile.mkdtemp(prefix="dualspin-jobs-")
    path = os.path.join(directory, "server.sock")
    out = open(log_path, "ab") if log_path else subprocess.DEVNULL
    try:
        process = subprocess.Popen(
            [sys.executable, "-m", "dualspin.jobserver", "--socket", path,
             "--parent", str(os.getpid())],
            stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT if log_path else out,
            start_new_session=True,
            env={**{k: v for k, v in os.environ.items() if k != SOCKET_ENV},
                 **dict.fromkeys(POOL_VARIABLES, "1")})
    finally:
        if log_path:
            out.close()
    Path(directory, PID_FILE).write_text(str(process.pid))
    return process, path


def stop(process, timeout: float = 10.0, path: str | None = None) -> None:
    """Stop the server (the :class:`subprocess.Popen`) that :func:`start` or :func:`spawn`
    returned, remove its socket (``path``, by default the one :data:`SOCKET_ENV` names)
    and forget the variable."""
    import subprocess

    named = os.environ.pop(SOCKET_ENV, None)
    path = path or named
    if process is None:
        return
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    if path:
        pid_file = os.path.join(os.path.dirname(path), PID_FILE)
        for leftover in (path, pid_file, os.path.dirname(path)):
            try:
                os.unlink(leftover) if leftover != os.path.dirname(path) else os.rmdir(leftover)
            except OSError:
                pass


# --- the server ---------------------------------------------------------------------


def preload() -> None:
    """Import what the commands import: every study, kernel, figure and table module,
    the report, the reproduction table and the configuration, without computing."""
    from . import config, cost, paper, reproduction  # noqa: F401
    from .figures import FIGURES
    from .io import read_dataset, write_dataset  # noqa: F401
    from .report import write_report  # noqa: F401
    from .studies import STUDY_FUNCTIONS
    from .studies.kernels import KERNELS

    for registry in (STUDY_FUNCTIONS, FIGURES, KERNELS):
        for name in registry:
            registry[name]
    # Numba imports the implementations of its CPU target (NumPy's array math and
    # linear algebra, which import SciPy's BLAS) when the first compiled function is
    # compiled or loaded from its cache: half a second of every job that integrates.
    # Importing them here starts no thread (Numba's pool starts at the first parallel
    # call, in the child).
    from numba.core.registry import cpu_target

    cpu_target.typing_context.refresh()
    cpu_target.target_context.refresh()


def load_drivers(names=None) -> None:
    """Load the integration drivers that Numba's on-disk cache holds (all, or ``names``),
    so that the jobs forked later find them in memory; say which and how long it took.
    Never compiles (a driver not cached yet is compiled by its ``dualspin kernels`` job,
    and loaded here when that job has finished: :func:`_reap`)."""
    from .studies.kernels import load_cached

    start = time.monotonic()
    loaded = [w.name for w in load_cached(names) if w.how != "ready"]    # not in memory before
    if loaded:
        _say(f"loaded the drivers {', '.join(loaded)} ({time.monotonic() - start:.1f} s)")


def _import_time_environment(env: dict[str, str]) -> dict[str, str]:
    return {k: v for k, v in env.items()
            if k.startswith(IMPORT_TIME_PREFIXES) and k not in CHILD_VARIABLES}


def _decline_reason(request: dict) -> str | None:
    """Why this server cannot run the request as the command would, or ``None``."""
    if request.get("package") != _package_dir():
        return f"another copy of the package ({request.get('package')})"
    theirs = _import_time_environment(request.get("env", {}))
    ours = _import_time_environment(dict(os.environ))
    if theirs != ours:
        keys = sorted(k for k in set(theirs) | set(ours) if theirs.get(k) != ours.get(k))
        return "import-time environment differs: " + ", ".join(keys)
    return None


def _receive(conn: socket.socket) -> tuple[dict, list[int]]:
    """The request and the three file descriptors sent with it."""
    head, fds, _flags, _addr = socket.recv_fds(conn, _HEADER.size, 3)
    if len(head) < _HEADER.size:
        raise ValueError("short request header")
    (size,) = _HEADER.unpack(head[:_HEADER.size])
    if size > _MAX_REQUEST:
        raise ValueError(f"request of {size} bytes")
    body = bytearray()
    while len(body) < size:
        chunk = conn.recv(size - len(body))
        if not chunk:
            raise ValueError("truncated request")
        body += chunk
    return json.loads(body), fds


def _run_child(request: dict, fds: list[int], command) -> int:
    """In the forked child: take over the command's streams and run it; its status."""
    for target, fd in zip((0, 1, 2), fds):
        os.dup2(fd, target)
    for fd in fds:
        if fd > 2:
            os.close(fd)
    os.chdir(request["cwd"])
    os.umask(int(request.get("umask", 0o022)))
    os.environ.clear()
    os.environ.update({k: v for k, v in request["env"].items() if k != SOCKET_ENV})
    time.tzset()                        # TZ, and the temporary directory (TMPDIR), as theirs
    import tempfile

    tempfile.tempdir = None
    threads = os.environ.get("NUMBA_NUM_THREADS")
    if threads:
        import numba

        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    sys.argv = ["dualspin", *request["argv"]]
    try:
        status = command(request["argv"])
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if not isinstance(exc.code, int) and exc.code is not None:
            print(exc.code, file=sys.stderr)
    except BaseException:                     # a bug: the command would print it too
        import traceback

        traceback.print_exc()
        status = 1
    return int(status or 0)


def _exit_status(wait_status: int) -> int:
    if os.WIFSIGNALED(wait_status):
        return 128 + os.WTERMSIG(wait_status)
    return os.WEXITSTATUS(wait_status)


def _send(conn: socket.socket, message: dict) -> None:
    try:
        conn.sendall((json.dumps(message) + "\n").encode())
    except OSError:
        pass


def command_function(entry: str = COMMAND_ENTRY):
    """The function ``"module:name"`` names, imported: what a child runs with the argv."""
    import importlib

    module, _, name = entry.partition(":")
    return getattr(importlib.import_module(module), name)


def serve(path: str, parent: int | None = None, idle: float = IDLE_SECONDS,
          entry: str = COMMAND_ENTRY) -> None:
    """Import, listen on ``path`` and fork a child per request until told to stop.

    A child runs ``entry`` (``"module:function"``, the command line's ``main``) with the
    request's arguments.  Stops on SIGTERM or SIGINT, when process ``parent`` is gone, or
    after ``idle`` seconds without a request; the children still running then receive
    SIGTERM.
    """
    command = command_function(entry)
    preload()
    loads = entry == COMMAND_ENTRY          # the package's own commands integrate
    if loads:
        load_drivers()
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    stopping = []
    signal.signal(signal.SIGCHLD, lambda *_: None)
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(True))
    signal.signal(signal.SIGINT, lambda *_: stopping.append(True))
    old_wakeup = signal.set_wakeup_fd(wake_w)
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path + ".tmp")
    listener.listen(64)
    os.replace(path + ".tmp", path)        # commands see the socket only once it listens
    _say(f"listening on {path} (imports took {time.process_time():.1f} s of CPU)")
    children: dict[int, tuple[socket.socket, float, str]] = {}
    last = time.monotonic()
    try:
        while not stopping:
            if parent is not None and os.getppid() != parent:
                break
            if not children and time.monotonic() - last > idle:
                break
            ready, _, _ = select.select([listener, wake_r], [], [], 1.0)
            if wake_r in ready:
                os.read(wake_r, 4096)
            _reap(children, loads=loads)
            if listener not in ready:
                continue
            conn, _ = listener.accept()
            last = time.monotonic()
            conn.settimeout(CONNECT_TIMEOUT)
            try:
                request, fds = _receive(conn)
            except (OSError, ValueError) as exc:
                _say(f"bad request ({exc})")
                conn.close()
                continue
            reason = _decline_reason(request) if len(fds) == 3 else "no streams"
            line = " ".join(["dualspin", *map(str, request.get("argv", []))])
            if reason is not None:
                for fd in fds:
                    os.close(fd)
                _send(conn, {"declined": reason})
                conn.close()
                _say(f"declined {line}: {reason}")
                continue
            pid = os.fork()
            if pid == 0:                                  # the child
                status = 1
                try:
                    signal.set_wakeup_fd(old_wakeup)
                    for s in (signal.SIGCHLD, signal.SIGTERM):
                        signal.signal(s, signal.SIG_DFL)
                    signal.signal(signal.SIGINT, signal.default_int_handler)
                    listener.close()
                    conn.close()
                    for other, *_ in children.values():
                        other.close()
                    os.close(wake_r)
                    os.close(wake_w)
                    status = _run_child(request, fds, command)
                finally:
                    _flush_and_exit(status)
            for fd in fds:
                os.close(fd)
            _send(conn, {"pid": pid})
            children[pid] = (conn, time.monotonic(), line)
            _say(f"process {pid}: {line}")
    finally:
        listener.close()
        try:
            os.unlink(path)
        except OSError:
            pass
        for pid in list(children):
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + 10.0
        while children and time.monotonic() < deadline:
            _reap(children)
            time.sleep(0.05)


def _reap(children: dict[int, tuple[socket.socket, float, str]], loads: bool = False) -> None:
    """Send each finished child's exit status to its command; with ``loads``, load the
    driver a ``dualspin kernels NAME`` job has just compiled or loaded."""
    while children:
        try:
            pid, wait_status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        entry = children.pop(pid, None)
        if entry is not None:
            conn, started, command = entry
            status = _exit_status(wait_status)
            _send(conn, {"status": status})
            conn.close()
            _say(f"process {pid}: exit status {status} after {time.monotonic() - started:.1f} s")
            words = command.split()
            if loads and status == 0 and words[1:2] == ["kernels"] and len(words) > 2:
                load_drivers([words[2]])


def _say(message: str) -> None:
    """One line of the server's log (its standard output)."""
    print(f"{time.strftime('%H:%M:%S')} dualspin job server: {message}", flush=True)


def _flush_and_exit(status: int) -> None:
    import logging

    try:
        logging.shutdown()
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(status)


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m dualspin.jobserver",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--socket", required=True, help="path of the Unix socket to listen on")
    parser.add_argument("--parent", type=int, default=None,
                        help="exit when the process of this id is gone (the workflow run)")
    parser.add_argument("--idle", type=float, default=IDLE_SECONDS,
                        help=f"exit after this many seconds without a request "
                             f"(default {IDLE_SECONDS:g})")
    parser.add_argument("--entry", default=COMMAND_ENTRY,
                        help=f"module:function each child runs with the command's arguments "
                             f"(default {COMMAND_ENTRY})")
    args = parser.parse_args(argv)
    serve(args.socket, parent=args.parent, idle=args.idle, entry=args.entry)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
