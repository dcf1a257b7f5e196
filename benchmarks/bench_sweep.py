"""Benchmark: a 1000-value wind sweep of 7-s FP2 trajectories, engine against a scipy loop.

Both sides integrate the same trajectories (FP2 of config/config.yaml, initial state of
the configuration, w_y2 from 0 to 60 m/s, linear aerodynamics):

* the engine: ``dualspin.engine.batch.integrate_batch`` — DOP853 compiled with numba,
  all trajectories in one call, parallel over the cores;
* the straightforward approach: a Python loop over ``scipy.integrate.solve_ivp``
  (DOP853, rtol 1e-9) calling the vectorised NumPy right-hand side.

Accuracy is matched first: on every 50th trajectory both final states are compared with
a tight reference (solve_ivp, rtol 1e-13, atol 1e-15) and must lie within 1e-6 rad.
Then both are timed on the whole sweep, side by side in this run (the engine's compile
time is reported separately, and included in a second ratio).

    python benchmarks/bench_sweep.py [--n 1000] [--scipy-n 1000]

With ``--scipy-n`` below ``--n`` the scipy loop is timed on that many trajectories and
its total is extrapolated linearly (said so in the output).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from dualspin import config as cfg
from dualspin.model import rhs
from dualspin.model.compiled import parameter_vector
from dualspin.studies.common import rocket_compiled_system

ROOT = Path(__file__).resolve().parents[1]
T_END = 7.0
ENGINE_RTOL, ENGINE_ATOL = 1e-10, 1e-12
SCIPY_RTOL, SCIPY_ATOL = 1e-9, 1e-12
MATCH = 1e-6  # rad, rad/s


def scipy_final(p, x0, rtol, atol):
    sol = solve_ivp(lambda _t, x: rhs(x, p), (0.0, T_END), x0, method="DOP853",
                    rtol=rtol, atol=atol)
    return sol.y[:, -1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="number of parameter values")
    ap.add_argument("--scipy-n", type=int, default=None,
                    help="trajectories timed with the scipy loop (default: all)")
    args = ap.parse_args()
    n, n_scipy = args.n, args.scipy_n or args.n

    config = cfg.load_config(ROOT / "config" / "config.yaml")
    base = cfg.parameters_for(config, "FP2")
    x0 = cfg.initial_state(config)
    winds = np.linspace(0.0, 60.0, n)
    system = rocket_compiled_system()
    pv = parameter_vector(base.replace(wy2=winds), cfg.divergence_bound(config))
    params = [base.replace(wy2=float(w)) for w in winds]
    print(f"{n} FP2 trajectories of {T_END:g} s, w_y2 in [0, 60] m/s; "
          f"{os.cpu_count()} cores; numba threads {os.environ.get('NUMBA_NUM_THREADS', 'all')}")

    from dualspin.engine.batch import integrate_batch

    t = time.perf_counter()
    integrate_batch(system, pv[:2], x0, 0.01, rtol=ENGINE_RTOL, atol=ENGINE_ATOL)
    compile_s = time.perf_counter() - t

    t = time.perf_counter()
    sol = integrate_batch(system, pv, x0, T_END, rtol=ENGINE_RTOL, atol=ENGINE_ATOL)
    engine_s = time.perf_counter() - t
    assert not sol.diverged.any(), "the benchmark sweep should stay bounded"

    t = time.perf_counter()
    scipy_states = [scipy_final(params[k], x0, SCIPY_RTOL, SCIPY_ATOL) for k in range(n_scipy)]
    scipy_s = (time.perf_counter() - t) * n / n_scipy

    check = np.arange(0, n, 50)
    ref = np.array([scipy_final(params[k], x0, 1e-13, 1e-15) for k in check])
    err_engine = np.max(np.abs(sol.final_state[check] - ref))
    err_scipy = np.max(np.abs(np.array(scipy_states)[check[check < n_scipy]] - ref[check < n_scipy]))

    print(f"accuracy against rtol 1e-13 on {check.size} trajectories: engine {err_engine:.2e}, "
          f"scipy loop {err_scipy:.2e} (both must be < {MATCH:g})")
    print(f"engine  (DOP853 compiled, batched, rtol {ENGINE_RTOL:g}): {engine_s:8.3f} s  "
          f"(+ {compile_s:.2f} s first-call compile/cache load)")
    label = "" if n_scipy == n else f", extrapolated from {n_scipy}"
    print(f"scipy   (solve_ivp DOP853 loop, rtol {SCIPY_RTOL:g}{label}): {scipy_s:8.3f} s")
    print(f"speed-up: {scipy_s / engine_s:.0f}x  (including compile: "
          f"{scipy_s / (engine_s + compile_s):.0f}x)")
    if max(err_engine, err_scipy) >= MATCH:
        raise SystemExit("accuracy not matched: the comparison is void")


if __name__ == "__main__":
    main()
