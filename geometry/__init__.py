"""geometry: maps, patrol shapes and the exact observation geometry they give.

The base of the toolkit: ``objectives``, ``planner``, ``localize`` and ``studies`` import
from here, never the other way round.  ``import geometry`` stays light: pydantic, Pillow,
pymap3d and matplotlib are loaded only by the readers, conversions and drawings that
need them.

Examples
--------
>>> from geometry import PAPER_MAP, Patrol, Sensing, coverage, load_map
>>> world = load_map(PAPER_MAP)
>>> patrol = Patrol("sq", (10.0, 2.0), 0.0, 4.0)
>>> cov = coverage([patrol], Sensing.default("omni"))
>>> round(cov.explicit[0].intersection(world.free).area, 6)  # an omni square: s * s
16.0
"""

from .errors import InputError, MapError, SensingError, ShapeError
from .maps import (PAPER_MAP, GeoOrigin, Map, geodetic_to_map, load_map, map_from_polygons,
                   map_to_geodetic)
from .observations import Coverage, Observations, coverage, observations
from .planfile import PlanFile, load_plan
from .sensing import (SHAPE_SIDES, Sensing, antenna_offsets, edge_length_bounds, parse_shapes,
                      sensing_range)
from .shapes import Patrol, patrol_vertices

__all__ = [
    "InputError", "MapError", "SensingError", "ShapeError",
    "SHAPE_SIDES", "Sensing", "antenna_offsets", "edge_length_bounds", "parse_shapes", "sensing_range",
    "Patrol", "patrol_vertices",
    "PAPER_MAP", "GeoOrigin", "Map", "load_map", "map_from_polygons",
    "map_to_geodetic", "geodetic_to_map",
    "Coverage", "Observations", "coverage", "observations",
    "PlanFile", "load_plan",
]
