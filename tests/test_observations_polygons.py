"""Tests for geometry.observations.polygons: the observation polygons of a swarm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry import Patrol, SensingError
from geometry.observations import observations

from geometries import DIRECTIONAL, OMNI


def test_omni_edges_give_rectangles_across_the_edge() -> None:
    # One rectangle per edge, S_R to either side; its line is perpendicular to the edge.
    patrol = Patrol("sq", (1.0, -2.0), 0.3, 3.0)
    obs = observations([patrol], OMNI)
    assert len(obs) == 4 and not obs.is_turn.any()
    for poly in obs.polygons:
        assert poly.area == pytest.approx(2.0 * OMNI.range_m * 3.0, rel=1e-12)
    heading = patrol.headings
    np.testing.assert_allclose(obs.direction, np.mod(heading + math.pi / 2, math.pi), atol=1e-12)
    assert np.isnan(obs.apex).all() and np.isnan(obs.sweep).all()


def test_directional_gives_an_edge_and_a_turn_per_vertex_and_antenna() -> None:
    patrol = Patrol("tri", (0.0, 0.0), 0.0, 5.0)
    obs = observations([patrol], DIRECTIONAL)
    assert len(obs) == 2 * 2 * 3
    turns = obs.is_turn
    assert np.isnan(obs.direction[turns]).all() and np.isfinite(obs.direction[~turns]).all()
    # A clockwise turn sweeps 2π/n at its vertex, out to S_R.
    np.testing.assert_allclose(obs.sweep[turns, 1], 2.0 * math.pi / 3, atol=1e-12)
    np.testing.assert_allclose(obs.apex[turns], patrol.waypoints[obs.element[turns]], atol=1e-12)
    reach = [np.hypot(*(np.asarray(g.exterior.coords) - a).T).max()
             for g, a in zip(obs.polygons[turns], obs.apex[turns])]
    np.testing.assert_allclose(reach, DIRECTIONAL.range_m, rtol=1e-12)


def test_observations_keep_the_patrol_order_across_shapes() -> None:
    patrols = [Patrol("sq", (0.0, 0.0), 0.0, 2.0), Patrol("tri", (9.0, 0.0), 0.0, 2.0),
               Patrol("sq", (0.0, 9.0), 0.0, 2.0)]
    obs = observations(patrols, OMNI)
    assert sorted(obs.robot.tolist()) == [0] * 4 + [1] * 3 + [2] * 4
    np.testing.assert_array_equal(obs.of_robot(1), np.flatnonzero(obs.robot == 1))
    assert len(observations([], OMNI)) == 0


@pytest.mark.parametrize("arc_step", [0.0, -0.1, math.pi / 2, math.nan])
def test_bad_arc_step(arc_step: float) -> None:
    with pytest.raises(SensingError) as info:
        observations([Patrol("sq", (0.0, 0.0), 0.0, 2.0)], DIRECTIONAL, arc_step=arc_step)
    assert "arc_step" in str(info.value) and "\n" not in str(info.value)
