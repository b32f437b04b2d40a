"""Tests of :mod:`localize.posterior`: the credible region, the maximum-a-posteriori point
and their behaviour under moves of the whole scene, for emitters inside and outside T, and
for a log that never heard the emitter."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity

from geometry import Patrol, Sensing, coverage, map_from_polygons
from geometry.planfile import PlanFile
from localize import RssLog, localize
from localize.posterior import posterior
from localize.readings_model import ModelOptions
from studies.sim.simulate import Emitter, SimOptions, simulate_log

# A 20 m x 20 m hall with a pillar; two robots on 4 m squares.
HALL = [[0.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0]]
PILLAR = [[9.0, 2.0], [11.0, 2.0], [11.0, 5.0], [9.0, 5.0]]
WORLD = map_from_polygons(HALL, [PILLAR])
PATROLS = (Patrol("sq", (6.0, 6.0), 0.0, 4.0), Patrol("sq", (14.0, 12.0), 0.0, 4.0))

# A 30 m x 20 m hall whose two patrols sit at its west end: T covers 32 m² of 600 m².
WIDE = map_from_polygons([[0.0, 0.0], [30.0, 0.0], [30.0, 20.0], [0.0, 20.0]])
WEST = (Patrol("sq", (6.0, 6.0), 0.0, 4.0), Patrol("sq", (6.0, 14.0), 0.0, 4.0))


def plan_of(world, patrols, kind="omni") -> PlanFile:
    offsets = ((0.0,),) if kind == "omni" else ((45.0, -45.0),)
    return PlanFile(world, Sensing.default(kind), tuple(f"r{k}" for k in range(len(patrols))),
                    patrols, offsets * len(patrols), "test")


def sim_columns(emitter, *, kind="omni", noise_db=0.5, seed=0, world=WORLD, patrols=PATROLS):
    return simulate_log(plan_of(world, patrols, kind), Emitter(*emitter),
                        SimOptions(noise_sigma_db=noise_db), rng=seed)


def moved_log(cols, dx, dy, angle=0.0) -> RssLog:
    """The log rotated by ``angle`` about the origin, then translated by (dx, dy)."""
    c, s = math.cos(angle), math.sin(angle)
    x, y = np.asarray(cols["x"]), np.asarray(cols["y"])
    out = dict(cols)
    out["x"] = c * x - s * y + dx
    out["y"] = s * x + c * y + dy
    out["yaw"] = np.asarray([math.remainder(v + angle, 2.0 * math.pi) for v in cols["yaw"]])
    return RssLog.from_columns(out)


def moved(geom, dx, dy, angle=0.0):
    return affinity.translate(affinity.rotate(geom, angle, origin=(0.0, 0.0),
                                              use_radians=True), dx, dy)


# --- a log inside T --------------------------------------------------------------------

def test_the_region_of_a_log_inside_T_is_small_and_holds_the_emitter():
    truth = (12.0, 7.0)
    post = posterior(RssLog.from_columns(sim_columns(truth, seed=1)), WORLD)
    assert post.heard and post.compact
    assert post.holds(*truth)
    assert post.region_area_m2 < 1.0  # of 394 m² free
    assert math.hypot(post.x - truth[0], post.y - truth[1]) < 0.2
    assert post.region.within(WORLD.free.buffer(1e-9))
    assert post.summary() == {"x": post.x, "y": post.y, "radius95_m": post.radius95_m}
    assert float(post.mass.sum()) == pytest.approx(1.0, abs=1e-12)


def test_the_same_inputs_give_the_same_posterior():
    cols = sim_columns((3.0, 15.0), seed=2)
    a = posterior(RssLog.from_columns(cols), WORLD)
    b = posterior(RssLog.from_columns(cols), WORLD)
    assert a.region.wkt == b.region.wkt
    assert (a.x, a.y, a.radius95_m) == (b.x, b.y, b.radius95_m)


# --- the scene moved -------------------------------------------------------------------

_SCENES = {"omni": sim_columns((3.0, 15.0), seed=2),
           "directional": sim_columns((12.0, 7.0), kind="directional", seed=1)}
# These tests are about the grid; the residual check's own behaviour under a move is
# test_a_moved_scene_keeps_its_residual_check below.
_LOOSE = ModelOptions()
_BASE = {k: posterior(RssLog.from_columns(c), WORLD, options=_LOOSE) for k, c in _SCENES.items()}
# The grid is laid over the map's bounding box; a moved scene is cut into other cells (by
# rounding after a translation, by their orientation after a rotation), so the points
# agree to a share of the posterior's size, and the regions' edges to a few of their cells.
MAP_TOL = 0.25  # times radius95_m, plus 1 cm (a flat top moves its densest cell)
EDGE_CELLS = 2.5  # each region lies within this many of its largest cells (plus 1 cm)


def _largest_cell(post) -> float:
    """Side of the largest cell of the credible region, metres."""
    inside = shapely.contains_xy(post.region.buffer(1e-9), post.centers[:, 0],
                                 post.centers[:, 1])
    return float(post.sizes[inside].max())


def _reach_beyond(a, b) -> float:
    """How far the region ``a`` reaches beyond ``b``, metres (its vertices outside ``b``
    are where it reaches farthest)."""
    extra = a.difference(b)
    if extra.is_empty:
        return 0.0
    pts = shapely.points(shapely.get_coordinates(extra))
    return float(np.max(shapely.distance(pts, b)))


def _assert_moved_with(kind, dx, dy, angle):
    base = _BASE[kind]
    post = posterior(moved_log(_SCENES[kind], dx, dy, angle), moved(WORLD.free, dx, dy, angle),
                     options=_LOOSE)
    assert base.shadowing_db == post.shadowing_db == 0.0
    c, s = math.cos(angle), math.sin(angle)
    ex, ey = c * base.x - s * base.y + dx, s * base.x + c * base.y + dy
    assert math.hypot(post.x - ex, post.y - ey) <= MAP_TOL * base.radius95_m + 0.01
    expected = moved(base.region, dx, dy, angle)
    tol = EDGE_CELLS * max(_largest_cell(base), _largest_cell(post)) + 0.01
    # The areas differ by at most a band of the edge tolerance along the outline.
    band = tol * 0.5 * (base.region.length + post.region.length)
    assert abs(post.region_area_m2 - base.region_area_m2) <= band
    assert _reach_beyond(post.region, expected) <= tol
    assert _reach_beyond(expected, post.region) <= tol


@settings(max_examples=10, deadline=None)
@given(dx=st.floats(-500.0, 500.0), dy=st.floats(-500.0, 500.0),
       kind=st.sampled_from(["omni", "directional"]))
def test_translating_the_scene_moves_the_point_and_the_region(dx, dy, kind):
    _assert_moved_with(kind, dx, dy, 0.0)


@settings(max_examples=40, deadline=None)
@given(dx=st.floats(-50.0, 50.0), dy=st.floats(-50.0, 50.0),
       angle=st.floats(0.0, 2.0 * math.pi))
def test_rotating_an_omni_scene_moves_the_point_and_the_region(dx, dy, angle):
    _assert_moved_with("omni", dx, dy, angle)


def test_a_moved_scene_keeps_its_residual_check():
    dx, dy, angle = 41.76424148326532, -26.652373133834818, 0.4946132930675121
    base = posterior(RssLog.from_columns(_SCENES["omni"]), WORLD)
    post = posterior(moved_log(_SCENES["omni"], dx, dy, angle), moved(WORLD.free, dx, dy, angle))
    assert post.shadowing_db == pytest.approx(base.shadowing_db, abs=0.05)
    # The regions' areas agree to the band their cells allow (as in _assert_moved_with).
    tol = EDGE_CELLS * max(_largest_cell(base), _largest_cell(post)) + 0.01
    band = tol * 0.5 * (base.region.length + post.region.length)
    assert abs(post.region_area_m2 - base.region_area_m2) <= band


# --- the test: outside T, and never heard ---------------------------------------

_T_WEST = coverage(WEST, Sensing.default("omni")).joint
_ROUTES_WEST = shapely.union_all([p.route for p in WEST])


def _outside_T_case(truth, noise_db):
    assert not _T_WEST.intersects(shapely.Point(truth).buffer(3.0))  # far outside T
    assert _ROUTES_WEST.distance(shapely.Point(truth)) > 6.0  # far from every route
    log = RssLog.from_columns(sim_columns(truth, noise_db=noise_db, seed=3, world=WIDE,
                                          patrols=WEST))
    heard = float(np.isfinite(log.rss).mean())
    assert 0.1 < heard < 0.5  # heard on part of the patrol
    return log


# (16, 10) once failed with the nominal 0.5 dB noise: silence just below the sensitivity,
# too clean for that noise, pulled the region 1.2 m towards the robots; each log's noise
# is now measured on its own readings.
@pytest.mark.parametrize("truth,noise_db", [
    ((15.0, 6.0), 0.0),
    ((15.0, 6.0), 0.01),
    ((17.0, 14.0), 0.01),
    ((16.0, 10.0), 0.0),
    ((16.0, 10.0), 0.01),
])
def test_a_noise_free_emitter_outside_T_lies_inside_its_region(truth, noise_db):
    post = posterior(_outside_T_case(truth, noise_db), WIDE)
    assert post.holds(*truth)


def test_the_model_noise_matched_to_the_log_holds_the_emitter_outside_T():
    truth = (16.0, 10.0)
    post = posterior(_outside_T_case(truth, 0.0), WIDE, options=ModelOptions(noise_db=0.05))
    assert post.holds(*truth)


def test_localize_attaches_the_region_of_an_emitter_outside_T():
    truth = (15.0, 6.0)
    est = localize(_outside_T_case(truth, 0.01), world=WIDE).estimate
    assert est.region is not None
    assert est.region.distance(shapely.Point(truth)) <= 1e-9
    assert est.region_area_m2 == pytest.approx(est.region.area, rel=1e-12)
    assert est.posterior is not None  # compact: the best place to look


def _never_heard():
    cols = sim_columns((19.5, 19.5), seed=4, patrols=(Patrol("sq", (4.0, 4.0), 0.0, 2.0),))
    log = RssLog.from_columns(cols)
    assert not np.isfinite(log.rss).any()
    return posterior(log, WORLD)


def test_a_never_heard_emitter_has_no_compact_posterior():
    post = _never_heard()
    assert not post.heard
    assert not post.compact
    assert post.summary() is None


def test_a_never_heard_emitter_has_a_region_covering_the_free_map():
    post = _never_heard()
    assert post.region_area_m2 == pytest.approx(WORLD.free.area, rel=0.01)
    assert post.holds(19.5, 19.5)


# --- the directional residual check ----------------------------------------------------

# Without a seed: the first grid and its local climbs must find the sharp mode alone.
def test_a_noise_free_directional_log_inside_T_gets_a_small_region():
    world = map_from_polygons([[0.0, 0.0], [30.0, 0.0], [30.0, 30.0], [0.0, 30.0]])
    truth = (13.33, 13.0)
    cols = sim_columns(truth, kind="directional", noise_db=0.0, seed=2, world=world,
                       patrols=(Patrol("sq", (15.0, 15.0), 0.0, 8.0),))
    post = posterior(RssLog.from_columns(cols), world)
    assert math.hypot(post.x - truth[0], post.y - truth[1]) < 0.1
    assert post.shadowing_db < 1.0
    assert post.region_area_m2 < 0.01 * world.free.area


# --- calibration -----------------------------------------------------------------------

@pytest.mark.slow
def test_the_region_holds_the_truth_in_most_small_omni_trials():
    # 40 emitters uniform over the hall, σ = 0.5 dB: a calibrated region holds about 38;
    # 30 is a loose bound that an overconfident or displaced region fails.
    rng = np.random.default_rng(1000)
    held = 0
    for seed in range(40):
        truth = tuple(rng.uniform(1.0, 19.0, 2))
        while not WORLD.free.contains(shapely.Point(truth)):
            truth = tuple(rng.uniform(1.0, 19.0, 2))
        post = posterior(RssLog.from_columns(sim_columns(truth, seed=seed)), WORLD)
        held += post.holds(*truth)
    assert held >= 30
