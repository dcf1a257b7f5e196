"""Hopf detection and the first Lyapunov coefficient on systems with closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dualspin.engine import (HopfPoint, System, continue_equilibrium, detect_hopf,
                             eigenvalues_along_branch, first_lyapunov_coefficient, refine_hopf,
                             track_eigenvalues)
from dualspin.model.classic import brusselator_hopf_b, brusselator_jacobian, lorenz_hopf_r
from systems import BAUTIN, BRUSSELATOR, LORENZ, replace_parameter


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
