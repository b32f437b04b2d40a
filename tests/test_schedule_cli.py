"""``plan-routes`` with schedule flags: the mission exports parse back with every phase, bad
flags exit 2, a target out of reach warns; ``localize-emitter --plan`` reads version 2."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from planner.cli import main

FAST = ["--maxiter", "3", "--popsize", "8", "--refine", "none", "--quiet", "--shapes", "tri,sq"]


@pytest.fixture(scope="module")
def mission(tmp_path_factory) -> Path:
    """A two-phase, two-lap schedule on the paper map (which has a geo_origin)."""
    out = tmp_path_factory.mktemp("mission")
    assert main([*FAST, "--phases", "2", "--laps", "2", "--phase-method", "voronoi",
                 "--out", str(out)]) == 0
    return out


def test_plan_yaml_is_version_2_as_the_contract_lists(mission):
    plan = yaml.safe_load((mission / "plan.yaml").read_text())
    assert plan["version"] == 2
    assert set(plan["schedule"]) == {"method", "phases", "tau", "target_tau", "laps",
                                     "speed_m_s", "duration_s"}
    assert plan["schedule"]["phases"] == 2 and plan["schedule"]["laps"] == 2
    assert [p["index"] for p in plan["phases"]] == [0, 1]
    assert all(set(p) == {"index", "objective", "robots"} for p in plan["phases"])
    assert {(t["robot"], t["from_phase"], t["to_phase"]) for t in plan["transits"]} == \
        {("robot0", 0, 1), ("robot1", 0, 1)}


def test_waypoints_csv_has_every_phase_and_lap(mission):
    rows = list(csv.DictReader((mission / "waypoints.csv").open()))
    assert list(rows[0]) == ["robot", "phase", "lap", "leg", "seq", "x", "y", "yaw"]
    patrol = [r for r in rows if r["leg"] == "patrol"]
    assert {(r["robot"], r["phase"], r["lap"]) for r in patrol} == \
        {(f"robot{k}", str(p), str(lap)) for k in (0, 1) for p in (0, 1) for lap in (0, 1)}
    plan = yaml.safe_load((mission / "plan.yaml").read_text())
    for phase in plan["phases"]:
        for robot in phase["robots"]:
            mine = [r for r in patrol if r["robot"] == robot["id"]
                    and r["phase"] == str(phase["index"]) and r["lap"] == "0"]
            xy = np.array([[float(r["x"]), float(r["y"])] for r in mine])
            assert np.allclose(xy[:len(robot["waypoints"])], robot["waypoints"], atol=1e-6)


def test_routes_geojson_has_a_phase_property(mission):
    doc = json.loads((mission / "routes.geojson").read_text())
    routes = [f for f in doc["features"] if f["properties"]["leg"] == "patrol"]
    assert sorted((f["properties"]["robot"], f["properties"]["phase"]) for f in routes) == \
        [("robot0", 0), ("robot0", 1), ("robot1", 0), ("robot1", 1)]
    transits = [f for f in doc["features"] if f["properties"]["leg"] == "transit"]
    assert len(transits) == 2 and all(f["properties"]["to_phase"] == 1 for f in transits)


@pytest.mark.parametrize("robot", ["robot0", "robot1"])
def test_nav2_qgc_and_wpl_are_one_mission_each(mission, robot):
    rows = [r for r in csv.DictReader((mission / "waypoints.csv").open()) if r["robot"] == robot]
    nav2 = yaml.safe_load((mission / "nav2" / f"{robot}.yaml").read_text())["waypoints"]
    assert len(nav2) == len(rows)
    assert {w["phase"] for w in nav2.values()} == {0, 1}
    for w, r in zip(nav2.values(), rows):
        assert w["pose"][:2] == pytest.approx([float(r["x"]), float(r["y"])], abs=1e-6)
    qgc = json.loads((mission / "qgc" / f"{robot}.plan").read_text())
    assert len(qgc["mission"]["items"]) == len(rows)
    wpl = (mission / "qgc" / f"{robot}.waypoints").read_text().splitlines()
    assert wpl[0] == "QGC WPL 110" and len(wpl) == len(rows) + 2


def test_routes_png_is_written(mission):
    assert (mission / "routes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_single_placement_still_writes_version_1(tmp_path):
    assert main([*FAST, "--out", str(tmp_path)]) == 0
    assert yaml.safe_load((tmp_path / "plan.yaml").read_text())["version"] == 1


@pytest.mark.parametrize("args, flag", [
    (["--phases", "0"], "--phases"), (["--phases", "1.5"], "--phases"),
    (["--phases", "many"], "--phases"), (["--target-tau", "0"], "--target-tau"),
    (["--target-tau", "1.5"], "--target-tau"), (["--max-phases", "0"], "--max-phases"),
    (["--laps", "0"], "--laps"), (["--speed", "-1"], "--speed"),
])
def test_bad_schedule_flags_exit_2_with_one_line(tmp_path, capsys, args, flag):
    out = tmp_path / "out"
    assert main([*FAST, *args, "--out", str(out)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"plan-routes: error: {flag}: expected")
    assert not out.exists()


def test_a_target_out_of_reach_writes_the_best_with_a_warning(tmp_path, capsys):
    assert main([*FAST, "--phases", "auto", "--max-phases", "1", "--target-tau", "1",
                 "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("plan-routes: warning: tau_schedule")
    plan = yaml.safe_load((tmp_path / "plan.yaml").read_text())
    assert plan["schedule"]["tau"] < plan["schedule"]["target_tau"] == 1.0


def test_localize_snaps_runs_to_the_phase_they_drove():
    from localize.segments import EDGE, _Piece, _snap

    a = np.array([[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0]])
    b = a + 20.0
    nan2 = np.array([np.nan, np.nan])
    piece = _Piece(EDGE, 0, 5, b[0] + 0.05, b[1] - 0.05, np.pi / 2, nan2)
    _snap([piece], [a, b])
    assert np.allclose(piece.start, b[0], atol=1e-12) and np.allclose(piece.end, b[1], atol=1e-12)
