"""Dryden turbulence: the spectrum, the standard's scale lengths and intensities, and the
realised gust histories against the spectrum and its variance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from dualspin.model import turbulence as tb

SIGMA, L, V = 1.5, tb.HIGH_ALTITUDE_SCALE, 328.8     # moderate-ish gusts at the apex


def test_the_spectrum_integrates_to_the_variance():
    total, _ = quad(lambda w: float(tb.dryden_psd(w, SIGMA, L, V)), 0.0, np.inf, limit=200)
    assert total == pytest.approx(SIGMA ** 2, rel=1e-8)
    assert float(tb.dryden_variance_below(np.inf, SIGMA, L, V)) == pytest.approx(SIGMA ** 2,
                                                                                  rel=1e-15)
    for w in (0.05, 0.6, 3.0, 40.0):
        part, _ = quad(lambda x: float(tb.dryden_psd(x, SIGMA, L, V)), 0.0, w, limit=200)
        assert float(tb.dryden_variance_below(w, SIGMA, L, V)) == pytest.approx(part, rel=1e-9)


def test_the_standard_s_scale_lengths_and_intensities():
    assert tb.scale_length(13_000.0) == pytest.approx(533.4)
    assert tb.scale_length(1_000.0) == pytest.approx(533.4)           # 3281 ft: above 2000 ft
    h = 500.0                                                          # ft
    assert tb.scale_length(h * tb.FEET) == pytest.approx(
        h / (0.177 + 0.000823 * h) ** 1.2 * tb.FEET)
    # At the chart's own rows, in ft/s: 3750 ft moderate 10.6, 45000 ft severe 15.1.
    assert tb.intensity(3750 * tb.FEET, "moderate") == pytest.approx(10.6 * tb.FEET)
    assert tb.intensity(45000 * tb.FEET, "severe") == pytest.approx(15.1 * tb.FEET)
    assert tb.intensity(13_000.0, 1e-3) == pytest.approx(
        np.interp(13_000 / tb.FEET, [35000, 45000], [5.0, 4.2]) * tb.FEET)
    with pytest.raises(ValueError, match="severity = 'extreme'"):
        tb.intensity(13_000.0, "extreme")
    with pytest.raises(ValueError, match="high-altitude chart covers"):
        tb.intensity(100.0, "light")


def test_a_history_is_the_seed_s_and_the_index_s_alone():
    a = tb.realise(7, 3, sigma=SIGMA, length=L, speed=V)
    b = tb.realise(7, 3, sigma=SIGMA, length=L, speed=V)
    c = tb.realise(7, 4, sigma=SIGMA, length=L, speed=V)
    for name in ("amplitude", "frequency", "phase"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.phase, c.phase)
    assert a.amplitude.shape == (2, 48)
    many = tb.realise_many(7, [9, 3, 4], sigma=SIGMA, length=L, speed=V)   # any company
    for name in ("amplitude", "frequency", "phase"):
        np.testing.assert_array_equal(getattr(many, name)[1], getattr(a, name))
        np.testing.assert_array_equal(getattr(many, name)[2], getattr(c, name))


def test_the_realised_variance_is_sigma_squared():
    """Each history carries σ² exactly (Σ a²/2); over many seeds the sample variance at
    fixed times agrees within its statistical error."""
    h = tb.realise(1, 0, sigma=SIGMA, length=L, speed=V)
    assert np.sum(h.amplitude[0] ** 2) / 2 == pytest.approx(SIGMA ** 2, rel=1e-12)
    n = 4000
    values = np.array([tb.gust_velocity(tb.realise(11, i, sigma=SIGMA, length=L, speed=V),
                                        [0.0, 3.7])[:, 1] for i in range(n)])
    # The variance of a sample variance of n near-Gaussian values is about 2σ⁴/n.
    assert np.var(values) == pytest.approx(SIGMA ** 2, abs=4 * SIGMA ** 2 * math.sqrt(2 / n))
    assert abs(np.mean(values)) < 4 * SIGMA / math.sqrt(2 * n)


def test_the_realised_spectrum_is_dryden_s_over_the_resolved_band():
    """Welch estimates averaged over 200 histories (two components each) of 400 s sampled
    at 40 Hz, then over octaves from 0.1 to 25.6 rad/s (u from 0.16 to 42): within 10 % of
    the Dryden spectrum averaged alike.  (A single Welch bin holds a few of the histories'
    lines only, hence the octaves.)"""
    fs, duration = 40.0, 400.0
    t = np.arange(0.0, duration, 1.0 / fs)
    estimates = []
    for i in range(200):
        g = tb.gust_velocity(tb.realise(5, i, sigma=SIGMA, length=L, speed=V), t)
        f, p = welch(g, fs=fs, nperseg=4096, axis=-1)
        estimates.append(p.mean(axis=0))
    omega = 2 * math.pi * f
    one_sided = np.mean(estimates, axis=0) / (2 * math.pi)      # per Hz to per rad/s
    exact = tb.dryden_psd(omega, SIGMA, L, V)
    ratios = []
    for low in 0.1 * 2.0 ** np.arange(8):
        band = (omega >= low) & (omega < 2 * low)
        ratios.append(one_sided[band].mean() / exact[band].mean())
    assert np.all(np.abs(np.array(ratios) - 1) < 0.10), np.round(ratios, 3)


@pytest.mark.parametrize("kwargs, message", [
    ({"terms": 1}, "terms = 1"), ({"u_min": 10.0, "u_max": 1.0}, "u_min = 10.0"),
    ({"sigma": -1.0}, "sigma = -1.0"), ({"speed": 0.0}, "must be > 0"),
])
def test_bad_settings_are_refused_with_the_value(kwargs, message):
    settings = {"sigma": SIGMA, "length": L, "speed": V, **kwargs}
    with pytest.raises(ValueError, match=message):
        tb.realise(0, 0, **settings)
