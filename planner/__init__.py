"""planner: patrol routes for a swarm, and the files robots load.

Differential evolution searches the decision box (:func:`search_de`), casadi + IPOPT
polishes the result (:func:`refine_casadi`), and :func:`design` puts the two together
into a :class:`Plan`.  :func:`write_plan` writes ``plan.yaml``, :func:`export_plan` the
waypoint files robots and ground stations load, :func:`draw_plan` ``routes.png``;
``docs/outputs.md`` describes every file.

Examples
--------
>>> from geometry import Sensing, map_from_polygons
>>> from planner import DEFAULT_WEIGHTS, DesignOptions, design
>>> world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]])
>>> result = design(world, ["tri", "sq"], Sensing.default("omni"), DEFAULT_WEIGHTS,
...                 options=DesignOptions(seed=1, maxiter=2, popsize=16, refine="none"))
>>> [robot.id for robot in result.plan.robots]
['robot0', 'robot1']
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .design import (
    DEFAULT_WEIGHTS,
    REFINEMENTS,
    DesignOptions,
    DesignResult,
    check_fits,
    default_init,
    default_maxiter,
    design,
    fits_map,
)
from .exports import (
    NO_GEO_ORIGIN_NOTE,
    ExportReport,
    export_plan,
    write_nav2_waypoints,
    write_qgc_plan,
    write_qgc_wpl,
    write_routes_geojson,
    write_routes_geojson_wgs84,
    write_waypoints_csv,
    yaw_to_quaternion_wxyz,
)
from .plan import (
    PLAN_VERSION,
    Plan,
    RobotPlan,
    dump_plan,
    package_version,
    plan_to_dict,
    rotation_deg,
    write_plan,
)
from .search import INITS, Progress, SearchResult, feasible_population, search_de

if TYPE_CHECKING:
    from .figure import draw_plan
    from .refine import RefineResult, refine_casadi

__all__ = [
    "DEFAULT_WEIGHTS",
    "INITS",
    "NO_GEO_ORIGIN_NOTE",
    "PLAN_VERSION",
    "REFINEMENTS",
    "DesignOptions",
    "DesignResult",
    "ExportReport",
    "Plan",
    "Progress",
    "RefineResult",
    "RobotPlan",
    "SearchResult",
    "check_fits",
    "default_init",
    "default_maxiter",
    "design",
    "draw_plan",
    "dump_plan",
    "export_plan",
    "feasible_population",
    "fits_map",
    "package_version",
    "plan_to_dict",
    "refine_casadi",
    "rotation_deg",
    "search_de",
    "write_nav2_waypoints",
    "write_plan",
    "write_qgc_plan",
    "write_qgc_wpl",
    "write_routes_geojson",
    "write_routes_geojson_wgs84",
    "write_waypoints_csv",
    "yaw_to_quaternion_wxyz",
]

# Loaded on first use: matplotlib (draw_plan) and casadi (the refinement) take seconds
# to import, and most users of the front door need neither.
_LAZY = {"draw_plan": ".figure", "RefineResult": ".refine", "refine_casadi": ".refine"}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
