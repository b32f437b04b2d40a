"""Directional sensing point by point (objectives.fast.directional) and its areas by
Green's theorem (objectives.fast.directional_areas) against the GEOS reference: T and
every E_r, on the shared geometries and random candidates."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from _fast_cases import PAPER, feasible_candidates, objective_for, random_candidates
from geometries import SWARMS
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import Patrol, Sensing
from geometry.observations import coverage
from objectives.fast.directional import DISC_SIDES, DirectionalPoints, in_disc_polygon
from objectives.fast.directional_areas import directional_areas

DIRECTIONAL = Sensing.default("directional")
DIR_SWARMS = [k for k, (_, s) in SWARMS.items() if s.antenna == "directional"]
# Points this close to a region's boundary may fall either way (rounding); they carry no area.
ON_BOUNDARY_M = 1e-6


def _disagreements(patrols: list[Patrol], sensing: Sensing, n: int, seed: int) -> list[int]:
    """Points (uniform over T's box grown by 2 m) off the boundaries where the pointwise
    answer differs from the reference's polygons: T first, then each E_r."""
    cov = coverage(patrols, sensing)
    x0, y0, x1, y1 = shapely.bounds(cov.joint)
    rng = np.random.default_rng(seed)
    px, py = rng.uniform(x0 - 2, x1 + 2, n), rng.uniform(y0 - 2, y1 + 2, n)
    in_t, in_e = DirectionalPoints(patrols, sensing)(px, py)
    points = shapely.points(px, py)
    out = []
    for got, region in [(in_t, cov.joint), *zip(in_e, cov.explicit)]:
        far = shapely.distance(shapely.boundary(region), points) > ON_BOUNDARY_M
        out.append(int(np.sum((got != shapely.contains_xy(region, px, py)) & far)))
    assert in_t.any()                         # the draws do reach T
    return out


@pytest.mark.parametrize("name", DIR_SWARMS)
def test_points_match_the_reference_on_the_shared_geometries(name):
    patrols, sensing = SWARMS[name]
    assert _disagreements(patrols, sensing, 3000, seed=1) == [0] * (1 + len(patrols))


@pytest.mark.slow
def test_points_match_the_reference_on_random_candidates():
    obj = objective_for(sensing=DIRECTIONAL)
    x = random_candidates(obj, 2, seed=4)
    for k in range(x.shape[1]):
        patrols = obj.decode(x[:, k])
        assert _disagreements(patrols, DIRECTIONAL, 3000, seed=k) == [0] * 5


def test_disc_polygon_is_the_geos_buffer_not_the_circle():
    # Points in the band between the 256-gon's chords and the true circle: the circle
    # would hold all of them, GEOS's polygon only the part outside the chords' sagitta.
    centre, radius = np.array([3.0, -7.0]), 31.0
    rng = np.random.default_rng(2)
    ang = rng.uniform(0.0, 2.0 * math.pi, 4000)
    sagitta = radius * (1.0 - math.cos(math.pi / DISC_SIDES))
    r = radius - rng.uniform(0.0, sagitta, len(ang))
    px, py = centre[0] + r * np.cos(ang), centre[1] + r * np.sin(ang)
    geos = shapely.buffer(shapely.Point(*centre), radius, quad_segs=64)
    ours = in_disc_polygon(centre, radius, px, py)
    far = shapely.distance(geos.exterior, shapely.points(px, py)) > 1e-9
    assert np.array_equal(ours[far], shapely.contains_xy(geos, px[far], py[far]))
    assert 0.2 < ours.mean() < 0.8                # the band is split, so the test can fail


@settings(max_examples=8, deadline=None)
@given(cx=st.floats(-20.0, 20.0), rotation=st.floats(0.0, 2.0 * math.pi / 3),
       edge=st.floats(1.0, 20.0), shape=st.sampled_from(["tri", "sq", "hex"]))
def test_explicit_points_lie_in_t(cx, rotation, edge, shape):
    patrols = [Patrol("tri", (0.0, 0.0), 0.3, 8.0), Patrol(shape, (cx, 5.0), rotation, edge)]
    rng = np.random.default_rng(0)
    px, py = rng.uniform(-40.0, 40.0, 2000), rng.uniform(-40.0, 40.0, 2000)
    in_t, in_e = DirectionalPoints(patrols, DIRECTIONAL)(px, py)
    assert not np.any(in_e.any(axis=0) & ~in_t)


# ---------------------------------------------------------------------- areas

def _reference_areas(patrols: list[Patrol], sensing: Sensing, free) -> dict[str, np.ndarray]:
    cov = coverage(patrols, sensing)
    union = shapely.union_all(list(cov.explicit))
    return {"T_M": shapely.intersection(cov.joint, free).area,
            "U_M": shapely.intersection(union, free).area, "U": union.area,
            "E": np.array([g.area for g in cov.explicit])}


def _assert_areas_match(patrols: list[Patrol], sensing: Sensing) -> None:
    got = directional_areas(patrols, sensing, PAPER.free)
    ref = _reference_areas(patrols, sensing, PAPER.free)
    for key, value in ref.items():
        # The tolerance: 1e-7 of the map's area.
        assert np.allclose(got[key], value, rtol=0.0, atol=1e-7 * PAPER.area), key


@pytest.mark.parametrize("name", ["tri-dir", "sq-dir", "hex-dir", "touching-dir"])
def test_areas_match_the_reference_on_the_shared_geometries(name):
    patrols, sensing = SWARMS[name]
    _assert_areas_match(patrols, sensing)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["paper-dir", "feasible"])
def test_areas_match_the_reference_on_four_robots(kind):
    # The paper swarm, and small patrols inside M, whose regions have cusps thinner than
    # 1e-7 m (an offset of 1e-6 m misjudged them by 2e-3 m²).
    if kind == "paper-dir":
        patrols = SWARMS[kind][0]
    else:
        obj = objective_for(sensing=DIRECTIONAL)
        patrols = obj.decode(feasible_candidates(obj, 2, seed=2)[:, 1])
    _assert_areas_match(patrols, DIRECTIONAL)
