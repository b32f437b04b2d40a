"""GeoJSON maps: one Polygon in lon/lat, holes as obstacles, read and written.

Positions are converted to the map frame through East-North-Up at the map's
:class:`~geometry.maps.GeoOrigin` (see :mod:`geometry.maps.geodesy`).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..atomic import atomic_write_text
from ..errors import describe
from .geodesy import geodetic_to_map, map_to_geodetic
from .model import GeoOrigin, Map, assemble, check_geo_origin, ring_array, valid_polygon
from .reading import PathLike, join_field, one_line_error, read_text

__all__ = ["load_geojson", "write_geojson"]

#: Rings of [lon, lat] or [lon, lat, alt] positions, as the schema checked them.
_Rings = list[list[list[float]]]


# --------------------------------------------------------------------------- the document


def _read_document(path: PathLike) -> dict[str, Any]:
    source = str(path)
    text = read_text(path)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise one_line_error(source, f"line {exc.lineno}, column {exc.colno}", "valid JSON",
                             exc.msg) from None
    if not isinstance(doc, dict):
        raise one_line_error(source, "", "a GeoJSON object", f"a {type(doc).__name__}: {describe(doc)}")
    return doc


def _geojson_parts(doc: dict[str, Any], source: str) -> tuple[dict[str, Any], str, Any, str]:
    """The geometry object, its field prefix, and the feature properties (with their prefix)."""
    kind = doc.get("type")
    if kind == "FeatureCollection":
        features = doc.get("features")
        if not isinstance(features, list):
            raise one_line_error(source, "features", "a list of features", describe(features))
        if len(features) != 1:
            raise one_line_error(source, "features", "exactly one feature", f"{len(features)} features")
        feature = features[0]
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            raise one_line_error(source, "features[0].type", "a Feature",
                                 describe(feature.get("type") if isinstance(feature, dict) else feature))
        geometry = feature.get("geometry")
        prefix, props, props_field = "features[0].geometry", feature.get("properties"), "features[0].properties"
    elif kind == "Feature":
        geometry = doc.get("geometry")
        prefix, props, props_field = "geometry", doc.get("properties"), "properties"
    elif kind in ("Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString",
                  "MultiLineString", "GeometryCollection"):
        geometry, prefix, props, props_field = doc, "", None, ""
    else:
        raise one_line_error(source, "type",
                             "a GeoJSON Polygon, MultiPolygon, Feature or FeatureCollection",
                             describe(kind))
    if not isinstance(geometry, dict):
        raise one_line_error(source, prefix, "a Polygon or MultiPolygon geometry", describe(geometry))
    if geometry.get("type") not in ("Polygon", "MultiPolygon"):
        raise one_line_error(source, join_field(prefix, ("type",)), "Polygon or MultiPolygon",
                             describe(geometry.get("type")))
    return geometry, prefix, props, props_field


def _rings(geometry: dict[str, Any], source: str, prefix: str) -> tuple[_Rings, Callable[[int], str]]:
    """The rings of the one polygon, and the field name of ring k."""
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import multipolygon_coords, polygon_coords  # noqa: PLC0415

    coords_field = join_field(prefix, ("coordinates",))
    if geometry["type"] == "Polygon":
        rings = polygon_coords(geometry.get("coordinates"), source, prefix)

        def field_of(k: int) -> str:
            return f"{coords_field}[{k}]"
    else:
        parts = multipolygon_coords(geometry.get("coordinates"), source, prefix)
        if len(parts) > 1:
            areas = [Polygon(np.asarray(p[0])[:, :2]).area for p in parts]
            raise one_line_error(source, coords_field, "a single polygon",
                                 f"{len(parts)} disjoint polygons (the largest is part {int(np.argmax(areas))})")
        rings = parts[0]

        def field_of(k: int) -> str:
            return f"{coords_field}[0][{k}]"
    return rings, field_of


def _check_lonlat(rings: _Rings, source: str, field_of: Callable[[int], str]) -> None:
    for k, ring in enumerate(rings):
        arr = np.asarray([p[:2] for p in ring], dtype=float)
        bad = np.flatnonzero((np.abs(arr[:, 0]) > 180.0) | (np.abs(arr[:, 1]) > 90.0))
        if bad.size:
            raise one_line_error(source, f"{field_of(k)}[{bad[0]}]",
                                 "[lon, lat] with |lon| <= 180 and |lat| <= 90", describe(ring[bad[0]]))


def _origin(geo_origin: GeoOrigin | None, doc: dict[str, Any], props: Any, props_field: str,
            outer: np.ndarray, outer_field: str, source: str) -> GeoOrigin:
    """The map origin: the argument, else the document's, else the feature's, else the
    lon/lat centroid of the ``outer`` ring."""
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import GeoOriginModel, geo_origin_kind, validate  # noqa: PLC0415

    if geo_origin is not None:
        return check_geo_origin(geo_origin, source)
    if "geo_origin" in doc:
        return validate(GeoOriginModel, doc["geo_origin"], source, geo_origin_kind, "geo_origin").build()
    if isinstance(props, dict) and "geo_origin" in props:
        return validate(GeoOriginModel, props["geo_origin"], source, geo_origin_kind,
                        f"{props_field}.geo_origin").build()
    centre = valid_polygon(outer, source, outer_field).centroid
    return GeoOrigin(lat=float(centre.y), lon=float(centre.x))


# --------------------------------------------------------------------------- reading and writing


def load_geojson(path: PathLike, geo_origin: GeoOrigin | None = None) -> Map:
    """Read a map from GeoJSON: one Polygon in lon/lat, holes as obstacles.

    Parameters
    ----------
    path
        The GeoJSON file.
    geo_origin
        Overrides any origin in the file.

    Returns
    -------
    Map
        The map, with ``geo_origin`` set to the origin used.

    Raises
    ------
    MapError
        Missing or undecodable file, invalid JSON (with line and column), a
        geometry that is not a Polygon/MultiPolygon, several disjoint polygons,
        bad coordinates, or an invalid polygon.

    Notes
    -----
    The file holds a bare Polygon or MultiPolygon geometry, a Feature with one, or
    a FeatureCollection with exactly one such Feature.  Coordinates are
    ``[lon, lat]`` or ``[lon, lat, alt]`` (a missing alt is taken as the origin's).
    The exterior ring is the boundary and the holes are the obstacles.  A
    MultiPolygon is accepted only when it has a single part: a patrol map is one
    connected area, so several disjoint parts are an error (the message gives
    how many there are and which is the largest).

    The map origin is, in this order: the ``geo_origin`` argument; a top-level
    ``"geo_origin": {lat, lon, alt, yaw_deg}`` member; ``properties.geo_origin`` of
    the Feature; else the lon/lat centroid of the outer ring (alt 0, yaw 0).
    Points are converted to East-North-Up about the origin with pymap3d, then
    turned by ``-yaw`` into the map frame.
    """
    source = str(path)
    doc = _read_document(path)
    geometry, prefix, props, props_field = _geojson_parts(doc, source)
    rings, field_of = _rings(geometry, source, prefix)
    _check_lonlat(rings, source, field_of)
    lonlats = [ring_array([p[:2] for p in ring], source, field_of(k)) for k, ring in enumerate(rings)]
    origin = _origin(geo_origin, doc, props, props_field, lonlats[0], field_of(0), source)

    polys: list[Polygon] = []
    for k, (ring, lonlat) in enumerate(zip(rings, lonlats)):
        # ring_array dropped a repeated closing point, which is always the last one.
        alts = np.asarray([p[2] if len(p) == 3 else origin.alt for p in ring[: len(lonlat)]], dtype=float)
        xy = geodetic_to_map(lonlat[:, 1], lonlat[:, 0], alts, origin)
        polys.append(valid_polygon(ring_array(xy, source, field_of(k)), source, field_of(k)))
    fields = [field_of(k) for k in range(1, len(rings))]
    return assemble(polys[0], polys[1:], fields, origin, source)


def write_geojson(map: Map, path: PathLike) -> None:
    """Write a map as a GeoJSON Feature with a Polygon in lon/lat.

    The boundary is the exterior ring (counter-clockwise) and each obstacle a
    hole (clockwise), as ``[lon, lat, alt]`` positions at full precision; the
    origin is kept in a top-level ``geo_origin`` member so :func:`load_geojson`
    reads the same map frame back.  The file is written to a temporary name and
    renamed, so a failure never leaves half a file.

    Parameters
    ----------
    map
        The map; it must have a ``geo_origin``.
    path
        The file to write.

    Raises
    ------
    MapError
        The map has no geo_origin.
    """
    origin = map.geo_origin
    if origin is None:
        raise one_line_error(map.source or "map", "geo_origin", "a map with a geo_origin", "none")

    def ring_positions(ring: shapely.LinearRing, ccw: bool) -> list[list[float]]:
        xy = np.asarray(ring.coords)[:, :2]
        if shapely.LinearRing(xy).is_ccw != ccw:
            xy = xy[::-1]
        geo = map_to_geodetic(xy, origin)
        return [[float(lon), float(lat), float(alt)] for lat, lon, alt in geo]

    rings = [ring_positions(map.boundary.exterior, True)]
    rings += [ring_positions(ob.exterior, False) for ob in map.obstacles]
    doc = {
        "type": "Feature",
        "geo_origin": origin.to_dict(),
        "properties": {"source": map.source},
        "geometry": {"type": "Polygon", "coordinates": rings},
    }
    atomic_write_text(path, json.dumps(doc, allow_nan=False) + "\n")
