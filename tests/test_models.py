"""Models as objects: every model held to its declaration, a second model through the
rocket's studies against its closed forms, the configuration's checks of a case's model,
and the worked example of docs/models.md run as written."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from config_edits import edited
from dualspin import case_inputs
from dualspin.config import ConfigError, validate
from dualspin.model import load_model, model_catalog
from dualspin.studies.common import model_compiled_system, model_system
from dualspin.studies.hopf import hopf_study
from dualspin.studies.kernels import KERNELS, kernels_for
from dualspin.studies.sequence import projection_sequence_study

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", list(model_catalog()))
def test_every_model_is_what_it_declares(name):
    decl = model_catalog()[name]
    model = load_model(name)
    assert model.name == name
    assert dict(zip(model.state_names, model.state_units)) == dict(decl.states)
    assert {k: q.unit for k, q in model.parameters.items()} == dict(decl.parameters)
    assert model.projection_states == decl.sections
    assert model.vector_names[-1] == "divergence_bound"
    # The NumPy and compiled right-hand sides and Jacobians agree at a generic state.
    p = model.make_parameters({k: 0.3 + 0.1 * i for i, k in enumerate(model.parameters)}
                              if name != "rocket4" else _rocket_values())
    x = 0.05 + 0.02 * np.arange(model.dimension)
    vector = model.pack(p, 1.0)
    out, jac = np.zeros(model.dimension), np.zeros((model.dimension, model.dimension))
    model.rhs_compiled(x, vector, out)
    model.jacobian_compiled(x, vector, jac)
    np.testing.assert_allclose(out, model.rhs(x, p), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(jac, model.jacobian(x, p), rtol=1e-12, atol=1e-14)
    assert model_compiled_system(model).state_names == model.state_names
    assert model_system(model, 1.0).dimension == model.dimension


def _rocket_values() -> dict:
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    p = case_inputs.parameters_for(config, "FP1")
    return {k: getattr(p, k) for k in load_model("rocket4").parameters}


@pytest.mark.parametrize("a", [0.7, 1.5])
def test_brusselator_through_the_hopf_study_meets_its_closed_forms(config, a):
    """b_H = 1 + a², ω = a, l1 = −(a² + 2)/(2a(2a² + 1)): the study's own claim checks it,
    and the values are checked here against the formulas directly."""
    b_h = 1.0 + a * a
    c = edited(config, (("models", "brusselator", "parameters", "a", "value"), a),
               (("studies", "hopf", "cases", "brusselator_b", "branch"),
                {"parameter": "b", "start": b_h - 0.5, "stop": b_h + 0.3, "step": 0.02,
                 "unit": "1"}),
               (("studies", "hopf", "cases", "brusselator_b", "portrait_value"),
                {"value": b_h + 0.2, "unit": "1"}),
               (("studies", "hopf", "cases", "brusselator_b", "cycle_steps"), 4))
    ds = hopf_study(case_inputs.case_slice(validate(c), "hopf", "brusselator_b"))
    assert ds.attrs["model"] == "brusselator" and ds.attrs["parameter"] == "b"
    assert float(ds["hopf_b"]) == pytest.approx(b_h, rel=1e-8)
    assert float(ds["closed_form_b"]) == b_h
    assert float(ds["hopf_frequency"]) == pytest.approx(a, rel=1e-8)
    assert float(ds["first_lyapunov"]) == pytest.approx(-(a * a + 2) / (2 * a * (2 * a * a + 1)),
                                                        rel=1e-6)
    assert ds.attrs["criticality"] == "supercritical"
    claims = dict(zip(ds["claim"].values, ds["claim_pass"].values))
    assert claims["brusselator.hopf.b"] == 1.0
    # Stable cycles on the side b > b_H where the equilibrium is unstable.
    assert ds["cycle_b"].size and np.all(ds["cycle_b"].values > b_h)
    assert np.all(ds["cycle_stable"].values == 1)
    # The equilibrium (a, b/a) along the branch.
    np.testing.assert_allclose(ds["equilibrium_x"].values, a, rtol=1e-9)
    np.testing.assert_allclose(ds["equilibrium_y"].values, ds["b"].values / a, rtol=1e-9)


@pytest.fixture(scope="module")
def brusselator_sequence(config):
    c = edited(config, (("studies", "projection_sequence", "cases", "brusselator_b", "sweep"),
                        {"parameter": "b", "start": 1.6, "stop": 2.4, "step": 0.1,
                         "refine": 0.01, "unit": "1"}))
    return projection_sequence_study(case_inputs.case_slice(validate(c), "projection_sequence",
                                                            "brusselator_b"))


@pytest.fixture(scope="module")
def brusselator_hopf(config):
    c = edited(config, (("studies", "hopf", "cases", "brusselator_b", "cycle_steps"), 4))
    return hopf_study(case_inputs.case_slice(validate(c), "hopf", "brusselator_b"))


def test_the_closed_form_figure_draws_a_model_s_outputs(brusselator_hopf, brusselator_sequence,
                                                        tmp_path):
    from dualspin.figures import FIGURES
    from dualspin.io import InputError

    FIGURES["closed_form"]([brusselator_hopf, brusselator_sequence], tmp_path / "cf")
    assert (tmp_path / "cf.png").stat().st_size > 10_000 and (tmp_path / "cf.svg").exists()
    with pytest.raises(InputError, match="no hopf output"):
        FIGURES["closed_form"]([brusselator_sequence], tmp_path / "none")


def test_brusselator_sequence_sees_the_oscillation_start_below_the_hopf_point(
        brusselator_sequence):
    """The projection sequence's onset is where the oscillation stops decaying within its
    window: just below b_H = 2, by the slow decay there, never above."""
    ds = brusselator_sequence
    onset = float(ds["claim_value"].values[0])
    assert 1.8 < onset < 2.0
    assert ds.attrs["component"] == "x" and ds["amplitude"].attrs["units"] == "1"
    assert ds.attrs["settle_tolerance_1"] == 0.001


def test_brusselator_cases_use_the_brusselator_drivers(config):
    hopf = config["studies"]["hopf"]["cases"]["brusselator_b"]
    seq = config["studies"]["projection_sequence"]["cases"]["brusselator_b"]
    assert kernels_for("hopf", hopf) == ["brusselator", "brusselator_variational"]
    assert kernels_for("projection_sequence", seq) == ["brusselator"]
    assert "dualspin.model.brusselator" in KERNELS["brusselator"].code_modules()


@pytest.mark.parametrize("edit, message", [
    ((("studies", "hopf", "cases", "brusselator_b", "model"), "lorenz"),
     r"cases\.brusselator_b\.model' = 'lorenz': must be one of \['rocket4', 'brusselator'"),
    ((("studies", "hopf", "cases", "brusselator_b", "feature_point"), "FP1"),
     r"feature_point' = 'FP1': a case of model 'brusselator' reads models\.brusselator"),
    ((("studies", "projection_sequence", "cases", "brusselator_b", "component"), "delta1"),
     r"component' = 'delta1': must be a state of model 'brusselator' .*\['x', 'y'\]"),
    ((("studies", "projection_sequence", "cases", "brusselator_b", "sweep", "parameter"), "c"),
     r"sweep\.parameter': 'c' is not a parameter of model 'brusselator' \(one of \['a', 'b'\]\)"),
    ((("studies", "hopf", "cases", "brusselator_b", "branch", "unit"), "kg m-3"),
     r"brusselator_b\.branch\.unit' = 'kg m-3': must be '1'"),
    ((("models", "brusselator", "parameters", "a", "value"), -1.0),
     r"parameter 'a' = -1\.0: must be a finite number > 0"),
    ((("studies", "projection_sequence", "cases", "brusselator_b", "settle_tolerance", "unit"),
      "deg"), r"settle_tolerance\.unit' = 'deg': must be '1'"),
    ((("studies", "projection_sequence", "cases", "fp1_rho", "component"), "x"),
     r"fp1_rho\.component' = 'x': must be a state of model 'rocket4'"),
])
def test_a_case_s_model_is_checked_with_the_key_value_and_what_is_allowed(config, edit, message):
    with pytest.raises(ConfigError, match=message):
        validate(edited(config, edit))


def test_a_case_of_another_model_needs_its_block(config):
    c = edited(config)
    del c["models"]
    with pytest.raises(ConfigError, match=r"config key 'models\.brusselator': missing"):
        validate(c)


def test_the_slice_of_another_model_holds_its_block_and_no_rocket(config):
    s = case_inputs.case_slice(config, "hopf", "brusselator_b")
    assert set(s) == {"models", "study"} and set(s["models"]) == {"brusselator"}
    assert "rocket" in case_inputs.case_slice(config, "hopf", "fp1_rho")


def _docs_blocks(language: str) -> list[str]:
    text = (ROOT / "docs" / "models.md").read_text(encoding="utf-8")
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


_RUN_EXAMPLE = r'''
import json, sys, yaml
from dualspin import case_inputs
from dualspin.config import load_config
from dualspin.model import model_catalog
from dualspin.studies.hopf import hopf_study
from dualspin.studies.kernels import kernels_for
from dualspin.studies.sequence import projection_sequence_study

config = load_config(sys.argv[1])
hopf = hopf_study(case_inputs.case_slice(config, "hopf", "vanderpol_mu"))
seq = projection_sequence_study(case_inputs.case_slice(config, "projection_sequence",
                                                       "vanderpol_mu"))
claims = dict(zip(hopf["claim"].values.tolist(), hopf["claim_pass"].values.tolist()))
print(json.dumps({
    "models": list(model_catalog()),
    "hopf": float(hopf["hopf_mu"]), "omega": float(hopf["hopf_frequency"]),
    "criticality": hopf.attrs["criticality"], "claims": claims,
    "onset": float(seq["claim_value"].values[0]) if "claim" in seq else None,
    "statuses": sorted(set(int(s) for s in seq["status"].values)),
    "kernels": kernels_for("hopf", config["studies"]["hopf"]["cases"]["vanderpol_mu"])
               + kernels_for("projection_sequence",
                             config["studies"]["projection_sequence"]["cases"]["vanderpol_mu"]),
}))
'''


def test_the_worked_example_of_docs_runs_as_written(tmp_path, config):
    """docs/models.md: its module dropped into a copy of the package, its configuration
    lines added to the default configuration, and both cases run through the studies."""
    (module,) = _docs_blocks("python")
    blocks = [yaml.safe_load(b) for b in _docs_blocks("yaml")]
    example = next(b for b in blocks if "models" in b and "vanderpol" in b["models"])
    package = tmp_path / "dualspin"
    shutil.copytree(ROOT / "src" / "dualspin", package,
                    ignore=shutil.ignore_patterns("__pycache__"))
    (package / "model" / "vanderpol.py").write_text(module, encoding="utf-8")
    c = edited(config, (("models", "vanderpol"), example["models"]["vanderpol"]))
    for study, block in example["studies"].items():
        c["studies"][study]["cases"].update(block["cases"])
    c["studies"]["projection_sequence"]["cases"]["vanderpol_mu"]["claims"] = {
        "onset": "vanderpol.sequence.onset"}
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(c, sort_keys=False), encoding="utf-8")
    run = subprocess.run([sys.executable, "-c", _RUN_EXAMPLE, str(path)], cwd=tmp_path,
                         env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin",
                              "NUMBA_CACHE_DIR": str(tmp_path / "numba")},
                         capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert "vanderpol" in out["models"]
    assert abs(out["hopf"]) < 1e-8 and out["omega"] == pytest.approx(1.0, rel=1e-8)
    assert out["claims"] == {"vanderpol.hopf.mu": 1.0}
    assert out["criticality"] == "supercritical"
    # The sequence calls the motion oscillating until it decays below the settle tolerance
    # within its transient: amplitude 0.5 e^{mu t / 2} at t = 80 s reaches 0.001 at
    # mu = 2 ln(0.002) / 80 = -0.155, below the Hopf point by the window's length.
    predicted = 2.0 * math.log(0.001 / 0.5) / 80.0
    assert out["onset"] is not None and abs(out["onset"] - predicted) < 0.03
    # hopf integrates with both drivers, the sequence with the first (sections and all)
    assert out["kernels"] == ["vanderpol", "vanderpol_variational", "vanderpol"]


def test_strict_check_fails_on_a_failed_check_that_is_not_the_paper_s():
    """A model's Hopf point off its closed form is a failed check of the pipeline's own:
    ``check-reproduction --strict`` fails on it, as on a paper claim that deviates."""
    import pandas as pd

    from dualspin.reproduction import failed_claims

    table = pd.DataFrame({"claim": ["brusselator.hopf.b", "hopf.rho", "eig.fp1.calm.mode1.re"],
                          "expect": ["", "deviate", ""],
                          "verdict": ["deviates", "deviates", "recorded"]})
    assert list(failed_claims(table, strict=True)["claim"]) == ["brusselator.hopf.b"]
    assert failed_claims(table).empty
