"""What every study shares: a case's model as an engine :class:`System`, claim records,
and values the model cannot give turned into results.

A study takes the model its case names (:func:`case_model`: ``model`` in the case's
configuration, the rocket ``rocket4`` by default) and builds the engine's systems from
it (:func:`model_system`, :func:`model_compiled_system`); it imports no model itself.

A study may report *claims*: numbers (or pass/fail checks) that the reproduction
table compares with the paper.  They travel inside the study's Dataset as the
variables ``claim_value``, ``claim_unit``, ``claim_pass`` and ``claim_note`` over
the dimension ``claim`` (claim ids as in docs/protocols.md, 'Claims and the reproduction table').
Claims come in many units, and a NetCDF variable has one: ``claim_value`` has
``units = "1"`` and each claim's own unit, a UDUNITS string, is ``claim_unit`` (the
variable's ``comment`` says so).  The same holds wherever one variable lists
quantities of different units (:func:`per_element_units`).

Units are UDUNITS strings throughout (CF conventions §3.1): angles in ``degree``
(``deg`` is not a UDUNITS unit) or ``rad``, rates in ``rad s-1``, time axes as in :func:`time_attrs`.

Not every configured input has an answer: an equilibrium Newton cannot reach from the
origin, a branch lost at a fold, a threshold bracket that holds no change (its ends
then NaN) used as the parameter of a further run.  None of these is an error of the
program; the helpers below return NaN with a reason in words instead of raising, and
each study stores the reason beside the value (:func:`reason_variable`):

* :func:`integrate_finite` integrates the rows whose parameter vector and initial
  state are finite; the others come back NaN with status
  :data:`~dualspin.studies.outcomes.NOT_INTEGRATED` (defined with the other status codes in
  :mod:`dualspin.studies.outcomes`);
* :func:`find_equilibrium` is Newton's method that reports a failure (no
  convergence, a singular Jacobian, a non-finite iterate or guess) as a NaN state;
* :func:`follow_branch` is the continuation that keeps the branch up to where it is
  lost and NaN beyond;
* :func:`branch_eigenvalues` gives NaN eigenvalues where the Jacobian is not finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import xarray as xr

from .. import case_inputs
from ..engine import System
from ..engine.batch import BatchSolution, CompiledSystem, integrate_batch
from ..engine.equilibria import (ContinuationError, EquilibriumBranch, NewtonError,
                                 continue_equilibrium, newton_equilibrium)
from ..engine.stability import sorted_eigenvalues
from ..model import DEFAULT_MODEL, Model, RocketParameters, load_model
from . import outcomes
from .outcomes import NOT_INTEGRATED, attrs

__all__ = ["model_system", "model_compiled_system", "model_autonomous_system", "CaseModel", "case_model",
           "rocket_system", "rocket_compiled_system", "rocket_autonomous_system", "ClaimSet", "wind_tag",
           "parameters_from_slice", "case_parameters", "sign_combinations", "parameter_grid",
           "attrs", "field_attrs", "STANDARD_NAMES", "time_attrs", "per_element_units",
           "TIME_UNITS", "NOT_INTEGRATED", "integrate_finite", "NOT_FOUND", "Equilibrium",
           "find_equilibrium", "follow_branch", "branch_eigenvalues", "reason_variable"]

DEG = 180.0 / math.pi
#: Reference time of every time axis: t = 0 is the start of each run, when the wind
#: steps on.  The motion has no calendar date, so the date is nominal (CF §4.4 asks for one).
TIME_UNITS = "s since 2000-01-01 00:00:00"


def model_compiled_system(model: Model) -> CompiledSystem:
    """``model`` as a compiled system for batched integration: its trajectories and
    sections.

    Its parameter vectors are ``model.pack(p, bound)``, the divergence bound inside them
    (last); the Lipschitz weights of the divergence function let the integrator skip
    evaluating it far from the bound (:mod:`dualspin.model.rocket4` derives the rocket's).
    It carries the model's Poincaré sections, so that its trajectories and all its
    sections run one compiled driver, and its point symmetry, with which the threshold
    search runs a problem and its reflection once.  Where the model has a forced form
    (``forced_rhs_compiled``, the rocket's gusts) that is the right-hand side, time
    first: the model's own vectors give the unforced motion bit for bit, and a forced
    study (:func:`rocket_gust_compiled_system`) runs the same driver.
    """
    forced = model.forced_rhs_compiled is not None
    return CompiledSystem(rhs=model.forced_rhs_compiled if forced else model.rhs_compiled,
                          state_names=model.state_names,
                          parameter_names=model.vector_names,
                          divergence=model.divergence_compiled,
                          divergence_lipschitz=model.divergence_lipschitz,
                          sections=tuple(model.sections.values()),
                          odd_parameters=model.odd_parameters, time_dependent=forced)


def model_autonomous_system(model: Model) -> CompiledSystem:
    """``model`` as an autonomous compiled system, ``rhs_compiled(x, p, out)``: the system
    of its variational equations (periodic orbits), which need ``f`` free of time."""
    return replace(model_compiled_system(model), rhs=model.rhs_compiled, time_dependent=False)


def model_system(model: Model, divergence_bound: float) -> System:
    """``model`` as an engine system that diverges past ``divergence_bound`` (in the
    unit of its divergence function: rad of total angle of attack for the rocket).

    It carries its compiled counterpart (:func:`model_autonomous_system`, the compiled
    Jacobian and ``pack``), with which the periodic-orbit analysis integrates the
    variational equations compiled.
    """
    def divergence(x):
        return model.divergence(x, divergence_bound)

    def pack(p) -> np.ndarray:
        return model.pack(p, divergence_bound)

    return System(rhs=model.rhs, jacobian=model.jacobian, with_parameter=model.with_parameter,
                  state_names=model.state_names, divergence=divergence,
                  compiled=model_autonomous_system(model),
                  jacobian_compiled=model.jacobian_compiled, pack=pack)


def rocket_system(divergence_bound_rad: float = math.pi / 2) -> System:
    """The rocket's angular motion (:mod:`dualspin.model.rocket4`) as an engine system
    that diverges past the given total angle of attack [rad]."""
    return model_system(load_model(DEFAULT_MODEL), divergence_bound_rad)


def rocket_compiled_system() -> CompiledSystem:
    """The rocket's angular motion as a compiled system (:func:`model_compiled_system`)."""
    return model_compiled_system(load_model(DEFAULT_MODEL))


def rocket_autonomous_system() -> CompiledSystem:
    """The rocket's angular motion as an autonomous compiled system
    (:func:`model_autonomous_system`): the system of its variational equations."""
    return model_autonomous_system(load_model(DEFAULT_MODEL))


def rocket_gust_compiled_system(terms: int) -> CompiledSystem:
    """The rocket in a mean wind plus gusts of ``terms`` cosines per component
    (:mod:`dualspin.model.gusts`): :func:`rocket_compiled_system` (the same driver) with
    the gust parameter vector's names, and no point symmetry (a gust history is not
    reversed with the wind)."""
    from ..model.gusts import gust_parameter_names

    return replace(rocket_compiled_system(), parameter_names=gust_parameter_names(terms),
                   odd_parameters=None)


@dataclass(frozen=True)
class CaseModel:
    """The model a case runs, with its inputs from the configuration slice.

    ``parameters`` is the model's parameter object with the case's ``fixed`` overrides;
    ``initial_state`` is in the model's state units; ``bound`` is the divergence bound
    in the unit of the model's divergence function, ``detection`` the same less
    :data:`~dualspin.studies.outcomes.DETECTION_MARGIN`, where the integrator stops a
    run as divergent.
    """

    model: Model
    parameters: Any
    initial_state: np.ndarray
    bound: float

    @property
    def detection(self) -> float:
        return self.bound - outcomes.DETECTION_MARGIN

    def system(self) -> System:
        """The engine system of the model with this case's bound."""
        return model_system(self.model, self.bound)

    def compiled(self) -> CompiledSystem:
        return model_compiled_system(self.model)

    def vector(self, p=None) -> np.ndarray:
        """The compiled parameter vector of ``p`` (default the case's), detection bound last."""
        return self.model.pack(self.parameters if p is None else p, self.detection)


def case_model(slice_: dict) -> CaseModel:
    """The model named by the slice's case (``model``, the rocket by default) with its
    parameters, initial state and divergence bound.

    The rocket reads the feature point, the top-level ``initial_state`` and
    ``divergence_bound``; another model its block ``models.<name>``.
    """
    spec = slice_["study"]["spec"]
    name = case_inputs.model_name(spec)
    model = load_model(name)
    if name == DEFAULT_MODEL:
        return CaseModel(model, case_parameters(slice_, spec.get("fixed")),
                         case_inputs.initial_state(slice_), case_inputs.divergence_bound(slice_))
    values = case_inputs.model_values(slice_, name, **case_inputs.overrides(spec.get("fixed")))
    return CaseModel(model, model.make_parameters(values),
                     case_inputs.model_initial_state(slice_, name),
                     case_inputs.model_divergence_bound(slice_, name))


def case_parameters(slice_: dict, fixed: dict | None = None) -> RocketParameters:
    """Parameters of the slice's feature point with a case's ``fixed`` overrides applied."""
    return parameters_from_slice(slice_, **case_inputs.overrides(fixed))


def sign_combinations(x0) -> tuple[np.ndarray, list[str]]:
    """The 2**n states ``(±|x0_1|, …, ±|x0_n|)`` and their sign patterns (e.g. ``"-+-+"``)."""
    mag = np.abs(np.asarray(x0, dtype=float))
    n = mag.size
    signs = np.array([[-1.0 if (k >> (n - 1 - i)) & 1 else 1.0 for i in range(n)]
                      for k in range(2 ** n)])
    patterns = ["".join("+" if s > 0 else "-" for s in row) for row in signs]
    return signs * mag, patterns


def parameter_grid(start: float, stop: float, step: float) -> np.ndarray:
    """``start, start ± step, …`` towards ``stop`` (included when on the grid); ``step > 0``."""
    n = int(math.floor(abs(stop - start) / step + 1e-9)) + 1
    return start + math.copysign(step, stop - start) * np.arange(n)


#: CF standard names of the model fields that have one (CF standard name table).
STANDARD_NAMES = {"density": "air_density"}


def field_attrs(field: str, long_name: str, units: str) -> dict[str, str]:
    """:func:`attrs` of a model field, with its CF ``standard_name`` where it has one."""
    out = attrs(long_name, units)
    if field in STANDARD_NAMES:
        out["standard_name"] = STANDARD_NAMES[field]
    return out


def time_attrs(long_name: str = "time since the wind step") -> dict[str, str]:
    """Attributes of a time axis [s]: ``standard_name = "time"`` with the reference
    time :data:`TIME_UNITS` (CF §4.4), t = 0 being the start of the run."""
    return {"long_name": long_name, "standard_name": "time", "units": TIME_UNITS,
            "calendar": "standard",
            "comment": "seconds since the start of the run (t = 0, when the wind steps on); "
                       "the reference date is nominal: the motion has no calendar date"}


def per_element_units(long_name: str, unit_variable: str) -> dict[str, str]:
    """Attributes of a variable whose elements have different units, each given by the
    string variable ``unit_variable`` over the same dimension: ``units = "1"`` (one
    variable has one unit) and a ``comment`` that says where the units are."""
    return {"long_name": long_name, "units": "1",
            "comment": f"each element is in its own unit, the UDUNITS string of "
                       f"{unit_variable} at the same index; units = '1' only because one "
                       f"variable holds quantities of different units"}


def parameters_from_slice(slice_: dict, **overrides) -> RocketParameters:
    """Parameters of the feature point named by the slice's case."""
    return case_inputs.parameters_for(slice_, slice_["study"]["spec"]["feature_point"], **overrides)


def wind_tag(wy2: float, wz2: float) -> str:
    """Claim-id fragment for a wind case: ``wy10``, ``wz40``, ``wy10wz10`` or ``calm``."""
    def fmt(v: float) -> str:
        return f"{v:g}".replace("-", "m").replace(".", "p")
    parts = [f"wy{fmt(wy2)}" if wy2 else "", f"wz{fmt(wz2)}" if wz2 else ""]
    return "".join(parts) or "calm"


@dataclass
class ClaimSet:
    """Accumulates claims and turns them into Dataset variables."""

    ids: list[str] = field(default_factory=list)
    values: list[float] = field(default_factory=list)
    units: list[str] = field(default_factory=list)
    passes: list[float] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    compares: list[str] = field(default_factory=list)
    tolerances: list[float] = field(default_factory=list)

    def add(self, claim: str, value: float, unit: str, *, passed: bool | None = None,
            note: str = "", compare: str = "", tolerance: float = math.nan) -> None:
        """Record claim ``claim``: its value in ``unit`` (a UDUNITS string, e.g.
        ``degree``, ``rad s-1``, ``1``), whether its check holds (None: numeric only),
        and how it was evaluated.  With ``compare`` (another claim's id, computed by
        another study) the claim is a consistency check that the reproduction table
        decides: its value within ``tolerance`` [its unit] of the other claim's."""
        self.ids.append(claim)
        self.values.append(float(value))
        self.units.append(unit)
        self.passes.append(np.nan if passed is None else float(bool(passed)))
        self.notes.append(note)
        self.compares.append(compare)
        self.tolerances.append(float(tolerance))

    def to_dataset(self) -> xr.Dataset:
        coords = {"claim": ("claim", np.array(self.ids, dtype=object),
                            {"long_name": "claim id (docs/protocols.md, "
                                          "'Claims and the reproduction table')"})}
        return xr.Dataset(
            {
                "claim_value": ("claim", np.array(self.values),
                                per_element_units("reproduced value of the claim",
                                                  "claim_unit")),
                "claim_unit": ("claim", np.array(self.units, dtype=object),
                               {"long_name": "unit of claim_value (UDUNITS)", "units": "1"}),
                "claim_pass": ("claim", np.array(self.passes),
                               {"long_name": "qualitative check of the claim (1 holds, 0 fails, "
                                             "NaN numeric only)", "units": "1"}),
                "claim_note": ("claim", np.array(self.notes, dtype=object),
                               {"long_name": "how the claim was evaluated", "units": "1"}),
                **self._comparisons(),
            },
            coords=coords,
        )

    def _comparisons(self) -> dict:
        """``claim_compare`` and ``claim_tolerance``, where a claim is compared with another."""
        if not any(self.compares):
            return {}
        return {
            "claim_compare": ("claim", np.array(self.compares, dtype=object),
                              {"long_name": "claim the value is checked against (empty: "
                                            "none)", "units": "1"}),
            "claim_tolerance": ("claim", np.array(self.tolerances),
                                per_element_units("largest difference from the claim "
                                                  "compared with", "claim_unit")),
        }


# -- values the model cannot give, as results -----------------------------------------------

def _first_nonfinite(row: np.ndarray, names: tuple[str, ...]) -> str:
    k = int(np.argmax(~np.isfinite(row)))
    return f"{names[k] if k < len(names) else k} = {float(row[k])!r}"


def integrate_finite(system: CompiledSystem, params, x0, t_end: float, *, why: str = "",
                     **options) -> tuple[BatchSolution, np.ndarray]:
    """:func:`~dualspin.engine.batch.integrate_batch` over the rows that can be integrated.

    A row whose parameter vector (N, m) or initial state (N, n) holds a NaN or an
    infinity (a threshold the search could not bracket, used as a parameter) is not
    integrated: its samples, saved states, final state and times are NaN, its status
    :data:`NOT_INTEGRATED`, its step counts 0.  Returns the solution over all N rows
    and (N,) reasons: ``""`` for a row integrated, else ``why`` and the first
    non-finite entry, e.g. ``"no threshold: cm_alpha3 = nan"``.
    """
    p = np.atleast_2d(np.asarray(params, dtype=float))
    x = np.atleast_2d(np.asarray(x0, dtype=float))
    n_rows = max(p.shape[0], x.shape[0])
    if p.shape[0] == 1:
        p = np.broadcast_to(p, (n_rows, p.shape[1]))
    if x.shape[0] == 1:
        x = np.broadcast_to(x, (n_rows, x.shape[1]))
    if p.shape[0] != x.shape[0] or p.ndim != 2 or x.ndim != 2:
        return integrate_batch(system, params, x0, t_end, **options), np.full(0, "", object)
    good_p, good_x = np.all(np.isfinite(p), axis=1), np.all(np.isfinite(x), axis=1)
    good = good_p & good_x
    reasons = np.full(n_rows, "", dtype=object)
    prefix = f"{why}: " if why else ""
    for k in np.flatnonzero(~good):
        which = (_first_nonfinite(p[k], system.parameter_names) if not good_p[k]
                 else "initial state " + _first_nonfinite(x[k], system.state_names))
        reasons[k] = f"not integrated: {prefix}{which}"
    sol = integrate_batch(system, np.ascontiguousarray(p[good]), np.ascontiguousarray(x[good]),
                          t_end, **options)
    if good.all():
        return sol, reasons

    def spread(values: np.ndarray, fill):
        out = np.full((n_rows,) + values.shape[1:], fill, dtype=values.dtype)
        out[good] = values
        return out

    full = BatchSolution(
        sol.sample_time, spread(sol.samples, np.nan), sol.save_time, spread(sol.saved, np.nan),
        spread(sol.final_time, np.nan), spread(sol.final_state, np.nan),
        spread(sol.status, NOT_INTEGRATED), spread(sol.t_diverged, np.nan),
        spread(sol.n_steps, 0), spread(sol.n_rejected, 0), spread(sol.crossing_time, np.nan),
        spread(sol.crossing_state, np.nan), spread(sol.n_crossings, 0))
    return full, reasons


#: Type of an equilibrium that Newton did not find (where a study names the type).
NOT_FOUND = "not found"


@dataclass(frozen=True)
class Equilibrium:
    """An equilibrium found, or NaN with the reason it was not."""

    state: np.ndarray     # (n,) [rad, rad, rad/s, rad/s]; NaN when not found
    iterations: int       # Newton iterations; 0 when not found
    reason: str           # "" when found

    @property
    def found(self) -> bool:
        return not self.reason


def find_equilibrium(system: System, p, guess, **newton_kw) -> Equilibrium:
    """Newton's method from ``guess``; a failure is a result, not an exception.

    No convergence, a singular Jacobian, a non-finite iterate, or a guess that is not
    finite (an equilibrium lost before) give a NaN state and the reason.
    """
    x = np.asarray(guess, dtype=float)
    nan = np.full(system.dimension, np.nan)
    if x.shape != (system.dimension,) or not np.all(np.isfinite(x)):
        return Equilibrium(nan, 0, f"no equilibrium: the guess {x.tolist()} is not "
                                   f"{system.dimension} finite numbers")
    try:
        state, iterations = newton_equilibrium(system, p, x, **newton_kw)
    except NewtonError as exc:
        return Equilibrium(nan, 0, f"no equilibrium from the guess {x.tolist()}: {exc}")
    return Equilibrium(state, int(iterations), "")


def follow_branch(system: System, p, name: str, values, x0,
                  **kw) -> tuple[EquilibriumBranch, np.ndarray]:
    """:func:`~dualspin.engine.equilibria.continue_equilibrium`, kept up to where the
    branch is lost (a fold, or no convergence at the first value) and NaN beyond.

    Returns the branch at every one of ``values`` and (K,) reasons (``""`` where the
    point was found).  Where nothing is lost the branch is ``continue_equilibrium``'s
    own; after a loss the part found is followed again one step at a time to locate it.
    """
    values = np.asarray(values, dtype=float)
    reasons = np.full(values.size, "", dtype=object)
    try:
        return continue_equilibrium(system, p, name, values, x0, **kw), reasons
    except (ContinuationError, NewtonError) as exc:
        first_error = str(exc)
    states = np.full((values.size, system.dimension), np.nan)
    iterations = np.zeros(values.size, dtype=int)
    start = find_equilibrium(system, system.with_parameter(p, name, float(values[0])), x0,
                             **{k: v for k, v in kw.items() if k != "min_step"})
    lost = 0
    if start.found:
        states[0], iterations[0] = start.state, start.iterations
        min_step = kw.get("min_step")
        if min_step is None and values.size > 1:
            min_step = 1e-6 * max(float(np.max(np.abs(np.diff(values)))), 1e-12)
        for k in range(1, values.size):
            try:
                piece = continue_equilibrium(system, p, name, values[k - 1:k + 1], states[k - 1],
                                             **{**kw, "min_step": min_step})
            except (ContinuationError, NewtonError) as exc:
                first_error = str(exc)
                lost = k
                break
            states[k], iterations[k] = piece.state[-1], piece.iterations[-1]
        else:
            lost = values.size
    else:
        first_error = start.reason
    reasons[lost:] = (f"equilibrium branch lost before {name} = {values[lost]:.10g}: "
                      f"{first_error}") if lost < values.size else ""
    return EquilibriumBranch(name, values, states, iterations), reasons


def branch_eigenvalues(jac) -> np.ndarray:
    """Eigenvalues of Jacobians (..., n, n) by decreasing imaginary part; NaN where the
    Jacobian is not finite (a point of a branch that was not found)."""
    jac = np.asarray(jac, dtype=float)
    ok = np.all(np.isfinite(jac), axis=(-2, -1))
    out = np.full(jac.shape[:-1], np.nan + 1j * np.nan, dtype=complex)
    if np.any(ok):
        out[ok] = sorted_eigenvalues(jac[ok])
    return out


def reason_variable(dims, reasons, long_name: str = "why the value is NaN "
                    "(empty where it was computed)") -> tuple:
    """A Dataset variable of reason strings over ``dims``."""
    return outcomes.reasons(dims, reasons, long_name)
