"""The report's sections as HTML, from small hand-made inputs: the markup each section
builds around the reading of the results (headings, tables and their cells, the figure
block, notices where inputs are missing), every text escaped."""

from __future__ import annotations

import datetime as dt
import io
import math
import re

import numpy as np
import pandas as pd
import xarray as xr
from PIL import Image

from dualspin.report.inputs import DatasetEntry, ReportInputs
from dualspin.report.sections import (SECTIONS, calibration, contents, figures, header, hopf,
                                      not_computed, number_cell, parameters, provenance,
                                      reproduction)
from dualspin.report.values import Reading

BUILT = dt.datetime(2026, 12, 15, 11, 30, 5, tzinfo=dt.timezone.utc)
COLUMNS = ["claim", "section", "statement", "paper", "reproduced", "unit", "abs_diff",
           "rel_diff", "tolerance", "verdict", "note", "expect"]


def claim_table(*rows) -> pd.DataFrame:
    """A reproduction table of (claim, section, verdict, note) rows."""
    full = [(c, s, "a <claim>", 1.0, 1.0, "1", 0.0, 0.0, "±0.1", v, n, "reproduce")
            for c, s, v, n in rows]
    return pd.DataFrame(full, columns=COLUMNS)


def png(width=8, height=4) -> bytes:
    out = io.BytesIO()
    Image.new("RGB", (width, height), (10, 20, 30)).save(out, format="PNG")
    return out.getvalue()


def section_of(html: str, key: str) -> str:
    return re.fullmatch(rf'<section id="{key}">(.*)</section>', html, re.S).group(1)


def test_a_number_cell_shows_the_number_or_no_value_with_the_reason_escaped():
    assert number_cell(Reading(0.421349, "kg m-3", "", True), 4) == "0.4213"
    assert number_cell(Reading(-2e-7, "", "", True), 2) == "−2 × 10⁻⁷"
    assert number_cell(Reading(math.nan, "", "m < 0 & lost", True), 4) == \
        '<span class="why">no value: m &lt; 0 &amp; lost</span>'
    assert number_cell(Reading(math.nan, "", "", False), 4) == '<span class="why">no value</span>'


def test_the_header_counts_verdicts_and_the_contents_link_every_section():
    inputs = ReportInputs(claim_table(("a", "", "reproduced", ""), ("b", "", "pending", ""),
                                      ("c", "", "reproduced", "")), figures={"fig3": png()})
    html = header(inputs, BUILT)
    assert html.startswith("<header><h1>") and html.endswith("</details></header>")
    assert ('<li><span class="verdict verdict-reproduced">reproduced</span> 2</li>'
            '<li><span class="verdict verdict-deviates">deviates</span> 0</li>') in html
    assert "Built 2026-12-15 11:30 UTC from 3 claims, 1 figures and 0 study outputs." in html
    nav = contents()
    assert re.findall(r'<li><a href="#([a-z]+)">', nav) == [key for key, _ in SECTIONS]
    assert "<li><a href=\"#hopf\">The Hopf question: rigorous analysis and the paper&#x27;s " \
           "protocol</a></li>" in nav


def test_the_reproduction_section_heads_each_group_with_its_tally():
    table = claim_table(("x", "4.3 Fig. 6", "deviates", ""), ("y", "", "recorded", ""),
                        ("z", "4.1 Table 3", "reproduced", ""), ("w", "4.1 Fig. 3", "reproduced", ""))
    html = section_of(reproduction(ReportInputs(table)), "reproduction")
    heads = re.findall(r'<h3 id="claims-([^"]+)">[^<]*</h3><p class="muted">([^<]*)</p>', html)
    assert heads == [("4.1", "2 claims: 2 reproduced"), ("4.3", "1 claims: 1 deviates"),
                     ("other", "1 claims: 1 recorded")]
    assert re.findall(r'<tr data-claim="([a-z])"', html) == ["z", "w", "x", "y"]
    assert "a &lt;claim&gt;" in html and "<claim>" not in html
    assert html.endswith("<p>No study outputs were given to the report.</p>")


def test_values_not_computed_are_listed_one_row_per_output_and_text():
    ds = xr.Dataset({"hopf_density": ((), np.nan, {"units": "kg m-3", "long_name": "Hopf point",
                                                   "reason": "no <crossing>"})})
    inputs = ReportInputs(claim_table(), datasets=[DatasetEntry("h.nc", "hopf", "fp1_rho", ds)])
    html = not_computed(inputs)
    assert ('<tr><td class="c-output" data-label="output"><code>hopf/fp1_rho</code></td>'
            '<td class="c-what" data-label="what">hopf_density (Hopf point)</td>'
            '<td class="c-where" data-label="where"></td>'
            '<td class="c-reason" data-label="reason">no &lt;crossing&gt;</td></tr>') in html
    quiet = ReportInputs(claim_table(), datasets=[DatasetEntry("e.nc", "eigenvalues", "e",
                                                               xr.Dataset())])
    assert "No study output records a reason for a missing value" in not_computed(quiet)


def test_a_figure_block_holds_the_image_the_paper_our_reading_and_its_claims():
    table = claim_table(("delta_m", "", "deviates", "lower <by> 2"),
                        ("thr.x", "4.4.1 Fig. 10", "reproduced", ""))
    table["expect"] = ["deviate", "reproduce"]
    ds = xr.Dataset({"delta_c": ((), 25.0, {"units": "deg"}), "delta_m": ((), 20.0, {"units": "deg"})},
                    coords={"claim": ["delta_m"]}, attrs={"figure": "fig12"})
    inputs = ReportInputs(table, figures={"fig12": png(), "extra": png(6, 3)},
                          datasets=[DatasetEntry("c.nc", "critical_trajectory", "fp2", ds)])
    html = section_of(figures(inputs), "figures")
    block = re.search(r'<section id="fig-fig12">(.*?)</section>', html, re.S).group(1)
    assert block.startswith("<h3>Fig. 12 — the motion near the static-moment threshold</h3>"
                            '<div class="figure-block"><figure id="full-fig12" class="zoomable">')
    assert ('<div class="our-reading"><p><strong>Our reading.</strong> 1 claims: 1 deviates. '
            "<code>delta_m</code>: Expected to deviate. lower &lt;by&gt; 2</p>"
            "<ul><li>fp2: δc = 25°, δm = 20° (δm/δc = 0.800).</li></ul></div>") in block
    assert '<p class="paper-says"><strong>The paper.</strong>' in block
    assert "<caption>claims about Fig. 12</caption>" in block and 'data-claim="delta_m"' in block
    assert 'data-claim="thr.x"' not in block
    extra = re.search(r'<section id="fig-extra">(.*?)</section>', html, re.S).group(1)
    assert "No claim of the table refers to this figure." in extra and "paper-says" not in extra
    assert html.index('id="fig-fig12"') < html.index('id="fig-extra"')
    missing = html[html.index("<h3>Figures not made in this run</h3>"):]
    assert "<li>Fig. 3 — phase trajectories under steady wind</li>" in missing
    assert "Fig. 12 —" not in missing
    assert re.search(r'<p id="solver-failures">Solver failures [^<]* per study: '
                     r'critical_trajectory: not recorded\.</p>', html)


def test_the_hopf_section_tabulates_each_case_or_says_the_study_did_not_run():
    ds = xr.Dataset({"hopf_density": ((), 0.42, {"units": "kg m-3"}),
                     "hopf_frequency": ((), np.nan, {"units": "rad s-1"}),
                     "hopf_reason": ((), "only one <value>")},
                    attrs={"criticality": "subcritical"})
    table = claim_table(("hopf.rho", "4.3 Fig. 6", "deviates", ""), ("eig.x", "", "recorded", ""))
    html = section_of(hopf(ReportInputs(table, datasets=[DatasetEntry("h.nc", "hopf", "fp1_rho",
                                                                      ds)])), "hopf")
    assert html.startswith('<h2>The Hopf question: rigorous analysis and the paper&#x27;s '
                           'protocol</h2><div class="two-columns">')
    assert '<th scope="col" class="num">Hopf point ρ [kg m⁻³]</th>' in html
    row = re.search(r"<tbody><tr>(.*?)</tr></tbody>", html).group(1)
    assert re.findall(r"<td[^>]*>(.*?)</td>", row) == [
        "fp1_rho (no wind)", "0.42", '<span class="why">no value: only one &lt;value&gt;</span>',
        '<span class="why">no value: only one &lt;value&gt;</span>', "subcritical", "0 (0)", "0",
        '<span class="why">no value</span>', '<span class="why">no value</span>']
    assert "<h3>What the analysis finds</h3><ul><li>fp1_rho (no wind): a pair" in html
    assert "⟨p, q⟩ = 1" in html
    assert "<caption>the Hopf claims of the reproduction table</caption>" in html
    assert 'data-claim="hopf.rho"' in html and 'data-claim="eig.x"' not in html
    bare = section_of(hopf(ReportInputs(claim_table())), "hopf")
    assert '<p class="notice">This run has no outputs of the hopf study' in bare
    assert "<caption>" not in bare


def test_the_parameters_section_lists_each_block_with_provenance():
    config = {"rocket": {"mass": {"value": 45.91, "unit": "kg", "provenance": "fitted",
                                  "source": "Table <3>"}},
              "initial_state": {}, "divergence_bound": 3.0, "options": {"lift_wind": "as_printed"}}
    html = section_of(parameters(ReportInputs(claim_table(), config=config)), "parameters")
    assert re.findall(r"<h3>([^<]*)</h3>", html) == ["Airframe (all feature points)",
                                                     "Initial state", "Divergence", "Model options"]
    assert ('<td><code>mass</code></td><td>rocket mass m</td><td class="num">45.91</td>'
            '<td>kg</td><td><span class="provenance provenance-fitted">fitted</span></td>'
            "<td>Table &lt;3&gt;</td>") in html
    assert ('<td><code>divergence_bound</code></td><td>divergence bound</td>'
            '<td class="num">3.0</td><td></td><td></td><td></td>') in html
    assert "<td><code>lift_wind</code></td><td>as_printed</td>" in html
    assert re.search(r"The full configuration has SHA-256 <code>[0-9a-f]{64}</code>", html)
    none = section_of(parameters(ReportInputs(claim_table())), "parameters")
    assert none.endswith('<p class="notice">No configuration was given to the report.</p>')


def test_the_calibration_section_shows_fit_residuals_and_checks():
    ds = xr.Dataset({"fitted": ("parameter", [45.92]), "configured": ("parameter", [45.91]),
                     "refit_sd": ("parameter", [0.12]), "refit_half_range": ("parameter", [0.28]),
                     "parameter_unit": ("parameter", np.array(["kg m2"], dtype=object)),
                     "residual": ("entry", [0.3, -0.4, 5.0]), "used_in_fit": ("entry", [1, 1, 0]),
                     "paper": ("entry", [1.0, 2.0, 3.0])},
                    coords={"parameter": ["mass"], "entry": ["e.re", "e.im", "f.im"]},
                    attrs={"rounding": 0.005})
    html = section_of(calibration(ReportInputs(claim_table(), datasets=[
        DatasetEntry("c.nc", "calibration", "table3", ds)])), "calibration")
    assert "<h3>Case table3</h3>" in html and "<td>kg m²</td>" in html
    assert ('<td class="num">45.92</td><td class="num">45.91</td><td class="num">0.12</td>'
            '<td class="num">0.28</td>') in html
    assert ("root mean square over the fitted entries 0.354, largest |residual| 0.4.</p>") in html
    assert ('<tr><td><code>f.im</code></td><td class="num">3</td><td class="num">—</td>'
            '<td class="num">+5</td><td>no (excluded)</td></tr>') in html
    assert "identifiability checks" not in html
    assert html.endswith('<p class="muted">rounding = 0.005</p>')
    none = section_of(calibration(ReportInputs(claim_table())), "calibration")
    assert none.endswith('<p class="notice">This run has no calibration output.</p>')


def test_the_provenance_section_lists_the_build_the_outputs_and_the_span():
    def entry(path, **attrs):
        return DatasetEntry(path, "threshold", path, xr.Dataset(attrs=attrs))
    outputs = [entry("a.nc", created="2026-12-15T10:00:05Z", git_commit="c<1>", config_sha256="s1"),
               entry("b.nc", created="2026-12-15T10:00:47Z", git_commit="c2")]
    html = section_of(provenance(ReportInputs(claim_table(), datasets=outputs), BUILT),
                      "provenance")
    rows = dict(re.findall(r"<tr><td>([^<]*)</td><td>(.*?)</td></tr>", html))
    assert rows["report built"] == "2026-12-15 11:30:05 UTC"
    assert rows["git commit of the outputs"] == "<code>c&lt;1&gt;</code><br><code>c2</code>"
    assert rows["package versions of the outputs"] == "—"
    assert rows["configuration SHA-256"] == "no configuration given"
    assert rows["study outputs"] == "2" and rows["first output written"] == "2026-12-15 10:00:05 UTC"
    assert rows["pipeline wall time"].startswith("42 s between the first and the last")
    assert ("<tr><td><code>b.nc</code></td><td>threshold</td><td>2026-12-15 10:00:47</td>"
            "<td><code>—</code></td></tr>") in html
    bare = section_of(provenance(ReportInputs(claim_table()), BUILT), "provenance")
    assert "unknown: no output carries a creation time stamp" in bare and "<details>" not in bare
