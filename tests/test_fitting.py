"""Tests of localize.fitting: what the fits share, the censored turn fallback and the
expected-shadowing covariance."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from localize import PeakOptions, fit_peaks
from studies.sim.rf import received_power_dbm
from studies.sim.channel import ShadowingField

from _profiles import along, angle_diff, edge_log, turn_log


def test_few_readings_omni_no_line_turn_censored_midpoint() -> None:
    # Omni: only readings within about ±0.25 m of the foot clear a high sensitivity; too
    # few to fit, and no fallback for edges (see localize.omni_edge.fit_omni_edge).
    foot, d = 6.03, 3.0
    edge = float(received_power_dbm([foot + 0.25, 0.0], [foot, d], pt_dbm=25.0, freq_hz=1.4e9))
    log, runs = edge_log((0, 0), (10, 0), (foot, d), sensitivity=edge)
    (fit,) = fit_peaks(log, runs)
    assert 1 <= fit.n_readings < 8 and fit.line is None
    assert fit.reason.startswith("too few readings")
    # Turn at the sensing limit: one reading clears the sensitivity; the line goes along it
    # with twice the uniform-law error of one 5° step.
    bearing = math.radians(-45.0)
    emitter = (22.0 * math.cos(bearing), 22.0 * math.sin(bearing))
    log, runs = turn_log((0.0, 0.0), 0.0, math.radians(90.0), emitter)
    (fit,) = fit_peaks(log, runs)
    assert fit.n_readings == 1 and fit.reason.startswith("ok: midpoint")
    assert angle_diff(fit.line.direction, bearing) <= 1e-9
    assert abs(fit.peak_se - 2.0 * math.radians(5.0) / math.sqrt(12.0)) <= 1e-9


def _shadowed_peak_z(shadowing_prior: float, n_fields: int = 120) -> np.ndarray:
    """(peak − foot)/peak_se of omni edge fits under fields of 1.5 dB, 5 m shadowing."""
    log, runs = edge_log((0, 0), (12, 0), (6.0, 4.0))
    xy = np.stack([log.x, log.y], axis=-1)
    opts = PeakOptions(shadowing_db=shadowing_prior, shadowing_corr_m=5.0)
    z = []
    for k in range(n_fields):
        field = ShadowingField(1.5, 5.0, np.random.default_rng([11, k]))
        white = np.random.default_rng([12, k]).normal(0.0, 0.5, log.rss.size)
        noisy = dataclasses.replace(log, rss=log.rss + field(xy) + white)
        (fit,) = fit_peaks(noisy, runs, opts)
        if fit.line is not None:
            z.append((along(fit.line) - 6.0) / fit.peak_se)
    return np.asarray(z)


@pytest.mark.slow
def test_shadowing_prior_makes_peak_errors_match_their_standard_errors() -> None:
    # A smooth field tilts the profile and moves the peak while the residuals stay
    # white: the residual-based standard error is several times too small.  With the
    # field's covariance in the fit, the standardized errors have about unit spread.
    plain = _shadowed_peak_z(0.0)
    aware = _shadowed_peak_z(1.5)
    assert plain.size >= 100 and aware.size >= 100
    assert float(np.std(plain)) > 2.0
    assert 0.75 <= float(np.std(aware)) <= 1.3


def test_shadowing_prior_widens_edge_fits_only() -> None:
    log, runs = edge_log((0, 0), (10, 0), (4.0, 3.0), noise=0.5,
                         rng=np.random.default_rng(4))
    (a,) = fit_peaks(log, runs)
    (b,) = fit_peaks(log, runs, PeakOptions(shadowing_db=1.0))
    assert a.peak == b.peak  # the estimate itself is unchanged
    assert b.peak_se > a.peak_se
    # A turn reads at one position: the field is a common offset, absorbed by the level.
    tlog, truns = turn_log((0, 0), 1.0, math.radians(120), (5.0, 2.0), noise=0.5,
                           rng=np.random.default_rng(5))
    (ta,) = fit_peaks(tlog, truns)
    (tb,) = fit_peaks(tlog, truns, PeakOptions(shadowing_db=1.0))
    assert ta.peak_se == tb.peak_se
