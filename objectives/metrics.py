"""The patrol-design metrics α, β, γ, δ, η, τ and the objective f, on exact geometry.

All metrics are computed on the free map area M (boundary minus obstacles) from the
exact polygons of :mod:`geometry.observations`:

* α = area(∪E_r ∩ M) / area(M): what robots triangulate alone;
* β = 1 − area(∪E_r) / Σ area(E_r): overlap of the robots' explicit regions;
* γ = area((T \\ ∪E_r) ∩ M) / area(M): what only cooperation triangulates;
* δ: diversity of the robots' line directions (see :func:`direction_diversity`);
* η: 0 when every route grown by the clearance lies in M, else a large constant plus
  the area outside, so infeasible candidates still rank;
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
    "Metrics",
    "line_directions",
    "direction_diversity",
    "route_penalty",
    "routes_inside",
    "metrics",
    "objective_value",
    "check_weights",
]

#: Added to η for any route that leaves free space; larger than any reachable
#: −w·α − w·γ − w·δ gain (weights are at most 10, each metric at most 1).
ETA_CONSTANT = 100.0
DEFAULT_CLEARANCE = 0.5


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


def _grown_routes(patrols: Sequence[Patrol], clearance: float) -> np.ndarray:
    routes = np.array([p.route for p in patrols], dtype=object)
    return shapely.buffer(routes, clearance, quad_segs=4) if clearance > 0 else routes


def routes_inside(patrols: Sequence[Patrol], free: shapely.Geometry,
                  clearance: float = DEFAULT_CLEARANCE) -> np.ndarray:
    """Per patrol, whether its route grown by ``clearance`` lies in free space (the test
    behind η), as a bool array."""
    _check_clearance(clearance)
    if not patrols:
        return np.zeros(0, dtype=bool)
    shapely.prepare(free)  # in place; repeated containment tests against M get faster
    return np.asarray(shapely.covers(free, _grown_routes(patrols, clearance)), dtype=bool)


def route_penalty(patrols: Sequence[Patrol], free: shapely.Geometry,
                  clearance: float = DEFAULT_CLEARANCE) -> float:
    """η: 0 when every route grown by ``clearance`` lies in free space, else C + area outside."""
    _check_clearance(clearance)
    if not patrols:
        return 0.0
    grown = _grown_routes(patrols, clearance)
    shapely.prepare(free)  # in place; repeated containment tests against M get faster
    inside = shapely.covers(free, grown)
    if np.all(inside):
        return 0.0
    outside = shapely.difference(grown[~inside], free)
    # A bare ring (zero clearance) has no area; its length outside still ranks candidates.
    amount = float(np.sum(shapely.area(outside)) + (0.0 if clearance > 0
                                                      else np.sum(shapely.length(outside))))
    return ETA_CONSTANT + amount


def metrics(patrols: Sequence[Patrol], world: Map, sensing: Sensing,
            weights: Sequence[float], *, clearance: float = DEFAULT_CLEARANCE,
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
    eta = route_penalty(patrols, m_free, clearance)
    f = objective_value(alpha, beta, gamma, delta, eta, w)
    return Metrics(float(alpha), float(max(beta, 0.0)), float(gamma), delta, eta,
                   float(tau), f)


def objective_value(alpha: float, beta: float, gamma: float, delta: float, eta: float,
                    weights: Sequence[float]) -> float:
    """f = −w1·α + w2·β − w3·γ − w4·δ + η."""
    w1, w2, w3, w4 = weights
    return float(-w1 * alpha + w2 * beta - w3 * gamma - w4 * delta + eta)
