"""The refinement's clearance constraints: every route sample at least the clearance inside M."""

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


class ClearanceConstraints:
    """``g(x) >= lbg``: the signed distance to ∂M of route samples, at least the clearance.

    Parameters
    ----------
    objective
        The objective (map, shapes, bounds).
    xs
        The SX decision vector the route samples are expressions of.
    x
        The MX decision vector ``g`` is an expression of.
    clearance
        Route clearance from walls and obstacles, metres.

    Attributes
    ----------
    g
        (n_q,) MX expression of ``x``: the signed distance at every route sample.
    lbg
        (n_q,) lower bounds, ``clearance + 0.02 m``.

    Notes
    -----
    A signed distance of M (positive inside; shapely distance to M's boundary on a grid of
    about 0.25 m over the bounding box plus a 2 m margin, sign from ``contains_xy``)
    becomes a casadi ``interpolant('sdf', 'bspline', ...)`` with the ``smooth_linear``
    algorithm: C¹, no overshoot at the creases of a distance function, and faster to
    build than the default cubic fit.  Every route is sampled at its vertices plus at
    least 5 points per edge (spacing ≤ 1 m at the largest allowed edge), and
    ``sdf(q) ≥ clearance + 0.02 m`` is imposed: the small margin absorbs the
    interpolation error, so that an accepted point also passes the exact η test.
    """

    def __init__(self, objective: PatrolObjective, xs: ca.SX, x: ca.MX,
                 clearance: float) -> None:
        q_fn, n_q = _route_samples(xs, objective)
        sdf = _signed_distance(objective.world)
        self.g = ca.transpose(sdf.map(n_q, "serial")(q_fn(x)))
        self.lbg = np.full(n_q, clearance + _SDF_MARGIN)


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
