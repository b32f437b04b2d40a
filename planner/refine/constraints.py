"""The refinement's route constraints: every route sample at least the clearance inside M,
the walls' corners at least the clearance from every route edge, and the routes of
different robots at least the separation apart."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import shapely

from geometry import Map
from geometry.sensing import SHAPE_SIDES
from objectives import PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["ClearanceConstraints"]

_SDF_STEP = 0.25         # m, grid of the signed distance
_SDF_MAX_NODES = 400     # grid nodes per axis at most (the step grows on big maps)
_SDF_PAD = 2.0           # m, grid margin around the map's bounding box
_SDF_MARGIN = 0.02       # m, added to the clearance in the constraints
_EDGE_SAMPLE_STEP = 1.0  # m, route sample spacing at the largest allowed edge
_MIN_EDGE_SAMPLES = 5
_EXACT_MARGIN = 1e-3     # m, added to the exact (vertex-to-edge) distances' bounds
_CORNER_REACH = 3.0      # m beyond the clearance: ∂M vertices this close to a start route
_MAX_CORNERS = 60        # ∂M vertices per robot at most (the nearest)


class ClearanceConstraints:
    """``g(x) >= lbg``: route samples inside M by the clearance, and the exact rules.

    Parameters
    ----------
    objective
        The objective (map, shapes, bounds, separation, clearance rule).
    xs
        The SX decision vector the route samples are expressions of.
    x
        The MX decision vector ``g`` is an expression of.
    clearance
        Route clearance from walls and obstacles, metres.
    x_start
        The start; by the exact clearance rule, the ∂M vertices near its routes get
        constraints of their own.  None: no such constraints.

    Attributes
    ----------
    g
        (n_g,) MX expression of ``x``.
    lbg
        (n_g,) lower bounds.

    Notes
    -----
    A signed distance of M (positive inside; shapely distance to M's boundary on a grid of
    about 0.25 m over the bounding box plus a 2 m margin, sign from ``contains_xy``)
    becomes a casadi ``interpolant('sdf', 'bspline', ...)`` with the ``smooth_linear``
    algorithm: C¹, no overshoot at the creases of a distance function, and faster to
    build than the default cubic fit.  Every route is sampled at its vertices plus at
    least 5 points per edge (spacing ≤ 1 m at the largest allowed edge), and
    ``sdf(q) ≥ clearance + 0.02 m`` is imposed: the small margin absorbs the
    interpolation error.

    The distance between a route and ∂M, or between two routes, is reached at a vertex of
    one of them.  So, by the objective's exact rule, two more sets are exact: the squared
    distance from each ∂M vertex near the start's routes (within clearance + 3 m, the 60
    nearest per robot) to every route edge, at least ``(clearance + 1 mm)²``; and with a
    separation, the squared distance from every vertex of robot i's route to every edge
    of robot j's, and the other way, at least ``(separation + 1 mm)²``.  The squared
    distance to a segment is C¹.  The refined plan is then checked by the exact η anyway
    (:func:`~planner.refine.polish.refine_casadi` keeps the start unless it is better).
    """

    def __init__(self, objective: PatrolObjective, xs: ca.SX, x: ca.MX,
                 clearance: float, x_start: np.ndarray | None = None) -> None:
        q_fn, n_q = _route_samples(xs, objective)
        sdf = _signed_distance(objective.world)
        parts = [ca.transpose(sdf.map(n_q, "serial")(q_fn(x)))]
        bounds = [np.full(n_q, clearance + _SDF_MARGIN)]
        exact_rule = objective.clearance_rule == "exact"
        verts = _vertices(xs, objective)
        rows: list[ca.SX] = []
        if exact_rule and clearance > 0 and x_start is not None:
            corners = _corners(objective, x_start, clearance)
            for r, pts in enumerate(corners):
                rows += [_segment_d2(px, py, a, b) for px, py in pts
                         for a, b in _edges(verts[r])]
            bounds.append(np.full(len(rows), (clearance + _EXACT_MARGIN) ** 2))
        sep = float(objective.separation)
        n_before = len(rows)
        if sep > 0:
            for i in range(len(verts)):
                for j in range(len(verts)):
                    if i != j:
                        rows += [_segment_d2(px, py, a, b) for px, py in verts[i]
                                 for a, b in _edges(verts[j])]
            bounds.append(np.full(len(rows) - n_before, (sep + _EXACT_MARGIN) ** 2))
        if rows:
            parts.append(ca.Function("exact_rules", [xs], [ca.vertcat(*rows)])(x))
        self.g = ca.vertcat(*parts)
        self.lbg = np.concatenate(bounds)


def _vertices(xs: ca.SX, objective: PatrolObjective) -> list[list[tuple[ca.SX, ca.SX]]]:
    """Per robot, its route vertices as SX expressions of ``xs``."""
    out = []
    for r, shape in enumerate(objective.shapes):
        n = SHAPE_SIDES[shape]
        base = VARIABLES_PER_ROBOT * r
        cx, cy, w, s = (xs[base + q] for q in range(VARIABLES_PER_ROBOT))
        radius = s / (2.0 * math.sin(math.pi / n))
        ang = [w + math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n for k in range(n)]
        out.append([(cx + radius * ca.cos(a), cy + radius * ca.sin(a)) for a in ang])
    return out


def _edges(verts: list[tuple[ca.SX, ca.SX]]) -> list[tuple[tuple[ca.SX, ca.SX],
                                                              tuple[ca.SX, ca.SX]]]:
    return [(verts[k], verts[(k + 1) % len(verts)]) for k in range(len(verts))]


def _segment_d2(px: object, py: object, a: tuple[ca.SX, ca.SX], b: tuple[ca.SX, ca.SX]
                ) -> ca.SX:
    """Squared distance from point (px, py) to segment ab (C¹ in all of them)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = ((px - a[0]) * dx + (py - a[1]) * dy) / (dx * dx + dy * dy)
    t = ca.fmin(ca.fmax(t, 0.0), 1.0)
    rx, ry = px - a[0] - t * dx, py - a[1] - t * dy
    return rx * rx + ry * ry


def _corners(objective: PatrolObjective, x_start: np.ndarray, clearance: float
             ) -> list[list[tuple[float, float]]]:
    """Per robot, the ∂M vertices within clearance + reach of its start route (nearest
    first, at most :data:`_MAX_CORNERS`)."""
    free = objective.world.free
    pts = []
    for poly in shapely.get_parts(free):
        for ring in [poly.exterior, *poly.interiors]:
            pts.append(np.asarray(ring.coords, dtype=float)[:-1, :2])
    allpts = np.unique(np.concatenate(pts), axis=0)
    points = shapely.points(allpts)
    out = []
    for patrol in objective.decode(x_start):
        d = shapely.distance(patrol.route, points)
        near = np.flatnonzero(d <= clearance + _CORNER_REACH)
        near = near[np.argsort(d[near], kind="stable")][:_MAX_CORNERS]
        out.append([(float(allpts[k, 0]), float(allpts[k, 1])) for k in near])
    return out


def _route_samples(xs: ca.SX, objective: PatrolObjective) -> tuple[ca.Function, int]:
    """``q(x)``: 2 × n_q points along every route (each vertex, then the edge's interior)."""
    cols = []
    bounds = objective.bounds
    for r, shape in enumerate(objective.shapes):
        n = SHAPE_SIDES[shape]
        base = VARIABLES_PER_ROBOT * r
        cx, cy, w, s = (xs[base + q] for q in range(VARIABLES_PER_ROBOT))
        radius = s / (2.0 * math.sin(math.pi / n))
        s_hi = bounds[base + 3][1]
        per_edge = max(_MIN_EDGE_SAMPLES, math.ceil(s_hi / _EDGE_SAMPLE_STEP))
        ang = [w + math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n for k in range(n)]
        verts = [(cx + radius * ca.cos(a), cy + radius * ca.sin(a)) for a in ang]
        for k in range(n):
            (ax, ay), (bx, by) = verts[k], verts[(k + 1) % n]
            for t in np.arange(per_edge + 1) / (per_edge + 1):  # vertex k, then interior
                cols.append(ca.vertcat(ax + t * (bx - ax), ay + t * (by - ay)))
    q = ca.horzcat(*cols)
    return ca.Function("route_samples", [xs], [q]), len(cols)


def _signed_distance(world: Map) -> ca.Function:
    """The interpolated signed distance of M, positive inside."""
    x0, y0, x1, y1 = world.bounds
    x0, y0, x1, y1 = x0 - _SDF_PAD, y0 - _SDF_PAD, x1 + _SDF_PAD, y1 + _SDF_PAD
    step = max(_SDF_STEP, max(x1 - x0, y1 - y0) / (_SDF_MAX_NODES - 1))
    xs = np.linspace(x0, x1, max(2, math.ceil((x1 - x0) / step) + 1))
    ys = np.linspace(y0, y1, max(2, math.ceil((y1 - y0) / step) + 1))
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free = world.free
    dist = shapely.distance(free.boundary, shapely.points(gx.ravel(), gy.ravel()))
    dist = dist.reshape(gx.shape)
    values = np.where(shapely.contains_xy(free, gx, gy), dist, -dist)
    return ca.interpolant("sdf", "bspline", [xs, ys], values.ravel(order="F"),
                          {"algorithm": "smooth_linear"})
