"""The explicit regions E_r and the joint triangulable region T of a swarm."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from ..sensing import Sensing
from ..shapes import Patrol
from .angles import ANGLE_TIE_RAD, angular_distance
from .independence import source_pair_regions
from .overlay import GRID, union
from .polygons import Observations, observations

__all__ = ["Coverage", "coverage", "coverage_from_observations", "explicit_regions",
           "triangulable_region"]


@dataclass(frozen=True)
class Coverage:
    """Explicit regions and the joint triangulable region of a swarm.

    Attributes
    ----------
    explicit
        E_r per robot, in patrol order (Polygon or MultiPolygon, possibly empty).
    joint
        T, triangulable from all robots' observations together; ⊇ ∪E_r.
    observations
        The observations they were built from.
    """

    explicit: tuple[shapely.Geometry, ...]
    joint: shapely.Geometry
    observations: Observations


@dataclass(frozen=True)
class _Sources:
    """Observations merged by the line they give; fields as in :class:`Observations`,
    with ``sweeps`` (m, A, 2) holding each turn source's member intervals."""

    polygons: np.ndarray
    is_turn: np.ndarray
    direction: np.ndarray
    apex: np.ndarray
    sweeps: np.ndarray
    robot: np.ndarray


def _sources(obs: Observations) -> _Sources:
    """Merge each robot's observations that give the same line.

    A pair's region depends on its two observations only through their polygons and
    lines: fixed lines by their direction, turn lines by their apex.  So the observations
    of one robot with one fixed direction (parallel edges of a shape, or two antennas whose
    boresights coincide modulo π) can be merged into their union, and so can the antennas
    of one turn: the pair regions of the merged sources are the unions of their members'
    pair regions, and there are several times fewer of them.  Directions within
    :data:`ANGLE_TIE_RAD` count as one.
    """
    keys: list[tuple] = []
    for k in range(len(obs)):
        r = int(obs.robot[k])
        if obs.is_turn[k]:
            keys.append((r, "turn", int(obs.element[k])))
            continue
        phi = float(obs.direction[k])
        for key in keys:
            if (key[0] == r and key[1] == "edge"
                    and angular_distance(key[2], phi) <= ANGLE_TIE_RAD):
                keys.append(key)
                break
        else:
            keys.append((r, "edge", phi))
    order: dict[tuple, list[int]] = {}
    for k, key in enumerate(keys):
        order.setdefault(key, []).append(k)
    members = list(order.values())
    width = max((len(m) for m in members), default=1)
    sweeps = np.full((len(members), width, 2), np.nan)
    polygons = np.empty(len(members), dtype=object)
    for g, m in enumerate(members):
        sweeps[g, :len(m)] = obs.sweep[m]
        polygons[g] = (obs.polygons[m[0]] if len(m) == 1
                       else shapely.union_all(obs.polygons[m], grid_size=GRID))
    first = np.array([m[0] for m in members], dtype=int)
    return _Sources(polygons, obs.is_turn[first], obs.direction[first], obs.apex[first],
                    sweeps, obs.robot[first])


def _regions(obs: Observations, theta_min: float, range_m: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Robots of both sides and region of every overlapping pair of sources."""
    src = _sources(obs)
    tree = shapely.STRtree(src.polygons)
    i, j = tree.query(src.polygons, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]
    regions = source_pair_regions(src.polygons, src.is_turn, src.direction, src.apex, src.sweeps,
                            i, j, theta_min, range_m)
    return src.robot[i], src.robot[j], regions


def explicit_regions(obs: Observations, n_robots: int, sensing: Sensing
                     ) -> tuple[shapely.Geometry, ...]:
    """E_r for each robot: points two independent observations of robot r contain."""
    return coverage_from_observations(obs, n_robots, sensing).explicit


def triangulable_region(obs: Observations, sensing: Sensing) -> shapely.Geometry:
    """T: points two independent observations of any robots contain."""
    _, _, regions = _regions(obs, sensing.theta_min, sensing.range_m)
    return union(regions)


def coverage_from_observations(obs: Observations, n_robots: int, sensing: Sensing) -> Coverage:
    """E_r for every robot and T, from observations already built."""
    ri, rj, regions = _regions(obs, sensing.theta_min, sensing.range_m)
    same = ri == rj
    explicit = tuple(union(regions[same & (ri == r)]) for r in range(n_robots))
    cross = union(regions[~same])
    joint = union(np.array([*explicit, cross], dtype=object))
    return Coverage(explicit, joint, obs)


def coverage(patrols: Sequence[Patrol], sensing: Sensing, *,
             arc_step: float = math.radians(2.0)) -> Coverage:
    """Explicit regions E_r and the joint triangulable region T of a swarm.

    Parameters
    ----------
    patrols
        One patrol per robot.
    sensing
        Receiver model; ``sensing.theta_min`` is the independence angle.
    arc_step
        Polygonisation step of circular arcs, radians.

    Returns
    -------
    Coverage
        ``explicit[r]`` is E_r, ``joint`` is T.

    Examples
    --------
    >>> from geometry import Patrol, Sensing
    >>> s = 2.0
    >>> cov = coverage([Patrol("tri", (0.0, 0.0), 0.0, s)], Sensing.default("omni"))
    >>> round(cov.explicit[0].area / (3 ** 0.5 * s * s), 6)
    1.0
    """
    obs = observations(patrols, sensing, arc_step=arc_step)
    return coverage_from_observations(obs, len(patrols), sensing)
