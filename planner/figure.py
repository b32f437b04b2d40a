"""``routes.png``: a picture of a plan for people.

Drawn with a bare :class:`matplotlib.figure.Figure` on the Agg canvas, so it never
touches pyplot's global state or needs a display, and saved atomically.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from geometry import Coverage, Map
from geometry import coverage as swarm_coverage
from geometry.atomic import atomic_write_bytes
from geometry.drawing import fill_geometry

from .plan import Plan, RobotPlan

__all__ = ["draw_plan"]

FREE_COLOUR = "#f4f1e8"
OBSTACLE_COLOUR = "#6b6b6b"
JOINT_COLOUR = "#9a9a9a"
BOUNDARY_COLOUR = "#222222"


def draw_plan(plan: Plan, path: str | Path, *, coverage: Coverage | None = None,
              dpi: int = 150) -> Path:
    """Draw a plan as a PNG.

    Shows the free map area and the obstacles, T (the joint triangulable region) in grey,
    each robot's explicit region E_r in the robot's colour (both clipped to the free area),
    and each robot's closed route with vertex 0 marked and an arrow for the direction of
    travel on every edge.  The title gives f, α and τ of the plan.

    Parameters
    ----------
    plan
        The plan to draw.
    path
        The PNG file to write (atomically).
    coverage
        E_r and T of the plan's robots; computed with :func:`geometry.coverage` from the
        plan's patrols and sensing when not given.
    dpi
        Resolution of the PNG.

    Returns
    -------
    Path
        ``path``.
    """
    world = plan.world
    if coverage is None:
        coverage = swarm_coverage([r.patrol for r in plan.robots], plan.sensing)

    fig = Figure(figsize=(8.0, 6.5), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    colours = [f"C{k % 10}" for k in range(len(plan.robots))]
    _draw_regions(ax, plan, coverage, colours)
    _draw_walls(ax, world)
    for robot, colour in zip(plan.robots, colours):
        _draw_route(ax, robot, colour)
    _finish(ax, plan)
    fig.tight_layout()

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())


def _draw_regions(ax: Axes, plan: Plan, coverage: Coverage, colours: list[str]) -> None:
    """The obstacles, the free area, T in grey and each E_r in its robot's colour."""
    world = plan.world
    free = world.free
    fill_geometry(ax, world.boundary, facecolor=OBSTACLE_COLOUR, edgecolor="none", zorder=0)
    fill_geometry(ax, free, facecolor=FREE_COLOUR, edgecolor="none", zorder=1)
    fill_geometry(ax, coverage.joint.intersection(free), facecolor=JOINT_COLOUR, alpha=0.45,
                  edgecolor="none", zorder=2)
    for robot, region, colour in zip(plan.robots, coverage.explicit, colours):
        fill_geometry(ax, region.intersection(free), facecolor=colour, alpha=0.35,
                      edgecolor=colour, linewidth=0.6, zorder=3)


def _draw_walls(ax: Axes, world: Map) -> None:
    bx, by = np.asarray(world.boundary.exterior.coords)[:, :2].T
    ax.plot(bx, by, color=BOUNDARY_COLOUR, linewidth=1.2, zorder=4)
    if world.obstacles:
        # One line of NaN-separated rings: a SLAM map's hundred specks as a hundred
        # artists cost most of a schedule figure's drawing time.
        gap = np.full((1, 2), np.nan)
        rings = [np.vstack([np.asarray(ob.exterior.coords)[:, :2], gap])
                 for ob in world.obstacles]
        ox, oy = np.concatenate(rings).T
        ax.plot(ox, oy, color=BOUNDARY_COLOUR, linewidth=0.8, zorder=4)


def _draw_route(ax: Axes, robot: RobotPlan, colour: str) -> None:
    """The closed route, vertex 0 marked, an arrow on every edge the way the robot drives."""
    w = np.asarray(robot.waypoints, dtype=float)
    ring = np.vstack([w, w[:1]])
    ax.plot(ring[:, 0], ring[:, 1], color=colour, linewidth=2.0, zorder=5,
            label=f"{robot.id} ({robot.patrol.shape}, s={robot.patrol.edge_length:.1f} m)")
    ax.plot(w[0, 0], w[0, 1], marker="o", markersize=8, markerfacecolor="white",
            markeredgecolor=colour, markeredgewidth=2.0, zorder=7)
    ax.annotate("0", xy=(w[0, 0], w[0, 1]), xytext=(5, 5), textcoords="offset points",
                fontsize=8, color=colour, zorder=7)
    for a, b in zip(ring[:-1], ring[1:]):
        # An arrowhead at the middle of each edge, pointing the way the robot drives.
        mid = a + 0.5 * (b - a)
        tip = a + 0.56 * (b - a)
        ax.annotate("", xy=tuple(tip), xytext=tuple(mid), zorder=6,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.5,
                                "mutation_scale": 16, "shrinkA": 0, "shrinkB": 0})


def _finish(ax: Axes, plan: Plan) -> None:
    """Limits, labels, title and legend."""
    xmin, ymin, xmax, ymax = plan.world.bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, north)")
    m = plan.metrics
    ax.set_title(f"{len(plan.robots)} robots, {plan.sensing.antenna} antenna:  "
                 f"f = {m.f:.4g},  α = {m.alpha:.3f},  τ = {m.tau:.3f}")
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor=JOINT_COLOUR, alpha=0.45, label="T (joint, all robots)"))
    handles.append(Patch(facecolor="none", edgecolor="black", linewidth=0.6,
                         label="E_r (robot's own), in its colour"))
    ax.legend(handles=handles, loc="best", fontsize=7, framealpha=0.85)
    ax.grid(True, linewidth=0.3, alpha=0.5)
