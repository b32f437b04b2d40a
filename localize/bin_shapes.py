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

__all__ = ["BinColumns", "shape_var"]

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
    return shape, var, varies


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
    swing += b.spread0
    np.sqrt(swing, out=swing)
    mean_t, var_t = stepped_pattern(b.gain_dbi, b.floor_db)
    j0, wt = theta_index(theta)
    gain = lookup(mean_t, sigma_row(swing), j0, wt)
    if b.jitter_row is None:
        return gain, None
    # The jitter is random per reading; the turn and the swing are known, so only the
    # jitter spreads the bin's mean reading.
    return gain, lookup(var_t, b.jitter_row, j0, wt)
