"""How a fix from lines and the posterior of the readings are made to agree: a fix
outside the credible region is not a fix, and a kept fix's 95 % ellipse holds 95 % of
the posterior."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely

from geometry.errors import real_number

from .estimate import Estimate
from .posterior import Posterior
from .uncertainty import CHI2_2_95, summaries

__all__ = ["AGREE_TOLERANCE_M", "agree", "ellipse_scale", "posterior_covariance"]


def posterior_covariance(post: Posterior, about: np.ndarray | None = None) -> np.ndarray:
    """Second moment of the posterior position (m²) about ``about`` (its mean by default,
    then the covariance): the cells' masses, each cell counted as a uniform square
    (``h²/12`` per axis)."""
    m = post.mass
    mean = m @ post.centers if about is None else np.asarray(about, dtype=float)
    d = post.centers - mean
    cov = (d * m[:, None]).T @ d
    return cov + np.eye(2) * float(m @ (post.sizes ** 2)) / 12.0


#: How much farther than its 95 % ellipse's semi-major axis a fix may lie from the
#: credible region and still agree with it, metres.
AGREE_TOLERANCE_M = 0.25


def agree(estimate: Estimate, post: Posterior, *,
          tolerance_m: float = AGREE_TOLERANCE_M) -> Estimate:
    """``estimate`` with the posterior attached, made to agree with it.

    Parameters
    ----------
    estimate
        The lines' estimate (a fix or not).
    post
        The posterior of the same readings (:func:`localize.posterior.posterior`).
    tolerance_m
        A fix is kept while its distance to the credible region is at most its 95 %
        ellipse's semi-major axis plus this (metres, >= 0).

    Raises
    ------
    InputError
        ``agree: tolerance_m`` for a tolerance that is not a finite number >= 0.

    Returns
    -------
    Estimate
        With ``region``, ``region_area_m2`` and ``posterior`` set.  A successful fix
        stays one only when its 95 % ellipse reaches the credible region (the two
        statements of where the emitter is overlap), ``tolerance_m`` allowed; else
        ``success`` is False with the reason.  A kept fix reports the lines' covariance scaled (grown or shrunk) so
        that its 95 % ellipse about the fix holds 95 % of the posterior's mass
        (:func:`ellipse_scale`): the ellipse says what the posterior of all the readings
        says, in the shape of the lines' covariance.

    Notes
    -----
    The tolerance: the rule is there for fixes metres off (weak lines on a rising
    profile); a directional posterior resolved to millimetres put line fixes 3-48 cm off
    outside it and beyond their ellipses, fixes a user would call right
    (``docs/notes-localize.md``, "The agreement's tolerance").  Growing only (the rule
    of sessions 5-7) reported the larger of two 95 % statements, the lines' and the
    posterior's: it held the truth in 98-100 % of the protocol's fixes where either
    alone held it in about 95 % (``docs/notes-localize.md``, "The ellipse
    of a kept fix").
    """
    out = replace(estimate, region=post.region, region_area_m2=post.region_area_m2,
                  posterior=post.summary())
    if not estimate.success or estimate.x is None or estimate.covariance is None:
        return out
    reach = 0.0 if estimate.ellipse95 is None else float(estimate.ellipse95["a_m"])
    reach += real_number("agree", "tolerance_m", tolerance_m, low=0.0)
    gap = float(post.region.distance(shapely.Point(estimate.x, estimate.y)))
    if post.heard and gap > reach:
        return replace(out, success=False, reason=(
            f"the lines' fix lies {gap:.2f} m outside the 95 % credible region of the "
            "readings"))
    cov = np.asarray(estimate.covariance, dtype=float) * ellipse_scale(
        post, np.array([estimate.x, estimate.y]), np.asarray(estimate.covariance, dtype=float))
    ell, cep = summaries(cov)
    return replace(out, covariance=cov, ellipse95=ell, cep50_m=cep)


#: Points per cell side over which :func:`ellipse_scale` spreads a cell's mass.
SUBCELLS = 4


def ellipse_scale(post: Posterior, centre: np.ndarray, cov: np.ndarray,
                  level: float = 0.95, *, grow_only: bool = False) -> float:
    """The factor by which ``cov`` must be multiplied for its ``level`` ellipse about
    ``centre`` to hold ``level`` of the posterior's mass (at least 1 with
    ``grow_only``); 1 when ``cov`` is singular or the factor is not finite or positive.

    Notes
    -----
    The weighted ``level``-quantile of the Mahalanobis distances over the χ²(2)
    quantile, each cell's mass spread evenly over :data:`SUBCELLS` × :data:`SUBCELLS`
    points of it (the cell as a uniform square, as :func:`posterior_covariance` counts
    it): a directional fix's ellipse spans a few of the finest 2 cm cells, where cell
    centres alone would put the quantile a cell's width off.
    """
    try:
        inv = np.linalg.inv(0.5 * (cov + cov.T))
    except np.linalg.LinAlgError:
        return 1.0
    off = (np.arange(SUBCELLS) + 0.5) / SUBCELLS - 0.5
    ox, oy = np.meshgrid(off, off)
    grid = np.stack([ox.ravel(), oy.ravel()], axis=-1)
    d = (post.centers[:, None, :] - centre + post.sizes[:, None, None] * grid).reshape(-1, 2)
    mass = np.repeat(post.mass / grid.shape[0], grid.shape[0])
    m2 = np.einsum("ij,jk,ik->i", d, inv, d)
    order = np.argsort(m2, kind="stable")
    k = int(np.searchsorted(np.cumsum(mass[order]), level * (1.0 - 1e-12)))
    need = float(m2[order[min(k, order.size - 1)]]) / CHI2_2_95
    if not (np.isfinite(need) and need > 0.0):
        return 1.0
    return max(1.0, need) if grow_only else need
