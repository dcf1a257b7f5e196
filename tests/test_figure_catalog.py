"""The figure catalog: declarations read from the figure modules' source."""

from __future__ import annotations

import textwrap

import pytest

from dualspin.figures.catalog import InputSelection, figure_catalog, read_declarations

FIELDS = dict(order=9, category="4.3 Bifurcation in air density", title="Fig. 9", shows="s",
              paper="p", claims=r"Fig\. 9", caption="  The caption.  ")


def _module(tmp_path, name, declarations, body="import matplotlib  # never imported\n"):
    path = tmp_path / f"{name}.py"
    path.write_text(body + f"FIGURE_DECLARATIONS = {declarations!r}\n")
    return path


def test_a_declaration_is_read_without_importing_its_module(tmp_path):
    decl = {"fig9": dict(FIELDS, draws="wind_sequence",
                         inputs=[{"study": "projection_sequence", "figure": ["fig9"]},
                                 {"study": "hopf"}])}
    path = _module(tmp_path, "seq", decl, body="raise RuntimeError('imported')\n")
    (fig,) = read_declarations(path, "pkg.seq")
    assert (fig.name, fig.module, fig.draws, fig.order) == ("fig9", "pkg.seq", "wind_sequence", 9.0)
    assert fig.inputs == (InputSelection("projection_sequence", ("fig9",)), InputSelection("hopf"))
    assert fig.caption == "The caption." and fig.figures == ("fig9",)


def test_selections_pick_the_cases_of_the_configuration_in_its_order():
    config = {"studies": {"projection_sequence": {"cases": {
        "a": {"figure": "fig6"}, "b": {"figure": ["fig8", "fig6"]}, "c": {"figure": "fig9"},
        "d": {}}}}}
    assert InputSelection("projection_sequence", ("fig6",)).cases(config) == ["a", "b"]
    assert InputSelection("projection_sequence", ("fig6", "fig9")).paths(config) == [
        "results/projection_sequence/a.nc", "results/projection_sequence/b.nc",
        "results/projection_sequence/c.nc"]
    assert InputSelection("projection_sequence").cases(config) == ["a", "b", "c", "d"]
    assert InputSelection("hopf").cases(config) == []


def test_a_figure_is_drawn_when_its_first_selection_has_a_case(tmp_path):
    decl = {"fig10": dict(FIELDS, draws="f", inputs=[{"study": "projection_sequence",
                                                      "figure": ["fig10"]},
                                                     {"study": "threshold", "figure": ["fig10"]}])}
    (fig,) = read_declarations(_module(tmp_path, "m", decl), "pkg.m")
    assert fig.figures == ("fig10",)
    only_thresholds = {"studies": {"threshold": {"cases": {"t": {"figure": "fig10"}}}}}
    assert not fig.is_drawn(only_thresholds)
    both = {"studies": {"projection_sequence": {"cases": {"s": {"figure": "fig10"}}},
                        **only_thresholds["studies"]}}
    assert fig.is_drawn(both)
    assert fig.input_paths(both) == ["results/projection_sequence/s.nc", "results/threshold/t.nc"]


@pytest.mark.parametrize("fields, message", [
    (dict(FIELDS, inputs=[]), r"'fig9': missing \['draws'\]"),
    (dict(FIELDS, draws="f", inputs=[], colour="red"), r"unknown \['colour'\]"),
    (dict(FIELDS, draws="f", inputs=[{"case": "x"}]), r"an input must be \{'study': NAME"),
    (dict(FIELDS, draws="f", inputs=[{"study": "hopf", "figure": []}]), "non-empty list"),
])
def test_a_bad_declaration_names_the_file_and_the_figure(tmp_path, fields, message):
    path = _module(tmp_path, "bad", {"fig9": fields})
    with pytest.raises(ValueError, match=message) as err:
        read_declarations(path, "pkg.bad")
    assert str(path) in str(err.value)


def test_a_declaration_that_is_not_a_literal_is_refused(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(textwrap.dedent("""\
        NAME = "fig9"
        FIGURE_DECLARATIONS = {NAME: {}}
    """))
    with pytest.raises(ValueError, match="must be a literal"):
        read_declarations(path, "pkg.m")


def test_the_catalog_orders_figures_and_refuses_a_name_declared_twice(tmp_path):
    _module(tmp_path, "a", {"fig9": dict(FIELDS, draws="f", inputs=[]),
                            "table3": dict(FIELDS, draws="t", order=4.5, inputs=[])})
    _module(tmp_path, "b", {"fig3": dict(FIELDS, draws="g", order=3, inputs=[])})
    assert list(figure_catalog(str(tmp_path))) == ["fig3", "table3", "fig9"]
    _module(tmp_path, "c", {"fig3": dict(FIELDS, draws="h", order=3, inputs=[])})
    figure_catalog.cache_clear()
    with pytest.raises(ValueError, match="figure 'fig3' declared twice"):
        figure_catalog(str(tmp_path))
