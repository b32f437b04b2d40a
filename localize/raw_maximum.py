"""The paper's bearing lines: the raw RSS maximum of each run group."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .angles import wrap_angle
from .groups import run_groups
from .lines import BearingLine
from .logs import RssLog
from .segments import Run

__all__ = ["paper_lines"]


def paper_lines(log: RssLog, runs: Sequence[Run]) -> list[BearingLine]:
    """The paper's bearing lines: the raw RSS maximum of each edge (and turn, directional).

    Parameters
    ----------
    log
        A :class:`localize.RssLog` (arrays ``x, y, yaw, offset, rss``; NaN = missing).
    runs
        Its runs (:class:`localize.Run`), any order; runs sharing
        ``(robot, kind, antenna, group)`` (laps) are merged.

    Returns
    -------
    list of BearingLine
        One line per group whose maximum is not attained at the first or last reading of a
        run (see the Notes), in order of first appearance of the group; weight 1.0,
        ``sigma_m`` NaN.  Omni turns give no line.

    Notes
    -----
    The line passes through the logged pose of the group's strongest reading (the run's
    apex for a turn), with direction: run heading + π/2 on omni edges (perpendicular to
    the edge), logged yaw + antenna offset for directional antennas (along the boresight).

    The strongest reading is the first one, in run then time order, on ties.  There is no
    line when the first or the last reading of a run attains the maximum, counted by
    position in the run with missing readings included (so a maximum next to a gap at the
    end of an edge still counts as interior).  Ties matter: the robot reads again at a
    vertex before it turns, and when the segmentation gives that repeated pose to the
    edge (it can, at fine turn steps), the vertex reading is no longer the last by
    position while the repeat, equal to it in a noise-free log, is; a receiver that
    reports whole dBm gives plateaus that reach the end the same way.  Over several laps
    the maximum is taken over the union of the laps' readings, the natural extension of
    "the maximum of the edge".

    Examples
    --------
    An omni robot drives 10 m along the x axis, reading every 0.1 m, past an emitter at
    (4, 3) (free-space loss, 20 dBm at 1 m):

    >>> import numpy as np
    >>> from localize import RssLog, paper_lines, segment_log
    >>> x = np.linspace(0.0, 10.0, 101)
    >>> log = RssLog.from_columns({
    ...     "robot": ["r0"] * 101, "t": 0.2 * np.arange(101), "x": x, "y": 0.0 * x,
    ...     "yaw": 0.0 * x, "antenna": ["omni"] * 101, "offset": 0.0 * x,
    ...     "rss_dbm": 20.0 - 20.0 * np.log10(np.hypot(x - 4.0, 3.0))})
    >>> (line,) = paper_lines(log, segment_log(log))
    >>> line.point, round(line.direction, 6)
    ((4.0, 0.0), 1.570796)
    """
    lines: list[BearingLine] = []
    for g in run_groups(log, runs):
        if g.omni and g.kind != "edge":
            continue
        if not g.valid.any():
            continue
        idx = np.flatnonzero(g.valid)
        j = int(idx[np.argmax(g.rss[idx])])  # first on ties
        top = idx[g.rss[idx] == g.rss[j]]
        if np.any((g.pos[top] == 0) | (g.pos[top] == g.length[top] - 1)):
            continue
        k = int(g.run_id[j])
        if g.omni:
            direction = g.run_heading(k) + math.pi / 2.0
            point = (float(g.x[j]), float(g.y[j]))
        else:
            direction = float(g.yaw[j] + g.offset_rows[j])
            point = g.run_apex(k) if g.kind == "turn" else (float(g.x[j]), float(g.y[j]))
        lines.append(BearingLine(point=point, direction=float(wrap_angle(direction)),
                                 weight=1.0, sigma_m=math.nan, robot=g.robot, group=g.group,
                                 kind=g.kind, antenna=g.antenna))
    return lines
