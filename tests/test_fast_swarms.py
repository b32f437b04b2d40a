"""Swarms of more than 62 patrol edges: rectangle masks of several words, still exact."""

from __future__ import annotations

import numpy as np
import pytest
from _fast_cases import (OBSTACLES, PAPER, assert_matches, objective_for, random_candidates,
                         vector_of)

from geometry import Patrol, map_from_polygons
from objectives.fast import FastEvaluator

SIXTEEN = ("tri", "tri", "sq", "hex") * 4             # 64 edges: two mask words
HALL = map_from_polygons([[0, 0], [60, 0], [60, 45], [0, 45]])


@pytest.mark.parametrize("world", [PAPER, OBSTACLES], ids=["paper", "obstacles"])
def test_sixteen_robots_match_reference(world):
    obj = objective_for(world, SIXTEEN)
    fast = FastEvaluator(obj)
    assert fast.classes.masks.words == 2
    x = random_candidates(obj, 2, seed=21)
    got = assert_matches(obj, x, fast)
    assert np.all(got["tau"] > 0.3)                    # crowded: many rectangles overlap


@pytest.mark.parametrize("shapes, words", [(("hex",) * 11, 2), (("hex",) * 21, 3)],
                         ids=["11-hexagons", "21-hexagons"])
def test_many_hexagons_match_reference(shapes, words):
    obj = objective_for(HALL, shapes)
    fast = FastEvaluator(obj)
    assert fast.classes.masks.words == words
    assert_matches(obj, random_candidates(obj, 1, seed=22), fast)


def test_coincident_sides_across_words():
    # Robot 15 (a hexagon, rectangles 58-63: word 0 and word 1) repeats robot 3, and the
    # square before it has edge 2·S_R: sides coincide across the word boundary.
    obj = objective_for(HALL, SIXTEEN)
    x = random_candidates(obj, 1, seed=23)
    x[60:64] = x[12:16]
    s = 2 * obj.sensing.range_m
    x[56:60, 0] = [30.0, 22.0, 0.3, s]
    got = assert_matches(obj, x)
    areas = FastEvaluator(obj).areas(x)
    assert areas["E"][0, 15] == pytest.approx(areas["E"][0, 3], abs=1e-9)
    assert got["beta"][0] > 0


def test_robot_order_does_not_change_the_areas():
    # Moving robots across the word boundary permutes E and leaves T, ∪E unchanged.
    obj = objective_for(HALL, SIXTEEN)
    x = random_candidates(obj, 6, seed=24)
    order = np.roll(np.arange(16), 5)                 # shapes repeat every 4 robots: 5 ≠ 0 mod 4
    shapes = tuple(SIXTEEN[r] for r in order)
    moved = objective_for(HALL, shapes)
    xm = x.reshape(16, 4, -1)[order].reshape(64, -1)
    a, b = FastEvaluator(obj).areas(x), FastEvaluator(moved).areas(xm)
    for key in ("T_M", "U_M", "U"):
        np.testing.assert_allclose(b[key], a[key], rtol=0, atol=1e-9, err_msg=key)
    np.testing.assert_allclose(b["E"], a["E"][:, order], rtol=0, atol=1e-9)


def test_sixteen_placed_patrols_match_reference():
    # Small patrols side by side in a grid, touching their neighbours' rectangles.
    patrols = [Patrol(shape, (6.0 + 12.0 * (k % 4), 6.0 + 11.0 * (k // 4)), 0.1 * k, 4.0)
               for k, shape in enumerate(SIXTEEN)]
    obj = objective_for(HALL, SIXTEEN)
    got = assert_matches(obj, vector_of(obj, patrols)[:, None])
    assert got["eta"][0] == 0.0


def test_sixteen_robots_population_equals_single_candidates():
    # Same values whatever the chunking (the search scores fixed blocks; see
    # planner.search.BLOCK), and the same bits on a second call.
    obj = objective_for(PAPER, SIXTEEN)
    fast = FastEvaluator(obj, chunk=5)
    x = random_candidates(obj, 6, seed=25)
    f = fast(x)
    for k in range(x.shape[1]):
        assert fast(x[:, k]) == pytest.approx(f[k], abs=1e-12)
    assert np.array_equal(fast(x.copy()), f)
