r"""Batched, compiled, adaptive integration of many trajectories at once.

Each of ``N`` trajectories ``x_i' = f(x_i, p_i)``, ``x_i(0) = x0_i`` — its own
parameter vector, initial state and step-size sequence — is integrated over
``[0, t_end]`` [s] by the Dormand–Prince 8(5,3) method (DOP853), compiled with
Numba and run in parallel over the trajectories, one thread per core.  One trajectory reproduces
``scipy.integrate.solve_ivp(method="DOP853")`` up to rounding: same tableau,
error norm, step control, initial step and dense output.

Method
------
Explicit Runge–Kutta pair of order 8 with 12 stages (the 13th evaluation,
``f(y_{n+1})``, is reused as the first stage of the next step), with embedded
estimators of orders 5 and 3 (HNW I, §II.10).  With the stages ``K_j``,
``e5 = h Σ_j E5_j K_j``, ``e3 = h Σ_j E3_j K_j`` and the scale
``sc_i = atol_i + rtol·max(|y_i|, |y_{n+1,i}|)``, the error norm is

.. math::  \mathrm{err} = \frac{\|e5/sc\|^2}{\sqrt{n\,(\|e5/sc\|^2 + 0.01\,\|e3/sc\|^2)}}

(never larger than the 5th-order estimate; as ``e5 = O(h⁶)`` and ``e3 = O(h⁴)``
it behaves like ``h⁸``).  A step is accepted when ``err < 1``; the next step is

.. math::  h_{new} = h \cdot \min\bigl(10, \max(0.2,\; 0.9\,\mathrm{err}^{-1/8})\bigr),

with no increase right after a rejection.  The first step follows HNW I, §II.4
(SciPy's ``select_initial_step``); a step shorter than ten ulps of ``t`` is a
failure.  Between steps the solution is a polynomial of degree 7 (order-7 dense
output, three extra stages, computed only for steps that need it): samples,
saved states, divergence times and section crossings all come from it, the step
sequence itself is never clipped to them (only to ``t_end``).

Stop events
-----------
* ``divergence(x, p) > 0`` (or non-finite): the first root of ``g`` along the
  dense output of that step, to ``1e-12`` relative in time; status 1.  ``g`` is
  watched at the end of every accepted step; a system that bounds its growth
  (``CompiledSystem.divergence_lipschitz``) has it evaluated only where that bound
  cannot show ``g ≤ 0``, with the same results.
* The state (or ``f``) becomes non-finite: trial steps are rejected and shrunk
  as in SciPy; when the step underflows this way the trajectory is divergent at
  the last accepted, finite step; status 1.
* Step underflow with finite values, or ``max_steps`` step attempts
  (accepted + rejected, as Hairer's ``NMAX``): status 2.

After a stop the samples and saved states are NaN.  A divergent trajectory is a
result, never an exception.

Poincaré section
----------------
``section(x, p)`` is watched at the ends of every accepted step; a sign change
from ``< 0`` to ``≥ 0`` (direction +1), from ``> 0`` to ``≤ 0`` (−1) or either (0)
is located on the dense output (Illinois method, ``1e-12`` relative in time).
Two crossings inside one step (a grazing pass) cancel out and are missed, as
with ``solve_ivp`` events.  A system may declare its sections (``sections``): its
driver then carries all of them, and its plain trajectories and every one of its
sections share that one driver, compiled once.

Shapes and units
----------------
Times are in seconds (the time unit of the right-hand side).  ``N`` trajectories,
``n`` states, ``m`` parameters, ``S`` samples, ``K`` saved times, ``C`` crossings.

Compilation
-----------
The driver is specialised to the system's functions (they are called directly) and
to its dimension ``n`` (every loop over the components has a constant trip count),
and compiled at the first call for that system; it is then kept for the process and
written to Numba's on-disk cache, so a new process loads it instead of
compiling.  The cache entry is named by a digest of everything the driver is
built from — the source closures of the modules defining the system's functions
and the ``@njit`` functions they call, their frozen globals, the Python, NumPy,
Numba and llvmlite versions (:func:`dualspin.engine._dop853.driver_key`) — so it
is never stale.  Hence the rule for the kernels of a system: plain ``@njit``,
no ``cache=True`` of their own (the module docstring of
:mod:`dualspin.engine._dop853` says why).  Closures are never cached on disk.

The logger ``dualspin.engine.batch`` says at INFO, before a driver is compiled,
that it will be and about how long it takes (known beforehand from Numba's cache
index), and afterwards the time the compile or the load from the cache took; at
DEBUG it reports each compiled call's trajectories for a progress display.  The
engine prints nothing itself.

References
----------
E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I:
Nonstiff Problems*, 2nd ed., Springer 1993: §II.4 (step-size control, starting
step), §II.5 (the Dormand–Prince 8(5,3) pair), §II.6 (dense output) and §II.10
(the code DOP853: its error estimate and step-size control).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any, Callable

import numba
import numpy as np
from numba.core.dispatcher import Dispatcher
from numba.core.typing.typeof import Purpose, typeof

from . import _dop853
from ._dop853 import STATUS_DIVERGED, STATUS_FAILED, STATUS_OK

__all__ = ["CompiledSystem", "BatchSolution", "integrate_batch", "sample_grid", "STATUS_OK",
           "STATUS_DIVERGED", "STATUS_FAILED", "NotCached", "cached_only"]

_EPS = float(np.finfo(float).eps)
_MIN_RTOL = 100.0 * _EPS   # SciPy's floor on rtol: below it the step control is noise


@dataclass(frozen=True)
class CompiledSystem:
    """An autonomous ODE ``x' = f(x, p)`` given by compiled kernels.

    Attributes
    ----------
    rhs:
        ``@njit`` function ``rhs(x, p, out) -> None``: ``x`` float64 (n,), ``p``
        float64 (m,) ordered as ``parameter_names``; writes ``dx/dt`` [state unit/s]
        into ``out`` (n,).  All three are contiguous work buffers of the
        integrator: only ``out`` may be written.  With ``time_dependent`` it is
        ``rhs(t, x, p, out)``, ``t`` the time since the start of the run [s].
    state_names:
        Names of the ``n`` state components, in order.
    parameter_names:
        Names of the ``m`` parameters, in the order of ``p``.
    divergence:
        Optional ``@njit`` function ``g(x, p) -> float``; the trajectory has
        diverged once ``g > 0``.
    divergence_lipschitz:
        Optional bound on how fast ``g`` changes with the state: ``n`` weights
        ``w_i ≥ 0`` [unit of g per state unit] such that
        ``|g(x) − g(x′)| ≤ ‖w∘(x − x′)‖₂`` for all states (``w_i = 0`` where ``g``
        does not depend on ``x_i``).  With it the integrator evaluates ``g`` only
        where the bound cannot show ``g ≤ 0``: after an evaluation ``g(x_ref)``, not
        again while ``‖w∘(x − x_ref)‖₂ ≤ −g(x_ref)`` (less a millionth), so that far from the
        bound the check costs a distance instead of ``g``.  The results are those
        of evaluating ``g`` at every step.  None: ``g`` at every step.
    sections:
        The system's Poincaré sections, ``@njit`` functions ``s(x, p) -> float`` (at
        most :data:`dualspin.engine._dop853.MAX_SECTIONS`), compiled into its one
        driver: integrating with any of them, or with none, runs that driver.  A
        section passed to :func:`integrate_batch` that is not among them has a driver
        of its own.
    time_dependent:
        Whether ``rhs`` takes the time first (``x' = f(t, x, p)``, a gust history say);
        False for an autonomous system.  The equilibrium, Hopf and periodic-orbit
        analyses need an autonomous one.
    odd_parameters:
        Optional point symmetry: ``odd_parameters(p)`` names the parameters ``R``
        reverses in ``f(−x, R p) = −f(x, p)``, ``g(−x, R p) = g(x, p)``, or returns
        None where ``p`` breaks the symmetry (:mod:`dualspin.engine.symmetry`).  The
        threshold search then searches a problem and its reflection once.
    """

    rhs: Any
    state_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    divergence: Any = None
    divergence_lipschitz: Any = None
    sections: tuple = ()
    odd_parameters: Any = None
    time_dependent: bool = False

    def __post_init__(self):
        # Accept lists for the names but store tuples: the system is hashable.
        object.__setattr__(self, "state_names", _names("state_names", self.state_names))
        object.__setattr__(self, "parameter_names",
                           _names("parameter_names", self.parameter_names))
        if not self.state_names:
            raise ValueError("state_names is empty: a system needs at least one state")
        _require_njit("rhs", self.rhs, "rhs(t, x, p, out) -> None" if self.time_dependent
                      else "rhs(x, p, out) -> None")
        object.__setattr__(self, "time_dependent", bool(self.time_dependent))
        if self.divergence is not None:
            _require_njit("divergence", self.divergence, "g(x, p) -> float")
        sections = tuple(self.sections)
        for k, fn in enumerate(sections):
            _require_njit(f"sections[{k}]", fn, "s(x, p) -> float")
        if len(sections) > _dop853.MAX_SECTIONS or len(set(sections)) != len(sections):
            raise ValueError(f"sections: {len(sections)} functions given; must be at most "
                             f"{_dop853.MAX_SECTIONS}, each once")
        object.__setattr__(self, "sections", sections)
        if self.divergence_lipschitz is not None:
            object.__setattr__(self, "divergence_lipschitz",
                               _lipschitz(self.divergence_lipschitz, self.state_names,
                                          self.divergence))

    @property
    def dimension(self) -> int:
        """Number of states ``n``."""
        return len(self.state_names)

    @property
    def n_parameters(self) -> int:
        """Number of parameters ``m``."""
        return len(self.parameter_names)

    def index(self, name: str) -> int:
        """Position of the state ``name`` in ``x``."""
        try:
            return self.state_names.index(name)
        except ValueError:
            raise ValueError(f"unknown state {name!r}; the states are "
                             f"{', '.join(self.state_names)}") from None

    def parameter_index(self, name: str) -> int:
        """Position of the parameter ``name`` in ``p``."""
        try:
            return self.parameter_names.index(name)
        except ValueError:
            allowed = ", ".join(self.parameter_names) or "(none)"
            raise ValueError(f"unknown parameter {name!r}; the parameters are "
                             f"{allowed}") from None


@dataclass(frozen=True)
class BatchSolution:
    """Result of :func:`integrate_batch` for ``N`` trajectories.

    Attributes
    ----------
    sample_time:
        (S,) sample times ``transient + k·sample_interval`` [s].
    samples:
        (N, S, n) states at ``sample_time``; NaN after a stop.
    save_time:
        (K,) the requested ``save_times`` [s], in the order given.
    saved:
        (N, K, n) states at ``save_time``; NaN after a stop.
    final_time:
        (N,) ``t_end``, or the time of divergence / failure [s].
    final_state:
        (N, n) state at ``final_time`` (at the located root for a bound crossing,
        at the last accepted step otherwise).
    status:
        (N,) int8: 0 reached ``t_end``, 1 diverged (bound crossed or non-finite),
        2 solver failure (step underflow or ``max_steps``).
    t_diverged:
        (N,) ``final_time`` where ``status != 0``, NaN elsewhere [s].
    n_steps, n_rejected:
        (N,) accepted and rejected steps.
    crossing_time:
        (N, C) section crossing times after the transient [s], NaN padded.
    crossing_state:
        (N, C, n) states at the crossings, NaN padded.
    n_crossings:
        (N,) number of crossings stored (at most C).
    """

    sample_time: np.ndarray
    samples: np.ndarray
    save_time: np.ndarray
    saved: np.ndarray
    final_time: np.ndarray
    final_state: np.ndarray
    status: np.ndarray
    t_diverged: np.ndarray
    n_steps: np.ndarray
    n_rejected: np.ndarray
    crossing_time: np.ndarray
    crossing_state: np.ndarray
    n_crossings: np.ndarray

    @property
    def diverged(self) -> np.ndarray:
        """(N,) bool: the trajectory stopped before ``t_end`` (status 1 or 2)."""
        return self.status != STATUS_OK


# One compiled driver per (rhs, divergence, sections, dimension, Lipschitz bound or not)
# and process.  The lock also serialises integrate_batch calls from several threads of
# the caller's: each call already uses every thread of the pool.
_DRIVERS: dict[tuple, Any] = {}
_WATCHED: dict[tuple, "_WatchedDriver"] = {}
_LOCK = threading.RLock()
_POOLS: dict[int, ThreadPoolExecutor] = {}


def _pool(threads: int) -> ThreadPoolExecutor:
    """The process's pool of ``threads`` threads that run the drivers (made at first use)."""
    if threads not in _POOLS:
        _POOLS[threads] = ThreadPoolExecutor(max_workers=threads,
                                             thread_name_prefix="dualspin-batch")
    return _POOLS[threads]

#: What the integrator tells: at INFO, before and after a driver is compiled or loaded
#: from the on-disk cache (what a person waiting should see; the record attribute
#: ``kernels`` is "compiling", "compiled" or "loaded"); at DEBUG, after each compiled
#: call, with the record attributes ``trajectories`` and ``trajectory_seconds``
#: (trajectories × ``t_end`` [s]) for a progress display.
log = logging.getLogger(__name__)

#: Wall time [s] announced for compiling one driver.  Measured on a 2-core machine:
#: 7.5 s for the rocket, 8.1 s with a Poincaré section, 8.8 s for its variational
#: equations when the machine is idle; about 11.5 s each when two compile side by side.
COMPILE_SECONDS = 15.0


def _cached_on_disk(dispatcher, signature) -> bool | None:
    """Whether Numba's on-disk cache holds a current entry of ``dispatcher`` for ``signature``.

    Numba's own test, made before loading: the index file of the function's qualified
    name exists, was written by this Numba version for the current source stamp, and
    names a data file for this signature, target and bytecode, which exists.  None
    when it cannot tell (a Numba whose cache is laid out otherwise).
    """
    try:
        cache = dispatcher._cache
        key = cache._index_key(signature, dispatcher.targetctx.codegen())
        name = cache._cache_file._load_index().get(key)
        return name is not None and os.path.isfile(os.path.join(cache._cache_file._cache_path,
                                                                name))
    except Exception:                       # noqa: BLE001 - a private API: unknown is fine
        return None


class NotCached(RuntimeError):
    """A driver would have to be compiled where :func:`cached_only` allows loading only."""


_CACHED_ONLY = threading.local()


@contextmanager
def cached_only():
    """Within the block, a driver that Numba's on-disk cache does not hold is not
    compiled: its first call raises :class:`NotCached` instead (in this thread).  For a
    process that loads what is ready and must not spend seconds compiling."""
    before = getattr(_CACHED_ONLY, "on", False)
    _CACHED_ONLY.on = True
    try:
        yield
    finally:
        _CACHED_ONLY.on = before


class _WatchedDriver:
    """A compiled driver that says when it compiles and how many trajectories it has run."""

    def __init__(self, dispatcher, label: str, disk_cached: bool):
        self.dispatcher = dispatcher
        self.label = label
        self.disk_cached = disk_cached

    def __call__(self, blocks, *args):
        """Run the driver on ``args`` (``order`` left out) once per block of trajectory
        indices in ``blocks``, the blocks side by side in threads."""
        signature = tuple(typeof(a, Purpose.argument) for a in (*args[:2], blocks[0], *args[2:]))
        if signature not in self.dispatcher.overloads:
            self._compile(signature)
        if len(blocks) == 1:
            self.dispatcher(*args[:2], blocks[0], *args[2:])
        else:
            runs = [_pool(len(blocks)).submit(self.dispatcher, *args[:2], block, *args[2:])
                    for block in blocks]
            for run in runs:
                run.result()
        if log.isEnabledFor(logging.DEBUG):
            rows, t_end = args[0].shape[0], float(args[2])
            log.debug("integrated %d trajectories over %g s", rows, t_end,
                      extra={"trajectories": rows, "trajectory_seconds": rows * t_end})

    def _compile(self, signature) -> None:
        cached = _cached_on_disk(self.dispatcher, signature) if self.disk_cached else False
        if cached is not True and getattr(_CACHED_ONLY, "on", False):
            raise NotCached(f"integration kernels for {self.label}: not in the on-disk cache")
        if cached is False:
            where = ("once per machine" if self.disk_cached
                     else "in every process (its functions cannot be cached on disk)")
            log.info("compiling integration kernels for %s, %s, about %.0f s", self.label,
                     where, COMPILE_SECONDS, extra={"kernels": "compiling"})
        start = time.perf_counter()
        self.dispatcher.compile(signature)
        seconds = time.perf_counter() - start
        if self.dispatcher.stats.cache_hits.get(signature, 0):
            log.info("loaded integration kernels for %s from the cache (%.1f s)", self.label,
                     seconds, extra={"kernels": "loaded"})
        else:
            log.info("compiled integration kernels for %s in %.1f s", self.label, seconds,
                     extra={"kernels": "compiled"})


def _driver_label(system: CompiledSystem, sections: tuple) -> str:
    """The system's name in the messages: its right-hand side and the events it watches."""
    label = getattr(system.rhs, "__name__", "rhs")
    names = ", ".join(getattr(s, "__name__", "") for s in sections)
    events = [f"divergence {getattr(system.divergence, '__name__', '')}".rstrip()
              if system.divergence is not None else "",
              (f"sections {names}" if len(sections) > 1 else f"section {names}")
              if sections else ""]
    events = [e for e in events if e]
    return f"{label} ({', '.join(events)})" if events else label


def _driver_for(system: CompiledSystem, section):
    """The driver that integrates ``system`` watching ``section`` (None: no section),
    and the index of ``section`` among the driver's sections (−1 for none): the
    system's own driver, unless ``section`` is not one of its ``sections``."""
    if section is None or section in system.sections:
        sections = system.sections
    else:
        sections = (section,)
    index = sections.index(section) if section is not None else -1
    lipschitz = system.divergence_lipschitz is not None
    key = (system.rhs, system.divergence, sections, system.dimension, lipschitz,
           system.time_dependent)
    with _LOCK:
        if key not in _DRIVERS:
            driver, disk_cached = _dop853.build_driver(system.rhs, system.divergence, sections,
                                                       system.dimension, lipschitz,
                                                       system.time_dependent)
            _DRIVERS[key] = driver
            _WATCHED[key] = _WatchedDriver(driver, _driver_label(system, sections), disk_cached)
        return _WATCHED[key], index


def integrate_batch(system: CompiledSystem, params, x0, t_end: float, *,
                    sample_interval: float | None = None, transient: float = 0.0,
                    save_times=(), section=None, section_direction: int = 1,
                    max_crossings: int = 0, rtol: float = 1e-10,
                    atol: float | np.ndarray = 1e-12, max_steps: int = 5_000_000,
                    progress: Callable[[int, int], Any] | None = None,
                    chunk_size: int = 1024) -> BatchSolution:
    """Integrate ``N`` trajectories of ``system`` over ``[0, t_end]`` [s] with DOP853.

    Parameters
    ----------
    system:
        The compiled system.
    params:
        (N, m) or (m,) parameter vectors, ordered as ``system.parameter_names``.
    x0:
        (N, n) or (n,) initial states; a single row is broadcast against ``params``
        (and vice versa).
    t_end:
        End time > 0 [s].
    sample_interval:
        Spacing [s] of the samples ``transient + k·sample_interval ≤ t_end``
        (``k = 0, 1, …``); None for no samples.
    transient:
        Start [s] of the sample grid and of crossing recording, in ``[0, t_end]``.
    save_times:
        Times [s] in ``[0, t_end]``, any order, at which to save the state.
    section:
        Optional ``@njit`` ``s(x, p) -> float`` defining a Poincaré section ``s = 0``.
    section_direction:
        +1 record crossings from ``s < 0`` to ``s ≥ 0``; −1 the reverse; 0 both.
    max_crossings:
        Crossings stored per trajectory (≥ 1 with a section, 0 without).
    rtol, atol:
        Relative and absolute tolerances (``atol`` a number or (n,) numbers > 0).
    max_steps:
        Step attempts (accepted + rejected) per trajectory before status 2.
    progress:
        Optional ``progress(done, total)``, called after each chunk.
    chunk_size:
        Trajectories per compiled call (the granularity of ``progress``).

    Returns
    -------
    BatchSolution

    Raises
    ------
    ValueError
        For any invalid argument, before anything is integrated.
    """
    if not isinstance(system, CompiledSystem):
        raise ValueError(f"system must be a CompiledSystem, got {type(system).__name__}")
    n, m = system.dimension, system.n_parameters
    t_end = _number("t_end", t_end, lambda v: v > 0.0, "a finite number > 0 [s]")
    params = _rows("params", params, m, "parameters", system.parameter_names)
    x0 = _rows("x0", x0, n, "states", system.state_names)
    params, x0 = _broadcast(params, x0)
    N = x0.shape[0]

    rtol = _number("rtol", rtol, lambda v: _MIN_RTOL <= v < 1.0,
                   f"a finite number in [{_MIN_RTOL:.3g}, 1)")
    atol = _atol(atol, n)

    transient = _number("transient", transient, lambda v: 0.0 <= v <= t_end,
                        f"a finite number in [0, t_end = {t_end!r}] [s]")
    sample_time = sample_grid(sample_interval, transient, t_end)
    save_time = _save_times(save_times, t_end)
    save_order = np.argsort(save_time, kind="stable").astype(np.int64)
    save_sorted = np.ascontiguousarray(save_time[save_order])

    if section is not None:
        _require_njit("section", section, "s(x, p) -> float")
    section_direction = _integer("section_direction", section_direction)
    if section_direction not in (-1, 0, 1):
        raise ValueError(f"section_direction = {section_direction!r}: must be -1, 0 or +1")
    max_crossings = _integer("max_crossings", max_crossings)
    if section is None and max_crossings != 0:
        raise ValueError(f"max_crossings = {max_crossings!r} but no section is given: "
                         "pass section=s(x, p) or max_crossings=0")
    if section is not None and max_crossings < 1:
        raise ValueError(f"max_crossings = {max_crossings!r}: must be an integer >= 1 "
                         "when a section is given")
    max_steps = _integer("max_steps", max_steps)
    if max_steps < 1:
        raise ValueError(f"max_steps = {max_steps!r}: must be an integer >= 1")
    chunk_size = _integer("chunk_size", chunk_size)
    if chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size!r}: must be an integer >= 1")
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be None or a callable progress(done, total), "
                         f"got {type(progress).__name__}")

    S, K, C = sample_time.size, save_time.size, max_crossings
    samples = np.full((N, S, n), np.nan)
    saved = np.full((N, K, n), np.nan)
    final_time = np.empty(N)
    final_state = np.empty((N, n))
    status = np.empty(N, dtype=np.int8)
    n_steps = np.zeros(N, dtype=np.int64)
    n_rejected = np.zeros(N, dtype=np.int64)
    crossing_time = np.full((N, C), np.nan)
    crossing_state = np.full((N, C, n), np.nan)
    n_crossings = np.zeros(N, dtype=np.int64)

    lipschitz = np.ascontiguousarray(system.divergence_lipschitz if
                                     system.divergence_lipschitz is not None else np.zeros(n))
    if N:
        driver, section_index = _driver_for(system, section)
        # One trajectory is one block: not asking Numba its thread count then keeps its
        # threading layer unlaunched (a process that forks, the job server, loads the
        # drivers so).
        threads = numba.get_num_threads() if N > 1 else 1
        for start in range(0, N, chunk_size):
            stop = min(start + chunk_size, N)
            count = stop - start
            # Every threads-th trajectory to each thread, so that each thread's share
            # samples the whole chunk (sweeps are ordered by parameter, and so is
            # their cost).
            blocks = [np.arange(k, count, threads, dtype=np.int64)
                      for k in range(min(threads, count))]
            rows = slice(start, stop)
            with _LOCK:
                driver(blocks, params[rows], x0[rows], t_end, transient,
                       sample_time, save_sorted, save_order, section_direction,
                       section_index, rtol, atol,
                       lipschitz, max_steps, samples[rows], saved[rows], final_time[rows],
                       final_state[rows], status[rows], n_steps[rows], n_rejected[rows],
                       crossing_time[rows], crossing_state[rows], n_crossings[rows])
            if progress is not None:
                progress(stop, N)

    t_diverged = np.where(status != STATUS_OK, final_time, np.nan)
    return BatchSolution(sample_time, samples, save_time, saved, final_time, final_state,
                         status, t_diverged, n_steps, n_rejected, crossing_time,
                         crossing_state, n_crossings)


# -- validation helpers --------------------------------------------------------------------
def _names(label: str, names) -> tuple[str, ...]:
    if isinstance(names, str):
        raise ValueError(f"{label} = {names!r}: must be a sequence of names, not one string")
    out = tuple(names)
    if not all(isinstance(s, str) and s for s in out):
        raise ValueError(f"{label} = {out!r}: must all be non-empty strings")
    if len(set(out)) != len(out):
        raise ValueError(f"{label} = {out!r}: names must be unique")
    return out


def _require_njit(label: str, function, signature: str) -> None:
    if not isinstance(function, Dispatcher):
        raise ValueError(f"{label} must be a numba @njit function {signature}, got "
                         f"{function!r}")


def _lipschitz(weights, state_names: tuple[str, ...], divergence) -> tuple[float, ...]:
    """``divergence_lipschitz`` as a tuple of ``n`` finite weights ``≥ 0``, validated."""
    n = len(state_names)
    if divergence is None:
        raise ValueError(f"divergence_lipschitz = {weights!r} but no divergence is given: it "
                         "bounds the divergence function g")
    try:
        arr = np.array(weights, dtype=np.float64)
    except (TypeError, ValueError):
        arr = np.array([np.nan])
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or not np.all(arr >= 0.0):
        raise ValueError(f"divergence_lipschitz = {weights!r}: must be {n} finite numbers >= 0, "
                         f"one per state ({', '.join(state_names)})")
    return tuple(float(w) for w in arr)


def _number(label: str, value, ok: Callable[[float], bool], requirement: str) -> float:
    """``value`` as a float if it is a finite real number satisfying ``ok``."""
    number = float(value) if isinstance(value, Real) and not isinstance(value, bool) else None
    if number is None or not np.isfinite(number) or not ok(number):
        raise ValueError(f"{label} = {value!r}: must be {requirement}")
    return number


def _integer(label: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (Integral, np.integer)):
        raise ValueError(f"{label} = {value!r}: must be an integer")
    return int(value)


def _rows(label: str, value, width: int, what: str, names: tuple[str, ...]) -> np.ndarray:
    """``value`` as a C-contiguous float64 (N, width) array, validated."""
    listed = f"({', '.join(names)})" if names else "(none)"
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{label} must be numbers, shape (N, {width}) or ({width},): "
                         f"{exc}") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2:
        raise ValueError(f"{label} has shape {arr.shape}: must be (N, {width}) or ({width},), "
                         f"the system has {width} {what} {listed}")
    if arr.shape[1] != width:
        raise ValueError(f"{label} has {arr.shape[1]} columns, system has {width} {what} "
                         f"{listed}")
    bad = ~np.all(np.isfinite(arr), axis=1)
    if np.any(bad):
        raise ValueError(f"{label} must be finite (row {int(np.argmax(bad))}: "
                         f"{arr[int(np.argmax(bad))].tolist()})")
    return np.ascontiguousarray(arr)


def _broadcast(params: np.ndarray, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    Np, Nx = params.shape[0], x0.shape[0]
    if Np == Nx:
        return params, x0
    if Np == 1:
        return np.ascontiguousarray(np.broadcast_to(params, (Nx, params.shape[1]))), x0
    if Nx == 1:
        return params, np.ascontiguousarray(np.broadcast_to(x0, (Np, x0.shape[1])))
    raise ValueError(f"params has {Np} rows but x0 has {Nx} rows: they must match, or one "
                     "of them must be a single row to broadcast")


def _atol(atol, n: int) -> np.ndarray:
    try:
        arr = np.array(atol, dtype=np.float64)
    except (TypeError, ValueError):
        arr = np.array([np.nan])
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(np.isfinite(arr)) or not np.all(arr > 0):
        raise ValueError(f"atol = {atol!r}: must be a finite number > 0, or {n} such numbers "
                         "(one per state)")
    return np.ascontiguousarray(arr)


def sample_grid(sample_interval, transient: float, t_end: float) -> np.ndarray:
    """The sample times ``transient + k·sample_interval ≤ t_end`` [s] of :func:`integrate_batch`.

    Empty for ``sample_interval=None``.
    """
    if sample_interval is None:
        return np.empty(0)
    dt = _number("sample_interval", sample_interval, lambda v: v > 0.0,
                 "None or a finite number > 0 [s]")
    # The tolerance keeps the last sample when (t_end − transient)/dt is an integer
    # up to rounding; that sample is then placed exactly at t_end.
    count = int(np.floor((t_end - transient) / dt + 1e-9)) + 1
    return np.minimum(transient + dt * np.arange(count), t_end)


def _save_times(save_times, t_end: float) -> np.ndarray:
    try:
        arr = np.array(save_times, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"save_times = {save_times!r}: must be a sequence of times [s]") from None
    arr = np.atleast_1d(arr)
    if arr.ndim != 1:
        raise ValueError(f"save_times has shape {arr.shape}: must be a 1-D sequence of times")
    bad = ~(np.isfinite(arr) & (arr >= 0.0) & (arr <= t_end))
    if np.any(bad):
        raise ValueError(f"save_times = {arr[bad].tolist()}: must be finite and within "
                         f"[0, t_end = {t_end!r}] [s]")
    return np.ascontiguousarray(arr)
