"""A picture of one localization for people: the map, the routes, the bearing lines, the
estimate and its 95 % error ellipse (:func:`draw_located`).

This module imports matplotlib; ``localize`` loads it only when :func:`draw_located` is
first asked for.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse

from geometry.atomic import atomic_write_bytes
from geometry.drawing import fill_geometry
from geometry.planfile import PlanFile

from .estimate import Estimate
from .lines import BearingLine
from .logs import RssLog
from .pipeline import Located

if TYPE_CHECKING:  # annotations only
    from geometry import Map

__all__ = ["draw_located"]

FREE_COLOUR = "#f4f1e8"
BOUNDARY_COLOUR = "#222222"
LINE_COLOUR = "#1f77b4"
WEAK_COLOUR = "#9ecae1"
ESTIMATE_COLOUR = "#d62728"


def _draw_context(ax: Axes, log: RssLog, world: Map | None, plan: PlanFile | None
                  ) -> tuple[list[float], list[float]]:
    """The map and the routes (or, without a plan, the logged tracks); the x and y of
    what was drawn, for the extent."""
    xs: list[float] = [float(v) for v in log.x] if len(log) else []
    ys: list[float] = [float(v) for v in log.y] if len(log) else []
    if world is not None:
        fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor=BOUNDARY_COLOUR, lw=1.0)
        x0, y0, x1, y1 = world.bounds
        xs += [x0, x1]
        ys += [y0, y1]
    if plan is not None:
        for rid, patrol in zip(plan.robot_ids, plan.patrols):
            w = np.asarray(patrol.waypoints, dtype=float)
            w = np.vstack([w, w[:1]])
            ax.plot(w[:, 0], w[:, 1], "-", lw=1.5, label=f"route {rid}")
            ax.plot(w[0, 0], w[0, 1], "o", ms=4, color="k")
    elif len(log):
        for rid in log.robots():
            rows = log.rows_of(rid)
            ax.plot(log.x[rows], log.y[rows], "-", lw=1.0, label=f"track {rid}")
    return xs, ys


def _draw_lines(ax: Axes, lines: Sequence[BearingLine], half: float) -> None:
    """Bearing lines ``half`` metres each way from their anchor (weak ones pale); range
    lines as a short stroke at each possible anchor, since they only say "this far"."""
    bearings = [ln for ln in lines if getattr(ln, "kind", "") != "range"]
    ranges = [ln for ln in lines if getattr(ln, "kind", "") == "range"]
    for k, ln in enumerate(bearings):
        px, py = float(ln.point[0]), float(ln.point[1])
        c, s = math.cos(float(ln.direction)), math.sin(float(ln.direction))
        weak = math.isfinite(float(ln.sigma_m)) and float(ln.sigma_m) >= 1.0
        ax.plot([px - half * c, px + half * c], [py - half * s, py + half * s], "-",
                lw=0.8, color=WEAK_COLOUR if weak else LINE_COLOUR,
                label="bearing lines" if k == 0 else None)
        ax.plot(px, py, ".", ms=3, color=LINE_COLOUR)
    for k, ln in enumerate(ranges):
        c, s = math.cos(float(ln.direction)), math.sin(float(ln.direction))
        anchors = [ln.point] + ([ln.mirror] if getattr(ln, "mirror", None) else [])
        for j, (px, py) in enumerate(anchors):
            ax.plot([px - 1.5 * c, px + 1.5 * c], [py - 1.5 * s, py + 1.5 * s], "--",
                    lw=0.8, color=LINE_COLOUR,
                    label="fitted ranges" if k == 0 and j == 0 else None)


def _draw_estimate(ax: Axes, est: Estimate) -> None:
    """The estimate and its 95 % error ellipse."""
    if est.x is None:
        return
    ax.plot(est.x, est.y, "x", ms=10, mew=2, color=ESTIMATE_COLOUR, label="estimate")
    if est.ellipse95 is not None:
        e = est.ellipse95
        ax.add_patch(Ellipse((est.x, est.y), 2 * e["a_m"], 2 * e["b_m"],
                             angle=e["angle_deg"], fill=False, lw=1.5,
                             edgecolor=ESTIMATE_COLOUR, label="95 % ellipse"))


def draw_located(path: str | os.PathLike[str], located: Located, log: RssLog, *,
                 world: Map | None = None, plan: PlanFile | None = None, title: str = "",
                 dpi: int = 120) -> Path:
    """Draw one localization as a PNG, written atomically.

    Drawn with a bare :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot
    global state, no display), written to a temporary file in the target's folder, then
    ``os.replace``.

    Parameters
    ----------
    path
        The PNG file; its folder must exist.
    located
        A :class:`localize.Located` (estimate and lines).
    log
        The :class:`localize.RssLog` it came from (its poses are drawn as tracks when
        there is no plan).
    world, plan
        The map (free area filled) and plan (routes drawn), each optional.

    Returns
    -------
    Path
        The PNG written.
    """
    fig = Figure(figsize=(7.0, 6.0))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    xs, ys = _draw_context(ax, log, world, plan)
    est = located.estimate
    if est.x is not None:
        xs.append(float(est.x))
        ys.append(float(est.y))
    for ln in located.lines:
        xs.append(float(ln.point[0]))
        ys.append(float(ln.point[1]))
    if xs:
        span = max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
        lo_x, hi_x, lo_y, hi_y = min(xs), max(xs), min(ys), max(ys)
    else:
        span, lo_x, hi_x, lo_y, hi_y = 1.0, 0.0, 1.0, 0.0, 1.0
    _draw_lines(ax, located.lines, 1.5 * span)
    _draw_estimate(ax, est)
    pad = 0.05 * span
    ax.set_xlim(lo_x - pad, hi_x + pad)
    ax.set_ylim(lo_y - pad, hi_y + pad)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    status = "success" if est.success else f"no success: {est.reason}"
    ax.set_title(f"{title}\n{status}, {est.lines_used} line(s) used" if title else status,
                 fontsize=9)
    ax.legend(loc="upper right", fontsize=7)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())
