"""The free-space model's mean reading (without its level) and error variance of a set of
bins at candidate emitter points, for :mod:`localize.readings_model`: distance loss, the
pose jitter's variance and, for directional bins, the lobe averaged over the spread of
the angle inside each bin (:mod:`localize.lobe_table`).

Notes
-----
The (points, bins) arrays are built with in-place arithmetic from columns gathered once
per set of bins (:class:`BinColumns`): the evaluation is bound by memory traffic, and every
value is the one the direct formulas give, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .lobe_table import lookup, sigma_row, stepped_pattern, theta_index

__all__ = ["EXTENT_REACH", "BinColumns", "Members", "reach2", "shape_var"]

_DB20 = 20.0 / math.log(10.0)


@dataclass(frozen=True, eq=False)
class BinColumns:
    """The columns of a set of bins that the model needs at every candidate point,
    gathered once (per :class:`localize.readings_model.Readings`, for its received and
    its censored bins): positions, the variance that does not depend on the point, the
    pose jitter's coefficient and, for directional bins, the boresight, the scatter inside
    the bin and the heading jitter's row in the variance table
    (:func:`localize.lobe_table.sigma_row`)."""

    x: np.ndarray
    y: np.ndarray
    var0: np.ndarray  # receiver noise (of the mean or of one reading) plus shadowing
    pose2: np.ndarray | None  # (20/ln10 · σ_xy)², None when no bin has pose jitter
    directional: np.ndarray | None  # which bins are directional; None when none is
    every_directional: bool
    cb: np.ndarray
    sb: np.ndarray
    sxx: np.ndarray
    syy: np.ndarray
    sxy: np.ndarray
    spread0: np.ndarray  # heading jitter² plus boresight turn, rad² (the swing is added)
    jitter_row: tuple[np.ndarray, np.ndarray] | None  # variance table row of the jitter
    min_d2: float  # the squared distance below which distances are clamped, m²
    gain_dbi: float
    floor_db: float
    # Near a bin (within :data:`EXTENT_REACH` of its half length, :func:`reach2`) its
    # mean reading is the mean of the model at each of its readings (:class:`Members`);
    # None for censored bins and when no bin has an extent.
    members: Members | None = None
    # (K,) readings of each received bin when the lobe's error over the bin's known
    # spread of angles is allowed for (its variance over the count); None otherwise.
    lobe_count: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Members:
    """The readings of a set of received bins, for the model's mean over each bin:
    each bin's first reading and count in the flat arrays, its squared reach and heading
    jitter, and every reading's position and boresight cosine and sine."""

    start: np.ndarray  # (K,) index of each bin's first reading in the flat arrays
    count: np.ndarray  # (K,) readings of each bin (int)
    reach2: np.ndarray  # (K,) squared distance within which the mean is taken, m²
    yaw_sigma: np.ndarray  # (K,) heading jitter of the bin's robot, rad
    # (K,) how well a reading's position is known near the emitter: the larger of the
    # robot's pose jitter and the model's floor (ModelOptions.position_floor_m), m.
    pos_sigma: np.ndarray
    x: np.ndarray  # (R,) every reading's logged position and boresight
    y: np.ndarray
    cb: np.ndarray
    sb: np.ndarray


#: Within this many half lengths of a bin's centre its mean reading is the mean of the
#: model over its readings; beyond, the model at the mean pose is within about
#: ``4.34/(3·EXTENT_REACH²)`` dB (0.015 dB) of it for distance loss alone.
EXTENT_REACH = 10.0


def reach2(sxx: np.ndarray, syy: np.ndarray, sxy: np.ndarray) -> np.ndarray:
    """Squared reach of each bin: ``(EXTENT_REACH·a)²`` with ``a = √(3λ)`` the half
    length of a straight bin whose readings are spread evenly along it (λ the major
    variance of their scatter; a uniform law on ``[−a, a]`` has variance ``a²/3``).

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(v), 4) for v in reach2(np.array([0.0075, 0.0]), np.array([0.0, 0.0]),
    ...                                     np.array([0.0, 0.0]))]
    [2.25, 0.0]
    """
    lam = np.maximum(0.5 * (sxx + syy) + np.hypot(0.5 * (sxx - syy), sxy), 0.0)
    return 3.0 * lam * EXTENT_REACH ** 2


def shape_var(b: BinColumns, px: np.ndarray, py: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, bool]:
    """The mean reading without its level and its error variance of the bins ``b`` for
    every candidate point.

    Parameters
    ----------
    b
        The bins' columns.
    px, py
        (M, 1) coordinates of the points, metres.

    Returns
    -------
    shape, var, varies
        (M, K) mean reading without the level, dB; its variance, dB², (M, K) or a
        read-only broadcast of one row when it does not depend on the point; and whether
        it does (pose jitter, heading jitter of directional bins).
    """
    dx = px - b.x
    dy = py - b.y
    d2 = dx * dx
    d2 += dy * dy
    near = None if b.members is None else np.nonzero(d2 < b.members.reach2)
    np.maximum(d2, b.min_d2, out=d2)
    shape = np.log(d2)
    shape *= -0.5 * _DB20
    varies = b.pose2 is not None
    if varies:
        var = b.pose2 / d2
        var += b.var0
    else:
        var = np.broadcast_to(b.var0, d2.shape)
    if b.directional is not None:
        gain, spread = _lobe(b, dx, dy, d2)
        if b.every_directional:
            shape += gain
        else:
            shape += np.where(b.directional, gain, 0.0)
        if spread is not None:
            if not varies:
                var = var.copy()
                varies = True
            var += spread if b.every_directional else np.where(b.directional, spread, 0.0)
    if near is not None and near[0].size:
        # Near pairs: the mean over the bin's readings in place of the value at the mean
        # pose, and the variance of that mean from the position floor and the near field
        # in place of the mean pose's (the point-free part, noise and shadowing, stays).
        shape[near], extra = _members_mean(b, px, py, near)
        if not varies:
            var = var.copy()
            varies = True
        var[near] = b.var0[near[1]] + extra
    return shape, var, varies


#: The nearest a reading is taken to come to the emitter when its position is known
#: exactly (no floor, no jitter), metres.
NEAR_FLOOR_M = 1e-3


def _members_mean(b: BinColumns, px: np.ndarray, py: np.ndarray,
                  near: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The mean reading without its level of the pairs ``near`` (points, bins), and its
    variance beyond the receiver noise and the shadowing.

    The mean in dB of the model at each of the bin's readings: the clamped distance
    loss and the lobe at the reading's own boresight and line of sight.  Each reading's
    position is known to ``σ_p`` (:attr:`Members.pos_sigma`: the pose jitter, at least
    the model's floor): its line of sight to a point ``d`` away is known to
    ``σ_p/max(d, σ_p)`` radians beside the heading jitter, so the lobe is averaged over
    that spread (and adds its variance), and its distance loss to
    ``20/ln10·σ_p/max(d, d_min)`` dB.  Without the floor, readings a few centimetres
    from the point swung the lobe by degrees per millimetre and made modes a millimetre
    wide that missed the emitter by centimetres.  Within ``min_distance_m`` the model
    does not know the distance loss: an emitter at an antenna's height gives the clamp,
    one level with the receivers gains up to the free-space ``−20·log10 d`` (``d`` down
    to ``σ_p``).  That excess ``Δ`` (the bin's mean) is allowed for as a variance,
    ``Δ²/3`` (the second moment of a uniform law on ``[0, Δ]``), not in the mean.  The
    readings' variances are averaged, not divided by their count: a position error is
    shared by neighbouring readings."""
    m = b.members
    i, k = near
    n = m.count[k]
    pair = np.repeat(np.arange(i.size), n)
    first = np.cumsum(n) - n
    at = m.start[k][pair] + (np.arange(pair.size) - first[pair])
    ex = px[i[pair], 0] - m.x[at]
    ey = py[i[pair], 0] - m.y[at]
    d2 = ex * ex + ey * ey
    s2 = m.pos_sigma[k][pair] ** 2
    reach = np.maximum(d2, np.maximum(s2, NEAR_FLOOR_M ** 2))
    clamped = np.log(np.maximum(d2, b.min_d2))
    excess = clamped - np.log(reach)
    val = clamped * (-0.5 * _DB20)
    var = (_DB20 * _DB20) * s2 / np.maximum(d2, b.min_d2)
    if b.directional is not None:
        cb, sb = m.cb[at], m.sb[at]
        theta = np.arctan2(ey * cb - ex * sb, ex * cb + ey * sb)
        mean_t, var_t = stepped_pattern(b.gain_dbi, b.floor_db)
        j0, wt = theta_index(theta)
        row = sigma_row(np.sqrt(m.yaw_sigma[k][pair] ** 2 + s2 / reach))
        gain = lookup(mean_t, row, j0, wt)
        spread = lookup(var_t, row, j0, wt)
        if not b.every_directional:
            on = b.directional[k][pair]
            gain, spread = np.where(on, gain, 0.0), np.where(on, spread, 0.0)
        val += gain
        var += spread
    gap = np.bincount(pair, weights=excess * (0.5 * _DB20), minlength=i.size) / n
    extra = np.bincount(pair, weights=var, minlength=i.size) / n
    extra += gap * gap / 3.0
    return np.bincount(pair, weights=val, minlength=i.size) / n, extra


def _lobe(b: BinColumns, dx: np.ndarray, dy: np.ndarray, d2: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray | None]:
    """The directional gain ``Gr(θ)`` (dBi) a bin's mean reading sees and, when the bins
    have heading jitter, the variance (dB²) the jitter adds to it.

    Readings are averaged in dB, so the lobe is too: over the spread of θ inside the
    bin (the heading jitter, the turn of the boresight and the line of sight's swing as
    the robot crosses the bin).  A pointwise lobe puts sharp nulls where a turning,
    jittering receiver hears the edge of the lobe; a sensitive receiver's readings
    contradict it by 20 dB and more.
    """
    # θ from the dot and cross products with the boresight: no angle wrapping needed.
    theta = np.arctan2(dy * b.cb - dx * b.sb, dx * b.cb + dy * b.sb)
    swing = dy * dy * b.sxx - 2.0 * dx * dy * b.sxy + dx * dx * b.syy
    swing /= d2 * d2
    # A straight bin's scatter is singular; rounding can leave its form a hair below 0.
    np.maximum(swing, 0.0, out=swing)
    swing += b.spread0
    np.sqrt(swing, out=swing)
    mean_t, var_t = stepped_pattern(b.gain_dbi, b.floor_db)
    j0, wt = theta_index(theta)
    row = sigma_row(swing)
    gain = lookup(mean_t, row, j0, wt)
    spread = None
    if b.lobe_count is not None:
        # The mean over the spread stands for the mean of the bin's few readings at
        # discrete angles: near a null (where the lobe's dB curve is far from linear)
        # the two differ by dB, about the lobe's deviation over the spread over √count.
        spread = lookup(var_t, row, j0, wt)
        spread /= b.lobe_count
    if b.jitter_row is None:
        return gain, spread
    # The jitter is random per reading; the turn and the swing are known, so only the
    # jitter spreads the bin's mean reading.
    jit = lookup(var_t, b.jitter_row, j0, wt)
    return gain, jit if spread is None else jit + spread
