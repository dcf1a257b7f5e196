"""Verdicts of the reproduction table, on synthetic claims."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dualspin.paper import paper_claims
from dualspin.reproduction import COLUMNS, failed_claims, reproduction_table


def _paper():
    return pd.DataFrame({
        "claim": ["a.abs", "b.rel", "c.check", "d.pending", "e.deviate"],
        "section": "s", "statement": "x",
        "paper": [1.0, 100.0, np.nan, 5.0, 2.0],
        "unit": ["s-1", "m s-1", "1", "1", "1"],
        "tolerance": [0.01, 0.1, np.nan, 0.1, 0.01],
        "tolerance_kind": ["abs", "rel", "check", "rel", "abs"],
        "expect": ["reproduce", "reproduce", "reproduce", "reproduce", "deviate"],
        "note": "",
    }).set_index("claim")


UNITS = {"a.abs": "s-1", "b.rel": "m s-1"}


def _claims(values):
    rows = [{"claim": c, "reproduced": v, "unit": UNITS.get(c, "1"), "passed": p,
             "study_note": ""} for c, (v, p) in values.items()]
    columns = ["claim", "reproduced", "unit", "passed", "study_note"]
    return pd.DataFrame(rows, columns=columns).set_index("claim")


@pytest.mark.parametrize("a, b, check, verdicts", [
    (1.009, 109.0, 1.0, ["reproduced", "reproduced", "reproduced"]),
    (1.011, 111.0, 0.0, ["deviates", "deviates", "deviates"]),
])
def test_verdicts_follow_the_tolerances(a, b, check, verdicts):
    claims = _claims({"a.abs": (a, np.nan), "b.rel": (b, np.nan), "c.check": (0.0, check),
                      "e.deviate": (3.0, np.nan), "extra.thing": (7.0, np.nan)})
    table = reproduction_table(claims, _paper()).set_index("claim")
    assert list(table.loc[["a.abs", "b.rel", "c.check"], "verdict"]) == verdicts
    assert table.loc["d.pending", "verdict"] == "pending"
    assert table.loc["extra.thing", "verdict"] == "recorded"
    assert table.loc["a.abs", "abs_diff"] == pytest.approx(a - 1.0)
    assert table.loc["b.rel", "rel_diff"] == pytest.approx((b - 100.0) / 100.0)
    failed = set(failed_claims(table.reset_index())["claim"])
    assert failed == ({"a.abs", "b.rel", "c.check"} if verdicts[0] == "deviates" else set())
    # A claim expected to deviate never fails the check; a pending one only when strict.
    assert "e.deviate" not in failed
    assert "d.pending" in set(failed_claims(table.reset_index(), strict=True)["claim"])


@pytest.mark.parametrize("value, verdict", [(-0.3, "reproduced"), (0.2, "deviates")])
def test_sign_claims_compare_directions_only(value, verdict):
    paper = pd.DataFrame({"claim": ["s"], "section": "", "statement": "", "paper": [-1.0],
                          "unit": "1", "tolerance": [np.nan], "tolerance_kind": ["sign"],
                          "expect": ["reproduce"], "note": ""}).set_index("claim")
    row = reproduction_table(_claims({"s": (value, np.nan)}), paper).iloc[0]
    assert row["verdict"] == verdict and np.isnan(row["abs_diff"]) and row["tolerance"] == "sign"


def test_table_has_the_paper_md_columns_in_order():
    table = reproduction_table(_claims({}), _paper())
    assert list(table.columns[:9]) == ["claim", "paper", "reproduced", "unit", "abs_diff",
                                       "rel_diff", "tolerance", "verdict", "note"]
    assert list(table.columns) == COLUMNS


def test_paper_data_file_is_well_formed():
    paper = paper_claims()
    assert paper.index.is_unique
    numeric = paper[paper["tolerance_kind"].isin(["abs", "rel"])]
    assert np.all(numeric["tolerance"] > 0)
    signs = paper[paper["tolerance_kind"] == "sign"]["paper"]
    assert set(signs) <= {-1.0, 1.0}
    for prefix in ("eig.", "equilibrium.slope.", "phase.", "hopf.", "thr.", "delta_"):
        assert any(c.startswith(prefix) for c in paper.index), prefix


def test_a_claim_computed_in_another_unit_is_refused():
    claims = _claims({"a.abs": (1.0, np.nan)})
    claims.loc["a.abs", "unit"] = "rad s-1"
    with pytest.raises(ValueError, match="a.abs"):
        reproduction_table(claims, _paper())
