"""Figure layer: every figure writes readable PNG/SVG files from small synthetic inputs,
Table 3 writes its CSV and Markdown, and bad input is refused with a clear message."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from dualspin.figures import (FIGURES, equilibrium_branches, phase_portraits,
                              table3_comparison)
from dualspin.figures.equilibrium import format_slope
from dualspin.figures.phase import _run_label, wind_label
from dualspin.figures.style import new_figure, save, styled
from dualspin.figures.table3 import eigenvalue_table, parse_claim

ANGLES = ["delta1", "delta2"]


# ----------------------------------------------------------------- synthetic inputs

def phase_dataset(fp="FP1", case="fp1_wy", winds=((0, 0), (5, 0), (10, 0)),
                  diverge_run=None, n_time=200) -> xr.Dataset:
    """Damped spirals about an offset centre, in the schema of the phase study."""
    t = np.linspace(0.0, 2.0, n_time)
    wy = np.array([w[0] for w in winds], float)
    wz = np.array([w[1] for w in winds], float)
    eq1, eq2 = -0.05 * wy, -0.05 * wz
    decay = np.exp(-1.5 * t)
    d1 = eq1[:, None] + decay * np.cos(30 * t)
    d2 = eq2[:, None] + decay * np.sin(30 * t)
    diverged = np.zeros(len(winds), np.int8)
    t_div = np.full(len(winds), np.nan)
    if diverge_run is not None:
        cut = n_time // 2
        d1[diverge_run, cut:] = np.nan
        d2[diverge_run, cut:] = np.nan
        diverged[diverge_run] = 1
        t_div[diverge_run] = t[cut]
    both = np.stack([d1, d2], -1)
    centre = (np.nanmax(both, 1) + np.nanmin(both, 1)) / 2
    half = (np.nanmax(both, 1) - np.nanmin(both, 1)) / 2
    return xr.Dataset(
        {
            "delta1": (("run", "time"), d1, {"units": "deg"}),
            "delta2": (("run", "time"), d2, {"units": "deg"}),
            "omega_eta": (("run", "time"), np.gradient(d1, t, axis=1), {"units": "rad s-1"}),
            "omega_zeta": (("run", "time"), np.gradient(d2, t, axis=1), {"units": "rad s-1"}),
            "total_aoa": (("run", "time"), np.hypot(d1, d2), {"units": "deg"}),
            "delta1_eq": ("run", eq1, {"units": "deg"}),
            "delta2_eq": ("run", eq2, {"units": "deg"}),
            "centre": (("run", "angle"), centre, {"units": "deg"}),
            "half_range": (("run", "angle"), half, {"units": "deg"}),
            "diverged": ("run", diverged),
            "t_diverged": ("run", t_div, {"units": "s"}),
        },
        coords={"time": ("time", t, {"units": "s"}), "run": np.arange(len(winds)),
                "wy2": ("run", wy, {"units": "m s-1"}), "wz2": ("run", wz, {"units": "m s-1"}),
                "angle": ANGLES},
        attrs={"feature_point": fp, "case": case},
    )


def branch_dataset(fp="FP1", component="wy2", w_max=10.0, k=-0.06) -> xr.Dataset:
    """A straight equilibrium branch in the schema of the equilibrium-branch study."""
    w = np.linspace(0.0, w_max, 11)
    acted = k * w
    cross = 1e-6 * w
    d1, d2 = (acted, cross) if component == "wy2" else (cross, acted)
    eig = np.array([-0.5 + 33.5j, -0.5 - 33.5j, -1.5 + 33.2j, -1.5 - 33.2j])
    eigs = np.tile(eig, (w.size, 1))
    slope = [k, 1e-6] if component == "wy2" else [1e-6, k]
    return xr.Dataset(
        {
            "delta1_eq": ("wind", d1, {"units": "deg"}),
            "delta2_eq": ("wind", d2, {"units": "deg"}),
            "omega_eta_eq": ("wind", np.zeros_like(w)),
            "omega_zeta_eq": ("wind", np.zeros_like(w)),
            "total_aoa_eq": ("wind", np.hypot(d1, d2)),
            "air_relative_aoa_eq": ("wind", np.zeros_like(w)),
            "eig_real": (("wind", "eig"), eigs.real),
            "eig_imag": (("wind", "eig"), eigs.imag),
            "classification": ("wind", np.array(["stable focus"] * w.size, dtype=object)),
            "slope": ("angle", slope, {"units": "deg/(m s-1)"}),
            "max_departure": ("angle", [0.0, 0.0], {"units": "deg"}),
        },
        coords={"wind": ("wind", w, {"units": "m s-1"}), "eig": np.arange(4), "angle": ANGLES},
        attrs={"feature_point": fp, "case": f"{fp.lower()}_{component[:2]}",
               "wind_component": component},
    )


def reproduction_frame() -> pd.DataFrame:
    """Reproduction rows: eigenvalue claims of two feature points plus unrelated claims."""
    rows = []
    cases = {"fp1": {"wy10": (-0.48, 33.51, -1.49, 33.22), "calm": (None,) * 4},
             "fp2": {"wy40": (-0.05, 8.54, -0.21, 8.39), "wy40wz40": (-0.05, 8.59, None, None)}}
    for fp, by_case in cases.items():
        for case, values in by_case.items():
            for (mode, part), paper in zip([(1, "re"), (1, "im"), (2, "re"), (2, "im")], values):
                reproduced = (paper if paper is not None else -1.0 if part == "re" else 20.0)
                rows.append({"claim": f"eig.{fp}.{case}.mode{mode}.{part}",
                             "paper": np.nan if paper is None else paper,
                             "reproduced": reproduced + 0.004,
                             "unit": "s-1" if part == "re" else "rad s-1",
                             "tolerance": "±0.01 s-1" if part == "re" else "±0.03 rad s-1",
                             "verdict": "n/a" if paper is None else "pass", "note": ""})
    rows += [{"claim": "eig.fp1.wy10.class", "paper": np.nan, "reproduced": 1.0, "unit": "1",
              "tolerance": "check", "verdict": "pass", "note": ""},
             {"claim": "equilibrium.slope.fp1.wy", "paper": -0.058, "reproduced": -0.0576,
              "unit": "deg/(m s-1)", "tolerance": "check", "verdict": "pass", "note": ""}]
    df = pd.DataFrame(rows)
    df["abs_diff"] = (df["reproduced"] - df["paper"]).abs()
    df["rel_diff"] = df["abs_diff"] / df["paper"].abs()
    return df


# ----------------------------------------------------------------- output checks

def assert_png_svg(base) -> None:
    """Both images exist, the PNG decodes to a non-empty image and the SVG is XML."""
    png, svg = base.with_suffix(".png"), base.with_suffix(".svg")
    assert png.stat().st_size > 0 and svg.stat().st_size > 0
    image = mpimg.imread(png)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert ET.parse(svg).getroot().tag.endswith("svg")


def test_registry_names_the_section_4_1_outputs():
    assert {k: FIGURES[k] for k in ("fig3", "fig4", "table3")} == {
        "fig3": phase_portraits, "fig4": equilibrium_branches, "table3": table3_comparison}


def test_save_writes_both_formats_atomically(tmp_path):
    with styled():
        fig = new_figure(2.0, 1.5)
        fig.subplots().plot([0, 1], [0, 1])
        base = tmp_path / "nested" / "dir" / "plot"
        save(fig, base)
    assert_png_svg(base)
    assert sorted(p.name for p in base.parent.iterdir()) == ["plot.png", "plot.svg"]


# ----------------------------------------------------------------- Fig. 3

def test_phase_portraits_four_panels(tmp_path):
    datasets = [phase_dataset("FP1", "fp1_wy"),
                phase_dataset("FP1", "fp1_wz", winds=((0, 0), (0, 5), (0, 10))),
                phase_dataset("FP1", "fp1_mixed", winds=((0, 0), (10, 0), (10, 10))),
                phase_dataset("FP2", "fp2_wy", winds=((0, 0), (20, 0), (40, 0)),
                              diverge_run=2)]
    base = tmp_path / "fig3"
    phase_portraits(datasets, str(base))
    assert_png_svg(base)


def test_phase_portraits_odd_number_of_panels(tmp_path):
    base = tmp_path / "fig3_three"
    phase_portraits([phase_dataset(), phase_dataset(), phase_dataset()], base)
    assert_png_svg(base)


def test_run_labels_name_wind_reference_and_divergence():
    ds = phase_dataset(winds=((0, 0), (10, 0), (30, 0)), diverge_run=2)
    assert _run_label(ds, 0) == "no wind (reference)"
    assert _run_label(ds, 1) == "$w_{y2}$ = 10 m s⁻¹"
    assert _run_label(ds, 2).startswith("$w_{y2}$ = 30 m s⁻¹, diverged at t = ")
    assert _run_label(ds, 2).endswith(" s")
    assert wind_label(10, 10) == "$w_{y2}$ = $w_{z2}$ = 10 m s⁻¹"
    assert wind_label(0, 5) == "$w_{z2}$ = 5 m s⁻¹"


def test_phase_portraits_refuses_empty_list(tmp_path):
    with pytest.raises(ValueError, match="phase_portraits: no datasets"):
        phase_portraits([], tmp_path / "x")
    assert not list(tmp_path.iterdir())


def test_phase_portraits_names_missing_variable(tmp_path):
    ds = phase_dataset().drop_vars("delta2_eq")
    with pytest.raises(ValueError, match="dataset 0 lacks delta2_eq"):
        phase_portraits([ds], tmp_path / "x")


def test_phase_portraits_names_missing_attribute(tmp_path):
    ds = phase_dataset()
    del ds.attrs["feature_point"]
    with pytest.raises(ValueError, match="dataset 0 lacks attribute feature_point"):
        phase_portraits([ds], tmp_path / "x")


# ----------------------------------------------------------------- Fig. 4

def test_equilibrium_branches_one_panel_per_feature_point(tmp_path):
    datasets = [branch_dataset("FP2", "wz2", 40.0, -0.17), branch_dataset("FP1", "wz2"),
                branch_dataset("FP1", "wy2"), branch_dataset("FP2", "wy2", 40.0, -0.17)]
    base = tmp_path / "fig4"
    equilibrium_branches(datasets, base)
    assert_png_svg(base)


def test_equilibrium_branches_single_branch(tmp_path):
    base = tmp_path / "fig4_single"
    equilibrium_branches([branch_dataset()], base)
    assert_png_svg(base)


def test_format_slope():
    assert format_slope(-0.05758) == "$-0.0576$"
    assert format_slope(7.094e-07) == r"$7.09\times10^{-7}$"


def test_equilibrium_branches_refuses_empty_list(tmp_path):
    with pytest.raises(ValueError, match="equilibrium_branches: no datasets"):
        equilibrium_branches([], tmp_path / "x")


def test_equilibrium_branches_refuses_unknown_component(tmp_path):
    ds = branch_dataset()
    ds.attrs["wind_component"] = "wx2"
    with pytest.raises(ValueError, match="wind_component 'wx2'"):
        equilibrium_branches([ds], tmp_path / "x")


def test_equilibrium_branches_refuses_duplicate_branch(tmp_path):
    with pytest.raises(ValueError, match="two datasets for FP1 wy2"):
        equilibrium_branches([branch_dataset(), branch_dataset()], tmp_path / "x")


def test_equilibrium_branches_names_missing_slope(tmp_path):
    with pytest.raises(ValueError, match="lacks slope"):
        equilibrium_branches([branch_dataset().drop_vars("slope")], tmp_path / "x")


# ----------------------------------------------------------------- Table 3

def test_table3_writes_table_and_figure(tmp_path):
    reproduction = reproduction_frame()
    eig_claims = [c for c in reproduction["claim"]
                  if c.startswith("eig.") and c.endswith((".re", ".im"))]
    base = tmp_path / "out" / "table3"
    table3_comparison(reproduction, str(base))
    assert_png_svg(base)

    csv = pd.read_csv(base.with_suffix(".csv"))
    assert list(csv.columns) == ["case", "mode", "part", "paper", "reproduced",
                                 "difference", "tolerance", "verdict"]
    assert len(csv) == len(eig_claims)
    row = csv[(csv["case"] == "fp1_wy10") & (csv["mode"] == 1) & (csv["part"] == "im")]
    assert row["paper"].item() == 33.51
    assert row["difference"].item() == pytest.approx(0.004)

    md = base.with_suffix(".md").read_text(encoding="utf-8").splitlines()
    header = "| case | mode | part | paper | reproduced | difference | tolerance | verdict |"
    assert md[0] == header
    body = md[2:md.index("")]
    assert len(body) == len(eig_claims)
    for claim in eig_claims:
        _, fp, case, mode, part = claim.split(".")
        assert sum(line.startswith(f"| {fp}_{case} | {mode[4:]} | {part} |")
                   for line in body) == 1
    assert not any("class" in line or "slope" in line for line in body)


def test_table3_marks_missing_paper_values():
    table = eigenvalue_table(reproduction_frame())
    calm = table[table["case"] == "fp1_calm"]
    assert calm["paper"].isna().all() and calm["difference"].isna().all()


def test_parse_claim():
    assert parse_claim("eig.fp2.wy40wz40.mode1.im") == {"fp": "fp2", "case": "wy40wz40",
                                                        "mode": 1, "part": "im"}
    with pytest.raises(ValueError, match="not of the form"):
        parse_claim("eig.fp2.wy40.im")


def test_table3_refuses_frame_without_eigenvalue_claims(tmp_path):
    frame = reproduction_frame()
    frame = frame[~frame["claim"].str.endswith((".re", ".im"))]
    with pytest.raises(ValueError, match="no eigenvalue claims"):
        table3_comparison(frame, tmp_path / "t")
    assert not list(tmp_path.iterdir())


def test_table3_refuses_empty_frame(tmp_path):
    empty = pd.DataFrame(columns=["claim", "paper", "reproduced", "unit", "abs_diff",
                                  "rel_diff", "tolerance", "verdict", "note"])
    with pytest.raises(ValueError, match="no eigenvalue claims"):
        table3_comparison(empty, tmp_path / "t")


def test_table3_names_missing_column(tmp_path):
    with pytest.raises(ValueError, match="lacks columns reproduced"):
        table3_comparison(reproduction_frame().drop(columns="reproduced"), tmp_path / "t")
