"""The uncertainty of an estimate: the covariance scale from the residuals, the 95 %
error ellipse and the circular error probable."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .huber import huber_scale

__all__ = ["CHI2_2_95", "SCALE_PRIOR_DOF", "cep50", "ellipse95", "scale_factor", "summaries"]

#: 95 % quantile of the chi-square law with 2 degrees of freedom, ``−2·ln(0.05)``.
CHI2_2_95 = -2.0 * math.log(0.05)

#: Pseudo degrees of freedom of the prior that the lines' claimed σ are right.
SCALE_PRIOR_DOF = 4.0

_CEP_NODES = (np.arange(128) + 0.5) * (0.5 * math.pi / 128)


def ellipse95(cov: np.ndarray) -> dict[str, float]:
    """The 95 % error ellipse of a 2×2 covariance: ``{"a_m", "b_m", "angle_deg"}``
    (semi-major, semi-minor axis in metres; major-axis direction from +x in (−90, 90]).

    Notes
    -----
    The semi-axes are ``√(5.991·λ)`` for the eigenvalues λ of the covariance (5.991 =
    :data:`CHI2_2_95`, the 95 % quantile of χ²(2)).

    Examples
    --------
    >>> import numpy as np
    >>> from localize.solve import ellipse95
    >>> {k: round(v, 3) for k, v in ellipse95(np.diag([1.0, 4.0])).items()}
    {'a_m': 4.895, 'b_m': 2.448, 'angle_deg': 90.0}
    """
    c = 0.5 * (np.asarray(cov, dtype=float) + np.asarray(cov, dtype=float).T)
    ev, vec = np.linalg.eigh(c)
    ev = np.maximum(ev, 0.0)
    v = vec[:, 1]
    ang = math.degrees(math.atan2(v[1], v[0]))
    if ang <= -90.0:
        ang += 180.0
    elif ang > 90.0:
        ang -= 180.0
    return {"a_m": float(math.sqrt(CHI2_2_95 * ev[1])),
            "b_m": float(math.sqrt(CHI2_2_95 * ev[0])), "angle_deg": float(ang)}


def cep50(cov: np.ndarray) -> float:
    """Exact circular error probable (50 %) of a zero-mean bivariate Gaussian, metres.

    Notes
    -----
    The radius of the circle about the estimate that holds the truth with probability
    1/2.  With σ₁ ≥ σ₂ the axis standard deviations, ``P(R ≤ r) = 1 −
    E_θ[exp(−r²/(2(σ₁²cos²θ + σ₂²sin²θ)))]`` for θ uniform (polar coordinates of the
    standard normal), integrated by the midpoint rule (128 nodes, spectrally accurate for
    this smooth periodic integrand) and solved for 1/2 by Brent's method.

    Examples
    --------
    >>> import numpy as np
    >>> from localize.solve import cep50
    >>> round(cep50(np.eye(2)), 4)  # σ·√(2 ln 2) for a circular law
    1.1774
    """
    c = 0.5 * (np.asarray(cov, dtype=float) + np.asarray(cov, dtype=float).T)
    ev = np.maximum(np.linalg.eigvalsh(c), 0.0)
    s1 = math.sqrt(ev[1])
    if s1 == 0.0:
        return 0.0
    g = ev[1] * np.cos(_CEP_NODES) ** 2 + ev[0] * np.sin(_CEP_NODES) ** 2
    g = np.maximum(g, 1e-300)

    def f(r: float) -> float:
        return 0.5 - float(np.mean(np.exp(-r * r / (2.0 * g))))

    # CEP50 lies between 0.6745·σ₁ (σ₂ = 0) and 1.1774·σ₁ (σ₂ = σ₁).
    return float(brentq(f, 0.6744 * s1, 1.1775 * s1, xtol=1e-12 * s1, rtol=1e-12))


def summaries(cov: np.ndarray | None) -> tuple[dict[str, float] | None, float | None]:
    """The 95 % ellipse and CEP50 of a covariance; (None, None) when there is none or it
    is not finite."""
    if cov is None or not np.all(np.isfinite(cov)):
        return None, None
    return ellipse95(cov), cep50(cov)


def scale_factor(z: np.ndarray, k: float) -> float:
    """The factor on ``(AᵀWA)⁻¹`` that makes the robust solver's covariance.

    Notes
    -----
    With ``h`` Huber's robust analogue of the reduced chi-square
    (:func:`localize.huber.huber_scale`) of the standardized residuals ``z`` of the
    ``m`` lines used: when the lines scatter more than their weights claim (``h ≥ 1``)
    the covariance follows the scatter, factor ``h``; when they agree better, ``h`` is
    pooled with the claim ``h = 1`` worth :data:`SCALE_PRIOR_DOF` (4) residuals,
    ``(ν₀ + (m − 2)·h)/(ν₀ + m − 2)``: a few lines agreeing by chance do not shrink the
    ellipse much, many do.  With two lines (no residual degrees of freedom) the factor
    is 1.
    """
    dof = max(int(z.size) - 2, 0)
    if dof == 0:
        return 1.0
    h = huber_scale(z, k)
    if h >= 1.0:
        return h
    return (SCALE_PRIOR_DOF + dof * h) / (SCALE_PRIOR_DOF + dof)
