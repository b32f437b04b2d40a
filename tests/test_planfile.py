"""Tests of geometry.planfile: plan.yaml written by planner.plan reads back; bad files fail
with one line naming the file and the field."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from geometry import GeoOrigin, Patrol, Sensing, map_from_polygons
from geometry.errors import InputError, MapError, ShapeError
from geometry.planfile import PlanFile, load_plan
from objectives import metrics
from planner.plan import Plan, plan_to_dict, write_plan

WEIGHTS = (1.0, 1.0, 1.0, 1.0)
FILE_TOL = 1e-5  # the writer rounds to 1e-6


def make_plan(antenna: str, patrols: list[Patrol]) -> Plan:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]],
                              [[[18, 2], [22, 2], [22, 6], [18, 6]]],
                              geo_origin=GeoOrigin(lat=48.1, lon=11.5, alt=520.0, yaw_deg=10.0),
                              source="test-map")
    s = Sensing.default(antenna)
    return Plan.from_patrols(world, s, WEIGHTS, metrics(patrols, world, s, WEIGHTS), patrols,
                             seed=7)


@pytest.fixture(scope="module")
def omni_plan() -> Plan:
    return make_plan("omni", [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0),
                              Patrol("hex", (10, 22), 0.5, 4.0)])


@pytest.fixture(scope="module")
def dir_plan() -> Plan:
    # rotation 3.0 rad is outside [0, 2π/3): the file folds it, its waypoints do not.
    return make_plan("directional", [Patrol("tri", (10, 12), 3.0, 7.0),
                                     Patrol("sq", (30, 15), 0.1, 5.0)])


def check_round_trip(plan: Plan, loaded: PlanFile, path: Path) -> None:
    assert loaded.source == str(path)
    assert loaded.world.source == str(path)
    assert loaded.world.boundary.equals_exact(plan.world.boundary, FILE_TOL)
    assert len(loaded.world.obstacles) == len(plan.world.obstacles)
    for a, b in zip(loaded.world.obstacles, plan.world.obstacles):
        assert a.equals_exact(b, FILE_TOL)
    assert loaded.world.area == pytest.approx(plan.world.area, abs=1e-4)
    go, want = loaded.world.geo_origin, plan.world.geo_origin
    assert go is not None and want is not None
    for name in ("lat", "lon", "alt", "yaw_deg"):
        assert getattr(go, name) == pytest.approx(getattr(want, name), abs=1e-9)
    s, w = loaded.sensing, plan.sensing
    assert s.antenna == w.antenna
    assert s.gain_dbi == pytest.approx(w.gain_dbi, abs=1e-6)
    assert s.range_m == pytest.approx(w.range_m, abs=1e-6)
    assert s.threshold_dbm == pytest.approx(w.threshold_dbm, abs=1e-6)
    assert s.theta_min == pytest.approx(w.theta_min, abs=1e-7)
    assert loaded.robot_ids == tuple(r.id for r in plan.robots)
    assert len(loaded.patrols) == len(plan.robots)
    for p, r in zip(loaded.patrols, plan.robots):
        q = r.patrol
        assert p.shape == q.shape
        assert p.centroid == pytest.approx(q.centroid, abs=FILE_TOL)
        assert p.edge_length == pytest.approx(q.edge_length, abs=FILE_TOL)
        period = 2 * math.pi / q.n
        d = (p.rotation - q.rotation) % period
        assert min(d, period - d) == pytest.approx(0.0, abs=1e-7)
        # Same vertices in the same order: vertex 0 is where the robot starts.
        np.testing.assert_allclose(p.waypoints, q.waypoints, rtol=0, atol=FILE_TOL)
        np.testing.assert_allclose(p.headings, q.headings, rtol=0, atol=1e-5)
    for off, r in zip(loaded.antenna_offsets, plan.robots):
        np.testing.assert_allclose(off, r.antenna_offsets, rtol=0, atol=1e-7)


@pytest.mark.parametrize("which", ["omni", "directional"])
def test_round_trip(which, omni_plan, dir_plan, tmp_path) -> None:
    plan = omni_plan if which == "omni" else dir_plan
    path = write_plan(plan, tmp_path / "plan.yaml")
    loaded = load_plan(path)
    check_round_trip(plan, loaded, path)
    if which == "directional":
        assert loaded.antenna_offsets[0] == pytest.approx((math.radians(30), -math.radians(30)),
                                                          abs=1e-7)
        assert loaded.antenna_offsets[1] == pytest.approx((math.radians(45), -math.radians(45)),
                                                          abs=1e-7)
    else:
        assert all(off == (0.0,) for off in loaded.antenna_offsets)


def test_optional_theta_min_and_extra_keys(omni_plan, tmp_path) -> None:
    data = plan_to_dict(omni_plan)
    del data["sensing"]["theta_min_deg"]
    del data["objective"], data["search"], data["generator"]
    data["future_key"] = {"anything": 1}
    path = tmp_path / "plan.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    loaded = load_plan(path)
    assert loaded.sensing.theta_min == pytest.approx(math.radians(15.0), abs=1e-12)
    assert loaded.robot_ids == ("robot0", "robot1", "robot2")


# --------------------------------------------------------------------------- bad files


def _set(data: dict, dotted: str, value) -> None:
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if value is _DELETE:
        if isinstance(node, list):
            del node[int(last)]
        else:
            del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


_DELETE = object()

# (case id, dotted path in the plan dict, new value, expected field, expected error class)
BAD_FIELDS = [
    ("wrong-version", "version", 3, "version", InputError),
    ("version-string", "version", "1", "version", InputError),
    ("no-version", "version", _DELETE, "version", InputError),
    ("no-map", "map", _DELETE, "map", InputError),
    ("short-boundary", "map.boundary", [[0, 0], [1, 1]], "map.boundary", MapError),
    ("boundary-text", "map.boundary.1.0", "forty", "map.boundary[1][0]", MapError),
    ("map-typo", "map.bondary", [[0, 0], [1, 0], [1, 1]], "map.bondary", MapError),
    ("obstacle-outside", "map.obstacles.0", [[50, 50], [60, 50], [60, 60]], "map.obstacles[0]",
     MapError),
    ("no-sensing", "sensing", _DELETE, "sensing", InputError),
    ("no-antenna", "sensing.antenna", _DELETE, "sensing.antenna", InputError),
    ("bad-antenna", "sensing.antenna", "yagi", "sensing.antenna", InputError),
    ("omni-gain", "sensing.gain_dbi", 8.0, "sensing.gain_dbi", InputError),
    ("bad-range", "sensing.sensing_range_m", -1.0, "sensing.sensing_range_m", InputError),
    ("bad-theta", "sensing.theta_min_deg", 95.0, "sensing.theta_min_deg", InputError),
    ("no-robots", "robots", [], "robots", InputError),
    ("robot-not-mapping", "robots.1", "sq", "robots[1]", InputError),
    ("no-waypoints", "robots.0.waypoints", _DELETE, "robots[0].waypoints", InputError),
    ("unknown-shape", "robots.1.shape", "pent", "robots[1].shape", ShapeError),
    ("bad-centroid", "robots.2.centroid", [1.0], "robots[2].centroid", InputError),
    ("zero-edge", "robots.0.edge_length_m", 0.0, "robots[0].edge_length_m", InputError),
    ("rotation-text", "robots.0.rotation_deg", "ten", "robots[0].rotation_deg", InputError),
    ("offsets-two-omni", "robots.0.antenna_offsets_deg", [0.0, 1.0],
     "robots[0].antenna_offsets_deg", InputError),
    ("waypoint-moved", "robots.1.waypoints.2.0", None, "robots[1].waypoints", InputError),
    ("waypoint-missing", "robots.1.waypoints.3", _DELETE, "robots[1].waypoints", InputError),
    ("waypoint-text", "robots.0.waypoints.1", ["a", 2], "robots[0].waypoints[1]", InputError),
    ("duplicate-id", "robots.2.id", "robot0", "robots[2].id", InputError),
]


@pytest.mark.parametrize("case,dotted,value,field,cls", BAD_FIELDS, ids=[c[0] for c in BAD_FIELDS])
def test_bad_field(case, dotted, value, field, cls, omni_plan, tmp_path) -> None:
    data = copy.deepcopy(plan_to_dict(omni_plan))
    if case == "waypoint-moved":
        value = data["robots"][1]["waypoints"][2][0] + 0.01  # 1 cm > the 1 mm tolerance
    _set(data, dotted, value)
    path = tmp_path / "plan.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    with pytest.raises(cls) as info:
        load_plan(path)
    exc = info.value
    msg = str(exc)
    assert "\n" not in msg
    assert exc.source == str(path) and msg.startswith(str(path))
    assert exc.field == field, msg
    assert "expected" in msg and "found" in msg


def test_waypoint_mismatch_says_how_far(omni_plan, tmp_path) -> None:
    data = plan_to_dict(omni_plan)
    data["robots"][0]["waypoints"][1][1] += 0.25
    path = tmp_path / "plan.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(InputError, match=r"robots\[0\]\.waypoints: expected .*waypoint 1 off by "
                                         r"0\.25"):
        load_plan(path)


def test_waypoint_within_tolerance_is_accepted(omni_plan, tmp_path) -> None:
    data = plan_to_dict(omni_plan)
    data["robots"][0]["waypoints"][1][1] += 5e-4
    path = tmp_path / "plan.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    loaded = load_plan(path)
    np.testing.assert_allclose(loaded.patrols[0].waypoints, omni_plan.robots[0].waypoints,
                               rtol=0, atol=FILE_TOL)


@pytest.mark.parametrize("text,expected", [
    ("", "empty file"),
    ("   \n# only a comment\n", "empty file"),
    ("- 1\n- 2\n", "a list"),
    ("version: [1\n", "valid YAML"),
    ("just text\n", "a str"),
])
def test_bad_documents(text, expected, tmp_path) -> None:
    path = tmp_path / "plan.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_plan(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(path)) and expected in msg


def test_missing_file_and_folder(tmp_path) -> None:
    with pytest.raises(InputError, match="no such file") as info:
        load_plan(tmp_path / "nope.yaml")
    assert info.value.source == str(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match="a directory"):
        load_plan(tmp_path)
