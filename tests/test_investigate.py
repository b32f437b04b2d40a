"""Investigation plans (``plan-routes --investigate``): the line model against the exact
observation polygons, the objective's invariants, the estimate file's errors, and a plan
whose T covers a region the starting plan missed."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from geometries import SWARMS
from geometry import Patrol, Sensing, coverage, load_map, map_from_polygons
from geometry.maps import PAPER_MAP
from geometry.observations import observations
from geometry.planfile import load_plan
from geometry.shapes import patrol_vertices
from objectives.investigation import InvestigationObjective, line_information, precision
from planner.cli import main
from planner.design import DesignOptions
from planner.investigate import design_investigation, load_target, target_from_estimate

OMNI = Sensing.default("omni")
DIRECTIONAL = Sensing.default("directional")
# A region in the east room of the paper map, far from the starting patrols below.
REGION = {"type": "Polygon",
          "coordinates": [[[28.0, -2.0], [32.0, -2.0], [32.0, 2.0], [28.0, 2.0], [28.0, -2.0]]]}
START = [Patrol("sq", (-2.0, 2.0), 0.3, 5.0), Patrol("sq", (6.0, 2.0), 0.1, 5.0)]


def _vertices(patrols: list[Patrol]) -> list[np.ndarray]:
    return [p.waypoints[None] for p in patrols]


# --------------------------------------------------------------------------- the line model


@pytest.mark.parametrize("name", sorted(SWARMS))
def test_lines_counted_where_the_observation_polygons_hold_the_point(name):
    """Each line the model counts through p comes from an observation whose exact polygon
    holds p: J's trace equals Σ 1/σ² over the polygons that contain p, point by point,
    away from the polygons' boundaries (the arcs are polygonised inside the true circle)."""
    patrols, sensing = SWARMS[name]
    obs = observations(patrols, sensing, arc_step=math.radians(0.5))
    bounds = shapely.union_all(obs.polygons).bounds
    rng = np.random.default_rng(7)
    pts = rng.uniform(bounds[:2], bounds[2:], size=(400, 2))
    near_edge = np.zeros(len(pts), dtype=bool)
    for poly in obs.polygons:
        near_edge |= shapely.distance(poly.exterior, shapely.points(pts)) < 1e-2 * sensing.range_m
    pts = pts[~near_edge]
    J = line_information(_vertices(patrols), [p.shape for p in patrols], sensing, pts)[0]
    inside = np.stack([shapely.contains_xy(poly, pts[:, 0], pts[:, 1]) for poly in obs.polygons])
    has_line = J[:, 0] + J[:, 2] > 0
    assert len(pts) > 100
    np.testing.assert_array_equal(has_line, inside.any(axis=0))
    # Independent lines through p (two polygons of different fixed directions, or any turn
    # pair) are exactly what a positive det J needs; det > 0 implies two lines or more.
    det = J[:, 0] * J[:, 2] - J[:, 1] ** 2
    assert np.all(inside.sum(axis=0)[det > 1e-9 * (J[:, 0] + J[:, 2]) ** 2] >= 2)


def test_a_square_around_the_point_gives_isotropic_information():
    v = patrol_vertices(4, np.zeros((1, 2)), 0.0, 4.0)
    J = line_information([v], ["sq"], OMNI, np.zeros((1, 2)))[0, 0]
    assert abs(J[0] - J[2]) <= 1e-9 * J[0] and abs(J[1]) <= 1e-9 * J[0]
    q = precision(J[None], 0.5)[0]
    # Two perpendicular pairs of lines of equal σ: tr J⁻¹ = 2 / (J_xx), q = 1 / (1 + tr / r0²).
    assert abs(q - 1.0 / (1.0 + (2.0 / J[0]) / 0.25)) <= 1e-12


def test_parallel_lines_only_give_no_precision():
    # One omni edge's strip: every line through p is perpendicular to the same edge.
    v = patrol_vertices(4, np.zeros((1, 2)), 0.0, 2.0)
    p = np.array([[0.0, 5.0]])  # above the square: only the top and bottom edges see it
    J = line_information([v], ["sq"], OMNI, p)[0, 0]
    assert J[0] + J[2] > 0
    assert precision(J[None], 0.5)[0] <= 1e-12


@settings(max_examples=25, deadline=None)
@given(dx=st.floats(-50, 50), dy=st.floats(-50, 50), turn=st.floats(0, 2 * math.pi),
       antenna=st.sampled_from(["omni", "directional"]))
def test_information_is_invariant_under_rigid_motion(dx, dy, turn, antenna):
    sensing = OMNI if antenna == "omni" else DIRECTIONAL
    patrols = [Patrol("tri", (0.0, 0.0), 0.3, 4.0), Patrol("hex", (5.0, 1.0), 0.1, 3.0)]
    rng = np.random.default_rng(3)
    pts = rng.uniform(-6, 10, size=(60, 2))
    c, s = math.cos(turn), math.sin(turn)
    rot = np.array([[c, -s], [s, c]])
    moved = [Patrol(p.shape, tuple(rot @ np.asarray(p.centroid) + (dx, dy)), p.rotation + turn,
                    p.edge_length) for p in patrols]
    q0 = precision(line_information(_vertices(patrols), ["tri", "hex"], sensing, pts), 0.5)
    q1 = precision(line_information(_vertices(moved), ["tri", "hex"], sensing,
                                    pts @ rot.T + (dx, dy)), 0.5)
    # Points on an observation's boundary may flip; there are none at these draws' measure.
    assert np.mean(np.abs(q0 - q1) <= 1e-6) >= 0.95


# --------------------------------------------------------------------------- the objective


def test_population_equals_one_by_one():
    world = load_map(PAPER_MAP)
    target = target_from_estimate({"success": False, "region": REGION}, world, n_points=32)
    obj = InvestigationObjective(world, ("tri", "sq"), OMNI, target.points, target.weights,
                                 separation=1.0)
    rng = np.random.default_rng(0)
    lo, hi = np.array(obj.bounds).T
    x = lo[:, None] + rng.random((obj.dimension, 12)) * (hi - lo)[:, None]
    together = obj(x)
    alone = np.array([obj(x[:, k]) for k in range(x.shape[1])])
    np.testing.assert_allclose(together, alone, rtol=0, atol=1e-12)
    scores = obj.scores(x)
    np.testing.assert_allclose([s.f for s in scores], together, rtol=0, atol=1e-12)
    assert all(0.0 <= s.score <= 1.0 and 0.0 <= s.covered <= 1.0 for s in scores)


def test_a_fix_weights_points_by_its_density():
    world = load_map(PAPER_MAP)
    est = {"success": True, "x": 30.0, "y": 0.0, "covariance": [[1.0, 0.0], [0.0, 0.25]],
           "region": None}
    t = target_from_estimate(est, world, n_points=200)
    assert t.fix == (30.0, 0.0)
    d2 = (t.points[:, 0] - 30.0) ** 2 + 4.0 * t.points[:, 1] ** 2
    heavy = t.weights > np.median(t.weights)
    assert d2[heavy].max() <= d2[~heavy].min() + 1e-9
    assert abs(float(t.weights.sum()) - 1.0) <= 1e-12
    # The 99 % ellipse, inside the map.
    assert t.region.within(world.free.buffer(1e-9))
    assert abs(t.region.area - math.pi * 9.21 * 0.5) <= 0.05 * t.region.area


# --------------------------------------------------------------------------- plans


def _region_share(patrols: list[Patrol], sensing: Sensing, region: shapely.Geometry) -> float:
    return coverage(patrols, sensing).joint.intersection(region).area / region.area


@pytest.mark.parametrize("sensing", [OMNI, DIRECTIONAL], ids=["omni", "directional"])
def test_region_only_estimate_gives_a_plan_covering_it_better(tmp_path, sensing):
    region = shapely.geometry.shape(REGION)
    before = _region_share(START, sensing, region)
    est = tmp_path / "estimate.json"
    est.write_text(json.dumps({"log": "first.csv", "success": False, "x": None, "y": None,
                               "region": REGION, "region_area_m2": 16.0}) + "\n")
    out = tmp_path / "inv"
    status = main(["--investigate", str(est), "--shapes", "sq,sq", "--antenna",
                   sensing.antenna, "--maxiter", "12", "--popsize", "16", "--refine", "none",
                   "--out", str(out), "--quiet"])
    assert status == 0
    plan = load_plan(out / "plan.yaml")
    after = _region_share(list(plan.patrols), sensing, region)
    assert before <= 0.05
    assert after >= before + 0.5, (before, after)
    record = yaml.safe_load((out / "plan.yaml").read_text())["investigates"]
    assert record["source"] == "estimate.json" and record["estimate"]["log"] == "first.csv"
    assert shapely.geometry.shape(record["estimate"]["region"]).symmetric_difference(
        region).area <= 1e-6


def test_same_seed_same_plan_and_refinement_never_worse():
    world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]])
    target = target_from_estimate({"success": False, "region": {
        "type": "Polygon", "coordinates": [[[12, 8], [16, 8], [16, 12], [12, 12], [12, 8]]]}},
        world, n_points=24)
    opts = DesignOptions(seed=4, maxiter=6, popsize=10, refine="casadi", refine_maxiter=5)
    a = design_investigation(world, ["tri", "sq"], OMNI, target, options=opts)
    b = design_investigation(world, ["tri", "sq"], OMNI, target, options=opts)
    assert [r.patrol for r in a.plan.robots] == [r.patrol for r in b.plan.robots]
    assert a.f_final <= a.f_search + 1e-12
    assert a.plan.investigates == b.plan.investigates
    assert a.plan.metrics.eta == 0.0


# --------------------------------------------------------------------------- bad input


def _bad(tmp_path, capsys, text: str | None, *extra: str) -> str:
    path = tmp_path / "estimate.json"
    if text is not None:
        path.write_text(text)
    out = tmp_path / "never"
    status = main(["--investigate", str(path), "--shapes", "sq", "--out", str(out), *extra])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists()
    return err


@pytest.mark.parametrize("text,words", [
    (None, "readable"),
    ("{not json", "invalid JSON"),
    ("[1, 2]", "one estimate object"),
    ('{"success": false, "region": null}', "neither"),
    ('{"success": true, "x": 1, "y": 2, "covariance": null, "region": null}', "covariance"),
    ('{"success": true, "x": 1, "y": 2, "covariance": [[1, 0], [0, -1]], "region": null}',
     "positive definite"),
    ('{"success": false, "region": {"type": "Point", "coordinates": [1, 2]}}', "Polygon"),
    ('{"success": false, "region": {"type": "Polygon", "coordinates": [[[100, 100], '
     '[101, 100], [101, 101], [100, 100]]]}}', "meets the map"),
    ('{"success": false, "region": null}\n{"success": false, "region": null}\n',
     "2 JSON lines"),
])
def test_bad_estimate_files_exit_2_with_one_line(tmp_path, capsys, text, words):
    err = _bad(tmp_path, capsys, text)
    assert "estimate.json" in err and words in err, err


def test_investigate_refuses_schedule_flags(tmp_path, capsys):
    err = _bad(tmp_path, capsys, json.dumps({"success": False, "region": REGION}),
               "--phases", "2")
    assert "--investigate" in err and "schedule" in err


def test_load_target_reads_what_localize_writes(tmp_path):
    world = load_map(PAPER_MAP)
    path = tmp_path / "e.json"
    path.write_text(json.dumps({"success": False, "region": REGION}) + "\n")
    t = load_target(path, world, n_points=50)
    assert t.fix is None and t.source == str(path)
    assert abs(t.region.area - 16.0) <= 1e-9
    assert np.all(shapely.contains_xy(t.region, t.points[:, 0], t.points[:, 1]))
