"""Tests of the posterior's correlated-shadowing check (``localize.posterior``): its
standard error under independent residuals, and that it tells chance from shadowing."""

from __future__ import annotations

import numpy as np

from localize.posterior import _CORRELATED_Z, _correlated_shadowing


def _path(n: int = 160) -> np.ndarray:
    """Bins every 0.3 m round a 12 m × 6 m rectangle."""
    s = np.arange(n) * 0.3 % 36.0
    x = np.where(s < 12, s, np.where(s < 18, 12.0, np.where(s < 30, 30.0 - s, 0.0)))
    y = np.where(s < 12, 0.0, np.where(s < 18, s - 12, np.where(s < 30, 6.0, 36.0 - s)))
    return np.stack([x, y], axis=-1)


def _centred(res: np.ndarray, var: np.ndarray) -> np.ndarray:
    """The residuals less their fitted level (weighted mean), as the posterior's are."""
    return res - np.average(res, weights=1.0 / var)


def test_standard_error_matches_the_spread_under_independent_residuals():
    xy = _path()
    rng = np.random.default_rng(3)
    var = rng.uniform(0.1, 0.6, xy.shape[0])
    level = np.zeros(xy.shape[0], dtype=int)
    ratios, fired = [], 0
    for _ in range(200):
        res = _centred(rng.normal(0.0, np.sqrt(var)), var)
        s2, se = _correlated_shadowing(xy, res, var, level, 5.0)
        ratios.append(s2 / se)
        fired += s2 >= _CORRELATED_Z * se
    # s² is clipped at 0, so about half the draws are 0; the standard error is the
    # spread: the 90 % quantile of s²/se near a normal's 1.28 (the law is a quadratic
    # form, a little skewed to the right).
    ratios = np.array(ratios)
    assert 0.3 <= np.mean(ratios > 0) <= 0.7
    assert 0.9 <= float(np.quantile(ratios, 0.9)) <= 1.8
    assert fired <= 4  # one-sided 3σ: 0.13 % for a normal law, 0.3 in 200


def test_correlated_shadowing_is_found_and_significant():
    xy = _path()
    rng = np.random.default_rng(4)
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    field = np.linalg.cholesky(1.5 ** 2 * np.exp(-d / 5.0) + 1e-9 * np.eye(d.shape[0]))
    var = np.full(xy.shape[0], 0.25)
    level = np.zeros(xy.shape[0], dtype=int)
    found = []
    for _ in range(20):
        res = _centred(field @ rng.normal(size=d.shape[0]) + rng.normal(0.0, 0.5, d.shape[0]),
                       var)
        s2, se = _correlated_shadowing(xy, res, var, level, 5.0)
        found.append(s2 >= _CORRELATED_Z * se)
    assert np.mean(found) >= 0.9

