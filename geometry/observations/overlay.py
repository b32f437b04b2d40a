"""Snap-rounded overlays: the shapely intersections, differences and unions of the
observation geometry, kept polygonal."""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["EMPTY", "GRID", "areal", "difference", "intersection", "union"]

#: The empty result.
EMPTY = shapely.Polygon()
#: Grid of GEOS's snap-rounding overlay, metres, used by every overlay here.  Observations
#: share edges and rays by construction (a turn's sector starts on the ray where the
#: previous edge's parallelogram ends); the floating overlay is not robust on such input
#: (docs/notes-geometry.md), snap rounding is.  1 nm is far below any distance that
#: matters, and keeps map-frame coordinates up to ~1e6 m exact in a double.
GRID = 1e-9


def areal(geoms: np.ndarray) -> np.ndarray:
    """Keep only the polygonal part of each result.

    Shapes that touch along an edge or at a point intersect in lines and points as well;
    those carry no area, and a mixed-dimension collection cannot enter a later overlay.
    """
    mixed = np.flatnonzero(shapely.get_type_id(geoms) == 7)
    for k in mixed:
        parts = shapely.get_parts(geoms[k])
        polys = parts[np.isin(shapely.get_type_id(parts), (3, 6))]
        geoms[k] = shapely.union_all(polys, grid_size=GRID) if len(polys) else EMPTY
    line_like = np.isin(shapely.get_type_id(geoms), (0, 1, 2, 4, 5))
    geoms[line_like] = EMPTY
    return geoms


def intersection(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise polygonal intersection of two geometry arrays."""
    return areal(np.asarray(shapely.intersection(a, b, grid_size=GRID), dtype=object))


def difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise polygonal difference ``a - b`` of two geometry arrays."""
    return areal(np.asarray(shapely.difference(a, b, grid_size=GRID), dtype=object))


def union(geoms: np.ndarray) -> shapely.Geometry:
    """The union of the non-empty geometries (empty if there are none)."""
    geoms = geoms[~shapely.is_empty(geoms)]
    if len(geoms) == 0:
        return EMPTY
    return shapely.union_all(geoms, grid_size=GRID)
