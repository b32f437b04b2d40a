"""Protocol trials: emitter draws and the ellipse test, including degenerate covariances."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from geometry.maps import PAPER_MAP
from geometry import load_map
from localize import Estimate
from studies.trials import CHI2_2_95, draw_protocol_emitters, ellipse_holds


def _est(cov) -> Estimate:
    return Estimate(True, 1.0, 2.0, 3, None if cov is None else np.asarray(cov, float))


def test_ellipse_holds_regular_covariance():
    est = _est([[4.0, 0.0], [0.0, 1.0]])
    r = np.sqrt(CHI2_2_95)
    assert ellipse_holds(est, 1.0 + 2.0 * r * 0.999, 2.0)
    assert not ellipse_holds(est, 1.0 + 2.0 * r * 1.001, 2.0)
    assert not ellipse_holds(est, 1.0, 2.0 + r * 1.001)
    assert not ellipse_holds(_est(None), 1.0, 2.0)


@pytest.mark.parametrize("cov", [[[0.0, 0.0], [0.0, 0.0]], [[1.0, 1.0], [1.0, 1.0]]])
def test_ellipse_holds_singular_covariance_does_not_raise(cov):
    est = _est(cov)
    assert ellipse_holds(est, 1.0, 2.0)                 # the estimate itself
    assert not ellipse_holds(est, 1.0 + 0.5, 2.0 - 0.5)  # off the degenerate ellipse
    if np.any(cov):
        assert ellipse_holds(est, 1.5, 2.5)             # along the segment, inside
        assert not ellipse_holds(est, 1.0 + 3.0, 2.0 + 3.0)


def test_protocol_draws_are_in_the_map_and_seeded():
    world = load_map(PAPER_MAP)
    a = draw_protocol_emitters(world, 50, np.random.default_rng(4))
    b = draw_protocol_emitters(world, 50, np.random.default_rng(4))
    assert a == b
    for e in a:
        assert shapely.contains_xy(world.free, e.x, e.y)
        assert 20.0 <= e.pt_dbm <= 30.0 and 0.4e9 <= e.freq_hz <= 2.4e9
