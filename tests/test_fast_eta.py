"""objectives.fast.eta: the route penalty η of the fast evaluator, near walls and obstacles."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _fast_cases import assert_matches, feasible_candidates, objective_for, random_candidates

from geometry import Patrol, map_from_polygons
from objectives.fast import eta as eta_module
from objectives.metrics import ETA_CONSTANT

def test_patrol_fully_outside_the_map():
    obj = objective_for()
    x = feasible_candidates(obj, 2, seed=6)
    x[4:8, 0] = [150.0, -80.0, 0.5, 3.0]                # a triangle far away
    x[8:12, 1] = [35.0 + 40.0, 5.0, 0.2, 10.0]          # the square beyond the east wall
    got = assert_matches(obj, x)
    assert np.all(got["eta"] > ETA_CONSTANT)


def test_grown_route_touching_a_wall_goes_to_the_reference(monkeypatch):
    # The route's east edge is exactly the clearance away from the wall at x = 10: the
    # grown route touches it, which only the reference decides.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = objective_for(world, shapes=("sq",))
    calls = []
    original = eta_module.route_penalty

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(eta_module, "route_penalty", counting)
    x = np.array([[10.0 - 0.5 - 2.0, 0.0, 0.0, 4.0], [10.0 - 0.6 - 2.0, 0.0, 0.0, 4.0]]).T
    assert_matches(obj, x)
    assert len(calls) == 1                              # only the touching candidate


@pytest.mark.parametrize("gap, positive", [(0.6, False), (0.501, False), (0.499, True),
                                           (0.4, True), (-1.0, True)])
def test_eta_near_a_wall(gap, positive):
    # An axis-aligned square whose east edge stands `gap` from the wall at x = 10.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = objective_for(world, shapes=("sq", "tri"))
    x = np.array([[10.0 - gap - 2.0, 0.0, 0.0, 4.0, -5.0, -5.0, 0.1, 2.0]]).T
    got = assert_matches(obj, x)
    assert (got["eta"][0] > ETA_CONSTANT) == positive


@pytest.mark.parametrize("shape, rotation", [("sq", math.pi / 4), ("tri", 0.0), ("tri", 0.2),
                                             ("hex", 0.0), ("hex", 0.3)])
@pytest.mark.parametrize("gap", [0.4995, 0.497, 0.49, 0.48])
def test_eta_vertex_near_a_wall(shape, rotation, gap):
    # A vertex within the clearance of the wall, where GEOS's polygonised round join may
    # or may not reach it: the fillet chords decide, exactly as in the reference.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = objective_for(world, shapes=(shape,))
    p = Patrol(shape, (0.0, 0.0), rotation, 4.0)
    east = p.waypoints[:, 0].max()
    x = np.array([[10.0 - gap - east, 0.0, rotation, 4.0]]).T
    assert_matches(obj, x)


def test_obstacle_inside_a_hexagon_route_is_feasible():
    # The route encircles an obstacle: the grown ring stays in M though its outer polygon
    # does not.
    world = map_from_polygons([[-20, -20], [20, -20], [20, 20], [-20, 20]],
                              [[[-1, -1], [1, -1], [1, 1], [-1, 1]]])
    obj = objective_for(world, shapes=("hex",))
    got = assert_matches(obj, np.array([[0.0, 0.0, 0.1, 5.0]]).T)
    assert got["eta"][0] == 0.0


def test_zero_clearance():
    obj = objective_for(clearance=0.0)
    x = np.concatenate([random_candidates(obj, 4, seed=7), feasible_candidates(obj, 3, seed=8)], axis=1)
    assert_matches(obj, x)


def test_single_robot_and_bounds_of_edge_length():
    obj = objective_for(shapes=("hex",))
    b = np.array(obj.bounds)
    x = random_candidates(obj, 6, seed=9)
    x[3, :3] = b[3, 0]                                   # s at its lower bound (1 m)
    x[3, 3:] = b[3, 1]                                   # and at its upper bound
    assert_matches(obj, x)
    obj = objective_for(shapes=("sq", "tri"))
    b = np.array(obj.bounds)
    x = feasible_candidates(obj, 4, seed=10)
    x[3, :] = b[3, 0]                                    # square of 1 m: hole degenerates
    x[7, :] = b[7, 0]                                    # triangle of 1 m: no hole
    assert_matches(obj, x)


def test_one_metre_square_across_a_wall():
    # Inradius 0.5 m = the clearance: GEOS's buffer has no hole; the route's buffer
    # crosses the wall at x = 21 of the paper map's north-east notch.
    obj = objective_for(shapes=("sq",))
    x = np.array([[21.26, 19.39, 1.2, 1.0], [21.9, 19.39, 0.0, 1.0], [22.3, 19.39, 0.0, 1.0]]).T
    got = assert_matches(obj, x)
    assert got["eta"][0] > ETA_CONSTANT and got["eta"][2] == 0.0
