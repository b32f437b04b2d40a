"""Maps: the free area a swarm may patrol, read from native YAML, ROS map_server or GeoJSON files.

A :class:`Map` is a boundary polygon minus obstacle polygons, in the map frame of
REP 103 (x east, y north, metres).  Every loader either returns a fully built,
validated map or raises one :class:`~geometry.errors.MapError` whose one-line
message names the file, the field, what was expected and what was found.

Three file kinds are read, each by its own module:

* :mod:`~geometry.maps.native` -- ``boundary: [[x, y], ...]``, optional ``obstacles``
  and ``geo_origin``;
* :mod:`~geometry.maps.ros` -- ROS map_server YAML plus a PGM/PNG occupancy image
  (trinary, scale or raw mode, as Nav2 reads it);
* :mod:`~geometry.maps.geojson` -- one Polygon (or a MultiPolygon with one part) in
  lon/lat.

:func:`load_map` picks the reader by the file; :func:`condition_map` (in
:mod:`~geometry.maps.condition`) gives a raster map's planning outline: fewer vertices,
inside the free cells and within one cell of them.  :mod:`~geometry.maps.model` holds the
map itself and :func:`map_from_polygons`, :mod:`~geometry.maps.schema` the validation
schema of the files, and :mod:`~geometry.maps.geodesy` the conversions between the map
frame and WGS-84 (:func:`map_to_geodetic`, :func:`geodetic_to_map`) through a local
East-North-Up frame at a :class:`GeoOrigin`.
"""

from .condition import ConditionReport, condition_map
from .geodesy import geodetic_to_map, map_to_geodetic
from .geojson import load_geojson, write_geojson
from .load import PAPER_MAP, load_map
from .model import GeoOrigin, Map, map_from_polygons
from .native import load_native_yaml
from .ros import load_ros_map

__all__ = [
    "ConditionReport",
    "GeoOrigin",
    "Map",
    "condition_map",
    "map_from_polygons",
    "load_map",
    "load_native_yaml",
    "load_ros_map",
    "load_geojson",
    "map_to_geodetic",
    "geodetic_to_map",
    "write_geojson",
    "PAPER_MAP",
]
