"""Tests of studies.sim.rf: Friis power, the sinc² pattern and noisy thresholded readings."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from geometry.errors import SensingError
from geometry.sensing import (
    DEFAULT_DIRECTIONAL_GAIN_DBI,
    REFERENCE_FREQ_HZ,
    REFERENCE_PT_DBM,
    SPEED_OF_LIGHT,
    sensing_range,
)
from studies.sim.rf import (
    MIN_DISTANCE,
    antenna_gain_dbi,
    observe,
    received_power_dbm,
    wavelength,
    wrap_angle,
)

REF = dict(pt_dbm=REFERENCE_PT_DBM, freq_hz=REFERENCE_FREQ_HZ)
G8 = 10.0 ** (DEFAULT_DIRECTIONAL_GAIN_DBI / 10.0)


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# ---------------------------------------------------------------- wavelength, wrap

def test_wavelength_value_and_vectorised():
    assert wavelength(REFERENCE_FREQ_HZ) == pytest.approx(0.21413747, abs=1e-8)
    assert wavelength(REFERENCE_FREQ_HZ) == pytest.approx(SPEED_OF_LIGHT / 1.4e9, rel=1e-15)
    out = wavelength(np.array([1e9, 2e9]))
    np.testing.assert_allclose(out, [SPEED_OF_LIGHT / 1e9, SPEED_OF_LIGHT / 2e9], rtol=1e-15)


@pytest.mark.parametrize("bad", [0.0, -1e9, math.nan, math.inf])
def test_wavelength_rejects_bad_frequency(bad):
    with pytest.raises(SensingError):
        wavelength(bad)


def test_wrap_angle_range():
    a = np.linspace(-20.0, 20.0, 4001)
    w = wrap_angle(a)
    assert np.all(w >= -np.pi) and np.all(w < np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)


# ---------------------------------------------------------------- Friis

def test_omni_power_at_sensing_range_is_threshold():
    d = sensing_range()
    assert d == pytest.approx(9.58, abs=0.005)
    p = received_power_dbm([0.0, 0.0], [d, 0.0], **REF)
    assert p == pytest.approx(-30.0, abs=1e-9)


@pytest.mark.parametrize("boresight", [0.0, 1.0, -2.5])
def test_directional_power_at_directional_range_at_boresight_is_threshold(boresight):
    d = sensing_range(gain_dbi=8.0)
    assert d == pytest.approx(24.07, abs=0.005)
    rx = np.array([3.0, -1.0])
    em = rx + d * np.array([math.cos(boresight), math.sin(boresight)])
    p = received_power_dbm(rx, em, boresight=boresight, gain_dbi=8.0, **REF)
    assert p == pytest.approx(-30.0, abs=1e-9)
    # Off boresight the power is lower.
    off = received_power_dbm(rx, em, boresight=boresight + 0.05, gain_dbi=8.0, **REF)
    assert off < -30.0 - 0.5


def test_six_db_per_doubling_of_distance():
    d = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
    p = received_power_dbm(np.zeros(2), np.stack([d, np.zeros_like(d)], -1), **REF)
    np.testing.assert_allclose(-np.diff(p), 20.0 * math.log10(2.0), rtol=0, atol=1e-9)
    assert 20.0 * math.log10(2.0) == pytest.approx(6.0206, abs=1e-4)


def test_friis_independent_value_at_one_metre():
    lam = SPEED_OF_LIGHT / REFERENCE_FREQ_HZ
    expected = REFERENCE_PT_DBM + 20.0 * math.log10(lam / (4.0 * math.pi))
    assert received_power_dbm([1.0, 2.0], [1.0, 3.0], **REF) == pytest.approx(expected, abs=1e-12)
    assert expected == pytest.approx(-10.37, abs=0.005)  # λ/4π = 1.704 cm: −35.37 dB


def test_gain_uses_angle_from_receiver_to_emitter():
    # Emitter due north of the receiver: a boresight north sees the peak gain,
    # a boresight south (θ = π) sees the pattern at π.
    rx, em = np.array([0.0, 0.0]), np.array([0.0, 2.0])
    omni = received_power_dbm(rx, em, **REF)
    north = received_power_dbm(rx, em, boresight=math.pi / 2, gain_dbi=8.0, **REF)
    south = received_power_dbm(rx, em, boresight=-math.pi / 2, gain_dbi=8.0, **REF)
    assert north - omni == pytest.approx(8.0, abs=1e-9)
    assert south - omni == pytest.approx(antenna_gain_dbi(math.pi, 8.0), abs=1e-9)


def test_received_power_broadcasts():
    rx = np.zeros((5, 1, 2))
    rx[:, 0, 0] = np.arange(5.0)
    em = np.array([[10.0, 0.0], [10.0, 3.0], [-4.0, 2.0]])  # (3, 2)
    bore = np.linspace(-1.0, 1.0, 3)  # (3,)
    p = received_power_dbm(rx, em, boresight=bore, gain_dbi=8.0, **REF)
    assert p.shape == (5, 3)
    for i in range(5):
        for j in range(3):
            single = received_power_dbm(rx[i, 0], em[j], boresight=bore[j], gain_dbi=8.0, **REF)
            assert p[i, j] == pytest.approx(single, abs=1e-12)


def test_zero_distance_is_clamped_and_finite():
    p = received_power_dbm([1.0, 1.0], [1.0, 1.0], **REF)
    at_min = received_power_dbm([0.0, 0.0], [MIN_DISTANCE, 0.0], **REF)
    assert math.isfinite(p)
    assert p == pytest.approx(at_min, abs=1e-9)


def test_directional_without_boresight_is_an_error():
    with pytest.raises(SensingError):
        received_power_dbm([0.0, 0.0], [1.0, 0.0], gain_dbi=8.0, **REF)


# ---------------------------------------------------------------- pattern

def test_pattern_peak_is_gain():
    for g in (3.0, 8.0, 12.0):
        assert antenna_gain_dbi(0.0, g) == pytest.approx(g, abs=1e-9)
    theta = np.linspace(-np.pi, np.pi, 10001)
    assert np.max(antenna_gain_dbi(theta, 8.0)) == pytest.approx(8.0, abs=1e-9)
    assert np.all(antenna_gain_dbi(theta, 8.0) <= 8.0 + 1e-9)


@pytest.mark.parametrize("k", [1, 2, 3, -1, -2, 5, 9])
def test_pattern_nulls_are_minus_inf(k):
    theta = k / G8
    assert abs(theta) <= np.pi
    assert antenna_gain_dbi(theta, 8.0) == -np.inf
    # Just off the null the gain is finite (and very low).
    near = antenna_gain_dbi(theta + 1e-3, 8.0)
    assert np.isfinite(near) and near < -20.0


def test_pattern_known_value_at_half_first_null():
    # G·θ = 1/2: sinc = 2/π, so Gr = 10·log10(G·4/π²).
    expected = 10.0 * math.log10(G8 * 4.0 / math.pi**2)
    assert antenna_gain_dbi(0.5 / G8, 8.0) == pytest.approx(expected, abs=1e-9)


def test_pattern_matches_numpy_sinc_away_from_nulls():
    theta = np.linspace(-np.pi, np.pi, 2001)
    x = G8 * theta
    keep = np.abs(x - np.rint(x)) > 1e-3
    ref = 10.0 * np.log10(G8 * np.sinc(x[keep]) ** 2)
    np.testing.assert_allclose(antenna_gain_dbi(theta, 8.0)[keep], ref, rtol=0, atol=1e-9)


def test_pattern_symmetric_and_wrapped():
    theta = np.linspace(0.0, np.pi, 997)[1:-1]
    g = antenna_gain_dbi(theta, 8.0)
    finite = np.isfinite(g)
    assert finite.sum() > 900
    np.testing.assert_allclose(antenna_gain_dbi(-theta, 8.0)[finite], g[finite], rtol=0, atol=1e-9)
    np.testing.assert_allclose(antenna_gain_dbi(theta + 2 * np.pi, 8.0)[finite], g[finite],
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(antenna_gain_dbi(theta - 6 * np.pi, 8.0)[finite], g[finite],
                               rtol=0, atol=1e-9)


def test_pattern_omni_is_zero():
    theta = np.linspace(-10.0, 10.0, 101)
    g = antenna_gain_dbi(theta, 0.0)
    assert g.shape == theta.shape
    assert np.all(g == 0.0)
    assert antenna_gain_dbi(1.234, 0.0) == 0.0


@pytest.mark.parametrize("bad", [-1.0, -1e-9, math.nan, math.inf])
def test_pattern_rejects_bad_gain(bad):
    with pytest.raises(SensingError):
        antenna_gain_dbi(0.0, bad)


# ---------------------------------------------------------------- observe

def test_observe_thresholds_noise_free():
    p = np.array([-10.0, -30.0, -30.0 - 1e-9, -50.0, -np.inf, np.nan])
    out = observe(p)
    np.testing.assert_array_equal(out[:2], [-10.0, -30.0])
    assert np.all(np.isnan(out[2:]))
    out2 = observe(p, sensitivity_dbm=-60.0)
    np.testing.assert_array_equal(out2[:4], p[:4])
    assert np.all(np.isnan(out2[4:]))


def test_observe_same_seed_same_output():
    p = np.full((40, 3), -20.0)
    a = observe(p, noise_sigma_db=0.5, rng=7)
    b = observe(p, noise_sigma_db=0.5, rng=np.random.default_rng(7))
    c = observe(p, noise_sigma_db=0.5, rng=8)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c, rtol=0, atol=1e-6)


def test_observe_noise_statistics():
    p = np.full(20000, -10.0)
    out = observe(p, noise_sigma_db=0.5, rng=123)
    assert not np.any(np.isnan(out))
    # Standard errors: mean 0.5/√n ≈ 0.0035, std 0.5/√(2n) = 0.0025; tolerances are ~6–8 SE.
    assert np.mean(out - p) == pytest.approx(0.0, abs=0.02)
    assert np.std(out - p) == pytest.approx(0.5, abs=0.02)


def test_observe_threshold_applies_to_noisy_value():
    # Powers exactly at the sensitivity: about half fall below it after the noise.
    p = np.full(20000, -30.0)
    out = observe(p, noise_sigma_db=0.5, rng=5)
    frac = np.mean(np.isnan(out))
    assert frac == pytest.approx(0.5, abs=0.02)
    assert np.all(out[~np.isnan(out)] >= -30.0)
    # A power just below the sensitivity is sometimes read.
    below = observe(np.full(2000, -30.2), noise_sigma_db=0.5, rng=6)
    assert 0 < np.sum(~np.isnan(below)) < 2000


def test_observe_requires_rng_for_noise_and_valid_sigma():
    with pytest.raises(SensingError):
        observe(np.zeros(3), noise_sigma_db=0.5)
    with pytest.raises(SensingError):
        observe(np.zeros(3), noise_sigma_db=-0.5, rng=1)
    # No noise: no rng needed, input unchanged.
    np.testing.assert_array_equal(observe(np.zeros(3)), np.zeros(3))
