r"""The turbulence benchmark: 10⁵ turbulent 7-s trajectories, side by side.

The workload: the FP2 rocket of ``config/config.yaml`` with m_z2 = 30 rad⁻³ in a mean
vertical wind of 45 m/s (below its §4.4 threshold of about 50 m/s) plus severe Dryden
turbulence at the apex (σ from MIL-F-8785C at 13 km, L = 533.4 m; ``--terms`` cosines
per component over u = ωL/V up to ``--u-max``), each trajectory its own gust history
from (seed, index), over 7 s from the configuration's initial state at rtol 1e-10, atol
1e-12, stopped at the divergence bound.

The methods:

``engine``
    :func:`dualspin.engine.batch.integrate_batch` of the time-dependent system
    (:func:`dualspin.model.gusts.rocket_gust_rhs_compiled`) on 2 numba threads.
``scipy-loop``
    ``solve_ivp`` (DOP853) over the same gust histories, the same compiled right-hand
    side, a terminal event at the bound, trajectory after trajectory.  It runs on
    ``--sample`` trajectories spread over the batch and its time is scaled to all of
    them (the table says so).

The script checks that both give the same outcome and final state (to 1e-6) on the
sample, and prints the load average before and after; run it on a quiet machine.

    python benchmarks/bench_turbulence.py                          # 10^5, 3 repeats
    python benchmarks/bench_turbulence.py -n 2000 --repeats 1 --sample 4   # a quick look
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
from dualspin.engine.batch import integrate_batch  # noqa: E402
from dualspin.model import total_angle_of_attack  # noqa: E402
from dualspin.model import turbulence as tb  # noqa: E402
from dualspin.model.compiled import parameter_vector  # noqa: E402
from dualspin.model.gusts import gust_parameter_vector, rocket_gust_rhs_compiled  # noqa: E402
from dualspin.studies.common import rocket_gust_compiled_system  # noqa: E402
from dualspin.studies.outcomes import DETECTION_MARGIN  # noqa: E402
from side_by_side import load, print_engine_and_loop, repeated  # noqa: E402
from workload import ATOL, CONFIG, RTOL, spread  # noqa: E402

T_END = 7.0            # s
MEAN_WIND = 45.0       # m/s, w_y2
ALTITUDE = 13_000.0    # m, the apex
SEED = 20251222


def workload(n: int, terms: int, u_max: float):
    """(N, m) parameter vectors, the initial state, the bound [rad] and σ [m/s]."""
    config = cfg.load_config(CONFIG)
    bound = math.radians(config["divergence_bound"]["value"]) - DETECTION_MARGIN
    base = case_inputs.parameters_for(config, "FP2", cm_alpha3=30.0, wy2=MEAN_WIND)
    sigma = tb.intensity(ALTITUDE, "severe")
    gusts = tb.realise_many(SEED, np.arange(n), sigma=sigma, length=tb.scale_length(ALTITUDE),
                            speed=base.speed, terms=terms, u_max=u_max)
    rocket = parameter_vector(base, bound)
    vectors = np.array([gust_parameter_vector(rocket, tb.GustHistory(
        gusts.amplitude[k], gusts.frequency[k], gusts.phase[k])) for k in range(n)])
    return vectors, case_inputs.initial_state(config), bound, sigma


def scipy_run(p, x0, bound):
    """(status 0 or 1, final state) of one trajectory by solve_ivp."""
    def rhs(t, x):
        out = np.empty(4)
        rocket_gust_rhs_compiled(t, x, p, out)
        return out

    def event(t, x):
        return float(total_angle_of_attack(x[0], x[1])) - bound

    event.terminal = True
    sol = solve_ivp(rhs, (0.0, T_END), x0, method="DOP853", rtol=RTOL, atol=ATOL, events=event)
    return int(sol.status == 1), sol.y[:, -1]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=100_000, help="trajectories")
    ap.add_argument("--terms", type=int, default=24, help="cosines per gust component")
    ap.add_argument("--u-max", type=float, default=30.0, help="resolved band, u = omega L / V")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sample", type=int, default=20, help="trajectories the scipy loop runs")
    args = ap.parse_args(argv)
    print(f"load average before: {load()}")
    start = time.perf_counter()
    vectors, x0, bound, sigma = workload(args.n, args.terms, args.u_max)
    realised = time.perf_counter() - start
    system = rocket_gust_compiled_system(args.terms)
    x = np.repeat(x0[None], args.n, 0)
    integrate_batch(system, vectors[:2], x[:2], T_END)            # compile or load the driver
    times, sol = repeated(lambda: integrate_batch(system, vectors, x, T_END), args.repeats)
    sample = spread(args.n, args.sample)
    start = time.perf_counter()
    loop = [scipy_run(vectors[k], x0, bound) for k in sample]
    loop_time = (time.perf_counter() - start) / sample.size * args.n
    same = all(status == sol.status[k] for (status, _), k in zip(loop, sample))
    worst = max(float(np.max(np.abs(final - sol.final_state[k]) / (1e-3 + np.abs(final))))
                for (_, final), k in zip(loop, sample))
    diverged = int(np.sum(sol.status == 1))
    print(f"{args.n} trajectories of {T_END:g} s, sigma {sigma:.2f} m/s, {args.terms} cosines "
          f"per component to u = {args.u_max:g}; histories realised in {realised:.1f} s; "
          f"{diverged} diverged ({100 * diverged / args.n:.2f} %), "
          f"{sol.n_steps.mean():.0f} steps on average")
    print_engine_and_loop(times, args.n, loop_time, f"scipy-loop (solve_ivp DOP853, "
                          f"{sample.size} trajectories, scaled to {args.n})")
    print(f"on the sample: outcomes {'equal' if same else 'DIFFERENT'}, largest relative "
          f"difference of the final states {worst:.1g}")
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
