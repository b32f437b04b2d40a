"""Conservative conditioning of a raster map: fewer vertices, never more free space.

A ROS map's free area is a union of pixels, so its outline is a staircase with a
vertex at every pixel corner, and the planner's evaluator pays for every one of them.
:func:`condition_map` gives the planning map once, before the search:

* **Inside the free cells.**  The outline is simplified inward only: a vertex is
  dropped only where the triangle it spans with its neighbours lies in the free
  space (a corner whose interior angle is at most 180 degrees, with no other vertex
  in the triangle), so each step cuts free space away and none is added.
* **Within one cell.**  A vertex is dropped only while the stretch of the original
  outline that the new edge replaces stays within ``resolution`` of that edge; so
  the outlines are within one cell of each other, both ways (Hausdorff distance).
* **Specks.**  An obstacle smaller than ``speck_size`` (its bounding box's longer
  side) becomes its bounding box, which contains it: a speck is never dropped, the
  clearance is kept from all of it, and it costs four vertices.  Only around specks
  can the outline be further than a cell from the raw one (at most the speck's size).
* **Rounded.**  Coordinates are rounded to ``digits`` decimals (1 µm) before the
  simplification, the same rounding ``plan.yaml`` applies, so the outline a plan
  file states is the one planned, and it is inside the rounded free cells exactly.

The subset and the distance hold by construction; the tests check both.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import describe
from .model import Map, polygonal
from .reading import one_line_error

__all__ = ["ConditionReport", "condition_map", "round_geometry", "simplify_inward"]

#: Decimals of the metre kept in coordinates (1 µm), as plan.yaml writes them.
DIGITS = 6


def round_geometry(geom: shapely.Geometry, digits: int = DIGITS) -> shapely.Geometry:
    """``geom`` with every coordinate rounded as Python's ``round(x, digits)`` does.

    The same rounding as the plan file's, so that writing the result changes nothing.
    """
    def rnd(coords: np.ndarray) -> np.ndarray:
        flat = [0.0 if r == 0 else r for r in (round(float(v), digits) for v in coords.ravel())]
        return np.asarray(flat, dtype=float).reshape(coords.shape)
    return shapely.transform(geom, rnd)


# --------------------------------------------------------------------------- inward simplification


class _Grid:
    """Points bucketed by square cells, to find those near a segment fast."""

    def __init__(self, points: np.ndarray, cell: float) -> None:
        self.cell = cell
        self.points = points
        self.buckets: dict[tuple[int, int], set[int]] = {}
        keys = np.floor(points / cell).astype(np.int64).tolist()
        for i, key in enumerate(keys):
            self.buckets.setdefault((key[0], key[1]), set()).add(i)

    def remove(self, i: int) -> None:
        kx, ky = np.floor(self.points[i] / self.cell).astype(np.int64).tolist()
        self.buckets[(kx, ky)].discard(i)

    def near(self, a: np.ndarray, b: np.ndarray) -> set[int]:
        """The points within one cell of segment ab (and some further ones)."""
        steps = max(1, int(math.ceil(2.0 * float(np.hypot(*(b - a))) / self.cell)))
        t = np.linspace(0.0, 1.0, steps + 1)[:, None]
        keys = np.unique(np.floor((a + t * (b - a)) / self.cell).astype(np.int64), axis=0)
        found: set[int] = set()
        for kx, ky in keys.tolist():
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    found |= self.buckets.get((kx + dx, ky + dy), set())
        return found


def _farthest(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from the points p (k, 2) to segment ab."""
    d = b - a
    dd = float(d @ d)
    t = np.clip(((p - a) @ d) / dd, 0.0, 1.0) if dd > 0 else np.zeros(len(p))
    return float(np.max(np.hypot(*(p - a - t[:, None] * d).T)))


def _in_triangle(q: np.ndarray, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Which points q (k, 2) lie in the closed triangle uvw (counter-clockwise)."""
    def side(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return (b[0] - a[0]) * (q[:, 1] - a[1]) - (b[1] - a[1]) * (q[:, 0] - a[0])
    lo = np.minimum(np.minimum(u, v), w)
    hi = np.maximum(np.maximum(u, v), w)
    # The box test matters only for a flat triangle, whose three sides are one line.
    in_box = (q >= lo).all(axis=1) & (q <= hi).all(axis=1)
    return in_box & (side(u, v) >= 0) & (side(v, w) >= 0) & (side(w, u) >= 0)


class _Decimator:
    """Drops ring vertices, cheapest first, while the result stays inside and close."""

    def __init__(self, rings: list[np.ndarray], fixed: np.ndarray, tol: float) -> None:
        self.xy = np.concatenate(rings)
        sizes = np.array([len(r) for r in rings])
        self.first = np.repeat(np.cumsum(sizes) - sizes, sizes)   # ring start per vertex
        self.size = np.repeat(sizes, sizes)                         # ring length per vertex
        self.ring = np.repeat(np.arange(len(rings)), sizes)
        self.live = sizes.copy()                                    # live vertices per ring
        local = np.arange(len(self.xy)) - self.first
        self.next = self.first + (local + 1) % self.size
        self.prev = self.first + (local - 1) % self.size
        self.alive = np.ones(len(self.xy), dtype=bool)
        self.tol = tol
        # Fixed points (specks' corners) block cuts too; they never go.
        self.grid = _Grid(np.concatenate([self.xy, fixed]) if len(fixed) else self.xy, 2.0 * tol)
        self.version = np.zeros(len(self.xy), dtype=np.int64)

    def _chain(self, u: int, w: int) -> np.ndarray:
        """Original vertices from u to w along their ring, both ends included."""
        f, n = int(self.first[u]), int(self.size[u])
        lo, hi = u - f, w - f
        if hi < lo:
            hi += n
        return self.xy[f + np.arange(lo, hi + 1) % n]

    def cost(self, v: int) -> float:
        """Distance the outline moves if v goes, or inf when v must stay."""
        if self.live[self.ring[v]] <= 3:
            return math.inf
        u, w = int(self.prev[v]), int(self.next[v])
        pu, pv, pw = self.xy[u], self.xy[v], self.xy[w]
        turn = (pv[0] - pu[0]) * (pw[1] - pv[1]) - (pv[1] - pu[1]) * (pw[0] - pv[0])
        if turn < 0 or (turn == 0 and float((pv - pu) @ (pw - pv)) <= 0):
            return math.inf       # a reflex corner (would add area), or a spike
        far = _farthest(self._chain(u, w), pu, pw)
        if far > self.tol:
            return math.inf
        near = np.fromiter(self.grid.near(pu, pw) - {u, v, w}, dtype=np.int64)
        if len(near) and _in_triangle(self.grid.points[near], pu, pv, pw).any():
            return math.inf       # the cut would cross or touch another edge
        return far

    def run(self) -> None:
        heap = [(c, v, 0) for v in range(len(self.xy)) if (c := self.cost(v)) < math.inf]
        heapq.heapify(heap)
        while heap:
            _, v, ver = heapq.heappop(heap)
            if not self.alive[v] or ver != self.version[v]:
                continue
            c = self.cost(v)     # a neighbour's removal elsewhere may block it now
            if c == math.inf:
                continue
            u, w = int(self.prev[v]), int(self.next[v])
            self.alive[v] = False
            self.grid.remove(v)
            self.next[u], self.prev[w] = w, u
            self.live[self.ring[v]] -= 1
            for k in (u, w):
                self.version[k] += 1
                ck = self.cost(k)
                if ck < math.inf:
                    heapq.heappush(heap, (ck, k, int(self.version[k])))

    def rings(self) -> list[np.ndarray]:
        out = []
        for f in np.unique(self.first):
            v = int(f) if self.alive[f] else int(np.flatnonzero(self.alive & (self.first == f))[0])
            ring = [v]
            k = int(self.next[v])
            while k != v:
                ring.append(k)
                k = int(self.next[k])
            out.append(self.xy[ring])
        return out


def simplify_inward(free: Polygon, tol: float, fixed: np.ndarray | None = None
                    ) -> tuple[Polygon, int]:
    """``free`` with outline vertices dropped, staying inside it and within ``tol``.

    Parameters
    ----------
    free
        A valid polygon (holes allowed).
    tol
        How far the new outline may lie from the old one (both ways), metres.
    fixed
        (k, 2) points that no cut may enclose (the corners of obstacles kept apart).

    Returns
    -------
    (Polygon, int)
        The simplified polygon, a subset of ``free``, and its vertex count.

    Examples
    --------
    A staircase of unit steps becomes its inner diagonal:

    >>> stairs = Polygon([(0, 0), (4, 0), (4, 1), (3, 1), (3, 2), (2, 2), (2, 3),
    ...                   (1, 3), (1, 4), (0, 4)])
    >>> poly, n = simplify_inward(stairs, 1.0)
    >>> n, poly.within(stairs), round(stairs.area - poly.area, 6)
    (3, True, 2.0)
    """
    free = shapely.orient_polygons(free)   # exterior CCW, holes CW: free on the left
    rings = [np.asarray(r.coords)[:-1, :2] for r in (free.exterior, *free.interiors)]
    fixed = np.empty((0, 2)) if fixed is None else np.asarray(fixed, dtype=float).reshape(-1, 2)
    dec = _Decimator(rings, fixed, tol)
    dec.run()
    out = dec.rings()
    poly = Polygon(out[0], out[1:])
    return poly, int(sum(len(r) for r in out))


# --------------------------------------------------------------------------- the planning map


@dataclass(frozen=True)
class ConditionReport:
    """What :func:`condition_map` did: vertex counts and the specks boxed."""

    vertices_before: int
    vertices_after: int
    specks: int
    area_before: float
    area_after: float


def _vertices(geom: shapely.Geometry) -> int:
    """Distinct vertices (a ring's closing point not counted twice)."""
    return int(shapely.get_num_coordinates(geom)) - int(
        sum(1 + len(p.interiors) for p in shapely.get_parts(geom)))


def condition_map(world: Map, *, speck_size: float = 1.0) -> tuple[Map, ConditionReport]:
    """The planning map of a raster map: simplified inward, specks boxed, rounded.

    Parameters
    ----------
    world
        A map; only a raster map (``resolution`` set, e.g. a ROS map) is changed.
    speck_size
        Obstacles whose bounding box's longer side is below this (metres) become that
        box.  ``plan-routes`` passes twice the clearance: a speck narrower than a
        robot.  0 boxes none.

    Returns
    -------
    (Map, ConditionReport)
        The planning map (its ``free`` inside ``world.free`` rounded to 1 µm, its
        outline within one ``resolution`` of the raw one except around boxed specks),
        and the vertex counts before and after.  A map without ``resolution`` comes
        back unchanged.

    Raises
    ------
    MapError
        ``speck_size`` negative or not finite.

    Notes
    -----
    Run once per map, before the search: the evaluator's time per candidate grows
    with the number of outline segments.  Only the largest part is kept if the specks'
    boxes cut the free area apart.
    """
    if not (isinstance(speck_size, (int, float)) and math.isfinite(speck_size)
            and speck_size >= 0):
        raise one_line_error("condition_map", "speck_size", "a finite number >= 0",
                             describe(speck_size))
    before = _vertices(world.free)
    report = ConditionReport(before, before, 0, world.area, world.area)
    if world.resolution is None:
        return world, report
    parts = [round_geometry(p) for p in shapely.get_parts(world.free)]
    space = max(parts, key=lambda g: g.area)
    holes = [Polygon(r) for r in space.interiors]
    specks = [h for h in holes if max(np.ptp(np.asarray(h.exterior.coords), axis=0)) < speck_size]
    kept = [h.exterior for h in holes
            if max(np.ptp(np.asarray(h.exterior.coords), axis=0)) >= speck_size]
    boxes = [shapely.box(*h.bounds) for h in specks]
    corners = (np.concatenate([np.asarray(b.exterior.coords)[:-1] for b in boxes])
               if boxes else np.empty((0, 2)))
    # The specks' own pixel corners would block cuts near them; their boxes' corners
    # (which are pixel corners too) block instead.
    simple, _ = simplify_inward(Polygon(space.exterior, kept), world.resolution, corners)
    free = simple.difference(shapely.union_all(boxes)) if boxes else simple
    free = polygonal(free)
    if isinstance(free, MultiPolygon):
        free = max(free.geoms, key=lambda g: g.area)
    free = shapely.orient_polygons(free)
    conditioned = Map(boundary=shapely.orient_polygons(Polygon(free.exterior)),
                      obstacles=tuple(shapely.orient_polygons(Polygon(r)) for r in free.interiors),
                      free=free, geo_origin=world.geo_origin, source=world.source,
                      resolution=world.resolution, notes=world.notes)
    return conditioned, ConditionReport(before, _vertices(free), len(specks), world.area,
                                        float(free.area))
