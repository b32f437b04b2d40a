"""objectives: the patrol-design metrics and the objective f on exact geometry.

Imports only ``geometry``; the planner builds on it.

- :func:`metrics` and :class:`Metrics`: α, β, γ, δ, η, τ and f of one swarm
  configuration, on the exact polygons of :mod:`geometry.observations`;
- :class:`PatrolObjective`: f as an optimiser sees it, a function of a flat decision
  vector (one or a whole population);
- :class:`FastEvaluator`: the same values for whole populations at once, by Green's
  theorem (omni sensing).

Examples
--------
>>> from geometry import Patrol, Sensing, map_from_polygons
>>> from objectives import metrics
>>> world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
>>> m = metrics([Patrol("sq", (20.0, 15.0), 0.0, 6.0)], world, Sensing.default("omni"),
...             (2.0, 1.0, 1.0, 0.25))
>>> round(m.alpha, 4), m.eta
(0.03, 0.0)
"""

from .fast import FastEvaluator
from .metrics import (
    CLEARANCE_RULES,
    DEFAULT_CLEARANCE,
    ETA_CONSTANT,
    Metrics,
    RouteDistances,
    check_rules,
    check_weights,
    direction_diversity,
    line_directions,
    metrics,
    objective_value,
    route_distances,
    route_penalty,
    routes_inside,
)
from .objective import VARIABLES_PER_ROBOT, PatrolObjective

__all__ = [
    "CLEARANCE_RULES",
    "DEFAULT_CLEARANCE",
    "ETA_CONSTANT",
    "VARIABLES_PER_ROBOT",
    "FastEvaluator",
    "Metrics",
    "PatrolObjective",
    "RouteDistances",
    "check_rules",
    "check_weights",
    "direction_diversity",
    "line_directions",
    "metrics",
    "objective_value",
    "route_distances",
    "route_penalty",
    "routes_inside",
]
