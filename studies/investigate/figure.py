"""``loops.png``: a few loops of an investigation study on the map.

Drawn with a bare :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot state, no
display) and saved atomically, as the toolkit's other pictures.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely.geometry
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from geometry import Map
from geometry.atomic import atomic_write_bytes
from geometry.drawing import fill_geometry

from .spec import NEAR_M, InvestigateStudy

__all__ = ["draw_loops", "pick_loops"]

Trial = tuple[int, Mapping[str, Any]]

FREE_COLOUR = "#f4f1e8"
WALL_COLOUR = "#222222"
START_COLOUR = "#8a8a8a"
REGION_COLOUR = "#f0a030"
NEW_COLOUR = "#1f5fbf"


def _first_near(r: Mapping[str, Any]) -> bool:
    o = r["first"]
    return bool(o["success"]) and float(o["error_m"]) <= NEAR_M


def pick_loops(trials: Sequence[Trial], k: int) -> list[Trial]:
    """The loops to draw: the first ``k`` investigated trials whose first pass was not fixed
    within 2 m (where the investigation had work to do), then other trials in order.

    Examples
    --------
    >>> miss = {"investigated": True, "first": {"success": False, "error_m": None}}
    >>> hit = {"investigated": True, "first": {"success": True, "error_m": 0.1}}
    >>> [j for j, _ in pick_loops([(0, hit), (1, miss), (2, hit)], 2)]
    [1, 0]
    """
    keen = [t for t in trials if t[1]["investigated"] and not _first_near(t[1])]
    rest = [t for t in trials if t not in keen]
    return (keen + rest)[:max(k, 0)]


def _walls(ax: Axes, world: Map) -> None:
    fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor="none", zorder=0)
    for ring in (world.boundary.exterior, *(ob.exterior for ob in world.obstacles)):
        x, y = np.asarray(ring.coords)[:, :2].T
        ax.plot(x, y, color=WALL_COLOUR, linewidth=1.0, zorder=4)


def _route(ax: Axes, waypoints: Any, **kw: Any) -> None:
    w = np.asarray(waypoints, dtype=float)
    ring = np.vstack([w, w[:1]])
    ax.plot(ring[:, 0], ring[:, 1], **kw)


def _error_text(o: Mapping[str, Any] | None) -> str:
    if o is None:
        return "-"
    return "no fix" if not o["success"] else f"{float(o['error_m']):.2f} m"


def _draw_loop(ax: Axes, study: InvestigateStudy, j: int, r: Mapping[str, Any]) -> None:
    _walls(ax, study.world)
    for p in study.plan.patrols:
        _route(ax, p.waypoints, color=START_COLOUR, linewidth=1.2, linestyle="--", zorder=5)
    if r.get("first_region") is not None:
        fill_geometry(ax, shapely.geometry.shape(r["first_region"]), facecolor=REGION_COLOUR,
                      alpha=0.45, edgecolor=REGION_COLOUR, linewidth=0.6, zorder=2)
    for w in r.get("routes") or []:
        _route(ax, w, color=NEW_COLOUR, linewidth=1.8, zorder=6)
    em = r["emitter"]
    ax.plot(em["x"], em["y"], marker="*", markersize=13, color="#d62728",
            markeredgecolor="black", markeredgewidth=0.5, linestyle="none", zorder=8)
    fused = r["fused"]
    if fused["success"]:
        ax.plot(fused["x"], fused["y"], marker="x", markersize=9, markeredgewidth=2.0,
                color="black", linestyle="none", zorder=9)
    ax.set_title(f"trial {j}: first {_error_text(r['first'])} → fused "
                 f"{_error_text(fused)}", fontsize=8)
    xmin, ymin, xmax, ymax = study.world.bounds
    pad = 0.03 * max(xmax - xmin, ymax - ymin)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def _legend() -> list[Any]:
    return [Line2D([], [], color=START_COLOUR, linestyle="--", label="starting routes"),
            Patch(facecolor=REGION_COLOUR, alpha=0.45, label="first pass: 95 % region"),
            Line2D([], [], color=NEW_COLOUR, linewidth=1.8, label="investigation routes"),
            Line2D([], [], color="black", marker="x", linestyle="none", label="fused fix"),
            Line2D([], [], color="#d62728", marker="*", linestyle="none", markersize=10,
                   label="emitter (truth)")]


def draw_loops(study: InvestigateStudy, trials: Sequence[Trial], path: str | Path, *,
               loops: int = 4, dpi: int = 120) -> Path:
    """Draw ``loops`` loops of the study (:func:`pick_loops`) as one PNG.

    Each panel shows the map, the starting routes (dashed), the first pass's 95 % credible
    region, the investigation's routes, the fused fix and the emitter.

    Parameters
    ----------
    study
        The study (its map and starting plan).
    trials
        ``(j, record)`` pairs, as :func:`studies.investigate.run_investigate_study` returns.
    path
        The PNG to write (atomically).
    loops
        Panels; fewer when there are fewer trials.  0 still writes a figure (its legend).
    dpi
        Resolution.

    Returns
    -------
    Path
        ``path``.
    """
    chosen = pick_loops(trials, loops)
    cols = min(3, max(len(chosen), 1))
    rows = max(1, math.ceil(len(chosen) / cols))
    fig = Figure(figsize=(4.2 * cols, 3.6 * rows + 0.6), dpi=dpi)
    FigureCanvasAgg(fig)
    for k, (j, r) in enumerate(chosen):
        _draw_loop(fig.add_subplot(rows, cols, k + 1), study, j, r)
    fig.legend(handles=_legend(), loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.suptitle(f"Investigation loops ({study.plan.sensing.antenna}, "
                 f"{len(study.shapes)} robots)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())
