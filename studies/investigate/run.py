"""Run an investigation study: the task of one loop, the store, the run.

A task (one trial, key ``["investigate", j]``) closes the loop once for one emitter:

1. simulate the starting plan's patrol past the emitter (:func:`studies.sim.simulate_log`);
2. localize the log with the map (:func:`localize.localize`: robust, region on);
3. plan the investigation from that estimate's JSON object
   (:func:`planner.investigate.target_from_estimate`,
   :func:`planner.investigate.design_investigation`: the same swarm, placed anew);
4. simulate the new plan's patrol past the same emitter (an independent noise draw);
5. localize the second log alone, and both logs fused.

An estimate the planner cannot use (:class:`geometry.errors.InputError` from
``target_from_estimate``) ends the loop after step 2: the trial is stored as not
investigated, its fused estimate the first one and no second one.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from geometry.errors import InputError
from geometry.planfile import PlanFile
from localize import Estimate, RobustSolver, RssLog, localize
from planner.design import DesignOptions
from planner.investigate import design_investigation, target_from_estimate
from planner.plan import Plan

from ..runner import ResultStore, TaskProgress, run_tasks
from ..sim import Emitter, simulate_log
from ..trials import draw_protocol_emitters, ellipse_holds
from .spec import STORE_NAME, InvestigateStudy, trial_streams

if TYPE_CHECKING:  # distributed loads late, for cluster runs only
    from distributed import Client

__all__ = ["InvestigateTask", "open_store", "outcome", "run_investigate_study",
           "stored_trials"]

_LOCAL = threading.local()


def _solver() -> RobustSolver:
    """This thread's RobustSolver, as a fresh one would be (the rule of
    :mod:`studies.sweep.run`: compiling costs a fraction of a task, and a solver grown by a
    long log is replaced, so that every task starts alike and depends on its key alone)."""
    solver = getattr(_LOCAL, "solver", None)
    if solver is None or solver.max_lines != _LOCAL.initial_lines:
        solver = RobustSolver()
        _LOCAL.solver, _LOCAL.initial_lines = solver, solver.max_lines
    return solver


def _num(v: Any) -> float | None:
    return None if v is None or not math.isfinite(float(v)) else float(v)


def outcome(est: Estimate, emitter: Emitter) -> dict[str, Any]:
    """What one estimate gave for ``emitter``, JSON-able.

    ``error_m`` and ``ellipse_holds`` are None without a success; ``region_holds`` and
    ``region_area_m2`` None without a region; ``post_x``/``post_y`` the posterior point
    (None when the posterior is not compact).
    """
    ok = bool(est.success) and est.x is not None and est.y is not None
    err = float(math.hypot(est.x - emitter.x, est.y - emitter.y)) if ok else None
    region = est.region
    area = None if region is None else _num(est.region_area_m2 if est.region_area_m2
                                            is not None else region.area)
    post = est.posterior or {}
    return {
        "success": ok,
        "x": _num(est.x), "y": _num(est.y),
        "error_m": err,
        "region_area_m2": area,
        "region_holds": (None if region is None
                         else bool(region.covers(shapely.Point(emitter.x, emitter.y)))),
        "ellipse_holds": ellipse_holds(est, emitter.x, emitter.y) if ok else None,
        "lines_used": int(est.lines_used),
        "reason": str(est.reason),
        "post_x": _num(post.get("x")), "post_y": _num(post.get("y")),
    }


def _planfile(plan: Plan, source: str) -> PlanFile:
    """A designed plan as the simulator reads it."""
    return PlanFile(world=plan.world, sensing=plan.sensing,
                    robot_ids=tuple(r.id for r in plan.robots),
                    patrols=tuple(r.patrol for r in plan.robots),
                    antenna_offsets=tuple(r.antenna_offsets for r in plan.robots),
                    source=source)


def _routes(plan: PlanFile) -> list[list[list[float]]]:
    """Every robot's waypoints, to the millimetre (for the figure)."""
    return [np.round(np.asarray(p.waypoints, dtype=float), 3).tolist() for p in plan.patrols]


class InvestigateTask:
    """The picklable task function of a study: ``task(["investigate", j])`` -> a JSON-able
    record of trial ``j``.

    The record holds ``emitter`` (x, y, pt_dbm, freq_hz), ``first``, ``second`` and
    ``fused`` (:func:`outcome`; ``second`` None when not investigated), ``investigated``,
    ``note`` (why not), ``first_region`` (the first estimate's region as GeoJSON, or None),
    ``routes`` (the investigation plan's waypoints per robot, or None), ``plan_f`` and
    ``refine_status`` of the investigation's design, and ``plan_seconds``, its wall time.
    """

    def __init__(self, study: InvestigateStudy) -> None:
        self.study = study

    def __call__(self, key: Sequence[Any]) -> dict[str, Any]:
        if len(key) != 2 or key[0] != "investigate":
            raise ValueError(f"not an investigation task key: {key!r}")
        st = self.study
        j = int(key[1])
        em_rng, log1_rng, design_seed, log2_rng = trial_streams(st.seed, j)
        emitter = draw_protocol_emitters(st.world, 1, em_rng)[0]
        start = dataclasses.replace(st.plan, world=st.world)
        solver = _solver()
        log1 = RssLog.from_columns(simulate_log(start, emitter, st.conditions, rng=log1_rng),
                                   source="first pass")
        est1 = localize(log1, world=st.world, solver=solver).estimate
        first_json = est1.to_json_dict("first pass")
        record: dict[str, Any] = {
            "emitter": {"x": emitter.x, "y": emitter.y, "pt_dbm": emitter.pt_dbm,
                        "freq_hz": emitter.freq_hz},
            "first": outcome(est1, emitter), "second": None, "fused": outcome(est1, emitter),
            "investigated": False, "note": "", "first_region": first_json["region"],
            "routes": None, "plan_f": None, "refine_status": None, "plan_seconds": None,
        }
        try:
            target = target_from_estimate(first_json, st.world, source="first pass")
        except InputError as exc:
            record["note"] = str(exc)
            return record
        t0 = time.perf_counter()
        result = design_investigation(st.world, st.shapes, st.plan.sensing, target,
                                      clearance=st.clearance,
                                      options=DesignOptions(seed=design_seed,
                                                            **st.design_options()))
        record["plan_seconds"] = time.perf_counter() - t0
        new = _planfile(result.plan, f"investigation {j}")
        log2 = RssLog.from_columns(simulate_log(new, emitter, st.conditions, rng=log2_rng),
                                   source="second pass")
        est2 = localize(log2, world=st.world, solver=solver).estimate
        fused = localize([log1, log2], world=st.world, solver=solver).estimate
        record.update(second=outcome(est2, emitter), fused=outcome(fused, emitter),
                      investigated=True, routes=_routes(new), plan_f=_num(result.f_final),
                      refine_status=str(result.refine_status))
        return record


def open_store(study: InvestigateStudy, out: str | Path) -> ResultStore:
    """The study's results store ``out/tasks.jsonl`` (created when missing).

    Raises
    ------
    InputError
        ``out`` is a file, or its store holds another study (nothing is changed then).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("open_store", "out", "a folder", f"a file at {out}")
    return ResultStore(out / STORE_NAME, study.header())


def stored_trials(study: InvestigateStudy, store: ResultStore) -> list[tuple[int, dict[str, Any]]]:
    """``(j, record)`` of every finished trial of ``study`` in ``store``, by ``j``."""
    return [(int(k[1]), store.get(k)) for k in study.keys() if k in store]


def run_investigate_study(study: InvestigateStudy, store: ResultStore, *, workers: int = 1,
                          scheduler: str | Client | None = None,
                          callback: Callable[[TaskProgress], None] | None = None
                          ) -> list[tuple[int, dict[str, Any]]]:
    """Run every trial of ``study`` not yet in ``store``; return all of them, by trial.

    Parameters
    ----------
    study
        The study.
    store
        Its results store (:func:`open_store`); finished trials are not run again.
    workers
        Local processes (1: in this process); unused with ``scheduler``.
    scheduler
        A Dask scheduler address or a ``distributed.Client``.
    callback
        Called after each stored trial (see :func:`studies.runner.run_tasks`).

    Returns
    -------
    list of (int, dict)
        Every trial's index and record (:class:`InvestigateTask`), by index.
    """
    run_tasks(InvestigateTask(study), study.keys(), store, workers=workers,
              scheduler=scheduler, callback=callback)
    return stored_trials(study, store)
