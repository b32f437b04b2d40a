"""The map model: a boundary polygon minus obstacle polygons, validated when built.

:class:`Map` is in the map frame of REP 103 (x east, y north, metres);
:func:`map_from_polygons` checks a boundary and obstacles and builds one.  The file
readers of :mod:`geometry.maps` all end here.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import describe
from .reading import one_line_error
from .structure import Walls, check_obstacle_height

__all__ = ["GeoOrigin", "Map", "map_from_polygons"]


@dataclass(frozen=True)
class GeoOrigin:
    """Where the map frame sits on the Earth.

    Attributes
    ----------
    lat, lon
        WGS-84 latitude and longitude of the map origin, degrees.
    alt
        Ellipsoidal height of the map origin, metres.
    yaw_deg
        Angle of the map x-axis from east, counter-clockwise, degrees.
    """

    lat: float
    lon: float
    alt: float = 0.0
    yaw_deg: float = 0.0

    def to_dict(self) -> dict[str, float]:
        """The ``geo_origin`` mapping of the native YAML form, plain floats."""
        return {"lat": float(self.lat), "lon": float(self.lon),
                "alt": float(self.alt), "yaw_deg": float(self.yaw_deg)}


@dataclass(frozen=True)
class Map:
    """A patrol map: the free area M = boundary minus the union of the obstacles.

    Build one with :func:`map_from_polygons` or a loader rather than directly,
    so that it is validated.

    Attributes
    ----------
    boundary
        Outer limit, exterior ring counter-clockwise.
    obstacles
        Obstacle polygons (each counter-clockwise), inside the boundary; they may
        overlap each other and touch the boundary.
    free
        The free area M.  A MultiPolygon when obstacles cut the boundary apart.
    geo_origin
        Where the map frame sits on the Earth, or None.
    source
        Path the map was read from (or the name given to :func:`map_from_polygons`).
    resolution
        Grid cell size (m) of a ROS map, else None.
    notes
        What the reader noticed but accepted (for example keys it ignores), one line
        each, for a command to print; the library never prints them.
    walls
        The walls on the boundary and around the obstacles, or None when the map gives
        none (the ray tracer then uses :data:`~geometry.maps.structure.DEFAULT_WALLS`).
    obstacle_height_m
        Height of the obstacles, metres, or None when the map gives none (the ray tracer
        then uses :data:`~geometry.maps.structure.DEFAULT_OBSTACLE_HEIGHT_M`).
    """

    boundary: Polygon
    obstacles: tuple[Polygon, ...]
    free: Polygon | MultiPolygon
    geo_origin: GeoOrigin | None = None
    source: str = ""
    resolution: float | None = None
    notes: tuple[str, ...] = ()
    walls: Walls | None = None
    obstacle_height_m: float | None = None

    @property
    def area(self) -> float:
        """Area of the free space M, m²."""
        return float(self.free.area)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the boundary, metres."""
        xmin, ymin, xmax, ymax = self.boundary.bounds
        return float(xmin), float(ymin), float(xmax), float(ymax)

    def to_dict(self) -> dict[str, Any]:
        """The map in the native YAML form.

        Returns
        -------
        dict
            ``{"boundary": [[x, y], ...], "obstacles": [[[x, y], ...], ...]}`` plus
            ``"geo_origin": {lat, lon, alt, yaw_deg}`` when the map has one, and
            ``"walls"``, ``"obstacle_height_m"`` when it gives them.  Plain Python floats;
            rings are not closed (the first point is not repeated).
        """
        out: dict[str, Any] = {
            "boundary": _ring_list(self.boundary.exterior),
            "obstacles": [_ring_list(ob.exterior) for ob in self.obstacles],
        }
        if self.geo_origin is not None:
            out["geo_origin"] = self.geo_origin.to_dict()
        if self.walls is not None:
            out["walls"] = self.walls.to_dict()
        if self.obstacle_height_m is not None:
            out["obstacle_height_m"] = float(self.obstacle_height_m)
        return out


def _ring_list(ring: shapely.LinearRing) -> list[list[float]]:
    coords = np.asarray(ring.coords)[:-1, :2]
    return [[float(x), float(y)] for x, y in coords]


# --------------------------------------------------------------------------- checks


def ring_array(points: Any, source: str, field: str) -> np.ndarray:
    """Points as an (n, 2) float array without a repeated closing point."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise one_line_error(source, field, "a list of [x, y] points", describe(points)) from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise one_line_error(source, field, "a list of [x, y] points", describe(points))
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise one_line_error(source, f"{field}[{bad[0]}]", "finite coordinates",
                             describe(arr[bad[0]].tolist()))
    if len(arr) >= 2 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    distinct = len(np.unique(arr, axis=0)) if len(arr) else 0
    if distinct < 3:
        raise one_line_error(source, field, "a polygon of at least 3 distinct points",
                             f"{distinct} distinct points")
    return arr


def valid_polygon(arr: np.ndarray, source: str, field: str) -> Polygon:
    """The simple, non-degenerate polygon of ``arr``, counter-clockwise."""
    poly = Polygon(arr)
    if poly.is_valid and poly.area > 0.0:
        return shapely.orient_polygons(poly)
    extent = float(np.ptp(arr, axis=0).max())
    # A bow-tie also has zero signed area, so only a flat hull means collinear points.
    if poly.convex_hull.area <= 1e-12 * extent * extent:
        raise one_line_error(source, field, "a polygon with non-zero area",
                             "zero area (all points on one line)")
    raise one_line_error(source, field, "a simple polygon (edges must not cross)",
                         shapely.is_valid_reason(poly))


def polygonal(geom: shapely.Geometry) -> Polygon | MultiPolygon:
    """The areal part of an overlay result, as a Polygon or MultiPolygon."""
    if isinstance(geom, (Polygon, MultiPolygon)):
        return geom
    parts = [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]
    if len(parts) == 1:
        return parts[0]
    return MultiPolygon(parts)


def check_geo_origin(origin: Any, source: str, field: str = "geo_origin") -> GeoOrigin | None:
    """``origin`` if it is None or a GeoOrigin with finite values in range."""
    if origin is None:
        return None
    if not isinstance(origin, GeoOrigin):
        raise one_line_error(source, field, "a GeoOrigin", describe(origin))
    checks = (("lat", -90.0, 90.0), ("lon", -180.0, 180.0),
              ("alt", -math.inf, math.inf), ("yaw_deg", -math.inf, math.inf))
    for name, lo, hi in checks:
        value = getattr(origin, name)
        ok = (isinstance(value, numbers.Real) and not isinstance(value, bool)
              and math.isfinite(value) and lo <= value <= hi)
        if not ok:
            words = f"a finite number in [{lo:g}, {hi:g}]" if math.isfinite(lo) else "a finite number"
            raise one_line_error(source, f"{field}.{name}", words, describe(value))
    return origin


def assemble(boundary: Polygon, obstacles: Sequence[Polygon], obstacle_fields: Sequence[str],
             geo_origin: GeoOrigin | None, source: str, resolution: float | None = None) -> Map:
    """The map of checked polygons, once every obstacle is inside and some space is free."""
    shapely.prepare(boundary)
    for ob, field in zip(obstacles, obstacle_fields):
        if not boundary.covers(ob):
            outside = ob.difference(boundary).area
            raise one_line_error(source, field, "an obstacle inside the boundary",
                                 f"a polygon reaching outside it ({outside:.3g} m^2 outside)")
    if obstacles:
        free = polygonal(boundary.difference(shapely.union_all(list(obstacles))))
    else:
        free = boundary
    if free.is_empty or free.area <= 0.0:
        raise one_line_error(source, "obstacles", "some free space inside the boundary",
                             "obstacles covering the whole boundary")
    return Map(boundary=boundary, obstacles=tuple(obstacles), free=shapely.orient_polygons(free),
               geo_origin=geo_origin, source=source, resolution=resolution)


# --------------------------------------------------------------------------- facade


def map_from_polygons(boundary: Polygon | Sequence[Sequence[float]] | np.ndarray,
                      obstacles: Iterable[Polygon | Sequence[Sequence[float]] | np.ndarray] = (),
                      *, geo_origin: GeoOrigin | None = None, source: str = "map",
                      walls: Walls | None = None,
                      obstacle_height_m: float | None = None) -> Map:
    """Validate a boundary and obstacles and build a :class:`Map`.

    Parameters
    ----------
    boundary
        The outer limit: a shapely Polygon or a sequence of ``(x, y)`` points in
        metres, either winding; a repeated closing point is allowed.  Holes of a
        Polygon boundary are taken as extra obstacles.
    obstacles
        Obstacle polygons or point sequences, each inside the boundary (touching
        it is allowed; obstacles may overlap).
    geo_origin
        Where the map frame sits on the Earth, or None.
    source
        Name used as the source in error messages and kept in ``Map.source``.
    walls, obstacle_height_m
        The building in 3D, for the ray tracer only (:class:`~geometry.maps.structure.Walls`;
        metres > 0); None: not given.

    Returns
    -------
    Map
        The map, with every polygon oriented counter-clockwise.

    Raises
    ------
    MapError
        Fewer than 3 distinct points, non-finite coordinates, a self-intersecting
        or zero-area polygon, an obstacle outside the boundary, no free space left,
        or a geo_origin out of range.

    Examples
    --------
    A 10 m square room with a 2 m square pillar:

    >>> room = map_from_polygons([(0, 0), (10, 0), (10, 10), (0, 10)],
    ...                          [[(2, 2), (4, 2), (4, 4), (2, 4)]])
    >>> room.area
    96.0
    >>> room.bounds
    (0.0, 0.0, 10.0, 10.0)
    >>> map_from_polygons([(0, 0), (1, 0)])
    Traceback (most recent call last):
    ...
    geometry.errors.MapError: map: boundary: expected a polygon of at least 3 distinct points, found 2 distinct points
    """
    source = str(source)
    holes: list[Any] = []
    if isinstance(boundary, Polygon):
        holes = [np.asarray(r.coords) for r in boundary.interiors]
        boundary = np.asarray(boundary.exterior.coords) if not boundary.is_empty else np.empty((0, 2))
    outer = valid_polygon(ring_array(boundary, source, "boundary"), source, "boundary")
    polys: list[Polygon] = []
    fields: list[str] = []
    for i, ob in enumerate([*obstacles, *holes]):
        field = f"obstacles[{i}]"
        if isinstance(ob, Polygon):
            if len(ob.interiors):
                raise one_line_error(source, field, "an obstacle polygon without holes",
                                     f"a polygon with {len(ob.interiors)} holes")
            ob = np.asarray(ob.exterior.coords) if not ob.is_empty else np.empty((0, 2))
        polys.append(valid_polygon(ring_array(ob, source, field), source, field))
        fields.append(field)
    origin = check_geo_origin(geo_origin, source)
    if walls is not None and not isinstance(walls, Walls):
        raise one_line_error(source, "walls", "a Walls", describe(walls))
    height = check_obstacle_height(obstacle_height_m, source)
    world = assemble(outer, polys, fields, origin, source)
    if walls is None and height is None:
        return world
    return dataclasses.replace(world, walls=walls, obstacle_height_m=height)
