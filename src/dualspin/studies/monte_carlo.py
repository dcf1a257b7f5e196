r"""The probability that the angular motion diverges in a turbulent wind (Monte Carlo).

The wind of trajectory ``k`` is a mean ``W`` along the vertical (``w_y2``) or the lateral
(``w_z2``) axis plus a Dryden gust history of intensity σ in both transverse components
(:mod:`dualspin.model.turbulence`, realised from ``(seed, k)`` alone; :mod:`dualspin.model.gusts`).
Frequencies and phases of history ``k`` are the same at every σ and on both axes (its
amplitudes scale with σ): common random numbers, so that the curves differ by the
physics, not by the draw.

What is computed
----------------
For each σ, axis and trajectory, the *critical mean wind* ``W*_k``: the mean wind at
which that trajectory first diverges within the study's ``end_time``, bracketed by
bisection over ``search`` ([lower, upper], ``tolerance``; :func:`dualspin.engine.thresholds.critical_values`,
one probe per round, so that a trajectory's bracket does not depend on which others it
is searched with).  A trajectory divergent already at ``search.lower`` is *below* the
range, one bounded at ``search.upper`` *above* it.  The probability of divergence at a
mean wind ``W`` is then the share of trajectories with ``W*_k ≤ W`` (the bracket's
midpoint; a ``W`` within a bracket is uncertain by the tolerance), on the ``mean_wind``
grid, with Wilson's 95 % interval (:mod:`dualspin.engine.probability`); a trajectory
whose search failed is left out of the count (``valid``).  At σ = 0 every trajectory is
the same one, the probability is exactly 0 or 1 and its interval is the point.  This
assumes, as the threshold search does, that a trajectory divergent at ``W`` is divergent
above it (checked by the bisection's own probes: none contradicts its bracket).

Derived: the mean wind at which P reaches each of ``levels`` (1 % and 50 %): the sample
quantile of ``W*`` (an order statistic) with its distribution-free 95 % interval.  At
σ = 0 both equal the deterministic critical wind, which the case's ``claims`` compare,
through the reproduction table, with the §4.4 threshold (``against``) within the search
tolerance: the same end time must be used (the threshold study's converged one).

Samples and chunks
------------------
The number of trajectories per point is the smallest whose every Wilson interval is at
most ``target_width`` wide.  The trajectories are split into ``chunks`` consecutive
index ranges, each a job of its own (:func:`monte_carlo_study` with ``chunk``); the
merge (:func:`merge_monte_carlo`) checks that the chunks cover every index once and
computes the probabilities.  Each trajectory's gusts and bracket depend on its index
only, so the merged result is the same, bit for bit, whatever the chunking.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine.outcomes import DIVERGED
from ..engine.probability import (Z95, empirical_quantile, quantile_interval, quantile_ranks,
                                  samples_for_width, wilson_interval)
from ..engine.thresholds import critical_values
from ..model import turbulence as tb
from ..model.gusts import gust_parameter_vectors
from . import outcomes
from .common import (ClaimSet, attrs, case_model, parameter_grid, rocket_compiled_system,
                     rocket_gust_compiled_system)

__all__ = ["monte_carlo_study", "merge_monte_carlo", "sample_count", "chunk_indices",
           "sigma_values"]

#: This study, as the registry, the command line and the outputs name it
#: (read from the source by :mod:`dualspin.studies.catalog`).
STUDY_DECLARATION = {
    "name": "monte_carlo",
    "runs": "monte_carlo_study",
    "merges": "merge_monte_carlo",
    "order": 12,
    "title": "Probability of divergence in a turbulent wind (Monte Carlo over Dryden gusts)",
    "setting_units": {"end_time": "s"},
    "integrates": ["trajectories"],
    "schema": {
        "settings": {
            "end_time": {"$ref": "#/$defs/positive_setting"},
            "target_width": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
            "seed": {"type": "integer", "minimum": 0},
            "chunks": {"type": "integer", "minimum": 1},
            "levels": {"type": "array", "minItems": 1,
                       "items": {"type": "number", "exclusiveMinimum": 0,
                                 "exclusiveMaximum": 1}},
            "mean_wind": {
                "type": "object", "additionalProperties": False,
                "required": ["start", "stop", "step", "unit"],
                "properties": {"start": {"type": "number", "minimum": 0},
                               "stop": {"type": "number", "exclusiveMinimum": 0},
                               "step": {"type": "number", "exclusiveMinimum": 0},
                               "unit": {"const": "m s-1"}},
            },
            "search": {"$ref": "#/$defs/wind_search"},
            "turbulence": {
                "type": "object", "additionalProperties": False,
                "required": ["terms", "u_min", "u_max"],
                "properties": {"terms": {"type": "integer", "minimum": 2},
                               "u_min": {"type": "number", "exclusiveMinimum": 0},
                               "u_max": {"type": "number", "exclusiveMinimum": 0}},
            },
            "max_steps": {"type": "integer", "minimum": 1},
        },
        "required": ["end_time", "target_width", "seed", "chunks", "levels", "mean_wind",
                     "search", "turbulence"],
        "case": {
            "required": ["feature_point", "altitude", "sigma"],
            "properties": {
                "feature_point": {"type": "string"},
                "figure": {"$ref": "#/$defs/figure_names"},
                "fixed": {"$ref": "#/$defs/overrides"},
                "altitude": {"$ref": "#/$defs/nonnegative_setting"},
                "chunks": {"type": "integer", "minimum": 1},
                "scale_length": {"$ref": "#/$defs/positive_setting"},
                "sigma": {
                    "type": "object", "additionalProperties": False,
                    "required": ["values", "unit"],
                    "properties": {
                        "values": {"type": "array", "minItems": 1, "items": {"anyOf": [
                            {"type": "number", "minimum": 0},
                            {"enum": ["light", "moderate", "severe"]}]}},
                        "unit": {"const": "m s-1"}},
                },
                "claims": {"$ref": "#/$defs/axis_claims"},
                "against": {"$ref": "#/$defs/axis_claims"},
            },
        },
    },
}

#: The mean-wind axes: the parameter each one moves, and its name in claims.
AXES = ("wy2", "wz2")
_CLAIM_AXIS = {"wy": "wy2", "wz": "wz2"}
#: Where a trajectory's critical mean wind lies (variable ``critical_class``).
IN_RANGE, BELOW, ABOVE, FAILED = 0, -1, 1, 2
_CLASS_FLAGS = {"flag_values": np.array([BELOW, IN_RANGE, ABOVE, FAILED], dtype=np.int8),
                "flag_meanings": "divergent_at_search_lower bracketed bounded_at_search_upper "
                                 "search_failed"}


def sample_count(settings: dict) -> int:
    """Trajectories per point: the fewest whose every Wilson 95 % interval is at most
    ``target_width`` wide."""
    return samples_for_width(float(settings["target_width"]))


def chunk_indices(n: int, chunk: int, chunks: int) -> np.ndarray:
    """The trajectory indices of chunk ``chunk`` (0-based) of ``chunks``: consecutive ranges
    of sizes differing by at most one."""
    if not (isinstance(chunks, int) and chunks >= 1 and isinstance(chunk, int)
            and 0 <= chunk < chunks):
        raise ValueError(f"chunk {chunk!r} of {chunks!r}: need 0 <= chunk < chunks, chunks >= 1")
    if chunks > n:
        raise ValueError(f"chunks = {chunks}: more chunks than the {n} trajectories per point")
    return np.array_split(np.arange(n), chunks)[chunk]


def sigma_values(spec: dict, altitude: float) -> tuple[np.ndarray, list[str]]:
    """The intensities σ [m/s] of a case and their labels: numbers as given, a severity
    from MIL-F-8785C's high-altitude chart at ``altitude`` [m]."""
    values, labels = [], []
    for item in spec["sigma"]["values"]:
        if isinstance(item, str):
            values.append(tb.intensity(altitude, item))
            labels.append(item)
        else:
            values.append(float(item))
            labels.append(f"{float(item):g} m s-1")
    return np.array(values), labels


def _turbulence(slice_: dict, speed: float):
    """(σ values, labels, scale length [m], altitude [m]) of the slice's case."""
    spec = slice_["study"]["spec"]
    altitude = float(spec["altitude"]["value"])
    length = (float(spec["scale_length"]["value"]) if "scale_length" in spec
              else tb.scale_length(altitude))
    sigma, labels = sigma_values(spec, altitude)
    if len(set(sigma.tolist())) != sigma.size:
        raise case_inputs.ConfigError(
            f"config key 'studies.monte_carlo.cases.{slice_['study']['case']}.sigma.values' = "
            f"{spec['sigma']['values']!r}: the intensities must differ")
    return sigma, labels, length, altitude


def _check_ranges(slice_: dict) -> None:
    """The search must cover the mean-wind grid: a trajectory outside the searched range
    is known divergent at its lower end or bounded at its upper end, nothing beyond."""
    settings = slice_["study"]["settings"]
    grid, search = settings["mean_wind"], settings["search"]
    if not (search["lower"] <= grid["start"] and grid["stop"] <= search["upper"]
            and grid["start"] < grid["stop"] and search["lower"] < search["upper"]):
        raise case_inputs.ConfigError(
            f"config keys 'studies.monte_carlo.search' = [{search['lower']!r}, "
            f"{search['upper']!r}] m s-1 and 'studies.monte_carlo.mean_wind' = "
            f"[{grid['start']!r}, {grid['stop']!r}] m s-1: the search must cover the grid "
            "(lower <= start < stop <= upper)")


def _classes(found, lower: np.ndarray) -> np.ndarray:
    """Per problem, where its critical value lies (:data:`IN_RANGE` …), from its bracket and
    the checked end at the search's lower value."""
    out = np.full(found.bracketed.shape, ABOVE, dtype=np.int8)
    source = found.searched_as if found.searched_as is not None else np.arange(out.size)
    for j, s in enumerate(source):
        if found.failed[j]:
            out[j] = FAILED
        elif found.bracketed[j]:
            out[j] = IN_RANGE
        else:
            at_lower = (found.probe_problem == s) & (found.probe_value == lower[j])
            if np.any(found.probe_status[at_lower] == DIVERGED):
                out[j] = BELOW
    return out


def _chunk(slice_: dict, indices: np.ndarray, progress) -> xr.Dataset:
    """The brackets of the trajectories ``indices`` at every σ and axis (a chunk)."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    _check_ranges(slice_)
    cm = case_model(slice_)
    calm = cm.model.baseline(cm.parameters)
    base = cm.vector(calm)
    sigma, labels, length, altitude = _turbulence(slice_, calm.speed)
    turb, search = settings["turbulence"], settings["search"]
    t_end = float(settings["end_time"]["value"])
    max_steps = outcomes.max_steps(slice_)
    k, m = indices.size, len(AXES)
    shape = (sigma.size, m, k)
    lower_side, upper_side = np.full(shape, np.nan), np.full(shape, np.nan)
    classes = np.zeros(shape, dtype=np.int8)
    t_div = np.full(shape, np.nan)
    why = np.full(shape, "", dtype=object)
    for i, s in enumerate(sigma):
        if s > 0.0:
            gusts = tb.realise_many(int(settings["seed"]), indices, sigma=float(s), length=length,
                                    speed=calm.speed, terms=int(turb["terms"]),
                                    u_min=float(turb["u_min"]), u_max=float(turb["u_max"]))
            params = gust_parameter_vectors(base, gusts)
            system = rocket_gust_compiled_system(int(turb["terms"]))
        else:       # no gust: every trajectory is the steady one (searched once, as copies)
            params = np.repeat(base[None], k, 0)
            system = rocket_compiled_system()
        names = list(system.parameter_names)
        direction = np.zeros((m * k, params.shape[1]))
        for a, axis in enumerate(AXES):
            direction[a * k:(a + 1) * k, names.index(axis)] = 1.0
        lo = np.full(m * k, float(search["lower"]))
        found = critical_values(system, np.tile(params, (m, 1)), "mean wind speed", lo,
                                float(search["upper"]), cm.initial_state, t_end,
                                tolerance=float(search["tolerance"]), points=1,
                                max_steps=max_steps, direction=direction)
        lower_side[i] = found.lower.reshape(m, k)
        upper_side[i] = found.upper.reshape(m, k)
        classes[i] = _classes(found, lo).reshape(m, k)
        t_div[i] = found.t_diverged.reshape(m, k)
        why[i] = np.where(found.failed, found.reason, "").reshape(m, k)
        if progress:
            progress(f"sigma = {s:.4g} m/s ({labels[i]}): {k} trajectories x {m} axes, "
                     f"{found.evaluations} runs of {t_end:g} s; "
                     f"{int(np.sum(classes[i] == BELOW))} below, "
                     f"{int(np.sum(classes[i] == ABOVE))} above the range, "
                     f"{int(np.sum(classes[i] == FAILED))} failed")
    dims = ("sigma", "axis", "sample")
    return xr.Dataset(
        {
            "critical_lower": (dims, lower_side, attrs("lower end of the bracket of the "
                                                       "trajectory's critical mean wind",
                                                       "m s-1")),
            "critical_upper": (dims, upper_side, attrs("upper end of the bracket of the "
                                                       "trajectory's critical mean wind",
                                                       "m s-1")),
            "critical_class": (dims, classes,
                               {**attrs("where the trajectory's critical mean wind lies", "1"),
                                **_CLASS_FLAGS}),
            "time_of_divergence": (dims, t_div, attrs("time of divergence at the bracket's "
                                                      "divergent end", "s")),
            "critical_reason": outcomes.reasons(dims, why, "why the search failed (empty "
                                                "where it did not)"),
        },
        coords=_coords(sigma, labels, indices),
        attrs={"feature_point": spec["feature_point"], "case": slice_["study"]["case"],
               "figure": _figure(spec), "seed": int(settings["seed"]),
               "gust_terms": int(turb["terms"]), "u_min": float(turb["u_min"]),
               "u_max": float(turb["u_max"]), "scale_length_m": length,
               "altitude_m": altitude, "speed_m_s-1": float(calm.speed),
               "end_time_s": t_end, "tolerance_m_s-1": float(search["tolerance"]),
               "search_lower_m_s-1": float(search["lower"]),
               "search_upper_m_s-1": float(search["upper"]),
               "samples": sample_count(settings), "max_steps": max_steps,
               "initial_state": str(cm.initial_state.tolist()),
               "cm_alpha3": calm.cm_alpha3, "cm_q3": calm.cm_q3})


def _figure(spec: dict) -> str:
    figure = spec.get("figure", "")
    return " ".join(figure) if isinstance(figure, list) else figure


def _coords(sigma: np.ndarray, labels: list[str], indices: np.ndarray) -> dict:
    return {
        "sigma": ("sigma", sigma, {"long_name": "turbulence intensity (standard deviation of "
                                                "each transverse gust component)",
                                   "units": "m s-1"}),
        "sigma_label": ("sigma", np.array(labels, dtype=object),
                        {"long_name": "how the intensity was set (a severity of MIL-F-8785C "
                                      "or a number)"}),
        "axis": ("axis", np.array(AXES, dtype=object),
                 {"long_name": "the wind component the mean wind is along"}),
        "sample": ("sample", np.asarray(indices, dtype=np.int64),
                   {"long_name": "trajectory index (its gusts come from the seed and this "
                                 "index alone)"}),
    }


def monte_carlo_study(slice_: dict, progress=None, chunk: tuple[int, int] | None = None
                      ) -> xr.Dataset:
    """Run one case of the slice: all of it (merged), or with ``chunk = (k, N)`` the
    brackets of its k-th of N ranges of trajectories, for :func:`merge_monte_carlo`."""
    settings = slice_["study"]["settings"]
    n = sample_count(settings)
    k, chunks = chunk if chunk is not None else (0, 1)
    if chunks > n:
        raise case_inputs.ConfigError(
            f"--chunk {k + 1}/{chunks} (config key 'chunks' of studies.monte_carlo or its case "
            f"{slice_['study']['case']!r}): more chunks than the {n} trajectories per point "
            f"(target_width {settings['target_width']!r}); at most {n}")
    part = _chunk(slice_, chunk_indices(n, k, chunks), progress)
    if chunk is not None:
        part.attrs["chunk"] = f"{k + 1} of {chunks}"
        return part
    return merge_monte_carlo(slice_, [part], progress)


def merge_monte_carlo(slice_: dict, parts: list[xr.Dataset], progress=None) -> xr.Dataset:
    """The case's result from its chunks: the brackets of every trajectory, the
    probabilities of divergence on the mean-wind grid with Wilson intervals, the mean
    winds at the probability levels and the claims (module notes)."""
    settings, spec = slice_["study"]["settings"], slice_["study"]["spec"]
    n = sample_count(settings)
    if not parts:
        raise ValueError("merge_monte_carlo: no chunk to merge")
    ds = xr.concat(parts, dim="sample", data_vars="minimal", coords="minimal",
                   combine_attrs="drop_conflicts").sortby("sample")
    index = ds["sample"].values
    if not np.array_equal(index, np.arange(n)):
        missing = sorted(set(range(n)) - set(index.tolist()))
        twice = sorted({int(i) for i in index if np.sum(index == i) > 1})
        raise ValueError(f"the chunks hold trajectories {index.min()}..{index.max()} "
                         f"({index.size}), not each of 0..{n - 1} once: missing "
                         f"{missing[:10]}, twice {twice[:10]}")
    ds.attrs.pop("chunk", None)
    critical = (ds["critical_lower"] + ds["critical_upper"]) / 2.0
    cls = ds["critical_class"]
    # -inf: divergent at every mean wind of the range; +inf: at none; NaN: unknown.
    value = xr.where(cls == BELOW, -np.inf, xr.where(cls == ABOVE, np.inf, critical))
    value = value.where(cls != FAILED)
    winds = parameter_grid(settings["mean_wind"]["start"], settings["mean_wind"]["stop"],
                           settings["mean_wind"]["step"])
    valid = (cls != FAILED).sum("sample")
    divergent = (value.values[..., None] <= winds).sum(axis=2)      # (sigma, axis, wind)
    counts = np.maximum(valid.values, 1)[..., None]
    p = divergent / counts
    lo, hi = wilson_interval(divergent, np.broadcast_to(counts, divergent.shape))
    calm = ds["sigma"].values == 0.0
    lo[calm], hi[calm] = p[calm], p[calm]           # one deterministic trajectory: exact
    levels = np.array(settings["levels"], dtype=float)
    q_at, q_lo, q_hi, q_why = _quantiles(value.values, levels, float(ds.attrs["search_lower_m_s-1"]),
                                         float(ds.attrs["search_upper_m_s-1"]), calm)
    pdims = ("sigma", "axis", "mean_wind")
    qdims = ("sigma", "axis", "level")
    out = ds.assign(
        critical_mean_wind=(("sigma", "axis", "sample"), critical.values,
                            attrs("the trajectory's critical mean wind (midpoint of its "
                                  "bracket; NaN outside the range, see critical_class)",
                                  "m s-1")),
        probability=(pdims, p, attrs("probability that the motion diverges within the end "
                                     "time", "1")),
        probability_lower=(pdims, lo, attrs("lower end of the Wilson 95 % interval (the "
                                            "point at sigma = 0)", "1")),
        probability_upper=(pdims, hi, attrs("upper end of the Wilson 95 % interval", "1")),
        divergent_count=(pdims, divergent.astype(np.int64),
                         attrs("trajectories divergent within the end time", "1")),
        valid_count=(("sigma", "axis"), valid.values.astype(np.int64),
                     attrs("trajectories whose search did not fail (the count's base)", "1")),
        wind_at_level=(qdims, q_at, attrs("mean wind at which the probability of divergence "
                                          "reaches the level (sample quantile)", "m s-1")),
        wind_at_level_lower=(qdims, q_lo, attrs("lower end of its distribution-free 95 % "
                                                "interval", "m s-1")),
        wind_at_level_upper=(qdims, q_hi, attrs("upper end of its distribution-free 95 % "
                                                "interval", "m s-1")),
        wind_at_level_reason=outcomes.reasons(qdims, q_why, "why the mean wind or an end of "
                                              "its interval is NaN (empty where all are "
                                              "numbers)"),
    ).assign_coords(
        mean_wind=("mean_wind", winds, {"long_name": "mean wind speed along the axis",
                                        "units": "m s-1"}),
        level=("level", levels, {"long_name": "probability of divergence", "units": "1"}))
    out.attrs.update(samples=n, target_width=float(settings["target_width"]),
                     confidence=0.95, z=Z95, chunks=len(parts))
    if progress:
        for i, s in enumerate(out["sigma"].values):
            for a, axis in enumerate(AXES):
                progress(f"sigma = {s:.4g} m/s, {axis}: " + ", ".join(
                    f"P = {q:g} at {q_at[i, a, j]:.4g} m/s" for j, q in enumerate(levels)))
    claims = _claims(out, spec)
    return xr.merge([out, claims.to_dataset()], combine_attrs="override") if claims.ids else out


def _quantiles(value: np.ndarray, levels: np.ndarray, lower: float, upper: float,
               calm: np.ndarray):
    """The mean wind at each level per (σ, axis), its interval, and why any is NaN."""
    shape = value.shape[:2] + (levels.size,)
    at, lo, hi = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    why = np.full(shape, "", dtype=object)
    for i in range(shape[0]):
        for a in range(shape[1]):
            sample = value[i, a][~np.isnan(value[i, a])]
            if sample.size == 0:
                why[i, a] = "every search failed"
                continue
            for j, q in enumerate(levels):
                point = empirical_quantile(sample, q)
                ends = (point, point) if calm[i] else quantile_interval(sample, q)
                r, s = quantile_ranks(sample.size, q)
                notes = []
                for name, v, box, few in (("value", point, at, False),
                                          ("lower end", ends[0], lo, r < 1 and not calm[i]),
                                          ("upper end", ends[1], hi,
                                           s > sample.size and not calm[i])):
                    if np.isfinite(v):
                        box[i, a, j] = v
                    elif few:
                        notes.append(f"{sample.size} trajectories cannot bound the interval "
                                     f"{'from below' if v < 0 else 'from above'}")
                    else:
                        notes.append(f"{name} {'below' if v < 0 else 'above'} the searched "
                                     f"range [{lower:g}, {upper:g}] m s-1")
                why[i, a, j] = "; ".join(notes)
    return at, lo, hi, why


def _claims(ds: xr.Dataset, spec: dict) -> ClaimSet:
    """At σ = 0 every trajectory is the same one: its critical mean wind (that of trajectory
    0), compared with the §4.4 threshold the case names (``against``) within the search
    tolerance."""
    claims = ClaimSet()
    calm = np.flatnonzero(ds["sigma"].values == 0.0)
    tol = float(ds.attrs["tolerance_m_s-1"])
    for key, claim in spec.get("claims", {}).items():
        axis = _CLAIM_AXIS[key]
        other = spec.get("against", {}).get(key, "")
        if not calm.size:
            claims.add(claim, math.nan, "m s-1", passed=False,
                       note="the case has no sigma = 0: nothing to compare")
            continue
        a = AXES.index(axis)
        i = int(calm[0])
        lo, hi = ds["critical_lower"].values[i, a, 0], ds["critical_upper"].values[i, a, 0]
        value = float(ds["critical_mean_wind"].values[i, a, 0])
        claims.add(claim, value, "m s-1", passed=None if other else False,
                   note=(f"sigma = 0, {axis}: the critical mean wind of every trajectory, "
                         f"bracket [{lo:.6g}, {hi:.6g}] m s-1 at t_end = "
                         f"{ds.attrs['end_time_s']:g} s"),
                   compare=other, tolerance=tol)
    return claims
