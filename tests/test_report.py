"""The HTML reproduction report: built from synthetic study outputs, checked as HTML (a
row per claim, escaped text, embedded PNGs that decode, nothing external, units spelled
one way, checks in words, the recorded reason of every value not computed) and rendered
in headless Chromium at phone and desktop width (no console messages, every image
decoded by the browser, nothing wider than the screen outside the scrolling tables, the
first claim's verdict and values on screen, every figure opening at its full size)."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from PIL import Image

from bifurcation_data import (claims, critical_dataset, fig10_sequences, fig10_thresholds,
                              hopf_dataset, sequence_dataset, threshold_dataset)
from dualspin.cli import main
from dualspin.figures import critical_trajectory, density_sequence, static_moment_sequences
from dualspin.io import write_dataset
from dualspin.reproduction import collect_claims, reproduction_table
from dualspin.report import build_report, load_inputs, write_report
from dualspin.report.markup import png_size

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = "<script>alert('x')</script> & \"quoted\""
PHONE = (390, 2000)   # [px] viewport of the phone-width checks
#: [px] viewports of the layout checks: a phone and a laptop.
VIEWPORTS = ((390, 844), (1280, 800))
#: Claims the table prints in words or with units: id -> (value, CF unit, check passed).
WORDED_CLAIMS = {"thr.mz2_wind60.wz_first": (-4.1, "rad-3", 1.0),
                 "eig.fp1.wy10.class": (1.0, "1", 1.0),
                 "phase.fp1_wy.delta1_centre_shift": (-0.0566, "deg/(m s-1)", np.nan),
                 "hopf.cycle_amplitude": (7.7e-8, "deg", np.nan),
                 "eig.fp1.wy10.mode1.re": (-0.4799, "s-1", np.nan)}


def calibration_dataset() -> xr.Dataset:
    """A calibration output: fitted parameters, Table 3 residuals, identifiability checks."""
    def v(dims, data, units="1"):
        return (dims, data, {"units": units, "long_name": "x"})
    entries = ["eig.fp1.wy10.mode1.re", "eig.fp1.wy10.mode1.im", "eig.fp1.wy10wz10.mode1.im"]
    return xr.Dataset(
        {"fitted": v("parameter", [45.92, 2.91]), "configured": v("parameter", [45.91, 2.91]),
         "refit_sd": v("parameter", [0.12, 0.0002]),
         "refit_half_range": v("parameter", [0.28, 0.0006]),
         "parameter_unit": v("parameter", np.array(["kg", "m"], dtype=object)),
         "paper": v("entry", [-0.48, 33.51, 33.54]), "model": v("entry", [-0.4798, 33.517, 33.519]),
         "residual": v("entry", [0.0002, 0.007, -0.021]), "used_in_fit": v("entry", [1, 1, 0]),
         "check_value": v("check", [-5.803]), "check_configured": v("check", [-5.8]),
         "check_refit_sd": v("check", [0.016]),
         "claim_value": v("claim", [45.92]), "claim_unit": v("claim", np.array(["kg"], dtype=object)),
         "claim_pass": v("claim", [1.0]), "claim_note": v("claim", np.array(["fit"], dtype=object))},
        coords={"parameter": ["mass", "length"], "entry": entries, "check": ["cm_magnus.fp1"],
                "claim": ["calibration.mass"]},
        attrs={"case": "table3", "perturbations": 200, "rounding": 0.005})


def worded_claims_dataset() -> xr.Dataset:
    """An output holding :data:`WORDED_CLAIMS`."""
    ids = list(WORDED_CLAIMS)
    values, units, passes = zip(*WORDED_CLAIMS.values())
    return xr.Dataset(claims(ids, values, list(units), list(passes)),
                      coords={"claim": ("claim", np.array(ids, dtype=object),
                                        {"units": "1", "long_name": "claim id"})},
                      attrs={"case": "fp1_wy10"})


def synthetic_outputs() -> dict[str, xr.Dataset]:
    """results/<study>/<case>.nc -> Dataset, in the schemas of the studies."""
    out = {"results/projection_sequence/fp1_rho.nc": sequence_dataset(),
           "results/hopf/fp1_rho.nc": hopf_dataset(),
           "results/hopf/fp1_rho_wy20.nc": hopf_dataset("fp1_rho_wy20", hopf_density=np.nan,
                                                        portrait=False),
           "results/critical_trajectory/fp2_mz2_22p7.nc": critical_dataset(),
           "results/calibration/table3.nc": calibration_dataset(),
           "results/eigenvalues/fp1_wy10.nc": worded_claims_dataset()}
    for ds in fig10_sequences():
        out[f"results/projection_sequence/{ds.attrs['case']}.nc"] = ds
    for ds in fig10_thresholds():
        out[f"results/threshold/{ds.attrs['case']}.nc"] = ds
    return out


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A directory with synthetic outputs, their reproduction table, figures and report."""
    root = tmp_path_factory.mktemp("report")
    outputs = synthetic_outputs()
    paths = []
    for rel, ds in outputs.items():
        path = root / rel
        write_dataset(ds, path, title="synthetic", config_sha256="e" * 64, command="test")
        paths.append(path)
    table = reproduction_table(collect_claims(outputs.values()))
    table.loc[table["claim"] == "hopf.rho", "note"] = HOSTILE
    table_path = root / "results" / "reproduction.csv"
    table.to_csv(table_path, index=False)
    figures = root / "reports" / "figures"
    density_sequence([outputs["results/projection_sequence/fp1_rho.nc"],
                      outputs["results/hopf/fp1_rho.nc"]], figures / "fig6")
    critical_trajectory([outputs["results/critical_trajectory/fp2_mz2_22p7.nc"]], figures / "fig12")
    Image.new("RGB", (640, 300), (200, 220, 240)).save(root / "reports" / "table3.png")
    pngs = [figures / "fig6.png", figures / "fig12.png", root / "reports" / "table3.png"]
    config = yaml.safe_load((ROOT / "tests" / "data" / "tiny_config.yaml").read_text())
    report = root / "reports" / "report.html"
    write_report(report, table_path, pngs, paths, config)
    return {"root": root, "report": report, "table": table, "pngs": pngs, "paths": paths,
            "html": report.read_text(encoding="utf-8")}


class Elements(HTMLParser):
    """Every start tag with its attributes and the id of the enclosing top-level section."""

    def __init__(self):
        super().__init__()
        self.tags: list[tuple[str, dict, str]] = []
        self.section = ""
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "section" and attrs.get("id") in ("reproduction", "figures", "hopf",
                                                    "parameters", "calibration", "provenance"):
            self.section = attrs["id"]
        self.tags.append((tag, attrs, self.section))

    def handle_data(self, data):
        self.text.append(data)


def parse(html: str) -> Elements:
    parser = Elements()
    parser.feed(html)
    return parser


# ----------------------------------------------------------------- HTML

def test_reproduction_table_has_a_row_for_every_claim(run):
    rows = [a["data-claim"] for tag, a, section in parse(run["html"]).tags
            if tag == "tr" and "data-claim" in a and section == "reproduction"]
    assert sorted(rows) == sorted(run["table"]["claim"])
    verdicts = {a["data-claim"]: a["data-verdict"] for tag, a, section in parse(run["html"]).tags
                if tag == "tr" and section == "reproduction" and "data-claim" in a}
    assert verdicts == dict(zip(run["table"]["claim"], run["table"]["verdict"]))


def test_rows_are_grouped_by_paper_section_with_coloured_verdicts(run):
    html = run["html"]
    for title in ("§4.1 Wind-induced response", "§4.3 Bifurcation in air density",
                  "§4.4.1 Instability from the nonlinear static moment",
                  "Computed by the pipeline, not claims of the paper"):
        assert title in html
    assert html.index("§4.1 Wind-induced") < html.index("§4.3 Bifurcation") < \
        html.index("§4.4.1 Instability")
    assert 'class="verdict verdict-deviates"' in html and 'class="verdict verdict-pending"' in html


def test_deviating_claims_carry_their_explanation(run):
    html = run["html"]
    # hopf.rho is expected to deviate (paper 0.5, reproduced 0.42)
    row = re.search(r'<tr data-claim="hopf\.rho" [^>]*>(.*?)</tr>', html).group(1)
    assert "verdict-deviates" in row and "Expected to deviate." in row


def test_all_text_is_escaped(run):
    html = run["html"]
    assert HOSTILE not in html and "<script" not in html.lower()
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; &quot;quoted&quot;" in html


def test_images_are_embedded_pngs_that_decode(run):
    images = [a for tag, a, _ in parse(run["html"]).tags if tag == "img"]
    assert len(images) == len(run["pngs"])
    for attrs in images:
        prefix = "data:image/png;base64,"
        assert attrs["src"].startswith(prefix)
        image = Image.open(io.BytesIO(base64.b64decode(attrs["src"][len(prefix):], validate=True)))
        image.load()
        assert image.format == "PNG"
        assert image.size == (int(attrs["width"]), int(attrs["height"]))
        assert attrs["alt"]


def test_page_is_self_contained_and_responsive(run):
    elements = parse(run["html"])
    tags = {tag for tag, _, _ in elements.tags}
    assert not tags & {"script", "link", "iframe", "object", "embed", "video", "audio"}
    for tag, attrs, _ in elements.tags:
        for key in ("src", "srcset", "poster", "data"):
            if key in attrs and tag != "tr":
                assert attrs[key].startswith("data:"), (tag, key)
        if tag == "a":
            assert attrs["href"].startswith(("#", "https://doi.org/")), attrs["href"]
    assert not re.search(r"url\((?!\s*['\"]?data:)", run["html"])
    assert '<meta name="viewport" content="width=device-width, initial-scale=1">' in run["html"]
    assert "overflow-x: auto" in run["html"]


def test_figures_sit_beside_their_claims(run):
    html = run["html"]
    fig6 = html[html.index('id="fig-fig6"'):html.index('id="fig-fig12"')]
    assert "The paper." in fig6 and "Our reading." in fig6
    assert 'data-claim="hopf.rho"' in fig6                 # section 4.3 Fig. 6
    assert "oscillating → settled between" in fig6          # read off the sequence
    fig12 = html[html.index('id="fig-fig12"'):]
    assert 'data-claim="delta_m"' in fig12[:fig12.index("</section>")]
    assert "Figures not made in this run" in html and "Fig. 7" in html


def test_hopf_parameters_calibration_and_provenance(run):
    html = run["html"]
    hopf = html[html.index('<section id="hopf">'):html.index('<section id="parameters">')]
    assert "The paper’s protocol" in hopf and "The rigorous analysis" in hopf
    assert "crosses the imaginary axis at ρ = 0.42 kg m⁻³" in hopf
    assert "the bifurcation is subcritical" in hopf
    assert "there is no Hopf point in that range" in hopf      # the NaN case
    params = html[html.index('<section id="parameters">'):html.index('<section id="calibration">')]
    assert "Feature point FP2: trajectory apex" in params and "122-mm class" in params
    calibration = html[html.index('<section id="calibration">'):html.index('<section id="provenance">')]
    assert "eig.fp1.wy10wz10.mode1.im" in calibration and "no (excluded)" in calibration
    provenance = html[html.index('<section id="provenance">'):]
    assert "e" * 64 in provenance and "pipeline wall time" in provenance
    assert "between the first and the last study output" in provenance


def test_missing_optional_inputs_are_reported_not_fatal(run, tmp_path):
    html = build_report(load_inputs(run["root"] / "results" / "reproduction.csv"))
    assert "no outputs of the hopf study" in html
    assert "No configuration was given to the report." in html
    assert "This run has no calibration output." in html
    assert "no output carries a creation time stamp" in html
    assert html.count("<tr data-claim=") >= len(run["table"])


def test_bad_inputs_name_the_file_and_write_nothing(run, tmp_path):
    bad = tmp_path / "fig9.png"
    bad.write_text("not an image")
    out = tmp_path / "report.html"
    with pytest.raises(ValueError, match="fig9.png: not a PNG image"):
        write_report(out, run["root"] / "results" / "reproduction.csv", [bad])
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["fig9.png"]
    empty = tmp_path / "empty.csv"
    empty.write_text("claim,paper\n")
    with pytest.raises(ValueError, match="lacks columns verdict"):
        load_inputs(empty)


def test_cli_report_command(run, tmp_path, capsys):
    out = tmp_path / "cli" / "report.html"
    args = ["-q", "report", "--out", str(out), "--table",
            str(run["root"] / "results" / "reproduction.csv"),
            "--figures", *map(str, run["pngs"]), "--datasets", *map(str, run["paths"]),
            "--config", str(ROOT / "tests" / "data" / "tiny_config.yaml")]
    assert main(args) == 0
    assert out.read_text(encoding="utf-8").count('data-figure="') == len(run["pngs"])
    bad = tmp_path / "x.png"
    bad.write_bytes(b"GIF89a")
    with pytest.raises(SystemExit) as info:
        main(["report", "--out", str(tmp_path / "r.html"), "--table",
              str(run["root"] / "results" / "reproduction.csv"), "--figures", str(bad)])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "x.png: not a PNG image" in err and "Traceback" not in err
    assert not (tmp_path / "r.html").exists()


# ----------------------------------------------------------------- Chromium

@pytest.fixture(scope="module")
def chromium():
    """The chromium executable; skips if absent, unless DUALSPIN_REQUIRE_CHROMIUM is set."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("DUALSPIN_REQUIRE_CHROMIUM"):
            pytest.fail("DUALSPIN_REQUIRE_CHROMIUM is set but no chromium executable is on "
                        "PATH (apt-get install chromium)")
        pytest.skip("chromium is not installed (apt-get install chromium); set "
                    "DUALSPIN_REQUIRE_CHROMIUM=1 to make its absence a failure")
    return exe


def run_chromium(exe: str, url: str, tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    """Headless Chromium with a fresh profile, no network, console messages on stderr."""
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--no-first-run", f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
           "--host-resolver-rules=MAP * ~NOTFOUND", *args, url]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def console_messages(stderr: str) -> list[str]:
    """Lines Chromium logs for the page's console (errors, uncaught exceptions, failed loads)."""
    return [line for line in stderr.splitlines()
            if ":CONSOLE" in line or "Uncaught" in line or "net::ERR" in line]


#: Loaded beside the report: reads the report in a phone-width iframe once everything has
#: loaded and writes what it found into the page as JSON, for --dump-dom to print.
CHECK_PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>
<iframe id="page" src="report.html" style="width:%dpx;height:%dpx;border:0"></iframe>
<script>
window.addEventListener("load", function () {
  var out = {};
  try {
    var doc = document.getElementById("page").contentDocument;
    var width = doc.documentElement.clientWidth;
    var images = Array.prototype.slice.call(doc.images);
    out.images = images.length;
    out.decoded = images.filter(function (i) {
      return i.complete && i.naturalWidth > 0 && i.naturalWidth == Number(i.getAttribute("width"));
    }).length;
    out.clientWidth = width;
    out.scrollWidth = doc.documentElement.scrollWidth;
    out.rows = doc.querySelectorAll("#reproduction tr[data-claim]").length;
    out.overflowing = Array.prototype.slice.call(doc.querySelectorAll("body *")).filter(
      function (e) { return e.getBoundingClientRect().right > width + 1 && !e.closest(".table-wrap"); }
    ).map(function (e) { return e.tagName + "." + e.className; }).slice(0, 10);
  } catch (err) { out.error = String(err); }
  var pre = document.createElement("pre");
  pre.id = "dualspin-check";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script></body></html>
""" % PHONE


def test_chromium_renders_the_report_at_phone_width(run, chromium, tmp_path):
    shot = tmp_path / "phone.png"
    proc = run_chromium(chromium, run["report"].as_uri(), tmp_path, f"--screenshot={shot}",
                        f"--window-size={PHONE[0]},{PHONE[1]}")
    assert console_messages(proc.stderr) == []
    image = Image.open(shot)
    image.load()
    assert image.size == PHONE
    pixels = np.asarray(image.convert("L"), float)
    assert pixels.std() > 10                     # text and figures, not a blank page


def test_chromium_decodes_every_image_and_nothing_overflows(run, chromium, tmp_path):
    shutil.copy(run["report"], tmp_path / "report.html")
    (tmp_path / "check.html").write_text(CHECK_PAGE, encoding="utf-8")
    proc = run_chromium(chromium, (tmp_path / "check.html").as_uri(), tmp_path,
                        "--allow-file-access-from-files", "--window-size=800,2200",
                        "--virtual-time-budget=15000", "--dump-dom")
    assert console_messages(proc.stderr) == []
    found = re.search(r'<pre id="dualspin-check">(.*?)</pre>', proc.stdout, re.S)
    assert found, proc.stdout[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert "error" not in result, result
    assert result["images"] == len(run["pngs"]) == result["decoded"]
    assert result["rows"] == len(run["table"])
    assert result["clientWidth"] <= PHONE[0]
    assert result["scrollWidth"] <= result["clientWidth"], result["overflowing"]
    assert result["overflowing"] == []


# ----------------------------------------------------------------- solver failures

def test_report_counts_solver_failures_per_study_zero_as_zero(run):
    html = run["html"]
    figures = html[html.index('<section id="figures">'):html.index('<section id="hopf">')]
    tally = re.search(r'<p id="solver-failures">(.*?)</p>', figures).group(1)
    n_seq = sum(ds.sizes["value"] for rel, ds in synthetic_outputs().items()
                if rel.startswith("results/projection_sequence/"))
    assert f"projection_sequence: 0 of {n_seq} trajectories" in tally
    assert "critical_trajectory: 0 of 1 trajectories" in tally
    assert "hopf: not recorded" in tally and "threshold: not recorded" in tally
    assert tally.index("projection_sequence") < tally.index("threshold") < tally.index("hopf")


def test_report_counts_failed_trajectories_and_says_why_a_threshold_is_missing(tmp_path):
    outputs = {"results/projection_sequence/fp1_rho.nc": sequence_dataset(failed=(0.3, 0.9)),
               "results/critical_trajectory/fp2_mz2_22p7.nc": critical_dataset(failed=True),
               "results/threshold/mz2_wind60.nc": threshold_dataset(lost=(1,))}
    paths = []
    for rel, ds in outputs.items():
        paths.append(write_dataset(ds, tmp_path / rel, title="synthetic", config_sha256="e" * 64))
    table = reproduction_table(collect_claims(outputs.values()))
    table_path = tmp_path / "reproduction.csv"
    table.to_csv(table_path, index=False)
    density_sequence([outputs["results/projection_sequence/fp1_rho.nc"]], tmp_path / "fig6")
    critical_trajectory([outputs["results/critical_trajectory/fp2_mz2_22p7.nc"]],
                        tmp_path / "fig12")
    static_moment_sequences(fig10_sequences() + [outputs["results/threshold/mz2_wind60.nc"]],
                            tmp_path / "fig10")
    pngs = [tmp_path / f"{name}.png" for name in ("fig6", "fig10", "fig12")]
    html = build_report(load_inputs(table_path, pngs, paths))
    tally = re.search(r'<p id="solver-failures">(.*?)</p>', html).group(1)
    n_seq = outputs["results/projection_sequence/fp1_rho.nc"].sizes["value"]
    assert f"projection_sequence: 2 of {n_seq} trajectories" in tally
    assert "critical_trajectory: 1 of 1 trajectories" in tally
    assert "2 failed (the solver could not finish them" in html
    assert "the solver could not finish the run (stopped at t = 5 s)" in html
    assert ("not found: checked end: solver failure (max_steps) at cm_alpha3 = 80 at t = 0.4 s"
            in html)


# ----------------------------------------------------------------- units, words, reasons

class Text(HTMLParser):
    """The text a reader sees, outside ``<code>`` (identifiers, paths, hashes) and
    ``<style>``."""

    def __init__(self):
        super().__init__()
        self.skip = 0
        self.parts: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.skip += tag in ("code", "style")

    def handle_endtag(self, tag):
        self.skip -= tag in ("code", "style")

    def handle_data(self, data):
        if not self.skip:
            self.parts.append(data)


def visible_text(html: str) -> str:
    parser = Text()
    parser.feed(html)
    return " ".join(parser.parts)


#: Spellings the report must not print: slash and CF exponent units, "deg" after a
#: number, numbers in exponent form.
OTHER_SPELLINGS = re.compile(r"\b1/s\b|\bs-1\b|rad/s|\bm/s\b|kg/m|\bm-3\b|\brad-[123]\b"
                             r"|\d ?deg\b|\d[eE][+-]?\d")


def claim_cells(html: str, claim: str) -> dict[str, str]:
    """Column name -> text of the cells of the first row of ``claim``."""
    row = re.search(rf'<tr data-claim="{re.escape(claim)}" [^>]*>(.*?)</tr>', html).group(1)
    return {name: re.sub(r"\s+", " ", visible_text(cell)).strip()
            for name, cell in re.findall(r'<td[^>]*class="[^"]*\bc-([a-z]+)[^"]*"[^>]*>(.*?)</td>',
                                         row)}


def test_the_table_and_text_spell_units_one_way(run):
    text = visible_text(run["html"])
    assert not OTHER_SPELLINGS.findall(text), sorted(set(OTHER_SPELLINGS.findall(text)))
    for unit in ("s⁻¹", "m s⁻¹", "kg m⁻³", "rad⁻³", "°"):
        assert unit in text
    re_row = claim_cells(run["html"], "eig.fp1.wy10.mode1.re")
    assert re_row["paper"] == "−0.48 s⁻¹" and re_row["reproduced"] == "−0.4799 s⁻¹"
    assert re_row["tolerance"] == "±0.01 s⁻¹" and re_row["difference"] == "+0.0001 s⁻¹ (+0.021 %)"
    amplitude = claim_cells(run["html"], "hopf.cycle_amplitude")
    assert amplitude["reproduced"] == "7.7 × 10⁻⁸°" and amplitude["paper"] == "1.6°"
    assert amplitude["difference"] == "−1.6° (−100 %)"


def test_directions_and_checks_read_in_words(run):
    html = run["html"]
    first = claim_cells(html, "thr.mz2_wind60.wz_first")
    assert first["paper"] == "yes" and first["verdict"] == "reproduced"
    assert first["reproduced"] == "w_z2 destabilises first: yes (lateral minus vertical −4.1 rad⁻³)"
    focus = claim_cells(html, "eig.fp1.wy10.class")
    assert focus["reproduced"] == "stable focus: yes" and focus["paper"] == "yes"
    shift = claim_cells(html, "phase.fp1_wy.delta1_centre_shift")
    assert shift["paper"] == "negative" and shift["reproduced"] == "−0.0566 °/(m s⁻¹)"
    assert shift["tolerance"] == "same sign" and shift["difference"] == ""
    pending = claim_cells(html, "phase.fp1_wz.delta2_amplitude_change")   # no output computes it
    assert pending["paper"] == "positive" and pending["reproduced"] == "no value"


def reasons_outputs() -> dict[str, xr.Dataset]:
    """Outputs with values NaN for a recorded reason, in each of the places studies keep
    it: a ``*_reason`` variable over the value's dimensions, a scalar one named after the
    value's prefix, a ``reason`` attribute of the value."""
    calibration = calibration_dataset()
    calibration["check_value"][0] = np.nan
    calibration["check_reason"] = ("check", np.array(["the refit leaves the model's range at "
                                                      "m_y = -41"], dtype=object),
                                   {"units": "1", "long_name": "why the check failed to give a "
                                                               "value (empty where it gave one)"})
    hopf = hopf_dataset("fp1_rho_wy20", hopf_density=np.nan, portrait=False)
    for name in ("hopf_frequency", "first_lyapunov"):
        hopf[name] = hopf[name].copy(data=np.nan)
    del hopf.attrs["criticality"]
    hopf["hopf_reason"] = ((), "no complex pair crosses the imaginary axis on the part of the "
                               "branch found", {"units": "1", "long_name": "why there is no Hopf "
                                                "point (empty where there is one)"})
    lost = np.where(hopf["density"].values < 0.3, "equilibrium branch lost before density = "
                    "0.3: Newton did not converge in 50 iterations", "").astype(object)
    hopf["equilibrium_reason"] = ("density", lost, {"units": "1", "long_name": "why the "
                                  "equilibrium is NaN (empty where it was found)"})
    critical = critical_dataset()
    critical["delta_c"] = critical["delta_c"].copy(data=np.nan)
    critical["delta_c"].attrs["reason"] = "m_z2 = 0: the static moment keeps its sign"
    return {"results/calibration/table3.nc": calibration, "results/hopf/fp1_rho_wy20.nc": hopf,
            "results/critical_trajectory/fp2_mz2_22p7.nc": critical,
            "results/threshold/mz2_wind60.nc": threshold_dataset(lost=(1,))}


def test_values_not_computed_show_the_reason_the_study_recorded(tmp_path):
    outputs = reasons_outputs()
    paths = [write_dataset(ds, tmp_path / rel, title="synthetic", config_sha256="e" * 64)
             for rel, ds in outputs.items()]
    table_path = tmp_path / "reproduction.csv"
    reproduction_table(collect_claims(outputs.values())).to_csv(table_path, index=False)
    Image.new("RGB", (320, 200), (230, 230, 230)).save(tmp_path / "fig12.png")
    html = build_report(load_inputs(table_path, [tmp_path / "fig12.png"], paths))
    lost = int((outputs["results/hopf/fp1_rho_wy20.nc"]["density"].values < 0.3).sum())

    listed = html[html.index('id="not-computed"'):html.index('<section id="figures">')]
    listed_text = visible_text(listed)
    for reason in ("the refit leaves the model's range at m_y = -41",
                   "no complex pair crosses the imaginary axis on the part of the branch found",
                   "Newton did not converge in 50 iterations",
                   "m_z2 = 0: the static moment keeps its sign",
                   "checked end: solver failure (max_steps) at cm_alpha3 = 80 at t = 0.4 s"):
        assert reason in listed_text, reason
    assert f"({lost} values)" in listed_text and "density = " in listed_text
    assert "w_z2 = 60 m s⁻¹" in listed_text            # the lost variant, by its label

    calibration = html[html.index('<section id="calibration">'):html.index('<section id="provenance">')]
    row = re.search(r"<tr><td><code>cm_magnus\.fp1</code></td>(.*?)</tr>", calibration).group(1)
    assert "no value: the refit leaves the model&#x27;s range at m_y = -41" in row
    hopf = visible_text(html[html.index('<section id="hopf">'):html.index('<section id="parameters">')])
    assert ("no Hopf point for ρ from 0.1 to 1.2 kg m⁻³: no complex pair crosses the imaginary "
            "axis on the part of the branch found") in hopf
    assert hopf.count("no value: no complex pair crosses") == 4   # ρ, ω, l1 and the kind
    figure = visible_text(html[html.index('id="fig-fig12"'):html.index('<section id="hopf">')])
    assert "δc = no value: m_z2 = 0: the static moment keeps its sign" in figure


# ----------------------------------------------------------------- Chromium: layout

#: Loaded beside the report: reads the report in an iframe of the given size once it
#: has loaded — where the first claim's id, values and verdict are, whether the page
#: is wider than the screen — then follows each figure's link and measures the image
#: its target shows, and writes what it found into the page as JSON for --dump-dom.
LAYOUT_PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8"></head><body style="margin:0">
<iframe id="page" src="report.html" style="width:%dpx;height:%dpx;border:0"></iframe>
<script>
window.addEventListener("load", function () {
  var frame = document.getElementById("page"), out = {figures: []};
  var doc, win, images = [];
  function box(e) {
    var r = e.getBoundingClientRect();
    return {left: r.left, right: r.right, top: r.top, bottom: r.bottom};
  }
  function finish() {
    var pre = document.createElement("pre");
    pre.id = "dualspin-check";
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  function shown(item, image) {
    item.natural = image.naturalWidth;
    item.shown = image.getBoundingClientRect().width;
    item.scrollWidth = doc.documentElement.scrollWidth;
  }
  function next(i) {
    if (i >= images.length) { finish(); return; }
    var img = images[i], link = img.closest("a[href]");
    var item = {figure: img.getAttribute("data-figure")};
    out.figures.push(item);
    if (!link) { next(i + 1); return; }
    var href = link.getAttribute("href");
    item.href = href.slice(0, 40);
    if (href.indexOf("data:") === 0) {
      var full = new Image();
      full.onload = function () { item.natural = full.naturalWidth; item.shown = full.naturalWidth;
                                  item.scrollWidth = doc.documentElement.scrollWidth; next(i + 1); };
      full.onerror = function () { next(i + 1); };
      full.src = href;
      return;
    }
    if (href.charAt(0) !== "#") { next(i + 1); return; }
    var target = doc.getElementById(decodeURIComponent(href.slice(1)));
    var image = target && (target.tagName === "IMG" ? target : target.querySelector("img"));
    if (!image) { next(i + 1); return; }
    link.click();
    win.setTimeout(function () { shown(item, image); next(i + 1); }, 50);
  }
  try {
    doc = frame.contentDocument; win = frame.contentWindow;
    out.clientWidth = doc.documentElement.clientWidth;
    out.scrollWidth = doc.documentElement.scrollWidth;
    var row = doc.querySelector("#reproduction tr[data-claim]");
    var heads = Array.prototype.map.call(row.closest("table").querySelectorAll("thead th"),
                                         function (th) { return th.textContent.trim(); });
    out.first = {claim: box(row.querySelector("code")),
                 paper: box(row.cells[heads.indexOf("paper")]),
                 reproduced: box(row.cells[heads.indexOf("reproduced")]),
                 verdict: box(row.querySelector(".verdict"))};
    out.wrap = box(row.closest(".table-wrap") || doc.body);
    images = Array.prototype.slice.call(doc.querySelectorAll("img[data-figure]"));
  } catch (err) { out.error = String(err); finish(); return; }
  next(0);
});
</script></body></html>
"""


@pytest.mark.parametrize("viewport", VIEWPORTS, ids=lambda v: f"{v[0]}px")
def test_chromium_first_claim_on_screen_and_figures_open_at_full_size(run, chromium, tmp_path,
                                                                      viewport):
    width, height = viewport
    shutil.copy(run["report"], tmp_path / "report.html")
    (tmp_path / "layout.html").write_text(LAYOUT_PAGE % viewport, encoding="utf-8")
    proc = run_chromium(chromium, (tmp_path / "layout.html").as_uri(), tmp_path,
                        "--allow-file-access-from-files", f"--window-size={width + 40},{height + 40}",
                        "--virtual-time-budget=20000", "--dump-dom")
    assert console_messages(proc.stderr) == []
    found = re.search(r'<pre id="dualspin-check">(.*?)</pre>', proc.stdout, re.S)
    assert found, proc.stdout[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert "error" not in result, result
    assert result["clientWidth"] <= width
    assert result["scrollWidth"] <= result["clientWidth"]           # no sideways scrolling
    screen = result["clientWidth"]
    wrap = result["wrap"]
    first = result["first"]
    for name, cell in first.items():            # claim, paper, reproduced, verdict on screen
        assert cell["right"] > cell["left"], (name, cell)
        assert 0 <= cell["left"] and cell["right"] <= screen + 0.5, (name, cell, screen)
        assert wrap["left"] - 0.5 <= cell["left"] and cell["right"] <= wrap["right"] + 0.5, \
            (name, cell, wrap)             # not hidden in the scrolling box either
    spread = max(c["bottom"] for c in first.values()) - min(c["top"] for c in first.values())
    assert spread <= 0.4 * height, first   # seen together, not a screen apart
    widths = {Path(p).stem: png_size(Path(p).read_bytes())[0] for p in run["pngs"]}
    assert sorted(f["figure"] for f in result["figures"]) == sorted(widths)
    for item in result["figures"]:
        assert item.get("href"), item              # every figure is a link ...
        assert item.get("natural") == widths[item["figure"]], item   # ... to its full PNG
        assert abs(item["shown"] - item["natural"]) <= 1, item         # shown at that size
        assert item["scrollWidth"] <= result["clientWidth"], item     # the page stays put
