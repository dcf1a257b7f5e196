"""What the hopf study finds, in plain sentences and table rows, for the report's Hopf
section and the figures that show the analysis (Fig. 7, the Hopf figure).

Input: one hopf output per case (:class:`~dualspin.report.inputs.DatasetEntry`), in the
study's schema: ``hopf_density`` [kg m⁻³], ``hopf_frequency`` [rad s⁻¹], the first
Lyapunov coefficient ``first_lyapunov`` (state units, normalised as
:data:`L1_NORMALISATION` says) and the ``criticality`` attribute, the periodic orbits
(``cycle_amplitude``, ``cycle_stable``, dimension ``fold``), and the half-range of δ1 [deg]
in the paper's 7-s window (``amplitude_protocol``) and at the end of a long run
(``amplitude_long``, ``long_time`` [s]).  Output: plain text and :class:`HopfRow` data,
no HTML.  A value the output holds as NaN reads as "no value" with its recorded reason
(:mod:`dualspin.report.values`); nothing raises on a missing variable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import xarray as xr

from ..figures.labels import case_wind
from ..io import scalar_value
from .inputs import DatasetEntry, units_of
from .reasons import reason_for
from .units import num, plain_text, unit_label, with_unit
from .values import Reading, angle_text, read_value

__all__ = ["L1_NORMALISATION", "HOPF_COLUMNS", "HopfRow", "case_label", "hopf_sentences",
           "model_hopf_sentences",
           "long_run_reading", "hopf_header", "hopf_rows", "hopf_claims"]

#: How the first Lyapunov coefficient is normalised (its magnitude depends on it).
L1_NORMALISATION = (
    "l1 is Kuznetsov's first Lyapunov coefficient with the critical eigenvector q of "
    "the Jacobian (A q = iω q) in the state units (rad, rad, rad s⁻¹, rad s⁻¹) scaled to "
    "⟨q, q⟩ = q̄ᵀq = 1 with Re q ⊥ Im q and the adjoint p (Aᵀp = −iω p) to ⟨p, q⟩ = 1; "
    "its magnitude scales with |q|² and so depends on that choice, its sign, which "
    "decides the kind of bifurcation, does not.")

#: Columns of the table of hopf cases: (heading, variable whose unit it shows, default unit).
HOPF_COLUMNS = (("case", "", ""), ("Hopf point ρ", "hopf_density", "kg m-3"),
                ("frequency", "hopf_frequency", "rad s-1"), ("l1", "", ""), ("kind", "", ""),
                ("periodic orbits (stable)", "", ""), ("folds", "", ""),
                ("half-range, 7-s window", "amplitude_protocol", "deg"),
                ("half-range, long run", "amplitude_long", "deg"))


@dataclass(frozen=True)
class HopfRow:
    """One hopf case for the table: the case with its wind, the Hopf point, its
    frequency, l1, the kind of bifurcation (``""`` where the output states none; then
    ``criticality`` is the coded variable, if any), the number of periodic orbits and of
    stable ones, the folds of their branch, and the two half-ranges of δ1."""

    case: str
    density: Reading
    frequency: Reading
    first_lyapunov: Reading
    kind: str
    criticality: Reading
    orbits: int
    stable: int
    folds: int
    amplitude_protocol: Reading
    amplitude_long: Reading


def case_label(entry: DatasetEntry) -> str:
    """``fp1_rho_wy20 (w_y2 = 20 m s⁻¹)``: the case and its wind (``no wind`` if none)."""
    wy2, wz2 = case_wind({**entry.ds.attrs, "case": entry.case})
    wind = ", ".join(with_unit(f"{name} = {num(v, 6)}", "m s-1")
                     for name, v in (("w_y2", wy2), ("w_z2", wz2)) if v)
    return f"{entry.case} ({wind or 'no wind'})"


def _crossing(ds: xr.Dataset, label: str) -> str:
    """The sentence on a Hopf point found: where, at what frequency, l1 and the kind."""
    l1 = scalar_value(ds, "first_lyapunov")
    kind = str(ds.attrs.get("criticality", "")).strip()
    text = (f"{label}: a pair of eigenvalues of the equilibrium crosses the imaginary axis at "
            f"ρ = {read_value(ds, 'hopf_density').text()}, "
            f"frequency {read_value(ds, 'hopf_frequency').text()}")
    if math.isfinite(l1):
        text += f"; first Lyapunov coefficient l1 = {num(l1, 3)}"
    if kind:
        text += f": the bifurcation is {kind}"
        if kind == "subcritical":
            text += ", so the cycle born there is unstable and no small stable oscillation exists near it"
        elif kind == "supercritical":
            text += ", so a small stable limit cycle is born there"
    return text + "."


def _no_crossing(ds: xr.Dataset, label: str) -> str:
    """The sentence on a branch without a Hopf point: over which densities, and why."""
    rhos = ds["density"].values.astype(float)
    span = (f" for ρ from {num(np.nanmin(rhos), 3)} to "
            f"{with_unit(num(np.nanmax(rhos), 3), units_of(ds, 'density'))}"
            if rhos.size else "")
    why = reason_for(ds, "hopf_density")
    return (f"{label}: no Hopf point{span}: {why}." if why else
            f"{label}: no eigenvalue pair of the equilibrium crosses the imaginary axis"
            f"{span}; there is no Hopf point in that range.")


def _orbits(ds: xr.Dataset, label: str) -> str:
    """The sentence on the periodic orbits: how many, how many stable, the folds."""
    stable = int((np.asarray(ds["cycle_stable"].values) == 1).sum()) \
        if "cycle_stable" in ds.variables else None
    folds = ds.sizes.get("fold", 0)
    text = f"{label}: {ds['cycle_amplitude'].size} periodic orbits on the branch"
    if stable is not None:
        text += f", {stable} of them stable"
    return text + f"; {folds} fold{'s' if folds != 1 else ''}."


def long_run_reading(protocol: float, long: float) -> str:
    """What the half-range of δ1 at the end of the long run, ``long``, says against the
    one in the paper's 7-s window, ``protocol`` (both [deg]): below half of it the
    oscillation dies away, above 1.5 times it grows, else it persists; ``""`` where
    either is missing or the window's is not positive."""
    if not (math.isfinite(protocol) and math.isfinite(long) and protocol > 0):
        return ""
    ratio = long / protocol
    if ratio < 0.5:
        return "the oscillation of the window dies away, a transient rather than a limit cycle"
    if ratio > 1.5:
        return "the oscillation grows beyond the window"
    return "the oscillation persists at about the window's amplitude"


def _long_run(ds: xr.Dataset, label: str) -> str:
    """The sentence on the paper's 7-s window beside the long run at the portrait's ρ."""
    protocol, long = scalar_value(ds, "amplitude_protocol"), scalar_value(ds, "amplitude_long")
    portrait = ds.attrs.get("portrait_density", "")
    end = float(np.nanmax(ds["long_time"].values)) if "long_time" in ds.variables \
        and ds["long_time"].size else math.nan
    text = (f"{label}: at ρ = {with_unit(num(portrait, 3), 'kg m-3')} the half-range of δ1 is "
            f"{angle_text(protocol, 3)} in the paper's 7-s window after its transient and "
            f"{angle_text(long, 3)} at the end of the {num(end, 4)}-s run")
    reading = long_run_reading(protocol, long)
    return text + (f": {reading}" if reading else "") + "."


def hopf_sentences(entry: DatasetEntry) -> list[str]:
    """Plain sentences on one hopf case: the crossing (or why there is none), the
    periodic orbits, the 7-s window beside the long run; each only where the output
    holds it, its units and numbers spelled as the report spells them."""
    ds = entry.ds
    label = case_label(entry)
    out = []
    if math.isfinite(scalar_value(ds, "hopf_density")):
        out.append(_crossing(ds, label))
    elif "density" in ds.variables:
        out.append(_no_crossing(ds, label))
    if "cycle_amplitude" in ds.variables and ds["cycle_amplitude"].size:
        out.append(_orbits(ds, label))
    if math.isfinite(scalar_value(ds, "amplitude_protocol")) or \
            math.isfinite(scalar_value(ds, "amplitude_long")):
        out.append(_long_run(ds, label))
    return [plain_text(s) for s in out]


def model_hopf_sentences(entry: DatasetEntry) -> list[str]:
    """Plain sentences on a hopf case of a model other than the rocket: the Hopf point
    in its branch parameter (the output's ``parameter``), the closed form where the
    study wrote one, l1 and the kind, and the periodic orbits."""
    ds = entry.ds
    name = str(ds.attrs.get("parameter", ""))
    label = f"{entry.case} ({ds.attrs.get('model', '')})"
    found = scalar_value(ds, f"hopf_{name}") if f"hopf_{name}" in ds.variables else math.nan
    if not math.isfinite(found):
        why = reason_for(ds, f"hopf_{name}")
        return [plain_text(f"{label}: no Hopf point in {name}" + (f": {why}." if why else "."))]
    text = (f"{label}: the equilibrium loses stability at {name} = "
            f"{read_value(ds, f'hopf_{name}').text()}, frequency "
            f"{read_value(ds, 'hopf_frequency').text()}")
    if f"closed_form_{name}" in ds.variables:
        exact = scalar_value(ds, f"closed_form_{name}")
        rel = abs(found - exact) / abs(exact) if exact else math.nan
        text += (f"; the closed form gives {num(exact, 10)}, "
                 + ("the same value" if rel == 0 else f"a relative difference of {rel:.1e}"))
    l1 = scalar_value(ds, "first_lyapunov")
    kind = str(ds.attrs.get("criticality", "")).strip()
    if math.isfinite(l1):
        text += f"; l1 = {num(l1, 3)}, {kind}"
    out = [text + "."]
    if "cycle_amplitude" in ds.variables and ds["cycle_amplitude"].size:
        out.append(_orbits(ds, label))
    return [plain_text(s) for s in out]


def hopf_header(first: xr.Dataset) -> tuple[str, ...]:
    """The headings of :data:`HOPF_COLUMNS`, each with the unit of ``first`` (the first
    output) in brackets where the column has one."""
    return tuple(heading + (f" [{unit_label(units_of(first, name) or default)}]" if name else "")
                 for heading, name, default in HOPF_COLUMNS)


def hopf_rows(entries: list[DatasetEntry]) -> list[HopfRow]:
    """One :class:`HopfRow` per hopf output, in input order."""
    rows = []
    for entry in entries:
        ds = entry.ds
        stable = int((np.asarray(ds["cycle_stable"].values) == 1).sum()) \
            if "cycle_stable" in ds.variables else 0
        rows.append(HopfRow(
            case_label(entry), read_value(ds, "hopf_density"), read_value(ds, "hopf_frequency"),
            read_value(ds, "first_lyapunov"), str(ds.attrs.get("criticality", "") or "").strip(),
            read_value(ds, "criticality"),
            ds["cycle_amplitude"].size if "cycle_amplitude" in ds.variables else 0, stable,
            ds.sizes.get("fold", 0), read_value(ds, "amplitude_protocol"),
            read_value(ds, "amplitude_long")))
    return rows


def hopf_claims(table: pd.DataFrame) -> pd.DataFrame:
    """The claims of the reproduction table on the Hopf question (ids ``hopf.*``)."""
    return table[table["claim"].astype(str).str.startswith("hopf.")]
