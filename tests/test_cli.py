"""The dualspin command: one case end to end, and clean errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dualspin import config as cfg
from dualspin.cli import main
from dualspin.io import read_dataset

CONFIG = str(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


def test_run_one_case_from_the_config(tmp_path):
    out = tmp_path / "eig.nc"
    assert main(["-q", "run", "eigenvalues", "fp2_wy40", "--config", CONFIG, "--out", str(out)]) == 0
    ds = read_dataset(out)
    assert ds.attrs["config_sha256"] == cfg.slice_sha256(
        cfg.case_slice(cfg.load_config(CONFIG), "eigenvalues", "fp2_wy40"))
    assert str(ds["classification"].values) == "stable focus"


def test_unknown_case_is_a_one_line_error_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "x.nc"
    assert main(["run", "eigenvalues", "nope", "--config", CONFIG, "--out", str(out)]) == 2
    assert "case 'nope' of study 'eigenvalues'" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_slice_must_match_the_job(tmp_path, capsys):
    s = cfg.case_slice(cfg.load_config(CONFIG), "eigenvalues", "fp2_wy40")
    code = main(["run", "eigenvalues", "fp1_wy10", "--slice", json.dumps(s),
                 "--out", str(tmp_path / "x.nc")])
    assert code == 2 and "not 'eigenvalues'/'fp1_wy10'" in capsys.readouterr().err


def test_check_reproduction_fails_on_a_deviating_claim(tmp_path, capsys):
    table = tmp_path / "r.csv"
    table.write_text("claim,paper,reproduced,unit,abs_diff,rel_diff,tolerance,verdict,note,"
                     "expect,statement\n"
                     "a,1.0,1.5,1,0.5,0.5,±0.01,deviates,,reproduce,x\n"
                     "b,1.0,1.0,1,0,0,±0.01,reproduced,,reproduce,y\n")
    with pytest.raises(SystemExit) as info:
        main(["check-reproduction", str(table)])
    assert info.value.code == 1
    assert "FAILED: 1 claim(s)" in capsys.readouterr().err


def test_check_reproduction_catches_a_moved_reference_result(tmp_path, capsys):
    from dualspin.paper import reference_values

    ref = reference_values()
    rows = ["claim,paper,reproduced,unit,abs_diff,rel_diff,tolerance,verdict,note,expect,statement"]
    for cid, r in ref.iterrows():
        value = "" if cid != "hopf.rho" else str(r["value"] + 10 * r["tolerance"])
        value = value or ("" if r["value"] != r["value"] else str(r["value"]))
        rows.append(f"{cid},0.5,{value},{r['unit']},,,±0.05,deviates,,deviate,s")
    table = tmp_path / "r.csv"
    table.write_text("\n".join(rows) + "\n")
    with pytest.raises(SystemExit):
        main(["check-reproduction", str(table)])
    err = capsys.readouterr().err
    assert "REGRESSION: hopf.rho:" in err and err.count("REGRESSION") == 1
    assert main(["check-reproduction", "--no-reference", str(table)]) == 0
