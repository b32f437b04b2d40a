"""What a log says about its own receivers and robots, for the reading model
(:mod:`localize.readings_model`): the receiver noise, the pose and heading jitter, and the
share of readings dropped, each measured from the scatter of consecutive readings and
poses, which smooth profiles and paths hardly move."""

from __future__ import annotations

import math

import numpy as np

from .logs import RssLog

__all__ = ["MIN_NOISE_SAMPLES", "dropout_share", "log_noise", "robot_jitter", "scatter_noise"]

_MAD = 1.4826
_NEIGHBOUR_S = 10.0  # how far in time a missing reading's neighbours may be
_Q_RANGE = (0.01, 0.9)
MIN_NOISE_SAMPLES = 20
_MIN_NOISE_DB = 0.01  # a receiver is never taken to be cleaner than this


def _jitter(v: np.ndarray) -> float:
    """Scatter of a pose coordinate about a locally straight path: from the median of
    its second differences (0 for exact poses; vertices and turns are outliers)."""
    if v.size < 3:
        return 0.0
    d2 = v[2:] - 2.0 * v[1:-1] + v[:-2]
    return float(_MAD * np.median(np.abs(d2)) / math.sqrt(6.0))


def robot_jitter(log: RssLog, rows: np.ndarray) -> tuple[float, float]:
    """Position and heading jitter of one robot from its distinct poses."""
    t = log.t[rows]
    first = np.r_[True, np.diff(t) != 0]
    r = rows[first]
    pos = math.hypot(_jitter(log.x[r]), _jitter(log.y[r])) / math.sqrt(2.0)
    return pos, _jitter(np.unwrap(log.yaw[r]))


def log_noise(log: RssLog, series: list[np.ndarray], nominal: float,
              turn_limits: list[float] | None = None) -> float:
    """The log's receiver noise (dB): the scatter of the second differences of
    consecutive received readings, which a smooth profile (and smooth shadowing) hardly
    moves; ``nominal`` when fewer than :data:`MIN_NOISE_SAMPLES` are at hand.

    ``turn_limits`` (one per series, radians; ``inf`` for omni antennas) leaves out the
    triples over which the boresight turned by more: a directional antenna turning in
    place sweeps its lobe across the emitter, and those readings' second differences are
    the lobe's curvature, not the receiver's noise."""
    d2 = []
    for k, rows in enumerate(series):
        v = log.rss[rows]
        ok = np.isfinite(v)
        run = ok[2:] & ok[1:-1] & ok[:-2]
        limit = math.inf if turn_limits is None else turn_limits[k]
        if math.isfinite(limit):
            b = np.unwrap(log.yaw[rows] + log.offset[rows])
            run &= np.abs(b[2:] - b[:-2]) <= limit
        d2.append((v[2:] - 2.0 * v[1:-1] + v[:-2])[run])
    d = np.concatenate(d2) if d2 else np.zeros(0)
    if d.size < MIN_NOISE_SAMPLES:
        return nominal
    return scatter_noise(d)


def scatter_noise(d2: np.ndarray) -> float:
    """The noise (dB) of one reading from second differences of consecutive readings
    (each of variance 6σ² under independent noise): their median absolute value,
    Gaussian-consistent, and at least :data:`_MIN_NOISE_DB`."""
    return max(float(_MAD * np.median(np.abs(d2)) / math.sqrt(6.0)), _MIN_NOISE_DB)


def dropout_share(log: RssLog, series: list[np.ndarray], floor: float) -> float:
    """Share of readings missing where their received neighbours were strong."""
    strong_missing = strong_present = 0
    for rows in series:
        v = log.rss[rows]
        t = log.t[rows]
        ok = np.isfinite(v)
        strong_present += int(np.sum(v[ok] >= floor))
        if not ok.any() or ok.all():
            continue
        idx = np.flatnonzero(ok)
        miss = np.flatnonzero(~ok)
        after = np.searchsorted(idx, miss)
        has = (after > 0) & (after < idx.size)
        prev, nxt = idx[np.clip(after - 1, 0, idx.size - 1)], idx[np.clip(after, 0, idx.size - 1)]
        near = has & (t[miss] - t[prev] <= _NEIGHBOUR_S) & (t[nxt] - t[miss] <= _NEIGHBOUR_S)
        strong = near & (v[prev] >= floor) & (v[nxt] >= floor)
        strong_missing += int(strong.sum())
    total = strong_missing + strong_present
    q = strong_missing / total if total else _Q_RANGE[0]
    return float(min(max(q, _Q_RANGE[0]), _Q_RANGE[1]))
