"""Tests of localize.uncertainty: the covariance scale, the 95 % ellipse and CEP50, and how
often they hold the truth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import CHI2_2_95, RobustSolver, cep50, ellipse95

from _lines import EXACT, line, lines_through


@pytest.mark.slow
def test_ellipse_coverage() -> None:
    rng = np.random.default_rng(20261213)
    solver = RobustSolver()
    truth = np.array([2.0, 1.0])
    hits = cep_hits = 0
    for _ in range(400):
        lines = []
        for phi, sigma in zip(rng.uniform(0, np.pi, 10), rng.uniform(0.1, 1.0, 10)):
            u = np.array([math.cos(phi), math.sin(phi)])
            nrm = np.array([-math.sin(phi), math.cos(phi)])
            p = truth + rng.uniform(-8, 8) * u + rng.normal(0.0, sigma) * nrm
            lines.append(line(p, phi, 1.0 / sigma**2))
        e = solver.solve(lines)
        d = np.array([e.x, e.y]) - truth
        hits += float(d @ np.linalg.solve(e.covariance, d)) <= CHI2_2_95
        cep_hits += math.hypot(*d) <= e.cep50_m
    print(f"95 % ellipse coverage {hits / 400:.3f}, CEP50 coverage {cep_hits / 400:.3f}")
    assert 0.92 <= hits / 400 <= 0.98
    assert 0.42 <= cep_hits / 400 <= 0.62


def test_ellipse_and_cep_formulas() -> None:
    ell = ellipse95(np.diag([4.0, 1.0]))
    assert abs(ell["a_m"] - 2.0 * math.sqrt(CHI2_2_95)) <= EXACT
    assert abs(ell["b_m"] - math.sqrt(CHI2_2_95)) <= EXACT
    assert abs(ell["angle_deg"]) <= EXACT
    assert abs(ellipse95(np.diag([1.0, 4.0]))["angle_deg"] - 90.0) <= EXACT
    rot = np.array([[1.0, 1.0], [1.0, 1.0]]) / 2 * 3 + np.eye(2) * 0.5  # axes along ±45°
    assert abs(ellipse95(rot)["angle_deg"] - 45.0) <= 1e-9
    # CEP50: σ·√(2 ln 2) for a circular law; 0.6745·σ₁ as σ₂ → 0 (the median of |N(0, σ₁²)|).
    assert abs(cep50(np.eye(2) * 4.0) - 2.0 * math.sqrt(2.0 * math.log(2.0))) <= 1e-9
    assert abs(cep50(np.diag([1.0, 1e-14])) - 0.6744897501960817) <= 1e-4
    # Monte Carlo check of an eccentric case.
    rng = np.random.default_rng(5)
    cov = np.array([[2.0, 0.6], [0.6, 0.5]])
    r = cep50(cov)
    pts = rng.multivariate_normal([0, 0], cov, size=200_000)
    assert abs(float(np.mean(np.hypot(pts[:, 0], pts[:, 1]) <= r)) - 0.5) <= 0.005
    assert cep50(np.zeros((2, 2))) == 0.0


@pytest.mark.slow
def test_covariance_is_inflated_by_the_scatter() -> None:
    """Lines that scatter 3× more than their weights claim: the reported covariance follows
    the scatter (Huber's chi-square analogue ≈ 10), so the coverage stays near 95 % (a bit
    under with 15 lines: the scale is estimated from 13 degrees of freedom); unscaled it
    would be about 30 %."""
    rng = np.random.default_rng(6)
    truth = np.array([0.0, 0.0])
    hits = 0
    for _ in range(200):
        lines = lines_through(truth, 15, rng, sigma=0.3)
        lines = [line(ln.point, ln.direction, 1.0 / 0.1**2) for ln in lines]
        e = RobustSolver().solve(lines)
        d = np.array([e.x, e.y]) - truth
        hits += float(d @ np.linalg.solve(e.covariance, d)) <= CHI2_2_95
    assert 0.85 <= hits / 200 <= 0.99
