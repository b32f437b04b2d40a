"""The patrol-design metrics α, β, γ, δ, η, τ and the objective f, on exact geometry.

All metrics are computed on the free map area M (boundary minus obstacles) from the
exact polygons of :mod:`geometry.observations`:

* α = area(∪E_r ∩ M) / area(M): what robots triangulate alone;
* β = 1 − area(∪E_r) / Σ area(E_r): overlap of the robots' explicit regions;
* γ = area((T \\ ∪E_r) ∩ M) / area(M): what only cooperation triangulates;
* δ: diversity of the robots' line directions (see :func:`direction_diversity`);
* η: 0 when every route keeps the clearance c from ∂M (its distance to the walls and
  obstacles, and the route inside M) and routes of different robots keep the separation
  from each other (the distance between their rings); else a large constant plus an
  amount that ranks infeasible candidates (the route grown by c outside M, and each
  distance's shortfall); see :func:`route_penalty`;
* τ = area(T ∩ M) / area(M): the noise-free chance a uniformly placed reference emitter
  can be located.

``f = −w1·α + w2·β − w3·γ − w4·δ + η`` is minimised.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from geometry import Map, Patrol, Sensing
from geometry.errors import InputError, describe
from geometry.observations import Coverage, coverage
from geometry.sensing import SHAPE_SIDES, antenna_offsets

__all__ = [
    "ETA_CONSTANT",
    "DEFAULT_CLEARANCE",
    "CLEARANCE_RULES",
    "RouteDistances",
    "route_distances",
    "check_rules",
    "Metrics",
    "line_directions",
    "direction_diversity",
    "route_penalty",
    "routes_inside",
    "rings_clear",
    "metrics",
    "objective_value",
    "check_weights",
]

#: Added to η for any route that leaves free space; larger than any reachable
#: −w·α − w·γ − w·δ gain (weights are at most 10, each metric at most 1).
ETA_CONSTANT = 100.0
DEFAULT_CLEARANCE = 0.5
#: How η tests the clearance from walls: ``"exact"`` (the distance from each route to ∂M,
#: the default) or ``"buffer"`` (the paper reproduction's rule: the route grown by GEOS's
#: polygonal buffer, ``quad_segs=4``, lies in M; its round joins lie inside the true
#: distance, so routes may come up to about 2 % of c closer).
CLEARANCE_RULES = ("exact", "buffer")


@dataclass(frozen=True)
class Metrics:
    """The metrics of one swarm configuration and its objective value ``f``."""

    alpha: float
    beta: float
    gamma: float
    delta: float
    eta: float
    tau: float
    f: float

    def as_dict(self) -> dict[str, float]:
        return {"f": self.f, "alpha": self.alpha, "beta": self.beta, "gamma": self.gamma,
                "delta": self.delta, "eta": self.eta, "tau": self.tau}


def check_weights(weights: Sequence[float], source: str = "weights") -> tuple[float, ...]:
    """Validate w1..w4: four finite, non-negative numbers."""
    try:
        w = tuple(float(v) for v in weights)
    except (TypeError, ValueError):
        raise InputError(source, "", "four numbers w1,w2,w3,w4", describe(weights)) from None
    if len(w) != 4:
        raise InputError(source, "", "four numbers w1,w2,w3,w4", f"{len(w)} numbers")
    for k, v in enumerate(w):
        if not math.isfinite(v) or v < 0:
            raise InputError(source, f"w{k + 1}", "a finite number >= 0", describe(v))
    return w


def line_directions(patrol: Patrol, antenna: str) -> np.ndarray:
    """Directions (radians, modulo π) of the fixed bearing lines a patrol's edges give.

    Omni: the edge normals.  Directional: each edge's boresights, heading ± ψ.  Turn lines
    point at the emitter, so they have no fixed direction and are not counted.
    """
    h = patrol.headings
    offsets = (np.pi / 2,) if antenna == "omni" else antenna_offsets(patrol.shape, antenna)
    return np.mod((h[:, None] + np.asarray(offsets)[None, :]).ravel(), np.pi)


def _phase_harmonic(shapes: Sequence[str]) -> int:
    """Harmonic m that maps every robot's whole direction set to one point on a circle.

    A robot's lines are evenly spaced modulo π with k = 3 directions (tri, hex) or
    k = 2 (sq), in both sensing modes, so φ ↦ m·φ with m = 2·lcm(k_r) sends all of them
    to the same angle.
    """
    ks = [2 if SHAPE_SIDES[s] == 4 else 3 for s in shapes]
    return 2 * math.lcm(*ks)


def direction_diversity(patrols: Sequence[Patrol], antenna: str) -> float:
    """δ in [0, 1]: how evenly the robots' line directions interleave.

    Each robot's fixed lines form an evenly spaced set modulo π, given by one phase φ_r.
    With m from :func:`_phase_harmonic`, δ = 1 − |mean_r exp(i·m·φ_r)|: 0 when all robots
    share their directions, 1 when their phases are spread evenly on the common lattice.
    Rotating the whole swarm shifts every phase alike, so δ is unchanged.  A single robot
    has nothing to diversify against: δ = 0.
    """
    if len(patrols) < 2:
        return 0.0
    m = _phase_harmonic([p.shape for p in patrols])
    phases = np.array([line_directions(p, antenna)[0] for p in patrols])
    resultant = abs(np.mean(np.exp(1j * m * phases)))
    return float(np.clip(1.0 - resultant, 0.0, 1.0))


def _check_clearance(clearance: float) -> None:
    if not math.isfinite(clearance) or clearance < 0:
        raise InputError("clearance", "", "a distance >= 0 m", describe(clearance))


def check_rules(clearance: float, separation: float, rule: str) -> None:
    """Validate the route rules: clearance and separation finite and >= 0, a known rule.

    Raises
    ------
    InputError
        Naming ``clearance``, ``separation`` or ``clearance_rule``.
    """
    _check_clearance(clearance)
    if not isinstance(separation, (int, float)) or isinstance(separation, bool) or \
            not math.isfinite(separation) or separation < 0:
        raise InputError("separation", "", "a distance >= 0 m", describe(separation))
    if rule not in CLEARANCE_RULES:
        raise InputError("clearance_rule", "", " or ".join(CLEARANCE_RULES), describe(rule))


def _grown_routes(patrols: Sequence[Patrol], clearance: float) -> np.ndarray:
    routes = np.array([p.route for p in patrols], dtype=object)
    return shapely.buffer(routes, clearance, quad_segs=4) if clearance > 0 else routes


@dataclass(frozen=True)
class RouteDistances:
    """How far the routes keep from the walls and from each other, exactly.

    Attributes
    ----------
    wall
        (R,) distance from each route (its ring) to ∂M, metres.
    inside
        (R,) whether each route lies in M (``covers``; touching ∂M counts as inside).
    between
        (R, R) distance between the rings of robots i and j (0 on the diagonal).
    """

    wall: np.ndarray
    inside: np.ndarray
    between: np.ndarray

    @property
    def min_wall(self) -> float:
        """The smallest wall distance of a route inside M; 0 when a route leaves M."""
        if not len(self.wall):
            return math.inf
        return float(np.min(np.where(self.inside, self.wall, 0.0)))

    @property
    def min_between(self) -> float:
        """The smallest distance between routes of different robots (inf for one robot)."""
        n = len(self.wall)
        if n < 2:
            return math.inf
        return float(np.min(self.between[np.triu_indices(n, 1)]))


def route_distances(patrols: Sequence[Patrol], free: shapely.Geometry) -> RouteDistances:
    """The exact distances of :class:`RouteDistances` (shapely, on the route rings).

    Examples
    --------
    >>> from geometry import Patrol
    >>> free = shapely.box(0.0, 0.0, 20.0, 10.0)
    >>> d = route_distances([Patrol("sq", (5.0, 5.0), 0.0, 4.0),
    ...                      Patrol("sq", (12.0, 5.0), 0.0, 4.0)], free)
    >>> round(d.min_wall, 9), round(d.min_between, 9)
    (3.0, 3.0)
    """
    rings = np.array([p.route for p in patrols], dtype=object)
    shapely.prepare(free)  # in place; repeated tests against M get faster
    wall = np.asarray(shapely.distance(rings, free.boundary), dtype=float)
    inside = np.asarray(shapely.covers(free, rings), dtype=bool)
    between = np.zeros((len(rings), len(rings)))
    if len(rings) > 1:
        i, j = np.triu_indices(len(rings), 1)
        d = shapely.distance(rings[i], rings[j])
        between[i, j] = d
        between[j, i] = d
    return RouteDistances(wall, inside, between)


def routes_inside(patrols: Sequence[Patrol], free: shapely.Geometry,
                  clearance: float = DEFAULT_CLEARANCE, *, rule: str = "exact") -> np.ndarray:
    """Per patrol, whether its route keeps ``clearance`` from ∂M inside M (the wall test
    behind η, by ``rule``), as a bool array."""
    return rings_clear(np.array([p.route for p in patrols], dtype=object), free, clearance,
                       rule=rule)


def rings_clear(rings: np.ndarray, free: shapely.Geometry,
                clearance: float = DEFAULT_CLEARANCE, *, rule: str = "exact",
                boundary: shapely.Geometry | None = None) -> np.ndarray:
    """:func:`routes_inside` on route rings (an array of LinearRings) instead of patrols.

    ``boundary`` is ∂M when the caller has it already (``free.boundary`` is a new geometry
    at every call); the rings are tested one by one, never against each other.

    Examples
    --------
    >>> rings = shapely.linearrings([[[1, 1], [3, 1], [3, 3]], [[0.2, 1], [3, 1], [3, 3]]])
    >>> rings_clear(rings, shapely.box(0, 0, 10, 10), 0.5).tolist()
    [True, False]
    """
    check_rules(clearance, 0.0, rule)
    rings = np.asarray(rings, dtype=object)
    if not len(rings):
        return np.zeros(0, dtype=bool)
    shapely.prepare(free)  # in place; repeated containment tests against M get faster
    if rule == "buffer" or clearance == 0:
        grown = shapely.buffer(rings, clearance, quad_segs=4) if clearance > 0 else rings
        return np.asarray(shapely.covers(free, grown), dtype=bool)
    inside = np.asarray(shapely.covers(free, rings), dtype=bool)
    wall = np.asarray(shapely.distance(rings, free.boundary if boundary is None else boundary),
                      dtype=float)
    return inside & (wall >= clearance)


def route_penalty(patrols: Sequence[Patrol], free: shapely.Geometry,
                  clearance: float = DEFAULT_CLEARANCE, *, separation: float = 0.0,
                  rule: str = "exact") -> float:
    """η: 0 when every route keeps the rules, else ``ETA_CONSTANT`` plus an amount that ranks.

    Parameters
    ----------
    patrols
        One patrol per robot.
    free
        The free map M.
    clearance
        Distance c every route keeps from walls and obstacles, metres.
    separation
        Distance the routes of different robots keep from each other, metres; 0 lets
        them cross (the paper's rule).
    rule
        ``"exact"``: a route is feasible when it lies in M and its ring's distance to ∂M
        is at least c.  ``"buffer"`` (the paper reproduction): when the ring grown by
        GEOS's buffer (``quad_segs=4``) lies in M.

    Notes
    -----
    The amount: per route breaking the wall rule, the area of the route grown by c
    (the buffer) outside M, plus, by the exact rule, the shortfall ``c − distance``
    (``c`` for a route leaving M); with zero clearance, the route's length outside M.  Per
    pair of robots closer than the separation, ``separation − distance``.  Two routes
    may nest (one ring inside the other's polygon) when their rings keep the separation:
    robots drive on the rings only.
    """
    check_rules(clearance, separation, rule)
    if not patrols:
        return 0.0
    grown = _grown_routes(patrols, clearance)
    shapely.prepare(free)  # in place; repeated containment tests against M get faster
    ok = np.asarray(shapely.covers(free, grown), dtype=bool)
    exact = rule == "exact" and clearance > 0
    pairs = separation > 0 and len(patrols) > 1
    dist = route_distances(patrols, free) if exact or pairs else None
    amount = 0.0
    if dist is not None and exact:
        short = np.where(dist.inside, np.maximum(clearance - dist.wall, 0.0), clearance)
        ok = dist.inside & (dist.wall >= clearance)
        amount += float(np.sum(short[~ok]))
    if not np.all(ok):
        outside = shapely.difference(grown[~ok], free)
        # A bare ring (zero clearance) has no area; its length outside still ranks candidates.
        amount += float(np.sum(shapely.area(outside)) + (0.0 if clearance > 0
                                                         else np.sum(shapely.length(outside))))
    feasible = bool(np.all(ok))
    if dist is not None and pairs:
        pair = dist.between[np.triu_indices(len(patrols), 1)]
        close = pair < separation
        feasible = feasible and not bool(np.any(close))
        amount += float(np.sum(separation - pair[close]))
    return 0.0 if feasible else ETA_CONSTANT + amount


def metrics(patrols: Sequence[Patrol], world: Map, sensing: Sensing,
            weights: Sequence[float], *, clearance: float = DEFAULT_CLEARANCE,
            separation: float = 0.0, rule: str = "exact",
            cov: Coverage | None = None) -> Metrics:
    """All metrics of one configuration, and f.

    Parameters
    ----------
    patrols
        One patrol per robot.
    world
        The map; its ``free`` geometry is M.
    sensing
        Receiver model.
    weights
        w1..w4.
    clearance
        Robot clearance from walls and obstacles, metres.
    separation
        Distance between the routes of different robots, metres (0: they may cross).
    rule
        How the clearance is tested (:data:`CLEARANCE_RULES`, :func:`route_penalty`).
    cov
        Coverage already built for these patrols, to skip rebuilding it.
    """
    w = check_weights(weights)
    cov = coverage(patrols, sensing) if cov is None else cov
    m_free = world.free
    m_area = world.area
    union = shapely.union_all(list(cov.explicit)) if cov.explicit else shapely.Polygon()
    total = float(sum(g.area for g in cov.explicit))
    alpha = shapely.intersection(union, m_free).area / m_area
    beta = 1.0 - union.area / total if total > 0 else 0.0
    tau = shapely.intersection(cov.joint, m_free).area / m_area
    gamma = max(tau - alpha, 0.0)  # T ⊇ ∪E_r, so (T \ ∪E_r) ∩ M = T ∩ M minus ∪E_r ∩ M
    delta = direction_diversity(patrols, sensing.antenna)
    eta = route_penalty(patrols, m_free, clearance, separation=separation, rule=rule)
    f = objective_value(alpha, beta, gamma, delta, eta, w)
    return Metrics(float(alpha), float(max(beta, 0.0)), float(gamma), delta, eta,
                   float(tau), f)


def objective_value(alpha: float, beta: float, gamma: float, delta: float, eta: float,
                    weights: Sequence[float]) -> float:
    """f = −w1·α + w2·β − w3·γ − w4·δ + η."""
    w1, w2, w3, w4 = weights
    return float(-w1 * alpha + w2 * beta - w3 * gamma - w4 * delta + eta)
