r"""The contract of a model: one object that carries everything the studies need of an ODE.

A :class:`Model` is an autonomous ODE ``x' = f(x, p)`` with its names and units, as
DynamicalSystems.jl keeps a system in one object and writes every analysis as a
function of it.  The studies never import an ODE: they take the model a case names
(``model:`` in its configuration, ``rocket4`` by default) from the catalog
(:mod:`dualspin.model.catalog`) and build from it the engine's systems
(:func:`dualspin.studies.common.model_system`, ``model_compiled_system``).

What a model carries
--------------------
* its states, in the order of the state vector: name, UDUNITS unit, long name and the
  symbol of figure labels (:class:`Quantity`);
* its parameters: the same for each named parameter a configuration may set, sweep or
  fix (:class:`Quantity`), and :attr:`Model.make_parameters`, which builds the
  parameter object the right-hand side takes from ``{name: value}`` (validating it);
* the right-hand side and its Jacobian twice: NumPy callables of the parameter object,
  vectorised over leading axes of ``x`` (``rhs(x, p)`` of shape ``x.shape``,
  ``jacobian(x, p)`` of shape ``x.shape + (n,)``), and Numba ``@njit`` kernels of one
  state and a float64 parameter vector (``rhs_compiled(x, p, out)``,
  ``jacobian_compiled(x, p, out)``), that vector being :attr:`Model.pack`'s
  ``pack(p, bound)`` ordered as :attr:`Model.vector_names`, the divergence bound last;
* its divergence criterion: ``divergence(x, bound) > 0`` (NumPy, one state) and the
  compiled ``divergence_compiled(x, p)`` (the bound read from the vector), with optional
  Lipschitz weights that let the integrator skip evaluating it far from the bound;
* its Poincaré sections: for each state a projection may show, the ``@njit``
  ``s(x, p)`` whose downward zero crossings are the maxima of that state (its rate);
* what the studies report beside the state: ``observables`` ``{name: (g(x, p), long
  name, unit)}`` (the rocket's total angle of attack), the states whose amplitude the
  divergence bound limits, the parameters of the undisturbed reference (``baseline``:
  the rocket without wind), a first guess of the equilibrium, and closed forms of its
  bifurcations where the mathematics gives them (``closed_forms``: ``"hopf"``, the
  Hopf value of a parameter at the others of ``p``, ``f(p, name)``; optionally
  ``"hopf_frequency"`` and ``"first_lyapunov"`` there, alike);
* optionally its point symmetry: ``odd_parameters(v)`` of a packed parameter vector
  ``v`` names the parameters that reverse with the state, ``f(−x, R v) = −f(x, v)``
  with ``R`` negating them and the divergence function even, or returns None where
  ``v`` breaks the symmetry (the rocket: the transverse wind, while its canards are
  undeflected); the threshold search then runs a problem and its reflection once;
* optionally a forced form of its right-hand side, ``forced_rhs_compiled(t, x, p, out)``:
  the ODE under a forcing that varies with time, whose coefficients follow the model's
  own entries in ``p`` (the rocket's gusts, :mod:`dualspin.model.gusts`), and that is
  ``rhs_compiled`` bit for bit on the model's vector alone.  The model's trajectories and
  sections then run this one driver, forced or not; its periodic orbits (variational
  equations) keep the autonomous ``rhs_compiled``.

Units and display
-----------------
Angles are stored in ``rad``; :meth:`Model.display` gives the factor and UDUNITS unit
a state is written in (``degree`` for an angle, its own unit otherwise), and
:meth:`Model.config_unit` the unit its configuration spells (``deg``).  Time is in
seconds for every model (a dimensionless ODE reads ``s`` as its time unit).

The model layer imports no other layer: the engine's ``System`` and
``CompiledSystem`` are built from a model one layer up.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

__all__ = ["Quantity", "Model", "DEGREES_PER_RADIAN"]

DEGREES_PER_RADIAN = 180.0 / math.pi


@dataclass(frozen=True)
class Quantity:
    """A named quantity of a model: a state component or a parameter.

    ``unit`` is a UDUNITS string (``rad``, ``rad s-1``, ``kg m-3``, ``1``); ``symbol``
    is how figure labels write it (``δ1``, ``ρ``), ``text`` how notes in plain ASCII do
    (``rho``); both default to the name.
    """

    name: str
    unit: str
    long_name: str
    symbol: str = ""
    text: str = ""

    def label(self) -> str:
        """The symbol, or the name where there is none."""
        return self.symbol or self.name

    def plain(self) -> str:
        """The plain-text name of notes and logs (``rho`` for the density)."""
        return self.text or self.name


def _frozen(mapping) -> Mapping:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class Model:
    """One ODE with everything a study asks of it (module notes)."""

    name: str
    title: str
    states: tuple[Quantity, ...]
    parameters: Mapping[str, Quantity]
    make_parameters: Callable[[Mapping[str, float]], Any]
    with_parameter: Callable[[Any, str, float], Any]
    rhs: Callable[[np.ndarray, Any], np.ndarray]
    jacobian: Callable[[np.ndarray, Any], np.ndarray]
    divergence: Callable[[np.ndarray, float], float]
    rhs_compiled: Any
    jacobian_compiled: Any
    divergence_compiled: Any
    pack: Callable[[Any, float], np.ndarray]
    vector_names: tuple[str, ...]
    sections: Mapping[str, Any] = field(default_factory=dict)
    divergence_lipschitz: tuple[float, ...] | None = None
    observables: Mapping[str, tuple[Callable, str, str]] = field(default_factory=dict)
    bounded_states: tuple[str, ...] = ()
    baseline: Callable[[Any], Any] | None = None
    equilibrium_guess: Callable[[Any], np.ndarray] | None = None
    closed_forms: Mapping[str, Callable[[Any, str], float]] = field(default_factory=dict)
    odd_parameters: Callable[[np.ndarray], tuple[str, ...] | None] | None = None
    forced_rhs_compiled: Any = None

    def __post_init__(self):
        for key in ("parameters", "sections", "observables", "closed_forms"):
            object.__setattr__(self, key, _frozen(getattr(self, key)))
        names = self.state_names
        if not names or len(set(names)) != len(names):
            raise ValueError(f"Model {self.name!r}: states {names!r} must be distinct and "
                             "at least one")
        for key in ("make_parameters", "with_parameter", "rhs", "jacobian", "divergence", "pack"):
            if not callable(getattr(self, key)):
                raise TypeError(f"Model {self.name!r}: {key} = {getattr(self, key)!r} must be "
                                "callable")
        if self.vector_names[-1:] != ("divergence_bound",):
            raise ValueError(f"Model {self.name!r}: vector_names {self.vector_names!r} must end "
                             "with 'divergence_bound'")
        unknown = [s for s in (*self.sections, *self.bounded_states) if s not in names]
        if unknown:
            raise ValueError(f"Model {self.name!r}: sections or bounded states {unknown} are "
                             f"not states (have {list(names)})")
        if self.divergence_lipschitz is not None and len(self.divergence_lipschitz) != len(names):
            raise ValueError(f"Model {self.name!r}: divergence_lipschitz needs one weight per "
                             f"state ({len(names)}), got {self.divergence_lipschitz!r}")

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.states)

    @property
    def state_units(self) -> tuple[str, ...]:
        return tuple(s.unit for s in self.states)

    @property
    def dimension(self) -> int:
        return len(self.states)

    @property
    def projection_states(self) -> tuple[str, ...]:
        """The states a projection sequence may show: those with a Poincaré section."""
        return tuple(self.sections)

    def state(self, name: str) -> Quantity:
        """The state component ``name``; :class:`KeyError` naming those there are."""
        for s in self.states:
            if s.name == name:
                return s
        raise KeyError(f"model {self.name!r} has no state {name!r} (states: "
                       f"{', '.join(self.state_names)})")

    def index(self, name: str) -> int:
        """Position of state ``name`` in the state vector."""
        return self.state_names.index(self.state(name).name)

    def parameter(self, name: str) -> Quantity:
        """The parameter ``name``; :class:`KeyError` naming those there are."""
        if name not in self.parameters:
            raise KeyError(f"model {self.name!r} has no parameter {name!r} (parameters: "
                           f"{', '.join(self.parameters)})")
        return self.parameters[name]

    def display(self, name: str) -> tuple[float, str]:
        """``(factor, unit)`` state ``name`` is written in: an angle in degrees."""
        unit = self.state(name).unit
        return (DEGREES_PER_RADIAN, "degree") if unit == "rad" else (1.0, unit)

    def config_unit(self, name: str) -> str:
        """The unit a configuration gives a quantity of state ``name`` in (``deg`` for an
        angle, as every angle of the configuration)."""
        unit = self.state(name).unit
        return "deg" if unit == "rad" else unit

    def guess(self, p) -> np.ndarray:
        """First guess of the equilibrium at ``p``: the model's own, else the origin."""
        if self.equilibrium_guess is None:
            return np.zeros(self.dimension)
        return np.asarray(self.equilibrium_guess(p), dtype=float)
