"""The order of a schedule's phases, and each robot's transit from one phase to the next.

A schedule drives its phases in the order whose path through the swarms' centres is
shortest (:func:`order_phases`); between two phases each robot drives a shortest path that
keeps the clearance from every wall (:func:`transits_between`, on the grid of
:mod:`planner.transit`).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .plan import Plan
from .transit import TransitSpace, transit_path

__all__ = ["Transit", "order_phases", "transits_between"]


@dataclass(frozen=True)
class Transit:
    """One robot's drive from the end of one phase to the start of the next.

    ``waypoints`` (k, 2) run from the robot's waypoint 0 of ``from_phase`` (where its last
    lap ends) to its waypoint 0 of ``to_phase``.
    """

    robot: str
    from_phase: int
    to_phase: int
    waypoints: np.ndarray

    @property
    def length(self) -> float:
        """Length of the transit, metres."""
        return float(np.sum(np.hypot(*np.diff(self.waypoints, axis=0).T)))



def _centre(plan: Plan) -> np.ndarray:
    return np.mean([r.patrol.centroid for r in plan.robots], axis=0)


def order_phases(plans: Sequence[Plan]) -> list[int]:
    """The order of ``plans`` whose path through the swarms' centres is shortest.

    Exhaustive over the orders for up to 8 phases (8! paths), greedy nearest neighbour
    from every start beyond.  Ties go to the order first in lexicographic order, so the
    result is deterministic.

    Examples
    --------
    >>> order_phases([])
    []
    """
    n = len(plans)
    if n <= 2:
        return list(range(n))
    c = np.array([_centre(p) for p in plans])
    d = np.hypot(*(c[:, None, :] - c[None, :, :]).transpose(2, 0, 1))
    if n <= 8:
        best = min(itertools.permutations(range(n)),
                   key=lambda o: (round(sum(d[a, b] for a, b in zip(o, o[1:])), 9), o))
        return list(best)
    tours = []
    for start in range(n):
        order, left = [start], set(range(n)) - {start}
        while left:
            nxt = min(left, key=lambda j: (d[order[-1], j], j))
            order.append(nxt)
            left.remove(nxt)
        tours.append((round(sum(d[a, b] for a, b in zip(order, order[1:])), 9), order))
    return min(tours)[1]


def transits_between(plans: Sequence[Plan], clearance: float,
                     space: TransitSpace | None = None) -> list[Transit]:
    """Each robot's transit from each phase to the next (:func:`planner.transit.transit_path`).

    A robot's transit runs from its waypoint 0 in phase k (where its last lap ends) to its
    waypoint 0 in phase k + 1: a short path on the whole map keeping ``clearance`` from
    every wall (the routes of the other robots are not obstacles: they are driven at other
    times).
    """
    if len(plans) < 2:
        return []
    space = space if space is not None else TransitSpace.build(plans[0].world, clearance)
    out: list[Transit] = []
    for k in range(len(plans) - 1):
        for a, b in zip(plans[k].robots, plans[k + 1].robots):
            path = transit_path(space, tuple(a.waypoints[0]), tuple(b.waypoints[0]))
            out.append(Transit(a.id, k, k + 1, np.asarray(path, dtype=float)))
    return out
