"""The exports of a whole schedule (plan.yaml version 2): each robot's mission, phase by phase.

A robot's mission is one path (:func:`mission_path`): in phase 0 its waypoints for each lap
(every lap ends back at waypoint 0, the closing edge driven), then its transit to waypoint 0
of phase 1, the laps of phase 1, and so on.  The files (``docs/outputs.md`` describes each):

* ``waypoints.csv`` -- ``robot,phase,lap,leg,seq,x,y,yaw``, one row per mission pose;
* ``routes.geojson`` -- one closed LineString per robot and phase (``phase`` property) and
  one LineString per transit (``leg: transit``), map-frame metres;
* ``nav2/<robot>.yaml`` -- the Nav2 panel waypoint file of the whole mission, each entry
  also naming its ``phase`` and ``leg`` (the panel reads only pose and orientation);
* ``qgc/<robot>.plan`` and ``qgc/<robot>.waypoints`` -- the whole mission as one
  QGroundControl mission, with a geo_origin.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from geometry.atomic import atomic_write_text
from geometry.maps import map_to_geodetic

from .exports import (
    CRS_NOTE,
    NO_GEO_ORIGIN_NOTE,
    ExportReport,
    _check_file_stem,
    _json_text,
    _route_properties,
    qgc_plan_document,
    wpl_text,
    yaw_to_quaternion_wxyz,
)
from .schedule import Schedule

__all__ = ["MissionPath", "mission_path", "export_schedule"]

PATROL, TRANSIT = "patrol", "transit"


@dataclass(frozen=True)
class MissionPath:
    """One robot's whole mission as poses: where, heading, and which phase, lap and leg.

    ``lap`` is -1 on a transit; a transit pose carries the phase it leaves.
    """

    robot: str
    xy: np.ndarray
    yaw: np.ndarray
    phase: np.ndarray
    lap: np.ndarray
    leg: tuple[str, ...]


def mission_path(schedule: Schedule, robot: int) -> MissionPath:
    """The mission of robot number ``robot`` (its index in every phase's robots)."""
    pts: list[np.ndarray] = []
    phase: list[int] = []
    lap: list[int] = []
    leg: list[str] = []
    transits = {(t.robot, t.from_phase): t for t in schedule.transits}
    rid = schedule.phases[0].robots[robot].id
    for k, plan in enumerate(schedule.phases):
        w = np.asarray(plan.robots[robot].waypoints, dtype=float)
        for j in range(schedule.laps):
            pts.append(w)
            phase += [k] * len(w)
            lap += [j] * len(w)
            leg += [PATROL] * len(w)
        t = transits.get((rid, k))
        # The last lap closes back at waypoint 0, where the transit (or the mission) ends.
        tail = w[:1] if t is None else np.asarray(t.waypoints, dtype=float)[:-1]
        pts.append(tail)
        phase += [k] * len(tail)
        lap += [schedule.laps - 1] + [-1] * (len(tail) - 1) if t is not None else \
            [schedule.laps - 1]
        leg += [PATROL] + [TRANSIT] * (len(tail) - 1)
    xy = np.concatenate(pts)
    d = np.diff(xy, axis=0)
    yaw = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    yaw = np.concatenate([yaw, yaw[-1:]]) if len(yaw) else np.zeros(len(xy))
    return MissionPath(rid, xy, yaw, np.array(phase), np.array(lap), tuple(leg))


def _write_csv(paths: list[MissionPath], path: Path) -> Path:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["robot", "phase", "lap", "leg", "seq", "x", "y", "yaw"])
    for m in paths:
        for seq, ((x, y), yaw, ph, lp, lg) in enumerate(zip(m.xy, m.yaw, m.phase, m.lap,
                                                             m.leg)):
            writer.writerow([m.robot, int(ph), "" if lp < 0 else int(lp), lg, seq,
                             f"{x:.6f}", f"{y:.6f}", f"{yaw:.6f}"])
    return atomic_write_text(path, buf.getvalue())


def _write_geojson(schedule: Schedule, path: Path) -> Path:
    features: list[dict[str, Any]] = []
    for k, plan in enumerate(schedule.phases):
        for robot in plan.robots:
            w = np.asarray(robot.waypoints, dtype=float)
            ring = np.vstack([w, w[:1]])
            props = {**_route_properties(robot, "map"), "phase": k, "leg": PATROL}
            features.append({"type": "Feature", "properties": props,
                             "geometry": {"type": "LineString",
                                          "coordinates": [[float(x), float(y)] for x, y in ring]}})
    for t in schedule.transits:
        props = {"robot": t.robot, "phase": t.from_phase, "to_phase": t.to_phase,
                 "leg": TRANSIT, "frame": "map"}
        features.append({"type": "Feature", "properties": props,
                         "geometry": {"type": "LineString",
                                      "coordinates": [[float(x), float(y)]
                                                      for x, y in np.asarray(t.waypoints)]}})
    doc = {"type": "FeatureCollection", "crs_note": CRS_NOTE, "features": features}
    return atomic_write_text(path, _json_text(doc))


def _write_nav2(m: MissionPath, path: Path, z: float = 0.0) -> Path:
    # [w, x, y, z] quaternions, as planner.exports.write_nav2_waypoints explains.
    entries: dict[str, dict[str, Any]] = {}
    for k, ((x, y), yaw, ph, lg) in enumerate(zip(m.xy, m.yaw, m.phase, m.leg)):
        entries[f"waypoint{k}"] = {
            "pose": [float(x), float(y), float(z)],
            "orientation": [float(q) for q in yaw_to_quaternion_wxyz(yaw)],
            "phase": int(ph), "leg": lg,
        }
    text = yaml.safe_dump({"waypoints": entries}, sort_keys=False, default_flow_style=None)
    return atomic_write_text(path, text)


def _write_qgc(m: MissionPath, origin: Any, out: Path,
               firmware: Literal["px4", "ardupilot"], cruise_speed: float) -> list[Path]:
    geo = map_to_geodetic(m.xy, origin)
    doc = qgc_plan_document(geo, origin, 0.0, cruise_speed, firmware)
    plan_path = atomic_write_text(out / f"{m.robot}.plan", _json_text(doc))
    wpl = atomic_write_text(out / f"{m.robot}.waypoints", wpl_text(geo, origin, 0.0))
    return [plan_path, wpl]


def export_schedule(schedule: Schedule, out_dir: str | Path, *,
                    firmware: Literal["px4", "ardupilot"] = "px4") -> ExportReport:
    """Write every mission export of a schedule under ``out_dir``.

    Writes ``waypoints.csv``, ``routes.geojson``, ``nav2/<robot>.yaml`` per robot and, when
    the map has a geo_origin, ``qgc/<robot>.plan`` and ``qgc/<robot>.waypoints`` per robot
    (else a note starting with :data:`~planner.exports.NO_GEO_ORIGIN_NOTE` names them).
    ``plan.yaml`` and ``routes.png`` are the caller's to write.

    Returns
    -------
    ExportReport
        The files written, in order, the files skipped, and the notes.
    """
    out = Path(out_dir)
    robots = schedule.phases[0].robots
    for robot in robots:
        _check_file_stem(robot.id)
    paths = [mission_path(schedule, k) for k in range(len(robots))]
    files = [_write_csv(paths, out / "waypoints.csv"),
             _write_geojson(schedule, out / "routes.geojson")]
    files += [_write_nav2(m, out / "nav2" / f"{m.robot}.yaml") for m in paths]
    origin = schedule.world.geo_origin
    if origin is None:
        skipped = [out / "qgc" / f"{m.robot}.{ext}" for m in paths for ext in ("plan", "waypoints")]
        names = ", ".join(p.relative_to(out).as_posix() for p in skipped)
        return ExportReport(tuple(files), (f"{NO_GEO_ORIGIN_NOTE}: {names}",), tuple(skipped))
    speed = float(schedule.speed) if math.isfinite(schedule.speed) else 1.0
    for m in paths:
        files += _write_qgc(m, origin, out / "qgc", firmware, speed)
    return ExportReport(tuple(files), ())
