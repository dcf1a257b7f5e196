"""The dualspin command: one case end to end, and clean errors.

A user's mistake (a missing, empty, truncated or foreign input file, a table or a
Dataset without what its reader needs, a bad configuration) is one paragraph on
standard error that names the file, exit status 2, no traceback and no output file;
a full disk is exit status 3; SIGTERM and SIGINT while writing leave no partial file.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from dualspin import case_inputs
from dualspin import config as cfg
from dualspin.cli import main
from dualspin.io import read_dataset, write_dataset
from dualspin.reproduction import collect_claims, reproduction_table

ROOT = Path(__file__).resolve().parents[1]
CONFIG = str(ROOT / "config" / "config.yaml")
TINY_CONFIG = ROOT / "tests" / "data" / "tiny_config.yaml"


def cli(argv: list[str], capsys) -> tuple[int, str]:
    """Run ``dualspin argv`` expecting a failure; (exit status, standard error)."""
    with pytest.raises(SystemExit) as info:
        main(argv)
    return info.value.code, capsys.readouterr().err


def assert_one_paragraph(err: str, *parts: str) -> None:
    """The error is a message containing ``parts``, not a traceback."""
    assert "Traceback" not in err
    assert err.startswith("dualspin ") and ": error: " in err, err
    for part in parts:
        assert part in err, (part, err)


def _dataset(**variables) -> xr.Dataset:
    data = {name: (dims, values, {"units": "1", "long_name": name})
            for name, (dims, values) in variables.items()}
    return xr.Dataset(data or {"x": ((), 1.0, {"units": "1", "long_name": "x"})})


def _netcdf(path: Path, ds: xr.Dataset | None = None) -> Path:
    """A well-formed dualspin NetCDF file (no claims unless ``ds`` has them)."""
    ds = ds if ds is not None else _dataset(delta1=(("time",), np.linspace(0.0, 1.0, 4000)))
    return write_dataset(ds, path, title="t", config_sha256="0" * 64, command="test")


def _bad_netcdf(kind: str, folder: Path) -> Path:
    """A file named .nc that is truncated, empty or plain text."""
    path = folder / f"{kind}.nc"
    if kind == "truncated":
        good = _netcdf(folder / "good.nc")
        data = good.read_bytes()
        good.unlink()
        path.write_bytes(data[:len(data) // 2])
    elif kind == "empty":
        path.write_bytes(b"")
    else:
        path.write_text("time,delta1\n0,1\n")
    return path


def _table(path: Path, drop: str | None = None) -> Path:
    """A complete reproduction table (every paper claim, none computed), less ``drop``."""
    table = reproduction_table(collect_claims([]))
    if drop is not None:
        table = table.drop(columns=drop)
    table.to_csv(path, index=False)
    return path


def test_run_one_case_from_the_config(tmp_path):
    out = tmp_path / "eig.nc"
    assert main(["-q", "run", "eigenvalues", "fp2_wy40", "--config", CONFIG, "--out", str(out)]) == 0
    ds = read_dataset(out)
    # the numbers of the slice only: the digest the workflow's job records too
    assert ds.attrs["config_sha256"] == case_inputs.slice_sha256(
        case_inputs.numeric_slice(case_inputs.case_slice(cfg.load_config(CONFIG), "eigenvalues", "fp2_wy40")))
    assert str(ds["classification"].values) == "stable focus"


def test_unknown_case_is_a_one_line_error_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "x.nc"
    code, err = cli(["run", "eigenvalues", "nope", "--config", CONFIG, "--out", str(out)], capsys)
    assert code == 2 and "case 'nope' of study 'eigenvalues'" in err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_slice_must_match_the_job(tmp_path, capsys):
    s = case_inputs.case_slice(cfg.load_config(CONFIG), "eigenvalues", "fp2_wy40")
    code, err = cli(["run", "eigenvalues", "fp1_wy10", "--slice", json.dumps(s),
                     "--out", str(tmp_path / "x.nc")], capsys)
    assert code == 2 and "not 'eigenvalues'/'fp1_wy10'" in err


def test_help_documents_the_exit_statuses(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "exit status:" in out
    for code, meaning in (("0", "success"), ("1", "a check failed"), ("2", "a user error"),
                          ("3", "disk full"), ("130, 143", "SIGINT or SIGTERM")):
        line = next((ln for ln in out.splitlines() if ln.strip().startswith(code + " ")), "")
        assert meaning in line, (code, out)


def _help(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


def _listing(out: str, title: str) -> dict[str, str]:
    """``{name: purpose}`` of the help's block headed ``title...:``, up to a blank line."""
    lines = out.splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith(title)), None)
    if start is None:
        return {}
    block = {}
    for line in lines[start + 1:]:
        if not line.strip():
            break
        name, _, purpose = line.strip().partition(" ")
        block[name] = purpose.strip()
    return block


def test_help_lists_every_study_and_figure_with_its_purpose(capsys):
    from dualspin.figures import FIGURES
    from dualspin.studies import STUDY_FUNCTIONS
    from dualspin.studies.catalog import study_catalog

    top, run, figure = _help(capsys), _help(capsys, "run"), _help(capsys, "figure")
    for out in (top, run):
        studies = _listing(out, "studies")
        assert list(studies) == list(STUDY_FUNCTIONS), out
        for name, purpose in studies.items():
            # the title, whole or cut at a word with an ellipsis
            title = study_catalog()[name].title
            assert purpose and title.startswith(purpose.removesuffix("…")), (name, out)
    for out in (top, figure):
        figures = _listing(out, "figures")
        assert list(figures) == list(FIGURES), out
        for name, purpose in figures.items():
            first = " ".join(FIGURES[name].__doc__.split()).replace("``", "")
            assert purpose and first.startswith(purpose.removesuffix("…")), (name, purpose)
    assert _listing(figure, "studies") == {} and _listing(run, "figures") == {}


@pytest.mark.parametrize("command", ["run", "reproduction", "check-reproduction", "figure",
                                     "report", "validate-config", "kernels"])
def test_every_subcommand_help_documents_the_exit_statuses(capsys, command):
    out = _help(capsys, command)
    assert "exit status:" in out
    for code in ("0", "1", "2", "3", "130, 143"):
        assert any(ln.strip().startswith(code + " ") for ln in out.splitlines()), (code, out)


def test_run_help_explains_the_log_and_the_progress_bar(capsys):
    out = _help(capsys, "run")
    for option in ("--log FILE", "--progress", "--no-progress"):
        assert option in out, option


def test_kernels_readies_one_driver_and_writes_its_stamp(tmp_path, capsys):
    from dualspin.studies.kernels import KERNELS

    stamp = tmp_path / "kernels" / "rocket4.txt"
    assert main(["kernels", "rocket4", "--out", str(stamp), "--log", str(tmp_path / "k.log")]) == 0
    out = capsys.readouterr().out.strip()
    assert out.startswith(f"kernels/rocket4: {stamp}, ") and out.endswith(" s"), out
    assert any(how in out for how in ("compiled (", "loaded from the cache (", "ready")), out
    lines = dict(line.split(": ", 1) for line in stamp.read_text().splitlines())
    assert lines["kernel"] == "rocket4"
    assert lines["driver"] == KERNELS["rocket4"].describe()
    assert lines["warm-up"] in out


def test_an_unknown_kernel_is_a_one_line_error_and_writes_nothing(tmp_path, capsys):
    stamp = tmp_path / "nope.txt"
    code, err = cli(["kernels", "nope", "--out", str(stamp)], capsys)
    assert code == 2
    assert_one_paragraph(err, "dualspin kernels nope: error: kernel 'nope': must be one of "
                              "rocket4, rocket4_variational")
    assert not stamp.exists()


def test_kernels_help_lists_every_driver(capsys):
    from dualspin.studies.kernels import KERNELS

    drivers = _listing(_help(capsys, "kernels"), "integration kernels")
    assert list(drivers) == list(KERNELS)
    for name, purpose in drivers.items():
        assert KERNELS[name].describe().startswith(purpose.removesuffix("…")), (name, purpose)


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


# ------------------------------------------------------------------ NetCDF inputs

@pytest.mark.parametrize("kind, reason", [
    ("truncated", "a truncated or damaged NetCDF file (NetCDF: HDF error)"),
    ("empty", "empty file, not a NetCDF file"),
    ("text", "not a NetCDF file (NetCDF: Unknown file format)")])
@pytest.mark.parametrize("command", [["reproduction"], ["figure", "fig3"]])
def test_a_bad_netcdf_input_is_named_without_a_traceback(tmp_path, capsys, kind, reason, command):
    bad = _bad_netcdf(kind, tmp_path)
    out = tmp_path / "out" / "result"
    code, err = cli([*command, "--out", str(out), str(bad)], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{bad}: ", reason)
    assert not (tmp_path / "out").exists()


def test_a_missing_netcdf_input_is_named(tmp_path, capsys):
    code, err = cli(["reproduction", "--out", str(tmp_path / "r.csv"),
                     str(tmp_path / "nope.nc")], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{tmp_path / 'nope.nc'}: no such file")


def test_a_dataset_without_the_claim_variables_is_named(tmp_path, capsys):
    ds = _dataset(claim_value=(("claim",), [1.0]), claim_unit=(("claim",), ["1"]))
    ds = ds.assign_coords(claim=("claim", ["eig.fp1.calm.mode1.re"],
                                 {"units": "1", "long_name": "claim"}))
    path = _netcdf(tmp_path / "claims.nc", ds)
    code, err = cli(["reproduction", "--out", str(tmp_path / "r.csv"), str(path)], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{path}: lacks variable(s) claim_pass, claim_note")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["claims.nc"]


def test_a_dataset_without_what_a_figure_draws_is_named(tmp_path, capsys):
    path = _netcdf(tmp_path / "other.nc")
    code, err = cli(["figure", "fig3", "--out", str(tmp_path / "fig3"), str(path)], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{path}: phase_portraits: dataset 0 lacks delta2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.nc"]


def test_a_phase_set_without_runs_is_named(tmp_path, capsys):
    """A phase-trajectory set with every variable but no runs, handed to Fig. 3."""
    runs = {name: (("run", "time"), np.zeros((0, 3))) for name in ("delta1", "delta2")}
    runs.update({name: (("run",), np.zeros(0)) for name in
                 ("delta1_eq", "delta2_eq", "diverged", "t_diverged", "wy2", "wz2")})
    ds = _dataset(**runs).assign_attrs(feature_point="FP1", case="empty")
    path = _netcdf(tmp_path / "empty_runs.nc", ds)
    code, err = cli(["figure", "fig3", "--out", str(tmp_path / "fig3"), str(path)], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{path}: phase_portraits: dataset 0 has no runs")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty_runs.nc"]


def test_validate_config_prints_the_cost_estimate(capsys):
    assert main(["validate-config", str(TINY_CONFIG)]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "budget:" in out and "trajectory-second" in out


# ---------------------------------------------------------- the reproduction table

TABLE_COMMANDS = {
    "check-reproduction": lambda table, out: ["check-reproduction", str(table)],
    "figure table3": lambda table, out: ["figure", "table3", "--out", str(out), str(table)],
    "report": lambda table, out: ["report", "--out", str(out), "--table", str(table)],
}


@pytest.mark.parametrize("command", sorted(TABLE_COMMANDS))
@pytest.mark.parametrize("column", ["reproduced", "verdict", "claim"])
def test_a_table_missing_a_column_is_named(tmp_path, capsys, command, column):
    table = _table(tmp_path / "reproduction.csv", drop=column)
    out = tmp_path / "out" / "result"
    code, err = cli(TABLE_COMMANDS[command](table, out), capsys)
    assert code == 2
    assert_one_paragraph(err, f"{table}: the reproduction table lacks columns {column}",
                         "expected columns: claim, paper, reproduced, unit")
    assert not (tmp_path / "out").exists()


def test_report_without_the_reproduced_column_fails_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "report.html"
    assert main(["-q", "report", "--out", str(out), "--table",
                 str(_table(tmp_path / "full.csv"))]) == 0 and out.exists()
    out.unlink()
    table = _table(tmp_path / "reproduction.csv", drop="reproduced")
    code, err = cli(["report", "--out", str(out), "--table", str(table)], capsys)
    assert code == 2
    assert_one_paragraph(err, "dualspin report: error: ",
                         f"{table}: the reproduction table lacks columns reproduced;")
    assert not out.exists()


@pytest.mark.parametrize("content, reason", [
    ("", "the reproduction table is empty"),
    ("claim,paper,reproduced,tolerance,verdict,expect\na,1.0,one,±1,deviates,reproduce\n",
     "column reproduced, line 2 (claim a): 'one' is not a number"),
    ("claim,paper,reproduced,tolerance,verdict,expect\na,1,1,±1,reproduced,reproduce\n"
     "a,1,1,±1,reproduced,reproduce\n", "claim(s) listed more than once: a"),
])
def test_check_reproduction_names_a_malformed_table(tmp_path, capsys, content, reason):
    table = tmp_path / "reproduction.csv"
    table.write_text(content, encoding="utf-8")
    code, err = cli(["check-reproduction", str(table)], capsys)
    assert code == 2
    assert_one_paragraph(err, f"{table}: ", reason)


def test_report_checks_the_configuration_json(tmp_path, capsys):
    table = _table(tmp_path / "reproduction.csv")
    out = tmp_path / "report.html"
    good = json.dumps(yaml.safe_load(TINY_CONFIG.read_text()))
    assert main(["-q", "report", "--out", str(out), "--table", str(table),
                 "--config-json", good]) == 0
    out.unlink()
    code, err = cli(["report", "--out", str(out), "--table", str(table),
                     "--config-json", "{feature_points: 1"], capsys)
    assert code == 2
    assert_one_paragraph(err, "--config-json: not valid JSON (")
    bad = json.loads(good)
    bad["rocket"]["mass"]["value"] = -1.0
    code, err = cli(["report", "--out", str(out), "--table", str(table),
                     "--config-json", json.dumps(bad)], capsys)
    assert code == 2
    assert_one_paragraph(err, "--config-json: invalid configuration", "rocket.mass")
    assert not out.exists()


# ------------------------------------------------------------------------ outputs

@pytest.mark.parametrize("code", [errno.ENOSPC, errno.EDQUOT])
def test_a_full_disk_says_so_and_leaves_no_partial_file(tmp_path, capsys, monkeypatch, code):
    source = _netcdf(tmp_path / "in.nc")
    out = tmp_path / "results" / "reproduction.csv"

    def full(self, path, *args, **kwargs):
        Path(path).write_text("claim,paper\n")         # a partial file, then no room
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    status, err = cli(["reproduction", "--out", str(out), str(source)], capsys)
    assert status == 3
    assert_one_paragraph(err, f"disk full while writing {out}: {os.strerror(code)}")
    assert list(out.parent.iterdir()) == []


#: A child process that runs ``dualspin reproduction`` with a writer that stalls after
#: writing part of the table, so that a signal arrives mid-write.
STALLING_WRITER = textwrap.dedent("""
    import sys, time
    from pathlib import Path
    import pandas as pd
    from dualspin.cli import main

    def stall(self, path, *args, **kwargs):
        Path(path).write_text("claim,paper\\n")
        print("writing", flush=True)
        time.sleep(60)

    pd.DataFrame.to_csv = stall
    main(["-q", "reproduction", "--out", sys.argv[1], sys.argv[2]])
""")


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_mid_write_exits_cleanly_and_leaves_no_part_file(tmp_path, signum):
    source = _netcdf(tmp_path / "in.nc")
    out = tmp_path / "results" / "reproduction.csv"
    child = subprocess.Popen([sys.executable, "-c", STALLING_WRITER, str(out), str(source)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing"
        assert [p.suffix for p in out.parent.iterdir()] == [".part"]
        child.send_signal(signum)
        _, err = child.communicate(timeout=30)
    finally:
        child.kill()
    assert child.returncode == 128 + signum, err
    assert f"interrupted by {signal.Signals(signum).name}" in err and "Traceback" not in err
    assert list(out.parent.iterdir()) == []
