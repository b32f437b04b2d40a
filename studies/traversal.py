"""Simulated patrol traversals and the raw RSS-maximum bearing lines they give.

A robot drives one loop of a :class:`geometry.Patrol` clockwise from vertex 0.  Along edge
``k`` (vertex ``k`` → ``k+1``) it takes readings at evenly spaced poses no more than
``edge_step`` apart, both ends included, heading along the edge; at vertex ``k+1`` it then
turns in place clockwise from the heading of edge ``k`` to that of edge ``k+1`` (a turn of
``2π/n``), reading every ``turn_step`` or less, both the start and the end heading included.
The order is edge 0, turn at vertex 1, edge 1, turn at vertex 2, …, edge n−1, turn at
vertex 0: segment ``2k`` is edge ``k`` and segment ``2k+1`` the turn at vertex ``k+1``.

For each segment and antenna the simulator keeps the pose of the strongest reading; if it is
not the first or last pose of the segment (a strict interior maximum), it gives a bearing
line: perpendicular to the edge for an omni antenna (edges only), along the boresight for
a directional one (edges and turns).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from geometry.sensing import DEFAULT_THRESHOLD_DBM
from geometry.shapes import Patrol

from .rf import observe, received_power_dbm, wrap_angle

__all__ = [
    "DEFAULT_EDGE_STEP",
    "DEFAULT_TURN_STEP",
    "Poses",
    "Line",
    "traverse",
    "raw_max_lines",
    "simulate_lines_batch",
    "count_independent",
]

DEFAULT_EDGE_STEP = 0.1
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


@dataclass(frozen=True)
class Line:
    """A bearing line from one segment and antenna.

    Attributes
    ----------
    point
        (x0, y0), a point of the line (the pose of the RSS maximum), metres.
    direction
        The line's direction φ, radians in ``[-π, π)`` (a line is the same for φ and φ+π).
    kind
        ``"edge"`` or ``"turn"``.
    element
        Edge index for an edge, vertex index for a turn.
    antenna
        Antenna index (position in the offsets).
    """

    point: tuple[float, float]
    direction: float
    kind: Literal["edge", "turn"]
    element: int
    antenna: int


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


def _check_offsets(offsets: Sequence[float] | ArrayLike, omni: bool) -> np.ndarray:
    off = np.atleast_1d(np.asarray(offsets, dtype=float))
    if off.ndim != 1 or off.size == 0:
        raise ValueError(f"offsets must be a non-empty 1-D sequence, got {offsets!r}")
    if omni and off.size != 1:
        raise ValueError(f"an omni receiver has one antenna, got offsets {offsets!r}")
    return off


def raw_max_lines(
    poses: Poses,
    readings: ArrayLike,
    offsets: Sequence[float],
    *,
    omni: bool,
) -> list[Line]:
    """Bearing lines of one emitter from the per-segment RSS maxima.

    Parameters
    ----------
    poses
        The traversal, from :func:`traverse`.
    readings
        (N, n_antennas) readings in dBm, NaN where missing (see :func:`studies.rf.observe`).
    offsets
        Boresight offset of each antenna from the heading, radians; ``(0.0,)`` for omni.
    omni
        Omnidirectional receiver: only edges give lines, perpendicular to the edge.
        Otherwise edges and turns give lines along the boresight, yaw + offset.

    Returns
    -------
    list of Line
        In segment order, then antenna order.  For each segment and antenna the maximum
        of the valid readings is taken (the first one on ties); no line when there is no
        valid reading or when the maximum is at the first or last pose of the segment.
    """
    off = _check_offsets(offsets, omni)
    r = np.asarray(readings, dtype=float)
    if r.ndim == 1 and off.size == 1:
        r = r[:, None]
    if r.shape != (len(poses), off.size):
        raise ValueError(f"readings must have shape {(len(poses), off.size)}, got {r.shape}")
    bounds = poses.bounds
    lines: list[Line] = []
    for s in range(poses.n_segments):
        b0, b1 = int(bounds[s]), int(bounds[s + 1])
        kind = str(poses.kind[b0])
        if omni and kind != "edge":
            continue
        for a in range(off.size):
            seg = r[b0:b1, a]
            valid = np.flatnonzero(~np.isnan(seg))
            if valid.size == 0:
                continue
            j = int(valid[np.argmax(seg[valid])])
            if j == 0 or j == b1 - b0 - 1:
                continue
            i = b0 + j
            turn = np.pi / 2 if omni else off[a]
            lines.append(Line(
                point=(float(poses.x[i]), float(poses.y[i])),
                direction=float(wrap_angle(poses.yaw[i] + turn)),
                kind=kind,  # type: ignore[arg-type]
                element=int(poses.element[i]),
                antenna=a,
            ))
    return lines


def simulate_lines_batch(
    patrol: Patrol,
    emitters: ArrayLike,
    *,
    pt_dbm: float,
    freq_hz: float,
    offsets: Sequence[float],
    gain_dbi: float,
    sensitivity_dbm: float = DEFAULT_THRESHOLD_DBM,
    omni: bool | None = None,
    edge_step: float = DEFAULT_EDGE_STEP,
    turn_step: float = DEFAULT_TURN_STEP,
    chunk_size: int = 128,
) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free bearing lines of many emitters, vectorised.

    Gives the same lines as :func:`raw_max_lines` on noise-free readings
    (``observe(received_power_dbm(...), sensitivity_dbm=...)``) of :func:`traverse`.

    Parameters
    ----------
    patrol
        One patrol.
    emitters
        (E, 2) emitter positions, metres.
    pt_dbm, freq_hz
        Emitter power (dBm) and frequency (Hz).
    offsets
        Boresight offset of each antenna from the heading, radians; ``(0.0,)`` for omni.
    gain_dbi
        Peak gain of each antenna, dBi.
    sensitivity_dbm
        Receiver sensitivity, dBm.
    omni
        Omnidirectional receiver (lines from edges only, perpendicular to them); by default
        ``gain_dbi == 0``.
    edge_step, turn_step
        Passed to :func:`traverse`.
    chunk_size
        Emitters processed at once; memory is about ``40 · chunk_size · N · n_antennas``
        bytes for N poses.

    Returns
    -------
    directions : ndarray
        (E, L) line directions, radians in ``[-π, π)``, NaN where there is no line;
        ``L = n_segments · n_antennas`` and column ``segment · n_antennas + antenna``.
    points : ndarray
        (E, L, 2) the pose of the maximum for each line, NaN where there is no line.
    """
    if omni is None:
        omni = float(gain_dbi) == 0.0
    off = _check_offsets(offsets, omni)
    if int(chunk_size) < 1:
        raise ValueError(f"chunk_size must be >= 1, got {chunk_size!r}")
    em = np.asarray(emitters, dtype=float)
    if em.ndim != 2 or em.shape[1] != 2:
        raise ValueError(f"emitters must have shape (E, 2), got {em.shape}")
    poses = traverse(patrol, edge_step=edge_step, turn_step=turn_step)
    n_ant = off.size
    n_lines = poses.n_segments * n_ant
    bounds = poses.bounds
    rx = poses.xy[None, :, None, :]  # (1, N, 1, 2)
    boresight = (poses.yaw[:, None] + off[None, :])[None]  # (1, N, A)
    turn = np.full(n_ant, np.pi / 2) if omni else off
    directions = np.full((em.shape[0], n_lines), np.nan)
    points = np.full((em.shape[0], n_lines, 2), np.nan)
    for c0 in range(0, em.shape[0], int(chunk_size)):
        chunk = em[c0:c0 + int(chunk_size)]
        power = received_power_dbm(rx, chunk[:, None, None, :], pt_dbm=pt_dbm, freq_hz=freq_hz,
                                   boresight=boresight, gain_dbi=gain_dbi)
        read = np.asarray(observe(power, sensitivity_dbm=sensitivity_dbm))  # (C, N, A)
        for s in range(poses.n_segments):
            b0, b1 = int(bounds[s]), int(bounds[s + 1])
            if omni and poses.kind[b0] != "edge":
                continue
            sub = read[:, b0:b1, :]
            missing = np.isnan(sub)
            j = np.argmax(np.where(missing, -np.inf, sub), axis=1)  # (C, A), first on ties
            ok = ~missing.all(axis=1) & (j > 0) & (j < b1 - b0 - 1)
            i = b0 + j
            phi = np.asarray(wrap_angle(poses.yaw[i] + turn[None, :]))
            cols = slice(s * n_ant, (s + 1) * n_ant)
            directions[c0:c0 + chunk.shape[0], cols] = np.where(ok, phi, np.nan)
            points[c0:c0 + chunk.shape[0], cols, 0] = np.where(ok, poses.x[i], np.nan)
            points[c0:c0 + chunk.shape[0], cols, 1] = np.where(ok, poses.y[i], np.nan)
    return directions, points


def count_independent(directions: ArrayLike, theta_min: float) -> np.ndarray:
    """Whether at least two lines are independent (directions differ by >= ``theta_min``).

    Parameters
    ----------
    directions
        (..., L) line directions, radians, NaN where there is no line.
    theta_min
        Smallest angle between two independent lines, radians, in ``(0, π/2]``; lines are
        undirected, so the angular distance is ``d = |a − b| mod π``, ``min(d, π − d)``.

    Returns
    -------
    ndarray of bool
        Shape ``directions.shape[:-1]``: True where some pair of lines is independent.
    """
    t = float(theta_min)
    if not math.isfinite(t) or not (0.0 < t <= math.pi / 2):
        raise ValueError(f"theta_min must be in (0, π/2], got {theta_min!r}")
    d = np.asarray(directions, dtype=float)
    if d.ndim == 0:
        raise ValueError("directions must have at least one axis")
    flat = d.reshape(-1, d.shape[-1])
    out = np.zeros(flat.shape[0], dtype=bool)
    rows = max(1, 2_000_000 // max(1, flat.shape[1] ** 2))
    with np.errstate(invalid="ignore"):
        for r0 in range(0, flat.shape[0], rows):
            block = flat[r0:r0 + rows]
            # The argument is >= 0, so fmod equals mod, and it is much faster on NaN.
            diff = np.fmod(np.abs(block[:, :, None] - block[:, None, :]), np.pi)
            diff = np.minimum(diff, np.pi - diff)
            out[r0:r0 + rows] = (diff >= t).any(axis=(1, 2))
    return out.reshape(d.shape[:-1])
