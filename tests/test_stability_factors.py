"""McCoy's linear theory from the rocket's Jacobian: the mapping to H, P, M, T, the modes
against the engine's eigenvalues, and the stability boundary against the Hopf point."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dualspin import case_inputs
from dualspin.engine.hopf import detect_hopf
from dualspin.model import jacobian
from dualspin.model.linear_theory import complex_form, linear_theory
from dualspin.reproduction import failed_claims, reproduction_table
from dualspin.studies.common import rocket_system
from dualspin.studies.stability_factors import stability_factors_study


def _real_jacobian(C: np.ndarray) -> np.ndarray:
    """The real 4x4 matrix in (δ1, δ2, ωη, ωζ) of the complex 2x2 ``C`` in
    (z, w) = (δ1 + iδ2, ωζ − iωη)."""
    J = np.zeros((4, 4))
    for k in range(4):
        e = np.zeros(4)
        e[k] = 1.0
        z, w = complex(e[0], e[1]), complex(e[3], -e[2])
        dz, dw = C @ np.array([z, w])
        J[:, k] = [dz.real, dz.imag, -dw.imag, dw.real]
    return J


def test_the_complex_equation_s_coefficients_are_recovered_exactly():
    H, P, M, T = 1.7, 0.4, -900.0, 80.0
    # z' = w, w' = (M + iPT) z - (H - iP) w: z'' + (H - iP) z' - (M + iPT) z = 0.
    C = np.array([[0.0, 1.0], [M + 1j * P * T, -(H - 1j * P)]])
    theory = linear_theory(_real_jacobian(C))
    assert (theory.H, theory.P, theory.M, theory.T) == pytest.approx((H, P, M, T), rel=1e-13)
    assert theory.Sg == pytest.approx(P * P / (4 * M)) and theory.Sd == pytest.approx(2 * T / H)
    assert theory.asymmetry == 0.0


def test_an_asymmetric_jacobian_is_measured_and_a_bad_one_refused():
    J = _real_jacobian(np.array([[-1.0, 1.0], [-50 + 2j, -0.5 + 0.3j]]))
    J[0, 1] += 0.01 * np.max(np.abs(J))
    assert complex_form(J)[1] == pytest.approx(0.01, rel=1e-9)
    with pytest.raises(ValueError, match="must be a finite 4x4 matrix"):
        complex_form(np.eye(3))


@pytest.mark.parametrize("fp", ["FP1", "FP2"])
def test_the_modes_are_the_jacobian_s_eigenvalues(config, fp):
    p = case_inputs.parameters_for(config, fp)
    J = jacobian(np.zeros(4), p)
    theory = linear_theory(J)
    ev = np.linalg.eigvals(J)
    for lam in theory.modes:
        assert np.min(np.abs(ev - lam)) <= 1e-12 * np.max(np.abs(ev))
        assert np.min(np.abs(ev - np.conj(lam))) <= 1e-12 * np.max(np.abs(ev))
    assert theory.asymmetry == 0.0 and theory.M < 0 and theory.Sg < 0
    assert theory.stable == (theory.H > 0 and theory.margin > 0) == True  # noqa: E712


def test_the_boundary_is_the_engine_s_hopf_point(config):
    """The root of 1/Sg = Sd(2 - Sd) along the density, by the study, against the Hopf
    point found here directly by the engine on a grid of its own."""
    ds = stability_factors_study(case_inputs.case_slice(config, "stability_factors",
                                                        "fp1_density"))
    hopfs = detect_hopf(rocket_system(), case_inputs.parameters_for(config, "FP1"), "density",
                        np.linspace(0.6, 0.1, 26), np.zeros(4), lyapunov=False)
    assert len(hopfs) == 1
    boundary = float(ds["boundary_value"])
    assert boundary == pytest.approx(hopfs[0].value, rel=1e-10)
    assert float(ds["boundary_frequency"]) == pytest.approx(hopfs[0].omega, rel=1e-9)
    assert ds["claim_pass"].values.tolist() == [1.0]
    # The stability flag along the sweep is the classical condition (H > 0 here).
    assert np.all(ds["H"].values > 0)
    np.testing.assert_array_equal(ds["stable"].values == 1, ds["margin"].values > 0)
    # Stable above the boundary, unstable below it; Sd does not depend on the density.
    rho = ds["value"].values
    np.testing.assert_array_equal(ds["stable"].values == 1, rho > boundary)
    np.testing.assert_allclose(ds["Sd"].values, ds["Sd"].values[0], rtol=1e-12)
    assert list(ds["feature_point"].values) == ["FP1", "FP2"]
    assert np.all(ds["stable_at_point"].values == 1)


def test_a_consistency_row_is_consistent_or_inconsistent_and_strict_fails_on_the_second():
    claims = pd.DataFrame({"reproduced": [0.289, 0.3], "unit": ["kg m-3"] * 2,
                           "passed": [1.0, 0.0], "study_note": ["", ""]},
                          index=["consistency.mccoy.fp1.hopf", "consistency.other"])
    paper = pd.DataFrame(columns=["section", "statement", "paper", "unit", "tolerance",
                                  "tolerance_kind", "expect", "note"])
    table = reproduction_table(claims, paper)
    assert table.set_index("claim")["verdict"].to_dict() == {
        "consistency.mccoy.fp1.hopf": "consistent", "consistency.other": "inconsistent"}
    assert list(failed_claims(table, strict=True)["claim"]) == ["consistency.other"]
    assert failed_claims(table).empty


def test_the_stability_diagram_draws_the_study_s_output(config, tmp_path):
    from dualspin.figures import FIGURES
    from dualspin.io import InputError

    ds = stability_factors_study(case_inputs.case_slice(config, "stability_factors",
                                                        "fp1_density"))
    FIGURES["stability_diagram"]([ds], tmp_path / "sd")
    assert (tmp_path / "sd.png").stat().st_size > 10_000
    with pytest.raises(InputError, match="no stability_factors output"):
        FIGURES["stability_diagram"]([], tmp_path / "none")
