"""One spelling of units in every output: the figures, Table 3 and the report print a CF
unit string through the same function, :func:`dualspin.units.unit_label`."""

from __future__ import annotations

import pytest

from dualspin import units
from dualspin.figures.labels import unit_text
from dualspin.report import units as report_units
from dualspin.sources import source_closure

#: CF unit strings of the study outputs, slash forms met in texts, and forms left alone.
UNITS = ["s-1", "rad s-1", "m s-1", "kg m-3", "rad-3", "rad-2", "rad", "degree", "deg",
         "degree/(m s-1)", "deg/(m s-1)", "s since 2000-01-01 00:00:00", "1", "", None,
         "1/s", "m/s", "kg/m3", "kg m2 s-1", "%", "not a unit (x)"]


@pytest.mark.parametrize("cf, printed", [
    ("s-1", "s⁻¹"), ("rad s-1", "rad s⁻¹"), ("m s-1", "m s⁻¹"), ("kg m-3", "kg m⁻³"),
    ("rad-3", "rad⁻³"), ("degree", "°"), ("deg", "°"), ("degree/(m s-1)", "°/(m s⁻¹)"),
    ("s since 2000-01-01", "s"), ("1", ""), ("", ""), (None, ""),
    ("1/s", "s⁻¹"), ("m/s", "m s⁻¹"), ("kg/m3", "kg m⁻³")])
def test_unit_label_writes_cf_powers(cf, printed):
    assert units.unit_label(cf) == printed


@pytest.mark.parametrize("cf", UNITS)
def test_figures_and_report_spell_every_unit_alike(cf):
    assert unit_text(cf) == units.unit_label(cf) == report_units.unit_label(cf)


def test_report_units_keeps_its_names_from_the_shared_module():
    assert report_units.unit_label is units.unit_label
    assert report_units.MINUS == units.MINUS == "\N{MINUS SIGN}"
    assert set(report_units.__all__) >= {"unit_label", "with_unit", "tolerance_label", "num",
                                         "percent", "plain_text", "MINUS"}
    assert report_units.with_unit("0.42", "kg m-3") == "0.42 kg m⁻³"
    assert report_units.num(7.73e-8, 3) == "7.73 × 10⁻⁸"


def test_the_shared_module_imports_nothing_of_the_package():
    assert list(source_closure("dualspin.units")) == ["dualspin.units"]


@pytest.mark.parametrize("module", ["dualspin.figures.labels", "dualspin.report.units"])
def test_figure_and_report_code_digests_cover_the_unit_spelling(module):
    closure = source_closure(module)
    assert "dualspin.units" in closure
    assert not any(name.startswith("dualspin.report") for name in closure
                   if module.startswith("dualspin.figures"))
