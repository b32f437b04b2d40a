"""geometry: maps, patrol shapes and the exact observation geometry they give.

The base of the toolkit: ``objectives``, ``planner`` and ``localize`` import from here,
never the other way round.
"""

from .errors import InputError, MapError, SensingError, ShapeError
from .maps import GeoOrigin, Map, load_map, map_from_polygons
from .observations import Coverage, Observations, coverage, observations
from .sensing import Sensing, antenna_offsets, edge_length_bounds, sensing_range
from .shapes import Patrol, patrol_vertices

__all__ = [
    "InputError", "MapError", "SensingError", "ShapeError",
    "Sensing", "antenna_offsets", "edge_length_bounds", "sensing_range",
    "Patrol", "patrol_vertices",
    "GeoOrigin", "Map", "load_map", "map_from_polygons",
    "Coverage", "Observations", "coverage", "observations",
]
