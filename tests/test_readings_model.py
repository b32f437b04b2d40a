"""Tests of :mod:`localize.readings_model`: the binning of a log's readings and the
free-space log-likelihood of emitter positions with the unknown level profiled out.

The logs are tiny and built by hand (:meth:`localize.RssLog.from_columns`), their readings
the simulator's noise-free Friis power (:func:`studies.sim.rf.received_power_dbm`), so the
true emitter is known exactly.  The helpers here are shared with ``test_posterior.py`` and
``test_agreement.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.errors import InputError
from localize import RssLog
from localize.readings_model import ModelOptions, bin_readings, log_likelihood
from studies.sim.rf import received_power_dbm

PT_DBM = 25.0
FREQ_HZ = 1.4e9
GAIN_DBI = 8.0
SENSITIVITY_DBM = -30.0
PSI = math.radians(45.0)  # a square's directional antennas sit at ±45° from the heading
GRID_M = 0.01  # the likelihood's maximum is looked for on a grid this fine
LL_TOL = 1e-6  # log-likelihood units


def square_path(center, side, *, step=0.1, turn_step=math.radians(5.0)):
    """Poses of one clockwise lap of a square patrol from its north-west vertex: a pose
    every ``step`` metres along each edge (ends included), then every ``turn_step``
    turning in place at the vertex it reaches, as the simulator drives it."""
    h = side / 2.0
    cx, cy = center
    corners = [(cx - h, cy + h), (cx + h, cy + h), (cx + h, cy - h), (cx - h, cy - h)]
    xs, ys, yaws = [], [], []
    for k in range(4):
        a, b = np.asarray(corners[k]), np.asarray(corners[(k + 1) % 4])
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        u = np.linspace(0.0, 1.0, int(round(side / step)) + 1)
        xs.append(a[0] + u * (b[0] - a[0]))
        ys.append(a[1] + u * (b[1] - a[1]))
        yaws.append(np.full(u.size, heading))
        turn = np.arange(1, int(round(math.pi / 2 / turn_step)) + 1) * turn_step
        xs.append(np.full(turn.size, b[0]))
        ys.append(np.full(turn.size, b[1]))
        yaws.append(np.asarray([math.remainder(heading - a_, 2 * math.pi) for a_ in turn]))
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(yaws)


def l_path(length=6.0, step=0.1):
    """Poses of a drive ``length`` metres east from the origin, then as far north."""
    s = np.linspace(0.0, length, int(round(length / step)) + 1)
    x = np.r_[s, np.full(s.size, length)]
    y = np.r_[np.zeros(s.size), s]
    yaw = np.r_[np.zeros(s.size), np.full(s.size, math.pi / 2)]
    return x, y, yaw


def robot_columns(path, emitter, *, robot="r0", directional=False, shift_db=0.0,
                  sensitivity=SENSITIVITY_DBM, noise_db=0.0, rng=None):
    """The log columns of one robot driving ``path`` (x, y, yaw): one omni antenna, or
    two directional ones at ±45° (``a0``, ``a1``); readings below ``sensitivity`` (None:
    none) or at a null are missing; ``shift_db`` is added to every reading."""
    x, y, yaw = (np.asarray(v, dtype=float) for v in path)
    offsets = np.array([PSI, -PSI]) if directional else np.array([0.0])
    k = offsets.size
    n = x.size * k
    xr, yr, yawr = np.repeat(x, k), np.repeat(y, k), np.repeat(yaw, k)
    off = np.tile(offsets, x.size)
    power = received_power_dbm(np.c_[xr, yr], np.asarray(emitter, dtype=float),
                               pt_dbm=PT_DBM, freq_hz=FREQ_HZ, boresight=yawr + off,
                               gain_dbi=GAIN_DBI if directional else 0.0)
    power = np.asarray(power, dtype=float)
    if noise_db > 0.0:
        power = power + rng.normal(0.0, noise_db, n)
    heard = np.isfinite(power)
    if sensitivity is not None:
        heard &= power >= sensitivity
    ants = np.tile(np.array(["a0", "a1"] if directional else ["omni"]), x.size)
    return {"robot": [robot] * n, "t": np.repeat(0.2 * np.arange(x.size), k), "x": xr,
            "y": yr, "yaw": yawr, "antenna": list(ants), "offset": off,
            "rss_dbm": np.where(heard, power + shift_db, np.nan)}


def make_log(*robots) -> RssLog:
    """One validated log of the robots' columns (robot order kept)."""
    cols = {key: np.concatenate([np.asarray(r[key]) for r in robots]) for key in robots[0]}
    return RssLog.from_columns(cols)


def grid_around(center, half_m, step_m):
    g = np.arange(-round(half_m / step_m), round(half_m / step_m) + 1) * step_m
    gx, gy = np.meshgrid(g, g)
    return np.asarray(center, dtype=float) + np.c_[gx.ravel(), gy.ravel()]


# --- binning ---------------------------------------------------------------------------

@pytest.mark.parametrize("directional", [False, True])
def test_bin_counts_add_up_to_the_log_rows(directional):
    # The emitter 5 m beyond one edge: part of the lap hears it, part does not.
    path = square_path((0.0, 0.0), 6.0)
    log = make_log(robot_columns(path, (8.0, -1.0), directional=directional),
                   robot_columns(path, (8.0, -1.0), robot="r1", directional=directional))
    r = bin_readings(log)
    assert 0 < int(np.isfinite(log.rss).sum()) < len(log)  # the case has missing readings
    assert int(r.count.sum()) == len(log)
    assert np.all(r.count >= 1)
    assert len(r) < len(log)  # bins do hold several readings


def test_presence_is_never_mixed_within_a_bin():
    # Received in runs of 2 readings, missing in runs of 3, along a straight 12 m drive:
    # the 0.3 m bins would straddle every switch if they ignored it.
    n = 121
    s = np.linspace(0.0, 12.0, n)
    heard = (np.arange(n) % 5) < 2
    log = RssLog.from_columns({"robot": ["r0"] * n, "t": 0.2 * np.arange(n), "x": s,
                               "y": np.zeros(n), "yaw": np.zeros(n), "antenna": ["omni"] * n,
                               "offset": np.zeros(n),
                               "rss_dbm": np.where(heard, -50.0, np.nan)})
    r = bin_readings(log)
    assert int(r.count[r.present].sum()) == int(heard.sum())
    assert int(r.count[~r.present].sum()) == int((~heard).sum())
    # A bin mixing a missing reading into a received one would dilute its mean.
    np.testing.assert_allclose(r.value[r.present], -50.0, rtol=0.0, atol=1e-9)
    assert np.all(np.isnan(r.value[~r.present]))


def test_two_robots_have_two_levels_unless_shared():
    path = square_path((0.0, 0.0), 6.0)
    one = robot_columns(path, (1.0, 2.0))
    log = make_log(one, robot_columns(path, (1.0, 2.0), robot="r1"))
    shared = bin_readings(log)
    assert shared.n_levels == 1
    assert set(shared.level.tolist()) == {0}
    apart = bin_readings(log, ModelOptions(shared_level=False))
    assert apart.n_levels == 2
    n0 = len(bin_readings(make_log(one)))
    # Bins come in robot order: the first robot's bins carry level 0, the second's 1.
    assert apart.level[:n0].tolist() == [0] * n0
    assert apart.level[n0:].tolist() == [1] * (len(apart) - n0)


def test_fused_logs_get_one_level_each_and_distinct_robots():
    path = square_path((0.0, 0.0), 6.0)
    a = make_log(robot_columns(path, (1.0, 2.0)), robot_columns(path, (1.0, 2.0), robot="r1"))
    b = make_log(robot_columns(square_path((2.0, 1.0), 4.0), (1.0, 2.0)),
                 robot_columns(square_path((2.0, 1.0), 4.0), (1.0, 2.0), robot="r1"))
    fused = bin_readings([a, b])
    na = len(bin_readings(a))
    assert fused.n_levels == 2
    assert len(fused) == na + len(bin_readings(b))
    assert fused.level[:na].tolist() == [0] * na
    assert fused.level[na:].tolist() == [1] * (len(fused) - na)
    # Robot ids repeat across the logs, yet each log's robots get levels of their own.
    apart = bin_readings([a, b], ModelOptions(shared_level=False))
    assert apart.n_levels == 4
    assert set(apart.level.tolist()) == {0, 1, 2, 3}


# --- the likelihood --------------------------------------------------------------------

def _argmax_offset(readings, truth):
    pts = grid_around(truth, 0.2, GRID_M)
    ll = log_likelihood(readings, pts)
    return float(np.hypot(*(pts[int(np.argmax(ll))] - truth))), ll


def test_likelihood_peaks_at_the_emitter_of_a_noise_free_omni_log():
    truth = np.array([2.3, 3.1])
    r = bin_readings(make_log(robot_columns(l_path(), truth, sensitivity=None)))
    offset, ll = _argmax_offset(r, truth)
    assert offset <= GRID_M / 2  # the grid node at the truth itself
    # Nowhere on a coarse grid over the whole area is it higher.
    coarse = log_likelihood(r, grid_around((3.0, 3.0), 8.0, 0.25))
    assert coarse.max() <= float(log_likelihood(r, truth[None])[0]) + 1e-9


# One reading per bin: averaging dB over a bin is then exact, so this checks the pattern
# and the profiled level themselves.
_ONE_READING_BINS = ModelOptions(bin_length_m=0.05, bin_angle_rad=1e-3)


@pytest.mark.parametrize("truth", [(1.0, 1.2), (5.0, 2.0), (8.0, -3.0)])
def test_likelihood_peaks_at_the_emitter_of_a_noise_free_directional_log(truth):
    truth = np.asarray(truth)
    log = make_log(robot_columns(square_path((0.0, 0.0), 6.0), truth, directional=True))
    r = bin_readings(log, _ONE_READING_BINS)
    offset, _ = _argmax_offset(r, truth)
    assert offset <= GRID_M / 2


def test_likelihood_peaks_at_the_emitter_of_a_noise_free_directional_log_default_bins():
    truth = np.array([8.0, -3.0])
    log = make_log(robot_columns(square_path((0.0, 0.0), 6.0), truth, directional=True))
    offset, _ = _argmax_offset(bin_readings(log), truth)
    assert offset <= GRID_M / 2


@pytest.mark.parametrize("directional", [False, True])
def test_a_constant_offset_of_every_reading_leaves_the_likelihood_unchanged(directional):
    # Missing readings too (below the sensitivity, which moves with the offset): the level
    # is profiled out of the censored terms as well.
    path = square_path((0.0, 0.0), 6.0)
    truth = (8.0, -1.0)
    base = bin_readings(make_log(robot_columns(path, truth, directional=directional)))
    moved = bin_readings(make_log(robot_columns(path, truth, directional=directional,
                                                shift_db=7.3)))
    assert bool((~base.present).any())
    pts = np.random.default_rng(5).uniform(-12.0, 12.0, (200, 2))
    np.testing.assert_allclose(log_likelihood(moved, pts), log_likelihood(base, pts),
                               rtol=0.0, atol=LL_TOL)


def test_each_robot_level_is_profiled_out_when_not_shared():
    path = square_path((0.0, 0.0), 6.0)
    truth = (1.0, 2.0)
    opt = ModelOptions(shared_level=False)

    def log(s0, s1):
        return make_log(robot_columns(path, truth, shift_db=s0, sensitivity=None),
                        robot_columns(path, truth, robot="r1", shift_db=s1, sensitivity=None))

    pts = np.random.default_rng(6).uniform(-10.0, 10.0, (200, 2))
    base = log_likelihood(bin_readings(log(0.0, 0.0), opt), pts)
    np.testing.assert_allclose(log_likelihood(bin_readings(log(-4.0, 9.5), opt), pts), base,
                               rtol=0.0, atol=LL_TOL)
    # With one shared level, different calibrations are evidence (the check can fail).
    shared = log_likelihood(bin_readings(log(-4.0, 9.5)), pts)
    assert np.max(np.abs(shared - log_likelihood(bin_readings(log(0.0, 0.0)), pts))) > 1.0


def test_nothing_received_gives_a_flat_likelihood():
    log = make_log(robot_columns(l_path(), (40.0, 40.0)))
    r = bin_readings(log)
    assert not r.heard
    np.testing.assert_array_equal(log_likelihood(r, grid_around((0.0, 0.0), 5.0, 1.0)), 0.0)


# --- options ---------------------------------------------------------------------------

@pytest.mark.parametrize("field,value", [
    ("noise_db", 0.0), ("noise_db", -0.5), ("noise_db", math.nan),
    ("shadowing_db", -1.0), ("shadowing_db", math.inf),
    ("shadowing_corr_m", 0.0), ("gain_dbi", 0.0), ("gain_dbi", "8"),
    ("min_distance_m", -0.3), ("pattern_floor_db", 0.0),
    ("bin_length_m", 0.0), ("bin_angle_rad", -0.1), ("bin_angle_rad", True),
])
def test_model_options_reject_bad_values(field, value):
    with pytest.raises(InputError) as info:
        ModelOptions(**{field: value})
    assert info.value.source == "ModelOptions"
    assert info.value.field == field
    assert "ModelOptions" in str(info.value) and field in str(info.value)


def test_model_options_accept_their_defaults_and_zero_shadowing():
    opt = ModelOptions(shadowing_db=0.0)
    assert opt.shadowing_db == 0.0
    assert opt == ModelOptions()
