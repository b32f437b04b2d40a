"""Weight sweeps: how the objective's weights w1–w4 move what a plan localizes.

A sweep is a set of weight vectors (a grid, or quasi-random samples) times a set of seeds.
Each (weights, seed) pair is one task:

1. design the plan with differential evolution plus casadi refinement at the stated budget,
   the DE and refinement seeded by ``seed`` (:func:`planner.design.design`);
2. draw ``trials`` emitters with :func:`studies.trials.draw_protocol_emitters` from
   ``numpy.random.default_rng(seed)`` -- the sweep seed alone, so every weight vector meets
   the same emitters (a paired comparison) -- and localize each simulated log with the
   robust estimator (:func:`studies.trials.run_trial`), the log noise of trial ``k`` drawn
   from ``default_rng([seed, k])``.

A task's result therefore depends on its key alone, which is what lets
:func:`studies.execute.run_tasks` resume a killed sweep, or rerun a dead worker's task
elsewhere, without changing any number.

Weight vectors
--------------
``--grid "w1=1:5:5,w3=0.5"``: comma-separated parts ``wK=start:stop:count`` (``count``
evenly spaced values from start to stop, both included) or ``wK=value``; each of w1..w4 at
most once; a weight not named keeps plan-routes' default (2, 1, 1, 0.25).  Weights must lie
in [0, 10].  ``--samples N``: N points of a scrambled Halton sequence over [0, 5]^4 (any N
works; seeded).  Every weight is rounded to :data:`KEY_DECIMALS` decimals, so that task keys
and file headers are stable text.

Results
-------
``mean_error_m`` is the mean distance from estimate to emitter over the *successful* trials,
and None (an empty CSV field) when no trial succeeded.  ``plan_seconds`` is the wall time of
the design step (DE + casadi) and is the only field that differs between two runs of the
same sweep.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import re
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from geometry import Map, Sensing
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe
from geometry.planfile import PlanFile
from localize import RobustSolver
from planner.design import DEFAULT_WEIGHTS, DesignOptions, design
from planner.plan import dump_plan, package_version

from .execute import TaskProgress, run_tasks
from .store import ResultStore, code_digest, map_fingerprint
from .trials import draw_protocol_emitters, run_trial

__all__ = [
    "KEY_DECIMALS", "WEIGHT_RANGE", "SAMPLE_RANGE", "MAX_WEIGHT_VECTORS", "CSV_COLUMNS",
    "STORE_NAME", "CSV_NAME", "Weights", "SweepSpec", "SweepTask", "SweepRow",
    "parse_grid", "sample_weights", "map_fingerprint", "open_store", "run_sweep",
    "stored_rows", "row_rank", "best_row", "format_row", "sweep_csv_text", "write_sweep_csv",
]

#: Decimals every weight is rounded to (task keys, headers, files).
KEY_DECIMALS = 6
#: Allowed range of a grid weight.
WEIGHT_RANGE = (0.0, 10.0)
#: The box of ``--samples``: [0, 5] for every weight.
SAMPLE_RANGE = (0.0, 5.0)
#: Most weight vectors one sweep may hold (a guard against a typo such as count 10000).
MAX_WEIGHT_VECTORS = 100_000
#: The estimator the trials are scored with.
ESTIMATOR = "robust"
#: The results store and the table, inside ``--out``.
STORE_NAME = "tasks.jsonl"
CSV_NAME = "sweep.csv"
#: sweep.csv columns, in order.
CSV_COLUMNS = ("w1", "w2", "w3", "w4", "seed", "f", "alpha", "beta", "gamma", "delta", "tau",
               "success_rate", "mean_error_m", "plan_seconds")

Weights = tuple[float, float, float, float]

_NAMES = ("w1", "w2", "w3", "w4")
_PART = re.compile(r"^(w[1-4])=(.*)$")


def _round_weight(v: float) -> float:
    out = round(float(v), KEY_DECIMALS)
    return 0.0 if out == 0 else out  # no "-0.0" in keys


# --------------------------------------------------------------------------- weight vectors


def _grid_value(text: str, field: str, what: str) -> float:
    lo, hi = WEIGHT_RANGE
    try:
        v = float(text)
    except ValueError:
        raise InputError("--grid", field, f"{what} to be a weight in [{lo:g}, {hi:g}]",
                         describe(text)) from None
    if not math.isfinite(v) or v < lo or v > hi:
        raise InputError("--grid", field, f"{what} to be a weight in [{lo:g}, {hi:g}]",
                         describe(text))
    return v


def _grid_axis(spec: str, field: str) -> list[float]:
    pieces = spec.split(":")
    if len(pieces) == 1:
        return [_round_weight(_grid_value(pieces[0].strip(), field, "the value"))]
    if len(pieces) != 3:
        raise InputError("--grid", field, "start:stop:count or a single value",
                         describe(spec))
    start = _grid_value(pieces[0].strip(), field, "start")
    stop = _grid_value(pieces[1].strip(), field, "stop")
    try:
        count = int(pieces[2].strip(), 10)
    except ValueError:
        raise InputError("--grid", field, "count to be an integer >= 1",
                         describe(pieces[2].strip())) from None
    if count < 1 or count > MAX_WEIGHT_VECTORS:
        raise InputError("--grid", field, f"count to be an integer in [1, {MAX_WEIGHT_VECTORS}]",
                         describe(pieces[2].strip()))
    if count == 1 and start != stop:
        raise InputError("--grid", field, "count >= 2 for a range (or start == stop)",
                         describe(spec))
    values = np.linspace(start, stop, count)
    # Rounding may merge neighbours of a very fine range: keep each key once.
    return list(dict.fromkeys(_round_weight(v) for v in values))


def parse_grid(text: str, *, defaults: Sequence[float] = DEFAULT_WEIGHTS) -> list[Weights]:
    """The weight vectors of a ``--grid`` text.

    Parameters
    ----------
    text
        Comma-separated parts ``wK=start:stop:count`` or ``wK=value`` (K in 1..4, each at
        most once; spaces allowed).
    defaults
        The value of each weight the text does not name (plan-routes' 2, 1, 1, 0.25).

    Returns
    -------
    list of (w1, w2, w3, w4)
        The Cartesian product of the four axes, w1 varying slowest, each weight rounded to
        :data:`KEY_DECIMALS` decimals.

    Raises
    ------
    InputError
        Naming ``--grid``, the part, what was expected and what was found.
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("--grid", "", "comma-separated parts wK=start:stop:count or "
                         "wK=value, K in 1..4", describe(text))
    axes: dict[str, list[float]] = {}
    for k, raw in enumerate(text.split(","), start=1):
        part = "".join(raw.split())
        field = f"part {k} ({describe(raw.strip(), 30)})"
        match = _PART.match(part)
        if match is None:
            raise InputError("--grid", field, "wK=start:stop:count or wK=value with K in 1..4",
                             describe(raw.strip()))
        name, spec = match.groups()
        if name in axes:
            raise InputError("--grid", field, "each of w1..w4 at most once",
                             f"{name} a second time")
        axes[name] = _grid_axis(spec, field)
    lists = [axes.get(n, [_round_weight(d)]) for n, d in zip(_NAMES, defaults)]
    size = math.prod(len(v) for v in lists)
    if size > MAX_WEIGHT_VECTORS:
        raise InputError("--grid", "", f"at most {MAX_WEIGHT_VECTORS} weight vectors",
                         f"{size}")
    return [tuple(w) for w in itertools.product(*lists)]  # type: ignore[misc]


def sample_weights(n: int, *, seed: int = 0) -> list[Weights]:
    """``n`` quasi-random weight vectors over [0, 5]^4: a scrambled Halton sequence.

    Halton, unlike Sobol, is balanced for any ``n`` (no power-of-two warning); scrambling
    with ``seed`` makes the set reproducible and free of the plain sequence's
    correlations between dimensions.

    Raises
    ------
    InputError
        ``n`` is not an integer in [1, :data:`MAX_WEIGHT_VECTORS`] (naming ``--samples``).
    """
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_WEIGHT_VECTORS:
        raise InputError("--samples", "", f"an integer in [1, {MAX_WEIGHT_VECTORS}]",
                         describe(n))
    from scipy.stats import qmc  # noqa: PLC0415 - only for sampled sweeps

    try:
        sampler = qmc.Halton(d=4, scramble=True, rng=seed)
    except TypeError:  # scipy < 1.15 names it seed
        sampler = qmc.Halton(d=4, scramble=True, seed=seed)
    lo, hi = SAMPLE_RANGE
    points = qmc.scale(sampler.random(n), [lo] * 4, [hi] * 4)
    vectors = (tuple(_round_weight(v) for v in p) for p in points)
    return list(dict.fromkeys(vectors))  # type: ignore[arg-type]


def _check_vectors(weights: Iterable[Sequence[float]]) -> tuple[Weights, ...]:
    out: list[Weights] = []
    lo, hi = WEIGHT_RANGE
    for i, w in enumerate(weights):
        w = tuple(float(v) for v in w)
        if len(w) != 4:
            raise InputError("weights", f"vector {i}", "four numbers w1..w4", describe(w))
        for k, v in enumerate(w):
            if not math.isfinite(v) or v < lo or v > hi:
                raise InputError("weights", f"vector {i} w{k + 1}",
                                 f"a number in [{lo:g}, {hi:g}]", describe(v))
        out.append(tuple(_round_weight(v) for v in w))  # type: ignore[arg-type]
    if not out:
        raise InputError("weights", "", "at least one weight vector", "none")
    return tuple(dict.fromkeys(out))


# --------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep is: the problem, the weight vectors, the seeds and the budgets.

    Attributes
    ----------
    world, shapes, sensing, clearance
        The planning problem (as plan-routes takes it).
    weights
        The weight vectors, each rounded to :data:`KEY_DECIMALS` decimals (duplicates
        dropped, order kept).
    seeds
        Sweep seeds: each seeds the design and the emitters of its tasks.
    trials
        Simulated emitters per task.
    maxiter, popsize
        Differential evolution budget of each plan.
    """

    world: Map
    shapes: tuple[str, ...]
    sensing: Sensing
    weights: tuple[Weights, ...]
    seeds: tuple[int, ...]
    trials: int
    maxiter: int
    popsize: int
    clearance: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "weights", _check_vectors(self.weights))
        object.__setattr__(self, "shapes", tuple(self.shapes))
        seeds = tuple(self.seeds)
        if not seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0
                            for s in seeds):
            raise InputError("--seeds", "", "one or more integer seeds >= 0", describe(seeds))
        object.__setattr__(self, "seeds", tuple(dict.fromkeys(seeds)))
        for name, value, low in (("--trials", self.trials, 1), ("--maxiter", self.maxiter, 1),
                                 ("--popsize", self.popsize, 5)):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InputError(name, "", f"an integer >= {low}", describe(value))

    def keys(self) -> list[list[Any]]:
        """Task keys ``["sweep", w1, w2, w3, w4, seed]``, weights outer, seeds inner."""
        return [["sweep", *w, s] for w in self.weights for s in self.seeds]

    def header(self) -> dict[str, Any]:
        """The results store's header: everything a task's result depends on."""
        s = self.sensing
        return {
            "kind": "sweep",
            "version": package_version(),
            "code": code_digest(),
            "map_sha256": map_fingerprint(self.world),
            "shapes": list(self.shapes),
            "antenna": s.antenna,
            "sensing": {"gain_dbi": s.gain_dbi, "range_m": s.range_m,
                        "threshold_dbm": s.threshold_dbm, "theta_min": s.theta_min},
            "clearance": self.clearance,
            "weights": [list(w) for w in self.weights],
            "seeds": list(self.seeds),
            "trials": self.trials,
            "estimator": ESTIMATOR,
            "method": "de+casadi",
            "maxiter": self.maxiter,
            "popsize": self.popsize,
        }


_LOCAL = threading.local()


def _solver() -> RobustSolver:
    """This thread's RobustSolver, as a fresh one would be.

    Compiling the cvxpy problem costs ~0.4 s, so it is kept per worker thread (cvxpy
    problems are not thread-safe; a Dask worker runs several threads).  A solver grows its
    problem when a log has many lines, and a larger (zero-padded) problem can give a
    slightly different optimum: a grown one is replaced so that every task starts alike
    and its result depends on its key alone.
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
                                              refine="casadi"))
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


@dataclass(frozen=True)
class SweepRow:
    """One finished task, as sweep.csv and sweep.md show it."""

    weights: Weights
    seed: int
    f: float
    alpha: float
    beta: float
    gamma: float
    delta: float
    eta: float
    tau: float
    success_rate: float
    successes: int
    trials: int
    mean_error_m: float | None
    plan_seconds: float
    plan_yaml: str

    @classmethod
    def from_record(cls, key: Sequence[Any], value: dict[str, Any]) -> "SweepRow":
        """A row from a stored (key, result) pair."""
        err = value.get("mean_error_m")
        return cls(tuple(float(w) for w in key[1:5]), int(key[5]),  # type: ignore[arg-type]
                   *(float(value[n]) for n in ("f", "alpha", "beta", "gamma", "delta",
                                                "eta", "tau", "success_rate")),
                   int(value["successes"]), int(value["trials"]),
                   None if err is None or not math.isfinite(float(err)) else float(err),
                   float(value["plan_seconds"]), str(value["plan_yaml"]))


def open_store(spec: SweepSpec, out: str | Path) -> ResultStore:
    """The sweep's results store ``out/tasks.jsonl`` (created when missing).

    Raises
    ------
    InputError
        ``out`` is a file, or its store holds another study (naming ``--out``; nothing is
        changed then).
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")
    return ResultStore(out / STORE_NAME, spec.header(), source="--out")


def stored_rows(spec: SweepSpec, store: ResultStore) -> list[SweepRow]:
    """The finished tasks of ``spec`` in ``store``, sorted by weights then seed."""
    rows = [SweepRow.from_record(k, store.get(k)) for k in spec.keys() if k in store]
    return sorted(rows, key=lambda r: (r.weights, r.seed))


def run_sweep(spec: SweepSpec, store: ResultStore, *, workers: int = 1,
              scheduler: str | Any | None = None,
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
        Called after each stored task (see :func:`studies.execute.run_tasks`).
    """
    run_tasks(SweepTask(spec), spec.keys(), store, workers=workers, scheduler=scheduler,
              callback=callback)
    return stored_rows(spec, store)


# --------------------------------------------------------------------------- ranking


def row_rank(row: SweepRow) -> tuple[Any, ...]:
    """Sort key of "best" (smallest first) for one task.

    A plan whose routes break the clearance (eta > 0) ranks after every feasible one; then
    higher success rate; then lower mean error (none last); then higher tau.  f is not a
    tie-breaker: each weight vector defines its own f, so f values of different vectors
    do not compare.  Weights and seed make the order total.
    """
    err = math.inf if row.mean_error_m is None else row.mean_error_m
    return (row.eta > 0, -row.success_rate, err, -row.tau, row.weights, row.seed)


def best_row(rows: Iterable[SweepRow]) -> SweepRow | None:
    """The best task by :func:`row_rank`, or None for no rows."""
    return min(rows, key=row_rank, default=None)


def format_row(row: SweepRow) -> str:
    """A short one-line summary of a row (the progress bar's "best so far")."""
    w = ",".join(f"{v:g}" for v in row.weights)
    err = "-" if row.mean_error_m is None else f"{row.mean_error_m:.2f}m"
    return f"w={w} s={row.seed} success={row.success_rate:.0%} err={err}"


# --------------------------------------------------------------------------- sweep.csv


def _fmt(v: float | None) -> str:
    if v is None or not math.isfinite(v):
        return ""
    text = f"{v:.10g}"
    return "0" if text == "-0" else text


def sweep_csv_text(rows: Iterable[SweepRow]) -> str:
    """sweep.csv: one line per (weights, seed), sorted by weights then seed.

    Floats as ``%.10g`` (plan_seconds to the millisecond); an empty ``mean_error_m`` means
    no trial of the task succeeded.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in sorted(rows, key=lambda r: (r.weights, r.seed)):
        writer.writerow([*(_fmt(w) for w in r.weights), r.seed,
                         *(_fmt(v) for v in (r.f, r.alpha, r.beta, r.gamma, r.delta, r.tau,
                                             r.success_rate, r.mean_error_m)),
                         f"{r.plan_seconds:.3f}"])
    return buf.getvalue()


def write_sweep_csv(rows: Iterable[SweepRow], path: str | Path) -> Path:
    """Write :func:`sweep_csv_text` atomically."""
    return atomic_write_text(path, sweep_csv_text(rows))
