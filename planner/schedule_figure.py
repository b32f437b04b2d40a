"""``routes.png`` of a schedule: one panel per phase, and one of the union with the transits."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from geometry import coverage
from geometry.atomic import atomic_write_bytes
from geometry.drawing import fill_geometry

from .figure import FREE_COLOUR, JOINT_COLOUR, OBSTACLE_COLOUR, _draw_walls
from .schedule import Schedule

__all__ = ["draw_schedule"]


def _base(ax: Axes, schedule: Schedule) -> None:
    world = schedule.world
    ax.set_aspect("equal")
    fill_geometry(ax, world.boundary, facecolor=OBSTACLE_COLOUR, edgecolor="none", zorder=0)
    fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor="none", zorder=1)
    _draw_walls(ax, world)
    ax.tick_params(labelsize=6)


def _routes(ax: Axes, plan: object, alpha: float = 1.0) -> None:
    for k, robot in enumerate(plan.robots):  # type: ignore[attr-defined]
        w = np.asarray(robot.waypoints, dtype=float)
        ring = np.vstack([w, w[:1]])
        ax.plot(ring[:, 0], ring[:, 1], color=f"C{k % 10}", linewidth=1.4, alpha=alpha, zorder=5)
        ax.plot(w[0, 0], w[0, 1], "o", color=f"C{k % 10}", markersize=3, alpha=alpha, zorder=6)


def draw_schedule(schedule: Schedule, path: str | Path, *, dpi: int = 110) -> Path:
    """Draw every phase (its T in grey, its routes) and the union (all T, every route and
    transit) as one PNG, written atomically; returns ``path``."""
    n = len(schedule.phases) + 1
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(4.2 * cols, 3.4 * rows), dpi=dpi)
    FigureCanvasAgg(fig)
    free = schedule.world.free
    joints = []
    for k, plan in enumerate(schedule.phases):
        ax = fig.add_subplot(rows, cols, k + 1)
        _base(ax, schedule)
        joint = coverage([r.patrol for r in plan.robots], plan.sensing).joint
        joints.append(joint)
        fill_geometry(ax, shapely.intersection(joint, free), facecolor=JOINT_COLOUR, alpha=0.5,
                      edgecolor="none", zorder=2)
        _routes(ax, plan)
        ax.set_title(f"phase {k}: tau = {plan.metrics.tau:.3f}", fontsize=8)
    ax = fig.add_subplot(rows, cols, n)
    _base(ax, schedule)
    fill_geometry(ax, shapely.intersection(shapely.union_all(joints), free),
                  facecolor=JOINT_COLOUR, alpha=0.5, edgecolor="none", zorder=2)
    for plan in schedule.phases:
        _routes(ax, plan, alpha=0.8)
    for t in schedule.transits:
        ax.plot(t.waypoints[:, 0], t.waypoints[:, 1], color="black", linewidth=0.8,
                linestyle="--", zorder=7)
    ax.set_title(f"all {len(schedule.phases)} phases: tau_schedule = {schedule.tau:.3f}",
                 fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())
