"""A bin read as the robot passes by the emitter, within centimetres: its readings span
many dB of ``20·log10 d``, and the bin's mean is not the model at its mean pose
(:mod:`localize.bin_shapes`, the near bins' mean over their own readings).  Taken at the
mean pose, such bins read up to 20 dB above the model, and the posterior's residual check
took the misfit for shadowing that was never there."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from shapely.geometry import box

from localize.posterior import posterior
from localize.readings_model import (ModelOptions, bin_readings, log_likelihood,
                                     shape_and_variance)
from test_readings_model import l_path, make_log, robot_columns, square_path

EMITTER = (1.0, 2.01)  # 1 cm beside the square's north edge (y = 2)
WORLD = box(-6.0, -6.0, 6.0, 6.0)


def _log(seed: int = 5):
    rng = np.random.default_rng(seed)
    return make_log(
        robot_columns(square_path((0.0, 0.0), 4.0), EMITTER, noise_db=0.5, rng=rng,
                      sensitivity=None),
        robot_columns(square_path((0.5, -0.5), 5.0), EMITTER, robot="r1", noise_db=0.5,
                      rng=rng, sensitivity=None))


@pytest.fixture(scope="module")
def straddled():
    return _log()


def test_the_case_has_a_bin_straddling_the_emitter(straddled):
    r = bin_readings(straddled)
    d = np.hypot(r.xy[:, 0] - EMITTER[0], r.xy[:, 1] - EMITTER[1])
    near = d < 0.15
    assert near.any() and np.all(r.count[near] >= 2)


def test_a_bin_straddling_the_emitter_does_not_call_for_shadowing(straddled):
    post = posterior(straddled, WORLD)
    assert post.shadowing_db == 0.0
    assert post.holds(*EMITTER)
    assert np.hypot(post.x - EMITTER[0], post.y - EMITTER[1]) < 0.05  # metres


def test_at_the_mean_pose_the_same_bins_call_for_shadowing(straddled):
    # The mechanism's counterpart: without it the same log's residuals read as shadowing.
    post = posterior(straddled, WORLD, options=ModelOptions(bin_extent=False))
    assert post.shadowing_db > 1.0  # dB


def test_far_from_every_bin_the_mean_pose_model_is_unchanged(straddled):
    # Beyond the bins' reach the likelihood is the point model's, to rounding.
    r_new = bin_readings(straddled)
    r_old = bin_readings(straddled, ModelOptions(bin_extent=False))
    far = np.array([[0.25, 0.0], [0.0, 0.2], [0.4, -0.2]])  # > 1.5 m from every path
    diff = log_likelihood(r_new, far) - log_likelihood(r_old, far)
    np.testing.assert_allclose(diff, diff[0], atol=1e-9)


# --- the position floor ----------------------------------------------------------------

FLOOR_M = ModelOptions().position_floor_m


def _directional_log(emitter):
    return make_log(robot_columns(square_path((0.0, 0.0), 4.0), emitter, directional=True,
                                  sensitivity=None))


def test_the_floor_keeps_a_near_bin_from_swinging_with_millimetres():
    # Readings 13-17 cm from a point 3 mm beside their path: without the floor the lobe
    # at each reading's line of sight moves the bin's mean by up to 17 dB over 2 mm.
    emitter = np.array([0.97, 2.003])
    log = _directional_log(emitter)
    pts = emitter + np.array([[0.0, 0.0], [0.0, 0.002], [0.0, -0.002], [0.002, 0.0],
                              [-0.002, 0.0]])
    spans = {}
    for floor in (0.0, FLOOR_M):
        r = bin_readings(log, ModelOptions(gain_dbi=8.0, position_floor_m=floor))
        near = np.argsort(np.hypot(*(r.xy - emitter).T))[:4]
        shape, var = shape_and_variance(r, pts, near)
        spans[floor] = float(np.ptp(shape, axis=0).max())
        if floor > 0.0:
            # The distance loss of a reading known to σ_p, at the clamp.
            assert np.all(var >= (20.0 / np.log(10.0) * floor / 0.3) ** 2)  # dB²
    assert spans[FLOOR_M] < 1.5  # dB
    assert spans[0.0] > 4.0  # dB: the mechanism's counterpart


def test_a_noise_free_bin_on_the_emitter_gives_a_region_the_floor_can_resolve():
    # A directional reading taken on the emitter itself, noise-free: the region holds
    # the emitter and is no smaller than the floor's disc.  (A regression guard: without
    # the floor this log's residual check calls for shadowing and the region is wider
    # still; the test above is the one that fails without the floor.)
    emitter = (1.0, 2.0)
    post = posterior(_directional_log(emitter), WORLD, options=ModelOptions(gain_dbi=8.0))
    assert post.holds(*emitter)
    assert post.region_area_m2 >= np.pi * FLOOR_M ** 2  # m²
