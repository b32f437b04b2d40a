"""Range lines: how far the emitter is from an edge, from the edge fits' distance
parameter, and on which side of an omni edge the log's levels put it."""

from __future__ import annotations

import math

import numpy as np

from .angles import wrap_angle
from .fitting import DB10
from .groups import is_omni
from .lines import BearingLine, PeakFit
from .logs import RssLog

__all__ = ["SIDE_LEVEL_MARGIN", "OmniLevels", "range_line"]

#: Misfit margin (in units of the nominal noise variance) by which the RSS levels must
#: favour one side of an edge for a range line to be placed there without the solver.
SIDE_LEVEL_MARGIN = 25.0


class OmniLevels:
    """The omni readings of a log, to tell which side of an edge an emitter is on.

    For a candidate emitter position E, free-space path loss predicts every omni reading
    up to one common level: ``RSS_i = P − 20·log10|E − p_i|``.  The misfit of E is the
    sum over all omni readings (all robots) of the truncated squared residual
    ``min(r_i², (3σ)²)/σ²`` with ``P`` the median offset; the two mirror candidates of a
    range line differ most at the readings far from the edge (the rest of the patrol,
    the other robots).
    """

    def __init__(self, log: RssLog, noise_db: float) -> None:
        rss = np.asarray(log.rss, dtype=float)
        omni = np.asarray(log.antenna).astype(str) == "omni"  # as is_omni, vectorised
        m = omni & np.isfinite(rss)
        self.x = np.asarray(log.x, dtype=float)[m]
        self.y = np.asarray(log.y, dtype=float)[m]
        self.rss = rss[m]
        self.noise = max(float(noise_db), 1e-3)

    def misfit(self, e: np.ndarray) -> float:
        """The misfit of the candidate emitter position ``e``, in noise variances."""
        if self.rss.size == 0:
            return 0.0
        pred = -DB10 * np.log(np.maximum((self.x - e[0]) ** 2 + (self.y - e[1]) ** 2, 1e-6))
        r = self.rss - pred
        r = r - float(np.median(r))
        cap = 3.0 * self.noise
        return float(np.sum(np.minimum(r * r, cap * cap))) / self.noise**2


def range_line(fit: PeakFit, levels: OmniLevels | None = None) -> BearingLine | None:
    """The range line of an accepted edge fit, or None.

    Returns
    -------
    BearingLine or None
        ``kind="range"``, through the emitter's fitted position, perpendicular to the
        fit's bearing line, with standard deviation ``hypot(se, floor)`` of the fitted
        distance.  Directional: at ``ρ`` along the boresight.  Omni: at ``d`` from the
        edge, its side fixed when ``levels`` favour one side by
        :data:`SIDE_LEVEL_MARGIN`, else both anchors (``point`` and ``mirror``), left to
        :func:`localize.choose_sides`.

    Notes
    -----
    The edge fits measure how far the emitter is: ``d`` (omni, its distance from the edge
    line; the width of the profile) and ``ρ`` (directional, its distance along the
    boresight from the crossing), with standard errors from the same Jacobian as the
    peak.  An omni edge cannot tell on which side of it the emitter is; the side whose
    position fits the log's omni readings worse (:class:`OmniLevels`) by the margin is
    dropped.  Range lines are not bearing lines: they never count towards the paper's
    "two lines" of a success.
    """
    line = fit.line
    if (line is None or fit.kind != "edge" or len(fit.params) != 3
            or len(fit.params_se) != 3):
        return None
    d, se = float(fit.params[2]), float(fit.params_se[2])
    if not (math.isfinite(d) and math.isfinite(se) and d > 0 and se > 0):
        return None
    sigma = math.hypot(se, fit.floor_m)  # accepted edge fits always carry their floor
    n = np.array([math.cos(line.direction), math.sin(line.direction)])
    foot = np.asarray(line.point, dtype=float)
    near, far = foot + d * n, foot - d * n
    mirror: tuple[float, float] | None = (float(far[0]), float(far[1]))
    if not is_omni(fit.antenna):
        # ρ runs along the boresight, which points at the emitter: no mirror.
        mirror = None
    elif levels is not None:
        gap = levels.misfit(far) - levels.misfit(near)
        if gap <= -SIDE_LEVEL_MARGIN:
            near, far = far, near
        if abs(gap) >= SIDE_LEVEL_MARGIN:
            mirror = None
    return BearingLine(point=(float(near[0]), float(near[1])),
                       direction=float(wrap_angle(line.direction - math.pi / 2.0)),
                       weight=1.0 / sigma**2, sigma_m=sigma, robot=line.robot,
                       group=line.group, kind="range", antenna=line.antenna, sigma_rad=0.0,
                       mirror=mirror)
