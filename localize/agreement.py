"""How a fix from lines and the posterior of the readings are made to agree: a fix
outside the credible region is not a fix, and the reported covariance is never smaller
than the posterior's in any direction."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely

from .estimate import Estimate
from .posterior import Posterior
from .uncertainty import summaries

__all__ = ["agree", "posterior_covariance"]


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
        reason.  A kept fix reports the covariance ``Σ + (M − Σ)₊`` (the positive part of
        the difference), ``M`` the posterior's second moment about the fix: at least the
        lines' and at least the spread of the posterior about the fix in every direction,
        so neither evidence is overstated.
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
    cov = np.asarray(estimate.covariance, dtype=float)
    diff = posterior_covariance(post, np.array([estimate.x, estimate.y])) - cov
    ev, vec = np.linalg.eigh(0.5 * (diff + diff.T))
    merged = cov + (vec * np.maximum(ev, 0.0)) @ vec.T
    ell, cep = summaries(merged)
    return replace(out, covariance=merged, ellipse95=ell, cep50_m=cep)
