"""The metrics α, β, γ, δ, η, τ and f, and the decision-vector objective."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import InputError, Patrol, Sensing, map_from_polygons
from objectives import PatrolObjective, direction_diversity, metrics, route_penalty
from objectives.metrics import ETA_CONSTANT

OMNI = Sensing.default("omni")
BIG = map_from_polygons([[-100, -100], [100, -100], [100, 100], [-100, 100]])
W = (1.0, 2.0, 3.0, 4.0)


def test_single_square_metrics_are_its_own_area():
    s = 10.0
    m = metrics([Patrol("sq", (0.0, 0.0), 0.0, s)], BIG, OMNI, W)
    assert m.alpha == pytest.approx(s * s / BIG.area, rel=1e-9)
    assert m.tau == pytest.approx(m.alpha, rel=1e-9)
    assert m.beta == pytest.approx(0.0, abs=1e-12)
    assert m.gamma == pytest.approx(0.0, abs=1e-12)
    assert m.delta == pytest.approx(0.0, abs=1e-12)
    assert m.eta == pytest.approx(0.0, abs=1e-12)
    assert m.f == pytest.approx(-1.0 * m.alpha, rel=1e-9)


def test_identical_robots_overlap_by_half():
    p = Patrol("tri", (0.0, 0.0), 0.0, 6.0)
    m = metrics([p, p], BIG, OMNI, W)
    assert m.beta == pytest.approx(0.5, abs=1e-9)
    assert m.alpha == pytest.approx(math.sqrt(3) * 36 / BIG.area, rel=1e-9)


def test_far_apart_robots_do_not_overlap_or_cooperate():
    m = metrics([Patrol("sq", (-50.0, 0.0), 0.0, 8.0), Patrol("sq", (50.0, 0.0), 0.0, 8.0)],
                BIG, OMNI, W)
    assert m.beta == pytest.approx(0.0, abs=1e-12)
    assert m.gamma == pytest.approx(0.0, abs=1e-12)
    assert m.alpha == pytest.approx(2 * 64 / BIG.area, rel=1e-9)


def test_alpha_counts_only_free_space():
    # Half of the square's explicit region lies beyond the map's right edge at x = 0.
    world = map_from_polygons([[-20, -20], [0, -20], [0, 20], [-20, 20]])
    m = metrics([Patrol("sq", (0.0, 0.0), 0.0, 4.0)], world, OMNI, W, clearance=0.0)
    assert m.alpha == pytest.approx(8.0 / world.area, rel=1e-9)
    assert m.eta > ETA_CONSTANT


def test_gamma_is_cooperation_only():
    # Two squares offset diagonally: a's right-edge rectangle (y in [-3, 3]) crosses b's
    # bottom-edge rectangle (x in [6, 12]) in the 6 m x 6 m square beside both routes,
    # where neither robot alone has two independent lines.
    a, b = Patrol("sq", (0.0, 0.0), 0.0, 6.0), Patrol("sq", (9.0, 9.0), 0.0, 6.0)
    m = metrics([a, b], BIG, OMNI, W)
    assert m.gamma * BIG.area == pytest.approx(2 * 36.0, rel=1e-9)
    assert m.tau == pytest.approx(m.alpha + m.gamma, rel=1e-9)


@pytest.mark.parametrize("gap, expect_penalty", [(0.6, False), (0.4, True), (-1.0, True)])
def test_eta_positive_exactly_when_grown_route_leaves_free_space(gap, expect_penalty):
    # A square of side 4 whose right edge stands `gap` metres from the map's wall at x = 10;
    # clearance 0.5 m.
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]])
    p = Patrol("sq", (10.0 - gap - 2.0, 0.0), 0.0, 4.0)
    eta = route_penalty([p], world.free, clearance=0.5)
    if expect_penalty:
        assert eta > ETA_CONSTANT
    else:
        assert eta == pytest.approx(0.0, abs=1e-12)


def test_eta_sees_obstacles():
    world = map_from_polygons([[-10, -10], [10, -10], [10, 10], [-10, 10]],
                              [[[-1, -1], [1, -1], [1, 1], [-1, 1]]])
    assert route_penalty([Patrol("sq", (0.0, 0.0), 0.0, 6.0)], world.free) == pytest.approx(0.0)
    assert route_penalty([Patrol("sq", (0.0, 0.0), 0.0, 2.5)], world.free) > ETA_CONSTANT
    # The grown route crossing the obstacle ranks worse the deeper it goes.
    shallow = route_penalty([Patrol("sq", (0.0, 0.0), 0.0, 2.9)], world.free)
    deep = route_penalty([Patrol("sq", (0.0, 0.0), 0.0, 1.5)], world.free)
    assert deep > shallow > ETA_CONSTANT


def test_delta_extremes_for_homogeneous_and_mixed_swarms():
    tri = [Patrol("tri", (0.0, 0.0), 0.0, 5.0), Patrol("tri", (20.0, 0.0), 0.0, 5.0)]
    assert direction_diversity(tri, "omni") == pytest.approx(0.0, abs=1e-12)
    # Triangle lines repeat every 60°: offset by 30° they interleave evenly.
    tri[1] = Patrol("tri", (20.0, 0.0), math.radians(30), 5.0)
    assert direction_diversity(tri, "omni") == pytest.approx(1.0, abs=1e-12)
    # Mixed: a square's lines repeat every 90°, a triangle's every 60°; the common lattice
    # is 30°, so offsets of 15° are the most even.
    mixed = [Patrol("tri", (0.0, 0.0), 0.0, 5.0), Patrol("sq", (20.0, 0.0), 0.0, 5.0)]
    base = direction_diversity(mixed, "omni")
    best = max(direction_diversity([mixed[0], Patrol("sq", (20.0, 0.0), math.radians(a), 5.0)],
                                   "omni") for a in range(0, 90, 1))
    assert best == pytest.approx(1.0, abs=1e-9)
    assert 0.0 <= base <= 1.0
    assert direction_diversity(mixed[:1], "omni") == pytest.approx(0.0, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(rots=st.lists(st.floats(0, 2 * math.pi), min_size=2, max_size=5),
       shapes=st.lists(st.sampled_from(["tri", "sq", "hex"]), min_size=5, max_size=5),
       turn=st.floats(-10, 10), shift=st.floats(-100, 100),
       antenna=st.sampled_from(["omni", "directional"]))
def test_delta_invariances(rots, shapes, turn, shift, antenna):
    patrols = [Patrol(s, (3.0 * k, 1.0), r, 4.0) for k, (s, r) in enumerate(zip(shapes, rots))]
    d = direction_diversity(patrols, antenna)
    assert 0.0 <= d <= 1.0
    turned = [Patrol(p.shape, (p.centroid[0] + shift, p.centroid[1]), p.rotation + turn,
                     p.edge_length * 1.5) for p in patrols]
    assert direction_diversity(turned, antenna) == pytest.approx(d, abs=1e-9)
    # Order of robots and each shape's own symmetry (ω + 2π/n) do not matter.
    sym = [Patrol(p.shape, p.centroid, p.rotation + 2 * math.pi / p.n, p.edge_length)
           for p in reversed(patrols)]
    assert direction_diversity(sym, antenna) == pytest.approx(d, abs=1e-9)


def paper_objective(antenna: str = "omni") -> PatrolObjective:
    from geometry import load_map
    from pathlib import Path
    world = load_map(Path(__file__).resolve().parents[1] / "examples" / "maps" / "paper.yaml")
    return PatrolObjective(world, ("tri", "tri", "sq", "hex"), Sensing.default(antenna), W)


@pytest.mark.parametrize("antenna",
                         ["omni", pytest.param("directional", marks=pytest.mark.slow)])
def test_population_evaluator_equals_scalar(antenna):
    obj = paper_objective(antenna)
    b = np.array(obj.bounds)
    x = np.random.default_rng(5).uniform(b[:, 0], b[:, 1], (4, obj.dimension)).T
    many = obj(x)
    assert many.shape == (4,)
    np.testing.assert_allclose(many, [obj(x[:, k]) for k in range(4)], rtol=0, atol=1e-12)
    np.testing.assert_allclose(obj.encode(obj.decode(x[:, 0])), x[:, 0], atol=1e-12)


def test_objective_rejects_bad_input():
    obj = paper_objective()
    with pytest.raises(InputError, match="shapes"):
        PatrolObjective(obj.world, (), OMNI, W)
    with pytest.raises(InputError, match=r"shapes\[1\]"):
        PatrolObjective(obj.world, ("tri", "pent"), OMNI, W)
    with pytest.raises(InputError, match="w2"):
        PatrolObjective(obj.world, ("tri",), OMNI, (1, -1, 1, 1))
    with pytest.raises(InputError, match="weights"):
        PatrolObjective(obj.world, ("tri",), OMNI, (1, 1, 1))
    with pytest.raises(InputError, match="sensing_range"):
        PatrolObjective(obj.world, ("hex",), Sensing("directional", 1.5), W)
    with pytest.raises(InputError, match="x"):
        obj(np.zeros(3))
