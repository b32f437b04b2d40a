"""Patrol schedules: several placements (phases) of one swarm that cover a site in turn.

A phase is a placement of the whole swarm, the same robots and shapes.  The swarm patrols
phase 0 for ``laps`` laps, transits, patrols phase 1, and so on; the schedule's coverage is
τ_schedule = area(∪ T_phase ∩ M) / area(M).  Two ways to choose the phases
(:data:`METHODS`):

* ``voronoi``, the paper's proposal (divide and conquer): M is split into N centroidal
  Voronoi cells (:func:`planner.partition.voronoi_cells`) and each cell gets a placement,
  designed by :func:`planner.design` on the *phase region* (the cell grown by ``margin``,
  clipped to M).  The phase region is the map of that design: its free space is inside M, so
  every route, grown by the clearance, stays in M; the margin lets a route sit across the
  cell's border, where its triangulated region still reaches into the cell.  The cells are
  independent, so they are planned in parallel;
* ``residual``: greedy.  Phase k is designed on M minus the core of what phases 0..k-1
  triangulate (the covered region shrunk by ``margin``), so that its objective counts what
  the earlier phases left, plus a band of ``margin`` around it; one phase after another.

``phases=None`` (auto) looks for a count of phases that reaches ``target_tau``, at most
``max_phases`` (voronoi: it tries growing counts, each predicted from the coverage seen so
far by :func:`_next_count` and reached by splitting the worst-covered cells,
:func:`_auto_count`; residual: it adds phases until the target is reached); when none
does, the best schedule found is returned with ``reached=False`` and a note (``plan-routes`` prints it as a warning).  The phases are
then ordered for short transits (:func:`order_phases`) and each robot gets a transit from
each phase to the next (:func:`transits_between`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import shapely
from scipy.sparse.csgraph import connected_components
from shapely.geometry import Polygon

from geometry import InputError, Map, Sensing
from geometry.errors import describe
from geometry.maps.model import polygonal
from geometry.observations import coverage
from objectives import metrics

from .design import DesignOptions, default_maxiter, design, fits_map, separation_for
from .partition import voronoi_cells
from .plan import Plan, dump_schedule_plan
from .phase_order import Transit, order_phases, transits_between
from .phase_runner import phase_runner
from .transit import TransitSpace

__all__ = ["METHODS", "DEFAULT_METHOD", "ScheduleOptions", "Transit", "Schedule",
           "schedule_tau", "order_phases", "transits_between", "plan_schedule", "dump_schedule"]

#: The phase methods :func:`plan_schedule` knows.
METHODS = ("voronoi", "residual")
#: The method of ``plan-routes --phase-method`` by default (benchmarks/RESULTS.md, "Issue 13:
#: schedules", says why).
DEFAULT_METHOD = "voronoi"

#: A phase region that small (m²) is not worth a placement.
_MIN_REGION = 1.0


@dataclass(frozen=True)
class ScheduleOptions:
    """The knobs of a schedule.

    Attributes
    ----------
    phases
        Number of phases, or None for auto (the fewest reaching ``target_tau``).
    method
        ``"voronoi"`` or ``"residual"`` (:data:`METHODS`).
    target_tau
        τ_schedule that auto aims for, in (0, 1].
    max_phases
        Most phases auto tries.
    laps
        Laps the swarm drives in each phase before it moves on.
    speed
        Driving speed, m/s (the simulator's 0.5 m/s by default), for ``duration_s``.
    margin
        How far (m) a phase region reaches beyond its voronoi cell, or how deep the
        residual method shrinks the covered region; None: half the sensing range.

    Raises
    ------
    InputError
        Naming ``ScheduleOptions`` and the keyword.
    """

    phases: int | None = None
    method: str = DEFAULT_METHOD
    target_tau: float = 0.9
    max_phases: int = 8
    laps: int = 1
    speed: float = 0.5
    margin: float | None = None

    def __post_init__(self) -> None:
        def bad(name: str, expected: str) -> InputError:
            return InputError("ScheduleOptions", name, expected, describe(getattr(self, name)))

        if self.method not in METHODS:
            raise bad("method", " or ".join(METHODS))
        for name in ("max_phases", "laps") + (("phases",) if self.phases is not None else ()):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise bad(name, "an integer >= 1")
        t = self.target_tau
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0.0 < t <= 1.0:
            raise bad("target_tau", "a number in (0, 1]")
        if not (isinstance(self.speed, (int, float)) and math.isfinite(self.speed)
                and self.speed > 0):
            raise bad("speed", "a speed > 0 m/s")
        if self.margin is not None and not (math.isfinite(self.margin) and self.margin >= 0):
            raise bad("margin", "a distance >= 0 m")


@dataclass(frozen=True)
class Schedule:
    """A designed schedule.

    Attributes
    ----------
    phases
        One plan per phase, in driving order (phase k is ``phases[k]``); every plan is on
        the whole map, with its metrics on the whole map.
    transits
        Per consecutive pair of phases, one transit per robot, in robot order.
    method, laps, speed, target_tau
        As in :class:`ScheduleOptions`.
    tau
        τ_schedule of the phases.
    reached
        Whether ``tau >= target_tau``.
    notes
        Remarks for people (a target not reached, transits drawn straight, ...).
    """

    phases: tuple[Plan, ...]
    transits: tuple[Transit, ...]
    method: str
    tau: float
    target_tau: float
    laps: int
    speed: float
    reached: bool
    notes: tuple[str, ...] = ()
    search: dict[str, Any] = field(default_factory=dict)

    @property
    def world(self) -> Map:
        return self.phases[0].world

    @property
    def duration_s(self) -> float:
        """Mission time at ``speed``: each phase lasts its longest robot's laps, each move
        its longest transit (the swarm starts a phase together; turns are not counted)."""
        patrol = sum(max(r.patrol.n * r.patrol.edge_length for r in p.robots)
                     for p in self.phases)
        moves: dict[tuple[int, int], float] = {}
        for t in self.transits:
            key = (t.from_phase, t.to_phase)
            moves[key] = max(moves.get(key, 0.0), t.length)
        return float((self.laps * patrol + sum(moves.values())) / self.speed)


# --------------------------------------------------------------------------- coverage


def _covered(plans: Sequence[Plan]) -> shapely.Geometry:
    """∪ T_phase ∩ M of some phases."""
    if not plans:
        return Polygon()
    free = plans[0].world.free
    joints = [coverage([r.patrol for r in p.robots], p.sensing).joint for p in plans]
    return shapely.intersection(shapely.union_all(joints), free)


def schedule_tau(plans: Sequence[Plan]) -> float:
    """τ_schedule = area(∪ T_phase ∩ M) / area(M) of some phases (0 for none)."""
    if not plans:
        return 0.0
    return float(_covered(plans).area / plans[0].world.area)


# --------------------------------------------------------------------------- one phase


def _largest(geom: shapely.Geometry) -> Polygon:
    parts = [g for g in getattr(polygonal(geom), "geoms", [geom]) if isinstance(g, Polygon)]
    return max(parts, key=lambda g: g.area) if parts else Polygon()


def drivable(world: Map, space: TransitSpace) -> shapely.Geometry:
    """The part of M whose routes the transits can join, with the transits' clearance.

    The transit grid of ``space`` falls apart where passages are too narrow for it; M minus
    the neighbourhood of every part but the largest (grown by the clearance and three grid
    cells, which covers the points a route could hold there) is kept, so that a transit
    exists between any two routes planned inside it.  M itself when the grid is in one
    piece.
    """
    nodes = np.asarray(space.nodes)
    if len(nodes) == 0:
        return world.free
    count, labels = connected_components(space.graph, directed=False)
    if count <= 1:
        return world.free
    big = int(np.argmax(np.bincount(labels)))
    # One disc per node, then their union: GEOS buffers a MultiPoint of a few hundred
    # points some 200× slower (8 s on the cluttered site) for the same polygon.
    discs = shapely.buffer(shapely.points(nodes[labels != big]),
                           space.clearance + 3.0 * space.cell, quad_segs=2)
    cut = shapely.union_all(discs)
    return polygonal(shapely.difference(world.free, cut))


def region_map(world: Map, region: shapely.Geometry) -> Map:
    """The map of a phase's design: the largest part of ``region`` ∩ M as its free space."""
    free = _largest(shapely.intersection(region, world.free))
    free = shapely.orient_polygons(free)
    return Map(boundary=shapely.box(*free.bounds), obstacles=(), free=free,
               geo_origin=world.geo_origin, source=f"{world.source} (phase region)",
               resolution=world.resolution)


@dataclass(frozen=True)
class _PhaseJob:
    """Everything one phase's design needs; picklable, for the process pool or Dask."""

    world: Map
    region: Map
    shapes: tuple[str, ...]
    sensing: Sensing
    weights: tuple[float, float, float, float]
    clearance: float
    separation: float
    options: DesignOptions


def _fits(job: _PhaseJob) -> bool:
    return all(fits_map(s, job.region, job.sensing, job.clearance)[0] for s in job.shapes)


def _design_phase(job: _PhaseJob) -> Plan:
    """The placement designed on the phase region, scored on the whole map."""
    result = design(job.region, job.shapes, job.sensing, job.weights, clearance=job.clearance,
                    separation=job.separation, options=job.options)
    patrols = [r.patrol for r in result.plan.robots]
    m = metrics(patrols, job.world, job.sensing, job.weights, clearance=job.clearance,
                separation=job.separation)
    return Plan.from_patrols(job.world, job.sensing, job.weights, m, patrols,
                             seed=job.options.seed, search=result.plan.search,
                             constraints=result.plan.constraints)


Runner = Callable[[Sequence[_PhaseJob]], list[Plan]]


def _job(world: Map, region: shapely.Geometry, shapes: Sequence[str], sensing: Sensing,
         weights: Sequence[float], clearance: float, separation: float,
         options: DesignOptions, reach: shapely.Geometry | None = None) -> _PhaseJob | None:
    """The phase's design job on ``region`` ∩ ``reach``, or None when that is too small or
    the swarm does not fit it."""
    sub = region_map(world, region if reach is None else shapely.intersection(region, reach))
    if sub.free.is_empty or sub.area < _MIN_REGION:
        return None
    w = tuple(float(v) for v in weights)
    job = _PhaseJob(world, sub, tuple(shapes), sensing, (w[0], w[1], w[2], w[3]),
                    float(clearance), float(separation), options)
    return job if _fits(job) else None


# --------------------------------------------------------------------------- methods


def _voronoi(world: Map, n: int, make: Callable[[shapely.Geometry, int], _PhaseJob | None],
             margin: float, run: Runner) -> list[Plan]:
    """One placement per centroidal Voronoi cell (cells grown by ``margin``), in parallel."""
    cells = voronoi_cells(world, n, seed=0).cells
    return [p for _, p in _design_cells(world, cells, make, margin, run, 0, n == 1)]


#: Seed indices of the phases that split cells get, after those of fresh partitions
#: (0 .. 2n: cells and their retries), so that no two designs of one schedule share a seed.
_SPLIT_SEEDS = 100_000


def _design_cells(world: Map, cells: Sequence[shapely.Geometry],
                  make: Callable[[shapely.Geometry, int], _PhaseJob | None], margin: float,
                  run: Runner, first: int, whole: bool = False
                  ) -> list[tuple[int, Plan]]:
    """(k, placement) for each cell k of ``cells`` that gets a placement keeping the rules.

    Cell k is designed with seed index ``first + k`` (``whole``: on all of M).
    """
    jobs, owners = [], []
    for k, cell in enumerate(cells):
        job = make(shapely.buffer(cell, margin), first + k) if not whole \
            else make(world.free, first + k)
        # A cell the swarm does not fit: plan on the whole map around it instead.
        job = job or make(shapely.buffer(cell, 4 * margin + 1.0), first + k) \
            or make(world.free, first + k)
        if job is not None:
            jobs.append(job)
            owners.append(k)
    plans = run(jobs)
    # A design that ends with routes breaking the rules (η > 0; the cell was too tight for
    # the search) is planned again on the whole map; if that fails too, the phase is left out
    # (no robot could drive it).
    again = [k for k, p in enumerate(plans) if p.metrics.eta != 0.0]
    if again:
        retry = [(k, make(world.free, first + len(cells) + k)) for k in again]
        retry = [(k, j) for k, j in retry if j is not None]
        for (k, _), p in zip(retry, run([j for _, j in retry])):
            plans[k] = p
    return [(c, p) for c, p in zip(owners, plans) if p.metrics.eta == 0.0]


def _split_worst(world: Map, done: list[tuple[shapely.Geometry, Plan]], k: int,
                 make: Callable[[shapely.Geometry, int], _PhaseJob | None], margin: float,
                 run: Runner, first: int) -> list[tuple[shapely.Geometry, Plan]]:
    """``done`` (cell, placement) with its ``k`` cells of most untriangulated area split.

    The two halves of each (a 2-cell centroidal partition of the cell) get fresh placements
    (seed indices from ``first``) that replace the cell's; the other phases are kept as they
    are, so a larger count costs two designs per split instead of a whole new partition.  A
    cell neither of whose halves gets a placement keeping the rules keeps its own.
    """
    covered = _covered([p for _, p in done])
    left = [shapely.difference(shapely.intersection(c, world.free), covered).area
            for c, _ in done]
    worst = sorted(range(len(done)), key=lambda i: (-left[i], i))[:k]
    halves, parent = [], []
    for i in worst:
        sub = region_map(world, done[i][0])
        if sub.free.is_empty or sub.area < 2 * _MIN_REGION:
            continue
        for half in voronoi_cells(sub, 2, seed=0).cells:
            halves.append(half)
            parent.append(i)
    designed = _design_cells(world, halves, make, margin, run, first)
    replaced = {parent[j] for j, _ in designed}
    return ([d for i, d in enumerate(done) if i not in replaced]
            + [(halves[j], p) for j, p in designed])


def _residual(world: Map, n: int, make: Callable[[shapely.Geometry, int], _PhaseJob | None],
              margin: float, run: Runner, done: list[Plan], target: float | None) -> list[Plan]:
    """Phases one after another, each on M minus the core of what earlier ones cover.

    Extends ``done`` (the phases of an earlier, shorter run) up to ``n`` phases, or until
    τ_schedule reaches ``target``.
    """
    plans = list(done)
    while len(plans) < n and (target is None or schedule_tau(plans) < target):
        covered = _covered(plans)
        core = shapely.buffer(covered, -margin) if plans else Polygon()
        core = shapely.simplify(core, 0.05)
        region = shapely.difference(world.free, core)
        job = make(region, len(plans))
        if job is None:
            break
        plans += run([job])
    return plans


# --------------------------------------------------------------------------- facade


def plan_schedule(world: Map, shapes: Sequence[str], sensing: Sensing,
                  weights: Sequence[float], *, clearance: float = 0.5,
                  separation: float | None = None,
                  options: DesignOptions = DesignOptions(),
                  schedule: ScheduleOptions = ScheduleOptions(),
                  scheduler: Any = None) -> Schedule:
    """Design a schedule of phases that covers ``world`` in turn.

    Parameters
    ----------
    world
        The map M.
    shapes, sensing, weights, clearance, separation
        As for :func:`planner.design`; every phase uses the same swarm and route rules.
    options
        The design knobs of every phase.  Phase k uses seed ``options.seed + k``, and the
        start population is ``"feasible"`` unless ``options.init`` says otherwise;
        ``options.workers`` processes plan the voronoi cells side by side (each cell's
        search then runs in one process), or score each generation of a residual phase.
    schedule
        Phases, method, target, laps and speed.
    scheduler
        A Dask scheduler address or ``distributed.Client`` for the voronoi cells.

    Returns
    -------
    Schedule
        The phases in driving order, the transits, τ_schedule and whether the target was
        reached (with auto; a fixed ``phases`` sets ``reached`` against ``target_tau`` too).

    Raises
    ------
    InputError
        Naming ``check_fits`` and ``shapes`` when the swarm fits nowhere in the map, or
        ``transit_path``'s error when a robot cannot drive from one phase to the next.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 12], [0, 12]])
    >>> s = plan_schedule(world, ["sq"], Sensing.default("omni"), (2.0, 1.0, 1.0, 0.25),
    ...                   options=DesignOptions(maxiter=3, popsize=8, refine="none"),
    ...                   schedule=ScheduleOptions(phases=2, method="voronoi"))
    >>> len(s.phases), len(s.transits), 0.0 < s.tau <= 1.0
    (2, 1, True)
    """
    margin = schedule.margin if schedule.margin is not None else 0.5 * sensing.range_m
    sep = separation_for(clearance, separation)
    space = TransitSpace.build(world, clearance)
    reach = drivable(world, space)
    inner = replace(options, workers=1) if schedule.method == "voronoi" else options
    if options.init is None:
        # A phase region is cluttered (walls, cells' borders, covered cores): a start of
        # routes inside it finds feasible placements that a Latin hypercube mostly misses.
        inner = replace(inner, init="feasible")

    def make(region: shapely.Geometry, k: int) -> _PhaseJob | None:
        return _job(world, region, shapes, sensing, weights, clearance, sep,
                    replace(inner, seed=options.seed + k), reach)

    run = phase_runner(_design_phase, options.workers if schedule.method == "voronoi" else 1,
                       scheduler)
    first = make(world.free, 0)
    if first is None:
        from .design import check_fits  # noqa: PLC0415 - only to word the error

        check_fits(shapes, world, sensing, clearance, map_name=world.source or "the map")
        raise InputError("check_fits", "shapes", "a swarm that fits the map", "none fits")
    tried: list[dict[str, Any]] = []
    if schedule.method == "residual":
        target = schedule.target_tau if schedule.phases is None else None
        best = _residual(world, schedule.phases or schedule.max_phases, make, margin, run,
                         run([first]), target)
        tried.append({"phases": len(best), "tau": round(schedule_tau(best), 9)})
        return _finish(best, schedule, space, tried)
    if schedule.phases is not None and schedule.phases > 1:
        best = _voronoi(world, schedule.phases, make, margin, run)
        tried.append({"phases": len(best), "tau": round(schedule_tau(best), 9)})
        return _finish(best, schedule, space, tried)
    if schedule.phases is not None:
        best = run([first])
        tried.append({"phases": 1, "tau": round(schedule_tau(best), 9)})
        return _finish(best, schedule, space, tried)
    # Auto's single placement only sets the first count (target / τ₁), and a third of the
    # budget does that (a lower τ₁ asks for more cells, never too few); it is designed at
    # the full budget when one placement may be the answer.
    full = options.maxiter if options.maxiter is not None else default_maxiter(sensing)
    pilot = replace(first, options=replace(first.options, maxiter=max(1, full // 3)))
    best = run([pilot])
    tried.append({"phases": 1, "tau": round(schedule_tau(best), 9),
                  "maxiter": pilot.options.maxiter})
    if schedule_tau(best) >= schedule.target_tau or schedule.max_phases == 1:
        single = run([first])
        tried.append({"phases": 1, "tau": round(schedule_tau(single), 9)})
        best = single if schedule_tau(single) >= schedule_tau(best) else best
    best = _auto_count(world, best, schedule, make, margin, run, tried)
    return _finish(best, schedule, space, tried)


def _auto_count(world: Map, single: list[Plan], schedule: ScheduleOptions,
                make: Callable[[shapely.Geometry, int], _PhaseJob | None], margin: float,
                run: Runner, tried: list[dict[str, Any]]) -> list[Plan]:
    """Auto's count search after the single placement ``single`` (voronoi).

    ⌈target / τ₁⌉ cells first (the phases ``--phases`` that count would design); then,
    while the target is missed, the count :func:`_next_count` predicts, reached by
    splitting the cells with most untriangulated area (:func:`_split_worst`), or by a fresh
    partition when that would split every cell.  Appends each schedule tried to ``tried``;
    returns the first that reaches the target, else the one with the highest τ_schedule.
    """
    best, target = single, schedule.target_tau
    tau, done = schedule_tau(single), None
    n, seeds = 1, _SPLIT_SEEDS
    while tau < target and n < schedule.max_phases:
        m = _next_count(n, tau, schedule)
        if done is None or m - len(done) >= len(done):
            cells = voronoi_cells(world, m, seed=0).cells
            done = [(cells[k], p) for k, p in _design_cells(world, cells, make, margin, run,
                                                           0, m == 1)]
            step: dict[str, Any] = {}
        else:
            before = len(done)
            done = _split_worst(world, done, m - before, make, margin, run, seeds)
            seeds += 4 * (m - before)
            step = {"split": m - before}
            if len(done) <= before:
                break  # no half kept the rules: more splits would not add phases
        n, tau = len(done), schedule_tau([p for _, p in done])
        tried.append({"phases": n, "tau": round(tau, 9), **step})
        if tau > schedule_tau(best) or tau >= target:
            best = [p for _, p in done]
        n = max(n, m)
    return best


def _next_count(n: int, tau: float, schedule: ScheduleOptions) -> int:
    """The next phase count auto tries after ``n`` phases reached ``tau``.

    After the single placement (n = 1), ``target / τ₁``: no placement triangulates more than
    the best single one, so fewer phases cannot reach the target.  After a schedule of n
    phases, the count that a coverage model predicts: if every phase triangulates the same
    share of what the others leave, 1 − τ(m) = (1 − τ(n))^(m/n), so the target needs
    m = n · ln(1 − target) / ln(1 − τ(n)) phases.  Phases of more, smaller cells overlap
    more (each cell is grown by the margin), so the model does not predict too few the way
    the proportional rule n · target / τ(n) did (on the cluttered site it stepped
    14, 18, 23, 24 and never reached 0.9); at least n + 1, at most ``max_phases``.

    Examples
    --------
    >>> o = ScheduleOptions(phases=None, target_tau=0.9, max_phases=40)
    >>> _next_count(1, 0.067, o), _next_count(14, 0.71, o), _next_count(14, 0.95, o)
    (14, 27, 15)
    """
    target = schedule.target_tau
    if tau <= 0:
        want = n + 1
    elif n == 1:
        want = math.ceil(target / tau - 1e-9)
    elif tau >= 1.0 or target >= 1.0:
        want = n + 1
    else:
        want = math.ceil(n * math.log1p(-target) / math.log1p(-tau) - 1e-9)
    return int(min(max(n + 1, want), schedule.max_phases))


def _finish(plans: list[Plan], schedule: ScheduleOptions, space: TransitSpace,
            tried: list[dict[str, Any]]) -> Schedule:
    order = order_phases(plans)
    plans = [plans[k] for k in order]
    transits = transits_between(plans, space.clearance, space)
    tau = schedule_tau(plans)
    reached = tau >= schedule.target_tau
    notes = []
    if not reached and schedule.phases is None:
        notes.append(f"tau_schedule {tau:.3f} is below the target {schedule.target_tau:g} "
                     f"with {len(plans)} phases (at most {schedule.max_phases} tried); the best "
                     f"schedule found is written")
    search = {"method": schedule.method, "tried": tried,
              "phases": [p.search for p in plans]}
    return Schedule(tuple(plans), tuple(transits), schedule.method, tau, schedule.target_tau,
                    schedule.laps, schedule.speed, reached, tuple(notes), search)


def dump_schedule(schedule: Schedule) -> str:
    """``plan.yaml`` version 2 text of a schedule (``docs/contracts.md``)."""
    record = {"method": schedule.method, "phases": len(schedule.phases),
              "tau": float(schedule.tau), "target_tau": float(schedule.target_tau),
              "laps": int(schedule.laps), "speed_m_s": float(schedule.speed),
              "duration_s": round(schedule.duration_s, 3)}
    return dump_schedule_plan(schedule.phases, schedule.transits, record, schedule.search)
