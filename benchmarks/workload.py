r"""The workload of record of the benchmarks, its reference solution and the accuracy criterion.

The workload: ``N`` trajectories (1000 of record) of the FP2 rocket of ``config/config.yaml``
(apex, linear aerodynamics) from the configuration's initial state over ``[0, 7]`` s, one
per crosswind ``w_y2`` evenly spaced in ``[0, 60]`` m/s; every method integrates them at
``rtol = 1e-10``, ``atol = 1e-12``.

The reference: ``scipy.integrate.solve_ivp`` (DOP853) at ``rtol = 1e-13``,
``atol = 1e-15``, whose own error on the final states is some 1e-13.  A method's error is
the largest absolute difference of its final states from the reference's, over the four
components [rad, rad/s] and the trajectories compared.  The accuracy criterion is that
this error be at most :data:`ACCURACY`: the accuracy class of DOP853 at these tolerances.
Every DOP853 code compared (this engine, numbalsoda's, SciPy's) lands at 2.23e-10 on the
1000 trajectories, so a tighter bound (2.2e-10, say) would rule all of them out alike; a
method passes when it is at least as accurate as DOP853 at ``rtol = 1e-10``, up to 12 %.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from scipy.integrate import solve_ivp

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin.model import RocketParameters
from dualspin.model.compiled import parameter_vector, rocket_rhs_compiled

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"
T_END = 7.0                           # s
RTOL, ATOL = 1e-10, 1e-12             # every method's tolerances
REF_RTOL, REF_ATOL = 1e-13, 1e-15     # the reference's
WIND_RANGE = (0.0, 60.0)              # m/s, w_y2
ACCURACY = 2.5e-10                    # rad, rad/s: largest error of a final state allowed


@dataclass(frozen=True)
class Workload:
    """``N`` parameter sets of the rocket and their common initial state.

    Attributes
    ----------
    base:
        FP2 of the configuration, without wind.
    winds:
        (N,) crosswinds ``w_y2`` [m/s].
    vectors:
        (N, m) the compiled parameter vectors (:func:`parameter_vector`).
    x0:
        (4,) initial state [rad, rad, rad/s, rad/s].
    t_end:
        End time [s].
    """

    base: RocketParameters
    winds: np.ndarray
    vectors: np.ndarray
    x0: np.ndarray
    t_end: float = T_END

    @property
    def size(self) -> int:
        return self.winds.size

    def point(self, k: int) -> RocketParameters:
        """The parameters of trajectory ``k`` as :class:`RocketParameters`."""
        return self.base.replace(wy2=float(self.winds[k]))


def workload_of_record(n: int = 1000) -> Workload:
    """``n`` FP2 trajectories, ``w_y2`` evenly spaced over :data:`WIND_RANGE`."""
    if n < 1:
        raise ValueError(f"n = {n!r}: the number of trajectories must be an integer >= 1")
    config = cfg.load_config(CONFIG)
    base = case_inputs.parameters_for(config, "FP2")
    winds = np.linspace(*WIND_RANGE, n)
    vectors = np.ascontiguousarray(parameter_vector(base.replace(wy2=winds),
                                                    case_inputs.divergence_bound(config)))
    return Workload(base=base, winds=winds, vectors=vectors, x0=case_inputs.initial_state(config))


def spread(n: int, k: int) -> np.ndarray:
    """``min(k, n)`` indices evenly spread over ``0 … n-1``, both ends included."""
    return np.unique(np.linspace(0, n - 1, min(k, n)).round().astype(np.int64))


@numba.njit
def rocket_rhs_scipy(t, x, p):
    """``dx/dt`` for ``solve_ivp``: the compiled model kernel, returning a new array."""
    out = np.empty(4)
    rocket_rhs_compiled(x, p, out)
    return out


def solve_ivp_final(workload: Workload, k: int, rtol: float, atol: float) -> np.ndarray:
    """Final state of trajectory ``k`` by ``solve_ivp`` DOP853 with the compiled rhs."""
    sol = solve_ivp(rocket_rhs_scipy, (0.0, workload.t_end), workload.x0, method="DOP853",
                    rtol=rtol, atol=atol, args=(workload.vectors[k],))
    if sol.status != 0:
        raise RuntimeError(f"reference trajectory {k} (w_y2 = {workload.winds[k]} m/s) failed: "
                           f"{sol.message}")
    return sol.y[:, -1]


def reference_final_states(workload: Workload, indices: np.ndarray) -> tuple[np.ndarray, float]:
    """(len(indices), 4) reference final states and the seconds they took."""
    start = time.perf_counter()
    ref = np.array([solve_ivp_final(workload, int(k), REF_RTOL, REF_ATOL) for k in indices])
    return ref, time.perf_counter() - start


def max_error(final: np.ndarray, indices: np.ndarray, ref: np.ndarray,
              ref_indices: np.ndarray) -> tuple[float, int]:
    """Largest |final − reference| over the trajectories both cover, and how many they are.

    ``final`` holds the states of trajectories ``indices`` (in that order).
    """
    common, i_final, i_ref = np.intersect1d(indices, ref_indices, return_indices=True)
    if common.size == 0:
        return float("nan"), 0
    diff = np.abs(final[i_final] - ref[i_ref])
    return (float(np.max(diff)) if np.all(np.isfinite(diff)) else float("inf")), common.size
