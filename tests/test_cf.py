"""The NetCDF outputs follow the CF conventions, version 1.8.

The IOOS compliance checker (``compliance-checker``, test ``cf:1.8``) finds no error and
no warning in any file the tiny workflow run writes, and none of its checks fails to
run; every unit string, those of the variables and the per-element ones (``claim_unit``
and the like), is one UDUNITS parses (``cf_units``, the parser the checker uses).  The
writer lays out what CF asks of the encoding: string labels as auxiliary coordinates
over an integer index, strings as character arrays, no ``_FillValue`` on a coordinate,
no 64-bit integer.

The checker and ``cf_units`` come with the ``test`` extra.  Without them the tests that
need them are skipped, unless ``DUALSPIN_REQUIRE_CF=1`` (as in CI): then they fail.
"""

from __future__ import annotations

import importlib
import os
import warnings
from pathlib import Path

import netCDF4
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from dualspin.figures.labels import axis_label, unit_text
from dualspin.io import read_dataset, write_dataset
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.studies.calibration import _checks_dataset
from dualspin.studies.common import ClaimSet

#: Variables whose values are unit strings, one per element of another variable.
UNIT_VARIABLES = ("claim_unit", "parameter_unit", "check_unit", "swept_units")
#: What the tiny run writes: one output per study.
STUDIES = ("calibration", "critical_trajectory", "eigenvalues", "equilibrium_branch", "hopf",
           "phase_trajectories", "projection_sequence", "threshold")


def _require(module: str):
    """``module`` imported; skipped if it is missing, failed if DUALSPIN_REQUIRE_CF=1."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        message = (f"{module} is needed to check CF conformance ({exc}); install the test "
                   "extra: pip install -e '.[test]'")
        if os.environ.get("DUALSPIN_REQUIRE_CF") == "1":
            pytest.fail(message, pytrace=False)
        pytest.skip(message)


@pytest.fixture(scope="module")
def cf_units():
    return _require("cf_units")


@pytest.fixture(scope="module")
def check_cf():
    """``check_cf(path)`` -> the checker's errors and warnings on the file, in words.

    Errors are its high-priority findings and every check that raised instead of
    giving a result (a string coordinate variable used to crash one); warnings its
    medium-priority findings.  Its low-priority suggestions are not counted.
    """
    runner = _require("compliance_checker.runner")
    suite = runner.CheckSuite()
    with warnings.catch_warnings():       # other checkers' deprecation notices on loading
        warnings.simplefilter("ignore", DeprecationWarning)
        suite.load_all_available_checkers()

    def check(path: Path) -> tuple[list[str], list[str]]:
        ds = suite.load_dataset(str(path))
        try:
            results = suite.run_all(ds, ["cf:1.8"], skip_checks=[])
        finally:
            ds.close()
        assert results, "compliance-checker has no cf:1.8 checker"
        errors, warnings = [], []
        for name, (groups, crashed) in results.items():
            found = suite.build_structure(name, groups, str(path), 1)
            for level, out in (("high", errors), ("medium", warnings)):
                for result in found[f"{level}_priorities"]:
                    if result.value[0] < result.value[1]:
                        out += [f"{path.name}: [{result.name}] {m}" for m in result.msgs] \
                            or [f"{path.name}: [{result.name}] failed"]
            errors += [f"{path.name}: check {check} could not run: {exc!r}"
                       for check, (exc, _) in crashed.items()]
        return errors, warnings

    return check


def _outputs(run: Path) -> list[Path]:
    files = sorted((run / "results").glob("**/*.nc"))
    assert sorted({f.parent.name for f in files}) == list(STUDIES)
    return files


# ---------------------------------------------------------------- the tiny run's outputs

@pytest.mark.workflow
def test_every_output_of_the_tiny_run_passes_the_cf_1_8_checks(tiny_run, check_cf):
    errors, warned = [], []
    for path in _outputs(tiny_run):
        e, w = check_cf(path)
        errors += [f"{path.parent.name}/{m}" for m in e]
        warned += [f"{path.parent.name}/{m}" for m in w]
    # No warning is left either: any that appears is a finding to fix or to explain here.
    assert not errors and not warned, "\n".join(["CF-1.8 errors:", *errors,
                                                 "CF-1.8 warnings:", *warned])


@pytest.mark.workflow
def test_every_unit_of_the_tiny_run_is_a_udunits_unit(tiny_run, cf_units):
    bad, times = [], []
    for path in _outputs(tiny_run):
        with netCDF4.Dataset(path) as nc:
            for name, var in nc.variables.items():
                where = f"{path.parent.name}/{path.name}:{name}"
                units = [var.getncattr("units")] if "units" in var.ncattrs() else []
                if name in UNIT_VARIABLES:
                    units += [str(u) for u in np.atleast_1d(var[:])]
                for unit in units:
                    try:
                        cf_units.Unit(unit)
                    except ValueError as exc:
                        bad.append(f"{where}: {unit!r} ({exc})")
                standard_name = var.getncattr("standard_name") \
                    if "standard_name" in var.ncattrs() else ""
                if name == "time" or standard_name == "time":
                    times.append((where, standard_name, var.getncattr("units")))
    assert not bad, "units UDUNITS cannot parse:\n" + "\n".join(bad)
    assert {where.split("/")[0] for where, _, _ in times} >= {"phase_trajectories",
                                                               "critical_trajectory", "hopf",
                                                               "projection_sequence"}
    for where, standard_name, units in times:
        assert standard_name == "time" and cf_units.Unit(units).is_time_reference(), \
            (where, standard_name, units)


@pytest.mark.workflow
def test_labels_are_auxiliary_coordinates_on_disk_and_dimensions_when_read(tiny_run):
    path = tiny_run / "results" / "eigenvalues" / "fp2_wy40.nc"
    with netCDF4.Dataset(path) as nc:
        assert "claim" not in nc.dimensions and "claim_index" in nc.dimensions
        assert nc["claim"].dimensions[0] == "claim_index" and nc["claim"].dtype == "S1"
        assert "claim" in nc["claim_value"].getncattr("coordinates").split()
        assert nc["claim_value"].getncattr("units") == "1"
        assert "claim_unit" in nc["claim_value"].getncattr("comment")
        assert nc.getncattr("Conventions") == "CF-1.8"
    ds = read_dataset(path)
    assert ds["claim"].dims == ("claim",) and "claim" in ds.indexes
    claims = collect_claims([ds])
    assert claims.loc["eig.fp2.wy40.mode1.im", "unit"] == "rad s-1"
    assert claims.loc["eig.fp2.wy40.mode1.re", "unit"] == "s-1"


# ---------------------------------------------------------------- the writer

def _labelled() -> xr.Dataset:
    claims = ClaimSet()
    claims.add("a.angle", 25.6, "degree", note="δc = 25.6°")
    claims.add("b.rate", -0.48, "s-1", passed=True)
    ds = claims.to_dataset()
    ds["count"] = ("claim", np.array([3, 40], dtype=np.int64), {"long_name": "n", "units": "1"})
    return ds.assign_coords(time=("time", np.array([0.0, 0.5, 1.0]),
                                  {"long_name": "time", "units": "s"}))


def test_the_writer_lays_out_labels_integers_and_fill_values_as_cf_asks(tmp_path):
    ds = _labelled()
    path = write_dataset(ds, tmp_path / "x.nc", title="t", config_sha256="abc")
    with netCDF4.Dataset(path) as nc:
        assert {"claim_index", "time"} <= set(nc.dimensions)
        assert "claim" not in nc.dimensions
        assert nc["claim"].dimensions == ("claim_index", "string7")    # 'a.angle'
        assert nc["claim"].dtype == "S1" and nc["claim"].getncattr("_Encoding") == "utf-8"
        for name in ("claim_value", "claim_unit", "claim_pass", "claim_note", "count"):
            assert nc[name].getncattr("coordinates").split() == ["claim"], name
        assert nc["count"].dtype == np.int32
        for name in ("claim", "time"):
            assert "_FillValue" not in nc[name].ncattrs(), name
        assert "_FillValue" in nc["claim_value"].ncattrs()      # data keep their NaN fill
    back = read_dataset(path)
    back.attrs = {}
    expected = ds.assign(count=ds["count"].astype(np.int32))
    expected["claim"].attrs["units"] = "1"                    # the writer's default
    xr.testing.assert_identical(back.drop_encoding(), expected)


def test_an_integer_beyond_32_bits_is_refused_and_nothing_is_written(tmp_path):
    ds = _labelled()
    ds["count"] = ("claim", np.array([3, 2 ** 40]), {"long_name": "n", "units": "1"})
    with pytest.raises(ValueError, match=r"variable count = 3 \.\. 1099511627776: outside the "
                                         r"32-bit integer range \[-2147483648, 2147483647\]"):
        write_dataset(ds, tmp_path / "x.nc", title="t", config_sha256="abc")
    assert not list(tmp_path.iterdir())


def test_calibration_checks_of_parameters_in_different_units_pass_the_checks(tmp_path,
                                                                            check_cf,
                                                                            cf_units):
    rows = [("cm_magnus.fp1", -5.79, 0.01, 0.02, -5.8, "", "1"),
            ("diameter", np.nan, np.nan, np.nan, 0.122, "the refit left the range", "m")]
    path = write_dataset(_checks_dataset(rows), tmp_path / "checks.nc", title="t",
                         config_sha256="abc")
    assert check_cf(path) == ([], [])
    ds = read_dataset(path)
    assert list(ds["check_unit"].values) == ["1", "m"]
    for unit in ds["check_unit"].values:
        cf_units.Unit(str(unit))
    assert ds["check_value"].attrs["units"] == "1"
    assert "check_unit" in ds["check_value"].attrs["comment"]


# ---------------------------------------------------------------- readers of units

def test_claims_in_udunits_spelling_match_the_paper_file_spelling():
    paper = pd.DataFrame({"claim": ["delta_c", "slope"], "paper": [25.6, -0.058],
                          "unit": ["deg", "deg/(m s-1)"], "tolerance": [0.1, 0.1],
                          "tolerance_kind": ["abs", "rel"], "expect": ["reproduce"] * 2,
                          "statement": ["", ""], "note": ["", ""]}).set_index("claim")
    claims = ClaimSet()
    claims.add("delta_c", 25.58, "degree")
    claims.add("slope", -0.0576, "degree/(m s-1)")
    table = reproduction_table(collect_claims([claims.to_dataset()]), paper)
    assert list(table["verdict"]) == ["reproduced", "reproduced"]
    other = ClaimSet()
    other.add("delta_c", 0.4468, "rad")
    with pytest.raises(Exception, match=r"delta_c \('rad' computed, 'deg' in the paper file\)"):
        reproduction_table(collect_claims([other.to_dataset()]), paper)


def test_degrees_are_labelled_with_the_degree_sign():
    assert unit_text("degree") == "°"
    assert unit_text("degree/(m s-1)") == "°/(m s⁻¹)"
    assert axis_label("pitch angle of attack", r"$\delta_1$", "degree") == \
        r"pitch angle of attack $\delta_1$ [°]"
