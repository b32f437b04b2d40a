"""A swarm's patrol plan: what ``plan-routes`` designs and every export reads.

``plan.yaml`` holds ``version``; ``generator``; ``map`` (boundary and obstacles used, in
the map frame); ``sensing``; ``objective`` (weights and metric values); ``robots`` (id,
shape, centroid, rotation_deg, edge_length_m, antenna_offsets_deg, waypoints in
traversal order, the closing edge implied); plus ``seed``, the search record and the
route rules kept (``constraints``; absent for the paper's rule).  Version 2, a schedule
of phases, holds ``schedule``, ``phases`` (each ``{index, objective, robots}``) and
``transits`` instead of ``objective`` and ``robots``.
``docs/outputs.md`` gives the units and frame of every field, ``docs/contracts.md`` the
file contract.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from geometry import Map, Patrol, Sensing, antenna_offsets
from geometry.atomic import atomic_write_text
from objectives import Metrics

__all__ = ["PLAN_VERSION", "SCHEDULE_PLAN_VERSION", "RobotPlan", "Plan", "package_version",
           "plan_to_dict", "schedule_plan_to_dict", "rotation_deg", "dump_plan",
           "dump_schedule_plan", "write_plan"]

#: The ``version`` field of ``plan.yaml``: a single placement.
PLAN_VERSION = 1
#: The ``version`` of a schedule of phases (``schedule``, ``phases``, ``transits``).
SCHEDULE_PLAN_VERSION = 2


def package_version() -> str:
    """The installed emitter-patrol version, or ``"0+unknown"`` in a bare source tree."""
    try:
        return metadata.version("emitter-patrol")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


@dataclass(frozen=True)
class RobotPlan:
    """One robot's patrol in a plan."""

    id: str
    patrol: Patrol
    antenna_offsets: tuple[float, ...]

    @property
    def waypoints(self) -> np.ndarray:
        """(n, 2) waypoints in traversal (clockwise) order, vertex 0 first."""
        return self.patrol.waypoints

    @property
    def yaws(self) -> np.ndarray:
        """(n,) heading of travel leaving each waypoint, radians."""
        return self.patrol.headings


@dataclass(frozen=True)
class Plan:
    """A designed plan.

    Attributes
    ----------
    world
        The map used.
    sensing
        Receiver model used.
    weights
        w1..w4.
    metrics
        The exact metrics of the robots below.
    robots
        One entry per robot, in the order of ``--shapes``.
    seed
        The seed of the search, or None.
    search
        What the search did: method, budgets, objective before and after refinement,
        solver status.  Only deterministic fields (no timings), so equal inputs give
        an equal file.
    constraints
        The route rules the plan keeps: ``{clearance_m, separation_m, clearance_rule}``;
        None (no ``constraints`` block in the file) for the paper's rule.
    investigates
        An investigation plan's ``investigates`` record (:mod:`planner.investigate`): the
        estimate it was planned for and what the plan expects of it; None otherwise.
    """

    world: Map
    sensing: Sensing
    weights: tuple[float, float, float, float]
    metrics: Metrics
    robots: tuple[RobotPlan, ...]
    seed: int | None = None
    search: dict[str, Any] = field(default_factory=dict)
    constraints: dict[str, Any] | None = None
    investigates: dict[str, Any] | None = None

    @classmethod
    def from_patrols(cls, world: Map, sensing: Sensing, weights: tuple[float, ...],
                     metrics: Metrics, patrols: list[Patrol], *, seed: int | None = None,
                     search: dict[str, Any] | None = None,
                     constraints: dict[str, Any] | None = None,
                     investigates: dict[str, Any] | None = None) -> Plan:
        """A plan of ``patrols``, robots named ``robot0``, ``robot1``, ... in order."""
        robots = tuple(RobotPlan(f"robot{k}", p, antenna_offsets(p.shape, sensing.antenna))
                       for k, p in enumerate(patrols))
        return cls(world, sensing, tuple(weights), metrics, robots, seed, dict(search or {}),
                   None if constraints is None else dict(constraints),
                   None if investigates is None else dict(investigates))


def rotation_deg(patrol: Patrol) -> float:
    """The patrol's rotation as files state it: degrees in [0, 360).

    Not folded into [0, 360/n): the fold would name the same polygon but start it at
    another vertex, and the files promise waypoints from vertex 0 of this rotation.
    """
    return math.degrees(patrol.rotation % (2 * math.pi))


def _f(v: float, nd: int = 6) -> float:
    """Round for the file: stable text across platforms, far below any distance that matters."""
    out = round(float(v), nd)
    return 0.0 if out == 0 else out


def _rounded_map(world: dict[str, Any]) -> dict[str, Any]:
    """The ``map`` block with coordinates to 1 µm, as the waypoints.

    A raster map is planned on coordinates already rounded so (geometry.maps.condition),
    so this changes nothing it planned on; a native map moves by at most 0.71 µm.
    """
    out = dict(world)
    out["boundary"] = [[_f(x), _f(y)] for x, y in world["boundary"]]
    out["obstacles"] = [[[_f(x), _f(y)] for x, y in ring] for ring in world["obstacles"]]
    return out


def _robots(plan: Plan) -> list[dict[str, Any]]:
    """The ``robots`` list of a placement, as version 1 writes it."""
    robots = []
    for r in plan.robots:
        p = r.patrol
        robots.append({
            "id": r.id,
            "shape": p.shape,
            "centroid": [_f(p.centroid[0]), _f(p.centroid[1])],
            "rotation_deg": _f(rotation_deg(p)),
            "edge_length_m": _f(p.edge_length),
            "antenna_offsets_deg": [_f(math.degrees(o)) for o in r.antenna_offsets],
            "waypoints": [[_f(x), _f(y)] for x, y in r.waypoints],
        })
    return robots


def _sensing(s: Sensing) -> dict[str, Any]:
    return {"antenna": s.antenna, "gain_dbi": _f(s.gain_dbi),
            "sensing_range_m": _f(s.range_m), "threshold_dbm": _f(s.threshold_dbm),
            "theta_min_deg": _f(math.degrees(s.theta_min))}


def _objective(plan: Plan) -> dict[str, Any]:
    return {"weights": [_f(w) for w in plan.weights],
            **{k: _f(v, 9) for k, v in plan.metrics.as_dict().items()}}


def _generator() -> dict[str, str]:
    return {"package": "emitter-patrol", "version": package_version()}


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    """The plan as the plain data written to ``plan.yaml``."""
    out: dict[str, Any] = {
        "version": PLAN_VERSION,
        "generator": _generator(),
        "map": _rounded_map(plan.world.to_dict()),
        "sensing": _sensing(plan.sensing),
        "objective": _objective(plan),
        "robots": _robots(plan),
        "seed": plan.seed,
        "search": plan.search,
    }
    if plan.constraints is not None:
        out["constraints"] = plan.constraints
    if plan.investigates is not None:
        out["investigates"] = plan.investigates
    return out


def schedule_plan_to_dict(phases: Sequence[Plan], transits: Sequence[Any],
                          schedule: dict[str, Any], search: dict[str, Any]) -> dict[str, Any]:
    """A schedule of phases as the plain data of ``plan.yaml`` version 2.

    Parameters
    ----------
    phases
        One plan per phase, in driving order, all on the same map and sensing.
    transits
        Objects with ``robot``, ``from_phase``, ``to_phase`` and ``waypoints`` (k, 2).
    schedule
        ``{method, phases, tau, target_tau, laps, speed_m_s, duration_s}``.
    search
        How the phases were found (deterministic fields only).
    """
    first = phases[0]
    out: dict[str, Any] = {
        "version": SCHEDULE_PLAN_VERSION,
        "generator": _generator(),
        "map": _rounded_map(first.world.to_dict()),
        "sensing": _sensing(first.sensing),
        "schedule": {k: (_f(v, 9) if isinstance(v, float) else v) for k, v in schedule.items()},
        "phases": [{"index": k, "objective": _objective(p), "robots": _robots(p)}
                   for k, p in enumerate(phases)],
        "transits": [{"robot": t.robot, "from_phase": int(t.from_phase),
                      "to_phase": int(t.to_phase),
                      "waypoints": [[_f(x), _f(y)] for x, y in np.asarray(t.waypoints)]}
                     for t in transits],
        "seed": first.seed,
        "search": search,
    }
    if first.constraints is not None:
        out["constraints"] = first.constraints
    return out


def _dump(data: dict[str, Any]) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)


def dump_plan(plan: Plan) -> str:
    """``plan.yaml`` text: block style, keys in contract order."""
    return _dump(plan_to_dict(plan))


def dump_schedule_plan(phases: Sequence[Plan], transits: Sequence[Any],
                       schedule: dict[str, Any], search: dict[str, Any]) -> str:
    """``plan.yaml`` version 2 text (:func:`schedule_plan_to_dict`), block style."""
    return _dump(schedule_plan_to_dict(phases, transits, schedule, search))


def write_plan(plan: Plan, path: str | Path) -> Path:
    """Write ``plan.yaml`` atomically (:func:`dump_plan`'s text); returns ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from geometry import Patrol, Sensing, map_from_polygons
    >>> from objectives import metrics
    >>> world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]])
    >>> patrols = [Patrol("tri", (15.0, 10.0), 0.0, 6.0)]
    >>> sensing, weights = Sensing.default("omni"), (2.0, 1.0, 1.0, 0.25)
    >>> plan = Plan.from_patrols(world, sensing, weights,
    ...                          metrics(patrols, world, sensing, weights), patrols, seed=0)
    >>> with tempfile.TemporaryDirectory() as out:
    ...     text = write_plan(plan, Path(out) / "plan.yaml").read_text()
    >>> text.splitlines()[0], text == dump_plan(plan)
    ('version: 1', True)
    """
    return atomic_write_text(path, dump_plan(plan))
