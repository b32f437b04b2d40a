"""Investigation: plan a second placement of the same swarm around an estimate.

A first patrol ends with an estimate (``localize-emitter --json``): a fix with its
covariance, or only a credible region.  :func:`design_investigation` places the same robots
so that the next fix *inside that estimate* is as precise as the line geometry allows
(:class:`objectives.investigation.InvestigationObjective`): DE over the centroids near the
estimate, then, as for every plan, a casadi polish kept only if the exact objective
improves.  The plan is a version 1 ``plan.yaml`` with an ``investigates`` record holding
the estimate it was planned for.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import mapping, shape
from shapely.geometry.base import BaseGeometry

from geometry import Map, Sensing
from geometry.errors import InputError, describe
from geometry.sensing import SHAPE_SIDES, edge_length_bounds
from objectives import Metrics, PatrolObjective
from objectives.investigation import InvestigationObjective

from .design import (DEFAULT_WEIGHTS, DesignOptions, DesignResult, constraints_record,
                     search_record, separation_for)
from .plan import Plan
from .search import Progress, SearchResult, search_de

__all__ = ["DEFAULT_POINTS", "InvestigationTarget", "default_investigation_maxiter",
           "design_investigation", "load_target", "target_from_estimate"]

#: Points that summarise an estimate for the objective.
DEFAULT_POINTS = 128
#: r0 of the precision score, metres: about the fix error the second pass aims for.
DEFAULT_RESOLUTION_M = 0.5
#: Mahalanobis radius of the region drawn around a fix given without a region (99 %).
_FIX_RADIUS = math.sqrt(-2.0 * math.log(0.01))
_ROUND = 3  # decimals of the region's coordinates in plan.yaml


@dataclass(frozen=True)
class InvestigationTarget:
    """Where the emitter can be, as the investigation objective sees it.

    Attributes
    ----------
    region
        The area to investigate (map frame, inside M): the estimate's credible region, or
        the 99 % ellipse of a fix given without one.
    points, weights
        (K, 2) points of the region and their weights (sum 1): uniform over a region, the
        fix's Gaussian density when there is a fix with a covariance.
    fix
        The estimate's fix (x, y), or None.
    covariance
        Its 2 × 2 covariance, or None.
    record
        The estimate as ``plan.yaml``'s ``investigates.estimate`` holds it.
    source
        Where the estimate came from (a file name), for messages.
    """

    region: BaseGeometry
    points: np.ndarray
    weights: np.ndarray
    fix: tuple[float, float] | None
    covariance: np.ndarray | None
    record: dict[str, Any]
    source: str


def _number(source: str, field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(source, field, "a finite number", describe(value))
    return float(value)


def _covariance(source: str, value: object) -> np.ndarray:
    try:
        cov = np.array(value, dtype=float)
    except (TypeError, ValueError):
        cov = np.full((1,), np.nan)
    if (cov.shape != (2, 2) or not np.all(np.isfinite(cov))
            or abs(cov[0, 1] - cov[1, 0]) > 1e-9 * max(1.0, abs(cov).max())
            or np.linalg.eigvalsh(cov).min() <= 0):
        raise InputError(source, "covariance", "a symmetric positive definite 2 x 2 matrix "
                         "(m^2)", describe(value))
    return cov


def _region(source: str, value: object, world: Map) -> BaseGeometry:
    if not isinstance(value, Mapping) or value.get("type") not in ("Polygon", "MultiPolygon"):
        raise InputError(source, "region", "a GeoJSON Polygon or MultiPolygon",
                         describe(value))
    try:
        geom = shape(value)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError,
            shapely.errors.ShapelyError):
        raise InputError(source, "region", "GeoJSON polygon coordinates [[[x, y], ...]]",
                         describe(value.get("coordinates"))) from None
    if geom.is_empty or not geom.is_valid:
        geom = shapely.make_valid(geom)
    inside = geom.intersection(world.free)
    if inside.area <= 0:
        raise InputError(source, "region", "a region that meets the map's free space",
                         f"a region of {geom.area:.3g} m2 outside it")
    return inside


def _ellipse(fix: tuple[float, float], cov: np.ndarray, world: Map) -> BaseGeometry:
    """The fix's 99 % ellipse, inside M (at least a 0.5 m disc: a region to look at)."""
    vals, vecs = np.linalg.eigh(cov)
    t = np.linspace(0.0, 2 * math.pi, 72, endpoint=False)
    axes = _FIX_RADIUS * np.sqrt(np.maximum(vals, 0.0))
    ring = np.asarray(fix) + (np.stack([axes[0] * np.cos(t), axes[1] * np.sin(t)], 1) @ vecs.T)
    area = shapely.Polygon(ring).union(shapely.Point(fix).buffer(0.5)).intersection(world.free)
    return area if area.area > 0 else shapely.Point(fix).buffer(0.5).intersection(world.free)


def _region_points(region: BaseGeometry, n_points: int) -> np.ndarray:
    """About ``n_points`` points of a regular grid inside ``region`` (finer for thin ones),
    plus one point inside every part the grid misses."""
    x0, y0, x1, y1 = region.bounds
    step = math.sqrt(region.area / n_points)
    pts = np.empty((0, 2))
    for _ in range(6):
        xs = np.arange(x0 + step / 2, x1, step)
        ys = np.arange(y0 + step / 2, y1, step)
        gx, gy = np.meshgrid(xs, ys)
        keep = shapely.contains_xy(region, gx.ravel(), gy.ravel())
        pts = np.column_stack([gx.ravel()[keep], gy.ravel()[keep]])
        if len(pts) >= n_points // 2:
            break
        step /= 2.0
    parts = getattr(region, "geoms", [region])
    extra = [np.array(part.representative_point().coords[0]) for part in parts
             if part.area > 0 and not shapely.contains_xy(part, pts[:, 0], pts[:, 1]).any()]
    return np.vstack([pts, *extra]) if extra else pts


def target_from_estimate(estimate: Mapping[str, Any], world: Map, *, source: str = "estimate",
                         n_points: int = DEFAULT_POINTS) -> InvestigationTarget:
    """The investigation target of one estimate object (``localize-emitter --json``).

    Parameters
    ----------
    estimate
        One estimate object: its ``region`` (GeoJSON, map frame) and, when ``success`` is
        true, its fix ``x``, ``y`` and ``covariance``.  Other fields are kept in the record.
    world
        The map the investigation is planned on.
    source
        Names the estimate in messages (the file's path).
    n_points
        About how many points summarise the region.

    Returns
    -------
    InvestigationTarget

    Raises
    ------
    InputError
        Naming ``source`` and the field, for an estimate with neither a region nor a fix
        with its covariance, or with a malformed one.

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> world = map_from_polygons([[0, 0], [20, 0], [20, 10], [0, 10]])
    >>> square = {"type": "Polygon", "coordinates": [[[4, 4], [6, 4], [6, 6], [4, 6], [4, 4]]]}
    >>> t = target_from_estimate({"success": False, "region": square}, world, n_points=16)
    >>> len(t.points), round(float(t.weights.sum()), 9), t.fix
    (16, 1.0, None)
    """
    if not isinstance(estimate, Mapping):
        raise InputError(source, "", "one estimate object (localize-emitter --json)",
                         describe(estimate))
    if isinstance(n_points, bool) or not isinstance(n_points, int) or n_points < 1:
        raise InputError("target_from_estimate", "n_points", "an integer >= 1",
                         describe(n_points))
    fix = cov = None
    if estimate.get("success") is True:
        fix = (_number(source, "x", estimate.get("x")), _number(source, "y", estimate.get("y")))
        cov = _covariance(source, estimate.get("covariance"))
    raw_region = estimate.get("region")
    if raw_region is not None:
        region = _region(source, raw_region, world)
    elif fix is not None and cov is not None:
        region = _ellipse(fix, cov, world)
    else:
        raise InputError(source, "region", "a region, or success true with x, y and "
                         "covariance", "neither (no region and no fix)")
    points = _region_points(region, n_points)
    weights = np.ones(len(points))
    if fix is not None and cov is not None:
        d = points - np.asarray(fix)
        m2 = np.einsum("ki,ij,kj->k", d, np.linalg.inv(cov), d)
        weights = np.exp(-0.5 * np.minimum(m2, 700.0))
        if not weights.sum() > 0:
            weights = np.ones(len(points))
    record = _record(estimate, region)
    return InvestigationTarget(region, points, weights / weights.sum(), fix, cov, record,
                               source)


def _rounded(value: Any) -> Any:
    """Floats rounded to micrometres (plan.yaml is read by people too), recursively."""
    if isinstance(value, float):
        return round(value, 6)
    if isinstance(value, Mapping):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    return value


def _record(estimate: Mapping[str, Any], region: BaseGeometry) -> dict[str, Any]:
    """The estimate as ``investigates.estimate`` keeps it: its fields, the region rounded."""
    out: dict[str, Any] = {}
    for key in ("log", "success", "x", "y", "covariance", "cep50_m", "reason",
                "region_area_m2", "posterior", "estimator"):
        if key in estimate:
            out[key] = _rounded(estimate[key])
    rounded = shapely.set_precision(region, 10.0 ** -_ROUND)
    out["region"] = json.loads(json.dumps(mapping(rounded)))
    return out


def load_target(path: str | os.PathLike[str], world: Map, *,
                n_points: int = DEFAULT_POINTS) -> InvestigationTarget:
    """Read an estimate file (one JSON object, as ``localize-emitter --json`` writes it).

    Raises
    ------
    InputError
        Naming the file: unreadable, not JSON, not exactly one object, or an unusable
        estimate (:func:`target_from_estimate`).
    """
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(name, "", "a readable UTF-8 JSON file",
                         type(exc).__name__ + (f" ({exc.strerror})"
                                               if getattr(exc, "strerror", None) else "")
                         ) from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    try:
        data = json.loads(text) if len(lines) != 1 else json.loads(lines[0])
    except json.JSONDecodeError as exc:
        many = len(lines) > 1 and all(ln.lstrip().startswith("{") for ln in lines)
        found = (f"{len(lines)} JSON lines (one estimate per log; use --fuse, or keep one)"
                 if many else f"invalid JSON at line {exc.lineno}, column {exc.colno}")
        raise InputError(name, "", "one JSON estimate object", found) from None
    return target_from_estimate(data, world, source=name, n_points=n_points)


def default_investigation_maxiter(sensing: Sensing) -> int:
    """DE generations of an investigation: the problem is local, so fewer than a plan's.

    On the paper map DE gains little after these (omni −0.7536 at 60 generations against
    −0.7552 at 80; directional −0.858 at 40 and at 60), and the casadi polish then gains more
    per second than further generations."""
    return 60 if sensing.antenna == "omni" else 40


def _box(world: Map, shapes: Sequence[str], sensing: Sensing,
         region: BaseGeometry) -> tuple[float, float, float, float]:
    """Centroids from which a route can still see the region: its bounds grown by the
    sensing range and the largest circumradius, inside the map's bounds."""
    reach = sensing.range_m
    for s in shapes:
        n = SHAPE_SIDES[s]
        _, hi = edge_length_bounds(s, sensing.antenna, sensing.range_m)
        reach = max(reach, sensing.range_m + hi / (2 * math.sin(math.pi / n)))
    x0, y0, x1, y1 = region.bounds
    mx0, my0, mx1, my1 = world.bounds
    return (max(x0 - reach, mx0), max(y0 - reach, my0), min(x1 + reach, mx1),
            min(y1 + reach, my1))


def design_investigation(world: Map, shapes: Sequence[str], sensing: Sensing,
                         target: InvestigationTarget, *, clearance: float = 0.5,
                         separation: float | None = None, clearance_rule: str = "exact",
                         resolution_m: float = DEFAULT_RESOLUTION_M,
                         options: DesignOptions = DesignOptions(),
                         callback: Callable[[Progress], bool | None] | None = None
                         ) -> DesignResult:
    """Place the swarm so that its next fix inside ``target`` is as precise as possible.

    Parameters
    ----------
    world, shapes, sensing
        The map, one patrol shape per robot, the receiver model (the same swarm as the
        patrol that gave the estimate).
    target
        Where the emitter can be (:func:`target_from_estimate`, :func:`load_target`).
    clearance, separation, clearance_rule
        The route rules, as :func:`planner.design`.
    resolution_m
        r0 of the precision score (:mod:`objectives.investigation`).
    options
        Search and refinement knobs; ``maxiter`` None gives
        :func:`default_investigation_maxiter`.
    callback
        Called after each DE generation; return True to stop.

    Returns
    -------
    DesignResult
        Its plan is version 1, with the usual metrics (α..τ, under the default weights)
        and an ``investigates`` record: the estimate, the points, the expected precision
        before and after refinement and the share of the target's weight whose q ≥ ½.

    Notes
    -----
    Minimises ``−Σ w_k q(p_k) + η`` (:class:`~objectives.investigation.InvestigationObjective`)
    by DE from a start population whose routes keep the rules, over centroids near the
    target; with ``options.refine == "casadi"`` IPOPT polishes a smooth version of it
    (:func:`planner.refine.refine_investigation`), kept only if the exact objective
    improves.  The same inputs give the same plan whatever ``options.workers`` is.
    """
    separation = separation_for(clearance, separation)
    objective = InvestigationObjective(world, tuple(shapes), sensing, target.points,
                                       target.weights, clearance, separation, clearance_rule,
                                       resolution_m, _box(world, shapes, sensing, target.region))
    maxiter = (options.maxiter if options.maxiter is not None
               else default_investigation_maxiter(sensing))
    found = search_de(objective, seed=options.seed, maxiter=maxiter, popsize=options.popsize,
                      workers=options.workers, init="feasible", callback=callback)
    x = found.x
    start = objective.scores(x)[0]
    final, status, improved = start, "not run", False
    if options.refine == "casadi":
        from .refine import refine_investigation  # noqa: PLC0415 - casadi only when asked for

        refined = refine_investigation(objective, x, max_iter=options.refine_maxiter)
        status, improved = refined.status, bool(refined.improved)
        if improved:
            x = refined.x
            final = objective.scores(x)[0]
    if not final.f <= start.f:
        raise RuntimeError("refinement returned a worse exact objective")
    return _result(world, sensing, objective, target, options, maxiter, found, x, start, final,
                   status, improved)


def _result(world: Map, sensing: Sensing, objective: InvestigationObjective,
            target: InvestigationTarget, options: DesignOptions, maxiter: int,
            found: SearchResult, x: np.ndarray, start: Any, final: Any, status: str,
            improved: bool) -> DesignResult:
    """The plans (search alone, and final) and their records."""
    rules = constraints_record(objective.clearance, objective.separation,
                               objective.clearance_rule)
    inner = objective.patrol_objective
    scored = PatrolObjective(world, inner.shapes, sensing, DEFAULT_WEIGHTS, inner.clearance,
                             inner.separation, inner.clearance_rule)
    record = search_record(options, maxiter, "feasible", found, start.f)

    def plan_of(xv: np.ndarray, metrics: Metrics, score: Any, search: dict[str, Any]) -> Plan:
        investigates = {"estimate": target.record, "source": os.path.basename(target.source),
                        "points": int(len(target.points)),
                        "resolution_m": objective.resolution_m,
                        "expected_precision": round(score.score, 6),
                        "covered": round(score.covered, 6)}
        return Plan.from_patrols(world, sensing, DEFAULT_WEIGHTS, metrics,
                                 objective.decode(xv), seed=options.seed, search=search,
                                 constraints=rules, investigates=investigates)

    # The usual metrics (GEOS, slow for directional sensing) once per distinct placement.
    m_search = scored.metrics(found.x)
    search_plan = plan_of(found.x, m_search, start, record)
    plan = search_plan
    if options.refine == "casadi":
        record = {**record, "method": "de+casadi", "refine_status": status,
                  "refine_improved": improved, "f_final": round(final.f, 9),
                  "refine_maxiter": options.refine_maxiter}
        plan = plan_of(x, scored.metrics(x) if improved else m_search, final, record)
    return DesignResult(plan, found, start.f, final.f, status, improved, search_plan)
