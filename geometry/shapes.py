"""Regular patrol shapes: triangles, squares and hexagons, traversed clockwise.

A patrol is given by its centroid, rotation ω and edge length s.  At ω = 0 edge 0
(vertex 0 → vertex 1) is the top edge and runs due east; ω turns the whole shape
counter-clockwise.  Since a regular n-gon repeats every 2π/n, ω in [0, 2π/n) covers
every placement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from .errors import ShapeError, describe
from .sensing import shape_sides

__all__ = ["Patrol", "patrol_vertices", "circumradius"]


def circumradius(n: int | np.ndarray, edge_length: float | np.ndarray) -> np.ndarray | float:
    """Distance from the centroid to each vertex of a regular n-gon of the given edge length."""
    return edge_length / (2.0 * np.sin(np.pi / n))


def patrol_vertices(n: int, centroid: np.ndarray, rotation: np.ndarray | float,
                    edge_length: np.ndarray | float) -> np.ndarray:
    """Vertices of regular n-gons in clockwise traversal order, vectorised.

    Parameters
    ----------
    n
        Number of sides (3, 4 or 6).
    centroid
        Array (..., 2) of centroids.
    rotation, edge_length
        Arrays broadcastable to ``centroid.shape[:-1]``.

    Returns
    -------
    ndarray
        (..., n, 2) vertices; vertex 0 first, clockwise.

    Examples
    --------
    The unit-circumradius triangle: at ω = 0 edge 0 is the top edge, running east.

    >>> patrol_vertices(3, np.zeros(2), 0.0, 3 ** 0.5).round(6).tolist()
    [[-0.866025, 0.5], [0.866025, 0.5], [0.0, -1.0]]
    >>> patrol_vertices(4, np.array([[0.0, 0.0], [5.0, 5.0]]), 0.0, 2.0).shape  # two squares
    (2, 4, 2)
    """
    centroid = np.asarray(centroid, dtype=float)
    rotation = np.asarray(rotation, dtype=float)[..., None]
    radius = np.asarray(circumradius(n, np.asarray(edge_length, dtype=float)))[..., None]
    k = np.arange(n)
    angle = rotation + math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n
    return np.stack(
        [centroid[..., 0:1] + radius * np.cos(angle), centroid[..., 1:2] + radius * np.sin(angle)],
        axis=-1,
    )


@dataclass(frozen=True)
class Patrol:
    """One robot's patrol: a regular polygon driven clockwise from vertex 0.

    Attributes
    ----------
    shape
        ``"tri"``, ``"sq"`` or ``"hex"``.
    centroid
        (x, y) in the map frame, metres.
    rotation
        ω, radians, counter-clockwise.
    edge_length
        s, metres, > 0.

    Examples
    --------
    A 2 m square centred on the origin, driven clockwise from its top-left corner:

    >>> sq = Patrol("sq", (0.0, 0.0), 0.0, 2.0)
    >>> sq.waypoints.round(12).tolist()
    [[-1.0, 1.0], [1.0, 1.0], [1.0, -1.0], [-1.0, -1.0]]
    >>> sq.n, round(sq.route.length, 9), round(sq.polygon.area, 9)
    (4, 8.0, 4.0)
    """

    shape: str
    centroid: tuple[float, float]
    rotation: float
    edge_length: float
    n: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "n", shape_sides(self.shape))
        try:
            cx, cy = (float(v) for v in self.centroid)
        except (TypeError, ValueError):
            raise ShapeError("patrol", "centroid", "a pair of numbers", describe(self.centroid)) from None
        object.__setattr__(self, "centroid", (cx, cy))
        for name, value in (("centroid", cx), ("centroid", cy), ("rotation", self.rotation),
                            ("edge_length", self.edge_length)):
            if not math.isfinite(value):
                raise ShapeError("patrol", name, "a finite number", describe(value))
        if self.edge_length <= 0:
            raise ShapeError("patrol", "edge_length", "a length > 0 m", describe(self.edge_length))

    @property
    def waypoints(self) -> np.ndarray:
        """(n, 2) vertices in traversal (clockwise) order, vertex 0 first; closing edge implied."""
        return patrol_vertices(self.n, np.array(self.centroid), self.rotation, self.edge_length)

    @property
    def headings(self) -> np.ndarray:
        """(n,) heading of edge k (vertex k → vertex k+1), radians in (−π, π]."""
        w = self.waypoints
        d = np.roll(w, -1, axis=0) - w
        return np.arctan2(d[:, 1], d[:, 0])

    @property
    def polygon(self) -> shapely.Polygon:
        """The patrol route as a shapely polygon (the path is its boundary)."""
        return shapely.Polygon(self.waypoints)

    @property
    def route(self) -> shapely.LinearRing:
        """The closed path the robot drives."""
        return shapely.LinearRing(self.waypoints)
