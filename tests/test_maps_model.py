"""Tests for geometry.maps.model: building a Map from polygons, and its checks."""

from __future__ import annotations

import math

import pytest
import shapely

from geometry.errors import MapError
from geometry.maps import GeoOrigin, Map, map_from_polygons

from mapfiles import SQUARE, assert_map_error


def test_obstacles_splitting_the_boundary_give_a_multipolygon() -> None:
    m = map_from_polygons(SQUARE, [[(4, -0.0), (6, 0), (6, 10), (4, 10)]])
    assert m.free.geom_type == "MultiPolygon"
    assert m.area == pytest.approx(80.0, rel=1e-12)


def test_map_from_polygons_accepts_shapely() -> None:
    outer = shapely.Polygon(SQUARE, holes=[[(1, 1), (2, 1), (2, 2), (1, 2)]])
    m = map_from_polygons(outer, [shapely.box(5, 5, 6, 7)], source="mine")
    assert m.area == pytest.approx(100.0 - 1.0 - 2.0, rel=1e-12)
    assert len(m.obstacles) == 2 and m.source == "mine"


def test_map_from_polygons_bad_input() -> None:
    with pytest.raises(MapError) as excinfo:
        map_from_polygons([(0, 0), (1, 0)], source="arg")
    assert_map_error(excinfo, "arg", "boundary")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons([(0, 0), (1, 0), (math.nan, 1)])
    assert_map_error(excinfo, "map", "boundary[2]")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons(SQUARE, [[(1, 1), (20, 1), (1, 2)]])
    assert_map_error(excinfo, "map", "obstacles[0]")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons(SQUARE, geo_origin=GeoOrigin(lat=100.0, lon=0.0))
    assert_map_error(excinfo, "map", "geo_origin.lat")


def test_map_is_frozen() -> None:
    m = map_from_polygons(SQUARE)
    assert isinstance(m, Map)
    with pytest.raises(AttributeError):
        m.source = "other"  # type: ignore[misc]
