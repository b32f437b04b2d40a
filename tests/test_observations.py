"""Tests for geometry.observations.regions: the explicit regions E_r and the joint region T."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity

from geometry import Patrol, Sensing
from geometry.observations import coverage, observations, pair_regions
from geometry.sensing import edge_length_bounds

from geometries import DIRECTIONAL, OMNI, SWARMS, at_bound

SQRT3 = math.sqrt(3.0)
CLOSED_FORM = {"tri": lambda s: SQRT3 * s * s, "sq": lambda s: s * s, "hex": lambda s: SQRT3 * s * s}


def explicit_area(shape: str, s: float, sensing: Sensing = OMNI) -> float:
    return coverage([Patrol(shape, (1.5, -0.5), 0.3, s)], sensing).explicit[0].area


@pytest.mark.parametrize("shape", ["tri", "sq", "hex"])
@pytest.mark.parametrize("factor", [0.1, 0.5, 0.99, 1.0])
def test_omni_closed_forms_up_to_the_bound(shape, factor):
    s = at_bound(shape, OMNI, factor)
    assert explicit_area(shape, s) == pytest.approx(CLOSED_FORM[shape](s), rel=1e-9)


@pytest.mark.parametrize("shape", ["tri", "sq", "hex"])
def test_closed_forms_hold_for_any_range_above_the_bound(shape):
    s = 3.0
    for range_m in (edge_length_bounds(shape, "omni", 1.0)[1] ** -1 * s, 20.0, 200.0):
        sensing = Sensing("omni", range_m)
        assert explicit_area(shape, s, sensing) == pytest.approx(CLOSED_FORM[shape](s), rel=1e-9)


def test_omni_triangle_region_is_a_hexagram():
    s = 2.0
    region = coverage([Patrol("tri", (0.0, 0.0), 0.0, s)], OMNI).explicit[0]
    assert isinstance(region, shapely.Polygon) and not region.interiors
    # A hexagram has 12 corners: 6 tips at s (the circumradius of the big triangles is
    # √3·s / √3 · ... = s) and 6 notches at the patrol's circumradius s/√3.
    ring = shapely.remove_repeated_points(shapely.simplify(region, 1e-9)).exterior.coords[:-1]
    radii = np.sort(np.hypot(*np.asarray(ring).T))
    assert len(radii) == 12
    np.testing.assert_allclose(radii[:6], s / SQRT3, rtol=1e-9)
    np.testing.assert_allclose(radii[6:], s, rtol=1e-9)


def test_square_area_stops_growing_at_the_bound():
    sr = OMNI.range_m
    bound = at_bound("sq", OMNI)
    below = [explicit_area("sq", f * bound) for f in (0.25, 0.5, 0.75, 1.0)]
    assert np.all(np.diff(below) > 0)
    for f in (1.01, 1.2, 2.0, 5.0):
        assert explicit_area("sq", f * bound) == pytest.approx(4.0 * sr * sr, rel=1e-9)


@pytest.mark.parametrize("shape", ["tri", "hex"])
def test_tri_and_hex_regions_are_complete_only_up_to_the_bound(shape):
    # Up to the paper's bound E_r is the whole hexagram; past it the tips are cut, so
    # the closed form no longer holds.  The area itself still grows past the bound,
    # through lobes outside the patrol, until it saturates (3√3·S_R² for a triangle,
    # 2√3·S_R² for a hexagon); the physics-agreement test checks that growth against
    # the simulator.
    sr = OMNI.range_m
    bound = at_bound(shape, OMNI)
    grid = np.linspace(0.2, 1.0, 5) * bound
    areas = [explicit_area(shape, s) for s in grid]
    assert np.all(np.diff(areas) > 0)
    for f in (1.05, 1.5, 2.0):
        s = f * bound
        assert explicit_area(shape, s) < CLOSED_FORM[shape](s) * (1 - 1e-3)
    saturated = {"tri": 3 * SQRT3, "hex": 2 * SQRT3}[shape]
    assert explicit_area(shape, 20 * bound) == pytest.approx(saturated * sr * sr, rel=1e-6)
    assert explicit_area(shape, 2 * bound) <= saturated * sr * sr * (1 + 1e-9)


@pytest.mark.parametrize("name", sorted(SWARMS))
def test_explicit_regions_lie_in_the_robots_observations_and_in_T(name):
    patrols, sensing = SWARMS[name]
    cov = coverage(patrols, sensing)
    obs = cov.observations
    tol = 1e-6 * max(1.0, cov.joint.area)
    for r, region in enumerate(cov.explicit):
        own = shapely.union_all(obs.polygons[obs.of_robot(r)])
        assert region.difference(own).area <= tol
        assert region.difference(cov.joint).area <= tol
    union = shapely.union_all(list(cov.explicit))
    assert union.difference(cov.joint).area <= tol
    assert cov.joint.difference(shapely.union_all(obs.polygons)).area <= tol


def test_degenerate_swarms_have_sane_regions():
    cov = coverage(*SWARMS["tiny-edge"])
    assert cov.explicit[0].area == pytest.approx(SQRT3 * 1e-6, rel=1e-6)
    assert cov.explicit[1].area == pytest.approx(1e-6, rel=1e-6)
    twins = coverage(*SWARMS["coincident"])
    assert twins.explicit[0].area == pytest.approx(twins.explicit[1].area, rel=1e-12)
    assert twins.joint.area == pytest.approx(twins.explicit[0].area, rel=1e-9)
    assert coverage([], OMNI).joint.is_empty


@pytest.mark.parametrize("name", sorted(SWARMS))
def test_merged_sources_equal_the_union_of_all_observation_pairs(name):
    # coverage() merges each robot's observations that give the same line before pairing;
    # the definition pairs every two observations.  Both must give the same regions.
    patrols, sensing = SWARMS[name]
    obs = observations(patrols, sensing)
    i, j = np.triu_indices(len(obs), k=1)
    regions = pair_regions(obs, i, j, sensing.theta_min, sensing.range_m)
    same = obs.robot[i] == obs.robot[j]
    cov = coverage(patrols, sensing)
    want = [shapely.union_all(regions[same & (obs.robot[i] == r)], grid_size=1e-9)
            for r in range(len(patrols))]
    want.append(shapely.union_all(regions, grid_size=1e-9))
    for got, ref in zip((*cov.explicit, cov.joint), want):
        tol = 1e-7 * max(ref.area, 1e-6)
        assert shapely.symmetric_difference(got, ref).area <= tol


def test_cooperation_adds_area_beyond_own_regions():
    patrols, sensing = SWARMS["paper-omni"]
    cov = coverage(patrols, sensing)
    union = shapely.union_all(list(cov.explicit))
    assert cov.joint.area > union.area * 1.05


def _transform(patrols: list[Patrol], angle: float, dx: float, dy: float) -> list[Patrol]:
    c, s = math.cos(angle), math.sin(angle)
    return [Patrol(p.shape, (c * p.centroid[0] - s * p.centroid[1] + dx,
                             s * p.centroid[0] + c * p.centroid[1] + dy),
                   p.rotation + angle, p.edge_length) for p in patrols]


swarm_strategy = st.lists(
    st.tuples(st.sampled_from(["tri", "sq", "hex"]), st.floats(-15, 15), st.floats(-15, 15),
              st.floats(0, 2 * math.pi), st.floats(1.0, 8.0)),
    min_size=1, max_size=3,
)


@settings(max_examples=30, deadline=None)
@given(spec=swarm_strategy, angle=st.floats(-math.pi, math.pi),
       dx=st.floats(-500, 500), dy=st.floats(-500, 500))
def test_omni_areas_invariant_under_rigid_motion(spec, angle, dx, dy):
    patrols = [Patrol(k, (x, y), w, s) for k, x, y, w, s in spec]
    a = coverage(patrols, OMNI)
    b = coverage(_transform(patrols, angle, dx, dy), OMNI)
    tol = 1e-6 * max(1.0, a.joint.area)
    np.testing.assert_allclose([g.area for g in b.explicit], [g.area for g in a.explicit],
                               rtol=1e-7, atol=tol)
    assert b.joint.area == pytest.approx(a.joint.area, rel=1e-7, abs=tol)
    # The regions themselves move with the swarm.
    moved = affinity.translate(affinity.rotate(a.joint, angle, origin=(0, 0), use_radians=True),
                               dx, dy)
    assert moved.symmetric_difference(b.joint).area <= 1e-5 * max(1.0, a.joint.area)


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(spec=swarm_strategy.filter(lambda s: len(s) <= 2), angle=st.floats(-math.pi, math.pi),
       dx=st.floats(-200, 200), dy=st.floats(-200, 200))
def test_directional_areas_invariant_under_rigid_motion(spec, angle, dx, dy):
    patrols = [Patrol(k, (x, y), w, s) for k, x, y, w, s in spec]
    a = coverage(patrols, DIRECTIONAL)
    b = coverage(_transform(patrols, angle, dx, dy), DIRECTIONAL)
    # Discs in the turn-turn test are polygonised on fixed axes, so allow their chord error.
    np.testing.assert_allclose([g.area for g in b.explicit], [g.area for g in a.explicit],
                               rtol=2e-4, atol=1e-3)
    assert b.joint.area == pytest.approx(a.joint.area, rel=2e-4, abs=1e-3)


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(spec=swarm_strategy)
def test_containment_holds_for_random_swarms(spec):
    patrols = [Patrol(k, (x, y), w, s) for k, x, y, w, s in spec]
    for sensing in (OMNI, DIRECTIONAL):
        cov = coverage(patrols, sensing)
        tol = 1e-6 * max(1.0, cov.joint.area)
        obs = cov.observations
        for r, region in enumerate(cov.explicit):
            assert region.difference(shapely.union_all(obs.polygons[obs.of_robot(r)])).area <= tol
        assert shapely.union_all(list(cov.explicit)).difference(cov.joint).area <= tol


@pytest.mark.parametrize("dy", [0.5, 1.0, 2.0, -2.0, 1e-3])
def test_theta_min_ties_do_not_depend_on_translation(dy):
    """A triangle's 30° boresight against a square's 45° one differ by exactly θmin = 15°:
    whether the pair counts as independent must not flip with the last bit of the
    translated coordinates (it did: the joint area moved by 0.25 m² between dy = 1 and 2,
    a case hypothesis found)."""
    def joint(shift):
        return coverage([Patrol("tri", (0.0, shift), 0.0, 1.0),
                         Patrol("sq", (0.0, -5.0 + shift), 0.0, 4.0)], DIRECTIONAL).joint

    base, moved = joint(0.0), joint(dy)
    assert moved.area == pytest.approx(base.area, rel=1e-9)
    back = affinity.translate(moved, 0.0, -dy)
    assert back.symmetric_difference(base).area <= 1e-6
