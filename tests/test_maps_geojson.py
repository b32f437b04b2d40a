"""Tests for geometry.maps.geojson: GeoJSON maps read and written, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import shapely

from geometry.errors import MapError
from geometry.maps import (GeoOrigin, load_geojson, load_map, map_from_polygons, map_to_geodetic,
                           write_geojson)

from mapfiles import ORIGIN, PAPER_BOUNDARY, SQUARE, assert_map_error, write_text


def test_geojson_round_trip(tmp_path: Path) -> None:
    m = map_from_polygons(PAPER_BOUNDARY, [[(0, 0), (2, 0), (2, 1), (0, 1)]], geo_origin=ORIGIN)
    path = tmp_path / "m.geojson"
    write_geojson(m, path)
    for back in (load_geojson(path, ORIGIN), load_geojson(path), load_map(path)):
        np.testing.assert_allclose(np.asarray(back.boundary.exterior.coords),
                                   np.asarray(m.boundary.exterior.coords), atol=1e-6)
        np.testing.assert_allclose(np.asarray(back.obstacles[0].exterior.coords),
                                   np.asarray(m.obstacles[0].exterior.coords), atol=1e-6)
        assert back.area == pytest.approx(901.0 - 2.0, rel=1e-9)
        assert back.geo_origin == ORIGIN


def test_write_geojson_needs_geo_origin(tmp_path: Path) -> None:
    with pytest.raises(MapError) as excinfo:
        write_geojson(map_from_polygons(SQUARE, source="sq"), tmp_path / "x.geojson")
    assert_map_error(excinfo, "sq", "geo_origin")
    assert not (tmp_path / "x.geojson").exists()


def _lonlat_square(origin: GeoOrigin, size: float = 100.0) -> list[list[float]]:
    geo = map_to_geodetic(np.array([[0, 0], [size, 0], [size, size], [0, size], [0, 0]], float), origin)
    return [[float(lon), float(lat)] for lat, lon, _ in geo]


@pytest.mark.parametrize("wrap", ["bare", "feature", "collection", "multi"])
def test_geojson_containers_and_centroid_origin(tmp_path: Path, wrap: str) -> None:
    ring = _lonlat_square(GeoOrigin(lat=45.0, lon=7.0))
    geometry = {"type": "Polygon", "coordinates": [ring]}
    if wrap == "multi":
        geometry = {"type": "MultiPolygon", "coordinates": [[ring]]}
    doc: dict = geometry
    if wrap in ("feature", "collection"):
        doc = {"type": "Feature", "properties": {}, "geometry": geometry}
    if wrap == "collection":
        doc = {"type": "FeatureCollection", "features": [doc]}
    path = write_text(tmp_path, "m.json", json.dumps(doc))
    m = load_map(path)
    assert m.area == pytest.approx(10_000.0, rel=1e-6)
    centre = shapely.Polygon(ring).centroid
    assert m.geo_origin == GeoOrigin(lat=centre.y, lon=centre.x, alt=0.0, yaw_deg=0.0)
    np.testing.assert_allclose(m.free.centroid.coords[0], (0.0, 0.0), atol=0.01)


def test_geojson_origin_from_feature_properties(tmp_path: Path) -> None:
    origin = GeoOrigin(lat=45.0, lon=7.0, alt=0.0, yaw_deg=0.0)
    doc = {"type": "Feature", "properties": {"geo_origin": {"lat": 45.0, "lon": 7.0}},
           "geometry": {"type": "Polygon", "coordinates": [_lonlat_square(origin)]}}
    m = load_geojson(write_text(tmp_path, "m.geojson", json.dumps(doc)))
    assert m.geo_origin == origin
    np.testing.assert_allclose(m.bounds, (0.0, 0.0, 100.0, 100.0), atol=1e-6)


def _geojson(tmp_path: Path, doc: object, name: str = "m.geojson") -> Path:
    return write_text(tmp_path, name, doc if isinstance(doc, str) else json.dumps(doc))


RING = [[7.0, 45.0], [7.001, 45.0], [7.001, 45.001], [7.0, 45.001], [7.0, 45.0]]
FAR_RING = [[8.0, 46.0], [8.001, 46.0], [8.001, 46.001], [8.0, 46.001], [8.0, 46.0]]
BAD_GEOJSON = {
    "wrong_type_feature": ({"type": "Feature", "properties": {},
                            "geometry": {"type": "Point", "coordinates": [7.0, 45.0]}}, "geometry.type"),
    "wrong_type_collection": ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": RING}}]}, "geometry.type"),
    "wrong_type_bare": ({"type": "Point", "coordinates": [7.0, 45.0]}, "type"),
    "not_geojson": ({"hello": 1}, "type"),
    "top_level_list": ([1, 2], None),
    "two_features": ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [RING]}}] * 2}, "features"),
    "multipolygon_two_parts": ({"type": "MultiPolygon", "coordinates": [[RING], [FAR_RING]]}, "coordinates"),
    "invalid_json": ('{"type": "Polygon",\n "coordinates": [[1, 2]', "line 2"),
    "empty": ("", "line 1"),
    "string_coordinate": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], ["7", 45.0], [7.0, 45.001]]]},
                          "coordinates[0][1][0]"),
    "latitude_range": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], [7.1, 95.0], [7.0, 45.1]]]},
                       "coordinates[0][1]"),
    "self_intersecting": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], [7.001, 45.001],
                                                              [7.0, 45.001], [7.001, 45.0]]]},
                          "coordinates[0]"),
    "bad_geo_origin": ({"type": "Polygon", "coordinates": [RING], "geo_origin": {"lat": 45.0}},
                       "geo_origin.lon"),
    "hole_outside": ({"type": "Polygon", "coordinates": [RING, FAR_RING]}, "coordinates[1]"),
}


@pytest.mark.parametrize("case", sorted(BAD_GEOJSON))
def test_bad_geojson(tmp_path: Path, case: str) -> None:
    doc, field = BAD_GEOJSON[case]
    path = _geojson(tmp_path, doc)
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    err = assert_map_error(excinfo, path, field)
    if case.startswith("wrong_type"):
        assert err.expected == "Polygon or MultiPolygon"
    if case == "multipolygon_two_parts":
        assert "2 disjoint polygons" in err.found and "a single polygon" in err.expected
