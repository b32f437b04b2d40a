"""The posterior of the emitter position over the map from all the readings of a log (or
of several, fused), and its summary: the 95 % credible region, the maximum-a-posteriori
point and the radius about it that holds 95 %.

Notes
-----
The prior is uniform over the map's free space (or, without a map, over the readings'
bounding box grown by :data:`NO_MAP_MARGIN_M`).  The likelihood is that of
:mod:`localize.readings_model`.  The posterior is evaluated on an adaptive grid: square
cells over the map, each cell's mass its density at the centre times its area; the cells
that hold the top 99 % of the mass, and their neighbours, are split in four until the
95 % credible set holds at least ``min_cells`` cells (the set is then resolved), down to
millimetre cells.  The region is the union of the cells of the credible set (the
highest-density cells holding 95 % of the mass), clipped to the free space.

The model's noise is checked against the readings: when the residuals at the
maximum-a-posteriori point are larger than the model's variance (beyond three standard
errors of their χ² spread), the excess is taken as shadowing (correlated over
``shadowing_corr_m``) and the posterior is computed again.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import shapely
from scipy.spatial import cKDTree

from .fitting import DB20
from .logs import RssLog
from .lobe_table import lookup, sigma_row, stepped_pattern, theta_index
from .log_scatter import MIN_NOISE_SAMPLES, scatter_noise
from .readings_model import (ModelOptions, Readings, bin_readings, log_likelihood,
                             shape_and_variance, with_noise, with_shadowing)

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["NO_MAP_MARGIN_M", "Posterior", "posterior"]

#: Without a map, the prior covers the readings' bounding box grown by this, metres.
NO_MAP_MARGIN_M = 20.0
_SPLIT_MASS = 0.99
_MIN_CELL_M = 1e-3
_N_STARTS = 4  # local searches from the densest cells of the first grid
_CLIMB_ROUNDS = 16
_CLIMB_GAIN = 1e-3  # nats: smaller gains are a plateau, not a slope
_CLIMB_STOP_M = 5e-3
_ANCHOR_CELL_M = 0.02
_N_STRONGEST = 2  # climbs from the strongest bins of each level
_NEAR_STEP_M = 0.1  # their first step: the near field's scale, not the grid's
_MAX_CELLS = 40_000  # a bound on memory and time, far above what a log needs


@dataclass(frozen=True, eq=False)
class Posterior:
    """The posterior of one emitter's position, summarised.

    Attributes
    ----------
    region
        The credible region (Polygon or MultiPolygon, map frame).
    region_area_m2
        Its area, m².
    x, y
        The maximum-a-posteriori point (the centre of the densest cell).
    radius95_m
        Radius about ``(x, y)`` of the disc holding ``credible`` of the mass.
    compact
        Whether that disc covers at most :data:`COMPACT_SHARE` of the prior's area.
    centers, sizes, mass
        The final cells: (K, 2) centres, (K,) side lengths, (K,) normalised masses.
    shadowing_db
        The shadowing the final likelihood allowed for, dB.
    heard
        Whether any reading was received (without one the posterior is the prior).
    """

    region: BaseGeometry
    region_area_m2: float
    x: float
    y: float
    radius95_m: float
    compact: bool
    centers: np.ndarray
    sizes: np.ndarray
    mass: np.ndarray
    shadowing_db: float
    heard: bool

    def summary(self) -> dict[str, float] | None:
        """``{"x", "y", "radius95_m"}`` when compact, else None."""
        if not self.compact:
            return None
        return {"x": self.x, "y": self.y, "radius95_m": self.radius95_m}

    def holds(self, x: float, y: float, tol: float = 1e-9) -> bool:
        """Whether the credible region holds ``(x, y)`` (within ``tol`` metres)."""
        return bool(self.region.distance(shapely.Point(x, y)) <= tol)


#: The posterior point is reported when its 95 % disc covers at most this share of the
#: prior's area.
COMPACT_SHARE = 0.25


def _prior_support(world: Map | BaseGeometry | None, readings: Readings) -> BaseGeometry:
    """The map's free space; without a map the readings' box grown by the margin (about
    the origin when there are no readings either)."""
    if world is not None:
        return getattr(world, "free", world)
    if len(readings) == 0:
        m = NO_MAP_MARGIN_M
        return shapely.box(-m, -m, m, m)
    lo = readings.xy.min(axis=0) - NO_MAP_MARGIN_M
    hi = readings.xy.max(axis=0) + NO_MAP_MARGIN_M
    return shapely.box(lo[0], lo[1], hi[0], hi[1])


def _start_cells(support: BaseGeometry, n_cells: int) -> tuple[np.ndarray, float, np.ndarray]:
    """The first grid over the support's box: all centres, the side, and which centres
    lie in the support."""
    x0, y0, x1, y1 = support.bounds
    h = math.sqrt(max((x1 - x0) * (y1 - y0), 1e-12) / n_cells)
    xs = np.arange(x0 + h / 2, x1 + h / 2, h)
    ys = np.arange(y0 + h / 2, y1 + h / 2, h)
    gx, gy = np.meshgrid(xs, ys)
    c = np.stack([gx.ravel(), gy.ravel()], axis=-1)
    keep = shapely.contains_xy(support, c[:, 0], c[:, 1])
    if not keep.any():  # a support thinner than a cell: its representative point
        p = support.representative_point()
        return np.array([[p.x, p.y]]), h, np.array([True])
    return c, h, keep


def _holding(centers: np.ndarray, sizes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Which cells hold at least one of the points."""
    if points.size == 0 or centers.size == 0:
        return np.zeros(centers.shape[0], dtype=bool)
    # The nearest point in the max-norm is the one a cell holds if it holds any.
    gap, _ = cKDTree(points).query(centers, k=1, p=np.inf)
    return gap <= sizes / 2.0 * 1.000001


def _masses(logp: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    w = np.exp(logp - logp.max()) * sizes * sizes
    return w / w.sum()


def _credible(logp: np.ndarray, mass: np.ndarray, level: float) -> np.ndarray:
    """Indices of the densest cells holding ``level`` of the mass."""
    order = np.argsort(-logp, kind="stable")
    k = int(np.searchsorted(np.cumsum(mass[order]), level * (1.0 - 1e-12))) + 1
    return order[:min(k, order.size)]


def _to_split(centers: np.ndarray, sizes: np.ndarray, logp: np.ndarray, mass: np.ndarray
              ) -> np.ndarray:
    """The cells to split: the densest holding 99.9 % and the cells touching them."""
    top = _credible(logp, mass, _SPLIT_MASS)
    tree = cKDTree(centers)
    reach = (sizes[top] + sizes.max()) / 2.0 * 1.001
    near = tree.query_ball_point(centers[top], reach, p=np.inf)
    pick = np.zeros(centers.shape[0], dtype=bool)
    pick[top] = True
    # Every (top cell, candidate) pair at once: the candidates that touch their top cell.
    counts = np.fromiter((len(c) for c in near), dtype=np.intp, count=len(near))
    if counts.sum():
        cand = np.concatenate([np.asarray(c, dtype=np.intp) for c in near])
        t = np.repeat(top, counts)
        gap = np.max(np.abs(centers[cand] - centers[t]), axis=1)
        pick[cand[gap <= (sizes[cand] + sizes[t]) / 2.0 * 1.001]] = True
    return np.flatnonzero(pick & (sizes > _MIN_CELL_M))


def _split(centers: np.ndarray, sizes: np.ndarray, idx: np.ndarray, support: BaseGeometry,
           anchors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The four children of each cell ``idx`` whose centre lies in the support or that
    hold an anchor (a mode next to an obstacle must keep its cell)."""
    q = sizes[idx] / 4.0
    off = np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]], dtype=float)
    kids = (centers[idx][:, None, :] + off[None, :, :] * q[:, None, None]).reshape(-1, 2)
    ksz = np.repeat(sizes[idx] / 2.0, 4)
    keep = shapely.contains_xy(support, kids[:, 0], kids[:, 1]) | _holding(kids, ksz, anchors)
    return kids[keep], ksz[keep]


def _climb(readings: Readings, starts: np.ndarray, step: float, support: BaseGeometry
           ) -> np.ndarray:
    """Local maxima of the likelihood from each start: a compass search, all starts at
    once, the step grown after a move and halved when no neighbour is better, down to
    :data:`_CLIMB_STOP_M`; the searches that converged within :data:`_CLIMB_ROUNDS`."""
    off = np.array([[1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]],
                   dtype=float)
    pts = starts.copy()
    val = log_likelihood(readings, pts)
    steps = np.full(pts.shape[0], step)
    for left in range(_CLIMB_ROUNDS, 0, -1):
        # A search that halves its step in every round left and still ends at or above
        # the stop cannot converge: it is dropped now rather than after its rounds.
        steps[steps / 2.0 ** left >= _CLIMB_STOP_M] = np.inf
        live = (steps >= _CLIMB_STOP_M) & np.isfinite(steps)
        if not live.any():
            break
        cand = (pts[live][:, None, :] + off[None] * steps[live][:, None, None]).reshape(-1, 2)
        inside = shapely.contains_xy(support, cand[:, 0], cand[:, 1])
        cv = np.full(cand.shape[0], -np.inf)
        if inside.any():
            cv[inside] = log_likelihood(readings, cand[inside])
        cv = cv.reshape(-1, off.shape[0])
        k = np.argmax(cv, axis=1)
        better = cv[np.arange(k.size), k] > val[live] + _CLIMB_GAIN
        idx = np.flatnonzero(live)
        up = idx[better]
        pts[up] = cand.reshape(-1, off.shape[0], 2)[better, k[better]]
        val[up] = cv[better, k[better]]
        # Longer strides along a ridge after a success, shorter after a failure.
        steps[up] = np.minimum(steps[up] * 1.5, step)
        steps[idx[~better]] /= 2.0
    # A search still striding after its rounds is on a broad slope that the grid
    # resolves by itself; only converged ones mark sharp modes.
    return pts[steps < _CLIMB_STOP_M]


def _starts(centers: np.ndarray, sizes: np.ndarray, logp: np.ndarray) -> np.ndarray:
    """The densest first-grid cells, at least three cells apart."""
    order = np.argsort(-logp, kind="stable")
    picked: list[np.ndarray] = []
    for i in order:
        c = centers[i]
        if all(np.max(np.abs(c - p)) > 3.0 * sizes[i] for p in picked):
            picked.append(c)
            if len(picked) == _N_STARTS:
                break
    return np.array(picked).reshape(-1, 2)


def _strongest(readings: Readings, support: BaseGeometry) -> np.ndarray:
    """The poses of the :data:`_N_STRONGEST` strongest received bins of each level
    that lie in the support."""
    out = []
    for k in range(readings.n_levels):
        idx = np.flatnonzero(readings.present & (readings.level == k))
        top = idx[np.argsort(-readings.value[idx], kind="stable")[:_N_STRONGEST]]
        out.append(readings.xy[top])
    pts = np.concatenate(out) if out else np.zeros((0, 2))
    return pts[shapely.contains_xy(support, pts[:, 0], pts[:, 1])]


def _anchor_cells(centers: np.ndarray, sizes: np.ndarray, anchors: np.ndarray) -> np.ndarray:
    """Cells holding an anchor (a local maximum) that are still coarser than
    :data:`_ANCHOR_CELL_M`: a sharp mode must not hide between coarse cell centres."""
    idx = np.flatnonzero(_holding(centers, sizes, anchors))
    return idx[sizes[idx] > _ANCHOR_CELL_M]


def _refine(readings: Readings, support: BaseGeometry, seeds: np.ndarray, *, credible: float,
            n_cells: int, min_cells: int, max_rounds: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cells, sizes and log-densities of the adaptive grid (module notes)."""
    grid, h, inside = _start_cells(support, n_cells)
    centers, sizes = grid[inside], np.full(int(inside.sum()), h)
    logp = log_likelihood(readings, centers)
    climbed = np.zeros((0, 2))
    if readings.heard:
        # Beside the densest first-grid cells, the strongest bins' poses: an emitter
        # passed within centimetres makes a mode far narrower than any first cell.
        climbed = np.concatenate([
            _climb(readings, _starts(centers, sizes, logp), h / 2.0, support),
            _climb(readings, _strongest(readings, support), _NEAR_STEP_M, support)])
    # Seeds (where the lines meet) mark modes too sharp for the first grid to see.
    anchors = np.concatenate([climbed, seeds]) if readings.heard else climbed
    # A first-grid cell whose centre is off the support but which holds an anchor.
    extra = grid[~inside & _holding(grid, np.full(grid.shape[0], h), anchors)]
    if extra.size:
        centers = np.concatenate([centers, extra])
        sizes = np.concatenate([sizes, np.full(extra.shape[0], h)])
        logp = np.concatenate([logp, log_likelihood(readings, extra)])
    for _ in range(max_rounds + 8):
        mass = _masses(logp, sizes)
        forced = _anchor_cells(centers, sizes, anchors)
        resolved = _credible(logp, mass, credible).size >= min_cells
        if (resolved and forced.size == 0) or centers.shape[0] > _MAX_CELLS:
            break
        idx = forced if resolved else np.union1d(_to_split(centers, sizes, logp, mass), forced)
        if idx.size == 0:
            break
        kids, ksz = _split(centers, sizes, idx, support, anchors)
        keep = np.ones(centers.shape[0], dtype=bool)
        keep[idx] = False
        centers = np.concatenate([centers[keep], kids])
        sizes = np.concatenate([sizes[keep], ksz])
        logp = np.concatenate([logp[keep], log_likelihood(readings, kids)])
    return centers, sizes, logp


def _residual_noise(r: Readings, x: float, y: float) -> float | None:
    """The receiver noise (dB) of the scatter of second differences of consecutive
    readings' residuals from the model at ``(x, y)`` (the level drops out of them); None
    when fewer than :data:`localize.log_scatter.MIN_NOISE_SAMPLES` triples are at hand.

    Unlike the log's own measure (:func:`localize.log_scatter.log_noise`), the profile's
    curvature is taken out: near the emitter, and where a directional lobe sweeps past
    it, the readings' second differences are the model's, not the receiver's.  Triples
    with a reading within ``min_distance_m`` of the point, where the model does not know
    the loss, are left out."""
    if r.member_v is None or r.member_xy.shape[0] < 3:
        return None
    opt = r.options
    count = r.count.astype(np.intp)
    directional = np.repeat(r.directional, count)
    d2 = (r.member_xy[:, 0] - x) ** 2 + (r.member_xy[:, 1] - y) ** 2
    shape = -0.5 * DB20 * np.log(np.maximum(d2, opt.min_distance_m ** 2))
    if directional.any():
        dx, dy = x - r.member_xy[:, 0], y - r.member_xy[:, 1]
        cb, sb = np.cos(r.member_b), np.sin(r.member_b)
        j0, wt = theta_index(np.arctan2(dy * cb - dx * sb, dx * cb + dy * sb))
        mean_t, _ = stepped_pattern(float(opt.gain_dbi), float(opt.pattern_floor_db))
        gain = lookup(mean_t, sigma_row(np.repeat(r.yaw_sigma, count)), j0, wt)
        shape = shape + np.where(directional, gain, 0.0)
    res = r.member_v - shape
    ok = (np.isfinite(res[2:]) & np.isfinite(res[1:-1]) & np.isfinite(res[:-2])
          & ~r.member_first[1:-1] & ~r.member_first[2:])
    far = d2 >= opt.min_distance_m ** 2
    ok &= far[2:] & far[1:-1] & far[:-2]
    d = (res[2:] - 2.0 * res[1:-1] + res[:-2])[ok]
    if d.size < MIN_NOISE_SAMPLES:
        return None
    return scatter_noise(d)


#: The residuals' noise replaces the log's when it is lower by more than this share.
_CLEANER_SHARE = 0.1


def _cleaner_noise(readings: Readings, x: float, y: float) -> float | None:
    """The receiver noise the model's residuals at ``(x, y)`` show
    (:func:`_residual_noise`) when it is more than
    :data:`_CLEANER_SHARE` below the log's own measure, else None.  The log's measure
    takes the profile's curvature near the emitter for noise (directional logs: 0.59 dB
    median, 0.88 dB at the 90th percentile, for a simulated 0.5 dB); noise above it is
    the residual check's to find.  Logs fused with different noises keep theirs."""
    noise = readings.noise
    if noise.size == 0 or np.ptp(noise) > 0.0:
        return None
    got = _residual_noise(readings, x, y)
    if got is None or got >= (1.0 - _CLEANER_SHARE) * float(noise[0]):
        return None
    return got


_MIN_CORRELATED_DB = 0.25  # below this, correlated residuals are taken as chance
#: Standard errors (under independent residuals) the correlated shadowing's s² must
#: reach to be allowed for: the spread check's three, one-sided.
_CORRELATED_Z = 3.0
_CORR_CHUNK = 128  # rows of ρ per block: small blocks stay in the cache
_CORR_KEEP = 2048  # bins up to which ρ is computed once (at most 32 MB)


def _noise_check(readings: Readings, x: float, y: float) -> ModelOptions | None:
    """The reading model the residuals at ``(x, y)`` call for, or None when they agree
    with it.

    Two checks, the larger shadowing wins: their mean standardized square beyond 3
    standard errors of its χ² spread above 1 adds the excess variance as shadowing;
    and residuals correlated between bins within the correlation length (the
    shadowing's signature, :func:`_correlated_shadowing`) call for that much shadowing
    even when their spread looks right, because correlated errors taken for
    independent ones make the region too small."""
    r, opt = readings, readings.options
    n = int(r.present.sum())
    if n < 5:
        return None
    shape, var = shape_and_variance(r, np.array([[x, y]]))
    shape, var = shape[0], var[0]
    p = r.present
    lev = np.zeros(r.n_levels)
    for k in range(r.n_levels):
        m = p & (r.level == k)
        if m.any():
            lev[k] = float(np.average(r.value[m] - shape[m], weights=1.0 / var[m]))
    res = r.value[p] - shape[p] - lev[r.level[p]]
    wanted = opt.shadowing_db
    ratio = float(np.mean(res ** 2 / var[p]))
    band = 3.0 * math.sqrt(2.0 / max(n - 3, 1))
    if ratio > 1.0 + band:
        excess = float(np.mean(res ** 2) - np.mean(var[p]))
        if excess > 0.0:
            wanted = math.sqrt(opt.shadowing_db ** 2 + excess)
    if opt.shadowing_db == 0.0:
        s2, se = _correlated_shadowing(r.xy[p], res, var[p], r.level[p],
                                       opt.shadowing_corr_m)
        if s2 >= max(_MIN_CORRELATED_DB ** 2, _CORRELATED_Z * se):
            wanted = max(wanted, math.sqrt(s2))
    return replace(opt, shadowing_db=wanted) if wanted > opt.shadowing_db else None


def _correlated_shadowing(xy: np.ndarray, res: np.ndarray, var: np.ndarray, level: np.ndarray,
                          corr_m: float) -> tuple[float, float]:
    """The shadowing variance (dB²) whose correlation best explains the products of
    residuals of distinct bins (0 when none does), and its standard error when the
    residuals are independent (no shadowing).

    ``s² = Σ w ρc e_i e_j / Σ w ρc²`` over pairs ``i ≠ j`` with ``w = 1/(v_i v_j)``: least
    squares of the products on the correlation.  ``ρc`` is ``ρ = exp(−r/ℓ)`` centred the
    way the residuals are: each level's fitted value (its weighted mean residual, weights
    ``1/v``) takes out the shadowing its bins share, so that a raw ``ρ`` would find a
    third of it.  With independent residuals of variances ``v``, the numerator has
    variance ``2·Σ w ρc²`` (each unordered pair twice), so ``se(s²) = √(2/Σ w ρc²)``:
    hundreds of bins within a correlation length make a small ``s²`` significant, a few
    do not."""
    n_lev = int(level.max()) + 1
    a = np.zeros((res.size, n_lev))
    a[np.arange(res.size), level] = 1.0 / var
    a /= a.sum(axis=0, keepdims=True)
    rho_a = np.zeros((res.size, n_lev))  # Σ_l ρ_il a_l, per level of l
    # The blocks of ρ are kept for the second sweep while they are small enough.
    keep = res.size <= _CORR_KEEP
    kept = []
    for lo in range(0, res.size, _CORR_CHUNK):
        blk = slice(lo, lo + _CORR_CHUNK)
        rho = _rho(xy, blk, corr_m)
        rho_a[blk] = rho @ a
        if keep:
            kept.append(rho)
    a_rho_a = a.T @ rho_a
    num = den = 0.0
    for k, lo in enumerate(range(0, res.size, _CORR_CHUNK)):
        blk = slice(lo, lo + _CORR_CHUNK)
        rho = kept[k] if keep else _rho(xy, blk, corr_m)
        if n_lev == 1:  # the same values as the gathers below, as broadcasts
            rc = rho - rho_a[blk, :1]
            rc -= rho_a[:, 0]
            rc += a_rho_a[0, 0]
        else:
            rc = (rho - rho_a[blk][:, level] - rho_a[:, level[blk]].T
                  + a_rho_a[level[blk]][:, level])
        rows = np.arange(rho.shape[0])
        rc[rows, rows + lo] = 0.0  # a bin with itself holds its noise, not the correlation
        w = rc / (var[blk, None] * var[None, :])
        num += float(np.sum(w * res[blk, None] * res[None, :]))
        w *= rc
        den += float(np.sum(w))
    if not den > 0.0:
        return 0.0, math.inf
    return max(num / den, 0.0), math.sqrt(2.0 / den)


def _rho(xy: np.ndarray, blk: slice, corr_m: float) -> np.ndarray:
    d = np.hypot(xy[blk, None, 0] - xy[None, :, 0], xy[blk, None, 1] - xy[None, :, 1])
    return np.exp(-d / corr_m)


def _peak(readings: Readings, centers: np.ndarray, sizes: np.ndarray, logp: np.ndarray,
          best: int, support: BaseGeometry) -> np.ndarray:
    """The densest cell's centre climbed to the maximum within the cell's reach: a point
    of the posterior, not of the grid (the residual check must look at a maximum: a
    sharp mode's residuals a few millimetres off it read as shadowing)."""
    top = centers[best]
    peak = _climb(readings, top[None, :], float(sizes[best]) / 2.0, support)
    if peak.size and log_likelihood(readings, peak)[0] >= logp[best]:
        return peak[0]
    return top


def _region(centers: np.ndarray, sizes: np.ndarray, idx: np.ndarray, support: BaseGeometry
            ) -> BaseGeometry:
    half = sizes[idx] / 2.0
    c = centers[idx]
    boxes = shapely.box(c[:, 0] - half, c[:, 1] - half, c[:, 0] + half, c[:, 1] + half)
    cells = shapely.union_all(boxes)
    return shapely.intersection(cells, support)


def posterior(logs: RssLog | Sequence[RssLog], world: Map | BaseGeometry | None = None, *,
              options: ModelOptions = ModelOptions(), credible: float = 0.95,
              seeds: np.ndarray | None = None, n_cells: int = 600, min_cells: int = 24,
              max_rounds: int = 14) -> Posterior:
    """The posterior of the emitter position from the readings of one or more logs.

    Parameters
    ----------
    logs
        One validated log, or several logs of the same emitter (fused: the product of
        their likelihoods, each with its own level, sensitivity and dropouts).
    world
        The map (:class:`geometry.Map`, or a shapely geometry of the free space): the
        prior's support.  None: the readings' box grown by :data:`NO_MAP_MARGIN_M`.
    options
        The reading model (:class:`localize.readings_model.ModelOptions`).
    credible
        Probability of the credible region, in (0, 1).
    seeds
        (K, 2) points where a sharp mode may lie (a line fix, where lines meet): the grid
        is refined to :data:`_ANCHOR_CELL_M` about each, so that no narrow mode goes
        unseen between the first grid's cell centres.
    n_cells, min_cells, max_rounds
        Cells of the first grid over the support; cells the credible set must hold to be
        resolved; most rounds of refinement.

    Returns
    -------
    Posterior
        The region, the maximum-a-posteriori point, its 95 % radius and the cells.

    Examples
    --------
    One omni robot drives 10 m east and 10 m north; the emitter at (4, 3):

    >>> import numpy as np
    >>> from shapely.geometry import box
    >>> from localize import RssLog
    >>> s = np.linspace(0.0, 10.0, 101)
    >>> x, y = np.r_[s, np.full(101, 10.0)], np.r_[np.zeros(101), s]
    >>> n = x.size
    >>> log = RssLog.from_columns({"robot": ["r0"] * n, "t": 0.2 * np.arange(n),
    ...     "x": x, "y": y, "yaw": np.zeros(n), "antenna": ["omni"] * n,
    ...     "offset": np.zeros(n),
    ...     "rss_dbm": 20.0 - 20.0 * np.log10(np.hypot(x - 4.0, y - 3.0))})
    >>> post = posterior(log, box(-5, -5, 15, 15))
    >>> round(post.x, 1), round(post.y, 1), post.holds(4.0, 3.0), post.compact
    (4.0, 3.0, True, True)
    """
    readings = bin_readings(logs, options)
    support = _prior_support(world, readings)
    seeds = np.zeros((0, 2)) if seeds is None else np.asarray(seeds, dtype=float).reshape(-1, 2)
    seeds = seeds[shapely.contains_xy(support, seeds[:, 0], seeds[:, 1])]
    kw = dict(credible=credible, n_cells=n_cells, min_cells=min_cells, max_rounds=max_rounds)
    centers, sizes, logp = _refine(readings, support, seeds, **kw)
    best = int(np.argmax(logp))
    if readings.heard:
        peak = _peak(readings, centers, sizes, logp, best, support)
        cleaner = _cleaner_noise(readings, *peak)
        if cleaner is not None:
            readings = with_noise(readings, cleaner)
            seeds = np.vstack([seeds, peak[None, :]])
            centers, sizes, logp = _refine(readings, support, seeds, **kw)
            best = int(np.argmax(logp))
            peak = _peak(readings, centers, sizes, logp, best, support)
    better = _noise_check(readings, *peak) if readings.heard else None
    if better is not None:
        readings = with_shadowing(readings, better.shadowing_db)
        # The first pass's maximum stays an anchor: the second pass must not lose a
        # sharp mode the first one found.
        seeds = np.vstack([seeds, centers[best][None, :]])
        centers, sizes, logp = _refine(readings, support, seeds, **kw)
        best = int(np.argmax(logp))
    mass = _masses(logp, sizes)
    idx = _credible(logp, mass, credible)
    # Heard nothing: every place explains the silence, the region is the whole support.
    region = _region(centers, sizes, idx, support) if readings.heard else support
    top = _peak(readings, centers, sizes, logp, best, support) if readings.heard else centers[best]
    x, y = (float(v) for v in top)
    dist = np.hypot(centers[:, 0] - x, centers[:, 1] - y)
    order = np.argsort(dist, kind="stable")
    k = int(np.searchsorted(np.cumsum(mass[order]), credible * (1.0 - 1e-12)))
    radius = float(dist[order[min(k, order.size - 1)]] + sizes[order[min(k, order.size - 1)]]
                   / math.sqrt(2.0))
    compact = bool(readings.heard and math.pi * radius ** 2 <= COMPACT_SHARE * support.area)
    return Posterior(region, float(region.area), x, y, radius, compact, centers, sizes, mass,
                     float(readings.options.shadowing_db), bool(readings.heard))
