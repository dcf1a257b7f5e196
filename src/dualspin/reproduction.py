"""The reproduction table: every claim of the paper beside what the pipeline computed.

Columns: ``claim, paper, reproduced, unit, abs_diff, rel_diff, tolerance, verdict,
note``, followed by ``expect`` and ``statement`` from the paper data file
(:data:`COLUMNS`).  :func:`read_table` reads the table back from its CSV file and
raises :class:`~dualspin.io.InputError` naming the file when it is missing, empty,
not CSV, lacks a column its reader needs, has a non-number in a numeric column or
lists a claim twice.

A claim computed in another unit than the paper data file's is refused; units are
compared whatever their spelling (``deg`` in the paper file is ``degree`` in the outputs,
which use UDUNITS names: :func:`same_unit`).

Verdicts:

* ``reproduced`` / ``deviates`` — a numeric claim within / outside its tolerance, a
  direction (``sign``) that agrees / disagrees, or a qualitative check (``check``)
  that holds / fails;
* ``recorded`` — a computed quantity with no paper value and no check;
* ``pending`` — a claim of the paper that no configured study computes yet.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable

import numpy as np
import pandas as pd
import xarray as xr

from .io import InputError, require_variables, source_of
from .paper import paper_claims

__all__ = ["collect_claims", "reproduction_table", "failed_claims", "reference_failures",
           "read_table", "same_unit", "udunits_spelling", "COLUMNS", "TEXT_COLUMNS",
           "NUMBER_COLUMNS", "CHECK_COLUMNS", "CLAIM_VARIABLES"]

COLUMNS = ["claim", "paper", "reproduced", "unit", "abs_diff", "rel_diff", "tolerance",
           "verdict", "note", "expect", "statement"]
#: Columns read as text (empty cells stay ''), and as numbers (empty cells are NaN).
TEXT_COLUMNS = ("claim", "unit", "tolerance", "verdict", "note", "expect", "statement")
NUMBER_COLUMNS = ("paper", "reproduced", "abs_diff", "rel_diff")
#: What :func:`failed_claims`, :func:`reference_failures` and the check print need.
CHECK_COLUMNS = ("claim", "paper", "reproduced", "tolerance", "verdict", "expect")
#: Variables of a study Dataset with a ``claim`` dimension.
CLAIM_VARIABLES = ("claim_value", "claim_unit", "claim_pass", "claim_note")


def collect_claims(datasets: Iterable[xr.Dataset]) -> pd.DataFrame:
    """Concatenate the ``claim_*`` variables of the study Datasets (indexed by claim id).

    The claim ids are the labels ``claim``: the dimension of a Dataset as the studies
    and :func:`~dualspin.io.read_dataset` give it, or the auxiliary coordinate over
    ``claim_index`` of a file opened otherwise (the layout on disk).  Each claim is in
    its own unit, ``claim_unit``."""
    frames = []
    for ds in datasets:
        if "claim" not in ds.variables:
            continue
        require_variables(ds, CLAIM_VARIABLES, "the reproduction table")
        frames.append(pd.DataFrame({
            "claim": [str(c) for c in ds["claim"].values],
            "reproduced": ds["claim_value"].values.astype(float),
            "unit": [str(u) for u in ds["claim_unit"].values],
            "passed": ds["claim_pass"].values.astype(float),
            "study_note": [str(n) for n in ds["claim_note"].values],
            "source": source_of(ds),
            "compare": ([str(c) for c in ds["claim_compare"].values]
                        if "claim_compare" in ds.variables else ""),
            "compare_tolerance": (ds["claim_tolerance"].values.astype(float)
                                  if "claim_tolerance" in ds.variables else np.nan),
        }))
    if not frames:
        return pd.DataFrame(columns=["reproduced", "unit", "passed", "study_note", "source"],
                            index=pd.Index([], name="claim"))
    df = pd.concat(frames, ignore_index=True)
    dup = df[df["claim"].duplicated(keep=False)]
    if len(dup):
        where = "; ".join(f"{c} in {', '.join(g['source'].replace('', 'a dataset'))}"
                          for c, g in dup.groupby("claim", sort=False))
        raise InputError(f"claims computed by more than one study output: {where}")
    return df.set_index("claim")


#: Spellings of a unit in the paper data file (and in outputs written before the outputs
#: took UDUNITS names), by their UDUNITS name: ``deg`` is not a UDUNITS unit, ``degree`` is.
_SPELLINGS = {"deg": "degree", "degrees": "degree"}
_WORD = re.compile(r"[A-Za-z_]+")


def udunits_spelling(unit) -> str:
    """A unit string with every word in its UDUNITS spelling: ``deg/(m s-1)`` ->
    ``degree/(m s-1)``; spaces around it dropped."""
    return _WORD.sub(lambda m: _SPELLINGS.get(m[0], m[0]), str(unit).strip())


def same_unit(a, b) -> bool:
    """Whether two unit strings name the same unit, whatever spelling each uses
    (``deg`` and ``degree``, see :func:`udunits_spelling`)."""
    return udunits_spelling(a) == udunits_spelling(b)


def _tolerance_text(value: float, kind: str, unit: str) -> str:
    if kind == "abs":
        return f"±{value:g}" + ("" if unit == "1" else f" {unit}")
    if kind == "rel":
        return f"±{100 * value:g} %"
    return kind if kind in ("check", "sign") else ""


#: Claim ids of the consistency checks the pipeline states of itself: two of its own
#: results that must agree (verdict ``consistent`` or ``inconsistent``), not the paper's.
CONSISTENCY_PREFIX = "consistency."


def _verdict(paper: float, reproduced: float, passed: float, tol: float, kind: str,
             consistency: bool = False) -> str:
    if consistency:
        return ("consistent" if passed == 1.0 else "inconsistent") if np.isfinite(passed) \
            else "pending"
    if not np.isfinite(reproduced) and not np.isfinite(passed):
        return "pending"
    if kind == "check" or (not np.isfinite(paper) and np.isfinite(passed)):
        return "reproduced" if passed == 1.0 else "deviates"
    if not np.isfinite(paper):
        return "recorded"
    if not np.isfinite(reproduced):
        return "deviates"
    if kind == "sign":
        return "reproduced" if np.sign(reproduced) == np.sign(paper) else "deviates"
    diff = abs(reproduced - paper)
    limit = tol if kind == "abs" else tol * abs(paper)
    return "reproduced" if diff <= limit * (1 + 1e-12) else "deviates"


def _compared(claims: pd.DataFrame) -> pd.DataFrame:
    """Consistency claims that name another claim (``compare``) and a tolerance, decided
    here: they hold when their value is within the tolerance of the other's; a missing
    other claim leaves them pending (NaN)."""
    if "compare" not in claims.columns:
        return claims
    claims = claims.copy()
    for cid in claims.index[claims["compare"].astype(str) != ""]:
        other, tol = str(claims.loc[cid, "compare"]), float(claims.loc[cid, "compare_tolerance"])
        value = float(claims.loc[cid, "reproduced"])
        if other not in claims.index:
            claims.loc[cid, "passed"] = np.nan
            claims.loc[cid, "study_note"] += f"; {other} not computed in this run"
            continue
        ref = float(claims.loc[other, "reproduced"])
        held = bool(np.isfinite(value) and np.isfinite(ref) and abs(value - ref) <= tol)
        claims.loc[cid, "passed"] = float(held)
        claims.loc[cid, "study_note"] += (f"; against {other} = {ref:.6g}: difference "
                                          f"{value - ref:.3g}, tolerance {tol:g}")
    return claims


def reproduction_table(claims: pd.DataFrame, paper: pd.DataFrame | None = None) -> pd.DataFrame:
    """Join computed claims with the paper's (every paper claim gets a row).

    A consistency claim that names another claim (``compare``, with ``compare_tolerance``)
    is decided against that claim's reproduced value (:func:`_compared`)."""
    paper = paper_claims() if paper is None else paper
    claims = _compared(claims)
    shared = [c for c in claims.index if c in paper.index]

    def origin(c):
        source = claims.loc[c, "source"] if "source" in claims.columns else ""
        return f" by {source}" if source else ""

    clash = [f"{c} ({claims.loc[c, 'unit']!r} computed{origin(c)}, {paper.loc[c, 'unit']!r} "
             "in the paper file)"
             for c in shared if not same_unit(claims.loc[c, "unit"], paper.loc[c, "unit"])]
    if clash:
        raise InputError("claims computed in another unit than the paper's: " + "; ".join(clash))
    ids = list(paper.index) + [c for c in claims.index if c not in paper.index]
    rows = []
    for cid in ids:
        p = paper.loc[cid] if cid in paper.index else None
        c = claims.loc[cid] if cid in claims.index else None
        pv = float(p["paper"]) if p is not None else np.nan
        rv = float(c["reproduced"]) if c is not None else np.nan
        passed = float(c["passed"]) if c is not None else np.nan
        kind = str(p["tolerance_kind"]) if p is not None else ""
        tol = float(p["tolerance"]) if p is not None and np.isfinite(p["tolerance"]) else np.nan
        unit = str(p["unit"]) if p is not None else str(c["unit"])
        numeric = np.isfinite(pv) and np.isfinite(rv) and kind != "sign"
        abs_diff = rv - pv if numeric else np.nan
        rel_diff = abs_diff / abs(pv) if np.isfinite(abs_diff) and pv != 0 else np.nan
        notes = [n for n in ((c["study_note"] if c is not None else ""),
                             (p["note"] if p is not None else "")) if n]
        rows.append({
            "claim": cid, "paper": pv, "reproduced": rv, "unit": unit,
            "abs_diff": abs_diff, "rel_diff": rel_diff,
            "tolerance": _tolerance_text(tol, kind, unit) if p is not None else "",
            "verdict": _verdict(pv, rv, passed, tol, kind,
                                consistency=p is None and cid.startswith(CONSISTENCY_PREFIX)),
            "note": "; ".join(notes),
            "expect": str(p["expect"]) if p is not None else "",
            "statement": str(p["statement"]) if p is not None else "",
        })
    return pd.DataFrame(rows, columns=COLUMNS)


def failed_claims(table: pd.DataFrame, *, strict: bool = False) -> pd.DataFrame:
    """Rows the paper expects to reproduce that deviate (and, if ``strict``, are pending);
    with ``strict`` also the checks of the pipeline's own that are not the paper's (no
    ``expect``) and fail: a model's Hopf point against its closed form, or a consistency
    check (``consistency.*``, verdict ``inconsistent``)."""
    bad = {"deviates", "pending"} if strict else {"deviates"}
    paper = (table["expect"] == "reproduce") & table["verdict"].isin(bad)
    own = ((table["expect"] == "") & table["verdict"].isin(["deviates", "inconsistent"])
           if strict else False)
    return table[paper | own]


def reference_failures(table: pd.DataFrame, reference: pd.DataFrame) -> list[str]:
    """Claims whose reproduced value left its pinned reference value (one message each).

    A reference with no value means the result must be NaN ("nothing found").
    """
    rows = table.set_index("claim")
    out = []
    for cid, ref in reference.iterrows():
        if cid not in rows.index:
            out.append(f"{cid}: no row in the reproduction table")
            continue
        got = float(rows.loc[cid, "reproduced"])
        want = float(ref["value"])
        if not np.isfinite(want):
            if np.isfinite(got):
                out.append(f"{cid}: reproduced {got:.6g}, reference: none found")
        elif not np.isfinite(got) or abs(got - want) > float(ref["tolerance"]):
            out.append(f"{cid}: reproduced {got:.6g}, reference {want:.6g} "
                       f"± {float(ref['tolerance']):g} {ref['unit']}")
    return out


def read_table(path: str | os.PathLike, required: Iterable[str] = COLUMNS) -> pd.DataFrame:
    """The reproduction table from its CSV file, checked for what its reader needs.

    Text columns (:data:`TEXT_COLUMNS`) are read as strings, empty cells as ''; numeric
    columns (:data:`NUMBER_COLUMNS`) as floats, empty cells as NaN.  ``required`` lists
    the columns the caller uses, in the order they are reported when missing.  The
    frame's ``attrs["source"]`` is ``path``.  Raises :class:`InputError` naming ``path``.
    """
    name = os.fspath(path)
    try:
        table = pd.read_csv(path, dtype={c: str for c in TEXT_COLUMNS}, keep_default_na=False,
                            na_values={c: ["", "nan", "NaN"] for c in NUMBER_COLUMNS})
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{name}: is a directory, not a CSV file") from None
    except PermissionError as exc:
        raise InputError(f"{name}: cannot be read ({exc.strerror})") from None
    except pd.errors.EmptyDataError:
        raise InputError(f"{name}: the reproduction table is empty (no header line); "
                         f"expected columns: {', '.join(COLUMNS)}") from None
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{name}: not a CSV reproduction table ({reason})") from None
    missing = [c for c in required if c not in table.columns]
    if missing:
        raise InputError(f"{name}: the reproduction table lacks columns {', '.join(missing)}; "
                         f"expected columns: {', '.join(COLUMNS)}")
    for column in NUMBER_COLUMNS:
        if column not in table.columns:
            continue
        numbers = pd.to_numeric(table[column], errors="coerce")
        bad = numbers.isna() & table[column].notna()
        if bad.any():
            k = int(np.flatnonzero(bad.to_numpy())[0])
            claim = f" (claim {table['claim'].iloc[k]})" if "claim" in table.columns else ""
            raise InputError(f"{name}: column {column}, line {k + 2}{claim}: "
                             f"{table[column].iloc[k]!r} is not a number")
        table[column] = numbers.astype(float)
    if "claim" in table.columns and table["claim"].duplicated().any():
        twice = sorted(set(table.loc[table["claim"].duplicated(), "claim"]))
        raise InputError(f"{name}: claim(s) listed more than once: {', '.join(twice)}")
    table.attrs["source"] = name
    return table
