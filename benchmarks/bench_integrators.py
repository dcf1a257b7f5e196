"""Benchmark of record: batched integration of the rocket, the engine against its peers.

On the workload of record (:mod:`workload`: 1000 FP2 trajectories of 7 s, w_y2 from 0 to
60 m/s, rtol 1e-10, atol 1e-12) it times in one run, interleaved, every method of
:mod:`methods`: ``integrate_batch`` on 1 and 2 threads, numbalsoda's DOP853 and LSODA in a
numba ``prange`` loop, diffrax's Dopri8 under ``jax.jit`` + ``vmap``, and two loops over
``scipy.integrate.solve_ivp`` (these on a subset, their time extrapolated linearly).
Every method runs at the same tolerances and its error against an rtol-1e-13 reference
is shown beside its time (equal tolerances, not tuned to equal error).  Then the
right-hand-side evaluation floor (:mod:`floor`) and ``integrate_batch``'s multiple of
it, and its scaling with the number of trajectories.  A peer that is not installed is
skipped with a note (``pip install -e ".[bench]"`` installs them).

    python benchmarks/bench_integrators.py [--quick] [--repeats 5] [--only engine,diffrax]
                                           [--markdown] [--n 1000] [--subset 50]
                                           [--sizes 10,100,1000,10000,100000]
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
import time
from importlib import metadata

import numba
import numpy as np

from dualspin.engine.batch import integrate_batch
from dualspin.sources import source_digest
from dualspin.studies.common import rocket_compiled_system
from floor import EVALS_AT_START, EVALS_PER_ATTEMPT, evaluations, rhs_cost_ns
from methods import Missing, select
from side_by_side import load
from workload import (ACCURACY, ATOL, REF_ATOL, REF_RTOL, ROOT, RTOL, max_error,
                      reference_final_states, spread, workload_of_record)

SIZES = (10, 100, 1000, 10_000, 100_000)
QUICK_MAX_SIZE = 10_000
#: Seconds a cell of the N-scaling may take before its repeats stop (at least one run).
CELL_BUDGET = 15.0
BASELINE = "engine-2t"
VERSIONED = ("dualspin", "numpy", "scipy", "numba", "llvmlite", "numbalsoda", "jax", "jaxlib",
             "diffrax", "equinox")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be an integer >= 1")
    return value


def _sizes(text: str) -> tuple[int, ...]:
    return tuple(_positive_int(t) for t in text.split(",") if t.strip())


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="N-scaling up to 1e4 only; the reference on the subset only")
    ap.add_argument("--repeats", type=_positive_int, default=5,
                    help="timed runs per method (min and median shown; default 5)")
    ap.add_argument("--only", default=None,
                    help="comma list of methods (engine, numbalsoda, diffrax, scipy-numba, "
                         "scipy, or a full name such as engine-2t)")
    ap.add_argument("--markdown", action="store_true", help="print the tables as markdown")
    ap.add_argument("--n", type=_positive_int, default=1000,
                    help="trajectories of the workload (1000 of record)")
    ap.add_argument("--subset", type=_positive_int, default=50,
                    help="trajectories the scipy loops integrate (default 50)")
    ap.add_argument("--sizes", type=_sizes, default=SIZES,
                    help="comma list of N for the scaling of integrate_batch")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes = tuple(s for s in args.sizes if s <= QUICK_MAX_SIZE)
    try:
        args.methods = select(args.only)
    except ValueError as exc:
        ap.error(str(exc))
    return args


# -- output -----------------------------------------------------------------------------------

def table(headers, rows, markdown: bool) -> str:
    """``rows`` under ``headers``, aligned in columns, or as a markdown table."""
    cells = [[str(c) for c in headers]] + [[str(c) for c in row] for row in rows]
    if markdown:
        lines = ["| " + " | ".join(r) + " |" for r in cells]
        lines.insert(1, "|" + "|".join("---" for _ in headers) + "|")
        return "\n".join(lines)
    widths = [max(len(r[j]) for r in cells) for j in range(len(headers))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def say(*text) -> None:
    print(*text, file=sys.stderr, flush=True)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def versions() -> str:
    found = [f"python {platform.python_version()}"]
    for name in VERSIONED:
        try:
            found.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            found.append(f"{name} not installed")
    return ", ".join(found)


def commit() -> str:
    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--", "src"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + (" with local changes under src/" if dirty else "")


# -- the comparison ---------------------------------------------------------------------------

def compare(args, workload, max_threads):
    """Prepare, time (interleaved) and check every selected method; print the table."""
    n = workload.size
    everything, subset = np.arange(n), spread(n, args.subset)
    ref_idx = subset if args.quick else everything
    prepared, notes = [], []
    for m in args.methods:
        if m.needs_threads > max_threads:
            notes.append(f"{m.name}: skipped, needs {m.needs_threads} numba threads, "
                         f"this machine has {max_threads}")
            continue
        idx = subset if m.subset else everything
        say(f"preparing {m.name} ...")
        start = time.perf_counter()
        try:
            run, note = m.prepare(workload, idx)
        except Missing as exc:
            notes.append(f"{m.name}: skipped, {exc}")
            continue
        prepared.append((m, idx, run, time.perf_counter() - start))
        if note:
            notes.append(f"{m.name}: {note}")

    say(f"reference on {ref_idx.size} trajectories (solve_ivp DOP853, rtol {REF_RTOL:g}, "
        f"atol {REF_ATOL:g}) ...")
    ref, ref_seconds = reference_final_states(workload, ref_idx)

    times = {m.name: [] for m, *_ in prepared}
    finals = {}
    for r in range(args.repeats):                       # interleaved: load hits all alike
        say(f"timed round {r + 1} of {args.repeats}")
        for m, idx, run, _ in prepared:
            start = time.perf_counter()
            final = run()
            times[m.name].append((time.perf_counter() - start) * n / idx.size)
            finals.setdefault(m.name, final)

    base = min(times[BASELINE]) if BASELINE in times else None
    rows = []
    for m, idx, run, setup in prepared:
        t = np.array(times[m.name])
        err, compared = max_error(finals[m.name], idx, ref, ref_idx)
        timed = f"{idx.size}" + (f" (scaled to {n})" if idx.size < n else "")
        rows.append([m.name, m.label, m.threads, timed, f"{t.min():.3f}", f"{np.median(t):.3f}",
                     f"{t.min() / base:.2f}" if base else "-", f"{setup:.2f}",
                     f"{err:.2e}", compared, "yes" if err <= ACCURACY else "no"])
    print(f"\n## Integrators: {n} FP2 trajectories of {workload.t_end:g} s, "
          f"rtol {RTOL:g}, atol {ATOL:g}\n")
    print(table(["method", "what", "threads", "trajectories timed", "min [s]", "median [s]",
                 f"x {BASELINE} (min)", "set-up [s]", "max error", "compared",
                 f"<= {ACCURACY:g}"], rows, args.markdown))
    print(f"\nTimes are wall seconds for all {n} trajectories over {args.repeats} interleaved "
          f"rounds; a method timed on fewer trajectories is scaled linearly to {n} "
          "(extrapolated). Set-up: compile or cache load before the first timed run, apart. "
          f"Every method at rtol {RTOL:g}, atol {ATOL:g} (equal tolerances, errors shown, not "
          f"tuned to equal error). Max error: largest |final state - reference| [rad, rad/s] "
          f"over the trajectories 'compared', the reference being solve_ivp DOP853 at rtol "
          f"{REF_RTOL:g}, atol {REF_ATOL:g} ({ref_seconds:.1f} s).")
    for note in notes:
        print(f"- {note}")
    return times


def evaluation_floor(args, workload, times, max_threads) -> None:
    """Evaluations per trajectory of integrate_batch, the rhs cost, the floor, the multiple."""
    system = rocket_compiled_system()
    sol = integrate_batch(system, workload.vectors, workload.x0, workload.t_end, rtol=RTOL,
                          atol=ATOL)
    evals = evaluations(sol.n_steps, sol.n_rejected)
    sampled = integrate_batch(system, workload.vectors, workload.x0, workload.t_end, rtol=RTOL,
                              atol=ATOL, sample_interval=workload.t_end / 20)
    states = sampled.samples.reshape(-1, workload.x0.size)
    params = np.repeat(workload.vectors, sampled.sample_time.size, axis=0)
    keep = np.all(np.isfinite(states), axis=1)
    cost_min, cost_median = rhs_cost_ns(states[keep], params[keep], args.repeats)
    rows = []
    for threads in (1, 2):
        name = f"engine-{threads}t"
        if threads > max_threads or name not in times:
            continue
        floor_s = evals.sum() * cost_min * 1e-9 / threads
        t = np.array(times[name])
        rows.append([name, f"{floor_s:.3f}", f"{t.min():.3f}", f"{t.min() / floor_s:.1f}",
                     f"{np.median(t) / floor_s:.1f}"])
    print(f"\n## Evaluation floor of integrate_batch ({workload.size} trajectories)\n")
    print(f"- evaluations per trajectory: mean {evals.mean():.1f}, min {evals.min()}, "
          f"max {evals.max()} ({EVALS_PER_ATTEMPT} per step attempt + {EVALS_AT_START}; steps "
          f"mean {sol.n_steps.mean():.1f}, rejected mean {sol.n_rejected.mean():.2f})")
    print(f"- one rocket_rhs_compiled call in a compiled loop: min {cost_min:.1f} ns, median "
          f"{cost_median:.1f} ns ({states[keep].shape[0]} states of the workload, one thread)")
    print("- floor = evaluations x cost (min) / threads\n")
    print(table(["run", "floor [s]", "time min [s]", "x floor (min)", "x floor (median)"], rows,
                args.markdown))


def scaling(args, max_threads) -> None:
    """integrate_batch on N trajectories of the workload, 1 and 2 threads, interleaved."""
    system = rocket_compiled_system()
    thread_counts = [t for t in (1, 2) if t <= max_threads]
    rows = []
    for size in args.sizes:
        w = workload_of_record(size)
        say(f"scaling: N = {size}")
        runs = {t: [] for t in thread_counts}
        for _ in range(args.repeats):
            for t in thread_counts:
                if runs[t] and sum(runs[t]) > CELL_BUDGET:
                    continue
                numba.set_num_threads(t)
                start = time.perf_counter()
                integrate_batch(system, w.vectors, w.x0, w.t_end, rtol=RTOL, atol=ATOL)
                runs[t].append(time.perf_counter() - start)
        for t in thread_counts:
            r = np.array(runs[t])
            rows.append([size, t, r.size, f"{r.min():.4f}", f"{np.median(r):.4f}",
                         f"{size / r.min():,.0f}"])
    print("\n## N-scaling of integrate_batch (the workload with N trajectories)\n")
    print(table(["N", "threads", "runs", "min [s]", "median [s]", "trajectories/s (min)"], rows,
                args.markdown))
    print(f"\nRuns: up to {args.repeats}, fewer where a cell's runs passed {CELL_BUDGET:g} s.")


def main(argv=None) -> None:
    args = parse_args(argv)
    load_before = load()
    max_threads = min(2, numba.config.NUMBA_NUM_THREADS)
    workload = workload_of_record(args.n)
    print("# Benchmark of record: batched integration of the dual-spin rocket\n")
    print(f"- date: {datetime.datetime.now().astimezone().isoformat(timespec='seconds')}")
    print(f"- machine: {cpu_model()}, {os.cpu_count()} cores, numba threads available "
          f"{numba.config.NUMBA_NUM_THREADS}")
    print(f"- code: commit {commit()}; engine source digest "
          f"{source_digest('dualspin.engine.batch')[:12]}")
    print(f"- versions: {versions()}")
    print(f"- load average (1, 5, 15 min) before: {load_before}")

    times = compare(args, workload, max_threads)
    engine_runs = [name for name in times if name.startswith("engine-")]
    if engine_runs:
        evaluation_floor(args, workload, times, max_threads)
        if args.sizes:
            scaling(args, max_threads)
    try:
        layer = numba.threading_layer()
    except ValueError:                      # no parallel function has run
        layer = "unused"
    print(f"\n- numba threading layer: {layer}")
    print(f"- load average (1, 5, 15 min) after: {load()}")


if __name__ == "__main__":
    main()
