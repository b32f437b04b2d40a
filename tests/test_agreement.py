"""Tests of :mod:`localize.agreement`: a fix whose ellipse misses the credible region is
demoted, and a kept fix's ellipse holds 95 % of the posterior, in the lines' shape."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from geometry import InputError, Patrol
from localize import Estimate, RssLog
from localize.agreement import AGREE_TOLERANCE_M, agree, ellipse_scale, posterior_covariance
from localize.posterior import posterior
from localize.uncertainty import CHI2_2_95, summaries

from test_posterior import WORLD, sim_columns

TRUTH = (12.0, 7.0)
POST = posterior(RssLog.from_columns(sim_columns(TRUTH, seed=1)), WORLD)
SILENT = posterior(RssLog.from_columns(sim_columns(
    (19.5, 19.5), seed=4, patrols=(Patrol("sq", (4.0, 4.0), 0.0, 2.0),))), WORLD)


def fix(x, y, cov, *, success=True, reason="ok"):
    ell, cep = summaries(np.asarray(cov, dtype=float))
    return Estimate(success, x, y, 2, np.asarray(cov, dtype=float), ell, cep, reason)


def rotated(major, minor, angle):
    c, s = math.cos(angle), math.sin(angle)
    r = np.array([[c, -s], [s, c]])
    return r @ np.diag([major, minor]) @ r.T


def test_the_posterior_covariance_is_symmetric_and_positive():
    cov = posterior_covariance(POST)
    np.testing.assert_allclose(cov, cov.T, rtol=0.0, atol=1e-15)
    assert np.linalg.eigvalsh(cov).min() > 0.0
    # The spread of a region of 0.01 m² is centimetres, not metres.
    assert math.sqrt(np.trace(cov)) < 0.2


def test_a_fix_far_outside_the_region_is_demoted():
    est = fix(POST.x + 6.0, POST.y - 4.0, 0.04 * np.eye(2))
    out = agree(est, POST)
    assert out.success is False
    assert "credible region" in out.reason
    assert (out.x, out.y) == (est.x, est.y)  # the point is kept for the record
    assert out.region is POST.region and out.region_area_m2 == POST.region_area_m2
    assert out.posterior == POST.summary()


def test_a_fix_whose_ellipse_reaches_the_region_is_kept():
    # 0.5 m beside the region, with a 95 % ellipse of semi-major axis about 1.2 m.
    x, y = POST.x + 0.5 + math.sqrt(POST.region_area_m2), POST.y
    gap = POST.region.distance(shapely.Point(x, y))
    est = fix(x, y, rotated(0.25, 0.01, 0.0))
    assert 0.0 < gap < est.ellipse95["a_m"]
    assert agree(est, POST).success is True


def test_a_tight_fix_within_the_tolerance_of_the_region_is_kept_beyond_it_demoted():
    # A 95 % ellipse of about 2.5 cm, 10 cm and 60 cm beside the region.
    cov = rotated(1e-4, 1e-4, 0.0)
    for step, kept in ((0.1, True), (0.6, False)):
        x, y = POST.x + step + math.sqrt(POST.region_area_m2), POST.y
        gap = POST.region.distance(shapely.Point(x, y))
        est = fix(x, y, cov)
        assert est.ellipse95["a_m"] < gap
        assert (gap <= est.ellipse95["a_m"] + AGREE_TOLERANCE_M) is kept
        assert agree(est, POST).success is kept


def held(post, about, cov, sub=8):
    """Posterior mass inside the 95 % ellipse of ``cov`` about ``about``, each cell's
    mass spread over sub × sub points (finer than the library's 4 × 4)."""
    off = (np.arange(sub) + 0.5) / sub - 0.5
    ox, oy = np.meshgrid(off, off)
    g = np.stack([ox.ravel(), oy.ravel()], axis=-1)
    d = (post.centers[:, None, :] - about + post.sizes[:, None, None] * g).reshape(-1, 2)
    m2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(cov), d)
    return float(np.repeat(post.mass / g.shape[0], g.shape[0])[m2 <= CHI2_2_95].sum())


@pytest.mark.parametrize("cov", [
    1e-6 * np.eye(2),  # far tighter than the posterior
    4.0 * np.eye(2),  # far looser
    rotated(1.0, 1e-6, 0.6),  # looser along one direction, tighter across it
    rotated(2e-4, 5e-5, -1.1),
])
def test_a_kept_fix_ellipse_holds_95_percent_of_the_posterior(cov):
    est = fix(POST.x, POST.y, cov)
    out = agree(est, POST)
    assert out.success is True and out.reason == "ok"
    merged = np.asarray(out.covariance)
    # The lines' covariance scaled: a scalar multiple of it, in its shape.
    scale = float(merged[0, 0] / np.asarray(cov)[0, 0])
    np.testing.assert_allclose(merged, scale * np.asarray(cov), rtol=1e-12, atol=0.0)
    # Neither more nor less than 95 % (to the resolution of the cells).
    assert held(POST, np.array([est.x, est.y]), merged) == pytest.approx(0.95, abs=0.01)
    ell, cep = summaries(merged)
    assert out.ellipse95 == pytest.approx(ell, rel=1e-12)
    assert out.cep50_m == pytest.approx(cep, rel=1e-12)


def test_a_fix_looser_than_the_posterior_is_shrunk_to_it():
    # Growing only kept the lines' 4 m² covariance, about 20 times the posterior's spread:
    # an ellipse holding the truth nearly always, where it should hold it 95 % of the time.
    cov = 4.0 * np.eye(2)
    out = agree(fix(POST.x, POST.y, cov), POST)
    assert np.asarray(out.covariance)[0, 0] < 0.01 * cov[0, 0]
    assert out.ellipse95["a_m"] < math.sqrt(CHI2_2_95 * 0.04)


def test_ellipse_scale_grow_only_never_shrinks():
    centre = np.array([POST.x, POST.y])
    free = ellipse_scale(POST, centre, 4.0 * np.eye(2))
    assert free < 1.0
    assert ellipse_scale(POST, centre, 4.0 * np.eye(2), grow_only=True) == 1.0
    tight = ellipse_scale(POST, centre, 1e-6 * np.eye(2))
    assert ellipse_scale(POST, centre, 1e-6 * np.eye(2), grow_only=True) == tight > 1.0


def test_no_fix_stays_no_fix_and_gets_the_region():
    est = Estimate(False, None, None, 1, reason="1 line(s); at least 2 needed")
    out = agree(est, POST)
    assert out.success is False and out.reason == est.reason
    assert out.region is POST.region
    assert out.posterior == POST.summary()


def test_a_posterior_that_heard_nothing_does_not_demote_a_fix():
    assert not SILENT.heard
    est = fix(19.0, 1.0, 0.04 * np.eye(2))
    out = agree(est, SILENT)
    assert out.success is True
    assert out.posterior is None  # nothing compact to report


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), True, "0.25"])
def test_agree_rejects_a_bad_tolerance(bad):
    est = fix(POST.x, POST.y, 0.04 * np.eye(2))
    with pytest.raises(InputError, match="agree: tolerance_m"):
        agree(est, POST, tolerance_m=bad)
