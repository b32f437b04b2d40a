"""Poses from a bag's messages, and the pose at any stamp: the pose stream of one robot as
a :class:`PoseTrack` (one Odometry/PoseStamped stream, or a chain of tf transforms),
:func:`interpolate` at the readings' stamps (x and y linearly, yaw the shorter way round)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from geometry import InputError

__all__ = ["POSE_TYPES", "TF_TYPE", "Edge", "PoseTrack", "TfStore", "interpolate",
           "message_stamp", "yaw_of"]

#: The tf message type (``/tf``, ``/tf_static``).
TF_TYPE = "tf2_msgs/msg/TFMessage"


def yaw_of(q: Any) -> float:
    """The heading (rotation about z) of a quaternion with fields x, y, z, w, radians in
    [−π, π].

    Examples
    --------
    >>> from types import SimpleNamespace as Q
    >>> round(yaw_of(Q(x=0.0, y=0.0, z=math.sin(0.4), w=math.cos(0.4))), 12)
    0.8
    """
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _pose(p: Any) -> tuple[float, float, float]:
    return float(p.position.x), float(p.position.y), yaw_of(p.orientation)


#: Pose message types, and how to get (x, y, yaw) from one.
POSE_TYPES: dict[str, Callable[[Any], tuple[float, float, float]]] = {
    "nav_msgs/msg/Odometry": lambda m: _pose(m.pose.pose),
    "geometry_msgs/msg/PoseStamped": lambda m: _pose(m.pose),
    "geometry_msgs/msg/PoseWithCovarianceStamped": lambda m: _pose(m.pose.pose),
}


def message_stamp(msg: Any, received_ns: int) -> int:
    """The header's stamp in nanoseconds when the message has a header with a non-zero
    stamp, else the bag's receive time."""
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None:
        return int(received_ns)
    ns = int(stamp.sec) * 10**9 + int(stamp.nanosec)
    return ns if ns else int(received_ns)


@dataclass(frozen=True, eq=False)
class Edge:
    """One transform over time: stamps (ns, sorted; None for a static transform) and x, y,
    unwrapped yaw."""

    t: np.ndarray | None
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray

    @classmethod
    def from_rows(cls, rows: Sequence[tuple[int, float, float, float]],
                  static: bool = False) -> "Edge":
        a = np.array([r[1:] for r in rows], dtype=float).reshape(-1, 3)
        t = np.array([r[0] for r in rows], dtype=np.int64)
        order = np.argsort(t, kind="stable")
        a, t = a[order], t[order]
        if static:  # the latest static transform holds at every time
            return cls(None, a[-1:, 0], a[-1:, 1], a[-1:, 2])
        return cls(t, a[:, 0], a[:, 1], np.unwrap(a[:, 2]))

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, yaw, inside the stamps' span) at stamps ``s`` (ns)."""
        if self.t is None:
            n = s.size
            return (np.full(n, self.x[0]), np.full(n, self.y[0]), np.full(n, self.yaw[0]),
                    np.ones(n, dtype=bool))
        if self.t.size == 0:
            z = np.zeros(s.size)
            return z, z, z, np.zeros(s.size, dtype=bool)
        # Relative to the first stamp, so the float times keep nanoseconds.
        t0 = self.t[0]
        tq, tt = (s - t0).astype(float), (self.t - t0).astype(float)
        inside = (s >= self.t[0]) & (s <= self.t[-1])
        return (np.interp(tq, tt, self.x), np.interp(tq, tt, self.y),
                np.interp(tq, tt, self.yaw), inside)


@dataclass(frozen=True, eq=False)
class PoseTrack:
    """A robot's pose over time: the composition of its edges, from the map frame down."""

    edges: tuple[Edge, ...]

    @classmethod
    def from_rows(cls, rows: Sequence[tuple[int, float, float, float]]) -> "PoseTrack":
        """One pose stream: ``(stamp ns, x, y, yaw)`` rows in any order."""
        return cls((Edge.from_rows(rows),))

    def span(self) -> tuple[int, int] | None:
        """First and last stamp (ns) at which every moving edge is known; None if never."""
        moving = [e.t for e in self.edges if e.t is not None]
        if any(t.size == 0 for t in moving):
            return None
        if not moving:
            return (-(2**63), 2**63 - 1)
        return max(int(t[0]) for t in moving), min(int(t[-1]) for t in moving)

    def describe_span(self, readings_ns: np.ndarray) -> str:
        """The pose span beside the readings', for an error message."""
        r0, r1 = int(readings_ns.min()), int(readings_ns.max())
        span = self.span()
        if span is None:
            return "no pose messages"
        return (f"poses from {span[0] / 1e9:.3f} s to {span[1] / 1e9:.3f} s but readings "
                f"from {r0 / 1e9:.3f} s to {r1 / 1e9:.3f} s (stamps since the epoch)")


def interpolate(track: PoseTrack, s: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pose at stamps ``s`` (ns): (x, y, yaw in (−π, π], inside every edge's span),
    composing the edges in the plane."""
    n = s.size
    x, y, th = np.zeros(n), np.zeros(n), np.zeros(n)
    inside = np.ones(n, dtype=bool)
    for e in track.edges:
        ex, ey, eth, ok = e.at(s)
        c, sn = np.cos(th), np.sin(th)
        x, y, th = x + c * ex - sn * ey, y + sn * ex + c * ey, th + eth
        inside &= ok
    yaw = np.arctan2(np.sin(th), np.cos(th))
    return x, y, yaw, inside


def _frame(name: str) -> str:
    return name.lstrip("/")


class TfStore:
    """The transforms of tf messages, by (parent, child) frame, as they are read."""

    def __init__(self) -> None:
        self.rows: dict[tuple[str, str], list[tuple[int, float, float, float]]] = {}
        self.static: dict[tuple[str, str], bool] = {}
        self.parent_of: dict[str, str] = {}

    def add(self, msg: Any, received_ns: int, static: bool) -> None:
        """Take in one ``tf2_msgs/msg/TFMessage`` (from ``/tf_static`` when ``static``)."""
        for tr in msg.transforms:
            key = (_frame(tr.header.frame_id), _frame(tr.child_frame_id))
            q, v = tr.transform.rotation, tr.transform.translation
            self.rows.setdefault(key, []).append(
                (message_stamp(tr, received_ns), float(v.x), float(v.y), yaw_of(q)))
            self.static[key] = self.static.get(key, True) and static
            self.parent_of[key[1]] = key[0]

    def track(self, src: str, topic: str, pose_frame: str, base_frame: str) -> PoseTrack:
        """The chain of transforms from ``pose_frame`` down to ``base_frame``, each
        projected on the plane (its x, y and yaw)."""
        chain: list[tuple[str, str]] = []
        frame, seen = _frame(base_frame), set()
        while frame != _frame(pose_frame):
            parent = self.parent_of.get(frame)
            if parent is None or frame in seen:
                path = " <- ".join([_frame(base_frame), *[c[0] for c in chain]])
                raise InputError(src, f"topic {topic}", f"a chain of transforms from "
                                 f"{pose_frame!r} to {base_frame!r}",
                                 f"frames {path} and no parent of {frame!r}")
            seen.add(frame)
            chain.append((parent, frame))
            frame = parent
        return PoseTrack(tuple(Edge.from_rows(self.rows[k], self.static[k])
                               for k in reversed(chain)))
