"""The free-space model of every reading of a log, for the posterior
(:mod:`localize.posterior`): readings binned along each robot's path, their noise, and the
log-likelihood of candidate emitter positions with the unknown level profiled out.

Notes
-----
A reading at position ``q`` with boresight ``β`` of an emitter at ``p`` is modelled as
``L + Gr(θ) − 20·log10 max(|p − q|, d_min) + e``, ``θ`` the angle between the boresight
and the direction from ``q`` to ``p``; ``Gr = 0`` for omni antennas, else the sinc² lobe
``10·log10 G + 20·log10|sinc(G·θ)|`` floored ``pattern_floor_db`` below its peak, averaged
in dB over a Gaussian spread of ``θ``: the heading jitter, the boresight's turn and the
line of sight's swing across the bin (a bin's reading is a mean of dB readings).  ``L``
(transmit power, wavelength and receiver calibration together) is unknown: one level per
log by default (the receivers of one log share a calibration), one per robot when they
do not.  It is profiled out: for each candidate ``p`` it takes its weighted least-squares
value from the received readings.

The error ``e`` has variance ``σ_n²/c + σ_s² + (20/ln10 · σ_xy/d)² + V_yaw(θ)``:
receiver noise averaged over the ``c`` readings of a bin, shadowing, and the logged
position and heading jitter carried through the model (``V_yaw`` is the variance of the
lobe in dB under the heading jitter, which near a null is far larger than its slope
squared times the jitter's).  The receiver noise, the position
and the heading jitter are measured on the log itself (the scatter of second differences
of consecutive readings and poses, which smooth profiles and paths hardly move).  Shadowing is correlated over ``ℓ`` metres (``exp(−r/ℓ)``), so bins near one
another share it; each bin's log-likelihood is divided by its design effect
``1 + Σ_j ρ_bj`` (the sum of its correlations with the other bins), which keeps a long
run of correlated readings from counting as many independent ones.

A missing reading (nothing above the sensitivity) is censored evidence: the emitter was
either silent (a dropout, probability ``q``) or too weak there,
``P = q + (1 − q)·Φ((S − μ)/σ)``.  The sensitivity ``S`` is the log's weakest received
reading; ``q`` is the share of readings missing where the neighbouring readings were
strong (at least 3 dB above ``S``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from scipy.special import ndtr

from geometry.errors import real_number

from .angles import wrap_angle as wrap
from .groups import is_omni
from .bin_shapes import BinColumns, Members, reach2, shape_var
from .lobe_table import sigma_row
from .log_scatter import dropout_share, log_noise, robot_jitter
from .logs import RssLog

__all__ = ["ModelOptions", "Readings", "bin_readings", "log_likelihood", "shape_and_variance",
           "with_noise", "with_shadowing"]

_DB20 = 20.0 / math.log(10.0)
_STRONG_DB = 3.0  # a reading this far above the sensitivity cannot be lost to it
# The noise is measured on directional readings whose boresight turned by at most the
# larger of these over two steps (the jitter's: √2 of it per step, three of those).
_TURN_FLOOR_RAD = math.radians(1.0)
_TURN_JITTERS = 3.0 * math.sqrt(2.0)
_MISSING_SPAN = 4.0  # a bin of missing readings spans this many bins of received ones
_NEWTON = 1
_WEIGHT_CHUNK = 128  # rows of the bin-to-bin correlations per block (cache-sized)
_BLOCK_CELLS = 32_768  # points × bins of one block of the likelihood


@dataclass(frozen=True)
class ModelOptions:
    """Knobs of the reading model (:func:`bin_readings`).

    Attributes
    ----------
    noise_db
        Receiver noise standard deviation of one reading, dB, > 0: used for a log too
        short to measure its own (:func:`bin_readings` measures each log's noise from the
        scatter of consecutive readings).
    shadowing_db
        Standard deviation of the shadowing to allow for, dB, >= 0 (raised from the
        residuals by :func:`localize.posterior.posterior` when they call for more).
    shadowing_corr_m
        Its correlation length, metres, > 0.
    gain_dbi
        Peak gain of the directional antennas, dBi, > 0.
    shared_level
        One unknown level per log (True) or one per robot of each log (False).
    min_distance_m
        Distances below this are clamped to it (antenna heights, near field), metres.
    pattern_floor_db
        The directional pattern is floored this far below its peak, dB.
    bin_length_m, bin_angle_rad
        A bin of consecutive readings of one antenna spans at most this much path or
        boresight turn.
    bin_extent
        Whether a received bin's mean reading near the emitter is the model's mean over
        the bin's extent (a straight segment, :func:`localize.bin_shapes.segment_extent`)
        rather than the model at the bin's mean pose.
    position_floor_m
        The least uncertainty of a reading's logged position near the emitter, metres,
        >= 0 (the robot's measured pose jitter when larger): what the readings can
        resolve, so that no credible region is sharper than it
        (:func:`localize.bin_shapes.shape_var`).
    lobe_error
        Whether a directional bin's mean reading allows for the error of its lobe
        model: the lobe averaged over a Gaussian spread of the bin's known angles
        (turn, swing) stands for the mean of a few readings at discrete angles, which
        near a null differs from it by dB; the lobe's variance over that spread, divided
        by the bin's count, is added to the bin's variance.
    """

    noise_db: float = 0.5
    shadowing_db: float = 0.0
    shadowing_corr_m: float = 5.0
    gain_dbi: float = 8.0
    shared_level: bool = True
    min_distance_m: float = 0.3
    pattern_floor_db: float = 60.0
    bin_length_m: float = 0.3
    bin_angle_rad: float = math.radians(3.0)
    bin_extent: bool = True
    position_floor_m: float = 0.01
    lobe_error: bool = True

    def __post_init__(self) -> None:
        o = "ModelOptions"
        for name, low, strict in (("noise_db", 0.0, True), ("shadowing_db", 0.0, False),
                                  ("shadowing_corr_m", 0.0, True), ("gain_dbi", 0.0, True),
                                  ("min_distance_m", 0.0, True),
                                  ("pattern_floor_db", 0.0, True), ("bin_length_m", 0.0, True),
                                  ("bin_angle_rad", 0.0, True),
                                  ("position_floor_m", 0.0, False)):
            object.__setattr__(self, name, real_number(o, name, getattr(self, name),
                                                       low=low, strict=strict))


@dataclass(frozen=True, eq=False)
class Readings:
    """The binned readings of one or more logs, ready for :func:`log_likelihood`.

    Attributes
    ----------
    xy
        (N, 2) mean logged position of each bin, metres.
    boresight
        (N,) mean boresight direction, radians (unused for omni bins).
    directional
        (N,) whether the bin's antenna is directional.
    present
        (N,) whether the bin holds received readings (else missing ones).
    value
        (N,) mean reading of a present bin, dBm (NaN for a missing bin).
    count
        (N,) readings in the bin.
    level
        (N,) index of the bin's unknown level, in ``range(n_levels)``.
    n_levels
        Number of unknown levels.
    weight
        (N,) one over the bin's design effect under the shadowing (1 without it).
    sensitivity, dropout
        (N,) the sensitivity (dBm) and dropout share of the bin's log.
    pose_sigma, yaw_sigma
        (N,) position (m) and heading (rad) jitter of the bin's robot.
    noise
        (N,) receiver noise of one reading of the bin's log, dB.
    spread
        (N, 3) the scatter of the logged positions inside each bin: variances of x and
        y and their covariance, m².
    turn_var
        (N,) variance of the boresight direction inside each bin, rad².
    options
        The :class:`ModelOptions` they were built with.
    member_start, member_xy, member_b, member_v, member_first
        The bins' readings: (N,) index of each bin's first reading, (R, 2) every
        reading's logged position, (R,) boresight, reading (dBm, NaN when missing) and
        whether it starts its antenna's series, bin after bin (None: unknown, the model
        is then taken at each bin's mean pose).
    """

    xy: np.ndarray
    boresight: np.ndarray
    directional: np.ndarray
    present: np.ndarray
    value: np.ndarray
    count: np.ndarray
    level: np.ndarray
    n_levels: int
    weight: np.ndarray
    sensitivity: np.ndarray
    dropout: np.ndarray
    pose_sigma: np.ndarray
    yaw_sigma: np.ndarray
    noise: np.ndarray
    spread: np.ndarray
    turn_var: np.ndarray
    options: ModelOptions
    member_start: np.ndarray | None = None
    member_xy: np.ndarray | None = None
    member_b: np.ndarray | None = None
    member_v: np.ndarray | None = None
    member_first: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.xy.shape[0])

    @cached_property
    def cos_sin(self) -> tuple[np.ndarray, np.ndarray]:
        """Cosine and sine of each bin's boresight."""
        return np.cos(self.boresight), np.sin(self.boresight)

    @cached_property
    def _columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Received bins, censored bins (of levels something was received at) and the
        one-hot level matrices of each: computed once, used by every block."""
        got = np.flatnonzero(self.present)
        heard = np.bincount(self.level[got], minlength=self.n_levels) > 0
        # A level nothing was received at can be as low as silence needs: no evidence.
        miss = np.flatnonzero(~self.present & heard[self.level])
        hot_got = np.zeros((got.size, self.n_levels))
        hot_got[np.arange(got.size), self.level[got]] = 1.0
        hot_miss = np.zeros((miss.size, self.n_levels))
        hot_miss[np.arange(miss.size), self.level[miss]] = 1.0
        return got, miss, hot_got, hot_miss

    @cached_property
    def _prepared(self) -> _Prepared:
        """The columns of :func:`_block`, gathered once."""
        return _prepare(self)

    @property
    def heard(self) -> bool:
        """Whether any reading was received."""
        return bool(np.any(self.present))


def _bins_of_series(log: RssLog, rows: np.ndarray, omni: bool, opt: ModelOptions
                    ) -> np.ndarray:
    """Bin index (0, 1, ...) of each row of one antenna's series, time order: a new bin
    where reception starts or stops, or the path or boresight has moved a bin's span."""
    x, y = log.x[rows], log.y[rows]
    step = np.r_[0.0, np.hypot(np.diff(x), np.diff(y))]
    s = np.cumsum(step)
    ok = np.isfinite(log.rss[rows])
    switch = np.r_[0, np.cumsum(ok[1:] != ok[:-1])]
    # Silence says little about where along a metre it fell: longer bins for it.
    span = np.floor(s / np.where(ok, opt.bin_length_m, _MISSING_SPAN * opt.bin_length_m))
    key = [switch, span]
    if not omni:
        b = np.unwrap(log.yaw[rows] + log.offset[rows])
        turn = np.cumsum(np.r_[0.0, np.abs(np.diff(b))])
        key.append(np.floor(turn / np.where(ok, opt.bin_angle_rad,
                                            _MISSING_SPAN * opt.bin_angle_rad)))
    new = np.zeros(rows.size, dtype=bool)
    new[0] = True
    for k in key:
        new[1:] |= k[1:] != k[:-1]
    return np.cumsum(new) - 1


def _series(log: RssLog) -> list[tuple[str, str, np.ndarray]]:
    out = []
    for robot in log.robots():
        rows = log.rows_of(robot)
        for ant in dict.fromkeys(log.antenna[rows].tolist()):
            out.append((robot, str(ant), rows[log.antenna[rows] == ant]))
    return out


def _log_bins(log: RssLog, opt: ModelOptions, level0: int) -> tuple[dict[str, np.ndarray], int]:
    """The bins of one log, as columns, and the number of levels it adds."""
    series = _series(log)
    ok_all = np.isfinite(log.rss)
    sens = float(np.min(log.rss[ok_all])) if ok_all.any() else -math.inf
    q = dropout_share(log, [s[2] for s in series], sens + _STRONG_DB)
    robots = {r: k for k, r in enumerate(log.robots())}
    jit = {r: robot_jitter(log, log.rows_of(r)) for r in robots}
    # A boresight turning faster than its jitter over two steps sweeps the lobe.
    limits = [math.inf if is_omni(ant) else max(_TURN_FLOOR_RAD, _TURN_JITTERS * jit[r][1])
              for r, ant, _ in series]
    noise = log_noise(log, [s[2] for s in series], opt.noise_db, limits)
    cols: dict[str, list[np.ndarray]] = {k: [] for k in (
        "x", "y", "b", "dir", "present", "value", "count", "level", "pose", "yaw",
        "sxx", "syy", "sxy", "tv", "rx", "ry", "rb", "rv", "rf")}
    for robot, ant, rows in series:
        omni = is_omni(ant)
        ids = _bins_of_series(log, rows, omni, opt)
        n = int(ids[-1]) + 1
        cnt = np.bincount(ids, minlength=n).astype(float)
        mean = lambda v: np.bincount(ids, weights=v, minlength=n) / cnt  # noqa: E731
        v = log.rss[rows]
        ok = np.isfinite(v)
        b = np.unwrap(log.yaw[rows] + log.offset[rows])
        mx, my, mb = mean(log.x[rows]), mean(log.y[rows]), mean(b)
        ex, ey = log.x[rows] - mx[ids], log.y[rows] - my[ids]
        cols["x"].append(mx)
        cols["y"].append(my)
        cols["sxx"].append(mean(ex * ex))
        cols["syy"].append(mean(ey * ey))
        cols["sxy"].append(mean(ex * ey))
        cols["tv"].append(mean((b - mb[ids]) ** 2))
        # The readings themselves, bin after bin (``ids`` never decreases).
        cols["rx"].append(log.x[rows])
        cols["ry"].append(log.y[rows])
        cols["rb"].append(b)
        cols["rv"].append(log.rss[rows])
        cols["rf"].append(np.arange(rows.size) == 0)
        cols["b"].append(np.asarray(wrap(mb)))
        cols["dir"].append(np.full(n, not omni))
        present = np.bincount(ids, weights=ok.astype(float), minlength=n) > 0
        cols["present"].append(present)
        cols["value"].append(np.where(present, mean(np.where(ok, v, 0.0)), np.nan))
        cols["count"].append(cnt)
        lev = level0 + (0 if opt.shared_level else robots[robot])
        cols["level"].append(np.full(n, lev, dtype=int))
        cols["pose"].append(np.full(n, jit[robot][0]))
        cols["yaw"].append(np.full(n, jit[robot][1]))
    out = {k: np.concatenate(v) for k, v in cols.items()}
    out["sens"] = np.full(out["x"].size, sens)
    out["q"] = np.full(out["x"].size, q)
    out["noise"] = np.full(out["x"].size, noise)
    return out, (1 if opt.shared_level else len(robots))


def _design_weights(xy: np.ndarray, var: np.ndarray, opt: ModelOptions) -> np.ndarray:
    """One over each bin's design effect ``1 + Σ_j ρ_bj`` under the shadowing."""
    s2 = opt.shadowing_db ** 2
    if s2 == 0.0 or xy.shape[0] < 2:
        return np.ones(xy.shape[0])
    sd = np.sqrt(var + s2)
    eff = np.ones(xy.shape[0])
    for a in range(0, xy.shape[0], _WEIGHT_CHUNK):
        blk = slice(a, a + _WEIGHT_CHUNK)
        r = np.hypot(xy[blk, None, 0] - xy[None, :, 0], xy[blk, None, 1] - xy[None, :, 1])
        rho = s2 * np.exp(-r / opt.shadowing_corr_m) / (sd[blk, None] * sd[None, :])
        eff[blk] = rho.sum(axis=1) - s2 / sd[blk] ** 2 + 1.0
    return 1.0 / np.maximum(eff, 1.0)


def bin_readings(logs: RssLog | Sequence[RssLog], options: ModelOptions = ModelOptions()
                 ) -> Readings:
    """Bin the readings of one or more logs of one emitter (:class:`Readings`).

    Parameters
    ----------
    logs
        One validated log or several; each log has its own level(s), sensitivity and
        dropout share, and robots of different logs are distinct.
    options
        The model's knobs.

    Returns
    -------
    Readings
        The bins of all logs, in log, robot, antenna and time order.

    Examples
    --------
    >>> import numpy as np
    >>> from localize import RssLog
    >>> s = np.linspace(0.0, 3.0, 31)
    >>> log = RssLog.from_columns({"robot": ["r0"] * 31, "t": s, "x": s, "y": 0 * s,
    ...     "yaw": 0 * s, "antenna": ["omni"] * 31, "offset": 0 * s,
    ...     "rss_dbm": -20.0 - 20.0 * np.log10(np.hypot(s - 1.0, 2.0))})
    >>> r = bin_readings(log)
    >>> len(r), bool(r.present.all()), int(r.count.sum())
    (11, True, 31)
    """
    logs = [logs] if isinstance(logs, RssLog) else list(logs)
    parts, level0 = [], 0
    for log in logs:
        if len(log) == 0:
            continue
        cols, n_lev = _log_bins(log, options, level0)
        parts.append(cols)
        level0 += n_lev
    keys = ("x", "y", "b", "dir", "present", "value", "count", "level", "pose", "yaw",
            "sens", "q", "noise", "sxx", "syy", "sxy", "tv", "rx", "ry", "rb", "rv", "rf")
    c = {k: (np.concatenate([p[k] for p in parts]) if parts else np.zeros(0)) for k in keys}
    xy = np.stack([c["x"], c["y"]], axis=-1) if parts else np.zeros((0, 2))
    var = _bin_noise_var(c["noise"], c["count"])
    return Readings(xy, c["b"], c["dir"].astype(bool), c["present"].astype(bool), c["value"],
                    c["count"], c["level"].astype(int), level0,
                    _design_weights(xy, var, options), c["sens"], c["q"], c["pose"],
                    c["yaw"], c["noise"],
                    np.stack([c["sxx"], c["syy"], c["sxy"]], axis=-1) if parts else np.zeros((0, 3)),
                    c["tv"], options, (np.cumsum(c["count"]) - c["count"]).astype(np.intp),
                    np.stack([c["rx"], c["ry"]], axis=-1) if parts else np.zeros((0, 2)), c["rb"],
                    c["rv"], c["rf"].astype(bool))


def _bin_noise_var(noise: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Receiver-noise variance of each bin's mean reading, dB²."""
    return noise ** 2 / np.maximum(count, 1.0)


def with_noise(readings: Readings, noise_db: float) -> Readings:
    """The same bins with another receiver noise (dB) for every log."""
    noise = np.full(len(readings), float(noise_db))
    weight = _design_weights(readings.xy, _bin_noise_var(noise, readings.count),
                             readings.options)
    return replace(readings, noise=noise, weight=weight)


def with_shadowing(readings: Readings, shadowing_db: float) -> Readings:
    """The same bins under another shadowing: only the options and the design effects
    change (binning, levels, noise and jitter do not depend on it)."""
    opt = replace(readings.options, shadowing_db=shadowing_db)
    weight = _design_weights(readings.xy, _bin_noise_var(readings.noise, readings.count), opt)
    return replace(readings, weight=weight, options=opt)


def _bins(r: Readings, sel: slice | np.ndarray, averaged: bool) -> BinColumns:
    """The columns of the bins ``sel`` the model needs at every point."""
    opt = r.options
    n2 = r.noise[sel] ** 2
    noise = n2 / r.count[sel] if averaged else n2
    pose = r.pose_sigma[sel]
    directional, yaw = r.directional[sel], r.yaw_sigma[sel]
    yaw2 = yaw ** 2
    jitter_row = None
    if directional.any() and np.any(yaw > 0):
        jitter_row = sigma_row(np.sqrt(yaw2))
    return BinColumns(r.xy[sel, 0], r.xy[sel, 1], noise + opt.shadowing_db ** 2,
                      (_DB20 * pose) ** 2 if np.any(pose > 0) else None,
                      directional if directional.any() else None, bool(directional.all()),
                      r.cos_sin[0][sel], r.cos_sin[1][sel], r.spread[sel, 0],
                      r.spread[sel, 1],
                      r.spread[sel, 2], yaw2 + r.turn_var[sel], jitter_row,
                      opt.min_distance_m ** 2, float(opt.gain_dbi), float(opt.pattern_floor_db),
                      _members(r, sel) if averaged and opt.bin_extent else None,
                      r.count[sel] if averaged and opt.lobe_error else None)


def _members(r: Readings, sel: slice | np.ndarray) -> Members | None:
    """The readings of the bins ``sel`` (:class:`localize.bin_shapes.Members`); None
    when they are unknown."""
    # Within the clamp every bin is near: the near field's bound applies to a lone
    # reading too.
    reach = np.maximum(reach2(r.spread[sel, 0], r.spread[sel, 1], r.spread[sel, 2]),
                       r.options.min_distance_m ** 2)
    if r.member_xy is None:
        return None
    return Members(r.member_start[sel], r.count[sel].astype(np.intp), reach, r.yaw_sigma[sel],
                   np.maximum(r.pose_sigma[sel], r.options.position_floor_m),
                   r.member_xy[:, 0], r.member_xy[:, 1], np.cos(r.member_b),
                   np.sin(r.member_b))


def shape_and_variance(r: Readings, pts: np.ndarray, idx: np.ndarray | None = None, *,
                       averaged: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """The model's mean reading without its level (dB) and its error variance (dB²), of
    the bins ``idx`` (all by default; columns) for every point (rows) of ``pts`` (M, 2):
    the variance of the bin's mean reading (``averaged``) or of one of its readings."""
    b = _bins(r, slice(None) if idx is None else idx, averaged)
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    shape, var, _ = shape_var(b, pts[:, :1], pts[:, 1:])
    return shape, var


@dataclass(frozen=True, eq=False)
class _Prepared:
    """What :func:`_block` needs of the readings, gathered once per :class:`Readings`."""

    got: BinColumns
    miss: BinColumns | None
    onehot: np.ndarray  # (G, L) one-hot levels of the received bins
    got_level: np.ndarray
    miss_level: np.ndarray
    hot: np.ndarray  # (Q, L) one-hot levels of the censored bins
    w: np.ndarray
    value: np.ndarray
    sens: np.ndarray
    q: np.ndarray
    wc: np.ndarray
    log_var0: np.ndarray  # log of the received bins' point-free variance


def _prepare(r: Readings) -> _Prepared:
    got, miss, onehot, hot = r._columns
    gc = _bins(r, got, True)
    return _Prepared(gc, _bins(r, miss, False) if miss.size else None,
                     onehot, r.level[got], r.level[miss], hot, r.weight[got], r.value[got],
                     r.sensitivity[miss], r.dropout[miss], r.weight[miss] * r.count[miss],
                     np.log(gc.var0))


def _by_bin(level: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Each bin's level for every point: (M, L) levels to (M, bins), or a broadcast
    column when there is one level."""
    return level if level.shape[1] == 1 else level[:, idx]


def _block(r: Readings, pts: np.ndarray) -> np.ndarray:
    """Log-likelihood of the points ``pts`` (module notes).

    The arithmetic works in place on (points, bins) arrays: it is bound by memory
    traffic, not by the operations."""
    c = r._prepared
    px, py = pts[:, :1], pts[:, 1:]
    shape, var, varies = shape_var(c.got, px, py)
    w = c.w
    # A variance the same for every point gives one row of weights.
    a = w / (var if varies else var[:1])
    resid0 = np.subtract(c.value, shape, out=shape)
    den = a @ c.onehot
    level = ((a * resid0) @ c.onehot) / np.where(den > 0, den, 1.0)
    res = resid0 - _by_bin(level, c.got_level)
    if c.miss is not None:
        shape_m, var_m, varies_m = shape_var(c.miss, px, py)
        sd = np.sqrt(var_m, out=var_m) if varies_m else np.sqrt(var_m[:1])
        q, p = c.q, 1.0 - c.q
        for _ in range(_NEWTON):
            # Newton steps of the level on the whole likelihood, silence included: the
            # received readings alone put it too high when few clear the sensitivity.
            z = _standard_gap(c, level, shape_m, sd)
            phi = z * -0.5
            phi *= z
            np.exp(phi, out=phi)
            phi /= math.sqrt(2.0 * math.pi)
            pm = ndtr(z)
            pm *= p
            pm += q
            g1 = np.multiply(phi, p, out=phi)
            pm *= sd
            g1 /= pm  # -d log pm / dL
            h1 = np.divide(z, sd, out=pm)
            h1 += g1
            h1 *= g1  # -d² log pm / dL², >= 0
            ar = a * res
            g1 *= c.wc
            grad = ar @ c.onehot - g1 @ c.hot
            np.maximum(h1, 0.0, out=h1)
            h1 *= c.wc
            hess = den + h1 @ c.hot
            level = level + grad / np.where(hess > 0, hess, 1.0)
            res = np.subtract(resid0, _by_bin(level, c.got_level), out=res)
        z = _standard_gap(c, level, shape_m, sd)
    ar = a * res
    ar *= res
    ll = -0.5 * np.sum(ar, axis=1)
    if varies:  # the variance depends on the point (pose jitter, the near field)
        # Relative to the point-free variance, so that a block without near bins (whose
        # variance does not vary) has the same constant as one with them.
        lv = np.log(var, out=var)
        lv -= c.log_var0
        lv *= w
        ll -= 0.5 * np.sum(lv, axis=1)
    if c.miss is not None:
        pm = ndtr(z, out=z)
        pm *= p
        pm += q
        np.log(pm, out=pm)
        pm *= c.wc
        ll += np.sum(pm, axis=1)
    return ll


def _standard_gap(c: _Prepared, level: np.ndarray, shape_m: np.ndarray, sd: np.ndarray
                  ) -> np.ndarray:
    """``(S − L − shape)/σ`` of every censored bin for every point."""
    z = np.subtract(c.sens, _by_bin(level, c.miss_level))
    z -= shape_m
    z /= sd
    return z


def log_likelihood(readings: Readings, points: np.ndarray) -> np.ndarray:
    """Log-likelihood (up to a constant) of emitter positions given the readings.

    Parameters
    ----------
    readings
        From :func:`bin_readings`.
    points
        (M, 2) candidate positions, metres.

    Returns
    -------
    ndarray
        (M,) log-likelihood of each point, with each level at its best value for that
        point (profiled out); all zeros when nothing was received (every position
        explains silence equally well).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not readings.heard:
        return np.zeros(pts.shape[0])
    out = np.empty(pts.shape[0])
    # Blocks small enough for their temporaries to stay in the cache.
    step = max(8, _BLOCK_CELLS // max(len(readings), 1))
    for a in range(0, pts.shape[0], step):
        out[a:a + step] = _block(readings, pts[a:a + step])
    return out
