"""objectives: the patrol-design metrics and the objective f on exact geometry.

Imports only ``geometry``; the planner builds on it.
"""

from .metrics import Metrics, direction_diversity, line_directions, metrics, route_penalty
from .objective import PatrolObjective

__all__ = ["Metrics", "PatrolObjective", "direction_diversity", "line_directions", "metrics",
           "route_penalty"]
