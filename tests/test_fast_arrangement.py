"""objectives.fast.arrangement: the areas of T, E_r and ∪E_r, degenerate layouts included."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from _fast_cases import (OBSTACLES, OMNI, assert_matches, objective_for, random_candidates,
                         vector_of)

from geometry import Patrol, map_from_polygons
from geometry.observations import coverage, observations
from objectives.fast import FastEvaluator

def test_areas_match_reference_regions():
    obj = objective_for(OBSTACLES)
    x = random_candidates(obj, 6, seed=3)
    areas = FastEvaluator(obj).areas(x)
    for k in range(x.shape[1]):
        cov = coverage(obj.decode(x[:, k]), OMNI)
        union = shapely.union_all(list(cov.explicit))
        free = OBSTACLES.free
        assert areas["T_M"][k] == pytest.approx(shapely.intersection(cov.joint, free).area, abs=1e-6)
        assert areas["U_M"][k] == pytest.approx(shapely.intersection(union, free).area, abs=1e-6)
        assert areas["U"][k] == pytest.approx(union.area, abs=1e-6)
        for r, e in enumerate(cov.explicit):
            assert areas["E"][k, r] == pytest.approx(e.area, abs=1e-6)


def test_coincident_robots():
    obj = objective_for()
    x = random_candidates(obj, 4, seed=4)
    x[4:8] = x[0:4]                                    # robot 1 = robot 0 (both triangles)
    assert_matches(obj, x)
    # Identical explicit regions: Σ|E_r| − |∪E_r| counts robot 0's region at least once.
    a = FastEvaluator(obj).areas(x)
    assert np.allclose(a["E"][:, 0], a["E"][:, 1], rtol=0, atol=1e-9)
    assert np.all(a["E"].sum(axis=1) - a["U"] >= a["E"][:, 0] - 1e-6)


def test_coincident_feasible_robots_overlap_by_half():
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj = objective_for(big, shapes=("tri", "tri"))
    x = np.array([[1.0, 2.0, 0.3, 6.0, 1.0, 2.0, 0.3, 6.0]]).T
    got = assert_matches(obj, x)
    assert got["beta"][0] == pytest.approx(0.5, abs=1e-9)
    assert got["alpha"][0] * big.area == pytest.approx(math.sqrt(3) * 36, abs=1e-6)


@pytest.mark.parametrize("rotation", [0.0, 0.37, math.pi / 4])
def test_square_at_twice_the_range_shares_side_lines(rotation):
    # Edge 2·S_R: the rectangles of opposite edges meet on the centre line; the rectangles
    # of adjacent edges share their end lines.
    obj = objective_for()
    x = random_candidates(obj, 3, seed=5)
    x[8:12, :] = np.array([13.0, 2.0, rotation, 2 * OMNI.range_m])[:, None]
    assert_matches(obj, x)


def test_square_at_twice_the_range_alone_is_its_own_area():
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj = objective_for(big, shapes=("sq",))
    s = 2 * OMNI.range_m
    got = assert_matches(obj, np.array([[0.0, 0.0, 0.0, s]]).T)
    assert got["alpha"][0] * big.area == pytest.approx(s * s, abs=1e-6)


def test_patrols_touching_each_other():
    obj = objective_for()
    s = 5.0
    a = Patrol("tri", (4.0, 2.0), 0.2, s)
    # The second triangle is the first point-reflected through the midpoint of its edge 0:
    # the two share that edge (and its rectangle's side lines).
    w = a.waypoints
    mid = 0.5 * (w[0] + w[1])
    b = Patrol("tri", tuple(2 * mid - np.array(a.centroid)), 0.2 + math.pi / 3, s)
    # A square sharing a vertex with the second triangle, and a hexagon touching the square.
    sq = Patrol("sq", (0.0, 0.0), 0.0, 4.0)
    sq_v = sq.waypoints
    shift = b.waypoints[2] - sq_v[0]
    sq = Patrol("sq", tuple(np.array(sq.centroid) + shift), 0.0, 4.0)
    hx = Patrol("hex", (0.0, 0.0), 0.0, 3.0)
    shift = sq.waypoints[2] - hx.waypoints[3]
    hx = Patrol("hex", tuple(np.array(hx.centroid) + shift), 0.0, 3.0)
    x = vector_of(obj, [a, b, sq, hx])[:, None]
    assert_matches(obj, x)
    # Two squares side by side sharing an edge, on a big map.
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj2 = objective_for(big, shapes=("sq", "sq"))
    assert_matches(obj2, np.array([[0.0, 0.0, 0.0, 4.0, 4.0, 0.0, 0.0, 4.0]]).T)


def test_rectangle_side_on_a_wall():
    # The wall at x = X lies exactly on a side of the square's left-edge rectangle.
    sq = Patrol("sq", (10.0, 10.0), 0.0, 6.0)
    obs = observations([sq], OMNI)
    xs = shapely.get_coordinates(obs.polygons[3])[:, 0]      # edge 3 runs down the west side
    wall = float(xs.min())
    world = map_from_polygons([[wall, -10], [40, -10], [40, 30], [wall, 30]])
    obj = objective_for(world, shapes=("sq",))
    assert_matches(obj, vector_of(obj, [sq])[:, None])
