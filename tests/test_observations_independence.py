"""Tests for geometry.observations.independence: where two observations give independent
lines (and the angle between lines, from geometry.observations.angles)."""

from __future__ import annotations

import numpy as np
import shapely

from geometry import Patrol
from geometry.observations import angular_distance, observations, pair_regions

from geometries import DIRECTIONAL, OMNI


def test_angular_distance_is_modulo_pi():
    a = np.array([0.0, 0.1, np.pi - 0.1, 3 * np.pi + 0.2])
    np.testing.assert_allclose(angular_distance(a, 0.0), [0.0, 0.1, 0.1, 0.2], atol=1e-12)


def test_parallel_edges_are_not_independent():
    obs = observations([Patrol("sq", (0.0, 0.0), 0.0, 4.0)], OMNI)
    # Edges 0 and 2 are parallel: their rectangles overlap but never triangulate.
    region = pair_regions(obs, np.array([0]), np.array([2]), OMNI.theta_min, OMNI.range_m)
    assert obs.polygons[0].intersects(obs.polygons[2])
    assert region[0].is_empty


def test_turns_at_one_vertex_never_pair():
    obs = observations([Patrol("tri", (0.0, 0.0), 0.0, 5.0)], DIRECTIONAL)
    turns = np.flatnonzero(obs.is_turn)
    same = [(a, b) for a in turns for b in turns if a < b and obs.element[a] == obs.element[b]]
    assert same
    i, j = np.array(same).T
    assert all(g.is_empty for g in pair_regions(obs, i, j, DIRECTIONAL.theta_min,
                                                 DIRECTIONAL.range_m))


def test_turn_pair_excludes_points_on_the_line_through_both_apexes():
    obs = observations([Patrol("sq", (0.0, 0.0), 0.0, 6.0)], DIRECTIONAL)
    turns = np.flatnonzero(obs.is_turn)
    pairs = [(a, b) for a in turns for b in turns if obs.element[a] != obs.element[b]]
    a, b = max(pairs, key=lambda ab: obs.polygons[ab[0]].intersection(obs.polygons[ab[1]]).area)
    region = pair_regions(obs, np.array([a]), np.array([b]), DIRECTIONAL.theta_min,
                          DIRECTIONAL.range_m)[0]
    v1, v2 = obs.apex[a], obs.apex[b]
    both = obs.polygons[a].intersection(obs.polygons[b])
    # Sample the overlap: inside the pair region exactly where the lines meet at >= θmin.
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = both.bounds
    pts = rng.uniform([x0, y0], [x1, y1], (4000, 2))
    pts = pts[shapely.contains_xy(both, pts[:, 0], pts[:, 1])]
    ang = angular_distance(np.arctan2(*(pts - v1).T[::-1]), np.arctan2(*(pts - v2).T[::-1]))
    clear = np.abs(ang - DIRECTIONAL.theta_min) > 1e-3
    inside = shapely.contains_xy(region, pts[:, 0], pts[:, 1])
    np.testing.assert_array_equal(inside[clear], (ang >= DIRECTIONAL.theta_min)[clear])
