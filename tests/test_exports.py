"""Tests for planner.exports and planner.figure: every file parses back to the plan."""

from __future__ import annotations

import csv
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

import geometry.atomic
from geometry import GeoOrigin, Patrol, Sensing, coverage, load_map, map_from_polygons
from geometry.errors import InputError
from geometry.maps import geodetic_to_map
from objectives import metrics
from planner.exports import (
    NO_GEO_ORIGIN_NOTE,
    ExportReport,
    export_plan,
    write_nav2_waypoints,
    write_qgc_plan,
    write_qgc_wpl,
    write_routes_geojson,
    write_routes_geojson_wgs84,
    write_waypoints_csv,
    yaw_to_quaternion_wxyz,
)
from planner.figure import draw_plan
from planner.plan import Plan

ROOT = Path(__file__).resolve().parents[1]
WEIGHTS = (1.0, 1.0, 1.0, 1.0)
CM = 0.01  # round-trip tolerance through WGS 84, metres
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def make_plan(world, patrols) -> Plan:
    s = Sensing.default("omni")
    return Plan.from_patrols(world, s, WEIGHTS, metrics(patrols, world, s, WEIGHTS), patrols, seed=3)


@pytest.fixture(scope="module")
def paper_plan() -> Plan:
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    assert world.geo_origin is not None
    return make_plan(world, [Patrol("tri", (0, 2), 0.2, 7.5), Patrol("sq", (26, 0), 0.3, 14)])


@pytest.fixture(scope="module")
def turned_plan() -> Plan:
    """A map frame turned 30° from east and placed in the southern/western hemispheres."""
    origin = GeoOrigin(lat=-33.8568, lon=151.2153, alt=25.0, yaw_deg=30.0)
    world = map_from_polygons([[-20, -20], [60, -20], [60, 40], [-20, 40]], geo_origin=origin,
                              source="turned")
    return make_plan(world, [Patrol("hex", (10, 10), 0.4, 6.0), Patrol("tri", (40, 5), 1.0, 8.0),
                             Patrol("sq", (30, 25), 0.1, 9.0)])


@pytest.fixture(scope="module")
def local_plan() -> Plan:
    """A map without geo_origin, with an obstacle."""
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]],
                              [[[18, 12], [22, 12], [22, 16], [18, 16]]], source="local")
    assert world.geo_origin is None
    return make_plan(world, [Patrol("sq", (10, 10), 0.0, 6.0), Patrol("hex", (30, 18), 0.3, 5.0)])


@pytest.fixture(params=["paper", "turned"])
def geo_plan(request, paper_plan, turned_plan) -> Plan:
    return {"paper": paper_plan, "turned": turned_plan}[request.param]


def angle_diff(a: float, b: float) -> float:
    """|a - b| wrapped to [0, π]."""
    d = (float(a) - float(b) + math.pi) % (2 * math.pi) - math.pi
    return abs(d)


def edge_headings(w: np.ndarray) -> np.ndarray:
    """Heading from each waypoint to the next (closing edge included), computed here."""
    d = np.roll(w, -1, axis=0) - w
    return np.arctan2(d[:, 1], d[:, 0])


def back_to_map(lat, lon, origin: GeoOrigin) -> np.ndarray:
    return geodetic_to_map(np.asarray(lat, float), np.asarray(lon, float), origin.alt, origin)


def leftovers(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*") if p.name.endswith(".part"))


# --------------------------------------------------------------------------- CSV


def test_csv_round_trip(geo_plan: Plan, tmp_path: Path) -> None:
    path = write_waypoints_csv(geo_plan, tmp_path / "waypoints.csv")
    raw = path.read_bytes()
    assert b"\r" not in raw and raw.endswith(b"\n")
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["robot", "seq", "x", "y", "yaw"]
    body = rows[1:]
    assert len(body) == sum(len(r.waypoints) for r in geo_plan.robots)
    assert all(len(row) == 5 for row in body)
    k = 0
    for robot in geo_plan.robots:
        w = robot.waypoints
        heading = edge_headings(w)
        for seq in range(len(w)):
            rid, s, x, y, yaw = body[k]
            k += 1
            assert rid == robot.id and int(s) == seq
            assert len(x.split(".")[1]) == 6  # fixed %.6f formatting
            assert abs(float(x) - w[seq, 0]) <= 1e-6 and abs(float(y) - w[seq, 1]) <= 1e-6
            assert angle_diff(float(yaw), robot.yaws[seq]) <= 1e-6
            assert angle_diff(float(yaw), heading[seq]) <= 1e-6


# --------------------------------------------------------------------------- Nav2


def test_quaternion_about_z() -> None:
    for yaw in (0.0, 0.5, -2.0, math.pi, -math.pi / 2):
        w, x, y, z = yaw_to_quaternion_wxyz(yaw)
        assert abs(w * w + x * x + y * y + z * z - 1.0) <= 1e-12
        assert x == 0.0 and y == 0.0
        assert angle_diff(2.0 * math.atan2(z, w), yaw) <= 1e-12
    assert yaw_to_quaternion_wxyz(0.0) == (1.0, 0.0, 0.0, 0.0)  # w first


def test_nav2_waypoints_round_trip(geo_plan: Plan, tmp_path: Path) -> None:
    for robot in geo_plan.robots:
        path = write_nav2_waypoints(robot, tmp_path / f"{robot.id}.yaml", z=0.25)
        doc = yaml.safe_load(path.read_text())
        assert list(doc) == ["waypoints"]
        entries = doc["waypoints"]
        n = len(robot.waypoints)
        # One entry per waypoint, in traversal order, no closing repeat.
        assert list(entries) == [f"waypoint{k}" for k in range(n)]
        heading = edge_headings(robot.waypoints)
        for k, name in enumerate(entries):
            entry = entries[name]
            assert set(entry) == {"pose", "orientation"}
            px, py, pz = entry["pose"]
            assert abs(px - robot.waypoints[k, 0]) <= 1e-9
            assert abs(py - robot.waypoints[k, 1]) <= 1e-9
            assert abs(pz - 0.25) <= 1e-12
            # Nav2's panel reads orientation as [w, x, y, z].
            qw, qx, qy, qz = entry["orientation"]
            assert abs(qx) <= 1e-12 and abs(qy) <= 1e-12
            assert abs(math.hypot(qw, qz) - 1.0) <= 1e-9
            yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            assert angle_diff(yaw, heading[k]) <= 1e-9


def test_nav2_order_is_not_xyzw(paper_plan: Plan, tmp_path: Path) -> None:
    """A yaw of 0.2 rad must give w ≈ 0.995 first; an [x, y, z, w] file would start with 0."""
    robot = paper_plan.robots[0]
    assert abs(robot.yaws[0] - 0.2) <= 1e-12
    doc = yaml.safe_load(write_nav2_waypoints(robot, tmp_path / "r.yaml").read_text())
    q = doc["waypoints"]["waypoint0"]["orientation"]
    assert abs(q[0] - math.cos(0.1)) <= 1e-12 and abs(q[3] - math.sin(0.1)) <= 1e-12


# --------------------------------------------------------------------------- QGroundControl


@pytest.mark.parametrize("firmware, code", [("px4", 12), ("ardupilot", 3)])
def test_qgc_plan_round_trip(geo_plan: Plan, tmp_path: Path, firmware: str, code: int) -> None:
    origin = geo_plan.world.geo_origin
    for robot in geo_plan.robots:
        path = write_qgc_plan(robot, origin, tmp_path / f"{robot.id}.plan", altitude=1.5,
                              firmware=firmware)
        doc = json.loads(path.read_text())
        assert doc["fileType"] == "Plan" and doc["version"] == 1
        assert doc["groundStation"] == "QGroundControl"
        assert doc["geoFence"] == {"circles": [], "polygons": [], "version": 2}
        assert doc["rallyPoints"] == {"points": [], "version": 2}
        mission = doc["mission"]
        assert mission["version"] == 2
        assert mission["firmwareType"] == code
        assert mission["vehicleType"] == 10
        assert mission["cruiseSpeed"] > 0 and mission["hoverSpeed"] > 0
        n = len(robot.waypoints)
        items = mission["items"]
        assert len(items) == n + 1  # the loop is closed by a return to waypoint 0
        assert [it["doJumpId"] for it in items] == list(range(1, n + 2))
        for k, it in enumerate(items):
            assert it["type"] == "SimpleItem"
            assert it["command"] == 16 and it["frame"] == 3
            assert it["autoContinue"] is True
            assert it["AltitudeMode"] == 1 and it["AMSLAltAboveTerrain"] is None
            assert abs(it["Altitude"] - 1.5) <= 1e-12
            params = it["params"]
            assert len(params) == 7 and params[:3] == [0, 0, 0] and params[3] is None
            lat, lon, alt = params[4:7]
            assert abs(alt - 1.5) <= 1e-12
            xy = back_to_map(lat, lon, origin)
            assert np.linalg.norm(xy - robot.waypoints[k % n]) <= CM
        hlat, hlon, halt = mission["plannedHomePosition"]
        assert np.linalg.norm(back_to_map(hlat, hlon, origin) - robot.waypoints[0]) <= CM
        assert abs(halt - origin.alt) <= 1e-9


def test_qgc_plan_rejects_unknown_firmware(paper_plan: Plan, tmp_path: Path) -> None:
    with pytest.raises(InputError):
        write_qgc_plan(paper_plan.robots[0], paper_plan.world.geo_origin, tmp_path / "x.plan",
                       firmware="betaflight")  # type: ignore[arg-type]
    assert not (tmp_path / "x.plan").exists()


def test_qgc_wpl_round_trip(geo_plan: Plan, tmp_path: Path) -> None:
    origin = geo_plan.world.geo_origin
    for robot in geo_plan.robots:
        path = write_qgc_wpl(robot, origin, tmp_path / f"{robot.id}.waypoints", altitude=2.0)
        raw = path.read_bytes()
        assert b"\r" not in raw
        lines = raw.decode().splitlines()
        assert lines[0] == "QGC WPL 110"
        rows = [line.split("\t") for line in lines[1:]]
        n = len(robot.waypoints)
        assert len(rows) == n + 2  # home, n waypoints, return to waypoint 0
        assert all(len(r) == 12 for r in rows)
        assert [int(r[0]) for r in rows] == list(range(n + 2))
        home = rows[0]
        assert int(home[1]) == 1 and int(home[2]) == 0 and int(home[3]) == 16
        assert abs(float(home[10]) - origin.alt) <= 1e-6
        assert np.linalg.norm(back_to_map(float(home[8]), float(home[9]), origin)
                              - robot.waypoints[0]) <= CM
        for k, r in enumerate(rows[1:]):
            assert int(r[1]) == 0 and int(r[2]) == 3 and int(r[3]) == 16 and int(r[11]) == 1
            assert len(r[8].split(".")[1]) == 8 and len(r[9].split(".")[1]) == 8
            assert abs(float(r[10]) - 2.0) <= 1e-6
            xy = back_to_map(float(r[8]), float(r[9]), origin)
            assert np.linalg.norm(xy - robot.waypoints[k % n]) <= CM


# --------------------------------------------------------------------------- GeoJSON


def test_geojson_map_frame(geo_plan: Plan, tmp_path: Path) -> None:
    doc = json.loads(write_routes_geojson(geo_plan, tmp_path / "routes.geojson").read_text())
    assert doc["type"] == "FeatureCollection"
    assert doc["crs_note"] == "map frame (REP 103), metres; not WGS 84"
    assert len(doc["features"]) == len(geo_plan.robots)
    for robot, feat in zip(geo_plan.robots, doc["features"]):
        p = feat["properties"]
        assert p["robot"] == robot.id and p["shape"] == robot.patrol.shape
        assert p["frame"] == "map"
        assert abs(p["edge_length_m"] - robot.patrol.edge_length) <= 1e-6
        period = 360.0 / robot.patrol.n
        assert angle_diff(math.radians(p["rotation_deg"] % period),
                          math.radians(math.degrees(robot.patrol.rotation) % period)) <= 1e-6
        assert feat["geometry"]["type"] == "LineString"
        coords = np.asarray(feat["geometry"]["coordinates"], float)
        n = len(robot.waypoints)
        assert coords.shape == (n + 1, 2)
        assert np.array_equal(coords[0], coords[-1])  # closed ring
        assert np.max(np.abs(coords[:-1] - robot.waypoints)) <= 1e-9


def test_geojson_wgs84_round_trip(geo_plan: Plan, tmp_path: Path) -> None:
    origin = geo_plan.world.geo_origin
    doc = json.loads(write_routes_geojson_wgs84(geo_plan, tmp_path / "r.geojson").read_text())
    assert doc["type"] == "FeatureCollection"
    assert len(doc["features"]) == len(geo_plan.robots)
    for robot, feat in zip(geo_plan.robots, doc["features"]):
        assert feat["properties"]["robot"] == robot.id
        assert feat["geometry"]["type"] == "LineString"
        coords = np.asarray(feat["geometry"]["coordinates"], float)
        n = len(robot.waypoints)
        assert coords.shape == (n + 1, 2)
        assert np.array_equal(coords[0], coords[-1])
        # [lon, lat] order (RFC 7946): the first number is near the origin's longitude.
        assert np.all(np.abs(coords[:, 0] - origin.lon) < 0.01)
        assert np.all(np.abs(coords[:, 1] - origin.lat) < 0.01)
        xy = back_to_map(coords[:, 1], coords[:, 0], origin)
        assert np.max(np.linalg.norm(xy[:-1] - robot.waypoints, axis=1)) <= CM


def test_geojson_wgs84_needs_geo_origin(local_plan: Plan, tmp_path: Path) -> None:
    with pytest.raises(InputError) as info:
        write_routes_geojson_wgs84(local_plan, tmp_path / "r.geojson")
    assert info.value.source == "map" and info.value.field == "geo_origin"
    assert not (tmp_path / "r.geojson").exists()


# --------------------------------------------------------------------------- export_plan


def test_export_plan_with_geo_origin(paper_plan: Plan, tmp_path: Path) -> None:
    report = export_plan(paper_plan, tmp_path / "out")
    assert isinstance(report, ExportReport)
    out = tmp_path / "out"
    expected = [out / "waypoints.csv", out / "routes.geojson", out / "routes.wgs84.geojson"]
    expected += [out / "nav2" / f"{r.id}.yaml" for r in paper_plan.robots]
    for r in paper_plan.robots:
        expected += [out / "qgc" / f"{r.id}.plan", out / "qgc" / f"{r.id}.waypoints"]
    assert list(report.files) == expected
    assert report.notes == ()
    assert all(p.is_file() and p.stat().st_size > 0 for p in expected)
    assert sorted(p for p in out.rglob("*") if p.is_file()) == sorted(expected)
    assert not (out / "plan.yaml").exists() and not (out / "routes.png").exists()
    with pytest.raises(Exception):  # frozen
        report.notes = ("x",)  # type: ignore[misc]


def test_export_plan_without_geo_origin(local_plan: Plan, tmp_path: Path) -> None:
    out = tmp_path / "out"
    report = export_plan(local_plan, out)
    # The note names every file skipped, routes.wgs84.geojson too.
    assert report.notes[0].startswith(NO_GEO_ORIGIN_NOTE)
    assert report.notes == ("no geo_origin in the map, so the GPS exports were skipped: "
                            "routes.wgs84.geojson, qgc/robot0.plan, qgc/robot0.waypoints, "
                            "qgc/robot1.plan, qgc/robot1.waypoints",)
    assert report.skipped == (out / "routes.wgs84.geojson", out / "qgc" / "robot0.plan",
                              out / "qgc" / "robot0.waypoints", out / "qgc" / "robot1.plan",
                              out / "qgc" / "robot1.waypoints")
    assert not (out / "qgc").exists()
    assert not (out / "routes.wgs84.geojson").exists()
    expected = [out / "waypoints.csv", out / "routes.geojson"]
    expected += [out / "nav2" / f"{r.id}.yaml" for r in local_plan.robots]
    assert list(report.files) == expected
    assert all(p.is_file() for p in expected)
    assert sorted(p for p in out.rglob("*") if p.is_file()) == sorted(expected)


# --------------------------------------------------------------------------- atomicity


def _fail_replace(monkeypatch, after: int = 0) -> list[int]:
    """Make ``os.replace`` in geometry.atomic raise after ``after`` successful calls."""
    calls = [0]
    real = os.replace

    def replace(src, dst):
        calls[0] += 1
        if calls[0] > after:
            raise OSError(28, "No space left on device (simulated)")
        return real(src, dst)

    monkeypatch.setattr(geometry.atomic.os, "replace", replace)
    return calls


@pytest.mark.parametrize("writer", ["csv", "geojson", "wgs84", "nav2", "qgc_plan", "wpl"])
def test_failed_write_leaves_nothing(paper_plan: Plan, tmp_path: Path, monkeypatch,
                                     writer: str) -> None:
    robot, origin = paper_plan.robots[0], paper_plan.world.geo_origin
    target = tmp_path / "sub" / "target.out"
    call = {
        "csv": lambda: write_waypoints_csv(paper_plan, target),
        "geojson": lambda: write_routes_geojson(paper_plan, target),
        "wgs84": lambda: write_routes_geojson_wgs84(paper_plan, target),
        "nav2": lambda: write_nav2_waypoints(robot, target),
        "qgc_plan": lambda: write_qgc_plan(robot, origin, target),
        "wpl": lambda: write_qgc_wpl(robot, origin, target),
    }[writer]
    calls = _fail_replace(monkeypatch)
    with pytest.raises(OSError):
        call()
    assert calls[0] == 1  # the writer did go through geometry.atomic
    assert not target.exists()
    assert leftovers(tmp_path) == []
    assert list(target.parent.iterdir()) == []


def test_failed_rewrite_keeps_old_file(paper_plan: Plan, turned_plan: Plan, tmp_path: Path,
                                       monkeypatch) -> None:
    target = tmp_path / "waypoints.csv"
    write_waypoints_csv(paper_plan, target)
    before = target.read_bytes()

    def boom(fd):
        raise OSError(5, "I/O error (simulated)")

    monkeypatch.setattr(geometry.atomic.os, "fsync", boom)  # fails after the data is written
    with pytest.raises(OSError):
        write_waypoints_csv(turned_plan, target)
    assert target.read_bytes() == before
    assert leftovers(tmp_path) == []


def test_export_plan_failing_midway(paper_plan: Plan, tmp_path: Path, monkeypatch) -> None:
    out = tmp_path / "out"
    _fail_replace(monkeypatch, after=3)
    with pytest.raises(OSError):
        export_plan(paper_plan, out)
    done = [out / "waypoints.csv", out / "routes.geojson", out / "routes.wgs84.geojson"]
    assert all(p.is_file() for p in done)
    json.loads(done[2].read_text())  # whole files only
    assert not (out / "nav2" / f"{paper_plan.robots[0].id}.yaml").exists()
    assert not (out / "qgc").exists()
    assert leftovers(tmp_path) == []


# --------------------------------------------------------------------------- figure


def _pyplot_figures() -> list[int]:
    plt = sys.modules.get("matplotlib.pyplot")
    return list(plt.get_fignums()) if plt is not None else []


@pytest.mark.parametrize("which", ["paper", "local"])
def test_draw_plan_png(paper_plan: Plan, local_plan: Plan, tmp_path: Path, which: str) -> None:
    plan = {"paper": paper_plan, "local": local_plan}[which]
    before = _pyplot_figures()
    path = draw_plan(plan, tmp_path / "routes.png")
    assert path == tmp_path / "routes.png" and path.is_file()
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 20_000
    with Image.open(path) as im:
        assert im.format == "PNG" and im.width >= 600 and im.height >= 400
        # Not a blank canvas: many distinct colours are drawn.
        assert len(im.convert("RGB").getcolors(maxcolors=1 << 20) or []) > 50
    assert _pyplot_figures() == before
    assert leftovers(tmp_path) == []


def test_draw_plan_given_coverage_and_atomic(paper_plan: Plan, tmp_path: Path,
                                             monkeypatch) -> None:
    cov = coverage([r.patrol for r in paper_plan.robots], paper_plan.sensing)
    path = draw_plan(paper_plan, tmp_path / "a.png", coverage=cov)
    assert path.read_bytes()[:8] == PNG_MAGIC
    _fail_replace(monkeypatch)
    with pytest.raises(OSError):
        draw_plan(paper_plan, tmp_path / "b.png", coverage=cov)
    assert not (tmp_path / "b.png").exists()
    assert leftovers(tmp_path) == []


def test_atomic_files_get_the_ordinary_mode(tmp_path):
    import os
    import stat

    from geometry.atomic import atomic_write_text

    mask = os.umask(0o022)
    try:
        path = atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
