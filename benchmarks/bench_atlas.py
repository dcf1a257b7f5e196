r"""The atlas benchmark: 10⁴ threshold bisections of 14-s trajectories, side by side.

The workload: the critical m_z2 of the FP2 rocket of ``config/config.yaml`` on a grid of
``side × side`` winds (w_y2, w_z2) over [35, 60]² m/s (10⁴ problems at ``side = 100``),
each bracketed in [0, 60] rad⁻³ to 0.005 rad⁻³ from the configuration's initial state,
every trajectory over 14 s at rtol 1e-10, atol 1e-12 (the stability-boundary maps of
the boundary study, at a resolution no study default runs).

The methods:

``engine``
    :func:`dualspin.engine.thresholds.critical_values`: every problem's probes of a
    round integrated in one batch on the numba threads (2 here), bisection per problem.
``scipy-loop``
    what a user writes without the engine: per problem, bisection by hand over
    ``solve_ivp`` (DOP853, the compiled right-hand side, a terminal event at the
    divergence bound), problem after problem.  It runs on ``--sample`` problems spread
    over the grid and its time is scaled to all of them (the table says so).

Both find the same brackets up to the integrators' rounding: the script compares the
engine's critical values with the loop's on the sample.  It prints the load average
before and after; run it on a quiet machine.

    python benchmarks/bench_atlas.py                 # 10^4 problems, 3 repeats
    python benchmarks/bench_atlas.py --side 20 --repeats 1 --sample 4   # a quick look
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from dualspin import case_inputs  # noqa: E402
from dualspin import config as cfg  # noqa: E402
from dualspin.engine.thresholds import critical_values  # noqa: E402
from dualspin.model import total_angle_of_attack  # noqa: E402
from dualspin.model.compiled import parameter_vector  # noqa: E402
from dualspin.studies.common import rocket_compiled_system  # noqa: E402
from dualspin.studies.outcomes import DETECTION_MARGIN  # noqa: E402
from side_by_side import load, print_engine_and_loop, repeated  # noqa: E402
from workload import ATOL, CONFIG, RTOL, rocket_rhs_scipy, spread  # noqa: E402

T_END = 14.0                       # s
LOWER, UPPER, TOLERANCE = 0.0, 60.0, 0.005   # rad-3
WINDS = (35.0, 60.0)               # m/s, each component


def problems(side: int):
    """(K, m) parameter vectors of the grid, the initial state and the bound [rad]."""
    config = cfg.load_config(CONFIG)
    bound = math.radians(config["divergence_bound"]["value"]) - DETECTION_MARGIN
    w = np.linspace(*WINDS, side)
    wy, wz = (a.ravel() for a in np.meshgrid(w, w, indexing="ij"))
    base = case_inputs.parameters_for(config, "FP2")
    vectors = np.array([parameter_vector(base.replace(wy2=a, wz2=b), bound)
                        for a, b in zip(wy, wz)])
    return vectors, case_inputs.initial_state(config), bound


def engine(vectors, x0):
    return critical_values(rocket_compiled_system(), vectors, "cm_alpha3", LOWER, UPPER, x0,
                           T_END, tolerance=TOLERANCE)


def _diverges(p, x0, bound) -> bool:
    def event(t, x, p):
        return float(total_angle_of_attack(x[0], x[1])) - bound

    event.terminal = True
    sol = solve_ivp(rocket_rhs_scipy, (0.0, T_END), x0, method="DOP853", rtol=RTOL, atol=ATOL,
                    args=(p,), events=event)
    return sol.status == 1


def scipy_bisection(p, x0, bound, index) -> tuple[float, float]:
    """One problem's bracket by hand: (lower, upper), NaN when the ends show no change."""
    lo, hi = LOWER, UPPER
    q = p.copy()

    def at(v):
        q[index] = v
        return _diverges(q, x0, bound)

    if at(lo) or not at(hi):
        return math.nan, math.nan
    while hi - lo > TOLERANCE:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if at(mid) else (mid, hi)
    return lo, hi


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--side", type=int, default=100, help="grid side (side^2 problems)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sample", type=int, default=6, help="problems the scipy loop solves")
    args = ap.parse_args(argv)
    print(f"load average before: {load()}")
    vectors, x0, bound = problems(args.side)
    k = len(vectors)
    engine(vectors[:2], x0)                                 # compile or load the driver
    times, result = repeated(lambda: engine(vectors, x0), args.repeats)
    runs = result.probe_value.size
    index = rocket_compiled_system().parameter_index("cm_alpha3")
    sample = spread(k, args.sample)
    start = time.perf_counter()
    loop = [scipy_bisection(vectors[i], x0, bound, index) for i in sample]
    loop_time = (time.perf_counter() - start) / sample.size * k
    agree = max(abs(0.5 * (a + b) - result.critical[i]) for (a, b), i in zip(loop, sample))
    print(f"{k} problems, {runs} trajectories of {T_END:g} s, tolerance {TOLERANCE} rad-3; "
          f"{int(np.sum(np.isfinite(result.critical)))} bracketed")
    print_engine_and_loop(times, runs, loop_time, f"scipy-loop (bisection by hand, "
                          f"{sample.size} problems, scaled to {k})")
    print(f"largest difference of the critical values on the sample: {agree:.2g} rad-3 "
          f"(tolerance {TOLERANCE})")
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
