"""The observation polygons of a swarm: per robot, element (edge or turn) and antenna."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from ..errors import SensingError, describe
from ..sensing import Sensing, antenna_offsets
from ..shapes import Patrol
from .angles import unit

__all__ = ["Observations", "observations"]


@dataclass(frozen=True)
class Observations:
    """All observations of a swarm, one entry per (robot, element, antenna).

    Attributes
    ----------
    polygons
        (m,) shapely polygons.
    direction
        (m,) line direction in radians for edges; NaN for turns (point-dependent).
    apex
        (m, 2) the vertex of a turn; NaN for edges.
    sweep
        (m, 2) a turn's bearings from its apex: start and angular width, radians,
        counter-clockwise; NaN for edges.
    robot
        (m,) index of the robot in the patrol sequence.
    kind
        (m,) ``"edge"`` or ``"turn"``.
    element
        (m,) edge index k (vertex k → k+1) or vertex index of the turn.
    antenna
        (m,) antenna index into the patrol's offsets.
    """

    polygons: np.ndarray
    direction: np.ndarray
    apex: np.ndarray
    sweep: np.ndarray
    robot: np.ndarray
    kind: np.ndarray
    element: np.ndarray
    antenna: np.ndarray

    def __len__(self) -> int:
        return len(self.polygons)

    @property
    def is_turn(self) -> np.ndarray:
        """(m,) True where the entry is a turn."""
        return self.kind == "turn"

    def of_robot(self, r: int) -> np.ndarray:
        """Indices of robot ``r``'s observations."""
        return np.flatnonzero(self.robot == r)


def _arc_points(n_arc: int, apex: np.ndarray, start: np.ndarray, sweep: float,
                radius: float) -> np.ndarray:
    """(k, n_arc + 2, 2) rings apex → arc from ``start`` over ``sweep`` radians → apex."""
    t = start[:, None] + np.linspace(0.0, sweep, n_arc + 1)[None, :]
    arc = apex[:, None, :] + radius * unit(t)
    return np.concatenate([apex[:, None, :], arc], axis=1)


def _patrol_observations(vertices: np.ndarray, offsets: Sequence[float], sensing: Sensing,
                         arc_step: float) -> dict[str, np.ndarray]:
    """Observations of same-shape patrols, vectorised over robots.

    ``vertices`` is (R, n, 2).  Returns flat arrays for R * n * (edges and turns) * antennas.
    """
    n_robots, n, _ = vertices.shape
    sr = sensing.range_m
    a = vertices
    b = np.roll(vertices, -1, axis=1)
    heading = np.arctan2(b[..., 1] - a[..., 1], b[..., 0] - a[..., 0])          # (R, n)
    out: dict[str, list[np.ndarray]] = {k: [] for k in
                                        ("polygons", "direction", "apex", "sweep", "kind", "element",
                                         "antenna", "robot_local")}
    robot_local = np.repeat(np.arange(n_robots), n)
    element = np.tile(np.arange(n), n_robots)

    def add(polys: np.ndarray, direction: np.ndarray, apex: np.ndarray, sweep: np.ndarray,
            kind: str, elem: np.ndarray, antenna: int) -> None:
        out["polygons"].append(polys)
        out["direction"].append(direction)
        out["apex"].append(apex)
        out["sweep"].append(sweep)
        out["kind"].append(np.full(len(polys), kind, dtype="<U4"))
        out["element"].append(elem)
        out["antenna"].append(np.full(len(polys), antenna))
        out["robot_local"].append(robot_local)

    flat_a = a.reshape(-1, 2)
    flat_b = b.reshape(-1, 2)
    flat_h = heading.reshape(-1)
    nan2 = np.full((len(flat_a), 2), np.nan)

    if sensing.antenna == "omni":
        normal = unit(flat_h + np.pi / 2) * sr
        ring = np.stack([flat_a + normal, flat_b + normal, flat_b - normal, flat_a - normal], axis=1)
        add(shapely.polygons(ring), np.mod(flat_h + np.pi / 2, np.pi), nan2, nan2, "edge",
            element, 0)
        return {k: np.concatenate(v) for k, v in out.items()}

    # A clockwise turn at vertex k+1 sweeps the boresight from heading_k + ψ down to
    # heading_{k+1} + ψ = heading_k − 2π/n + ψ.
    turn = 2.0 * np.pi / n
    n_arc = max(1, math.ceil(turn / arc_step))
    apex = flat_b
    for ant, psi in enumerate(offsets):
        bore = unit(flat_h + psi) * sr
        ring = np.stack([flat_a, flat_b, flat_b + bore, flat_a + bore], axis=1)
        add(shapely.polygons(ring), np.mod(flat_h + psi, np.pi), nan2, nan2, "edge", element, ant)
        start = flat_h - turn + psi
        ring = _arc_points(n_arc, apex, start, turn, sr)
        sweep = np.stack([start, np.full(len(start), turn)], axis=1)
        vertex = (element + 1) % n
        add(shapely.polygons(ring), np.full(len(apex), np.nan), apex, sweep, "turn", vertex, ant)
    return {k: np.concatenate(v) for k, v in out.items()}


def observations(patrols: Sequence[Patrol], sensing: Sensing, *,
                 arc_step: float = math.radians(2.0)) -> Observations:
    """Build every observation polygon of a swarm.

    Parameters
    ----------
    patrols
        One :class:`~geometry.shapes.Patrol` per robot.
    sensing
        The receiver model (antenna kind, range S_R).
    arc_step
        Largest angle, radians, between consecutive vertices of a polygonised arc.

    Returns
    -------
    Observations
        Entries grouped by shape; use ``robot`` to map back to the patrol order.

    Examples
    --------
    An omni square gives one rectangle per edge, 2 S_R across and s long:

    >>> from geometry import Patrol, Sensing
    >>> square, omni = Patrol("sq", (0.0, 0.0), 0.0, 2.0), Sensing.default("omni")
    >>> obs = observations([square], omni)
    >>> len(obs), obs.kind.tolist()
    (4, ['edge', 'edge', 'edge', 'edge'])
    >>> round(obs.polygons[0].area / (2 * omni.range_m * 2.0), 9)
    1.0

    Two directional antennas give an edge and a turn each per vertex:

    >>> obs = observations([square], Sensing.default("directional"))
    >>> len(obs), int(obs.is_turn.sum()), sorted(set(obs.antenna.tolist()))
    (16, 8, [0, 1])
    """
    if not (0.0 < arc_step <= math.pi / 4):
        raise SensingError("arc_step", "", "an angle in (0, π/4]", describe(arc_step))
    parts: list[dict[str, np.ndarray]] = []
    by_shape: dict[str, list[int]] = {}
    for r, p in enumerate(patrols):
        by_shape.setdefault(p.shape, []).append(r)
    for shape, robots in by_shape.items():
        vertices = np.stack([patrols[r].waypoints for r in robots])
        part = _patrol_observations(vertices, antenna_offsets(shape, sensing.antenna),
                                    sensing, arc_step)
        part["robot"] = np.asarray(robots)[part.pop("robot_local")]
        parts.append(part)
    if not parts:
        empty = np.empty(0)
        return Observations(np.empty(0, dtype=object), empty, np.empty((0, 2)),
                            np.empty((0, 2)), np.empty(0, dtype=int), np.empty(0, dtype="<U4"),
                            np.empty(0, dtype=int), np.empty(0, dtype=int))
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return Observations(cat["polygons"], cat["direction"], cat["apex"], cat["sweep"], cat["robot"],
                        cat["kind"], cat["element"], cat["antenna"])
