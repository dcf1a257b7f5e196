"""The paper's own numbers, from the one data file that tests, CI and the report read.

``data/paper_claims.csv`` holds one row per claim (docs/protocols.md, 'Claims and the
reproduction table'): the section, the statement, the printed value (empty where the
paper gives none), its unit, the tolerance (``abs`` in the unit, ``rel`` as a fraction,
``sign`` when the paper gives only a direction — the value is then ±1 — or ``check`` for
a pass/fail test the study makes) and what the model is expected to do: ``reproduce``
(CI enforces the tolerance or the check) or ``deviate`` (docs/model.md, 'Departures from
the printed paper', says why; reported, not enforced).
"""

from __future__ import annotations

from importlib import resources

import pandas as pd

__all__ = ["paper_claims", "reference_values", "EXPECTATIONS", "TOLERANCE_KINDS"]

#: Files read here, part of the source digest of every module that imports this one.
__data_files__ = ("data/paper_claims.csv", "data/reference_values.csv")

EXPECTATIONS = ("reproduce", "deviate")
TOLERANCE_KINDS = ("abs", "rel", "sign", "check")


def paper_claims() -> pd.DataFrame:
    """The paper's claims, indexed by claim id."""
    with resources.files("dualspin.data").joinpath("paper_claims.csv").open() as fh:
        df = pd.read_csv(fh, dtype={"note": str}, keep_default_na=True)
    df["note"] = df["note"].fillna("")
    bad = ~df["expect"].isin(EXPECTATIONS) | ~df["tolerance_kind"].isin(TOLERANCE_KINDS)
    if bad.any() or df["claim"].duplicated().any():
        raise ValueError("paper_claims.csv: bad expect/tolerance_kind or duplicate claim ids: "
                         f"{df.loc[bad | df['claim'].duplicated(), 'claim'].tolist()}")
    return df.set_index("claim")


def reference_values() -> pd.DataFrame:
    """This pipeline's own reference results for claims it is expected *not* to reproduce.

    ``data/reference_values.csv`` (columns ``claim, value, unit, tolerance, note``) pins the
    rigorous results where the model departs from the paper (§4.3), so that a change of
    code that moves them is caught although no paper value can.  ``value`` may be empty
    for a claim whose result is "none found" (the reproduced value must then be NaN).
    """
    with resources.files("dualspin.data").joinpath("reference_values.csv").open() as fh:
        df = pd.read_csv(fh, dtype={"note": str})
    df["note"] = df["note"].fillna("")
    if df["claim"].duplicated().any() or (df["tolerance"] <= 0).any():
        raise ValueError("reference_values.csv: duplicate claim ids or a tolerance <= 0")
    return df.set_index("claim")
