"""The reading poses of one loop of a patrol: where and in which heading a robot reads.

Notes
-----
A robot drives one loop of a :class:`geometry.Patrol` clockwise from vertex 0.  Along edge
``k`` (vertex ``k`` → ``k+1``) it takes readings at evenly spaced poses no more than
``edge_step`` apart, both ends included, heading along the edge; at vertex ``k+1`` it then
turns in place clockwise from the heading of edge ``k`` to that of edge ``k+1`` (a turn of
``2π/n``), reading every ``turn_step`` or less, both the start and the end heading included.
The order is edge 0, turn at vertex 1, edge 1, turn at vertex 2, …, edge n−1, turn at
vertex 0: segment ``2k`` is edge ``k`` and segment ``2k+1`` the turn at vertex ``k+1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry import Patrol

from .rf import wrap_angle

__all__ = ["DEFAULT_EDGE_STEP", "DEFAULT_TURN_STEP", "Poses", "antenna_ids", "traverse",
           "traverse_path"]

#: Largest spacing of readings along an edge, metres (the protocol's 0.1 m).
DEFAULT_EDGE_STEP = 0.1
#: Largest angle between readings while turning in place, radians (the protocol's 5°).
DEFAULT_TURN_STEP = math.radians(5.0)

# Relative slack when counting samples, so that s/step = 10.000000000000002 gives 11
# samples, not 12.
_COUNT_SLACK = 1e-9


@dataclass(frozen=True)
class Poses:
    """The poses at which a robot takes readings during one loop of its patrol.

    Attributes
    ----------
    x, y, yaw
        (N,) pose in the map frame: metres, metres, radians in ``[-π, π)`` (edge headings
        as :attr:`geometry.Patrol.headings`, in ``(-π, π]``).
    segment
        (N,) int index of the segment each pose belongs to, ``0 … n_segments−1``, poses of a
        segment contiguous and in traversal order.
    kind
        (N,) str, ``"edge"`` or ``"turn"``.
    element
        (N,) int: the edge index ``k`` for an edge, the vertex index for a turn.
    n_segments
        Number of segments, ``2n`` for an n-gon.
    """

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    segment: np.ndarray
    kind: np.ndarray
    element: np.ndarray
    n_segments: int

    def __len__(self) -> int:
        return int(self.x.shape[0])

    @property
    def xy(self) -> np.ndarray:
        """(N, 2) positions."""
        return np.stack([self.x, self.y], axis=-1)

    @property
    def bounds(self) -> np.ndarray:
        """(n_segments + 1,) start index of each segment, then N: segment ``s`` is
        ``bounds[s]:bounds[s+1]``."""
        counts = np.bincount(self.segment, minlength=self.n_segments)
        return np.concatenate([[0], np.cumsum(counts)])

    def segment_of(self, kind: str, element: int) -> int:
        """Segment index of an edge (``element`` = edge index) or a turn (vertex index)."""
        n = self.n_segments // 2
        if kind == "edge":
            return 2 * (int(element) % n)
        if kind == "turn":
            return 2 * ((int(element) - 1) % n) + 1
        raise ValueError(f"kind must be 'edge' or 'turn', got {kind!r}")


def _count(length: float, step: float) -> int:
    """Samples for ``length`` at spacing <= ``step``, both ends included."""
    return int(math.ceil(length / step * (1.0 - _COUNT_SLACK))) + 1


def _check_step(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def traverse(
    patrol: Patrol,
    *,
    edge_step: float = DEFAULT_EDGE_STEP,
    turn_step: float = DEFAULT_TURN_STEP,
) -> Poses:
    """The reading poses of one clockwise loop of ``patrol`` from vertex 0.

    Parameters
    ----------
    patrol
        One patrol.
    edge_step
        Largest spacing of readings along an edge, metres: an edge of length ``s`` gets
        ``ceil(s/edge_step) + 1`` evenly spaced poses, both vertices included.
    turn_step
        Largest angle between readings while turning in place, radians: a turn of ``Δ``
        gets ``ceil(Δ/turn_step) + 1`` evenly spaced headings, start and end included.

    Returns
    -------
    Poses
        Edge 0, turn at vertex 1, edge 1, …, edge n−1, turn at vertex 0.

    Examples
    --------
    A 1 m triangle: 11 poses per edge (0.1 m apart, both ends) and 25 per 120° turn:

    >>> poses = traverse(Patrol("tri", (0.0, 0.0), 0.0, 1.0))
    >>> len(poses), poses.n_segments
    (108, 6)
    >>> [int(n) for n in np.diff(poses.bounds)]
    [11, 25, 11, 25, 11, 25]
    """
    edge_step = _check_step("edge_step", edge_step)
    turn_step = _check_step("turn_step", turn_step)
    w = patrol.waypoints
    h = patrol.headings
    n = w.shape[0]
    xs, ys, yaws, segs, kinds, elems = [], [], [], [], [], []
    for k in range(n):
        a, b = w[k], w[(k + 1) % n]
        m = _count(float(np.hypot(*(b - a))), edge_step)
        t = np.linspace(0.0, 1.0, m)
        xs.append(a[0] + t * (b[0] - a[0]))
        ys.append(a[1] + t * (b[1] - a[1]))
        yaws.append(np.full(m, h[k]))
        segs.append(np.full(m, 2 * k))
        kinds.append(np.full(m, "edge"))
        elems.append(np.full(m, k))

        v = (k + 1) % n
        turn = float((h[k] - h[v]) % (2.0 * np.pi))  # clockwise: 2π/n for a regular n-gon
        m = _count(turn, turn_step)
        yaw = np.asarray(wrap_angle(h[k] - turn * np.linspace(0.0, 1.0, m)))
        yaw[0], yaw[-1] = h[k], h[v]
        xs.append(np.full(m, b[0]))
        ys.append(np.full(m, b[1]))
        yaws.append(yaw)
        segs.append(np.full(m, 2 * k + 1))
        kinds.append(np.full(m, "turn"))
        elems.append(np.full(m, v))
    arrays = [np.concatenate(part) for part in (xs, ys, yaws, segs, kinds, elems)]
    for arr in arrays:
        arr.setflags(write=False)
    x, y, yaw, seg, kind, elem = arrays
    return Poses(x, y, yaw, seg.astype(np.intp), kind, elem.astype(np.intp), 2 * n)


def traverse_path(waypoints: np.ndarray, start_yaw: float, end_yaw: float, *,
                  edge_step: float = DEFAULT_EDGE_STEP,
                  turn_step: float = DEFAULT_TURN_STEP) -> Poses:
    """The reading poses of a drive along an open polyline (a transit between phases).

    The robot stands at ``waypoints[0]`` facing ``start_yaw``, turns in place to the first
    leg, drives it, turns at each corner, and at the last waypoint turns to ``end_yaw``;
    every turn the shorter way round.  Steps as in :func:`traverse`; legs of zero length
    are skipped.

    Returns
    -------
    Poses
        Turn, leg, turn, …, leg, turn (``element`` is the leg or corner index).

    Examples
    --------
    An L-shaped drive from facing east: no first turn, a 90° left turn at the corner, and
    a last turn to face west.

    >>> poses = traverse_path(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]), 0.0, np.pi)
    >>> [str(k) for k in poses.kind[np.r_[0, np.flatnonzero(np.diff(poses.segment)) + 1]]]
    ['turn', 'edge', 'turn', 'edge', 'turn']
    >>> round(float(poses.yaw[-1]), 6), poses.n_segments
    (-3.141593, 5)
    """
    edge_step = _check_step("edge_step", edge_step)
    turn_step = _check_step("turn_step", turn_step)
    w = np.asarray(waypoints, dtype=float)
    legs = np.diff(w, axis=0)
    keep = np.hypot(*legs.T) > 0
    starts, legs = w[:-1][keep], legs[keep]
    headings = np.arctan2(legs[:, 1], legs[:, 0])
    yaws = [float(start_yaw), *headings.tolist(), float(end_yaw)]
    corners = [w[0], *(starts[1:] if len(starts) else []), w[-1]]
    xs, ys, yw, segs, kinds, elems = [], [], [], [], [], []

    def add(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, kind: str, element: int) -> None:
        xs.append(x), ys.append(y), yw.append(yaw), kinds.append(np.full(len(x), kind))
        segs.append(np.full(len(x), len(segs))), elems.append(np.full(len(x), element))

    for k in range(len(legs) + 1):
        a, b = yaws[k], yaws[k + 1]
        turn = float(wrap_angle(b - a))
        m = _count(abs(turn), turn_step)
        yaw = np.asarray(wrap_angle(a + turn * np.linspace(0.0, 1.0, m)))
        c = corners[k]
        add(np.full(m, c[0]), np.full(m, c[1]), yaw, "turn", k)
        if k < len(legs):
            m = _count(float(np.hypot(*legs[k])), edge_step)
            t = np.linspace(0.0, 1.0, m)
            add(starts[k][0] + t * legs[k][0], starts[k][1] + t * legs[k][1],
                np.full(m, headings[k]), "edge", k)
    arrays = [np.concatenate(part) for part in (xs, ys, yw, segs, kinds, elems)]
    for arr in arrays:
        arr.setflags(write=False)
    x, y, yaw, seg, kind, elem = arrays
    return Poses(x, y, yaw, seg.astype(np.intp), kind, elem.astype(np.intp), len(segs))


def antenna_ids(omni: bool, n: int) -> list[str]:
    """The ids of a receiver's antennas, as the RSS log names them: ``omni`` for an
    omnidirectional receiver, else ``a0``, ``a1``, … in the order of the offsets.

    Examples
    --------
    >>> antenna_ids(False, 2)
    ['a0', 'a1']
    """
    return ["omni"] if omni else [f"a{i}" for i in range(n)]
