"""The paper study's statistics: the logistic regression of success on power and
frequency, on known effects and on degenerate samples."""

from __future__ import annotations

import numpy as np

from studies.paper import TrialRow
from studies.paper.stats import fit_logit


def _rows(success, pt, f_hz, sensing="omni"):
    return [TrialRow("s", sensing, "tri,tri,tri,tri", "de+casadi", "robust", j, 0.0, 0.0,
                     float(p), float(f), bool(s), 0.0 if s else None, 0.0 if s else None,
                     0.5 if s else None) for j, (s, p, f) in enumerate(zip(success, pt, f_hz))]


def test_logit_recovers_known_effects():
    rng = np.random.default_rng(5)
    n = 4000
    pt = rng.uniform(20, 30, n)
    f_ghz = rng.uniform(0.4, 2.4, n)
    z = 0.5 + 0.15 * (pt - 25) - 1.3 * (f_ghz - 1.4)
    success = rng.uniform(size=n) < 1 / (1 + np.exp(-z))
    fit = fit_logit(_rows(success, pt, f_ghz * 1e9), "omni", "de+casadi", "robust")
    assert fit.estimable and fit.n == n
    assert abs(fit.coef["pt_dbm"] - 0.15) <= 4 * fit.se["pt_dbm"]
    assert abs(fit.coef["f_ghz"] + 1.3) <= 4 * fit.se["f_ghz"]
    assert fit.p["pt_dbm"] < 1e-6 and fit.p["f_ghz"] < 1e-6


def test_logit_degenerate_samples_are_not_estimable():
    pt = np.linspace(20, 30, 40)
    f = np.linspace(0.4e9, 2.4e9, 40)
    every = fit_logit(_rows([True] * 40, pt, f), "omni", "de+casadi", "robust")
    assert not every.estimable and "all 40 trials succeeded" in every.reason
    split = fit_logit(_rows(pt > 25, pt, f), "omni", "de+casadi", "robust")
    assert not split.estimable and split.reason
    assert fit_logit(_rows([True, False], pt[:2], f[:2]), "omni", "de+casadi",
                     "robust").reason == "only 2 trials"
