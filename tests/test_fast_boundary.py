"""objectives.fast.boundary and .green: ∂M as oriented segments, point-in-M, ∮ x dy."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from _fast_cases import OBSTACLES, PAPER, SPLIT

from objectives.fast.boundary import FreeBoundary
from objectives.fast.green import segment_integral


@pytest.mark.parametrize("world", [PAPER, OBSTACLES, SPLIT], ids=["paper", "obstacles", "split"])
def test_segments_keep_the_free_area_on_their_left(world):
    # Green's theorem over the oriented segments gives M's area, holes subtracted.
    m = FreeBoundary(world.free, 1e-9)
    area = segment_integral(m.a[:, 0], m.d[:, 0], m.d[:, 1], 0.0, 1.0).sum()
    assert area == pytest.approx(world.area, rel=1e-12)
    assert np.all(m.length > 0) and m.n == len(m.a)
    assert np.allclose(m.a + m.d, m.b, rtol=0, atol=0)


@pytest.mark.parametrize("world", [PAPER, OBSTACLES, SPLIT], ids=["paper", "obstacles", "split"])
def test_contains_agrees_with_shapely(world):
    m = FreeBoundary(world.free, 1e-9)
    x0, y0, x1, y1 = world.bounds
    rng = np.random.default_rng(0)
    px = rng.uniform(x0 - 2, x1 + 2, 2000)
    py = rng.uniform(y0 - 2, y1 + 2, 2000)
    expected = shapely.contains_xy(world.free, px, py)
    assert np.array_equal(m.contains(px, py), expected)


def test_boxes_are_inflated_by_tol():
    m = FreeBoundary(shapely.box(0.0, 0.0, 2.0, 1.0), 0.25)
    assert m.box.min(axis=0)[:2].tolist() == [-0.25, -0.25]
    assert m.box.max(axis=0)[2:].tolist() == [2.25, 1.25]
