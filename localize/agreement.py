"""How a fix from lines and the posterior of the readings are made to agree: a fix
outside the credible region is not a fix, and a kept fix's 95 % ellipse holds at least
95 % of the posterior."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely

from .estimate import Estimate
from .posterior import Posterior
from .uncertainty import CHI2_2_95, summaries

__all__ = ["agree", "ellipse_scale", "posterior_covariance"]


def posterior_covariance(post: Posterior, about: np.ndarray | None = None) -> np.ndarray:
    """Second moment of the posterior position (m²) about ``about`` (its mean by default,
    then the covariance): the cells' masses, each cell counted as a uniform square
    (``h²/12`` per axis)."""
    m = post.mass
    mean = m @ post.centers if about is None else np.asarray(about, dtype=float)
    d = post.centers - mean
    cov = (d * m[:, None]).T @ d
    return cov + np.eye(2) * float(m @ (post.sizes ** 2)) / 12.0


def agree(estimate: Estimate, post: Posterior) -> Estimate:
    """``estimate`` with the posterior attached, made to agree with it.

    Parameters
    ----------
    estimate
        The lines' estimate (a fix or not).
    post
        The posterior of the same readings (:func:`localize.posterior.posterior`).

    Returns
    -------
    Estimate
        With ``region``, ``region_area_m2`` and ``posterior`` set.  A successful fix
        stays one only when its 95 % ellipse reaches the credible region (the two
        statements of where the emitter is overlap); else ``success`` is False with the
        reason.  A kept fix reports the lines' covariance, grown (never shrunk) until its
        95 % ellipse about the fix holds 95 % of the posterior's mass
        (:func:`ellipse_scale`): the two statements then agree, and neither evidence is
        overstated.
    """
    out = replace(estimate, region=post.region, region_area_m2=post.region_area_m2,
                  posterior=post.summary())
    if not estimate.success or estimate.x is None or estimate.covariance is None:
        return out
    reach = 0.0 if estimate.ellipse95 is None else float(estimate.ellipse95["a_m"])
    gap = float(post.region.distance(shapely.Point(estimate.x, estimate.y)))
    if post.heard and gap > reach:
        return replace(out, success=False, reason=(
            f"the lines' fix lies {gap:.2f} m outside the 95 % credible region of the "
            "readings"))
    cov = np.asarray(estimate.covariance, dtype=float) * ellipse_scale(
        post, np.array([estimate.x, estimate.y]), np.asarray(estimate.covariance, dtype=float))
    ell, cep = summaries(cov)
    return replace(out, covariance=cov, ellipse95=ell, cep50_m=cep)


def ellipse_scale(post: Posterior, centre: np.ndarray, cov: np.ndarray,
                  level: float = 0.95) -> float:
    """The factor (>= 1) by which ``cov`` must grow for its ``level`` ellipse about
    ``centre`` to hold ``level`` of the posterior's mass: the weighted ``level``-quantile
    of the cells' Mahalanobis distances over the χ²(2) quantile."""
    try:
        inv = np.linalg.inv(0.5 * (cov + cov.T))
    except np.linalg.LinAlgError:
        return 1.0
    d = post.centers - centre
    m2 = np.einsum("ij,jk,ik->i", d, inv, d)
    order = np.argsort(m2, kind="stable")
    k = int(np.searchsorted(np.cumsum(post.mass[order]), level * (1.0 - 1e-12)))
    need = float(m2[order[min(k, order.size - 1)]]) / CHI2_2_95
    return max(1.0, need) if np.isfinite(need) else 1.0
