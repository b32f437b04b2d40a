"""The fast log-likelihood of :mod:`localize.readings_model` (with
:mod:`localize.bin_shapes` and :mod:`localize.lobe_table`) against a plain reference.

The library evaluates the likelihood in cache-sized blocks, in place, with the bins'
point-independent columns gathered once and the lobe table's row found without
``np.interp``.  The reference below is the direct transcription of the model (the code
before those changes, full (points, bins) arrays, ``np.interp``): both must agree to
rounding on logs that exercise every term (pose and heading jitter, censored bins, omni
and directional bins in one log, several levels, shadowing).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import ndtr

from localize.lobe_table import TABLE_SIGMA, TABLE_THETA, sigma_index, smoothed_pattern
from localize.readings_model import (ModelOptions, Readings, bin_readings, log_likelihood,
                                     with_shadowing)
from test_readings_model import make_log, robot_columns, square_path

_DB20 = 20.0 / math.log(10.0)
AGREE_TOL = 1e-9  # log-likelihood units, relative to max(1, |ll|)


def _ref_lookup(table, sigma, j0, wt):
    fs = np.interp(sigma, TABLE_SIGMA, np.arange(TABLE_SIGMA.size))
    i0 = np.minimum(fs.astype(np.int64), TABLE_SIGMA.size - 2)
    ws = fs - i0
    width = table.shape[1]
    flat = table.ravel()
    at = i0 * width + j0
    lo = flat.take(at) + (flat.take(at + 1) - flat.take(at)) * wt
    hi = flat.take(at + width) + (flat.take(at + width + 1) - flat.take(at + width)) * wt
    return lo + (hi - lo) * ws


def _ref_shape_and_variance(r: Readings, pts, sel, averaged=True):
    opt = r.options
    xy, count, pose = r.xy[sel], r.count[sel], r.pose_sigma[sel]
    dx = pts[:, None, 0] - xy[None, :, 0]
    dy = pts[:, None, 1] - xy[None, :, 1]
    d2 = np.maximum(dx * dx + dy * dy, opt.min_distance_m ** 2)
    shape = (-0.5 * _DB20) * np.log(d2)
    n2 = r.noise[sel] ** 2
    var = np.broadcast_to((n2 / count if averaged else n2) + opt.shadowing_db ** 2, d2.shape)
    if np.any(pose > 0):
        var = var + (_DB20 * pose) ** 2 / d2
    directional, yaw = r.directional[sel], r.yaw_sigma[sel]
    if directional.any():
        cb, sb = np.cos(r.boresight[sel]), np.sin(r.boresight[sel])
        theta = np.arctan2(dy * cb - dx * sb, dx * cb + dy * sb)
        sxx, syy, sxy = r.spread[sel, 0], r.spread[sel, 1], r.spread[sel, 2]
        swing = (dy * dy * sxx - 2.0 * dx * dy * sxy + dx * dx * syy) / (d2 * d2)
        mean_t, var_t = smoothed_pattern(float(opt.gain_dbi), float(opt.pattern_floor_db))
        ft = np.abs(theta) * ((TABLE_THETA // 2) / np.pi)
        j0 = np.minimum(ft.astype(np.int64), TABLE_THETA // 2 - 1)
        wt = ft - j0
        spread_all = np.sqrt(yaw ** 2 + r.turn_var[sel] + swing)
        gain = _ref_lookup(mean_t, spread_all, j0, wt)
        shape = shape + np.where(directional, gain, 0.0)
        if np.any(yaw > 0):
            spread = _ref_lookup(var_t, np.broadcast_to(yaw, theta.shape), j0, wt)
            var = var + np.where(directional, spread, 0.0)
        if averaged and opt.lobe_error:  # the lobe's error over the bin's spread
            var = var + np.where(directional, _ref_lookup(var_t, spread_all, j0, wt) / count,
                                 0.0)
    if averaged and opt.bin_extent:
        shape, var = _ref_near(r, pts, np.arange(len(r))[sel], shape, var)
    return shape, var


def _ref_near(r: Readings, pts, bins, shape, var):
    """The near bins' mean over their readings, one bin at a time: the model at each
    reading (clamped distance loss, the lobe at the reading's boresight spread by the
    heading jitter and the position floor's σ_p/max(d, σ_p)), its mean; as the variance,
    the point-free one plus the mean of the readings' floor variances (distance loss and
    lobe) plus the second moment of a uniform law over the free-space excess (down to
    σ_p)."""
    opt = r.options
    shape, var = shape.copy(), np.array(var, dtype=float)
    mean_t, var_t = smoothed_pattern(float(opt.gain_dbi), float(opt.pattern_floor_db))
    for col, k in enumerate(bins):
        sxx, syy, sxy = r.spread[k]
        lam = 0.5 * (sxx + syy) + math.hypot(0.5 * (sxx - syy), sxy)
        reach2 = max(3.0 * max(lam, 0.0) * 100.0, opt.min_distance_m ** 2)
        d2c = (pts[:, 0] - r.xy[k, 0]) ** 2 + (pts[:, 1] - r.xy[k, 1]) ** 2
        rows = np.flatnonzero(d2c < reach2)
        if rows.size == 0:
            continue
        lo, n = int(r.member_start[k]), int(r.count[k])
        q, b = r.member_xy[lo:lo + n], r.member_b[lo:lo + n]
        ex = pts[rows, None, 0] - q[None, :, 0]
        ey = pts[rows, None, 1] - q[None, :, 1]
        d2 = ex * ex + ey * ey
        s2 = max(r.pose_sigma[k], opt.position_floor_m) ** 2
        near2 = np.maximum(d2, max(s2, 1e-6))
        free = -0.5 * _DB20 * np.log(near2)
        clamped = -0.5 * _DB20 * np.log(np.maximum(d2, opt.min_distance_m ** 2))
        val = clamped
        v = _DB20 ** 2 * s2 / np.maximum(d2, opt.min_distance_m ** 2)
        if r.directional[k]:
            theta = np.arctan2(ey * np.cos(b) - ex * np.sin(b),
                               ex * np.cos(b) + ey * np.sin(b))
            ft = np.abs(theta) * ((TABLE_THETA // 2) / np.pi)
            j0 = np.minimum(ft.astype(np.int64), TABLE_THETA // 2 - 1)
            sig = np.sqrt(r.yaw_sigma[k] ** 2 + s2 / near2)
            val = val + _ref_lookup(mean_t, sig, j0, ft - j0)
            v = v + _ref_lookup(var_t, sig, j0, ft - j0)
        shape[rows, col] = val.mean(axis=1)
        var0 = r.noise[k] ** 2 / r.count[k] + opt.shadowing_db ** 2
        var[rows, col] = var0 + v.mean(axis=1) + (clamped - free).mean(axis=1) ** 2 / 3.0
    return shape, var


def _ref_log_likelihood(r: Readings, pts, newton=1):
    got = np.flatnonzero(r.present)
    heard = np.bincount(r.level[got], minlength=r.n_levels) > 0
    miss = np.flatnonzero(~r.present & heard[r.level])
    onehot = np.eye(r.n_levels)[r.level[got]]
    hot = np.eye(r.n_levels)[r.level[miss]]
    shape, var = _ref_shape_and_variance(r, pts, got)
    w = r.weight[got]
    a = w / var
    resid0 = r.value[got] - shape
    den = a @ onehot
    level = ((a * resid0) @ onehot) / np.where(den > 0, den, 1.0)
    res = resid0 - level @ onehot.T
    # A variance the same for every point only adds a constant: left out, as the model does.
    # Relative to the point-free variance (noise and shadowing), as the model counts it.
    var0 = (r.noise[got] ** 2 / r.count[got]) + r.options.shadowing_db ** 2
    ll_var = -0.5 * np.sum(w * (np.log(var) - np.log(var0)), axis=1)
    if not miss.size:
        return -0.5 * np.sum(a * res * res, axis=1) + ll_var
    shape_m, var_m = _ref_shape_and_variance(r, pts, miss, averaged=False)
    sd = np.sqrt(var_m)
    q = r.dropout[miss]
    wc = r.weight[miss] * r.count[miss]
    for _ in range(newton):
        z = (r.sensitivity[miss] - level @ hot.T - shape_m) / sd
        phi = np.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)
        pm = q + (1.0 - q) * ndtr(z)
        g1 = (1.0 - q) * phi / (sd * pm)
        h1 = g1 * (g1 + z / sd)
        grad = (a * res) @ onehot - (wc * g1) @ hot
        hess = den + (wc * np.maximum(h1, 0.0)) @ hot
        level = level + grad / np.where(hess > 0, hess, 1.0)
        res = resid0 - level @ onehot.T
    z = (r.sensitivity[miss] - level @ hot.T - shape_m) / sd
    return (-0.5 * np.sum(a * res * res, axis=1) + ll_var
            + np.sum(wc * np.log(q + (1.0 - q) * ndtr(z)), axis=1))


def _jittered(path, rng, pose_m, yaw_rad):
    x, y, yaw = path
    return (x + rng.normal(0.0, pose_m, x.size), y + rng.normal(0.0, pose_m, x.size),
            yaw + rng.normal(0.0, yaw_rad, x.size))


def _readings(*, shared: bool, jitter: bool, shadowing: float) -> Readings:
    rng = np.random.default_rng(7)
    emitter = (3.0, 1.5)
    pose, yaw = (0.03, math.radians(1.0)) if jitter else (0.0, 0.0)
    omni = robot_columns(_jittered(square_path((0.0, 0.0), 4.0, step=0.2), rng, pose, yaw),
                         emitter, robot="r0", noise_db=0.5, rng=rng, sensitivity=-45.0)
    dirl = robot_columns(_jittered(square_path((6.0, 3.0), 4.0, step=0.2), rng, pose, yaw),
                         emitter, robot="r1", directional=True, noise_db=0.5, rng=rng,
                         shift_db=2.0)
    r = bin_readings(make_log(omni, dirl), ModelOptions(shared_level=shared))
    return with_shadowing(r, shadowing) if shadowing > 0 else r


@pytest.mark.parametrize("shared,jitter,shadowing", [
    (True, False, 0.0), (True, True, 0.0), (False, True, 1.0), (False, False, 0.7)])
def test_the_blocked_likelihood_agrees_with_the_reference(shared, jitter, shadowing):
    r = _readings(shared=shared, jitter=jitter, shadowing=shadowing)
    assert r.directional.any() and not r.directional.all()
    assert (~r.present).any() and r.present.any()
    gx, gy = np.meshgrid(np.linspace(-4.0, 10.0, 25), np.linspace(-4.0, 8.0, 21))
    pts = np.c_[gx.ravel(), gy.ravel()]
    assert bool(np.any(r.pose_sigma > 0)) == jitter
    fast = log_likelihood(r, pts)
    ref = _ref_log_likelihood(r, pts)
    np.testing.assert_allclose(fast, ref, rtol=0.0,
                               atol=AGREE_TOL * float(np.max(np.maximum(1.0, np.abs(ref)))))


def test_the_likelihood_of_a_point_does_not_depend_on_its_block():
    r = _readings(shared=False, jitter=True, shadowing=0.0)
    pts = np.random.default_rng(3).uniform(-4.0, 10.0, (300, 2))
    whole = log_likelihood(r, pts)
    one_by_one = np.array([log_likelihood(r, p[None, :])[0] for p in pts[:40]])
    np.testing.assert_allclose(one_by_one, whole[:40], rtol=1e-12, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.0, 2.0, allow_nan=False), min_size=1, max_size=50))
def test_the_sigma_row_is_np_interp_bit_for_bit(values):
    s = np.asarray(values + list(TABLE_SIGMA) + list(np.nextafter(TABLE_SIGMA[1:], 0.0)))
    assert np.array_equal(sigma_index(s), np.interp(s, TABLE_SIGMA,
                                                     np.arange(TABLE_SIGMA.size)))
