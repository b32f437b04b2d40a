"""Exact clearance from walls and separation between robots (issue 13, item 3).

η calls a swarm feasible only when every route keeps the clearance from ∂M as a distance
and the routes of different robots keep the separation; the fast evaluator agrees, the
refinement and the design keep it, and ``plan-routes`` exposes it as flags.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from geometry import Patrol, Sensing, load_map, map_from_polygons
from objectives import ETA_CONSTANT, PatrolObjective, route_distances, route_penalty
from objectives.fast import FastEvaluator
from planner import DesignOptions, design
from planner.cli import main
from planner.refine import refine_casadi

PAPER = load_map(Path(__file__).resolve().parents[1] / "examples" / "maps" / "paper.yaml")
OMNI = Sensing.default("omni")
WEIGHTS = (2.0, 1.0, 1.0, 0.25)
QUICK_SHAPES = ("tri", "tri", "sq", "hex")
TOL = 1e-9


# ----------------------------------------------------------------------- the rule itself

@st.composite
def worlds_and_swarms(draw):
    """A 30 m x 20 m room with up to three box obstacles, and two or three small patrols
    placed near one another, so that walls and neighbours are often within reach."""
    obstacles = []
    for _ in range(draw(st.integers(0, 3))):
        x = draw(st.floats(2.0, 24.0))
        y = draw(st.floats(2.0, 14.0))
        w = draw(st.floats(0.5, 4.0))
        h = draw(st.floats(0.5, 4.0))
        obstacles.append([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
    try:
        world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]], obstacles)
    except ValueError:          # overlapping obstacles: one box only
        world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]], obstacles[:1])
    cx = draw(st.floats(3.0, 27.0))
    cy = draw(st.floats(3.0, 17.0))
    patrols = []
    for _ in range(draw(st.integers(2, 3))):
        shape = draw(st.sampled_from(["tri", "sq", "hex"]))
        patrols.append(Patrol(shape, (cx + draw(st.floats(-6.0, 6.0)),
                                      cy + draw(st.floats(-6.0, 6.0))),
                              draw(st.floats(0.0, 2 * math.pi)), draw(st.floats(1.0, 4.0))))
    clearance = draw(st.sampled_from([0.3, 0.5, 0.8]))
    return world, patrols, clearance


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(worlds_and_swarms())
def test_feasible_means_the_distances_hold(case):
    # Must show: whatever η calls feasible keeps the clearance from the walls and
    # 2 x clearance between robots; the fast evaluator says the same.
    world, patrols, c = case
    free = world.free
    eta = route_penalty(patrols, free, c, separation=2 * c)
    d = route_distances(patrols, free)
    if eta == 0.0:
        assert bool(np.all(d.inside))
        assert d.min_wall >= c - TOL
        assert d.min_between >= 2 * c - TOL
    else:
        assert eta > ETA_CONSTANT
        assert d.min_wall < c or d.min_between < 2 * c
    obj = PatrolObjective(world, tuple(p.shape for p in patrols), OMNI, WEIGHTS, c, 2 * c)
    x = obj.encode(patrols)
    fast = FastEvaluator(obj).metrics(x[:, None])["eta"][0]
    assert fast == pytest.approx(eta, abs=1e-7)


@settings(max_examples=60, deadline=None)
@given(worlds_and_swarms())
def test_allow_crossing_checks_the_map_only(case):
    world, patrols, c = case
    free = world.free
    eta = route_penalty(patrols, free, c, separation=0.0)
    d = route_distances(patrols, free)
    assert (eta == 0.0) == bool(np.all(d.inside) and d.min_wall >= c)


def _vertex_east_triangle(gap: float) -> tuple[Patrol, shapely.Geometry]:
    """A triangle with one vertex pointing east, ``gap`` from the wall at x = 10."""
    p = Patrol("tri", (0.0, 0.0), math.pi / 2, 4.0)
    east = float(p.waypoints[:, 0].max())
    return Patrol("tri", (10.0 - gap - east, 0.0), math.pi / 2, 4.0), \
        shapely.box(-10.0, -10.0, 10.0, 10.0)


def test_polygonal_buffer_let_a_vertex_press_closer_and_the_exact_rule_does_not():
    # GEOS's round join at a 120° turn has five chords of 24°: straight along the
    # bisector it reaches only c·cos 12° = 0.489 m.  A vertex 0.495 m from the wall
    # passed the old test; the distance rule refuses it, and ranks it by the 5 mm.
    patrol, free = _vertex_east_triangle(0.495)
    assert shapely.distance(patrol.route, free.boundary) == pytest.approx(0.495, abs=1e-9)
    assert route_penalty([patrol], free, 0.5, rule="buffer") == 0.0
    eta = route_penalty([patrol], free, 0.5)
    assert eta == pytest.approx(ETA_CONSTANT + 0.005, abs=1e-6)
    ok, _ = _vertex_east_triangle(0.5 + 1e-6)
    assert route_penalty([ok], free, 0.5) == 0.0


def test_separation_ranks_by_the_shortfall_and_nested_routes_may_keep_it():
    free = shapely.box(0.0, 0.0, 40.0, 30.0)
    a = Patrol("sq", (10.0, 10.0), 0.0, 4.0)              # x in [8, 12]
    b = Patrol("sq", (15.0, 10.0), 0.0, 4.0)              # x in [13, 17]: 1 m apart
    assert route_penalty([a, b], free, 0.5, separation=1.0) == 0.0
    assert route_penalty([a, b], free, 0.5, separation=1.5) == pytest.approx(
        ETA_CONSTANT + 0.5, abs=1e-9)
    # A small square inside a big one, rings 2 m apart: robots on them never meet.
    outer = Patrol("sq", (20.0, 15.0), 0.0, 10.0)
    inner = Patrol("sq", (20.0, 15.0), 0.0, 6.0)
    assert route_penalty([outer, inner], free, 0.5, separation=1.0) == 0.0
    assert route_penalty([outer, inner], free, 0.5, separation=2.5) > ETA_CONSTANT


def test_fast_evaluator_agrees_near_the_separation():
    free_map = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    obj = PatrolObjective(free_map, ("sq", "hex"), OMNI, WEIGHTS, 0.5, 1.0)
    fast = FastEvaluator(obj)
    xs = []
    for gap in (0.5, 0.999, 1.0, 1.001, 2.0):
        xs.append([10.0, 10.0, 0.0, 4.0, 12.0 + gap + 2.0, 10.0, 0.0, 2.0])
    x = np.array(xs).T
    got = fast.metrics(x)["eta"]
    for k in range(x.shape[1]):
        assert got[k] == pytest.approx(obj.metrics(x[:, k]).eta, abs=1e-7)
    assert list(got > 0) == [True, True, False, False, False]


def test_bad_rules_are_refused():
    with pytest.raises(ValueError, match="separation"):
        PatrolObjective(PAPER, ("sq",), OMNI, WEIGHTS, 0.5, float("nan"))
    with pytest.raises(ValueError, match="separation"):
        route_penalty([Patrol("sq", (5.0, 5.0), 0.0, 2.0)], PAPER.free, 0.5, separation=-1.0)
    with pytest.raises(ValueError, match="clearance_rule"):
        PatrolObjective(PAPER, ("sq",), OMNI, WEIGHTS, 0.5, 0.0, "round")


# ----------------------------------------------------------------------- refinement, design

def test_refinement_never_ends_closer_than_the_rules():
    # Two squares in a room with an obstacle corner near them: whatever IPOPT returns,
    # the result keeps the exact distances (the start does).
    world = map_from_polygons([[0, 0], [24, 0], [24, 16], [0, 16]],
                              [[[11.0, 11.0], [13.0, 11.0], [13.0, 16.0], [11.0, 16.0]]])
    obj = PatrolObjective(world, ("sq", "sq"), OMNI, WEIGHTS, 0.5, 1.0)
    x0 = np.array([6.0, 8.0, 0.1, 5.0, 17.5, 8.0, 0.2, 5.0])
    assert obj.metrics(x0).eta == 0.0
    res = refine_casadi(obj, x0, n_points=128, max_iter=15)
    patrols = obj.decode(res.x)
    d = route_distances(patrols, world.free)
    assert obj.metrics(res.x).eta == 0.0
    assert d.min_wall >= 0.5 - TOL and d.min_between >= 1.0 - TOL
    assert res.fun <= res.fun_start


def _quick(**kw):
    return design(PAPER, QUICK_SHAPES, OMNI, WEIGHTS,
                  options=DesignOptions(seed=1, maxiter=40, popsize=16, refine="none"), **kw)


def test_design_keeps_robots_apart_by_default():
    result = _quick()
    plan = result.plan
    d = route_distances([r.patrol for r in plan.robots], PAPER.free)
    assert plan.metrics.eta == 0.0
    assert d.min_wall >= 0.5 - TOL
    assert d.min_between >= 1.0 - TOL
    assert plan.constraints == {"clearance_m": 0.5, "separation_m": 1.0,
                                "clearance_rule": "exact"}
    assert _quick().plan == plan                               # same seed, same plan


def test_paper_rule_writes_no_constraints_block():
    result = _quick(separation=0.0, clearance_rule="buffer")
    assert result.plan.constraints is None
    from planner.plan import dump_plan  # noqa: PLC0415 - only this test needs the text

    assert "constraints" not in dump_plan(result.plan)


@pytest.mark.slow
def test_quick_start_with_refinement_keeps_the_rules():
    result = design(PAPER, QUICK_SHAPES, OMNI, WEIGHTS,
                    options=DesignOptions(seed=0, maxiter=120, popsize=32,
                                          refine_points=300, refine_maxiter=20))
    d = route_distances([r.patrol for r in result.plan.robots], PAPER.free)
    assert result.plan.metrics.eta == 0.0
    assert d.min_wall >= 0.5 - TOL and d.min_between >= 1.0 - TOL


# ----------------------------------------------------------------------- plan-routes

@pytest.mark.parametrize("argv, flag", [
    (["--separation", "-1"], "--separation"),
    (["--separation", "nan"], "--separation"),
    (["--separation", "x"], "--separation"),
    (["--allow-crossing", "--separation", "1"], "--allow-crossing"),
])
def test_bad_separation_exits_2_naming_the_flag(tmp_path, capsys, argv, flag):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and flag in err[0]
    assert not out.exists()


@pytest.mark.slow
def test_allow_crossing_and_separation_reach_plan_yaml(tmp_path):
    import yaml  # noqa: PLC0415 - only this test reads the file back

    for argv, sep in ((["--allow-crossing"], 0.0), (["--separation", "1.5"], 1.5)):
        out = tmp_path / str(sep)
        assert main([*argv, "--maxiter", "3", "--popsize", "8", "--refine", "none",
                     "--shapes", "sq,hex", "--out", str(out), "--quiet"]) == 0
        data = yaml.safe_load((out / "plan.yaml").read_text())
        assert data["constraints"] == {"clearance_m": 0.5, "separation_m": sep,
                                       "clearance_rule": "exact"}
