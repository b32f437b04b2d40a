"""The map as linear constraints of the robust solve: the half-planes of its convex hull
(or bounding box), and of the triangles of a constrained Delaunay triangulation."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import Polygon

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["Halfplanes", "map_halfplanes", "triangles"]

Halfplanes = tuple[np.ndarray, np.ndarray]


def map_halfplanes(world: Map | BaseGeometry, mode: str, max_facets: int) -> Halfplanes:
    """Unit normals H (K, 2) and offsets h (K,) with ``H·p ≤ h`` the hull (or box) of M.

    Notes
    -----
    The hull is the tightest convex set that holds all of M and keeps the problem a
    small QP.  A hull with more than ``max_facets`` edges is replaced by the hull of a
    buffered, simplified copy (still containing M), and by the bounding box if that does
    not get small enough.
    """
    free = getattr(world, "free", world)
    xmin, ymin, xmax, ymax = (float(v) for v in free.bounds)
    box = (np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]),
           np.array([-xmin, xmax, -ymin, ymax]))
    if mode == "box":
        return box
    hull = free.convex_hull
    if not isinstance(hull, Polygon) or hull.is_empty or hull.area <= 0:
        return box
    size = max(xmax - xmin, ymax - ymin)
    tol = 1e-3 * size
    while len(hull.exterior.coords) - 1 > max_facets and tol < 0.2 * size:
        hull = hull.buffer(tol, join_style="mitre").simplify(tol).convex_hull
        tol *= 2.0
    ring = np.asarray(hull.exterior.coords)[:-1]
    if ring.shape[0] > max_facets or ring.shape[0] < 3:
        return box
    # Counter-clockwise ring (shapely hulls are): the outward normal of edge p→q is
    # (dy, −dx).
    if Polygon(ring).exterior.is_ccw is False:
        ring = ring[::-1]
    q = np.roll(ring, -1, axis=0)
    d = q - ring
    nrm = np.stack([d[:, 1], -d[:, 0]], axis=-1)
    length = np.hypot(nrm[:, 0], nrm[:, 1])
    keep = length > 1e-12
    nrm = nrm[keep] / length[keep, None]
    return nrm, np.einsum("ij,ij->i", nrm, ring[keep])


def triangles(world: Map | BaseGeometry, max_pieces: int) -> list[Halfplanes] | None:
    """Half-planes of the triangles of a constrained Delaunay triangulation of M (None when
    there are more than ``max_pieces``)."""
    free = getattr(world, "free", world)
    tris = [g for g in shapely.get_parts(shapely.constrained_delaunay_triangles(free))
            if g.area > 0]
    if not tris or len(tris) > max_pieces:
        return None
    return [map_halfplanes(tri, "hull", 3) for tri in tris]
