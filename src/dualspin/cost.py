r"""What a configuration will cost, from the configuration alone, before any job runs.

For every case of every study that integrates or continues, the work is counted as
the study's own code does it (the same grids, sample counts, refinement and bisection
rounds, end-time ladder and sign patterns), and turned into three numbers:

* **trajectory-seconds** — simulated time summed over all trajectories [s];
* **wall time** [s] — the estimate

  .. math:: t_{wall} = c_{traj}\, T_{traj} + c_{sample}\, N_{sample}
                       + c_{Newton}\, N_{Newton} + c_{cycle}\, N_{cycle}

  with ``T_traj`` the trajectory-seconds, ``N_sample`` the states interpolated for
  samples, saved times and crossings, ``N_Newton`` the equilibria solved (continuation
  points) and ``N_cycle`` the periodic-orbit continuation steps;
* **peak memory** [bytes] — the arrays of the largest batched integration the case
  makes (parameter vectors, initial states, samples × states × 8 bytes, saved states,
  crossings, per-trajectory results) and of the variables its Dataset holds.

Unit costs (:data:`TRAJECTORY_SECOND_COST` and the others) were measured on a 2-core
machine, one job using both cores: DOP853 at ``rtol = 1e-10`` takes 25–50 µs of wall
time per trajectory-second of the rocket model (26–54 accepted steps per second of
simulated time) and up to 85 µs with a busy machine; a dense-output sample 0.12 µs; a
Newton point of an equilibrium branch 0.5–0.7 ms; a step of the cycle continuation
(shooting with the variational equations, compiled) about 0.04 s.  The constants round
these up.

The counts are upper bounds on what the studies do, under these assumptions:
no trajectory stops early (divergent ones do, and cost less); the threshold ladder
runs every rung up to ``max_end_time`` and the 16 sign patterns run at the last
rung, bisecting as a job of one thread does (the workflow's default: with more
threads a round runs more probes side by side, more trajectories in no more time);
a projection sequence refines at most :data:`SEQUENCE_CLASS_CHANGES` class changes,
each through every refinement round from ``sweep.step`` down to ``sweep.refine``
(the engine caps a sequence at ``max_points`` values in all).

:func:`estimate` gives the table; :func:`budget_errors` compares it with the
``budget`` block of the configuration (defaults in the schema), which
:func:`dualspin.config.validate` does before any job starts.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import config as cfg
from .case_inputs import setting
from .model import FIELD_SPECS, STATE_NAMES
from .sources import module_file
from .strict_yaml import read_yaml

__all__ = ["CaseCost", "ConfigCost", "Budget", "estimate", "budget", "budget_errors",
           "summary", "TRAJECTORY_SECOND_COST", "SAMPLE_COST", "NEWTON_POINT_COST",
           "CYCLE_STEP_COST", "SEQUENCE_CLASS_CHANGES", "BUDGET_UNITS"]

#: The schema holds the budget defaults.
__data_files__ = ("data/config.schema.yaml",)

#: Wall time per trajectory-second of simulated time [s/s] (DOP853, rtol 1e-10).
TRAJECTORY_SECOND_COST = 1.0e-4
#: Wall time per interpolated state: a sample, a saved time or a section crossing [s].
SAMPLE_COST = 2.0e-7
#: Wall time per equilibrium solved by Newton (a point of a continuation) [s].
NEWTON_POINT_COST = 1.0e-3
#: Wall time per step of the periodic-orbit continuation (shooting) [s]: a few Newton
#: iterates, each one compiled integration of the variational equations over a period
#: (about 0.04 s a step measured for the rocket's cycles; the bound allows for longer
#: periods and more iterates).
CYCLE_STEP_COST = 0.2
#: Class changes a projection sequence is assumed to refine (the paper's sweeps have
#: one or two: settled to oscillating, bounded to divergent).
SEQUENCE_CLASS_CHANGES = 4
#: Newton solves of one Hopf-point refinement (bracket samples and root finding).
HOPF_REFINE_POINTS = 60
#: Memory per point of an equilibrium branch: state, Jacobian, eigenvalues and the
#: Python objects of the continuation [bytes].
BRANCH_POINT_BYTES = 1024
#: Units of the budget keys; memory in binary gigabytes (2**30 bytes).
BUDGET_UNITS = cfg.BUDGET_UNITS

_F8 = 8
_N = len(STATE_NAMES)
#: Entries of a compiled parameter vector: the model's fields, then ``lift_wind_axial``
#: and ``divergence_bound`` (``dualspin.model.compiled.PARAMETER_NAMES``).
_M = len(FIELD_SPECS) + 2
_GIB = 2.0 ** 30


def _literal(module: str, name: str, function: str | None = None):
    """A number of the package's code, read from its source without importing it: the
    module-level constant ``name`` of ``module`` or, with ``function``, the default of
    that function's argument ``name`` (the value the studies use).

    Validating a configuration, which the workflow does before any job starts, thus
    costs no import of the engine and the studies (Numba, SciPy, xarray).
    """
    path = module_file(module)
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in tree.body:
        if function is None and isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):                    # NAME = value
                    pairs = [(target, node.value)]
                elif isinstance(target, ast.Tuple) and isinstance(node.value, ast.Tuple):
                    pairs = list(zip(target.elts, node.value.elts))  # A, B = a, b
                else:
                    pairs = []
                for key, value in pairs:
                    if isinstance(key, ast.Name) and key.id == name:
                        return ast.literal_eval(value)
        elif function is not None and isinstance(node, ast.FunctionDef) and node.name == function:
            args = node.args
            positional = args.posonlyargs + args.args
            defaults = dict(zip([a.arg for a in positional[len(positional) - len(args.defaults):]],
                                args.defaults))
            defaults.update((a.arg, d) for a, d in zip(args.kwonlyargs, args.kw_defaults)
                            if d is not None)
            if name in defaults:
                return ast.literal_eval(defaults[name])
    where = f"argument {name!r} of {function}()" if function else f"constant {name!r}"
    raise ValueError(f"{path}: no literal {where} (dualspin.cost reads it from the source)")


#: Values inserted per bracket and round, and the cap on values, of a sequence.
POINTS_PER_ROUND = _literal("dualspin.engine.sequences", "points_per_round", "projection_sequence")
MAX_POINTS = _literal("dualspin.engine.sequences", "max_points", "projection_sequence")
#: Interior points per bisection round, as on one thread (the engine's default,
#: ``engine.thresholds.probes_per_round``, is then 1: bisection; with more threads a round
#: runs more probes side by side in no more wall time, so 1 bounds the time), and the
#: end-time factor of the threshold ladder.
BISECTION_POINTS = CRITICAL_POINTS = 1
LADDER_FACTOR = _literal("dualspin.engine.thresholds", "factor", "converged_critical_values")
#: The studies' own settings: the threshold tolerance of the critical trajectory (a
#: fraction of m_z2), the sample steps of the Hopf study [s], the crossings a sequence keeps.
THRESHOLD_TOLERANCE = _literal("dualspin.studies.critical", "THRESHOLD_TOLERANCE")
LONG_DT = _literal("dualspin.studies.hopf", "LONG_DT")
PORTRAIT_DT = _literal("dualspin.studies.hopf", "PORTRAIT_DT")
MAX_CROSSINGS = _literal("dualspin.studies.sequence", "MAX_CROSSINGS")


@dataclass(frozen=True)
class CaseCost:
    """The estimated work of one case (counts are floats: they may be astronomical)."""

    study: str
    case: str
    trajectories: float
    trajectory_seconds: float     # simulated time summed over trajectories [s]
    samples: float                # interpolated states (samples, saves, crossings)
    newton_points: float
    cycle_steps: float
    memory: float                 # peak bytes of the largest arrays
    note: str                     # where the counts come from

    @property
    def key(self) -> str:
        return f"studies.{self.study}.cases.{self.case}"

    @property
    def wall_time(self) -> float:
        """Estimated wall time [s] (see the module docstring for the unit costs)."""
        return (self.trajectory_seconds * TRAJECTORY_SECOND_COST + self.samples * SAMPLE_COST
                + self.newton_points * NEWTON_POINT_COST + self.cycle_steps * CYCLE_STEP_COST)


@dataclass(frozen=True)
class ConfigCost:
    """The estimates of every case, and their sums over the configuration."""

    cases: tuple[CaseCost, ...]

    @property
    def trajectory_seconds(self) -> float:
        return math.fsum(c.trajectory_seconds for c in self.cases)

    @property
    def wall_time(self) -> float:
        """Sum over the jobs [s]: with every core busy, jobs in parallel share them."""
        return math.fsum(c.wall_time for c in self.cases)

    @property
    def memory(self) -> float:
        """Largest peak memory of one job [bytes]."""
        return max((c.memory for c in self.cases), default=0.0)

    def __str__(self) -> str:
        head = (f"{'case':<52} {'trajectories':>12} {'traj-s':>10} {'wall':>10} "
                f"{'memory':>10}  counted")
        rows = [head, "-" * len(head)]
        for c in self.cases:
            rows.append(f"{c.key:<52} {c.trajectories:>12.4g} {c.trajectory_seconds:>10.3g} "
                        f"{duration_text(c.wall_time):>10} {memory_text(c.memory):>10}  {c.note}")
        rows.append("-" * len(head))
        rows.append(f"{'whole configuration':<52} "
                    f"{math.fsum(c.trajectories for c in self.cases):>12.4g} "
                    f"{self.trajectory_seconds:>10.3g} {duration_text(self.wall_time):>10} "
                    f"{memory_text(self.memory):>10}  (memory: largest job)")
        return "\n".join(rows)


@dataclass(frozen=True)
class Budget:
    """Limits on the estimates: per job and for the whole configuration."""

    max_job_time: float       # [s]
    max_total_time: float     # [s]
    max_job_memory: float     # [bytes]


def duration_text(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "inf"
    for unit, size in (("d", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def memory_text(nbytes: float) -> str:
    if not math.isfinite(nbytes):
        return "inf"
    for unit, size in (("TiB", 2.0 ** 40), ("GiB", _GIB), ("MiB", 2.0 ** 20), ("KiB", 1024.0)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{nbytes:.0f} B"


# -- counts, as the engine and the studies form them ---------------------------------------
def _ratio_count(span: float, step: float) -> float:
    """``floor(span/step + 1e-9) + 1``: points of a grid (``parameter_grid``, ``sample_grid``)."""
    r = span / step
    return math.floor(r + 1e-9) + 1.0 if math.isfinite(r) else math.inf


def grid_count(start: float, stop: float, step: float) -> float:
    """Values of ``studies.common.parameter_grid(start, stop, step)``."""
    return _ratio_count(abs(stop - start), step)


def sample_count(interval: float, transient: float, t_end: float) -> float:
    """Samples of ``engine.batch.sample_grid(interval, transient, t_end)``."""
    return _ratio_count(t_end - transient, interval)


def _rounds(width: float, tolerance: float, shrink: float) -> float:
    """Rounds that shrink a bracket ``width`` by ``shrink`` each to at most ``tolerance``."""
    if not width > tolerance:
        return 0.0
    r = math.log(width / tolerance) / math.log(shrink)
    return float(math.ceil(r - 1e-12)) if math.isfinite(r) else math.inf


def _bisection_rounds(lower: float, upper: float, tolerance: float, points: int) -> float:
    """Rounds of ``critical_values``: down to ``tolerance`` or to floating-point spacing."""
    spacing = 2.0 * math.ulp(max(abs(lower), abs(upper), math.ulp(0.0)))
    return _rounds(upper - lower, max(tolerance, spacing), points + 1.0)


def _batch_bytes(rows: float, samples: float = 0, saves: float = 0, crossings: float = 0) -> float:
    """Arrays of one ``integrate_batch`` call over ``rows`` trajectories [bytes]:
    parameter vectors (the caller's and the validated copy), initial states, samples,
    saved states, crossings (time and state), final state and the per-row scalars."""
    per_row = _F8 * (2 * _M + 2 * _N + (samples + saves) * _N + crossings * (_N + 1) + 3) \
        + 3 * _F8 + 1
    return rows * per_row


def _ladder(t0: float, t_max: float, factor: float) -> list[float]:
    """End times of the threshold ladder: ``t0, factor·t0, …`` while ``≤ t_max``."""
    times = [t0]
    while times[-1] * factor <= t_max * (1 + 1e-12) and len(times) < 10_000:
        times.append(times[-1] * factor)
    return times


def _value(config: dict, spec: dict, name: str, overrides: dict | None = None) -> float:
    """A model field as the case sees it: override, feature point, airframe, or 0."""
    if overrides and name in overrides:
        return float(overrides[name]["value"])
    fp = config["feature_points"].get(spec.get("feature_point", ""), {})
    for block in (fp, config.get("rocket", {})):
        if name in block:
            return float(block[name]["value"])
    return 0.0


# -- one function per study -----------------------------------------------------------------
def _phase(config, block, case, spec) -> CaseCost:
    t_end = block["duration"]["value"]
    runs = 1.0 + len(spec["winds"])                    # the no-wind reference and each wind
    s = sample_count(block["sample_interval"]["value"], 0.0, t_end)
    memory = _batch_bytes(runs, s) + 4 * _F8 * runs * s     # delta1, delta2, total_aoa, copies
    return CaseCost("phase_trajectories", case, runs, runs * t_end, runs * s, runs, 0.0, memory,
                    f"{runs:g} runs x {t_end:g} s, {s:g} samples each")


def _equilibrium(config, block, case, spec) -> CaseCost:
    step = spec["step"]["value"]
    r = spec["max"]["value"] / step                  # the study's grid: round(max/step) + 1
    points = float(round(r) + 1) if math.isfinite(r) else math.inf
    branches = 2.0 if "compare" in spec else 1.0
    newton = branches * points
    return CaseCost("equilibrium_branch", case, 0.0, 0.0, 0.0, newton, 0.0,
                    newton * BRANCH_POINT_BYTES,
                    f"{branches:g} branch(es) of {points:g} Newton points")


def _sequence(config, block, case, spec) -> CaseCost:
    t_end = setting(block, spec, "duration")
    transient = setting(block, spec, "transient")
    s = sample_count(setting(block, spec, "sample_interval"), transient, t_end)
    sw = spec["sweep"]
    v0 = grid_count(sw["start"], sw["stop"], sw["step"])
    rounds = _rounds(sw["step"], sw["refine"] * (1 + 1e-9), POINTS_PER_ROUND + 1.0)
    extra = min(max(0.0, MAX_POINTS - v0),
                min(SEQUENCE_CLASS_CHANGES, max(v0 - 1, 0.0)) * POINTS_PER_ROUND * rounds)
    values = v0 + extra
    per_value = s + MAX_CROSSINGS                  # samples and Poincare crossings
    memory = (_batch_bytes(v0, s, 0, MAX_CROSSINGS) + _F8 * _M * v0
              + 3 * _F8 * values * per_value)      # projection, section: merged, scaled, written
    return CaseCost("projection_sequence", case, values, values * t_end, values * s, 0.0, 0.0,
                    memory, f"{v0:g} values + {extra:g} in <= {rounds:g} refinement rounds, "
                            f"{t_end:g} s and {s:g} samples each")


def _threshold(config, block, case, spec) -> CaseCost:
    times = _ladder(block["end_time"]["value"], block["max_end_time"]["value"], LADDER_FACTOR)
    signs = 2.0 ** _N
    trajectories = seconds = 0.0
    rounds_seen = []
    for var in spec["variants"]:
        sw = var["sweep"]
        # Each search evaluates both ends, then its rounds of interior points.
        rounds = _bisection_rounds(sw["lower"], sw["upper"], sw["tolerance"], BISECTION_POINTS)
        ladder = 2.0 + BISECTION_POINTS * rounds
        rounds_signs = _bisection_rounds(sw["lower"], sw["upper"], sw["tolerance"],
                                         CRITICAL_POINTS)
        spread = signs * (2.0 + CRITICAL_POINTS * rounds_signs)
        trajectories += ladder * len(times) + spread
        seconds += ladder * math.fsum(times) + spread * times[-1]
        rounds_seen.append(rounds)
    memory = _batch_bytes(signs * max(2, CRITICAL_POINTS))
    return CaseCost("threshold", case, trajectories, seconds, 0.0, 0.0, 0.0, memory,
                    f"{len(spec['variants'])} variant(s) x ({len(times)} end times up to "
                    f"{times[-1]:g} s + {signs:g} sign patterns) x <= {max(rounds_seen):g} "
                    f"rounds of {BISECTION_POINTS} points")


def _hopf(config, block, case, spec) -> CaseCost:
    br = spec.get("branch", block["branch"])
    points = grid_count(br["start"], br["stop"], br["step"])
    branches = 2.0 if "wind_shift" in spec.get("claims", {}) else 1.0
    newton = branches * points + branches * HOPF_REFINE_POINTS + 2.0
    cycles = float(spec.get("cycle_steps", block["cycle_steps"]))
    t_long = block["long_duration"]["value"]
    t_win = block["protocol_duration"]["value"]
    s_long = sample_count(LONG_DT, 0.0, t_long)
    saves = (sample_count(PORTRAIT_DT, 0.0, t_win)
             + sample_count(block["protocol_sample_interval"]["value"],
                            block["protocol_transient"]["value"], t_win))
    memory = 2 * _batch_bytes(1.0, s_long, saves) + branches * points * BRANCH_POINT_BYTES
    return CaseCost("hopf", case, 1.0, t_long, s_long + saves, newton, cycles, memory,
                    f"{branches:g} branch(es) of {points:g} values of "
                    f"{br.get('parameter', 'density')}, {cycles:g} cycle steps, "
                    f"one {t_long:g}-s run with {s_long + saves:g} samples")


def _critical(config, block, case, spec) -> CaseCost:
    t_end = spec["duration"]["value"]
    s = sample_count(spec["sample_interval"]["value"], 0.0, t_end)
    mz2 = _value(config, spec, "cm_alpha3", spec.get("fixed"))
    # The study brackets its own threshold in [0, 4 m_z2] to THRESHOLD_TOLERANCE * m_z2.
    rounds = _bisection_rounds(0.0, 4.0 * mz2, THRESHOLD_TOLERANCE * mz2, CRITICAL_POINTS)
    search = 2.0 + CRITICAL_POINTS * rounds
    runs = search + 2.0                             # then the case and the bounded end
    memory = _batch_bytes(2.0, s) + 4 * _F8 * 2 * s
    return CaseCost("critical_trajectory", case, runs, runs * t_end, 2.0 * s, 0.0, 0.0, memory,
                    f"{search:g} bisection runs + 2 sampled runs of {t_end:g} s")


def _searches(problems: float, lower: float, upper: float, tolerance: float,
              times: list[float]) -> tuple[float, float]:
    """(trajectories, simulated seconds) of ``problems`` bisections, each at every end
    time of ``times`` (a bound: a converged problem stops earlier)."""
    rounds = _bisection_rounds(lower, upper, tolerance, BISECTION_POINTS)
    per = problems * (2.0 + BISECTION_POINTS * rounds)
    return per * len(times), per * math.fsum(times)


def _grid(start: float, stop: float, step: float) -> float:
    return float(grid_count(start, stop, step))


def _stability_factors(config, block, case, spec) -> CaseCost:
    sw = spec["sweep"]
    points = _grid(sw["start"], sw["stop"], sw["step"])
    newton = 2.0 * points + HOPF_REFINE_POINTS + 60.0      # the sweep, Hopf's, Brent's
    return CaseCost("stability_factors", case, 0.0, 0.0, 0.0, newton, 0.0,
                    points * BRANCH_POINT_BYTES, f"{points:g} equilibria and their Jacobians")


def _ladder_of(block) -> list[float]:
    return _ladder(block["end_time"]["value"], block["max_end_time"]["value"], LADDER_FACTOR)


def _wind_direction(config, block, case, spec) -> CaseCost:
    d, sp = spec["directions"], spec["speed"]
    k = max(1.0, math.floor((d["stop"] - d["start"]) / d["step"]))
    times = _ladder_of(block)
    n1, s1 = _searches(k, sp["lower"], sp["upper"], sp["tolerance"], times)
    n2, s2 = _searches(k * 2.0 ** _N, sp["lower"], sp["upper"], sp["tolerance"], times[-1:])
    return CaseCost("wind_direction", case, n1 + n2, s1 + s2, 0.0, 0.0, 0.0,
                    _batch_bytes(k * 2.0 ** _N),
                    f"{k:g} directions x {len(times)} end times, then x {2 ** _N} sign patterns")


def _boundary(config, block, case, spec) -> CaseCost:
    v, se = spec["vary"], spec["search"]
    k = _grid(v["start"], v["stop"], v["step"])
    times = _ladder_of(block)
    n, sec = _searches(k + 1.0, se["lower"], se["upper"], se["tolerance"], times)
    return CaseCost("boundary", case, n, sec, 0.0, 0.0, 0.0, _batch_bytes(k),
                    f"{k:g} grid values (and a crossing) x {len(times)} end times")


def _disturbance(config, block, case, spec) -> CaseCost:
    v, a = spec["vary"], spec["amplitude"]
    k = _grid(v["start"], v["stop"], v["step"]) * spec["phases"]
    t_end = setting(block, spec, "duration")
    n, sec = _searches(k, 0.0, a["upper"], a["tolerance"], [t_end])
    return CaseCost("disturbance", case, n, sec, 0.0, k, 0.0, _batch_bytes(k),
                    f"{k:g} amplitude searches of {t_end:g}-s runs")


def _monte_carlo(config, block, case, spec) -> CaseCost:
    sr = block["search"]
    z = 1.959963984540054           # dualspin.engine.probability.Z95, without importing SciPy
    n = max(1.0, math.ceil(z * z * (1.0 / block["target_width"] ** 2 - 1.0)))
    sigmas = spec["sigma"]["values"]
    calm = sum(1 for s in sigmas if not isinstance(s, str) and float(s) == 0.0)
    # sigma = 0: every trajectory is the same, searched once per axis and chunk
    problems = 2.0 * (n * (len(sigmas) - calm) + calm * block.get("chunks", 1))
    t_end = setting(block, spec, "end_time")
    runs, sec = _searches(problems, sr["lower"], sr["upper"], sr["tolerance"], [t_end])
    return CaseCost("monte_carlo", case, runs, sec, 0.0, 0.0, 0.0, _batch_bytes(2.0 * n),
                    f"{n:g} trajectories x {len(sigmas)} intensities x 2 axes, each a "
                    f"bisection of {t_end:g}-s runs")


_STUDIES = {"phase_trajectories": _phase, "equilibrium_branch": _equilibrium,
            "projection_sequence": _sequence, "threshold": _threshold, "hopf": _hopf,
            "critical_trajectory": _critical, "stability_factors": _stability_factors,
            "wind_direction": _wind_direction, "boundary": _boundary,
            "disturbance": _disturbance, "monte_carlo": _monte_carlo}


def estimate(config: dict) -> ConfigCost:
    """The cost of every case of a (structurally valid) configuration; ``print`` it for a table.

    Studies that neither integrate nor continue (``eigenvalues``, ``calibration``) cost
    little and are not listed.
    """
    out = []
    for study, block in config.get("studies", {}).items():
        if study in _STUDIES:
            for case, spec in block.get("cases", {}).items():
                out.append(_STUDIES[study](config, block, case, spec))
    return ConfigCost(tuple(out))


# -- the budget ----------------------------------------------------------------------------
def _schema_defaults(schema_path: str | Path | None) -> dict[str, Any]:
    schema = read_yaml(schema_path or cfg.default_schema_path())
    props = schema["properties"]["budget"]["properties"]
    return {key: props[key]["default"] for key in BUDGET_UNITS}


def budget(config: dict, schema_path: str | Path | None = None) -> Budget:
    """The configuration's ``budget``, each missing key from the schema's default."""
    entries = {**_schema_defaults(schema_path), **config.get("budget", {})}
    values = {k: float(entries[k]["value"]) for k in BUDGET_UNITS}
    return Budget(values["max_job_time"], values["max_total_time"],
                  values["max_job_memory"] * _GIB)


def budget_errors(config: dict, schema_path: str | Path | None = None) -> list[str]:
    """One message per case (and for the whole configuration) whose estimate is over budget."""
    limit = budget(config, schema_path)
    cost = estimate(config)
    errors = []
    for c in cost.cases:
        over = []
        if not c.wall_time <= limit.max_job_time:
            over.append(f"estimated wall time {duration_text(c.wall_time)} exceeds "
                        f"budget.max_job_time = {duration_text(limit.max_job_time)}")
        if not c.memory <= limit.max_job_memory:
            over.append(f"estimated peak memory {memory_text(c.memory)} exceeds "
                        f"budget.max_job_memory = {memory_text(limit.max_job_memory)}")
        if over:
            errors.append(f"config key '{c.key}': {'; '.join(over)} ({c.note}; "
                          f"{c.trajectories:.4g} trajectories, {c.trajectory_seconds:.4g} "
                          f"trajectory-seconds of simulated time): make the case smaller or "
                          f"raise the budget")
    if not cost.wall_time <= limit.max_total_time:
        errors.append(f"config key 'studies': estimated wall time of the whole configuration "
                      f"{duration_text(cost.wall_time)} ({cost.trajectory_seconds:.4g} "
                      f"trajectory-seconds over {len(cost.cases)} jobs) exceeds "
                      f"budget.max_total_time = {duration_text(limit.max_total_time)}: "
                      f"remove cases or raise the budget")
    return errors


def summary(config: dict, schema_path: str | Path | None = None) -> str:
    """The estimate table followed by the budget: what ``dualspin validate-config`` prints."""
    limit = budget(config, schema_path)
    return (f"{estimate(config)}\nbudget: {duration_text(limit.max_job_time)} and "
            f"{memory_text(limit.max_job_memory)} per job, {duration_text(limit.max_total_time)} "
            f"in all (unit costs: {TRAJECTORY_SECOND_COST:g} s per trajectory-second, "
            f"{SAMPLE_COST:g} s per sample, {NEWTON_POINT_COST:g} s per Newton point, "
            f"{CYCLE_STEP_COST:g} s per cycle step)")
