"""The exact clearance and separation rules as smooth constraints: squared vertex-to-segment
distances between the routes and ∂M, and between the routes of different robots."""

from __future__ import annotations

import casadi as ca
import numpy as np
import shapely

from objectives import PatrolObjective

from .constraints import _edges, _segment_d2, _vertices

__all__ = ["DistanceConstraints"]

_MARGIN = 1e-4   # m, kept beyond the clearance and the separation where the start allows it
_REACH = 4.0     # m beyond the rule: pairs farther apart at the start are left out


class DistanceConstraints:
    """``g(x) >= lbg``: every route at least the clearance from ∂M, and the separation
    from the other robots' routes, as the exact rule measures them.

    Parameters
    ----------
    objective
        The objective (map, shapes, clearance, separation).
    xs
        The SX decision vector the rows are built on.
    x
        The MX decision vector ``g`` is an expression of.
    x_start
        The start: pairs farther apart there than the rule plus ``reach`` are left out.
    reach
        Metres beyond the rule (the farthest the routes may move from ``x_start``).

    Attributes
    ----------
    g
        (n_g,) MX expression of ``x``.
    rules
        (n_g,) the distance each row keeps, metres.

    Notes
    -----
    The distance between two polygonal chains that do not cross is reached at a vertex
    of one of them, so it is the least of the vertex-to-segment distances both ways:
    route vertices to ∂M edges, ∂M vertices to route edges, and with a separation, each
    route's vertices to every other route's edges.  Each squared vertex-to-segment
    distance is C¹.  :meth:`bounds` gives ``(rule + 0.1 mm)²`` where a centre meets it,
    else the centre's own value; the exact η of the result is checked by the caller.
    """

    def __init__(self, objective: PatrolObjective, xs: ca.SX, x: ca.MX,
                 x_start: np.ndarray, reach: float = _REACH) -> None:
        verts = _vertices(xs, objective)
        walls = _wall_segments(objective)
        rows: list[ca.SX] = []
        rules: list[float] = []
        clearance = float(objective.clearance)
        routes = [np.asarray(p.route.coords, dtype=float)[:-1, :2]
                  for p in objective.decode(x_start)]
        if clearance > 0:
            for r, route in enumerate(routes):
                ring = shapely.linearrings(route)
                for a, b in walls:
                    if shapely.distance(ring, shapely.linestrings([a, b])) > clearance + reach:
                        continue
                    rows += [_segment_d2(px, py, (a[0], a[1]), (b[0], b[1]))
                             for px, py in verts[r]]
                    rows += [_segment_d2(p[0], p[1], e0, e1)
                             for p in (a, b) for e0, e1 in _edges(verts[r])]
            rules += [clearance] * len(rows)
        sep = float(objective.separation)
        if sep > 0:
            rings = [shapely.linearrings(route) for route in routes]
            for i in range(len(verts)):
                for j in range(len(verts)):
                    if i != j and shapely.distance(rings[i], rings[j]) <= sep + reach:
                        pair = [_segment_d2(px, py, e0, e1) for px, py in verts[i]
                                for e0, e1 in _edges(verts[j])]
                        rows += pair
                        rules += [sep] * len(pair)
        self.rules = np.asarray(rules, dtype=float)
        if not rows:
            self._fn = None
            self.g = ca.MX(0, 1)
            return
        self._fn = ca.Function("distances", [xs], [ca.vertcat(*rows)])
        self.g = self._fn(x)

    def bounds(self, center: np.ndarray) -> np.ndarray:
        """lbg for a solve around ``center``: ``(rule + 0.1 mm)²``, or the centre's own
        value where it is lower (never worse than the centre)."""
        if self._fn is None:
            return np.zeros(0)
        here = np.asarray(self._fn(center), dtype=float).ravel()
        return np.minimum((self.rules + _MARGIN) ** 2, here)


def _wall_segments(objective: PatrolObjective) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every edge of ∂M (outer rings and holes) as a pair of end points."""
    out = []
    for poly in shapely.get_parts(objective.world.free):
        for ring in [poly.exterior, *poly.interiors]:
            pts = np.asarray(ring.coords, dtype=float)[:, :2]
            out += [(pts[k], pts[k + 1]) for k in range(len(pts) - 1)]
    return out
