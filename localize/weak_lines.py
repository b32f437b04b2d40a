"""Weak lines: the paper's raw-maximum line, with a large standard deviation, for a group
the robust fit rejected, as a fallback when the fitted lines do not fix a position."""

from __future__ import annotations

import math
from collections.abc import Sequence

from geometry.observations import angular_spread

from .groups import is_omni
from .lines import BearingLine

__all__ = ["WEAK_FALLBACK_ANGLE", "WEAK_SIGMA_M", "WEAK_SIGMA_RAD", "spread", "weaken"]

#: Angle (rad) by which two fitted lines must differ for weak lines to be left out.
WEAK_FALLBACK_ANGLE = math.radians(15.0)

#: Perpendicular standard deviation (m) of a weak line: the paper's raw-maximum line of a
#: group the robust fit rejected, about the 68th percentile of those lines' errors on
#: simulated protocol trials: omni edges 8 m, directional edges 1.3 m; turns get an
#: angular 0.2 rad instead.
WEAK_SIGMA_M = {"omni": 8.0, "directional": 1.3}
WEAK_SIGMA_RAD = 0.2


def spread(lines: Sequence[BearingLine]) -> bool:
    """Whether two of the lines differ in direction by WEAK_FALLBACK_ANGLE (mod π)."""
    return angular_spread([ln.direction for ln in lines]) >= WEAK_FALLBACK_ANGLE


def weaken(line: BearingLine, floor: float) -> BearingLine:
    """The weak version of a paper line: :data:`WEAK_SIGMA_M` across an edge line;
    :data:`WEAK_SIGMA_RAD` in angle for a turn line, weighted at 10 m with ``floor``;
    marked ``weak`` (it never counts towards a fix)."""
    if line.kind == "turn":
        sigma = math.hypot(floor, 10.0 * WEAK_SIGMA_RAD)
        return BearingLine(line.point, line.direction, 1.0 / sigma**2, floor, line.robot,
                           line.group, line.kind, line.antenna, WEAK_SIGMA_RAD, weak=True)
    s = WEAK_SIGMA_M["omni" if is_omni(line.antenna) else "directional"]
    return BearingLine(line.point, line.direction, 1.0 / s**2, s, line.robot, line.group,
                       line.kind, line.antenna, 0.0, weak=True)
