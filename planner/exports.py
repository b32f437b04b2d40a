"""Waypoint files robots and ground stations load, written from a :class:`~planner.plan.Plan`.

Every file is written through :mod:`geometry.atomic`, so a reader sees either the old
file or the whole new one, never half of it.  Formats (``docs/outputs.md`` gives each
file's units, frame, ordering and fields):

* ``waypoints.csv`` -- ``robot,seq,x,y,yaw`` in the map frame (metres, radians);
* ``routes.geojson`` -- one closed LineString per robot in map-frame metres (not WGS 84);
* ``routes.wgs84.geojson`` -- the same routes in [lon, lat] (RFC 7946), needs a geo_origin;
* ``nav2/<robot>.yaml`` -- the waypoint file of the Nav2 RViz panel (load/save waypoints);
* ``qgc/<robot>.plan`` -- a QGroundControl JSON plan, needs a geo_origin;
* ``qgc/<robot>.waypoints`` -- the plain-text ``QGC WPL 110`` mission, needs a geo_origin.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from geometry import GeoOrigin, InputError
from geometry.atomic import atomic_write_text
from geometry.maps import map_to_geodetic

from .plan import Plan, RobotPlan, rotation_deg

__all__ = [
    "ExportReport",
    "NO_GEO_ORIGIN_NOTE",
    "yaw_to_quaternion_wxyz",
    "write_waypoints_csv",
    "write_routes_geojson",
    "write_routes_geojson_wgs84",
    "write_nav2_waypoints",
    "write_qgc_plan",
    "write_qgc_wpl",
    "export_plan",
]

PathLike = str | Path

#: How the note :func:`export_plan` records when the map cannot be placed on the Earth
#: begins; the note goes on to name every file skipped.
NO_GEO_ORIGIN_NOTE = "no geo_origin in the map, so the GPS exports were skipped"

CRS_NOTE = "map frame (REP 103), metres; not WGS 84"

# MAVLink enums used by the QGroundControl files.
MAV_CMD_NAV_WAYPOINT = 16
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_TYPE_GROUND_ROVER = 10
MAV_AUTOPILOT = {"px4": 12, "ardupilot": 3}  # MAV_AUTOPILOT_PX4, MAV_AUTOPILOT_ARDUPILOTMEGA
QGC_ALTITUDE_MODE_RELATIVE = 1  # QGroundControl's AltMode "relative to launch (home)"


@dataclass(frozen=True)
class ExportReport:
    """What :func:`export_plan` wrote.

    Attributes
    ----------
    files
        Every file written, in the order it was written.
    notes
        Human-readable remarks, e.g. which exports were skipped and why.
    skipped
        Every file not written for want of a geo_origin, in the order it would have been.
    """

    files: tuple[Path, ...]
    notes: tuple[str, ...]
    skipped: tuple[Path, ...] = ()


# --------------------------------------------------------------------------- helpers


def yaw_to_quaternion_wxyz(yaw: float) -> tuple[float, float, float, float]:
    """Unit quaternion ``(w, x, y, z)`` of a rotation by ``yaw`` radians about +z.

    Parameters
    ----------
    yaw
        Heading, radians, counter-clockwise from +x (REP 103).

    Returns
    -------
    tuple of float
        ``(cos(yaw/2), 0, 0, sin(yaw/2))``.
    """
    half = 0.5 * float(yaw)
    return (math.cos(half), 0.0, 0.0, math.sin(half))


def _round(value: float, ndigits: int = 6) -> float:
    """A plain float rounded for a human-facing property; never ``-0.0``."""
    out = round(float(value), ndigits)
    return 0.0 if out == 0 else out


def _closed(points: np.ndarray) -> np.ndarray:
    """``points`` with the first one repeated at the end."""
    return np.vstack([points, points[:1]])


def _route_features(plan: Plan, frame: str,
                    coordinates: Callable[[RobotPlan], list[list[float]]]) -> list[dict[str, Any]]:
    """One GeoJSON Feature per robot: its closed route as a LineString."""
    return [{"type": "Feature",
             "properties": _route_properties(robot, frame),
             "geometry": {"type": "LineString", "coordinates": coordinates(robot)}}
            for robot in plan.robots]


def _require_origin(plan: Plan) -> GeoOrigin:
    origin = plan.world.geo_origin
    if origin is None:
        raise InputError("map", "geo_origin",
                         "a map with a geo_origin {lat, lon, alt, yaw_deg} for GPS exports", "none")
    return origin


def _check_altitude(writer: str, altitude: float) -> float:
    altitude = float(altitude)
    if not math.isfinite(altitude):
        raise InputError(writer, "altitude", "a finite number of metres", repr(altitude))
    return altitude


def _route_properties(robot: RobotPlan, frame: str) -> dict[str, Any]:
    p = robot.patrol
    return {
        "robot": robot.id,
        "shape": p.shape,
        "edge_length_m": _round(p.edge_length),
        # Same convention as plan.yaml (rotation_deg).
        "rotation_deg": _round(rotation_deg(p)),
        "frame": frame,
    }


def _check_file_stem(robot_id: str) -> None:
    """A robot id names files: it must not be empty, a dot name, or hold a path separator."""
    if not robot_id or robot_id in (".", "..") or any(c in robot_id for c in "/\\\0"):
        raise InputError("export_plan", "plan", "robot ids usable as file names",
                         repr(robot_id))


def _json_text(doc: Any) -> str:
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def _geodetic_loop(robot: RobotPlan, origin: GeoOrigin) -> np.ndarray:
    """(n, 3) lat, lon, ellipsoidal height of the robot's waypoints in traversal order."""
    return map_to_geodetic(robot.waypoints, origin)


# --------------------------------------------------------------------------- map-frame files


def write_waypoints_csv(plan: Plan, path: PathLike) -> Path:
    """Write every robot's waypoints as CSV.

    Columns ``robot,seq,x,y,yaw``: one row per waypoint per robot, robots in plan order,
    waypoints in traversal order with ``seq`` from 0 (the closing edge back to seq 0 is
    implied).  ``x, y`` are map-frame metres, ``yaw`` the heading of travel leaving the
    waypoint (:attr:`RobotPlan.yaws`), radians.  Floats use ``%.6f``; lines end in ``\\n``.
    ``docs/outputs.md`` describes the file.

    Parameters
    ----------
    plan
        The plan to export.
    path
        The file to write.

    Returns
    -------
    Path
        ``path``.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["robot", "seq", "x", "y", "yaw"])
    for robot in plan.robots:
        for seq, ((x, y), yaw) in enumerate(zip(robot.waypoints, robot.yaws)):
            writer.writerow([robot.id, seq, f"{x:.6f}", f"{y:.6f}", f"{yaw:.6f}"])
    return atomic_write_text(path, buf.getvalue())


def write_routes_geojson(plan: Plan, path: PathLike) -> Path:
    """Write the routes as a GeoJSON FeatureCollection in map-frame metres.

    One Feature per robot, its geometry a closed LineString (first waypoint repeated at
    the end) of ``[x, y]`` map-frame positions, properties ``robot, shape, edge_length_m,
    rotation_deg, frame: "map"``.  The coordinates are NOT WGS 84 as RFC 7946 would
    require; the top-level member ``crs_note`` says so, for GIS tools and people alike.
    Use :func:`write_routes_geojson_wgs84` for a standard file.  ``docs/outputs.md``
    describes the file.

    Parameters
    ----------
    plan
        The plan to export.
    path
        The file to write.

    Returns
    -------
    Path
        ``path``.
    """
    def coordinates(robot: RobotPlan) -> list[list[float]]:
        ring = _closed(np.asarray(robot.waypoints, dtype=float))
        return [[float(x), float(y)] for x, y in ring]

    features = _route_features(plan, "map", coordinates)
    doc = {"type": "FeatureCollection", "crs_note": CRS_NOTE, "features": features}
    return atomic_write_text(path, _json_text(doc))


def write_routes_geojson_wgs84(plan: Plan, path: PathLike) -> Path:
    """Write the routes as an RFC 7946 GeoJSON FeatureCollection in [lon, lat].

    The same features as :func:`write_routes_geojson`, converted through the map's
    ``geo_origin`` with :func:`geometry.maps.map_to_geodetic`; ``frame`` is ``"wgs84"``.
    Positions are ``[lon, lat]`` in degrees at full double precision.  ``docs/outputs.md``
    describes the file.

    Parameters
    ----------
    plan
        The plan to export; its map must have a ``geo_origin``.
    path
        The file to write.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        Source ``"map"``, field ``"geo_origin"``: the map has no geo_origin.
    """
    origin = _require_origin(plan)

    def coordinates(robot: RobotPlan) -> list[list[float]]:
        geo = _closed(_geodetic_loop(robot, origin))
        return [[float(lon), float(lat)] for lat, lon, _ in geo]

    features = _route_features(plan, "wgs84", coordinates)
    doc = {"type": "FeatureCollection", "features": features}
    return atomic_write_text(path, _json_text(doc))


# --------------------------------------------------------------------------- Nav2


def write_nav2_waypoints(robot: RobotPlan, path: PathLike, *, z: float = 0.0) -> Path:
    """Write one robot's route as a Nav2 RViz panel waypoint file.

    The format the Nav2 panel of ``nav2_rviz_plugins`` loads and saves::

        waypoints:
          waypoint0:
            pose: [x, y, z]
            orientation: [w, x, y, z]
          waypoint1: ...

    One entry per waypoint in traversal order, vertex 0 first; the return to waypoint 0
    is not repeated (set the panel's loop count to drive the patrol repeatedly).  The
    orientation is the heading leaving the waypoint as a quaternion about +z.  The panel
    puts every loaded pose in the ``map`` frame, which is the frame of the plan.
    ``docs/outputs.md`` describes the file and where the quaternion order was checked.

    Parameters
    ----------
    robot
        The robot whose route to write.
    path
        The file to write.
    z
        Height of every pose, metres.

    Returns
    -------
    Path
        ``path``.
    """
    # Quaternion order, checked against the Nav2 source (ros-navigation/navigation2,
    # nav2_rviz_plugins/src/nav2_panel.cpp, at commit a3a97043ee93):
    # Nav2Panel::handleGoalLoader reads waypoints[name]["pose"] and ["orientation"] as
    # vectors of doubles and Nav2Panel::convert_to_msg assigns orientation.w =
    # orientation[0], .x = [1], .y = [2], .z = [3] (frame_id "map"); handleGoalSaver writes
    # the same {w, x, y, z} order.  So the list is [w, x, y, z] (not ROS's usual x, y, z, w).
    waypoints: dict[str, dict[str, list[float]]] = {}
    for k, ((x, y), yaw) in enumerate(zip(robot.waypoints, robot.yaws)):
        waypoints[f"waypoint{k}"] = {
            "pose": [float(x), float(y), float(z)],
            "orientation": [float(q) for q in yaw_to_quaternion_wxyz(yaw)],
        }
    # sort_keys=False keeps traversal order (waypoint10 must not sort before waypoint2):
    # the panel appends goals in the order it iterates the mapping, i.e. file order.
    text = yaml.safe_dump({"waypoints": waypoints}, sort_keys=False, default_flow_style=None)
    return atomic_write_text(path, text)


# --------------------------------------------------------------------------- QGroundControl


def _qgc_loop(robot: RobotPlan, origin: GeoOrigin) -> np.ndarray:
    """(n + 1, 3) geodetic waypoints, traversal order, closed by a return to waypoint 0."""
    return _closed(_geodetic_loop(robot, origin))


def write_qgc_plan(robot: RobotPlan, origin: GeoOrigin, path: PathLike, *,
                   altitude: float = 0.0, firmware: Literal["px4", "ardupilot"] = "px4",
                   cruise_speed: float = 1.0) -> Path:
    """Write one robot's route as a QGroundControl ``.plan`` file (JSON).

    The file has ``fileType: "Plan"``, ``version: 1``, ``groundStation: "QGroundControl"``,
    an empty ``geoFence`` and ``rallyPoints`` (version 2 each) and a ``mission`` (version 2)
    with ``firmwareType`` 12 (PX4) or 3 (ArduPilot), ``vehicleType`` 10 (ground rover),
    ``cruiseSpeed``/``hoverSpeed``, ``plannedHomePosition`` ``[lat, lon, alt]`` at
    waypoint 0 and one ``SimpleItem`` per waypoint (:func:`_qgc_items`), closed by one more
    item back at waypoint 0.  ``docs/outputs.md`` describes the file.

    Parameters
    ----------
    robot
        The robot whose route to write.
    origin
        Where the map frame sits on the Earth.
    path
        The file to write.
    altitude
        Altitude of every item relative to home, metres (0 for a rover).
    firmware
        ``"px4"`` or ``"ardupilot"``.
    cruise_speed
        Planned ground speed, m/s (QGroundControl uses it for time estimates only);
        also written as ``hoverSpeed``.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        ``firmware`` is not one of the two names, or ``altitude``/``cruise_speed`` is not
        a finite number (speed > 0).

    Notes
    -----
    Closing the loop: the mission ends with one more waypoint item back at waypoint 0,
    so one pass of the mission drives the whole closed route (including the closing
    edge) and ends where the robot started.  A ``MAV_CMD_DO_JUMP`` (177) back to item 1
    was not chosen: its repeat count means one fixed number of extra laps (an
    "infinite" value is firmware-specific), it would make the file's last item not a
    position, and a ground station operator can as well restart or repeat the mission.
    Every item is therefore a plain waypoint, which both firmwares and QGroundControl
    treat alike.

    ``plannedHomePosition`` carries the map origin's height as its altitude; QGroundControl
    reads it as AMSL while the map file gives an ellipsoidal height.  The items use
    relative altitude, so the difference does not move any waypoint.
    """
    if firmware not in MAV_AUTOPILOT:
        raise InputError("write_qgc_plan", "firmware", "px4 or ardupilot", repr(firmware))
    altitude = _check_altitude("write_qgc_plan", altitude)
    cruise_speed = float(cruise_speed)
    if not (math.isfinite(cruise_speed) and cruise_speed > 0):
        raise InputError("write_qgc_plan", "cruise_speed", "a speed > 0 m/s",
                         repr(cruise_speed))
    loop = _qgc_loop(robot, origin)
    doc = qgc_plan_document(loop, origin, altitude, cruise_speed, firmware)
    return atomic_write_text(path, _json_text(doc))


def qgc_plan_document(geo: np.ndarray, origin: GeoOrigin, altitude: float, cruise_speed: float,
                      firmware: Literal["px4", "ardupilot"]) -> dict[str, Any]:
    """The JSON document of a QGroundControl ``.plan`` flying ``geo`` ((n, 3) lat, lon,
    height rows in driving order), home at its first row (``docs/outputs.md``)."""
    home_lat, home_lon, _ = geo[0]
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": cruise_speed,
            "firmwareType": MAV_AUTOPILOT[firmware],
            "globalPlanAltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "hoverSpeed": cruise_speed,
            "items": _qgc_items(geo, altitude),
            "plannedHomePosition": [float(home_lat), float(home_lon), float(origin.alt)],
            "vehicleType": MAV_TYPE_GROUND_ROVER,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def wpl_text(geo: np.ndarray, origin: GeoOrigin, altitude: float) -> str:
    """The ``QGC WPL 110`` text flying ``geo`` ((n, 3) lat, lon, height rows in driving
    order): home at its first row, then every row (``write_qgc_wpl``)."""
    lines = ["QGC WPL 110"]
    lines.append(_wpl_row(0, 1, MAV_FRAME_GLOBAL, geo[0, 0], geo[0, 1], float(origin.alt)))
    for k, (lat, lon, _) in enumerate(geo, start=1):
        lines.append(_wpl_row(k, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT, lat, lon, altitude))
    return "\n".join(lines) + "\n"


def _qgc_items(loop: np.ndarray, altitude: float) -> list[dict[str, Any]]:
    """The mission items of a ``.plan``: one ``SimpleItem`` per row of ``loop``.

    Each is ``MAV_CMD_NAV_WAYPOINT`` (16) in ``MAV_FRAME_GLOBAL_RELATIVE_ALT`` (3),
    ``params [0, 0, 0, null, lat, lon, alt]`` (hold 0 s, acceptance radius and pass radius
    left to the autopilot, yaw ``null`` = unchanged), ``autoContinue`` true, ``doJumpId``
    1..n+1, ``AltitudeMode`` 1.
    """
    items = []
    for k, (lat, lon, _) in enumerate(loop):
        items.append({
            "AMSLAltAboveTerrain": None,
            "Altitude": altitude,
            "AltitudeMode": QGC_ALTITUDE_MODE_RELATIVE,
            "autoContinue": True,
            "command": MAV_CMD_NAV_WAYPOINT,
            "doJumpId": k + 1,
            "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
            "params": [0, 0, 0, None, float(lat), float(lon), altitude],
            "type": "SimpleItem",
        })
    return items


def _wpl_row(index: int, current: int, frame: int, lat: float, lon: float, alt: float) -> str:
    fields: Sequence[str] = (str(index), str(current), str(frame), str(MAV_CMD_NAV_WAYPOINT),
                             "0", "0", "0", "0", f"{lat:.8f}", f"{lon:.8f}", f"{alt:.6f}", "1")
    return "\t".join(fields)


def write_qgc_wpl(robot: RobotPlan, origin: GeoOrigin, path: PathLike, *,
                  altitude: float = 0.0) -> Path:
    """Write one robot's route as a plain-text ``QGC WPL 110`` mission.

    The first line is ``QGC WPL 110``; then one tab-separated line per item with the 12
    columns INDEX CURRENT_WP COORD_FRAME COMMAND PARAM1..PARAM4 LAT LON ALT AUTOCONTINUE.
    Line 0 is home, at waypoint 0: frame 0 (global, absolute altitude = the map origin's
    height), current 1.  Lines 1..n are the waypoints in traversal order and line n+1 the
    return to waypoint 0 that closes the loop (as in :func:`write_qgc_plan`), each
    ``MAV_CMD_NAV_WAYPOINT`` (16) in frame 3 (relative altitude ``altitude``).  Latitude
    and longitude have 8 decimals (about 1 mm); lines end in ``\\n``.  ``docs/outputs.md``
    describes the file.

    Parameters
    ----------
    robot
        The robot whose route to write.
    origin
        Where the map frame sits on the Earth.
    path
        The file to write.
    altitude
        Altitude of every waypoint relative to home, metres.

    Returns
    -------
    Path
        ``path``.
    """
    altitude = _check_altitude("write_qgc_wpl", altitude)
    return atomic_write_text(path, wpl_text(_qgc_loop(robot, origin), origin, altitude))


# --------------------------------------------------------------------------- everything


def export_plan(plan: Plan, out_dir: PathLike, *,
                firmware: Literal["px4", "ardupilot"] = "px4") -> ExportReport:
    """Write every waypoint export of a plan under ``out_dir``.

    Writes, in this order: ``waypoints.csv``, ``routes.geojson``,
    ``routes.wgs84.geojson`` (only when the map has a geo_origin), ``nav2/<robot.id>.yaml``
    for each robot, then with a geo_origin ``qgc/<robot.id>.plan`` and
    ``qgc/<robot.id>.waypoints`` for each robot.  Without a geo_origin the GPS files are
    skipped and a note starting with :data:`NO_GEO_ORIGIN_NOTE` names each of them.
    ``plan.yaml`` and ``routes.png`` are the caller's to write.  ``docs/outputs.md``
    describes every file.

    Parameters
    ----------
    plan
        The plan to export.
    out_dir
        Directory to write into; created if missing.
    firmware
        Autopilot named in the ``.plan`` files: ``"px4"`` or ``"ardupilot"``.

    Returns
    -------
    ExportReport
        The files written, in order, the files skipped, and the notes.

    Examples
    --------
    >>> import tempfile
    >>> from geometry import Patrol, Sensing, map_from_polygons
    >>> from objectives import metrics
    >>> from planner import Plan
    >>> world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]])
    >>> patrols = [Patrol("sq", (15.0, 10.0), 0.0, 6.0)]
    >>> sensing, weights = Sensing.default("omni"), (2.0, 1.0, 1.0, 0.25)
    >>> plan = Plan.from_patrols(world, sensing, weights,
    ...                          metrics(patrols, world, sensing, weights), patrols)
    >>> with tempfile.TemporaryDirectory() as out:
    ...     report = export_plan(plan, out)
    ...     print([p.relative_to(out).as_posix() for p in report.files])
    ...     print(report.notes[0])
    ['waypoints.csv', 'routes.geojson', 'nav2/robot0.yaml']
    no geo_origin in the map, so the GPS exports were skipped: routes.wgs84.geojson, \
qgc/robot0.plan, qgc/robot0.waypoints
    """
    out = Path(out_dir)
    for robot in plan.robots:
        _check_file_stem(robot.id)
    files: list[Path] = []
    files.append(write_waypoints_csv(plan, out / "waypoints.csv"))
    files.append(write_routes_geojson(plan, out / "routes.geojson"))
    origin = plan.world.geo_origin
    if origin is not None:
        files.append(write_routes_geojson_wgs84(plan, out / "routes.wgs84.geojson"))
    for robot in plan.robots:
        files.append(write_nav2_waypoints(robot, out / "nav2" / f"{robot.id}.yaml"))
    if origin is None:
        skipped = [out / "routes.wgs84.geojson"]
        for robot in plan.robots:
            skipped += [out / "qgc" / f"{robot.id}.plan", out / "qgc" / f"{robot.id}.waypoints"]
        names = ", ".join(p.relative_to(out).as_posix() for p in skipped)
        return ExportReport(tuple(files), (f"{NO_GEO_ORIGIN_NOTE}: {names}",), tuple(skipped))
    for robot in plan.robots:
        files.append(write_qgc_plan(robot, origin, out / "qgc" / f"{robot.id}.plan",
                                    firmware=firmware))
        files.append(write_qgc_wpl(robot, origin, out / "qgc" / f"{robot.id}.waypoints"))
    return ExportReport(tuple(files), ())
