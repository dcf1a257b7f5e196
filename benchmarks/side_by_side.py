"""What the benchmarks that time the engine against a loop share: the load average, the
repeated timing and the table of the two (the loop's sample is ``workload.spread``)."""

from __future__ import annotations

import os
import statistics
import time

__all__ = ["load", "repeated", "print_engine_and_loop"]


def load() -> str:
    """The load averages over 1, 5 and 15 min."""
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def repeated(run, repeats: int):
    """``run()`` ``repeats`` times: (the wall times [s], the last result)."""
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - start)
    return times, result


def print_engine_and_loop(times, runs: int, loop_time: float, loop_label: str) -> None:
    """The markdown table of the engine's times (min and median) and the loop's scaled
    time, per trajectory over ``runs`` trajectories, with the ratio."""
    best = min(times)
    print("| method | min [s] | median [s] | per trajectory [ms] | ratio to engine |")
    print("|---|---|---|---|---|")
    print(f"| engine (2 numba threads) | {best:.1f} | {statistics.median(times):.1f} | "
          f"{1e3 * best / runs:.3f} | 1 |")
    print(f"| {loop_label} | {loop_time:.0f} | | {1e3 * loop_time / runs:.2f} | "
          f"{loop_time / best:.0f}x |")
