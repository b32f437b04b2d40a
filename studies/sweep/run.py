"""Run a weight sweep: the task of one (weights, seed) pair, the store, the run.

Each task designs its plan (DE, + casadi unless the sweep says none; seeded by the sweep
seed), then localizes
``trials`` simulated emitters with the robust estimator; see :mod:`studies.sweep.spec` for
what a task's result depends on.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from geometry.errors import InputError
from geometry.planfile import PlanFile
from localize import RobustSolver
from planner.design import DesignOptions, design
from planner.plan import dump_plan

from ..runner import ResultStore, TaskProgress, run_tasks
from ..trials import draw_protocol_emitters, run_trial
from .spec import ESTIMATOR, STORE_NAME, SweepRow, SweepSpec

if TYPE_CHECKING:  # distributed loads late, for cluster runs only
    from distributed import Client

__all__ = ["SweepTask", "open_store", "run_sweep", "stored_rows"]


_LOCAL = threading.local()


def _solver() -> RobustSolver:
    """This thread's RobustSolver, as a fresh one would be.

    Compiling the cvxpy problem takes a noticeable fraction of a task, so it is kept per
    worker thread (cvxpy problems are not thread-safe; a Dask worker runs several threads).
    A solver grows its problem when a log has many lines, and a larger (zero-padded)
    problem can give a slightly different optimum: a grown one is replaced so that every
    task starts alike and its result depends on its key alone.
    """
    solver = getattr(_LOCAL, "solver", None)
    if solver is None or solver.max_lines != _LOCAL.initial_lines:
        solver = RobustSolver()
        _LOCAL.solver, _LOCAL.initial_lines = solver, solver.max_lines
    return solver


class SweepTask:
    """The picklable task function of a sweep: ``task(key)`` -> a JSON-able result.

    The result holds the plan's metrics (f, alpha, beta, gamma, delta, eta, tau),
    ``success_rate`` and ``successes`` of ``trials`` emitters, ``mean_error_m`` (None
    without a success), ``plan_seconds`` and ``trial_seconds`` (wall time), the
    refinement status, and ``plan_yaml``: the plan file's text, so that the best plan can
    be written without planning it again.
    """

    def __init__(self, spec: SweepSpec) -> None:
        self.spec = spec

    def __call__(self, key: Sequence[Any]) -> dict[str, Any]:
        spec = self.spec
        if len(key) != 6 or key[0] != "sweep":
            raise ValueError(f"not a sweep task key: {key!r}")
        weights = tuple(float(w) for w in key[1:5])
        seed = int(key[5])
        t0 = time.perf_counter()
        result = design(spec.world, spec.shapes, spec.sensing, weights,
                        clearance=spec.clearance,
                        options=DesignOptions(seed=seed, maxiter=spec.maxiter,
                                              popsize=spec.popsize, workers=1,
                                              refine=spec.refine))
        plan_seconds = time.perf_counter() - t0
        plan = result.plan
        planfile = PlanFile(world=plan.world, sensing=plan.sensing,
                            robot_ids=tuple(r.id for r in plan.robots),
                            patrols=tuple(r.patrol for r in plan.robots),
                            antenna_offsets=tuple(r.antenna_offsets for r in plan.robots),
                            source="sweep")
        t1 = time.perf_counter()
        emitters = draw_protocol_emitters(spec.world, spec.trials, np.random.default_rng(seed))
        solver = _solver()
        errors: list[float] = []
        for k, emitter in enumerate(emitters):
            fix = run_trial(planfile, emitter, np.random.default_rng([seed, k]),
                            estimators=(ESTIMATOR,), solver=solver)[ESTIMATOR]
            if fix.success and fix.error_m is not None:
                errors.append(float(fix.error_m))
        m = plan.metrics
        return {
            **{name: float(v) for name, v in m.as_dict().items()},
            "trials": spec.trials,
            "successes": len(errors),
            "success_rate": len(errors) / spec.trials,
            "mean_error_m": float(np.mean(errors)) if errors else None,
            "plan_seconds": plan_seconds,
            "trial_seconds": time.perf_counter() - t1,
            "refine_status": result.refine_status,
            "plan_yaml": dump_plan(plan),
        }


def open_store(spec: SweepSpec, out: str | Path) -> ResultStore:
    """The sweep's results store ``out/tasks.jsonl`` (created when missing).

    Raises
    ------
    InputError
        ``out`` is a file, or its store holds another study (nothing is changed then).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("open_store", "out", "a folder", f"a file at {out}")
    return ResultStore(out / STORE_NAME, spec.header())


def stored_rows(spec: SweepSpec, store: ResultStore) -> list[SweepRow]:
    """The finished tasks of ``spec`` in ``store``, sorted by weights then seed."""
    rows = [SweepRow.from_record(k, store.get(k)) for k in spec.keys() if k in store]
    return sorted(rows, key=lambda r: (r.weights, r.seed))


def run_sweep(spec: SweepSpec, store: ResultStore, *, workers: int = 1,
              scheduler: str | Client | None = None,
              callback: Callable[[TaskProgress], None] | None = None) -> list[SweepRow]:
    """Run every task of ``spec`` not yet in ``store``; return all rows, sorted.

    Parameters
    ----------
    spec
        The sweep.
    store
        Its results store (:func:`open_store`); finished tasks are not run again.
    workers
        Local processes (1: in this process); unused with ``scheduler``.
    scheduler
        A Dask scheduler address or a ``distributed.Client``.
    callback
        Called after each stored task (see :func:`studies.runner.run_tasks`).

    Returns
    -------
    list of SweepRow
        Every finished task of ``spec``, sorted by weights then seed.
    """
    run_tasks(SweepTask(spec), spec.keys(), store, workers=workers, scheduler=scheduler,
              callback=callback)
    return stored_rows(spec, store)
