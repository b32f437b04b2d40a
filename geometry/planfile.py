"""The plan-file reader: the map, sensing model and patrols a ``plan.yaml`` describes.

This module only reads plans; the writer is in ``planner`` (:func:`planner.plan.write_plan`,
used by ``plan-routes``).  The reader lives in ``geometry`` because ``localize`` reads
plans and may import only ``geometry`` (and ``studies``' simulator reads them too).  The
file contract is in ``docs/contracts.md``.

Only the fields the readers need are validated; the rest (``objective``, ``generator``,
``seed``, ``search``) is ignored, so later additions to the writer do not break old
readers.  The fields read are::

    version: 1 or 2
    map: {boundary, obstacles, geo_origin}          # the native map form
    sensing: {antenna, gain_dbi, sensing_range_m, threshold_dbm, theta_min_deg?}
    robots:                                         # version 1
      - {id, shape, centroid, rotation_deg, edge_length_m, antenna_offsets_deg, waypoints}
    phases:                                         # version 2
      - {index, robots: [... as in version 1 ...]}
    transits:                                       # version 2
      - {robot, from_phase, to_phase, waypoints}

Every problem raises :class:`~geometry.errors.InputError` (a :class:`MapError` for the
``map`` section, a :class:`ShapeError` for an unknown shape) with a one-line message naming
the file, the field (``robots[1].waypoints``) and what was expected and found.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InputError, ShapeError, describe
from .maps import Map
from .maps.native import native_from_data
from .maps.reading import one_line_error, read_yaml_mapping
from .sensing import DEFAULT_THETA_MIN, SHAPE_SIDES, Sensing
from .shapes import Patrol

__all__ = ["PLAN_FILE_VERSION", "PLAN_FILE_VERSIONS", "WAYPOINT_TOLERANCE", "PlanFile",
           "PlanPhase", "PlanTransit", "load_plan"]

#: The ``version`` of a single placement.
PLAN_FILE_VERSION = 1
#: The versions this reader understands: 1, a placement; 2, a schedule of phases.
PLAN_FILE_VERSIONS = (1, 2)

#: Largest distance (metres) between a waypoint in the file and the vertex rebuilt from
#: ``centroid``, ``rotation_deg`` and ``edge_length_m``.  The writer rounds to 1e-6.
WAYPOINT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class PlanPhase:
    """One phase of a schedule (version 2), or the one placement of a version 1 plan."""

    index: int
    robot_ids: tuple[str, ...]
    patrols: tuple[Patrol, ...]
    antenna_offsets: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class PlanTransit:
    """A robot's transit from ``from_phase`` to ``to_phase``: (k, 2) waypoints."""

    robot: str
    from_phase: int
    to_phase: int
    waypoints: np.ndarray


@dataclass(frozen=True)
class PlanFile:
    """What a reader needs from a ``plan.yaml``.

    Attributes
    ----------
    world
        The map the plan was designed on (``source`` is the plan path).
    sensing
        The receiver model of the plan.
    robot_ids
        Robot ids, in file order, unique.
    patrols
        One patrol per robot, in file order.  Vertex 0 of each is the file's first waypoint
        (the rotation is unfolded when the file's waypoints start at another vertex).
    antenna_offsets
        Per robot, the boresight offset of each antenna from the heading, radians
        (``(0.0,)`` for omni).
    source
        The path the plan was read from.
    version
        1 (a placement) or 2 (a schedule of phases).
    phases
        Every phase, in driving order; a version 1 plan has one.  ``robot_ids``,
        ``patrols`` and ``antenna_offsets`` above are those of phase 0.
    transits
        A version 2 plan's transits between phases (none for version 1).
    """

    world: Map
    sensing: Sensing
    robot_ids: tuple[str, ...]
    patrols: tuple[Patrol, ...]
    antenna_offsets: tuple[tuple[float, ...], ...]
    source: str
    version: int = 1
    phases: tuple[PlanPhase, ...] = ()
    transits: tuple[PlanTransit, ...] = ()


# --------------------------------------------------------------------------- helpers


def _err(source: str, field: str, expected: str, found: str, cls: type[InputError] = InputError
         ) -> InputError:
    return one_line_error(source, field, expected, found, cls)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(source: str, field: str, value: Any, *, what: str = "a finite number",
            check: Any = None) -> float:
    if not _is_number(value) or not math.isfinite(float(value)):
        raise _err(source, field, what, describe(value))
    v = float(value)
    if check is not None and not check(v):
        raise _err(source, field, what, describe(value))
    return v


def _pair(source: str, field: str, value: Any) -> tuple[float, float]:
    what = "an [x, y] pair of finite numbers"
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise _err(source, field, what, describe(value))
    if not all(_is_number(v) and math.isfinite(float(v)) for v in value):
        raise _err(source, field, what, describe(value))
    return float(value[0]), float(value[1])


def _mapping(source: str, field: str, value: Any, what: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _err(source, field, what, describe(value))
    return value


def _require(source: str, owner: dict[str, Any], prefix: str, key: str) -> Any:
    if key not in owner:
        field = f"{prefix}.{key}" if prefix else key
        raise _err(source, field, f"the required key {key!r}", "no such key")
    return owner[key]


def _read_mapping(path: str | os.PathLike[str]) -> dict[str, Any]:
    return read_yaml_mapping(path, kind="plan",
                             top="a plan.yaml mapping (version, map, sensing, robots)",
                             cls=InputError)


# --------------------------------------------------------------------------- sections


def _map(source: str, data: dict[str, Any]) -> Map:
    raw = _mapping(source, "map", _require(source, data, "", "map"),
                   "a mapping with boundary and optional obstacles, geo_origin")
    return native_from_data(raw, source, prefix="map")


def _sensing(source: str, data: dict[str, Any]) -> Sensing:
    raw = _mapping(source, "sensing", _require(source, data, "", "sensing"),
                   "a mapping with antenna, gain_dbi, sensing_range_m, threshold_dbm")
    antenna = _require(source, raw, "sensing", "antenna")
    if antenna not in ("omni", "directional"):
        raise _err(source, "sensing.antenna", "omni or directional", describe(antenna))
    gain = _number(source, "sensing.gain_dbi", _require(source, raw, "sensing", "gain_dbi"),
                   what="0 for an omni antenna" if antenna == "omni" else "a finite gain > 0 dBi",
                   check=(lambda v: v == 0.0) if antenna == "omni" else (lambda v: v > 0.0))
    range_m = _number(source, "sensing.sensing_range_m",
                      _require(source, raw, "sensing", "sensing_range_m"),
                      what="a finite range > 0 m", check=lambda v: v > 0.0)
    threshold = _number(source, "sensing.threshold_dbm",
                        _require(source, raw, "sensing", "threshold_dbm"))
    theta_min = DEFAULT_THETA_MIN
    if raw.get("theta_min_deg") is not None:
        theta_min = math.radians(_number(source, "sensing.theta_min_deg", raw["theta_min_deg"],
                                         what="an angle in (0, 90) degrees",
                                         check=lambda v: 0.0 < v < 90.0))
    return Sensing(antenna, range_m, gain, threshold, theta_min)


def _patrol(source: str, field: str, shape: str, centroid: tuple[float, float],
            rotation: float, edge: float, waypoints: np.ndarray) -> Patrol:
    """The patrol whose vertex 0 is the file's first waypoint, or an InputError."""
    n = SHAPE_SIDES[shape]
    best: tuple[float, int] | None = None
    for j in range(n):
        # The writer folds the rotation into [0, 2π/n); the same polygon with its
        # vertices renumbered is the rotation plus a multiple of 2π/n.
        p = Patrol(shape, centroid, rotation + 2.0 * math.pi * j / n, edge)
        off = np.hypot(*(p.waypoints - waypoints).T)
        worst = float(off.max())
        if worst <= WAYPOINT_TOLERANCE:
            return p
        if best is None or worst < best[0]:
            best = (worst, int(np.argmax(off)))
    if best is None:  # n >= 3 candidates were scored above; unreachable
        raise RuntimeError("no rotation candidate was scored")
    raise _err(source, field,
               f"the {n} vertices of the {shape} given by centroid, rotation_deg and "
               f"edge_length_m, clockwise, within {WAYPOINT_TOLERANCE:g} m",
               f"waypoint {best[1]} off by {best[0]:.4g} m")


def _robot(source: str, k: int, raw: Any, antenna: str, root: str = "robots"
           ) -> tuple[str, Patrol, tuple[float, ...]]:
    prefix = f"{root}[{k}]"
    r = _mapping(source, prefix, raw, "a robot mapping (id, shape, centroid, rotation_deg, "
                 "edge_length_m, antenna_offsets_deg, waypoints)")
    rid = _require(source, r, prefix, "id")
    if not isinstance(rid, (str, int)) or isinstance(rid, bool) or not str(rid).strip() \
            or any(c in str(rid) for c in "\r\n"):
        raise _err(source, f"{prefix}.id", "a non-empty one-line robot id", describe(rid))
    shape = _require(source, r, prefix, "shape")
    if not isinstance(shape, str) or shape not in SHAPE_SIDES:
        raise _err(source, f"{prefix}.shape", "one of tri, sq, hex", describe(shape), ShapeError)
    n = SHAPE_SIDES[shape]
    centroid = _pair(source, f"{prefix}.centroid", _require(source, r, prefix, "centroid"))
    rotation = math.radians(_number(source, f"{prefix}.rotation_deg",
                                    _require(source, r, prefix, "rotation_deg")))
    edge = _number(source, f"{prefix}.edge_length_m", _require(source, r, prefix, "edge_length_m"),
                   what="a finite length > 0 m", check=lambda v: v > 0.0)
    raw_off = _require(source, r, prefix, "antenna_offsets_deg")
    want = "a list of one offset (0) for an omni antenna" if antenna == "omni" else \
        "a non-empty list of finite offsets in degrees"
    if not isinstance(raw_off, (list, tuple)) or not raw_off or \
            (antenna == "omni" and len(raw_off) != 1):
        raise _err(source, f"{prefix}.antenna_offsets_deg", want, describe(raw_off))
    offsets = tuple(math.radians(_number(source, f"{prefix}.antenna_offsets_deg[{i}]", v))
                    for i, v in enumerate(raw_off))
    raw_wp = _require(source, r, prefix, "waypoints")
    if not isinstance(raw_wp, (list, tuple)) or len(raw_wp) != n:
        found = f"{len(raw_wp)} points" if isinstance(raw_wp, (list, tuple)) else describe(raw_wp)
        raise _err(source, f"{prefix}.waypoints", f"a list of {n} [x, y] points for a {shape}",
                   found)
    wp = np.array([_pair(source, f"{prefix}.waypoints[{i}]", v) for i, v in enumerate(raw_wp)])
    patrol = _patrol(source, f"{prefix}.waypoints", shape, centroid, rotation, edge, wp)
    return str(rid), patrol, offsets


# --------------------------------------------------------------------------- entry point


def _robots(source: str, data: dict[str, Any], antenna: str, root: str = "robots"
            ) -> tuple[tuple[str, ...], tuple[Patrol, ...], tuple[tuple[float, ...], ...]]:
    """Ids, patrols and antenna offsets of a ``robots`` list (``root`` names it)."""
    key = root.rsplit(".", 1)[-1]
    robots = data.get(key)
    if key not in data:
        raise _err(source, root, f"the required key {key!r}", "no such key")
    if not isinstance(robots, list) or not robots:
        raise _err(source, root, "a non-empty list of robots", describe(robots))
    ids: list[str] = []
    patrols: list[Patrol] = []
    offsets: list[tuple[float, ...]] = []
    for k, raw in enumerate(robots):
        rid, patrol, off = _robot(source, k, raw, antenna, root)
        if rid in ids:
            raise _err(source, f"{root}[{k}].id", "an id unique in the plan",
                       f"{rid!r}, also {root}[{ids.index(rid)}].id")
        ids.append(rid)
        patrols.append(patrol)
        offsets.append(off)
    return tuple(ids), tuple(patrols), tuple(offsets)


def _phases(source: str, data: dict[str, Any], antenna: str) -> tuple[PlanPhase, ...]:
    """The ``phases`` of a version 2 plan: the same robot ids in every phase."""
    raw = _require(source, data, "", "phases")
    if not isinstance(raw, list) or not raw:
        raise _err(source, "phases", "a non-empty list of phases", describe(raw))
    out: list[PlanPhase] = []
    for k, item in enumerate(raw):
        ph = _mapping(source, f"phases[{k}]", item, "a phase mapping (index, objective, robots)")
        index = _require(source, ph, f"phases[{k}]", "index")
        if index != k or isinstance(index, bool):
            raise _err(source, f"phases[{k}].index", f"{k} (phases in order from 0)",
                       describe(index))
        ids, patrols, offsets = _robots(source, ph, antenna, f"phases[{k}].robots")
        if out and ids != out[0].robot_ids:
            raise _err(source, f"phases[{k}].robots", "the robot ids of phases[0], in order",
                       ", ".join(ids))
        out.append(PlanPhase(k, ids, patrols, offsets))
    return tuple(out)


def _transits(source: str, data: dict[str, Any], phases: tuple[PlanPhase, ...]
              ) -> tuple[PlanTransit, ...]:
    raw = _require(source, data, "", "transits")
    if not isinstance(raw, list):
        raise _err(source, "transits", "a list of transits", describe(raw))
    out = []
    for k, item in enumerate(raw):
        prefix = f"transits[{k}]"
        t = _mapping(source, prefix, item,
                     "a transit mapping (robot, from_phase, to_phase, waypoints)")
        robot = str(_require(source, t, prefix, "robot"))
        if robot not in phases[0].robot_ids:
            raise _err(source, f"{prefix}.robot", "a robot id of the phases", describe(robot))
        ends = []
        for key in ("from_phase", "to_phase"):
            v = _require(source, t, prefix, key)
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < len(phases):
                raise _err(source, f"{prefix}.{key}", f"a phase index in 0..{len(phases) - 1}",
                           describe(v))
            ends.append(v)
        wp = _require(source, t, prefix, "waypoints")
        if not isinstance(wp, list) or len(wp) < 2:
            raise _err(source, f"{prefix}.waypoints", "a list of at least 2 [x, y] points",
                       describe(wp))
        pts = np.array([_pair(source, f"{prefix}.waypoints[{i}]", v) for i, v in enumerate(wp)])
        out.append(PlanTransit(robot, ends[0], ends[1], pts))
    return tuple(out)


def load_plan(path: str | os.PathLike[str]) -> PlanFile:
    """Read and validate a ``plan.yaml``.

    Parameters
    ----------
    path
        The plan file, as written by ``plan-routes``.

    Returns
    -------
    PlanFile
        The map, sensing model, robot ids, patrols and antenna offsets (radians); for a
        version 2 schedule also every phase and transit (the top-level robots are then
        those of phase 0).

    Raises
    ------
    InputError
        The file is missing, not YAML, not a mapping, of a ``version`` other than 1 or 2, or a field
        the readers need is missing or unusable -- including waypoints that disagree (by
        more than 1e-3 m) with the patrol given by the robot's centroid, rotation and
        edge length.  The one-line message names the file and the field.
    """
    source = str(path)
    data = _read_mapping(path)
    version = _require(source, data, "", "version")
    if not isinstance(version, int) or isinstance(version, bool) or \
            version not in PLAN_FILE_VERSIONS:
        raise _err(source, "version", "1 or 2 (the plan formats this reader knows)",
                   describe(version))
    world = _map(source, data)
    sensing = _sensing(source, data)
    if version == 1:
        ids, patrols, offsets = _robots(source, data, sensing.antenna)
        phases = (PlanPhase(0, ids, patrols, offsets),)
        transits: tuple[PlanTransit, ...] = ()
    else:
        phases = _phases(source, data, sensing.antenna)
        transits = _transits(source, data, phases)
    first = phases[0]
    return PlanFile(world=world, sensing=sensing, robot_ids=first.robot_ids,
                    patrols=first.patrols, antenna_offsets=first.antenna_offsets, source=source,
                    version=version, phases=phases, transits=transits)
