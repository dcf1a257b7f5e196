"""The model of docs/model.md: signs, structure, vectorisation and the analytic Jacobian."""

from __future__ import annotations

import numpy as np
import pytest

from dualspin.engine import classify_equilibrium, newton_equilibrium, sorted_eigenvalues
from dualspin.model import ParameterError, jacobian, rhs, total_angle_of_attack
from dualspin.studies.common import rocket_system

SYSTEM = rocket_system()


def equilibrium(p):
    x, _ = newton_equilibrium(SYSTEM, p, np.zeros(4))
    return x


def test_origin_is_equilibrium_without_wind(fp1, fp2):
    for p in (fp1, fp2):
        np.testing.assert_array_equal(rhs(np.zeros(4), p), np.zeros(4))


@pytest.mark.parametrize("fp, wind", [("fp1", 10.0), ("fp2", 40.0)])
def test_wind_turns_the_rocket_into_the_wind(fp, wind, request):
    """w_y2 > 0 moves the equilibrium to δ1 < 0, w_z2 > 0 to δ2 < 0 (weathercocking)."""
    p = request.getfixturevalue(fp)
    x_y = equilibrium(p.replace(wy2=wind))
    x_z = equilibrium(p.replace(wz2=wind))
    assert x_y[0] < 0 and abs(x_y[1]) < 0.01 * abs(x_y[0])
    assert x_z[1] < 0 and abs(x_z[0]) < 0.01 * abs(x_z[1])
    # Air-relative angle of attack nearly zero: δ1 ≈ −atan(w/v).
    assert x_y[0] == pytest.approx(-np.arctan(wind / p.speed), rel=0.02)


@pytest.mark.parametrize("fp", ["fp1", "fp2"])
def test_calm_origin_is_a_stable_focus(fp, request):
    p = request.getfixturevalue(fp)
    ev = sorted_eigenvalues(jacobian(np.zeros(4), p))
    assert classify_equilibrium(ev) == "stable focus"
    assert np.all(ev.real < 0) and np.all(np.abs(ev.imag) > 1.0)


@pytest.mark.parametrize("fp", ["fp1", "fp2"])
def test_without_damping_terms_frequencies_split_by_spin_coupling(fp, request):
    """c_y = m_zz = m_y = 0: purely imaginary eigenvalues ±iω1, ±iω2 with ω1 − ω2 = P."""
    p = request.getfixturevalue(fp).replace(cl_alpha=0.0, cm_q=0.0, cm_magnus=0.0)
    ev = sorted_eigenvalues(jacobian(np.zeros(4), p))
    np.testing.assert_allclose(ev.real, 0.0, atol=1e-10)
    w1, w2 = ev.imag[0], ev.imag[1]
    assert w1 > w2 > 0
    assert w1 - w2 == pytest.approx(p.spin_coupling, rel=1e-10)


def _fd_jacobian(x, p, h=1e-6):
    cols = [(rhs(x + h * e, p) - rhs(x - h * e, p)) / (2 * h) for e in np.eye(4)]
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("lift_wind", ["axial", "as_printed"])
def test_analytic_jacobian_matches_finite_differences(fp2, lift_wind):
    rng = np.random.default_rng(7)
    for _ in range(25):
        p = fp2.replace(
            wy2=rng.uniform(-60, 60), wz2=rng.uniform(-60, 60), wx2=rng.uniform(-20, 20),
            cm_alpha3=rng.uniform(-40, 40), cm_q3=rng.uniform(-40, 40),
            canard_force=rng.uniform(-0.5, 0.5), canard_moment=rng.uniform(-0.2, 0.2),
            canard_roll=rng.uniform(-np.pi, np.pi), canard_spin_momentum=rng.uniform(-1, 1),
            lift_wind=lift_wind)
        x = rng.uniform([-0.6, -0.6, -3, -3], [0.6, 0.6, 3, 3])
        np.testing.assert_allclose(jacobian(x, p), _fd_jacobian(x, p), rtol=1e-6, atol=1e-6)


def test_jacobian_is_exact_at_the_origin_with_cubic_terms(fp2):
    """δ² terms have zero slope at δ = 0, where their derivative is a 0/0 limit."""
    p = fp2.replace(cm_alpha3=30.0, cm_q3=-25.0)
    np.testing.assert_allclose(jacobian(np.zeros(4), p), jacobian(np.zeros(4), fp2), atol=1e-12)
    assert np.all(np.isfinite(jacobian(np.zeros(4), p)))


def test_rhs_and_jacobian_vectorise_over_parameters_and_states(fp1):
    winds = np.linspace(0, 15, 6)
    rho = np.linspace(0.3, 1.2, 6)
    p = fp1.replace(wy2=winds, density=rho)
    x = np.random.default_rng(1).normal(scale=0.1, size=(6, 4))
    f, J = rhs(x, p), jacobian(x, p)
    assert f.shape == (6, 4) and J.shape == (6, 4, 4)
    for k in range(6):
        pk = fp1.replace(wy2=winds[k], density=rho[k])
        np.testing.assert_allclose(f[k], rhs(x[k], pk), rtol=1e-13)
        np.testing.assert_allclose(J[k], jacobian(x[k], pk), rtol=1e-13)


def test_lift_wind_option_changes_only_wind_terms(fp1):
    x = np.array([0.01, -0.02, 0.1, 0.2])
    printed = fp1.replace(lift_wind="as_printed")
    np.testing.assert_array_equal(rhs(x, fp1), rhs(x, printed))  # no wind: identical
    assert not np.allclose(rhs(x, fp1.replace(wy2=10.0)), rhs(x, printed.replace(wy2=10.0)))


def test_total_angle_of_attack_is_accurate_near_zero():
    assert total_angle_of_attack(1e-9, 0.0) == pytest.approx(1e-9, rel=1e-12)
    assert total_angle_of_attack(0.3, 0.4) == pytest.approx(np.arccos(np.cos(0.3) * np.cos(0.4)))


@pytest.mark.parametrize("field, value", [("density", -1.0), ("density", 0.0), ("mass", 0.0),
                                          ("wy2", np.inf), ("speed", np.nan)])
def test_bad_parameters_are_rejected_with_their_name(fp1, field, value):
    with pytest.raises(ParameterError, match=f"'{field}'"):
        fp1.replace(**{field: value})


def test_axial_wind_must_stay_below_flight_speed(fp1):
    with pytest.raises(ParameterError, match="'wx2'"):
        fp1.replace(wx2=fp1.speed + 1.0)


def test_unknown_lift_option_is_rejected(fp1):
    with pytest.raises(ParameterError, match="lift_wind"):
        fp1.replace(lift_wind="sideways")


def test_state_shape_is_checked(fp1):
    with pytest.raises(ValueError, match="last axis of length 4"):
        rhs(np.zeros(3), fp1)


def test_compiled_rhs_matches_the_vectorised_model(fp1, fp2):
    from dualspin.model.compiled import (parameter_vector, rocket_delta1_rate_compiled,
                                         rocket_delta2_rate_compiled,
                                         rocket_divergence_compiled, rocket_rhs_compiled)

    rng = np.random.default_rng(7)
    for base in (fp1, fp2):
        for lift in ("axial", "as_printed"):
            p = base.replace(wy2=33.0, wz2=-12.0, cm_alpha3=20.0, cm_q3=-5.0, canard_force=0.01,
                             canard_moment=0.02, canard_roll=0.3, lift_wind=lift)
            pv = parameter_vector(p, np.radians(80.0))
            for x in rng.normal(size=(5, 4)) * [0.3, 0.3, 2.0, 2.0]:
                out = np.empty(4)
                rocket_rhs_compiled(x, pv, out)
                ref = rhs(x, p)
                np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-13)
                assert rocket_delta1_rate_compiled(x, pv) == pytest.approx(ref[0], rel=1e-13)
                assert rocket_delta2_rate_compiled(x, pv) == pytest.approx(ref[1], rel=1e-13)
                assert rocket_divergence_compiled(x, pv) == pytest.approx(
                    float(total_angle_of_attack(x[0], x[1])) - np.radians(80.0), abs=1e-14)


def test_parameter_vector_batches(fp2):
    from dualspin.model.compiled import PARAMETER_NAMES, parameter_vector

    pv = parameter_vector(fp2.replace(wy2=np.array([0.0, 20.0, 40.0])))
    assert pv.shape == (3, len(PARAMETER_NAMES))
    assert np.all(pv[:, PARAMETER_NAMES.index("wy2")] == [0.0, 20.0, 40.0])
    assert np.all(pv[:, PARAMETER_NAMES.index("divergence_bound")] == np.pi / 2)


@pytest.mark.parametrize("lift_wind", ["axial", "as_printed"])
def test_compiled_jacobian_matches_the_numpy_jacobian_and_the_compiled_rhs(fp1, fp2, lift_wind):
    """The compiled Jacobian against the analytic NumPy one and against central differences
    of the compiled right-hand side, with every term of eq. 17 switched on; and at the
    origin, where the δ² terms have the 0/0 limit δ/sin δ → 1."""
    from dualspin.model.compiled import (parameter_vector, rocket_jacobian_compiled,
                                         rocket_rhs_compiled)

    def compiled_differences(x, pv, h=1e-6):
        cols = []
        for e in np.eye(4):
            plus, minus = np.empty(4), np.empty(4)
            rocket_rhs_compiled(x + h * e, pv, plus)
            rocket_rhs_compiled(x - h * e, pv, minus)
            cols.append((plus - minus) / (2 * h))
        return np.stack(cols, axis=-1)

    rng = np.random.default_rng(11)
    for base in (fp1, fp2):
        for _ in range(10):
            p = base.replace(
                wy2=rng.uniform(-60, 60), wz2=rng.uniform(-60, 60), wx2=rng.uniform(-20, 20),
                cm_alpha3=rng.uniform(-40, 40), cm_q3=rng.uniform(-40, 40),
                canard_force=rng.uniform(-0.5, 0.5), canard_moment=rng.uniform(-0.2, 0.2),
                canard_roll=rng.uniform(-np.pi, np.pi), canard_spin_momentum=rng.uniform(-1, 1),
                lift_wind=lift_wind)
            pv = parameter_vector(p)
            for x in (rng.uniform([-0.6, -0.6, -3, -3], [0.6, 0.6, 3, 3]), np.zeros(4)):
                out = np.full((4, 4), np.nan)
                rocket_jacobian_compiled(x, pv, out)
                np.testing.assert_allclose(out, jacobian(x, p), rtol=1e-12, atol=1e-12)
                np.testing.assert_allclose(out, compiled_differences(x, pv), rtol=1e-6, atol=1e-6)
