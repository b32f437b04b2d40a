"""Noise-free bearing lines of a known traversal: the raw RSS maximum of each segment.

The coverage geometry (:func:`geometry.coverage`) predicts where an emitter gives at least
two independent bearing lines; these functions give the lines the physics gives, to check
that prediction (``tests/test_physics_agreement.py``).

Notes
-----
For each segment of :func:`studies.sim.traversal.traverse` and each antenna the pose of the
strongest valid reading is kept (the first one on ties); if it is not the first or last
pose of the segment (a strict interior maximum), it gives a bearing line: perpendicular to
the edge for an omni antenna (edges only), along the boresight ``yaw + offset`` for a
directional one (edges and turns).  The lines are :class:`localize.BearingLine` as
:func:`localize.paper_lines` makes them (weight 1, no standard deviation), with
``group`` the segment index and ``antenna`` the log's antenna id.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from geometry import Patrol
from geometry.sensing import DEFAULT_THRESHOLD_DBM
from localize import BearingLine

from .rf import observe, received_power_dbm, wrap_angle
from .traversal import DEFAULT_EDGE_STEP, DEFAULT_TURN_STEP, Poses, antenna_ids, traverse

__all__ = ["count_independent", "raw_max_lines", "simulate_lines_batch"]


def _check_offsets(offsets: Sequence[float] | ArrayLike, omni: bool) -> np.ndarray:
    off = np.atleast_1d(np.asarray(offsets, dtype=float))
    if off.ndim != 1 or off.size == 0:
        raise ValueError(f"offsets must be a non-empty 1-D sequence, got {offsets!r}")
    if omni and off.size != 1:
        raise ValueError(f"an omni receiver has one antenna, got offsets {offsets!r}")
    return off


# Why not localize.paper_lines on a log of these readings: paper_lines reads runs that the
# segmenter (or a caller) cut from a log and refuses a line when *any* tied maximum sits at
# a run's end, while this rule takes the first maximum (numpy's argmax), exactly as the
# vectorised simulate_lines_batch below must.  On readings without ties the two give the
# same lines (tests/test_sim_lines.py checks it); keeping this rule keeps the batch and its
# per-emitter reference bit-identical.
def raw_max_lines(
    poses: Poses,
    readings: ArrayLike,
    offsets: Sequence[float],
    *,
    omni: bool,
    robot: str = "",
) -> list[BearingLine]:
    """Bearing lines of one emitter from the per-segment RSS maxima.

    Parameters
    ----------
    poses
        The traversal, from :func:`studies.sim.traversal.traverse`.
    readings
        (N, n_antennas) readings in dBm, NaN where missing (see :func:`studies.sim.rf.observe`).
    offsets
        Boresight offset of each antenna from the heading, radians; ``(0.0,)`` for omni.
    omni
        Omnidirectional receiver: only edges give lines, perpendicular to the edge.
        Otherwise edges and turns give lines along the boresight, yaw + offset.
    robot
        The robot id the lines carry.

    Returns
    -------
    list of localize.BearingLine
        In segment order, then antenna order; ``group`` is the segment index, ``antenna``
        the antenna id (:func:`studies.sim.traversal.antenna_ids`), weight 1.0.  For each
        segment and antenna the maximum of the valid readings is taken (the first one on
        ties); no line when there is no valid reading or when the maximum is at the first
        or last pose of the segment.

    Examples
    --------
    >>> from geometry import Patrol
    >>> from studies.sim.traversal import traverse
    >>> poses = traverse(Patrol("tri", (0.0, 0.0), 0.0, 1.0))
    >>> readings = np.full(len(poses), np.nan)
    >>> readings[3] = -20.0                      # edge 0, its fourth pose
    >>> [(line.kind, line.group) for line in raw_max_lines(poses, readings, (0.0,), omni=True)]
    [('edge', 0)]
    """
    off = _check_offsets(offsets, omni)
    r = np.asarray(readings, dtype=float)
    if r.ndim == 1 and off.size == 1:
        r = r[:, None]
    if r.shape != (len(poses), off.size):
        raise ValueError(f"readings must have shape {(len(poses), off.size)}, got {r.shape}")
    ids = antenna_ids(omni, off.size)
    bounds = poses.bounds
    lines: list[BearingLine] = []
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
            lines.append(BearingLine(
                point=(float(poses.x[i]), float(poses.y[i])),
                direction=float(wrap_angle(poses.yaw[i] + turn)),
                weight=1.0, sigma_m=math.nan, robot=robot, group=s, kind=kind,
                antenna=ids[a],
            ))
    return lines


# The vectorised form of raw_max_lines over many emitters (thousands per route for the
# physics-agreement check): the same rule on whole (emitters, poses, antennas) arrays, so
# it returns arrays, one column per (segment, antenna), rather than line objects.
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
    (``observe(received_power_dbm(...), sensitivity_dbm=...)``) of
    :func:`studies.sim.traversal.traverse`.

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
        Passed to :func:`studies.sim.traversal.traverse`.
    chunk_size
        Emitters processed at once; memory is about ``40 · chunk_size · N · n_antennas``
        bytes for N poses.

    Returns
    -------
    directions : ndarray
        (E, L) line directions, radians in ``[-π, π)``, NaN where there is no line;
        ``L = n_segments · n_antennas`` and column ``segment · n_antennas + antenna``: the
        line :func:`raw_max_lines` gives with ``group == segment`` and the antenna's id.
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
    n_lines = poses.n_segments * off.size
    rx = poses.xy[None, :, None, :]  # (1, N, 1, 2)
    boresight = (poses.yaw[:, None] + off[None, :])[None]  # (1, N, A)
    turn = np.full(off.size, np.pi / 2) if omni else off
    directions = np.full((em.shape[0], n_lines), np.nan)
    points = np.full((em.shape[0], n_lines, 2), np.nan)
    for c0 in range(0, em.shape[0], int(chunk_size)):
        chunk = em[c0:c0 + int(chunk_size)]
        power = received_power_dbm(rx, chunk[:, None, None, :], pt_dbm=pt_dbm, freq_hz=freq_hz,
                                   boresight=boresight, gain_dbi=gain_dbi)
        read = np.asarray(observe(power, sensitivity_dbm=sensitivity_dbm))  # (C, N, A)
        rows = slice(c0, c0 + chunk.shape[0])
        _fill_lines(read, poses, omni, turn, directions[rows], points[rows])
    return directions, points


def _fill_lines(read: np.ndarray, poses: Poses, omni: bool, turn: np.ndarray,
                directions: np.ndarray, points: np.ndarray) -> None:
    """The lines of one chunk of emitters: ``read`` (C, N, A) readings into the (C, L)
    ``directions`` and (C, L, 2) ``points`` (views of the whole arrays)."""
    n_ant = read.shape[2]
    bounds = poses.bounds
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
        directions[:, cols] = np.where(ok, phi, np.nan)
        points[:, cols, 0] = np.where(ok, poses.x[i], np.nan)
        points[:, cols, 1] = np.where(ok, poses.y[i], np.nan)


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

    Examples
    --------
    >>> count_independent([[0.0, 0.1, np.nan], [0.0, 1.0, np.nan]], 0.2)
    array([False,  True])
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
