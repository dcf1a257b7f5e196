r"""The integrators compared by the benchmark, each behind one interface.

A :class:`Method` prepares itself for a workload and a set of trajectory indices
(``prepare``: imports, compiles, checks; raises :class:`Missing` when a peer is not
installed) and returns a runner: a call without arguments that integrates those
trajectories over ``[0, t_end]`` at the workload's tolerances and returns their final
states, (len(indices), 4).  The set-up time (compiling, or loading from a cache) is what
``prepare`` takes; the runner is what is timed.

Methods
-------
``engine-1t``, ``engine-2t``
    :func:`dualspin.engine.batch.integrate_batch` on 1 and 2 numba threads.
``numbalsoda-dop853``, ``numbalsoda-lsoda``
    numbalsoda's DOP853 (a C++ port of Hairer's code) and LSODA, one trajectory per iteration of a
    numba ``prange`` loop on 2 threads, the right-hand side a ``cfunc`` calling
    :func:`dualspin.model.compiled.rocket_rhs_compiled`.
``diffrax-dopri8``
    diffrax ``Dopri8`` with a ``PIDController`` at the same tolerances, ``jax.vmap``
    over the parameter sets under ``jax.jit``, float64; the right-hand side is the JAX
    port :mod:`jax_rocket`, checked against the model's kernel first.
``scipy-numba``
    a Python loop over ``solve_ivp`` (DOP853) with the numba-compiled rhs.
``scipy``
    a Python loop over ``solve_ivp`` (DOP853) with the NumPy rhs :func:`dualspin.model.rhs`.

The two scipy loops integrate a subset only (``subset=True``); the benchmark scales their
time to the whole workload.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass
from typing import Callable

import numba
import numpy as np
from numba import carray, cfunc, njit, prange, types
from scipy.integrate import solve_ivp

from dualspin.engine.batch import integrate_batch
from dualspin.model import rhs as numpy_rhs
from dualspin.model.compiled import PARAMETER_NAMES, rocket_rhs_compiled
from dualspin.studies.common import rocket_compiled_system
from workload import RTOL, ATOL, Workload, solve_ivp_final

Runner = Callable[[], np.ndarray]
#: What ``prepare`` returns: the runner and a note for the table ("" for none).
Prepared = tuple[Runner, str]
_M = len(PARAMETER_NAMES)
#: Largest relative difference allowed between the JAX port and the model's kernel.
JAX_RHS_MATCH = 1e-12


class Missing(Exception):
    """A peer is not installed (the message says which package and how to get it)."""


@dataclass(frozen=True)
class Method:
    name: str
    label: str
    threads: str
    prepare: Callable[[Workload, np.ndarray], Prepared]
    subset: bool = False
    #: numba threads the method needs (the engine's 2-thread run on a 1-core machine cannot).
    needs_threads: int = 1


def _require(*modules: str):
    """Import ``modules`` or raise :class:`Missing` naming the first absent one."""
    loaded = []
    for name in modules:
        try:
            loaded.append(importlib.import_module(name))
        except ImportError as exc:
            raise Missing(f"{name} is not installed ({exc}); pip install -e \".[bench]\"") from None
    return loaded


# -- the engine -----------------------------------------------------------------------------

def _engine(threads: int):
    def prepare(workload: Workload, indices: np.ndarray) -> Prepared:
        system = rocket_compiled_system()
        params = workload.vectors[indices]
        numba.set_num_threads(threads)
        integrate_batch(system, params[:2], workload.x0, 0.01, rtol=RTOL, atol=ATOL)

        def run() -> np.ndarray:
            numba.set_num_threads(threads)
            sol = integrate_batch(system, params, workload.x0, workload.t_end, rtol=RTOL, atol=ATOL)
            return np.where(sol.status[:, None] == 0, sol.final_state, np.nan)
        return run, ""
    return prepare


# -- numbalsoda ---------------------------------------------------------------------------

def _numbalsoda(which: str, threads: int):
    def prepare(workload: Workload, indices: np.ndarray) -> Prepared:
        (nb_soda,) = _require("numbalsoda")
        solver = getattr(nb_soda, which)

        @cfunc(types.void(types.double, types.CPointer(types.double),
                          types.CPointer(types.double), types.CPointer(types.double)))
        def rhs_c(t, u, du, p):
            rocket_rhs_compiled(carray(u, (4,)), carray(p, (_M,)), carray(du, (4,)))

        @njit(parallel=True)
        def loop(address, params, x0, t_end, rtol, atol):
            n = params.shape[0]
            final = np.empty((n, x0.size))
            t_eval = np.array([0.0, t_end])
            for i in prange(n):
                usol, ok = solver(address, x0.copy(), t_eval, params[i].copy(), rtol, atol,
                                  100_000_000)
                if ok:
                    final[i] = usol[-1]
                else:
                    final[i] = np.nan
            return final

        params = np.ascontiguousarray(workload.vectors[indices])
        numba.set_num_threads(threads)
        loop(rhs_c.address, params[:2], workload.x0, 0.01, RTOL, ATOL)

        def run() -> np.ndarray:
            numba.set_num_threads(threads)
            return loop(rhs_c.address, params, workload.x0, workload.t_end, RTOL, ATOL)
        return run, ""
    return prepare


# -- diffrax ------------------------------------------------------------------------------

@njit
def compiled_rhs_many(states, params):
    """(K, 4) ``rocket_rhs_compiled`` of each row of ``states`` with that row of ``params``."""
    out = np.empty_like(states)
    for k in range(states.shape[0]):
        rocket_rhs_compiled(states[k], params[k], out[k])
    return out


def check_jax_rhs(rhs_jax, jax, workload: Workload) -> float:
    """Largest relative difference of the JAX rhs from the model's kernel; raises above 1e-12.

    Compared at 4096 states drawn with |δ1|, |δ2| ≤ 0.5 rad, |ω| ≤ 2 rad/s, over the
    workload's parameter sets (cycled), relative to ``max(1, |f|)`` per component.
    """
    rng = np.random.default_rng(20250808)
    k = 4096
    states = rng.uniform(-1.0, 1.0, (k, 4)) * np.array([0.5, 0.5, 2.0, 2.0])
    params = np.ascontiguousarray(workload.vectors[np.arange(k) % workload.size])
    expected = compiled_rhs_many(states, params)
    got = np.asarray(jax.jit(jax.vmap(lambda x, p: rhs_jax(0.0, x, p)))(states, params))
    diff = float(np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))))
    if not diff <= JAX_RHS_MATCH:
        raise RuntimeError(f"the JAX right-hand side departs from rocket_rhs_compiled by {diff:.3g} "
                           f"(relative), more than {JAX_RHS_MATCH:g}: the diffrax timing would "
                           "compare another model")
    return diff


def _diffrax(workload: Workload, indices: np.ndarray) -> Prepared:
    jax, diffrax = _require("jax", "diffrax")
    jax.config.update("jax_enable_x64", True)
    import jax_rocket

    difference = check_jax_rhs(jax_rocket.rocket_rhs_jax, jax, workload)
    term = diffrax.ODETerm(jax_rocket.rocket_rhs_jax)
    solver = diffrax.Dopri8()
    controller = diffrax.PIDController(rtol=RTOL, atol=ATOL)
    x0 = jax.numpy.asarray(workload.x0)

    def final_state(p):
        sol = diffrax.diffeqsolve(term, solver, t0=0.0, t1=workload.t_end, dt0=None, y0=x0,
                                  args=p, stepsize_controller=controller,
                                  saveat=diffrax.SaveAt(t1=True), max_steps=1_000_000,
                                  throw=False)
        ok = sol.result == diffrax.RESULTS.successful
        return jax.numpy.where(ok, sol.ys[-1], jax.numpy.nan)

    params = jax.numpy.asarray(workload.vectors[indices])
    start = time.perf_counter()
    compiled = jax.jit(jax.vmap(final_state)).lower(params).compile()
    compile_s = time.perf_counter() - start

    def run() -> np.ndarray:
        return np.asarray(compiled(params).block_until_ready())
    return run, (f"XLA compile {compile_s:.1f} s; JAX rhs = model rhs to {difference:.1g} "
                 f"(relative, <= {JAX_RHS_MATCH:g})")


# -- scipy --------------------------------------------------------------------------------

def _scipy_numba(workload: Workload, indices: np.ndarray) -> Prepared:
    solve_ivp_final(workload, int(indices[0]), 1e-3, 1e-6)       # compile the rhs

    def run() -> np.ndarray:
        return np.array([solve_ivp_final(workload, int(k), RTOL, ATOL) for k in indices])
    return run, ""


def _scipy_numpy(workload: Workload, indices: np.ndarray) -> Prepared:
    points = [workload.point(int(k)) for k in indices]

    def final(p):
        sol = solve_ivp(lambda _t, x: numpy_rhs(x, p), (0.0, workload.t_end), workload.x0,
                        method="DOP853", rtol=RTOL, atol=ATOL)
        return sol.y[:, -1] if sol.status == 0 else np.full(4, np.nan)

    def run() -> np.ndarray:
        return np.array([final(p) for p in points])
    return run, ""


METHODS: tuple[Method, ...] = (
    Method("engine-2t", "integrate_batch (dualspin DOP853)", "2", _engine(2), needs_threads=2),
    Method("engine-1t", "integrate_batch (dualspin DOP853)", "1", _engine(1)),
    Method("numbalsoda-dop853", "numbalsoda dop853, prange", "2", _numbalsoda("dop853", 2),
           needs_threads=2),
    Method("numbalsoda-lsoda", "numbalsoda lsoda, prange", "2", _numbalsoda("lsoda", 2),
           needs_threads=2),
    Method("diffrax-dopri8", "diffrax Dopri8, jit + vmap", "XLA", _diffrax),
    Method("scipy-numba", "solve_ivp DOP853, numba rhs, loop", "1", _scipy_numba, subset=True),
    Method("scipy", "solve_ivp DOP853, NumPy rhs, loop", "1", _scipy_numpy, subset=True),
)


def select(only: str | None) -> list[Method]:
    """The methods named in the comma list ``only`` (a name or its prefix before ``-``).

    ``engine`` selects both engine runs, ``numbalsoda`` both numbalsoda solvers; None
    selects every method.
    """
    if only is None:
        return list(METHODS)
    tokens = [t.strip() for t in only.split(",") if t.strip()]
    names = [m.name for m in METHODS]
    chosen = []
    for token in tokens:
        hits = [m for m in METHODS if m.name == token or m.name.startswith(token + "-")]
        if not hits:
            raise ValueError(f"--only: unknown method {token!r}; the methods are "
                             f"{', '.join(names)} (or engine, numbalsoda, diffrax)")
        chosen += [m for m in hits if m not in chosen]
    if not chosen:
        raise ValueError(f"--only = {only!r} names no method; the methods are {', '.join(names)}")
    return [m for m in METHODS if m in chosen]
