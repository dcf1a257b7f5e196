"""What every study shares: the rocket as an engine :class:`System`, and claim records.

A study may report *claims*: numbers (or pass/fail checks) that the reproduction
table compares with the paper.  They travel inside the study's Dataset as the
variables ``claim_value``, ``claim_unit``, ``claim_pass`` and ``claim_note`` over
the dimension ``claim`` (the claim ids of ``PAPER.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from .. import config as cfg
from ..engine import System
from ..engine.batch import CompiledSystem
from ..model import STATE_NAMES, RocketParameters, jacobian, rhs, total_angle_of_attack
from ..model.compiled import PARAMETER_NAMES, rocket_divergence_compiled, rocket_rhs_compiled

__all__ = ["rocket_system", "rocket_compiled_system", "ClaimSet", "wind_tag",
           "parameters_from_slice", "case_parameters", "sign_combinations", "parameter_grid",
           "attrs"]

DEG = 180.0 / math.pi


def rocket_system(divergence_bound_rad: float = math.pi / 2) -> System:
    """The angular-motion ODE as an engine system; diverges past the given total angle."""

    def with_parameter(p: RocketParameters, name: str, value: float) -> RocketParameters:
        return p.replace(**{name: value})

    def divergence(x):
        return float(total_angle_of_attack(x[0], x[1])) - divergence_bound_rad

    return System(rhs=rhs, jacobian=jacobian, with_parameter=with_parameter,
                  state_names=STATE_NAMES, divergence=divergence)


def rocket_compiled_system() -> CompiledSystem:
    """The angular-motion ODE as a compiled system for batched integration.

    Its parameter vectors come from :func:`dualspin.model.compiled.parameter_vector`;
    the divergence bound travels inside them.
    """
    return CompiledSystem(rhs=rocket_rhs_compiled, state_names=STATE_NAMES,
                          parameter_names=PARAMETER_NAMES, divergence=rocket_divergence_compiled)


def case_parameters(slice_: dict, fixed: dict | None = None) -> RocketParameters:
    """Parameters of the slice's feature point with a case's ``fixed`` overrides applied."""
    return parameters_from_slice(slice_, **cfg.overrides(fixed))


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


def attrs(long_name: str, units: str) -> dict[str, str]:
    """NetCDF variable attributes."""
    return {"long_name": long_name, "units": units}


def parameters_from_slice(slice_: dict, **overrides) -> RocketParameters:
    """Parameters of the feature point named by the slice's case."""
    return cfg.parameters_for(slice_, slice_["study"]["spec"]["feature_point"], **overrides)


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

    def add(self, claim: str, value: float, unit: str, *, passed: bool | None = None,
            note: str = "") -> None:
        self.ids.append(claim)
        self.values.append(float(value))
        self.units.append(unit)
        self.passes.append(np.nan if passed is None else float(bool(passed)))
        self.notes.append(note)

    def to_dataset(self) -> xr.Dataset:
        coords = {"claim": ("claim", np.array(self.ids, dtype=object),
                            {"long_name": "claim id (PAPER.md)"})}
        return xr.Dataset(
            {
                "claim_value": ("claim", np.array(self.values),
                                {"long_name": "reproduced value of the claim",
                                 "units": "see claim_unit"}),
                "claim_unit": ("claim", np.array(self.units, dtype=object),
                               {"long_name": "unit of claim_value", "units": "1"}),
                "claim_pass": ("claim", np.array(self.passes),
                               {"long_name": "qualitative check of the claim (1 holds, 0 fails, "
                                             "NaN numeric only)", "units": "1"}),
                "claim_note": ("claim", np.array(self.notes, dtype=object),
                               {"long_name": "how the claim was evaluated", "units": "1"}),
            },
            coords=coords,
        )
