"""The study catalog: each study declared by its own module, read from the source."""

from __future__ import annotations

import pytest

from dualspin.studies.catalog import read_study_declaration, study_catalog

DECL = {"name": "drift", "runs": "drift_study", "order": 9, "title": "Drift of the  axis\n"}


def _module(tmp_path, name, declaration, body="raise RuntimeError('imported')\n"):
    path = tmp_path / f"{name}.py"
    path.write_text(body + f"STUDY_DECLARATION = {declaration!r}\n")
    return path


def test_a_declaration_is_read_without_importing_its_module(tmp_path):
    decl = read_study_declaration(_module(tmp_path, "drift", DECL), "pkg.drift")
    assert (decl.name, decl.module, decl.runs, decl.order) == ("drift", "pkg.drift",
                                                               "drift_study", 9.0)
    assert decl.title == "Drift of the axis"           # one line, as a NetCDF title
    assert dict(decl.setting_units) == {}
    with_units = read_study_declaration(
        _module(tmp_path, "timed", dict(DECL, setting_units={"duration": "s"})), "pkg.timed")
    assert dict(with_units.setting_units) == {"duration": "s"}
    with pytest.raises(TypeError):
        with_units.setting_units["duration"] = "min"   # the catalog is shared: read-only
    (tmp_path / "helpers.py").write_text("X = 1\n")
    assert read_study_declaration(tmp_path / "helpers.py", "pkg.helpers") is None


@pytest.mark.parametrize("declaration, message", [
    ({k: v for k, v in DECL.items() if k != "title"}, r"with the keys \['name', 'runs', "),
    (dict(DECL, colour="red"),
     r"and optionally \['setting_units', 'integrates', 'slice', 'schema', 'merges'\]"),
    (dict(DECL, setting_units={"duration": 7}), "'setting_units' must map setting names"),
    (dict(DECL, title="  "), r"\['title'\] must be non-empty strings"),
    (dict(DECL, order="first"), r"\['order'\] must be a number"),
])
def test_a_bad_declaration_names_the_file(tmp_path, declaration, message):
    path = _module(tmp_path, "bad", declaration)
    with pytest.raises(ValueError, match=message) as err:
        read_study_declaration(path, "pkg.bad")
    assert str(path) in str(err.value)


def test_the_catalog_orders_studies_and_refuses_one_declared_twice(tmp_path):
    _module(tmp_path, "a", dict(DECL, name="late", order=5))
    _module(tmp_path, "b", dict(DECL, name="early", order=1))
    assert list(study_catalog(str(tmp_path))) == ["early", "late"]
    _module(tmp_path, "c", dict(DECL, name="early", order=2))
    study_catalog.cache_clear()
    with pytest.raises(ValueError, match="study 'early' declared twice"):
        study_catalog(str(tmp_path))
    study_catalog.cache_clear()


def test_every_study_of_the_package_is_declared_by_the_module_that_runs_it():
    from dualspin.studies import STUDY_FUNCTIONS

    catalog = study_catalog()
    assert list(STUDY_FUNCTIONS) == list(catalog)
    for name, decl in catalog.items():
        function = STUDY_FUNCTIONS[name]
        assert function.__module__ == decl.module and function.__name__ == decl.runs
        assert decl.title and "\n" not in decl.title


def test_a_setting_is_checked_in_the_unit_its_study_declares():
    import copy

    from conftest import ROOT

    from dualspin import config as cfg

    base = cfg.load_config(ROOT / "config" / "config.yaml")
    for study, key, wrong in (("threshold", "end_time", "min"),
                              ("hopf", "portrait_density", "g cm-3"),
                              ("projection_sequence", "settle_tolerance", "rad")):
        unit = study_catalog()[study].setting_units[key]
        broken = copy.deepcopy(base)
        broken["studies"][study][key]["unit"] = wrong
        with pytest.raises(cfg.ConfigError) as err:
            cfg.validate(broken)
        assert (f"config key 'studies.{study}.{key}.unit' = {wrong!r}: must be {unit!r}"
                in str(err.value))


def test_a_bad_slice_or_schema_is_refused(tmp_path):
    for bad in (dict(DECL, slice="some"), dict(DECL, schema=["cases"])):
        path = _module(tmp_path, "bad", bad)
        with pytest.raises(ValueError, match=r"'slice' must be one of \['case', 'all'\] and "
                                             r"'schema' a dict \{'settings'"):
            read_study_declaration(path, "dualspin.studies.bad")


def test_the_configuration_schema_holds_each_study_s_declared_block(schema_path):
    """The schema file leaves the studies' blocks to the study modules; the validation's
    schema has each one, as declared."""
    from dualspin.config import study_schema
    from dualspin.strict_yaml import read_yaml

    raw = read_yaml(schema_path)
    assert raw["properties"]["studies"]["properties"] == {}
    full = study_schema(raw)["properties"]["studies"]["properties"]
    assert list(full) == list(study_catalog())
    assert full["hopf"]["properties"]["cases"]["additionalProperties"]["properties"]["claims"][
        "properties"]["closed_form"] == {"type": "string"}
    assert study_catalog()["calibration"].slice == "all"
