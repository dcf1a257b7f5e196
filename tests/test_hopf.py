"""Hopf detection and the first Lyapunov coefficient on systems with closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dualspin.engine import (HopfError, HopfPoint, System, continue_equilibrium, detect_hopf,
                             eigenvalues_along_branch, first_lyapunov_coefficient, refine_hopf,
                             track_eigenvalues)
from dualspin.model.classic import brusselator_hopf_b, brusselator_jacobian, lorenz_hopf_r
from isolated import outcomes
from systems import (BAUTIN, BRUSSELATOR, LORENZ, SHEAR, SLAVED, SLAVED_PARAMETERS, linear_change,
                     replace_parameter, rotation, shear_l1, slaved_l1)


# A stable node: no complex pair at all.
NODE = System(lambda x, p: -np.asarray(x, float), lambda x, p: -np.eye(2), replace_parameter,
              ("x", "y"))


def _oscillator(x, y, c, w, s):
    """ż = (c + iw) z + s z|z|² in Cartesian form, with its Jacobian."""
    g = c + s * (x * x + y * y)
    f = np.stack([g * x - w * y, g * y + w * x], axis=-1)
    J = np.array([[g + 2 * s * x * x, -w + 2 * s * x * y],
                  [w + 2 * s * x * y, g + 2 * s * y * y]])
    return f, J


# Two decoupled oscillators whose pairs cross the imaginary axis 0.05 apart, with their
# frequencies crossing in between (μ = 1.01): pair A (Re = μ − 1, ω = 1 + μ, cubic −1)
# moves to the right half-plane at μ = 1, pair B (Re = 1.05 − μ, ω = 3.02 − μ, cubic +1)
# to the left at μ = 1.05.  The largest real part stays positive over [0.9, 1.2], so a
# test on max Re λ sees nothing; only following each pair finds both crossings.
def _two_pairs_rhs(x, p):
    fa, _ = _oscillator(x[0], x[1], p["mu"] - 1.0, 1.0 + p["mu"], -1.0)
    fb, _ = _oscillator(x[2], x[3], 1.05 - p["mu"], 3.02 - p["mu"], +1.0)
    return np.concatenate([fa, fb])


def _two_pairs_jac(x, p):
    J = np.zeros((4, 4))
    J[:2, :2] = _oscillator(x[0], x[1], p["mu"] - 1.0, 1.0 + p["mu"], -1.0)[1]
    J[2:, 2:] = _oscillator(x[2], x[3], 1.05 - p["mu"], 3.02 - p["mu"], +1.0)[1]
    return J


TWO_PAIRS = System(_two_pairs_rhs, _two_pairs_jac, replace_parameter, ("x1", "y1", "x2", "y2"))


def test_lorenz_hopf_point_frequency_and_subcriticality():
    """r_H = σ(σ+b+3)/(σ−b−1); at λ = iω the characteristic polynomial
    λ³ + (σ+b+1)λ² + b(σ+r)λ + 2bσ(r−1) gives ω² = b(σ + r_H) = 2bσ(σ+1)/(σ−b−1)."""
    sigma, b = 10.0, 8.0 / 3.0
    p = {"sigma": sigma, "r": 20.0, "b": b}
    x0 = [math.sqrt(b * 19.0), math.sqrt(b * 19.0), 19.0]
    hopfs = detect_hopf(LORENZ, p, "r", np.linspace(20.0, 30.0, 41), x0)
    assert len(hopfs) == 1
    h = hopfs[0]
    assert isinstance(h, HopfPoint) and h.parameter == "r"
    r_h = lorenz_hopf_r(sigma, b)
    assert h.value == pytest.approx(r_h, rel=1e-9)
    assert h.omega == pytest.approx(math.sqrt(2 * b * sigma * (sigma + 1) / (sigma - b - 1)),
                                    rel=1e-9)
    assert h.period == pytest.approx(2 * math.pi / h.omega)
    np.testing.assert_allclose(h.state, [math.sqrt(b * (r_h - 1))] * 2 + [r_h - 1], rtol=1e-10)
    assert h.crossing_speed > 0  # C+ loses stability as r increases
    assert h.l1 > 0 and h.criticality == "subcritical"


@pytest.mark.parametrize("a", [1.0, 2.0])
def test_brusselator_hopf_point_and_closed_form_lyapunov_coefficient(a):
    """Brusselator at b_H = 1 + a²: ω = a, d Re λ/db = 1/2 (Re λ = tr J / 2 = (b − 1 − a²)/2).

    Closed form of l1 (derived by hand from Kuznetsov's formula): with u = x − a,
    v = y − b/a the nonlinearity is (b/a·u² + 2a uv + u²v)·(1, −1), so
    B(ξ,η) = [2(b/a)ξ₁η₁ + 2a(ξ₁η₂ + ξ₂η₁)]e, C(ξ,η,ζ) = 2(ξ₁η₁ζ₂ + ξ₁η₂ζ₁ + ξ₂η₁ζ₁)e,
    e = (1, −1).  With q = (1, −1 + i/a), p = ((1 + ia)/2, ia/2) (Aᵀp = −iap, ⟨p,q⟩ = 1,
    ⟨p,e⟩ = 1/2): Re⟨p,C(q,q,q̄)⟩ = −3, −2⟨p,B(q,A⁻¹B(q,q̄))⟩ = 4(a²−1)/a²,
    Re⟨p,B(q̄,(2iaI−A)⁻¹B(q,q))⟩ = 2(1−a²)/a², total −(a²+2)/a²; dividing by 2ω and by
    ‖q‖² = (2a²+1)/a² (the normalisation ⟨q,q⟩ = 1): l1 = −(a²+2) / (2a(2a²+1)).
    """
    b_h = brusselator_hopf_b(a)
    hopfs = detect_hopf(BRUSSELATOR, {"a": a, "b": 0.5}, "b", np.linspace(0.5, b_h + 1.0, 31),
                        [a, 0.5 / a])
    assert len(hopfs) == 1
    h = hopfs[0]
    assert h.value == pytest.approx(b_h, abs=1e-9)
    assert h.omega == pytest.approx(a, rel=1e-9)
    assert h.crossing_speed == pytest.approx(0.5, rel=1e-6)
    np.testing.assert_allclose(h.state, [a, b_h / a], rtol=1e-12)
    assert h.l1 == pytest.approx(-(a * a + 2) / (2 * a * (2 * a * a + 1)), rel=1e-8)
    assert h.criticality == "supercritical"
    assert h.l1_error < 1e-6 * abs(h.l1)


def test_eigenvector_normalisation():
    a = 2.0
    p = {"a": a, "b": brusselator_hopf_b(a)}
    x = np.array([a, p["b"] / a])
    l1, omega, q = first_lyapunov_coefficient(BRUSSELATOR, p, x)
    A = brusselator_jacobian(x, p)
    np.testing.assert_allclose(A @ q, 1j * omega * q, atol=1e-12)
    assert np.vdot(q, q).real == pytest.approx(1.0)
    assert abs(q.real @ q.imag) < 1e-12 and np.linalg.norm(q.real) >= np.linalg.norm(q.imag)
    assert l1 == pytest.approx(-1.0 / 6.0, rel=1e-8)


def test_bautin_normal_form_has_l1_equal_two():
    """ż = (μ + i)z + z|z|² − z|z|⁴ in x = Re z, y = Im z.  With q = (1, −i)/√2, x = 2 Re(wq)
    gives z = √2 w and ẇ = (μ + i)w + 2w|w|² + …, so c1 = 2 and l1 = Re c1/ω = 2."""
    h = refine_hopf(BAUTIN, {"mu": -0.1}, "mu", (-0.1, 0.1), [0.0, 0.0])
    assert h.value == pytest.approx(0.0, abs=1e-12)
    assert h.omega == pytest.approx(1.0, rel=1e-12)
    assert h.crossing_speed == pytest.approx(1.0, rel=1e-8)
    assert h.l1 == pytest.approx(2.0, rel=1e-6)
    assert abs(h.l1 - 2.0) <= 10 * h.l1_error  # the error estimate is of the right size
    assert h.criticality == "subcritical"
    # Leading-order cycle: r² ≈ −μ, so each component has amplitude sqrt(−μ).
    np.testing.assert_allclose(h.predicted_amplitude(-0.01), [0.1, 0.1], rtol=1e-6)
    assert np.all(np.isnan(h.predicted_amplitude(0.01)))


def test_two_pairs_crossing_close_together_are_told_apart():
    hopfs = detect_hopf(TWO_PAIRS, {"mu": 0.9}, "mu", np.linspace(0.9, 1.2, 31), np.zeros(4))
    assert [round(h.value, 9) for h in hopfs] == [1.0, 1.05]
    a, b = hopfs
    assert a.omega == pytest.approx(2.0) and b.omega == pytest.approx(1.97)
    assert a.crossing_speed == pytest.approx(1.0) and b.crossing_speed == pytest.approx(-1.0)
    # ż = λz + s z|z|² has l1 = 2s/ω in the normalisation ⟨q, q⟩ = 1 (see the Bautin test).
    assert a.l1 == pytest.approx(-2.0 / 2.0, rel=1e-6) and a.criticality == "supercritical"
    assert b.l1 == pytest.approx(2.0 / 1.97, rel=1e-6) and b.criticality == "subcritical"
    # The eigenvectors live in the right blocks.
    assert np.linalg.norm(a.eigenvector[2:]) < 1e-12 and np.linalg.norm(b.eigenvector[:2]) < 1e-12


def test_tracking_keeps_pairs_through_a_frequency_crossing():
    mu = np.linspace(0.9, 1.2, 31)
    branch = continue_equilibrium(TWO_PAIRS, {"mu": 0.9}, "mu", mu, np.zeros(4))
    raw = eigenvalues_along_branch(TWO_PAIRS, branch, {"mu": 0.9})
    ev = track_eigenvalues(raw)
    lam_a = (mu - 1) + 1j * (1 + mu)
    col = int(np.argmin(np.abs(ev[0] - lam_a[0])))
    np.testing.assert_allclose(ev[:, col], lam_a, atol=1e-12)
    # Ordered by frequency alone, the column would jump to the other pair after μ = 1.01.
    assert np.max(np.abs(raw[:, col] - lam_a)) > 0.1


def test_refine_rejects_brackets_without_or_with_several_crossings():
    with pytest.raises(ValueError, match="no complex pair"):
        refine_hopf(BRUSSELATOR, {"a": 1.0, "b": 0.5}, "b", (0.5, 1.5), [1.0, 0.5])
    with pytest.raises(ValueError, match="2 sign changes"):
        refine_hopf(TWO_PAIRS, {"mu": 0.9}, "mu", (0.9, 1.2), np.zeros(4))
    with pytest.raises(ValueError, match="bracket"):
        refine_hopf(BRUSSELATOR, {"a": 1.0, "b": 0.5}, "b", (1.0, 1.0), [1.0, 0.5])


def test_lyapunov_needs_a_complex_pair():
    with pytest.raises(ValueError, match="no complex pair"):
        first_lyapunov_coefficient(NODE, {}, [0.0, 0.0])


# Hopf points exactly on a grid value: b_H = 1 + a² is exact for a = 1, 1.5 (2, 3.25),
# μ_H = 0 for the Bautin normal form.  First, interior and last grid value, both directions.
def _grids(h, d):
    return {"first": [h, h + d, h + 2 * d], "interior": [h - d, h, h + d],
            "last": [h - 2 * d, h - d, h]}


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_a_hopf_point_on_a_grid_value_is_found_once(direction):
    for where in ("first", "interior", "last"):
        for a in (1.0, 1.5):
            b_h = brusselator_hopf_b(a)
            values = _grids(b_h, 0.5 * direction)[where]
            hopfs = detect_hopf(BRUSSELATOR, {"a": a, "b": values[0]}, "b", values,
                                [a, values[0] / a])
            assert len(hopfs) == 1, (a, values, [h.value for h in hopfs])
            h = hopfs[0]
            assert h.value == b_h
            assert h.omega == pytest.approx(a, rel=1e-12)
            assert h.crossing_speed == pytest.approx(0.5, rel=1e-6)
            assert h.l1 == pytest.approx(-(a * a + 2) / (2 * a * (2 * a * a + 1)), rel=1e-8)
        values = _grids(0.0, 0.05 * direction)[where]
        hopfs = detect_hopf(BAUTIN, {"mu": values[0]}, "mu", values, [0.0, 0.0])
        assert [h.value for h in hopfs] == [0.0], (values, [h.value for h in hopfs])
        assert hopfs[0].crossing_speed == pytest.approx(1.0, rel=1e-8)
        assert hopfs[0].l1 == pytest.approx(2.0, rel=1e-6)


def test_non_finite_values_are_refused_by_the_hopf_detection():
    """inf once made the detection loop forever: run in a subprocess with a time limit."""
    res = outcomes("""
        import math
        from dualspin.engine import detect_hopf
        from systems import BRUSSELATOR
        GRIDS = {"inf last": [1.0, 2.5, math.inf], "nan inner": [1.0, math.nan, 3.0],
                 "-inf first": [-math.inf, 1.0, 3.0]}
        CASES = {label: (lambda v=v: detect_hopf(BRUSSELATOR, {"a": 1.0, "b": 1.0}, "b", v,
                                                 [1.0, 1.0]))
                 for label, v in GRIDS.items()}
    """)
    expected = {"inf last": "values[2] = inf", "nan inner": "values[1] = nan",
                "-inf first": "values[0] = -inf"}
    for label, text in expected.items():
        kind, message = res[label]
        assert kind == "ValueError" and text in message and "monotone" not in message, \
            (label, kind, message)


def test_non_finite_parameters_are_named_by_the_hopf_analysis():
    nan = math.nan
    with pytest.raises(ValueError, match="parameter 'a' = nan"):
        detect_hopf(BRUSSELATOR, {"a": nan, "b": 1.0}, "b", [1.0, 3.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="parameter 'b' = nan"):
        first_lyapunov_coefficient(BRUSSELATOR, {"a": 1.0, "b": nan}, [1.0, 2.0])
    with pytest.raises(ValueError, match="eigenvalue = \\(nan"):
        first_lyapunov_coefficient(BRUSSELATOR, {"a": 1.0, "b": 2.0}, [1.0, 2.0],
                                   eigenvalue=complex(nan, 1.0))
    with pytest.raises(ValueError, match="eigenvalues\\[1, 0\\] = \\(nan"):
        track_eigenvalues(np.array([[1j, -1j], [complex(nan, 1.0), -1j]]))
    with pytest.raises(ValueError, match="fd_step = nan"):
        detect_hopf(BRUSSELATOR, {"a": 1.0, "b": 1.0}, "b", [1.0, 1.5], [1.0, 1.0], fd_step=nan)


# Systems with l1 in closed form, in the normalisation ⟨q, q⟩ = 1, ⟨p, q⟩ = 1 (see
# tests/systems.py): the Brusselator, the Bautin normal form, a stable mode slaved to the
# oscillation (B and the A⁻¹ term non-zero; polynomial or not) in three linear
# coordinate systems, and a non-normal linear part in two orientations, down to ω = 1e-4.
_T1 = np.array([[1.0, 0.4, -0.2], [0.3, 0.8, 0.5], [-0.6, 0.1, 1.2]])
_T2 = np.array([[3.0, 2.9, 0.0], [0.1, 0.2, 0.7], [1.0, -1.0, 0.05]])
_Q_SLAVED = np.array([1.0, -1j, 0.0]) / math.sqrt(2.0)


def _closed_form_cases():
    for a in (0.5, 1.0, 2.0, 3.0):
        yield (f"Brusselator a = {a}", BRUSSELATOR, {"a": a, "b": 0.5}, "b",
               (0.5, brusselator_hopf_b(a) + 1.0), [a, 0.5 / a],
               -(a * a + 2) / (2 * a * (2 * a * a + 1)))
    yield "Bautin normal form", BAUTIN, {"mu": -0.1}, "mu", (-0.1, 0.1), [0.0, 0.0], 2.0
    for label, T in (("I", np.eye(3)), ("T1", _T1), ("T2", _T2)):
        for c5 in (0.0, 0.7):
            p = dict(SLAVED_PARAMETERS, c5=c5, mu=-0.2)
            exact = slaved_l1(p) / np.linalg.norm(T @ _Q_SLAVED) ** 2
            yield (f"slaved mode, x = {label} v, c5 = {c5}", linear_change(SLAVED, T), p, "mu",
                   (-0.2, 0.3), np.zeros(3), exact)
    for omega in (1.0, 0.5, 1e-2, 1e-4):
        for angle in (0.0, 0.3):
            p = {"mu": -0.1, "omega": omega, "c": 1.0}
            yield (f"shear, ω = {omega}, rotated {angle}", linear_change(SHEAR, rotation(angle)),
                   p, "mu", (-0.1, 0.1), np.zeros(2), shear_l1(p))


def test_l1_error_bounds_the_actual_error_and_is_not_absurd():
    """|l1 − exact| ≤ l1_error ≤ 1e3·|l1 − exact| + 1e-9·|exact| on every closed-form case."""
    problems = []
    for label, system, p, name, bracket, x0, exact in _closed_form_cases():
        h = refine_hopf(system, p, name, bracket, x0)
        actual = abs(h.l1 - exact)
        if not actual <= h.l1_error <= 1e3 * actual + 1e-9 * abs(exact):
            problems.append(f"{label}: l1 = {h.l1!r}, exact {exact!r}, error {actual:.2e}, "
                            f"estimate {h.l1_error:.2e}")
    assert not problems, "\n".join(problems)


# Two oscillators ż_k = (μ + iω_k) z_k + s_k z_k|z_k|² with ω_1 = 1: both pairs cross at μ = 0.
def _double_rhs(x, p):
    fa, _ = _oscillator(x[..., 0], x[..., 1], p["mu"], 1.0, -1.0)
    fb, _ = _oscillator(x[..., 2], x[..., 3], p["mu"], p["omega2"], 0.5)
    return np.concatenate([fa, fb], axis=-1)


def _double_jac(x, p):
    J = np.zeros((4, 4))
    J[:2, :2] = _oscillator(x[0], x[1], p["mu"], 1.0, -1.0)[1]
    J[2:, 2:] = _oscillator(x[2], x[3], p["mu"], p["omega2"], 0.5)[1]
    return J


DOUBLE = System(_double_rhs, _double_jac, replace_parameter, ("x1", "y1", "x2", "y2"))


@pytest.mark.parametrize("case, reason", [
    ("bautin", "Bautin"), ("bautin T1", "Bautin"), ("zero-Hopf", "fold–Hopf"),
    ("Bogdanov-Takens", "Bogdanov–Takens"), ("double Hopf", "double Hopf point"),
    ("1:2", "1:2 resonance"), ("1:1", "1:1 resonance")])
def test_degenerate_hopf_points_are_refused_with_the_reason(case, reason):
    """Before, these returned l1 as if it were meaningful (1.5e14 'subcritical' next to a
    zero eigenvalue, 1e7 'subcritical' at an unresolved ω, one l1 per pair at a double Hopf
    point) or a 'degenerate' label."""
    bautin = dict(SLAVED_PARAMETERS, c3=-0.495, mu=-0.2)  # c3 + αβ/κ = 0: l1 = 0
    calls = {
        "bautin": lambda: refine_hopf(SLAVED, bautin, "mu", (-0.2, 0.3), np.zeros(3)),
        "bautin T1": lambda: refine_hopf(linear_change(SLAVED, _T1), bautin, "mu", (-0.2, 0.3),
                                         np.zeros(3)),
        "zero-Hopf": lambda: refine_hopf(SLAVED, dict(SLAVED_PARAMETERS, kappa=1e-14, mu=-0.2),
                                         "mu", (-0.2, 0.3), np.zeros(3)),
        # ω = 5e-8 against a shear of 1: known to about 1e-9, a double zero eigenvalue.
        "Bogdanov-Takens": lambda: refine_hopf(
            linear_change(SHEAR, rotation(0.3)), {"mu": -0.1, "omega": 5e-8, "c": 1.0}, "mu",
            (-0.1, 0.1), np.zeros(2)),
        "double Hopf": lambda: detect_hopf(DOUBLE, {"mu": -0.1, "omega2": 1.7}, "mu",
                                           [-0.1, 0.05, 0.2], np.zeros(4)),
        "1:2": lambda: detect_hopf(DOUBLE, {"mu": -0.1, "omega2": 2.0 + 1e-12}, "mu",
                                   [-0.1, 0.05, 0.2], np.zeros(4)),
        "1:1": lambda: detect_hopf(DOUBLE, {"mu": -0.1, "omega2": 1.0 + 1e-12}, "mu",
                                   [-0.1, 0.05, 0.2], np.zeros(4)),
    }
    with pytest.raises(HopfError, match=reason):
        calls[case]()


def test_a_slow_but_resolved_frequency_is_not_degenerate():
    """ω = 1e-6 against a shear of 1 is resolved (to about 1e-10): l1 = c/(2ω(1 + ω²))."""
    p = {"mu": -0.1, "omega": 1e-6, "c": 1.0}
    h = refine_hopf(linear_change(SHEAR, rotation(0.3)), p, "mu", (-0.1, 0.1), np.zeros(2))
    assert h.criticality == "subcritical"
    assert abs(h.l1 - shear_l1(p)) <= h.l1_error < 1e-3 * h.l1
