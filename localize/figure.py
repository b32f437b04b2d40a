"""A picture of one localization for people: the map, the routes, the bearing lines, the
estimate and its 95 % error ellipse, the 95 % credible region and the posterior point with
its 95 % radius (:func:`draw_located`).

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
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Ellipse, Patch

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
REGION_COLOUR = "#ff7f0e"
POSTERIOR_COLOUR = "#c51b7d"
#: Routes and tracks: colours apart from the lines' blue, the estimate's red, the region's
#: orange and the posterior's magenta (matplotlib's default cycle has all four).
ROUTE_COLOURS = ("#1b9e77", "#7570b3", "#66a61e", "#a6761d", "#666666", "#e6ab02",
                 "#17becf", "#8c564b")
#: The side panel zooms on the result when the result's extent is below this share of the
#: map's span (a fix of a few centimetres is a dot on a 40 m map).
ZOOM_BELOW = 0.15


def _draw_context(ax: Axes, logs: Sequence[RssLog], world: Map | None,
                  plan: PlanFile | None) -> tuple[list[float], list[float]]:
    """The map and the routes (or, without a plan, the logged tracks of every log); the x
    and y of what was drawn, for the extent."""
    xs: list[float] = [float(v) for log in logs for v in log.x]
    ys: list[float] = [float(v) for log in logs for v in log.y]
    if world is not None:
        fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor=BOUNDARY_COLOUR, lw=1.0)
        x0, y0, x1, y1 = world.bounds
        xs += [x0, x1]
        ys += [y0, y1]
    if plan is not None:
        # Every phase of a schedule (version 2), one colour per robot, labelled once.
        routes = [ph.patrols for ph in plan.phases] or [plan.patrols]
        for i, patrols in enumerate(routes):
            for k, (rid, patrol) in enumerate(zip(plan.robot_ids, patrols)):
                w = np.asarray(patrol.waypoints, dtype=float)
                w = np.vstack([w, w[:1]])
                ax.plot(w[:, 0], w[:, 1], "-", lw=1.5, label=f"route {rid}" if i == 0 else None,
                        color=ROUTE_COLOURS[k % len(ROUTE_COLOURS)])
                ax.plot(w[0, 0], w[0, 1], "o", ms=4, color="k")
        return xs, ys
    tracks = [(k, log, rid) for k, log in enumerate(logs) for rid in log.robots()]
    for j, (k, log, rid) in enumerate(tracks):
        # Fused logs: robot ids as localize() renames them ("<k>/<robot>").
        name = f"{k}/{rid}" if len(logs) > 1 else rid
        rows = log.rows_of(rid)
        ax.plot(log.x[rows], log.y[rows], "-", lw=1.0, label=f"track {name}",
                color=ROUTE_COLOURS[j % len(ROUTE_COLOURS)])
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


def _draw_region(ax: Axes, est: Estimate) -> None:
    """The 95 % credible region, filled translucent under everything else, with its
    outline; the posterior point and its 95 % radius."""
    if est.region is not None and not est.region.is_empty:
        fill_geometry(ax, est.region, facecolor=REGION_COLOUR, alpha=0.25, edgecolor="none",
                      zorder=1.5)
        fill_geometry(ax, est.region, facecolor="none", edgecolor=REGION_COLOUR, lw=1.2,
                      zorder=1.6)
    if est.posterior is not None:
        px, py, r = (float(est.posterior[k]) for k in ("x", "y", "radius95_m"))
        ax.plot(px, py, "+", ms=11, mew=2, color=POSTERIOR_COLOUR, label="posterior point",
                zorder=4)
        ax.add_patch(Circle((px, py), r, fill=False, lw=1.2, ls="--",
                            edgecolor=POSTERIOR_COLOUR, label="posterior 95 % radius",
                            zorder=4))


def _region_handle(est: Estimate) -> list[Patch]:
    """The region's legend entry: a proxy, since a MultiPolygon is several patches and
    the fill and the outline are two."""
    if est.region is None or est.region.is_empty:
        return []
    return [Patch(facecolor=(*to_rgb(REGION_COLOUR), 0.25), edgecolor=REGION_COLOUR,
                  lw=1.2, label="95 % credible region")]


def _result_box(est: Estimate) -> tuple[float, float, float, float] | None:
    """The bounds of the result: the estimate and its ellipse, the region, the posterior
    point and its disc; None when there is none of them."""
    xs: list[float] = []
    ys: list[float] = []
    if est.x is not None:
        a = 0.0 if est.ellipse95 is None else float(est.ellipse95["a_m"])
        xs += [float(est.x) - a, float(est.x) + a]
        ys += [float(est.y) - a, float(est.y) + a]
    if est.region is not None and not est.region.is_empty:
        x0, y0, x1, y1 = est.region.bounds
        xs += [x0, x1]
        ys += [y0, y1]
    if est.posterior is not None:
        px, py, r = (float(est.posterior[k]) for k in ("x", "y", "radius95_m"))
        xs += [px - r, px + r]
        ys += [py - r, py + r]
    if not xs:
        return None
    return min(xs), min(ys), max(xs), max(ys)


def _limits(ax: Axes, xs: list[float], ys: list[float], pad_share: float = 0.05) -> float:
    """Set the limits about the points (a ``pad_share`` margin); the span, metres."""
    if not xs:
        xs, ys = [0.0, 1.0], [0.0, 1.0]
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
    pad = pad_share * span
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    return span


def _draw_zoom(ax: Axes, located: Located, world: Map | None,
               box: tuple[float, float, float, float], span: float) -> None:
    """The result enlarged: the map, the region, the lines, the estimate, its ellipse and
    the posterior point, about ``box``."""
    if world is not None:
        fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor=BOUNDARY_COLOUR, lw=1.0)
    _draw_region(ax, located.estimate)
    _draw_lines(ax, located.lines, 1.5 * span)
    _draw_estimate(ax, located.estimate)
    cx, cy = (box[0] + box[2]) / 2.0, (box[1] + box[3]) / 2.0
    half = max(box[2] - box[0], box[3] - box[1], 0.02) * 0.6
    ax.set_xlim(cx - half, cx + half)
    ax.set_ylim(cy - half, cy + half)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    ax.set_title(f"zoom: {2 * half:.3g} m across", fontsize=8)


def _status(est: Estimate, title: str) -> str:
    """The title: ``title``, the verdict, and the region's area and posterior point."""
    rows = [title] if title else []
    rows.append(("success" if est.success else f"no success: {est.reason}")
                + f", {est.lines_used} line(s) used")
    post = [] if est.region_area_m2 is None else [f"95 % region {est.region_area_m2:.3g} m²"]
    if est.posterior is not None:
        p = est.posterior
        post.append(f"posterior ({p['x']:.2f}, {p['y']:.2f}) m, r95 {p['radius95_m']:.3g} m")
    if post:
        rows.append("; ".join(post))
    return "\n".join(rows)


def draw_located(path: str | os.PathLike[str], located: Located,
                 log: RssLog | Sequence[RssLog], *, world: Map | None = None,
                 plan: PlanFile | None = None, title: str = "", dpi: int = 120) -> Path:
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
        The :class:`localize.RssLog` it came from, or the logs of a fused result (their
        poses are drawn as tracks when there is no plan; fused robots are named
        ``"<k>/<robot>"`` as :func:`localize.localize` names them).
    world, plan
        The map (free area filled) and plan (routes drawn), each optional.
    title
        First line of the title (the second is the result).
    dpi
        Resolution of the PNG.

    Returns
    -------
    Path
        The PNG written.

    Notes
    -----
    Drawn, bottom to top: the free area, the 95 % credible region (translucent, with its
    outline), the routes or tracks, the lines, the posterior point with its 95 % circle,
    the estimate with its 95 % ellipse.  The legend sits beside the map; below it, when
    the result is small against the map (:data:`ZOOM_BELOW`), the same result enlarged.
    """
    logs = [log] if isinstance(log, RssLog) else list(log)
    est = located.estimate
    fig = Figure(figsize=(10.0, 6.0))
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(2, 2, width_ratios=(3.0, 1.1), wspace=0.12, hspace=0.25)
    ax = fig.add_subplot(grid[:, 0])
    ax.set_aspect("equal")
    xs, ys = _draw_context(ax, logs, world, plan)
    box = _result_box(est)
    xs += [float(ln.point[0]) for ln in located.lines]
    ys += [float(ln.point[1]) for ln in located.lines]
    if box is not None:
        xs += [box[0], box[2]]
        ys += [box[1], box[3]]
    span = _limits(ax, xs, ys)
    _draw_region(ax, est)
    _draw_lines(ax, located.lines, 1.5 * span)
    _draw_estimate(ax, est)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(_status(est, title), fontsize=9)
    handles, _ = ax.get_legend_handles_labels()
    side = fig.add_subplot(grid[0, 1])
    side.axis("off")
    side.legend(handles=handles + _region_handle(est), loc="upper left", fontsize=7,
                borderaxespad=0.0)
    if box is not None and max(box[2] - box[0], box[3] - box[1]) < ZOOM_BELOW * span:
        _draw_zoom(fig.add_subplot(grid[1, 1]), located, world, box, span)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return atomic_write_bytes(path, buf.getvalue())
