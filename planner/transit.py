"""Transits: a short collision-free path for one robot between two points of the map.

A schedule moves each robot from its route of one phase to its route of the next.
The transit must keep the robot clearance from every wall and obstacle, measured as a
true distance, like the routes themselves.

The path is found in two steps: a shortest path on a grid of the free space eroded
by the clearance (8-connected, Dijkstra of ``scipy.sparse.csgraph``), then string
pulling: from each kept point the path jumps to the farthest later point that the
robot can reach in a straight line with the clearance, tested exactly
(``shapely.dwithin`` against the walls).  The result is any-angle and close to the
visibility-graph optimum; a visibility graph itself costs O(n²) exact segment tests
over the thousands of obstacle corners of a SLAM map.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from geometry.errors import InputError, describe
from geometry.maps import Map

__all__ = ["TransitSpace", "transit_path", "path_length"]

_QUAD_SEGS = 4          # chords per quarter circle of the eroded outline
_MAX_CELLS = 400_000     # grid cells at most, whatever the map's size
_NEAREST = 48            # grid nodes tried when joining an end point to the grid


@dataclass(frozen=True)
class TransitSpace:
    """The free space of one map prepared for transits at one clearance.

    Build it once with :meth:`build` and reuse it for every transit of a schedule.

    Attributes
    ----------
    free
        The map's free area M.
    walls
        The boundary of M (outline and obstacles), prepared for distance tests.
    clearance
        The distance every transit keeps from the walls, metres.
    nodes
        (n, 2) grid points, each at least clearance + one cell from the walls.
    graph
        (n, n) sparse matrix of the grid's 8-connected edges, weighted by length.
    cell
        Grid spacing, metres.
    corners
        (m, 2) vertices of M eroded by a little more than the clearance: the points a
        shortest path bends at.
    """

    free: shapely.Geometry
    walls: shapely.Geometry
    clearance: float
    nodes: np.ndarray
    graph: object
    cell: float
    corners: np.ndarray

    @classmethod
    def build(cls, world: Map, clearance: float, *, cell: float | None = None) -> TransitSpace:
        """Prepare ``world`` for transits keeping ``clearance`` metres from its walls.

        Parameters
        ----------
        world
            The map.
        clearance
            Distance to keep from walls and obstacles, metres (>= 0).
        cell
            Grid spacing; default a fifth of the clearance, coarsened so that the grid
            has at most 400,000 cells, and at least 5 cm.  Nodes keep a cell more than
            the clearance from the walls, so a coarse grid closes passages a robot
            could drive (half the clearance cut 40 % of a cluttered site off).
        """
        if not math.isfinite(clearance) or clearance < 0:
            raise InputError("transit", "clearance", "a distance >= 0 m", describe(clearance))
        free = world.free
        if cell is None:
            cell = max(0.05, clearance / 5, math.sqrt(free.area / _MAX_CELLS))
        if not math.isfinite(cell) or cell <= 0:
            raise InputError("transit", "cell", "a grid spacing > 0 m", describe(cell))
        walls = free.boundary
        shapely.prepare(walls)
        shapely.prepare(free)
        radius = _safe_radius(clearance)
        eroded = free.buffer(-radius, quad_segs=_QUAD_SEGS) if radius > 0 else free
        nodes = _grid_nodes(eroded, cell, cell)
        corners = _bends(eroded)
        return cls(free=free, walls=walls, clearance=float(clearance), nodes=nodes,
                   graph=_grid_graph(nodes, cell), cell=float(cell), corners=corners)

    def clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Per segment a[i] → b[i], whether it lies in M at least the clearance from the walls."""
        segments = shapely.linestrings(np.stack([a, b], axis=1))
        inside = shapely.covers(self.free, segments)
        near = shapely.dwithin(self.walls, segments, self.clearance) if self.clearance > 0 else (
            np.zeros(len(segments), dtype=bool))
        # dwithin is inclusive: a segment exactly at the clearance counts as near,
        # so a kept segment is strictly farther than the clearance, or the clearance is 0.
        return np.asarray(inside & ~near, dtype=bool)


def _safe_radius(clearance: float) -> float:
    # A polygonal erosion's arcs are chords, which come closer to the corner they round
    # than the radius; growing the radius by 1/cos(half a chord's angle) keeps every
    # chord point at least the clearance away; the micrometre keeps the chords strictly
    # farther, as the exact test demands.
    return clearance / math.cos(math.pi / (4 * _QUAD_SEGS)) + 1e-6 if clearance > 0 else 0.0


def _grid_nodes(eroded: shapely.Geometry, margin: float, cell: float) -> np.ndarray:
    # Nodes at least one cell inside the eroded space, so that an edge to a neighbour
    # (at most √2 cells long) stays in it without a segment test.
    inner = eroded.buffer(-margin, quad_segs=_QUAD_SEGS)
    if inner.is_empty:
        return np.empty((0, 2))
    x0, y0, x1, y1 = inner.bounds
    xs = np.arange(x0, x1 + cell, cell)
    ys = np.arange(y0, y1 + cell, cell)
    gx, gy = np.meshgrid(xs, ys)
    keep = shapely.contains_xy(inner, gx, gy)
    return np.column_stack([gx[keep], gy[keep]])


def _grid_graph(nodes: np.ndarray, cell: float) -> object:
    n = len(nodes)
    if n == 0:
        return coo_matrix((0, 0)).tocsr()
    ij = np.rint((nodes - nodes.min(axis=0)) / cell).astype(np.int64)
    width = int(ij[:, 0].max()) + 3
    key = (ij[:, 1] + 1) * width + (ij[:, 0] + 1)
    order = np.argsort(key)
    sorted_key = key[order]
    rows, cols, lengths = [], [], []
    for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
        target = key + dy * width + dx
        pos = np.clip(np.searchsorted(sorted_key, target), 0, n - 1)
        hit = sorted_key[pos] == target
        rows.append(np.nonzero(hit)[0])
        cols.append(order[pos[hit]])
        lengths.append(np.full(int(hit.sum()), cell * math.hypot(dx, dy)))
    r, c, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(lengths)
    both = coo_matrix((np.concatenate([w, w]), (np.concatenate([r, c]), np.concatenate([c, r]))),
                      shape=(n, n))
    return both.tocsr()


def _point(name: str, value: Sequence[float]) -> np.ndarray:
    try:
        p = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError("transit", name, "a finite point (x, y)", describe(value)) from None
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise InputError("transit", name, "a finite point (x, y)", describe(value))
    return p


def _joins(space: TransitSpace, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grid nodes reachable from ``p`` in a straight line with the clearance, and their lengths."""
    if len(space.nodes) == 0:
        return np.empty(0, dtype=np.int64), np.empty(0)
    d = np.hypot(*(space.nodes - p).T)
    near = np.argsort(d)[:_NEAREST]
    ok = space.clear(np.repeat(p[None, :], len(near), axis=0), space.nodes[near])
    return near[ok], d[near[ok]]


def _grid_route(space: TransitSpace, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    ia, da = _joins(space, a)
    ib, db = _joins(space, b)
    if len(ia) == 0 or len(ib) == 0:
        return None
    dist, pred, source = dijkstra(space.graph, indices=ia, return_predecessors=True,
                                  min_only=True)
    # Each goal join's total: the grid distance, plus the start join of the grid
    # node the search reached it from, plus the goal join itself.
    start_join = np.full(len(space.nodes), np.inf)
    start_join[ia] = da
    reached = source[ib]
    total = np.where(reached >= 0, dist[ib] + db + start_join[np.maximum(reached, 0)], np.inf)
    best = int(np.argmin(total))
    if not np.isfinite(total[best]):
        return None
    chain = [int(ib[best])]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    return np.vstack([a, space.nodes[chain[::-1]], b])


def _pull(space: TransitSpace, points: np.ndarray) -> np.ndarray:
    """String pulling: from each kept point, the farthest later point in clear sight."""
    kept = [0]
    i, last = 0, len(points) - 1
    while i < last:
        later = np.arange(i + 1, last + 1)
        ok = space.clear(np.repeat(points[i][None, :], len(later), axis=0), points[later])
        # The next grid point is always in sight (grid edges keep a cell of margin),
        # except at the ends, whose joins were tested when they were chosen.
        j = int(later[np.nonzero(ok)[0][-1]]) if ok.any() else i + 1
        kept.append(j)
        i = j
    return points[kept]


def _bends(eroded: shapely.Geometry) -> np.ndarray:
    """Vertices of the eroded free space where its boundary turns away from free space.

    A shortest path bends only there (around the rounded corners of obstacles and
    walls); the other vertices can be left out of the visibility search.
    """
    if eroded.is_empty:
        return np.empty((0, 2))
    rings = shapely.get_rings(shapely.get_parts(shapely.orient_polygons(eroded)))
    keep = []
    for ring in rings:
        xy = shapely.get_coordinates(ring)[:-1]
        before, after = xy - np.roll(xy, 1, axis=0), np.roll(xy, -1, axis=0) - xy
        # Free space lies left of every ring once oriented: a right turn is a reflex
        # corner of free space.
        turn = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
        keep.append(xy[turn < 0])
    return np.vstack(keep) if keep else np.empty((0, 2))


def _tighten(space: TransitSpace, path: np.ndarray) -> np.ndarray:
    """The shortest path through the pulled path's points and the corners near its bends.

    A grid path bends at grid points a cell or two off the corners it rounds; a
    shortest path bends at the corners of the eroded free space.  A small visibility
    graph over the path's own points (so the pulled path stays available) and the
    corners within reach of its bends finds it.
    """
    if len(path) < 3 or len(space.corners) == 0:
        return path
    reach = 2 * (_safe_radius(space.clearance) + space.cell) + space.cell
    gap = np.hypot(*(space.corners[:, None, :] - path[None, 1:-1, :]).transpose(2, 0, 1))
    near = space.corners[(gap <= reach).any(axis=1)]
    nodes = np.vstack([path, near])
    i, j = np.triu_indices(len(nodes), k=1)
    ok = space.clear(nodes[i], nodes[j])
    i, j = i[ok], j[ok]
    w = np.hypot(*(nodes[i] - nodes[j]).T)
    n = len(nodes)
    graph = coo_matrix((np.concatenate([w, w]), (np.concatenate([i, j]), np.concatenate([j, i]))),
                       shape=(n, n)).tocsr()
    goal = len(path) - 1
    _, pred = dijkstra(graph, indices=0, return_predecessors=True)
    chain = [goal]
    while pred[chain[-1]] >= 0:
        chain.append(int(pred[chain[-1]]))
    return nodes[chain[::-1]]


def path_length(path: np.ndarray) -> float:
    """Length of a polyline given as (k, 2) points, metres."""
    return float(np.hypot(*np.diff(np.asarray(path, dtype=float), axis=0).T).sum())


def transit_path(world: Map | TransitSpace, start: Sequence[float], goal: Sequence[float], *,
                 clearance: float = 0.5) -> np.ndarray:
    """A short path from ``start`` to ``goal`` keeping ``clearance`` from every wall.

    Parameters
    ----------
    world
        The map, or a :class:`TransitSpace` built from it (faster for many transits;
        its clearance is used and ``clearance`` is ignored).
    start, goal
        End points (x, y) in the map frame, each at least the clearance inside M.
    clearance
        Distance to keep from walls and obstacles, metres.

    Returns
    -------
    numpy.ndarray
        (k, 2) waypoints from ``start`` to ``goal`` inclusive, k >= 2.  Every segment
        lies in M and farther than the clearance from its boundary (exact distance).

    Raises
    ------
    InputError
        A bad point or clearance, or no such path (an end point too close to a wall,
        or the two in parts of M that a robot with this clearance cannot pass between).

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> hall = map_from_polygons([[0, 0], [20, 0], [20, 10], [0, 10]],
    ...                          [[[9, 0], [11, 0], [11, 8], [9, 8]]])
    >>> path = transit_path(hall, (5, 2), (15, 2), clearance=0.5)
    >>> import shapely
    >>> bool(shapely.distance(shapely.LineString(path), hall.free.boundary) >= 0.5)
    True
    >>> round(path_length(path), 1)
    17.5
    """
    space = world if isinstance(world, TransitSpace) else TransitSpace.build(world, clearance)
    a, b = _point("start", start), _point("goal", goal)
    if bool(space.clear(a[None, :], b[None, :])[0]):
        return np.vstack([a, b])
    route = _grid_route(space, a, b)
    if route is None:
        raise InputError("transit", "goal",
                         f"a point reachable from {tuple(np.round(a, 3))} keeping "
                         f"{space.clearance:g} m from the walls",
                         f"{tuple(np.round(b, 3))}, which is not")
    return _tighten(space, _pull(space, route))
