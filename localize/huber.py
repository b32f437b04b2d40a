"""Huber's loss as the robust solver scales it, and its variance factor."""

from __future__ import annotations

import numpy as np

__all__ = ["huber_cost", "huber_scale"]


def huber_cost(z: np.ndarray, k: float) -> np.ndarray:
    """Σ huber(z, k) over the last axis, in cvxpy's scaling (z² inside, 2k|z| − k² beyond)."""
    a = np.abs(z)
    return np.sum(np.where(a <= k, a * a, 2.0 * k * a - k * k), axis=-1)


def huber_scale(z: np.ndarray, k: float) -> float:
    """Huber's variance factor ``h`` of the M-estimate for standardized residuals ``z``
    (p = 2 parameters).

    Notes
    -----
    ``h = K²·[Σψ(z)²/(m − 2)] / [mean ψ'(z)]²``, ``K = 1 + (2/m)·Var(ψ')/mean(ψ')²``,
    ψ the Huber score (z clipped at ±k) (Huber 1981, §7.6); 1.0 with no residual degrees
    of freedom.  For plain least squares (k → ∞) it is exactly the reduced chi-square;
    with Huber it also covers the residuals in the linear regime and includes the
    estimator's efficiency loss.  With Gaussian residuals of unit variance it is about
    1.05–1.15; with residuals c times their claimed σ it grows like c².
    """
    m = z.size
    if m <= 2:
        return 1.0
    psi = np.clip(z, -k, k)
    dpsi = (np.abs(z) <= k).astype(float)
    mu = max(float(dpsi.mean()), 1.0 / m)
    kk = 1.0 + (2.0 / m) * float(dpsi.var()) / mu**2
    return kk * kk * float(np.sum(psi * psi)) / (m - 2) / mu**2
