"""The omni edge fit: the free-space profile of an edge, peak position and distance."""

from __future__ import annotations

import math

import numpy as np

from .fitting import (
    DB10,
    accept,
    edge_bound,
    edge_builder,
    edge_frame,
    fit_least_squares,
    reject,
)
from .groups import RunGroup
from .lines import PeakFit
from .options import PeakOptions

__all__ = ["fit_omni_edge"]


def _smoothed_argmax(s: np.ndarray, y: np.ndarray, bandwidth: float) -> tuple[int, np.ndarray]:
    """Index of the maximum of a Gaussian-kernel (Nadaraya–Watson) smooth of y(s)."""
    w = np.exp(-0.5 * ((s[:, None] - s[None, :]) / bandwidth) ** 2)
    ys = (w @ y) / w.sum(axis=1)
    return int(np.argmax(ys)), ys


def _half_width(s: np.ndarray, ys: np.ndarray, i: int, drop_db: float) -> float:
    """Distance from s[i] to the nearest position where the smooth is ``drop_db`` lower
    (NaN when it never drops that far)."""
    low = ys < ys[i] - drop_db
    if not low.any():
        return math.nan
    return float(np.min(np.abs(s[low] - s[i])))


def fit_omni_edge(g: RunGroup, st: PeakOptions) -> PeakFit:
    """Fit the omni profile of an edge group; its line is perpendicular to the edge
    through the fitted foot of the emitter.

    Notes
    -----
    With ``s`` the position along the edge (the projection of the logged pose on the run
    heading through the mean pose), the parameters ``(P0, s0, d)`` of ::

        RSS(s) = P0 − 10·log10((s − s0)² + d²)

    are fitted by nonlinear least squares (Friis with the emitter at perpendicular
    distance ``d`` from the foot ``s0``; ``P0`` is a free level that absorbs the unknown
    transmit power, wavelength and peak gain).  The start is the maximum of a
    Gaussian-kernel smooth (bandwidth 0.5 m, or 5 % of the edge) and its 3 dB half-width
    (= d).  The fit needs ``min_readings`` valid readings (at least 4); with fewer the
    group gives no line: there is no censored fallback for edges, since at the
    sensitivity limit the few readings that clear it scatter over the whole flat top of
    the profile, which for omni spans metres.

    The line's direction is exact (perpendicular to the edge); its offset is the error
    of ``s0``, so ``σ_perp² = se(s0)² + floor²`` everywhere on the line
    (:meth:`localize.groups.RunGroup.floor`).  The acceptance tests are those of
    :func:`localize.fitting.accept`, the likelihood-ratio test included, with the
    expected shadowing on the readings' positions.  A fit whose foot lies beyond an end
    of the run (a profile rising to that end) gives the half-plane beyond that end
    (:func:`localize.fitting.edge_bound`).
    """
    h, u, o, xy, s_all = edge_frame(g)
    build = edge_builder(g, st, o, u, h + math.pi / 2.0, 1.0)
    bound = edge_bound(g, st, o, u, h + math.pi / 2.0, 1.0)
    lo, hi = float(s_all.min()), float(s_all.max())
    s, y = s_all[g.valid], g.rss[g.valid]
    n = int(s.size)
    if n < max(st.min_readings, 4):
        return reject(g, f"too few readings ({n})", n_readings=n)
    length = max(hi - lo, 1e-3)
    i0, ys = _smoothed_argmax(s, y, bandwidth=max(0.5, 0.05 * length))
    w = _half_width(s, ys, i0, 3.0)
    bounds = ([-np.inf, lo - 2.0 * length, 0.02],
              [np.inf, hi + 2.0 * length, 10.0 * length + 100.0])
    d0 = float(np.clip(w if math.isfinite(w) else length, 0.1, bounds[1][2]))
    x0 = np.array([ys[i0] + DB10 * math.log(d0 * d0), s[i0], d0])

    def fun(p: np.ndarray) -> np.ndarray:
        return p[0] - DB10 * np.log((s - p[1]) ** 2 + p[2] ** 2) - y

    def jac(p: np.ndarray) -> np.ndarray:
        q = (s - p[1]) ** 2 + p[2] ** 2
        return np.stack([np.ones_like(s), 2.0 * DB10 * (s - p[1]) / q,
                         -2.0 * DB10 * p[2] / q], axis=-1)

    try:
        res = fit_least_squares(fun, jac, x0, bounds, st)
    except (ValueError, np.linalg.LinAlgError):
        return reject(g, "fit failed", n_readings=n)
    return accept(g, st, res, build, n=n, n_fit=n, lo=lo, hi=hi, straight=(s, y),
                  positions=xy[g.valid], bound=bound)
