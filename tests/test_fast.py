"""The fast evaluator reproduces PatrolObjective's metrics exactly (omni sensing)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from geometry import InputError, Patrol, Sensing, load_map, map_from_polygons
from geometry.observations import coverage, observations
from objectives import PatrolObjective, route_penalty
from objectives import fast as fast_module
from objectives.fast import FastEvaluator
from objectives.metrics import ETA_CONSTANT

PAPER = load_map(Path(__file__).resolve().parents[1] / "examples" / "maps" / "paper.yaml")
OBSTACLES = map_from_polygons(
    [[-20, -15], [25, -15], [25, 18], [-20, 18]],
    [[[-5, -5], [3, -5], [3, 2], [-5, 2]], [[10, 5], [16, 5], [13, 12]]])
# An obstacle band cuts the free area into two parts (a MultiPolygon).
SPLIT = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], [[[18, 0], [22, 0], [22, 30], [18, 30]]])
OMNI = Sensing.default("omni")
SHAPES = ("tri", "tri", "sq", "hex")
WEIGHTS = (1.0, 2.0, 3.0, 4.0)
KEYS = ("alpha", "beta", "gamma", "delta", "eta", "tau", "f")
ABS = 1e-7


def _objective(world=PAPER, shapes=SHAPES, clearance=0.5, sensing=OMNI):
    return PatrolObjective(world, shapes, sensing, WEIGHTS, clearance)


def _random(obj, n, seed):
    b = np.array(obj.bounds)
    return np.random.default_rng(seed).uniform(b[:, 0], b[:, 1], (n, obj.dimension)).T


def _feasible(obj, n, seed):
    """Candidates with small patrols placed inside M, kept when the reference η is 0."""
    rng = np.random.default_rng(seed)
    b = np.array(obj.bounds)
    free = obj.world.free
    out = []
    while len(out) < n:
        x = rng.uniform(b[:, 0], b[:, 1])
        x[3::4] = rng.uniform(1.0, 3.0, len(obj.shapes))
        pats = obj.decode(x)
        if all(free.contains(shapely.Point(p.centroid)) for p in pats) and \
                route_penalty(pats, free, obj.clearance) == 0.0:
            out.append(x)
    return np.array(out).T


def _assert_matches(obj, x, fast=None):
    fast = FastEvaluator(obj) if fast is None else fast
    got = fast.metrics(x)
    for k in range(x.shape[1]):
        ref = obj.metrics(x[:, k]).as_dict()
        for key in KEYS:
            assert got[key][k] == pytest.approx(ref[key], abs=ABS), (k, key)
    return got


def _vector(obj, patrols):
    return np.array([[p.centroid[0], p.centroid[1], p.rotation, p.edge_length]
                     for p in patrols]).ravel()


# --------------------------------------------------------------------------- random candidates


@pytest.mark.parametrize("world", [PAPER, OBSTACLES], ids=["paper", "obstacles"])
def test_random_candidates_match_reference(world):
    obj = _objective(world)
    x = _random(obj, 30, seed=1)
    got = _assert_matches(obj, x)
    assert np.all(got["eta"] > ETA_CONSTANT)           # uniform draws leave the map


@pytest.mark.parametrize("world", [PAPER, OBSTACLES, SPLIT], ids=["paper", "obstacles", "split"])
def test_feasible_candidates_match_reference(world):
    obj = _objective(world)
    x = _feasible(obj, 12, seed=2)
    got = _assert_matches(obj, x)
    assert np.all(got["eta"] == 0.0)
    assert np.all(got["alpha"] > 0)


def test_areas_match_reference_regions():
    obj = _objective(OBSTACLES)
    x = _random(obj, 6, seed=3)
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


# --------------------------------------------------------------------------- degenerate layouts


def test_coincident_robots():
    obj = _objective()
    x = _random(obj, 4, seed=4)
    x[4:8] = x[0:4]                                    # robot 1 = robot 0 (both triangles)
    _assert_matches(obj, x)
    # Identical explicit regions: Σ|E_r| − |∪E_r| counts robot 0's region at least once.
    a = FastEvaluator(obj).areas(x)
    assert np.allclose(a["E"][:, 0], a["E"][:, 1], rtol=0, atol=1e-9)
    assert np.all(a["E"].sum(axis=1) - a["U"] >= a["E"][:, 0] - 1e-6)


def test_coincident_feasible_robots_overlap_by_half():
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj = _objective(big, shapes=("tri", "tri"))
    x = np.array([[1.0, 2.0, 0.3, 6.0, 1.0, 2.0, 0.3, 6.0]]).T
    got = _assert_matches(obj, x)
    assert got["beta"][0] == pytest.approx(0.5, abs=1e-9)
    assert got["alpha"][0] * big.area == pytest.approx(math.sqrt(3) * 36, abs=1e-6)


@pytest.mark.parametrize("rotation", [0.0, 0.37, math.pi / 4])
def test_square_at_twice_the_range_shares_side_lines(rotation):
    # Edge 2·S_R: the rectangles of opposite edges meet on the centre line; the rectangles
    # of adjacent edges share their end lines.
    obj = _objective()
    x = _random(obj, 3, seed=5)
    x[8:12, :] = np.array([13.0, 2.0, rotation, 2 * OMNI.range_m])[:, None]
    _assert_matches(obj, x)


def test_square_at_twice_the_range_alone_is_its_own_area():
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj = _objective(big, shapes=("sq",))
    s = 2 * OMNI.range_m
    got = _assert_matches(obj, np.array([[0.0, 0.0, 0.0, s]]).T)
    assert got["alpha"][0] * big.area == pytest.approx(s * s, abs=1e-6)


def test_patrols_touching_each_other():
    obj = _objective()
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
    x = _vector(obj, [a, b, sq, hx])[:, None]
    _assert_matches(obj, x)
    # Two squares side by side sharing an edge, on a big map.
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    obj2 = _objective(big, shapes=("sq", "sq"))
    _assert_matches(obj2, np.array([[0.0, 0.0, 0.0, 4.0, 4.0, 0.0, 0.0, 4.0]]).T)


def test_patrol_fully_outside_the_map():
    obj = _objective()
    x = _feasible(obj, 2, seed=6)
    x[4:8, 0] = [150.0, -80.0, 0.5, 3.0]                # a triangle far away
    x[8:12, 1] = [35.0 + 40.0, 5.0, 0.2, 10.0]          # the square beyond the east wall
    got = _assert_matches(obj, x)
    assert np.all(got["eta"] > ETA_CONSTANT)


def test_rectangle_side_on_a_wall():
    # The wall at x = X lies exactly on a side of the square's left-edge rectangle.
    sq = Patrol("sq", (10.0, 10.0), 0.0, 6.0)
    obs = observations([sq], OMNI)
    xs = shapely.get_coordinates(obs.polygons[3])[:, 0]      # edge 3 runs down the west side
    wall = float(xs.min())
    world = map_from_polygons([[wall, -10], [40, -10], [40, 30], [wall, 30]])
    obj = _objective(world, shapes=("sq",))
    _assert_matches(obj, _vector(obj, [sq])[:, None])


def test_grown_route_touching_a_wall_goes_to_the_reference(monkeypatch):
    # The route's east edge is exactly the clearance away from the wall at x = 10: the
    # grown route touches it, which only the reference decides.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = _objective(world, shapes=("sq",))
    calls = []
    original = fast_module.route_penalty

    def counting(*args, **kwargs):
        calls.append(1)
        return original(*args, **kwargs)

    monkeypatch.setattr(fast_module, "route_penalty", counting)
    x = np.array([[10.0 - 0.5 - 2.0, 0.0, 0.0, 4.0], [10.0 - 0.6 - 2.0, 0.0, 0.0, 4.0]]).T
    _assert_matches(obj, x)
    assert len(calls) == 1                              # only the touching candidate


@pytest.mark.parametrize("gap, positive", [(0.6, False), (0.501, False), (0.499, True),
                                           (0.4, True), (-1.0, True)])
def test_eta_near_a_wall(gap, positive):
    # An axis-aligned square whose east edge stands `gap` from the wall at x = 10.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = _objective(world, shapes=("sq", "tri"))
    x = np.array([[10.0 - gap - 2.0, 0.0, 0.0, 4.0, -5.0, -5.0, 0.1, 2.0]]).T
    got = _assert_matches(obj, x)
    assert (got["eta"][0] > ETA_CONSTANT) == positive


@pytest.mark.parametrize("shape, rotation", [("sq", math.pi / 4), ("tri", 0.0), ("tri", 0.2),
                                             ("hex", 0.0), ("hex", 0.3)])
@pytest.mark.parametrize("gap", [0.4995, 0.497, 0.49, 0.48])
def test_eta_vertex_near_a_wall(shape, rotation, gap):
    # A vertex within the clearance of the wall, where GEOS's polygonised round join may
    # or may not reach it: the fillet chords decide, exactly as in the reference.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    obj = _objective(world, shapes=(shape,))
    p = Patrol(shape, (0.0, 0.0), rotation, 4.0)
    east = p.waypoints[:, 0].max()
    x = np.array([[10.0 - gap - east, 0.0, rotation, 4.0]]).T
    _assert_matches(obj, x)


def test_obstacle_inside_a_hexagon_route_is_feasible():
    # The route encircles an obstacle: the grown ring stays in M though its outer polygon
    # does not.
    world = map_from_polygons([[-20, -20], [20, -20], [20, 20], [-20, 20]],
                              [[[-1, -1], [1, -1], [1, 1], [-1, 1]]])
    obj = _objective(world, shapes=("hex",))
    got = _assert_matches(obj, np.array([[0.0, 0.0, 0.1, 5.0]]).T)
    assert got["eta"][0] == 0.0


def test_zero_clearance():
    obj = _objective(clearance=0.0)
    x = np.concatenate([_random(obj, 4, seed=7), _feasible(obj, 3, seed=8)], axis=1)
    _assert_matches(obj, x)


def test_single_robot_and_bounds_of_edge_length():
    obj = _objective(shapes=("hex",))
    b = np.array(obj.bounds)
    x = _random(obj, 6, seed=9)
    x[3, :3] = b[3, 0]                                   # s at its lower bound (1 m)
    x[3, 3:] = b[3, 1]                                   # and at its upper bound
    _assert_matches(obj, x)
    obj = _objective(shapes=("sq", "tri"))
    b = np.array(obj.bounds)
    x = _feasible(obj, 4, seed=10)
    x[3, :] = b[3, 0]                                    # square of 1 m: hole degenerates
    x[7, :] = b[7, 0]                                    # triangle of 1 m: no hole
    _assert_matches(obj, x)


# --------------------------------------------------------------------------- contract


def test_population_equals_single_candidates_and_is_deterministic():
    obj = _objective()
    fast = FastEvaluator(obj, chunk=7)                   # several chunks, one partial
    x = np.concatenate([_random(obj, 10, seed=11), _feasible(obj, 5, seed=12)], axis=1)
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
    obj = _objective()
    fast = FastEvaluator(obj)
    assert fast.supports and FastEvaluator.supports_objective(obj)
    with pytest.raises(InputError):
        fast(np.zeros(obj.dimension + 1))
    with pytest.raises(InputError):
        fast(np.zeros((obj.dimension + 1, 3)))


def test_directional_is_not_supported_and_falls_back():
    obj = _objective(sensing=Sensing.default("directional"))
    fast = FastEvaluator(obj)
    assert not fast.supports
    assert not FastEvaluator.supports_objective(obj)
    with pytest.raises(NotImplementedError):
        fast.areas(np.zeros((obj.dimension, 1)))
    x = _feasible(_objective(), 1, seed=13)
    assert fast(x[:, 0]) == pytest.approx(obj(x[:, 0]), abs=1e-12)


def test_table_free_paths_agree(monkeypatch):
    # Layouts with many direction classes test triangulability class by class instead of
    # through a per-candidate table; both must give the same areas.
    obj = _objective()
    x = _random(obj, 8, seed=14)
    expected = FastEvaluator(obj).areas(x)
    monkeypatch.setattr(fast_module, "_MAX_LUT_CLASSES", 0)
    fast = FastEvaluator(obj)
    fast._e_lut = None
    fast._e_bits_table = None
    got = fast.areas(x)
    for key in ("T_M", "U_M", "U", "E"):
        assert np.allclose(got[key], expected[key], rtol=0, atol=1e-9)


def test_five_triangles_match_reference():
    obj = _objective(shapes=("tri",) * 5)                # 15 direction classes
    x = np.concatenate([_random(obj, 3, seed=15), _feasible(obj, 2, seed=16)], axis=1)
    _assert_matches(obj, x)


@pytest.mark.parametrize("world", [PAPER, SPLIT], ids=["paper", "split"])
def test_bound_clipped_candidates_match_reference(world):
    # DE clips variables to their bounds: rotations at 0, edges at 1 m or at the upper
    # bound, centroids on the map's bounding box (here on walls).
    obj = _objective(world)
    b = np.array(obj.bounds)
    rng = np.random.default_rng(17)
    x = _random(obj, 40, seed=18)
    clip = rng.random(x.shape) < 0.3
    x = np.where(clip, np.where(rng.random(x.shape) < 0.5, b[:, :1], b[:, 1:]), x)
    _assert_matches(obj, x)


def test_one_metre_square_across_a_wall():
    # Inradius 0.5 m = the clearance: GEOS's buffer has no hole; the route's buffer
    # crosses the wall at x = 21 of the paper map's north-east notch.
    obj = _objective(shapes=("sq",))
    x = np.array([[21.26, 19.39, 1.2, 1.0], [21.9, 19.39, 0.0, 1.0], [22.3, 19.39, 0.0, 1.0]]).T
    got = _assert_matches(obj, x)
    assert got["eta"][0] > ETA_CONSTANT and got["eta"][2] == 0.0


@pytest.mark.parametrize("theta_min", [0.1, 1.2])
def test_other_independence_angles(theta_min):
    # Above 60° a triangle's or hexagon's own lines are no longer independent.
    obj = _objective(sensing=Sensing.default("omni", theta_min=theta_min))
    x = np.concatenate([_random(obj, 6, seed=19), _feasible(obj, 3, seed=20)], axis=1)
    _assert_matches(obj, x)
