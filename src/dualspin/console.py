"""What a person at the console sees of a ``dualspin`` command, and what goes to its log.

Three places, each with its own share:

* **standard output**: the command's result, one line (:func:`done_line`): what was
  made, its key result and the wall time, e.g.
  ``threshold/mz2_wind60: thr.mz2.wy60 = 21.51 rad-3 (1 of 3 claims) in 6.2 s``;
* **standard error**: what a person waiting must see (:func:`is_notice`): warnings,
  errors, and the integrator's notices that its kernels are being compiled (once per
  machine) and how long that took, or, for a run by hand, that they were loaded from
  the cache; and, for a run by hand, a progress bar (:class:`ProgressBar`);
* **the log file** (``--log FILE``): everything at INFO with timestamps: the study's
  progress messages, the notices, the result line, and the traceback of an
  unexpected error.

Without a log file and without a bar, the details go to standard error as well, as
they always did.  With a log file, Python's warnings (raised inside libraries) go to
the log only.
"""

from __future__ import annotations

import logging
import math
import sys
from pathlib import Path

from .units import unit_label

__all__ = ["ENGINE_LOGGER", "configure_logging", "is_notice", "ProgressBar", "result_summary",
           "done_line", "log_file"]

#: The integrator's logger (:mod:`dualspin.engine.batch`): INFO for compile notices,
#: DEBUG with ``trajectory_seconds`` after each compiled call.
ENGINE_LOGGER = "dualspin.engine.batch"
LOG_FORMAT = "%(asctime)s dualspin %(levelname)s %(message)s"
DATE_FORMAT = "%H:%M:%S"
#: Longest note of a claim in the result line [characters].
MESSAGE_WIDTH = 60
#: Longest study message shown beside the bar [characters].
BAR_MESSAGE_WIDTH = 32
#: The bar against the estimate, an upper bound: so is the time left shown.
BAR_FORMAT = ("{desc} {percentage:3.0f}%|{bar:20}| {n_fmt}/{total_fmt} traj-s "
              "[{elapsed}, at most {remaining} left{postfix}]")
#: Without an estimate: the time so far, and the work done once there is some.
CLOCK_FORMAT = "{desc} [{elapsed}{postfix}]"
COUNTER_FORMAT = "{desc} {n_fmt} traj-s [{elapsed}{postfix}]"

# The handlers this module installed (on the root logger), replaced at each call.
_HANDLERS: list[logging.Handler] = []
_LOG_FILE: list[str] = []


def is_notice(record: logging.LogRecord, *, loads: bool = True) -> bool:
    """A record the console shows even when the details go elsewhere.

    Warnings and errors of the package, and what the integrator says at INFO: that it
    is compiling its kernels and how long that took, and (with ``loads``) that it
    loaded them from the cache.  Not the warnings Python raises inside libraries, and
    not a record marked ``console=False`` (an error the command reports on the console
    in its own words).
    """
    if getattr(record, "console", True) is False or record.name == "py.warnings":
        return False
    if record.levelno >= logging.WARNING:
        return True
    if record.name != ENGINE_LOGGER or record.levelno < logging.INFO:
        return False
    return loads or getattr(record, "kernels", None) != "loaded"


class _ConsoleHandler(logging.Handler):
    """Standard error as it is at each record (a test may swap it), past any live bar."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            from tqdm import tqdm

            tqdm.write(self.format(record), file=sys.stderr)
        except Exception:                   # noqa: BLE001 - logging must never raise
            self.handleError(record)


def configure_logging(*, label: str, log_path: str | None = None, quiet: bool = False,
                      details_to_console: bool = True) -> None:
    """Route the package's logging for one command.

    ``label`` (``study/case``, a figure's name) prefixes the notices on the console;
    ``log_path`` is the log file, written anew (its folder is made); ``quiet`` shows
    warnings only on the console; ``details_to_console`` sends every INFO record to
    standard error too (otherwise only :func:`is_notice` records).  Calling it again
    replaces what an earlier call installed.
    """
    root = logging.getLogger()
    for handler in _HANDLERS:
        root.removeHandler(handler)
        handler.close()
    _HANDLERS.clear()
    _LOG_FILE.clear()
    # With a log file, Python's warnings go there; without one they stay Python's own.
    logging.captureWarnings(log_path is not None)

    console = _ConsoleHandler(logging.WARNING if quiet else logging.INFO)
    if details_to_console:
        console.setFormatter(logging.Formatter(LOG_FORMAT, DATE_FORMAT))
        console.addFilter(lambda r: getattr(r, "console", True) is not False
                          and r.name != "py.warnings")
    else:
        # A job of the workflow (a log file) keeps the console to what is worth a line
        # in a run of fifty jobs: a compile is, a load from the cache (0.2 s) is not.
        loads = log_path is None
        console.setFormatter(logging.Formatter(f"{label}: %(message)s"))
        console.addFilter(lambda record: is_notice(record, loads=loads))
    _HANDLERS.append(console)
    if log_path is not None:
        path = Path(log_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        file = logging.FileHandler(path, mode="w", encoding="utf-8")
        file.setLevel(logging.INFO)
        file.setFormatter(logging.Formatter(LOG_FORMAT, DATE_FORMAT))
        _HANDLERS.append(file)
        _LOG_FILE.append(str(log_path))
    for handler in _HANDLERS:
        root.addHandler(handler)
    root.setLevel(logging.INFO)


def log_file() -> str | None:
    """The log file of the current command, if it has one."""
    return _LOG_FILE[0] if _LOG_FILE else None


class _EngineProgress(logging.Handler):
    """Hands the integrator's per-call DEBUG records to a bar."""

    def __init__(self, bar: "ProgressBar"):
        super().__init__(logging.DEBUG)
        self.bar = bar

    def emit(self, record: logging.LogRecord) -> None:
        seconds = getattr(record, "trajectory_seconds", None)
        if seconds is not None:
            self.bar.advance(float(seconds))


class ProgressBar:
    """A tqdm bar on standard error over the simulated time a job integrates.

    The unit is the trajectory-second (one trajectory integrated over one second of
    simulated time, as :mod:`dualspin.cost` counts the work); ``total`` is the
    estimate of the job's trajectory-seconds, an upper bound (None or 0 when unknown:
    the bar then counts without an end).  The time left is tqdm's, the work still to
    do at the rate so far, and as the estimate assumes the most work a study can do
    (every rung of a threshold's end-time ladder, no early divergence), it is shown
    as *at most*.  The study's progress messages appear beside it (:meth:`message`).
    Used as a context manager; disabled, it does nothing.
    """

    def __init__(self, label: str, total: float | None, *, enabled: bool):
        self.enabled = enabled
        self.bar = None
        self._handler = _EngineProgress(self)
        self._level = logging.NOTSET
        if enabled:
            from tqdm import tqdm

            total = float(total) if total is not None and math.isfinite(total) and total > 0 \
                else None
            self.bar = tqdm(total=total, desc=label, unit="traj-s", unit_scale=True,
                            file=sys.stderr, dynamic_ncols=True, leave=False, mininterval=0.2,
                            bar_format=BAR_FORMAT if total is not None else CLOCK_FORMAT)

    def __enter__(self) -> "ProgressBar":
        if self.enabled:
            engine = logging.getLogger(ENGINE_LOGGER)
            self._level = engine.level
            engine.setLevel(logging.DEBUG)
            engine.addHandler(self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self.enabled:
            engine = logging.getLogger(ENGINE_LOGGER)
            engine.removeHandler(self._handler)
            engine.setLevel(self._level)
            self.bar.close()

    def advance(self, trajectory_seconds: float) -> None:
        """Count ``trajectory_seconds`` of work done [s]; the total grows if it is passed."""
        if self.bar is None:
            return
        if self.bar.total is None:
            self.bar.bar_format = COUNTER_FORMAT
        elif self.bar.n + trajectory_seconds > self.bar.total:
            self.bar.total = self.bar.n + trajectory_seconds
        self.bar.update(trajectory_seconds)

    def message(self, text: str) -> None:
        """Show the study's latest progress message beside the bar."""
        if self.bar is not None:
            short = text if len(text) <= BAR_MESSAGE_WIDTH else \
                text[:BAR_MESSAGE_WIDTH - 1] + "…"
            self.bar.set_postfix_str(short, refresh=False)


# -- the result line ----------------------------------------------------------------------
def _number(value: float) -> str:
    return f"{value:.4g}" if math.isfinite(value) else "nan"


def _claim_text(ds, i: int) -> str:
    """``id = value unit`` and what qualifies it: ``holds``/``fails`` for a qualitative
    check, the first clause of the note where the value is NaN."""
    cid = str(ds["claim"].values[i])
    value = float(ds["claim_value"].values[i])
    unit = unit_label(str(ds["claim_unit"].values[i])) if "claim_unit" in ds else ""
    text = f"{cid} = {_number(value)}" + (f" {unit}" if unit else "")
    qualifiers = []
    if "claim_pass" in ds:
        passed = float(ds["claim_pass"].values[i])
        if math.isfinite(passed):
            qualifiers.append("holds" if passed else "fails")
    if not math.isfinite(value) and "claim_note" in ds:
        note = str(ds["claim_note"].values[i]).split(";")[0].strip()
        if note:
            qualifiers.append(note if len(note) <= MESSAGE_WIDTH
                              else note[:MESSAGE_WIDTH - 1] + "…")
    return text, qualifiers


def _status_text(ds) -> str | None:
    """``N <dim>s: k meaning, ...`` of the first variable with CF flags, if any."""
    import numpy as np      # here: the command line imports this module before it knows its job

    for var in ds.data_vars.values():
        meanings = str(var.attrs.get("flag_meanings", "")).split()
        values = np.asarray(var.attrs.get("flag_values", []))
        if not meanings or len(meanings) != values.size or var.ndim != 1:
            continue
        data = np.asarray(var.values)
        counts = [f"{int(np.sum(data == v))} {m.replace('_', ' ')}"
                  for v, m in zip(values.tolist(), meanings) if np.any(data == v)]
        return f"{data.size} {var.dims[0]}s: {', '.join(counts) or 'none'}"
    return None


def result_summary(ds) -> str:
    """The key result of a study's Dataset in a few words.

    Its first claim (``claim_value`` with the ``claim`` id and ``claim_unit``), and
    how many it has; for a Dataset without claims, how its trajectories ended (the
    counts of its first variable with CF ``flag_meanings``), else its sizes.
    """
    n_claims = ds.sizes.get("claim", 0) if "claim_value" in ds else 0
    if n_claims:
        text, qualifiers = _claim_text(ds, 0)
        if n_claims > 1:
            qualifiers.append(f"1 of {n_claims} claims")
        return text + (f" ({'; '.join(qualifiers)})" if qualifiers else "")
    status = _status_text(ds)
    if status is not None:
        return status
    sizes = ", ".join(f"{k} {v}" for k, v in ds.sizes.items())
    return f"no claims ({sizes or 'scalars only'})"


def done_line(label: str, what: str, seconds: float) -> str:
    """``label: what in 6.2 s``: the one line a command prints when it is done."""
    return f"{label}: {what} in {seconds:.1f} s"
