"""The paper's ordinary least squares of bearing lines, and the rows every solve uses.

Each line ``i`` (point ``(x0, y0)``, direction ``φ``) gives the row ``a_i = [−sin φ, cos φ]``
and ``b_i = −x0·sin φ + y0·cos φ`` (the paper's Eq. "lse"): ``a_i·p − b_i`` is the signed
perpendicular distance, in metres, from a position ``p`` to the line.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .estimate import Estimate, verdict
from .lines import BearingLine
from .uncertainty import summaries

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["line_rows", "paper_estimate", "paper_solve", "well_posed"]

_RANK_TOL = 1e-10  # smallest/largest eigenvalue of the normal matrix


def line_rows(lines: Sequence[BearingLine], origin: tuple[float, float] = (0.0, 0.0)
              ) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares rows of lines: ``A`` (m, 2) with rows ``[−sin φ, cos φ]`` and ``b``
    (m,) ``= a_i·(point_i − origin)``."""
    if not lines:
        return np.empty((0, 2)), np.empty(0)
    phi = np.array([float(ln.direction) for ln in lines])
    pts = np.array([[float(ln.point[0]), float(ln.point[1])] for ln in lines])
    a = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    b = np.einsum("ij,ij->i", a, pts - np.asarray(origin, dtype=float))
    return a, b


def well_posed(normal: np.ndarray) -> bool:
    """Whether a 2×2 normal matrix is safely invertible: smallest eigenvalue above 1e-10
    of the largest (the lines are not all parallel)."""
    ev = np.linalg.eigvalsh(normal)
    return bool(np.all(np.isfinite(ev)) and ev[-1] > 0 and ev[0] > _RANK_TOL * ev[-1])


def paper_solve(lines: Sequence[BearingLine]) -> tuple[float, float] | None:
    """The paper's least-squares intersection ``p = (AᵀA)⁻¹Aᵀb``.

    Parameters
    ----------
    lines
        Bearing lines (anything with ``point`` and ``direction``); weights are ignored.

    Returns
    -------
    (x, y) or None
        None with fewer than two lines or when the lines are all parallel (``AᵀA``
        singular: smallest eigenvalue below 1e-10 of the largest).
    """
    lines = list(lines)
    if len(lines) < 2:
        return None
    a, b = line_rows(lines)
    n = a.T @ a
    if not well_posed(n):
        return None
    p = np.linalg.solve(n, a.T @ b)
    return float(p[0]), float(p[1])


def paper_estimate(lines: Sequence[BearingLine], world: Map | BaseGeometry | None = None
                   ) -> Estimate:
    """:func:`paper_solve` as an :class:`Estimate`: success as the paper defines it.

    Parameters
    ----------
    lines
        Bearing lines; weights are ignored.
    world
        The map the estimate must lie in (:class:`geometry.Map`, or a shapely polygon as
        the free space), or None.

    Returns
    -------
    Estimate
        The covariance is the OLS one, ``s²(AᵀA)⁻¹`` with ``s² = Σr²/(m − 2)``, for m > 2
        lines (None for two).

    Examples
    --------
    Three lines through (2, 1):

    >>> import math
    >>> from localize import BearingLine, paper_estimate
    >>> def line(point, phi):
    ...     return BearingLine(point, phi, 1.0, math.nan, "r0", 0, "edge", "omni")
    >>> lines = [line((2.0, 0.0), math.pi / 2), line((0.0, 1.0), 0.0),
    ...          line((1.0, 0.0), math.pi / 4)]
    >>> e = paper_estimate(lines)
    >>> e.success, round(e.x, 9), round(e.y, 9), e.lines_used
    (True, 2.0, 1.0, 3)
    """
    lines = list(lines)
    m = len(lines)
    if m < 2:
        return Estimate(False, None, None, m, reason=f"{m} line(s); at least 2 needed")
    p = paper_solve(lines)
    if p is None:
        return Estimate(False, None, None, m, reason="lines are parallel")
    cov = None
    if m > 2:
        a, b = line_rows(lines)
        r = a @ np.asarray(p) - b
        cov = float(r @ r) / (m - 2) * np.linalg.inv(a.T @ a)
    ell, cep = summaries(cov)
    ok, why = verdict(world, p[0], p[1], m)
    return Estimate(ok, p[0], p[1], m, cov, ell, cep, why)
