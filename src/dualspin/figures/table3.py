"""Paper Table 3: the Jacobian eigenvalues, paper against reproduction.

The table (CSV and Markdown) lists, for every wind case and oscillation mode, the
real part [s⁻¹] and the imaginary part [rad s⁻¹] of the upper eigenvalue of the pair,
as printed in the paper and as reproduced, their difference (reproduced − paper),
the tolerance and the verdict.  The Markdown adds the paper's classification of each
equilibrium (claims ``eig.<fp>.<case>.class``: a check whose value is 1 when the
equilibrium is a stable focus), in words: ``stable focus: yes``.  The figure places the
same eigenvalues in the complex plane, one panel per feature point: paper values as
large open markers, reproduced values as small filled markers of the same shape and
colour, so that agreement shows as a dot inside its ring.

Units come from the table's ``unit`` column (CF strings, ``s-1`` and ``rad s-1``) and
are shown, in the tolerances too, through
:func:`~dualspin.figures.labels.unit_text`, so that each is spelled one way.
"""

from __future__ import annotations

import math
import os
import re

import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from ..io import InputError, atomic_path
from . import style
from .labels import unit_text
from .phase import wind_label

__all__ = ["table3_comparison", "eigenvalue_table", "parse_claim", "class_table",
           "tolerance_text"]

#: The figures this module draws: read from the source by :mod:`dualspin.figures.catalog`
#: (the workflow's rule and inputs, the report's texts and Snakemake's caption).
FIGURE_DECLARATIONS = {
    "table3": {
        "draws": "table3_comparison",
        "order": 2,
        "inputs": [],
        "category": "4.1 Equilibria",
        "title": "Table 3 — eigenvalues of the Jacobian at the equilibrium",
        "shows": "Paper (open markers) against reproduction (dots) in the complex plane.",
        "paper": ("Every equilibrium under wind is a stable focus: two complex pairs with "
                  "negative real parts, printed to two decimals."),
        "claims": r"Table 3",
        "caption": ("Table 3: Jacobian eigenvalues at the wind-shifted equilibrium, paper "
                    "against reproduction, with the difference, tolerance and verdict for each "
                    "entry, and the class of each equilibrium (the paper finds a stable focus) "
                    "in words."),
    },
}

REQUIRED_COLUMNS = ("claim", "paper", "reproduced", "tolerance", "verdict")
TABLE_COLUMNS = ["case", "mode", "part", "paper", "reproduced", "difference",
                 "tolerance", "verdict"]
CLAIM_PATTERN = re.compile(r"^eig\.(?P<fp>[^.]+)\.(?P<case>[^.]+)\.mode(?P<mode>\d+)"
                           r"\.(?P<part>re|im)$")
WIND_TAG = re.compile(r"^(?:wy(?P<wy>[0-9mp]+))?(?:wz(?P<wz>[0-9mp]+))?$")
CASE_MARKERS = ["o", "s", "D", "^", "v", "P", "h"]
CLASS_PATTERN = re.compile(r"^eig\.(?P<fp>[^.]+)\.(?P<case>[^.]+)\.class$")
TOLERANCE_PATTERN = re.compile(r"^(?P<sign>±)\s*(?P<value>\S+)\s+(?P<unit>.+)$")
#: CF unit of each part, for a table without a ``unit`` column.
PART_UNITS = {"re": "s-1", "im": "rad s-1"}
#: The value of a class check -> what it says.
CLASS_WORDS = {1.0: "yes", 0.0: "no"}

PANEL_SIZE = (style.PAGE_WIDTH / 2, 2.9)  # [inch]


def _where(reproduction: pd.DataFrame | None) -> str:
    """``'<file>: '`` for a table read from a file (``attrs["source"]``), else ''."""
    source = reproduction.attrs.get("source", "") if reproduction is not None else ""
    return f"{source}: " if source else ""


def parse_claim(claim: str, reproduction: pd.DataFrame | None = None) -> dict:
    """Split ``eig.<fp>.<case>.mode<k>.<re|im>`` into fp, case, mode (int) and part;
    :class:`~dualspin.io.InputError` (naming the table's file) if it is not of that form."""
    match = CLAIM_PATTERN.match(claim)
    if match is None:
        raise InputError(f"{_where(reproduction)}table3_comparison: claim id {claim!r} is "
                         "not of the form eig.<fp>.<case>.mode<k>.<re|im>")
    return {**match.groupdict(), "mode": int(match["mode"])}


def eigenvalue_table(reproduction: pd.DataFrame) -> pd.DataFrame:
    """The Table 3 rows of ``reproduction`` (claims ``eig.*.re`` / ``eig.*.im``).

    Columns: case (``<fp>_<wind>``), mode, part (``re`` [s⁻¹] or ``im`` [rad s⁻¹]), paper,
    reproduced, difference (reproduced − paper), tolerance, verdict.  An extra column
    ``feature_point`` (upper case) is kept for the figure.  Errors are
    :class:`~dualspin.io.InputError` and name the table's file, when it was read from one
    (``reproduction.attrs["source"]``).
    """
    where = _where(reproduction)
    missing = [c for c in REQUIRED_COLUMNS if c not in reproduction.columns]
    if missing:
        raise InputError(f"{where}table3_comparison: reproduction lacks columns "
                         f"{', '.join(missing)}")
    claims = reproduction["claim"].astype(str)
    rows = reproduction[claims.str.startswith("eig.") & claims.str.endswith((".re", ".im"))]
    if rows.empty:
        raise InputError(f"{where}table3_comparison: reproduction has no eigenvalue claims "
                         "(eig.<fp>.<case>.mode<k>.<re|im>)")
    parsed = pd.DataFrame([parse_claim(c, reproduction) for c in rows["claim"]],
                          index=rows.index)
    paper = rows["paper"].astype(float)
    reproduced = rows["reproduced"].astype(float)
    units = rows["unit"].fillna("").astype(str) if "unit" in rows.columns \
        else parsed["part"].map(PART_UNITS)
    return pd.DataFrame({
        "case": parsed["fp"] + "_" + parsed["case"],
        "mode": parsed["mode"],
        "part": parsed["part"],
        "paper": paper,
        "reproduced": reproduced,
        "difference": reproduced - paper,
        "tolerance": rows["tolerance"].fillna("").astype(str).map(tolerance_text),
        "verdict": rows["verdict"].fillna("").astype(str),
        "feature_point": parsed["fp"].str.upper(),
        "unit": units.where(units != "", parsed["part"].map(PART_UNITS)),
    }).reset_index(drop=True)


def tolerance_text(text: str) -> str:
    """A tolerance of the reproduction table with its unit as the figures spell it:
    ``±0.01 s-1`` -> ``±0.01 s⁻¹``; ``±10 %`` and other forms unchanged."""
    match = TOLERANCE_PATTERN.match(text.strip())
    if match is None or match["unit"].strip() == "%":
        return text
    unit = unit_text(match["unit"])
    return f"±{match['value']} {unit}".strip()


def class_table(reproduction: pd.DataFrame) -> pd.DataFrame:
    """The classification checks of ``reproduction`` (claims ``eig.<fp>.<case>.class``):
    columns case, paper (``stable focus`` where the paper claims it, i.e. the row has a
    tolerance, ``—`` for a case the paper does not give), reproduced (in words) and
    verdict; empty if there are none."""
    claims = reproduction["claim"].astype(str)
    rows = reproduction[claims.str.match(CLASS_PATTERN.pattern)]
    out = []
    for _, row in rows.iterrows():
        match = CLASS_PATTERN.match(str(row["claim"]))
        try:
            value = float(row["reproduced"])
        except (TypeError, ValueError):
            value = math.nan
        said = CLASS_WORDS.get(value, "not computed" if math.isnan(value) else f"{value:g}")
        claimed = str(row.get("tolerance", "") if pd.notna(row.get("tolerance", "")) else "")
        out.append({"case": f"{match['fp']}_{match['case']}",
                    "paper": "stable focus" if claimed.strip() else "—",
                    "reproduced": f"stable focus: {said}",
                    "verdict": str(row["verdict"]) if pd.notna(row["verdict"]) else ""})
    return pd.DataFrame(out, columns=["case", "paper", "reproduced", "verdict"])


#: Number format of each numeric Markdown column.
MARKDOWN_FORMATS = {"paper": "{:.4g}", "reproduced": "{:.4f}", "difference": "{:+.4f}"}


def _cell(column: str, value) -> str:
    """One Markdown cell: numbers in the column's format (fixed point where ``g`` would
    give an exponent), missing values as ``—``."""
    if column not in MARKDOWN_FORMATS:
        return str(value) or "—"
    if math.isnan(value):
        return "—"
    text = MARKDOWN_FORMATS[column].format(value)
    return f"{value:.6f}" if "e" in text else text


def _part_unit(table: pd.DataFrame, part: str) -> str:
    """The display unit of the ``part`` rows (their first ``unit``)."""
    units = table.loc[table["part"] == part, "unit"] if "unit" in table.columns else []
    return unit_text(units.iloc[0] if len(units) else PART_UNITS[part])


def _markdown(table: pd.DataFrame, classes: pd.DataFrame) -> str:
    """Table 3 as a Markdown table, a note on units, and the classification table."""
    align = {"case": ":---", "part": ":---", "verdict": ":---"}
    lines = ["| " + " | ".join(TABLE_COLUMNS) + " |",
             "|" + "|".join(align.get(c, "---:") for c in TABLE_COLUMNS) + "|"]
    lines += ["| " + " | ".join(_cell(c, row[c]) for c in TABLE_COLUMNS) + " |"
              for _, row in table.iterrows()]
    lines += ["", f"Real parts (re) in {_part_unit(table, 're')}, imaginary parts (im) in "
              f"{_part_unit(table, 'im')}; difference = reproduced − paper."]
    if len(classes):
        lines += ["", "| case | paper | reproduced | verdict |", "|:---|:---|:---|:---|"]
        lines += [f"| {r.case} | {r.paper} | {r.reproduced} | {r.verdict or '—'} |"
                  for r in classes.itertuples()]
        lines += ["", "The equilibrium of each case: the paper finds a stable focus (both "
                  "pairs with Re λ < 0); reproduced: whether the Jacobian's eigenvalues say "
                  "the same."]
    return "\n".join(lines) + "\n"


def _write_text(path: str, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _case_legend(case: str) -> str:
    """Legend text of a case id ``<fp>_<wind tag>``, e.g. ``$w_{y2}$ = 10 m s⁻¹``."""
    tag = case.split("_", 1)[1]
    if tag == "calm":
        return "no wind"
    match = WIND_TAG.match(tag)
    if match is None or not any(match.groupdict().values()):
        return tag
    value = {k: float(v.replace("m", "-").replace("p", ".")) if v else 0.0
             for k, v in match.groupdict().items()}
    return wind_label(value["wy"], value["wz"])


def _eigenvalues(table: pd.DataFrame, column: str) -> pd.DataFrame:
    """Eigenvalues from ``column`` as columns re [s⁻¹] and im [rad s⁻¹] per (case, mode);
    pairs with a missing part are dropped."""
    wide = table.set_index(["case", "mode", "part"])[column].unstack("part")
    return wide.reindex(columns=["re", "im"]).dropna()


def _draw_panel(ax, fp: str, table: pd.DataFrame) -> None:
    """Paper (open) and reproduced (filled) eigenvalues of one feature point."""
    paper, reproduced = _eigenvalues(table, "paper"), _eigenvalues(table, "reproduced")
    cases = list(dict.fromkeys(table["case"]))
    handles = []
    for k, case in enumerate(cases):
        colour = style.OKABE_ITO[k % len(style.OKABE_ITO)]
        marker = CASE_MARKERS[k % len(CASE_MARKERS)]
        if case in paper.index.get_level_values("case"):
            p = paper.loc[case]
            ax.plot(p["re"], p["im"], linestyle="none", marker=marker, ms=9, mfc="none",
                    mec=colour, mew=1.0, zorder=2)
        if case in reproduced.index.get_level_values("case"):
            r = reproduced.loc[case]
            ax.plot(r["re"], r["im"], linestyle="none", marker=marker, ms=3.5, color=colour,
                    mec="black", mew=0.3, zorder=3)
        handles.append(Line2D([], [], linestyle="none", marker=marker, ms=5, color=colour,
                              label=_case_legend(case)))
    handles += [Line2D([], [], linestyle="none", marker="o", ms=9, mfc="none", mec="black",
                       label="paper"),
                Line2D([], [], linestyle="none", marker="o", ms=3.5, color="black",
                       label="reproduced")]
    _label_modes(ax, reproduced)
    ax.margins(0.15)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(rf"Re $\lambda$ [{_part_unit(table, 're')}]")
    ax.set_ylabel(rf"Im $\lambda$ [{_part_unit(table, 'im')}]")
    ax.set_title(fp)
    ax.legend(handles=handles, loc="best")


def _label_modes(ax, reproduced: pd.DataFrame) -> None:
    """Write ``mode k`` to the right of the rightmost reproduced eigenvalue of each mode."""
    for mode, group in reproduced.groupby(level="mode"):
        rightmost = group.loc[group["re"].idxmax()]
        ax.annotate(f"mode {mode}", (rightmost["re"], rightmost["im"]),
                    xytext=(10, 0), textcoords="offset points", va="center", fontsize=7)


def _figure(table: pd.DataFrame, out_base: str) -> None:
    """The complex-plane comparison, one panel per feature point, saved as PNG and SVG."""
    fps = sorted(table["feature_point"].unique(), key=style.feature_point_key)
    with style.styled():
        fig = style.new_figure(PANEL_SIZE[0] * len(fps), PANEL_SIZE[1])
        axes = fig.subplots(1, len(fps), squeeze=False).ravel()
        for k, (ax, fp) in enumerate(zip(axes, fps)):
            _draw_panel(ax, fp, table[table["feature_point"] == fp])
            style.panel_label(ax, k)
        style.save(fig, out_base)


def table3_comparison(reproduction: pd.DataFrame, out_base: str | os.PathLike) -> None:
    """Table 3, paper versus reproduction: ``out_base`` + ``.csv``, ``.md``, ``.png``, ``.svg``.

    ``reproduction`` has one row per claim (columns claim, paper, reproduced,
    tolerance, verdict, ...); only the eigenvalue claims ``eig.<fp>.<case>.mode<k>.re|im``
    are used.  Raises ValueError if there are none or a column is missing.
    """
    base = os.fspath(out_base)
    table = eigenvalue_table(reproduction)
    with atomic_path(base + ".csv") as tmp:
        table[TABLE_COLUMNS].to_csv(tmp, index=False)
    _write_text(base + ".md", _markdown(table, class_table(reproduction)))
    _figure(table, base)
