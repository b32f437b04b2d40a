"""The fast evaluator reproduces PatrolObjective's metrics exactly (omni sensing)."""

from __future__ import annotations

import numpy as np
import pytest
from _fast_cases import (ABS, OBSTACLES, PAPER, RAGGED, SPLIT, WEIGHTS, assert_matches,
                         feasible_candidates, objective_for, random_candidates, vector_of)

from geometry import InputError, Patrol, Sensing, map_from_polygons
from objectives import PatrolObjective
from objectives.fast import FastEvaluator
from objectives.metrics import ETA_CONSTANT
from planner.design import DEFAULT_WEIGHTS, separation_for

@pytest.mark.parametrize("world", [PAPER, OBSTACLES, RAGGED], ids=["paper", "obstacles", "ragged"])
def test_random_candidates_match_reference(world):
    obj = objective_for(world)
    x = random_candidates(obj, 30, seed=1)
    got = assert_matches(obj, x)
    assert np.all(got["eta"] > ETA_CONSTANT)           # uniform draws leave the map


@pytest.mark.parametrize("world", [PAPER, OBSTACLES, SPLIT, RAGGED],
                         ids=["paper", "obstacles", "split", "ragged"])
def test_feasible_candidates_match_reference(world):
    obj = objective_for(world)
    x = feasible_candidates(obj, 12, seed=2)
    got = assert_matches(obj, x)
    assert np.all(got["eta"] == 0.0)
    assert np.all(got["alpha"] > 0)


def test_population_equals_single_candidates_and_is_deterministic():
    obj = objective_for()
    fast = FastEvaluator(obj, chunk=7)                   # several chunks, one partial
    x = np.concatenate([random_candidates(obj, 10, seed=11), feasible_candidates(obj, 5, seed=12)], axis=1)
    f = fast(x)
    assert f.shape == (x.shape[1],)
    for k in range(x.shape[1]):
        single = fast(x[:, k])
        assert isinstance(single, float)
        assert single == pytest.approx(f[k], abs=1e-12)
    again = fast(x.copy())
    assert np.array_equal(again, f)
    assert np.allclose(f, obj(x), rtol=0, atol=ABS)


def test_shape_errors_and_supports():
    obj = objective_for()
    fast = FastEvaluator(obj)
    assert fast.supports and FastEvaluator.supports_objective(obj)
    with pytest.raises(InputError):
        fast(np.zeros(obj.dimension + 1))
    with pytest.raises(InputError):
        fast(np.zeros((obj.dimension + 1, 3)))


def test_directional_is_not_supported_and_falls_back():
    obj = objective_for(sensing=Sensing.default("directional"))
    fast = FastEvaluator(obj)
    assert not fast.supports
    assert not FastEvaluator.supports_objective(obj)
    with pytest.raises(NotImplementedError):
        fast.areas(np.zeros((obj.dimension, 1)))
    x = feasible_candidates(objective_for(), 1, seed=13)
    assert fast(x[:, 0]) == pytest.approx(obj(x[:, 0]), abs=1e-12)


@pytest.mark.parametrize("world", [PAPER, SPLIT], ids=["paper", "split"])
def test_bound_clipped_candidates_match_reference(world):
    # DE clips variables to their bounds: rotations at 0, edges at 1 m or at the upper
    # bound, centroids on the map's bounding box (here on walls).
    obj = objective_for(world)
    b = np.array(obj.bounds)
    rng = np.random.default_rng(17)
    x = random_candidates(obj, 40, seed=18)
    clip = rng.random(x.shape) < 0.3
    x = np.where(clip, np.where(rng.random(x.shape) < 0.5, b[:, :1], b[:, 1:]), x)
    assert_matches(obj, x)


@pytest.mark.parametrize("world", [OBSTACLES, RAGGED], ids=["obstacles", "ragged"])
def test_r_tree_search_of_the_outline_equals_the_dense_box_test(world, monkeypatch):
    import objectives.fast.arrangement as arrangement

    obj = objective_for(world)
    x = np.concatenate([random_candidates(obj, 12, seed=4), feasible_candidates(obj, 6, seed=5)],
                       axis=1)
    monkeypatch.setattr(arrangement, "_TREE_SEGMENTS", 10 ** 9)
    dense = FastEvaluator(obj).metrics(x)
    monkeypatch.setattr(arrangement, "_TREE_SEGMENTS", 0)
    tree = FastEvaluator(obj).metrics(x)
    for key in ("alpha", "beta", "gamma", "tau"):
        np.testing.assert_allclose(tree[key], dense[key], rtol=0, atol=1e-12, err_msg=key)


# A converged DE result (tri×4, paper map, default weights, clearance 0.5 m with the exact
# rule), found by the exact refinement's benchmark: a 4 m rectangle side of robot 0 lies
# within 4e-8 m of a 19 m one of robot 2, tilted by 2.4e-9 rad (robots 1 and 3 likewise).
# The short side counted as lying on the long one, the long one as crossing it, and τ came
# out 0.7775 against the reference's 0.6455.  DE steers towards such points, since the
# error was in its favour.
CONVERGED_TRI4 = np.array([
    7.582604207881077, 8.490901192634446, 1.2857143976898382, 8.29876230071066,
    27.608697064633713, -5.023029044718752, 1.044969398062344, 8.298752329346225,
    16.255750222996745, 1.0979067786022247, 1.809313170876469, 8.298756236524902,
    27.997532745919028, 7.858266410483033, 1.568568177689336, 8.29875971664589])


def test_converged_tri4_point_matches_reference():
    obj = PatrolObjective(PAPER, ("tri",) * 4, Sensing.default("omni"), DEFAULT_WEIGHTS,
                          0.5, separation_for(0.5, None), "exact")
    assert_matches(obj, CONVERGED_TRI4[:, None])


@pytest.mark.parametrize("offset", [-3.6e-8, -1e-8, 0.0, 2.6e-8, 1e-6])
@pytest.mark.parametrize("tilt", [0.0, 2.4e-9, -1e-8, 1e-7])
def test_abutting_rectangles_tilted_within_tol_match_reference(offset, tilt):
    # Square A's bottom-edge rectangle ends on x = L (a 2·S_R side); square B's left-edge
    # rectangle starts there (an L side), B shifted by offset and turned by tilt.
    world = map_from_polygons([[-30, -30], [60, -30], [60, 60], [-30, 60]], source="big")
    obj = PatrolObjective(world, ("sq", "sq"), Sensing.default("omni"), WEIGHTS, 0.5)
    s_r, side = obj.sensing.range_m, 4.0
    a = Patrol("sq", (side / 2, side / 2), 0.0, side)
    b = Patrol("sq", (side + s_r + side / 2 + offset, 1.0), tilt, side)
    assert_matches(obj, vector_of(obj, [a, b])[:, None])
