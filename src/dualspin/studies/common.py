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
from ..model import STATE_NAMES, RocketParameters, jacobian, rhs, total_angle_of_attack

__all__ = ["rocket_system", "ClaimSet", "wind_tag", "parameters_from_slice"]

DEG = 180.0 / math.pi


def rocket_system(divergence_bound_rad: float = math.pi / 2) -> System:
    """The angular-motion ODE as an engine system; diverges past the given total angle."""

    def with_parameter(p: RocketParameters, name: str, value: float) -> RocketParameters:
        return p.replace(**{name: value})

    def divergence(x):
        return float(total_angle_of_attack(x[0], x[1])) - divergence_bound_rad

    return System(rhs=rhs, jacobian=jacobian, with_parameter=with_parameter,
                  state_names=STATE_NAMES, divergence=divergence)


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
