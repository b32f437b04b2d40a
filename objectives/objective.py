"""The objective as an optimiser sees it: a flat decision vector per candidate.

Each robot contributes four variables, in robot order: centroid x, centroid y (metres),
rotation ω in [0, 2π/n) and edge length s in [1 m, bound].  :class:`PatrolObjective`
scores one vector, or a whole population with scipy's vectorised contract: ``x`` of
shape (D, S) gives S values.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from geometry import Map, Patrol, Sensing
from geometry.errors import InputError
from geometry.sensing import SHAPE_SIDES, edge_length_bounds, shape_sides
from geometry.shapes import patrol_vertices

from .metrics import DEFAULT_CLEARANCE, Metrics, check_rules, check_weights, metrics

__all__ = ["PatrolObjective", "VARIABLES_PER_ROBOT", "population_vertices"]

VARIABLES_PER_ROBOT = 4


def population_vertices(sides: Sequence[int], x: np.ndarray) -> list[np.ndarray]:
    """Per robot, the route vertices (S, n, 2) of the candidates ``x`` (D, S), exactly as
    :attr:`geometry.Patrol.waypoints` computes them; ``sides`` gives each robot's n."""
    out = []
    for r, n in enumerate(sides):
        v = x[VARIABLES_PER_ROBOT * r: VARIABLES_PER_ROBOT * (r + 1)]
        out.append(patrol_vertices(n, np.stack([v[0], v[1]], axis=-1), v[2], v[3]))
    return out


@dataclass(frozen=True)
class PatrolObjective:
    """f = −w1·α + w2·β − w3·γ − w4·δ + η for a fixed map, swarm and sensing.

    Attributes
    ----------
    world
        The map.
    shapes
        One shape name per robot (``tri``, ``sq``, ``hex``).
    sensing
        Receiver model.
    weights
        w1..w4.
    clearance
        Robot clearance from walls and obstacles, metres.
    separation
        Distance the routes of different robots keep from each other, metres; 0 (the
        default here; :func:`planner.design` defaults to 2 × clearance) lets them cross.
    clearance_rule
        How η tests the clearance: ``"exact"`` (distances) or ``"buffer"`` (the paper
        reproduction's polygonal buffer); :func:`objectives.metrics.route_penalty`.

    Notes
    -----
    The decision vector holds ``[cx, cy, ω, s]`` per robot (:data:`VARIABLES_PER_ROBOT`),
    boxed by :attr:`bounds`; :meth:`decode` turns it into patrols and :meth:`metrics`
    scores them with :func:`objectives.metrics.metrics` on the exact polygons.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    >>> objective = PatrolObjective(world, ("tri", "sq"), Sensing.default("omni"),
    ...                             (2.0, 1.0, 1.0, 0.25))
    >>> objective.dimension
    8
    >>> x = np.array([[10.0, 15.0, 0.0, 5.0, 30.0, 15.0, 0.2, 6.0]]).T   # (D, S), S = 1
    >>> objective(x).shape, objective.metrics(x[:, 0]).eta
    ((1,), 0.0)
    """

    world: Map
    shapes: tuple[str, ...]
    sensing: Sensing
    weights: tuple[float, float, float, float]
    clearance: float = DEFAULT_CLEARANCE
    separation: float = 0.0
    clearance_rule: str = "exact"
    _bounds: tuple[tuple[float, float], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.shapes:
            raise InputError("PatrolObjective", "shapes", "at least one of tri, sq, hex",
                             "an empty list")
        for k, s in enumerate(self.shapes):
            shape_sides(s, source=f"shapes[{k}]")
        object.__setattr__(self, "weights", check_weights(self.weights))
        check_rules(self.clearance, self.separation, self.clearance_rule)
        x0, y0, x1, y1 = self.world.bounds
        rows: list[tuple[float, float]] = []
        for k, s in enumerate(self.shapes):
            lo, hi = edge_length_bounds(s, self.sensing.antenna, self.sensing.range_m)
            if hi < lo:
                raise InputError("sensing_range", "", f"a range giving {s} edges of at least "
                                 f"{lo:g} m", f"{self.sensing.range_m:g} m (bound {hi:.3g} m)")
            rows += [(x0, x1), (y0, y1), (0.0, 2 * math.pi / SHAPE_SIDES[s]), (lo, hi)]
        object.__setattr__(self, "_bounds", tuple(rows))

    @property
    def dimension(self) -> int:
        return VARIABLES_PER_ROBOT * len(self.shapes)

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """Box bounds per variable, in the order of the decision vector."""
        return list(self._bounds)

    def decode(self, x: Sequence[float] | np.ndarray) -> list[Patrol]:
        """Patrols of one decision vector."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.dimension,):
            raise InputError("PatrolObjective", "x", f"a vector of {self.dimension} numbers",
                             f"shape {x.shape}")
        v = x.reshape(len(self.shapes), VARIABLES_PER_ROBOT)
        return [Patrol(s, (cx, cy), w, e) for s, (cx, cy, w, e) in zip(self.shapes, v)]

    def encode(self, patrols: Sequence[Patrol]) -> np.ndarray:
        """Decision vector of patrols (rotation folded into [0, 2π/n))."""
        return np.array([[p.centroid[0], p.centroid[1], p.rotation % (2 * math.pi / p.n),
                          p.edge_length] for p in patrols]).ravel()

    def metrics(self, x: Sequence[float] | np.ndarray) -> Metrics:
        """All metrics of one decision vector."""
        return metrics(self.decode(x), self.world, self.sensing, self.weights,
                       clearance=self.clearance, separation=self.separation,
                       rule=self.clearance_rule)

    def __call__(self, x: Sequence[float] | np.ndarray) -> float | np.ndarray:
        """f of one vector (D,) or of a population (D, S), giving (S,)."""
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            return self.metrics(x).f
        if x.ndim != 2 or x.shape[0] != self.dimension:
            raise InputError("PatrolObjective", "x",
                             f"shape ({self.dimension},) or ({self.dimension}, S)",
                             f"shape {x.shape}")
        return np.array([self.metrics(x[:, k]).f for k in range(x.shape[1])])
