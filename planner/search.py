"""Global search: differential evolution over the swarm's decision vector.

The objective is scored a whole generation at a time (scipy's vectorised contract).
With ``workers > 1`` each generation is split across a process pool.  A generation's
values do not depend on how it was split, and DE draws from one seeded generator, so
the same inputs and seed give the same result whatever ``workers`` is.
"""

from __future__ import annotations

import math
import multiprocessing
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.optimize import OptimizeResult, differential_evolution
from scipy.stats import qmc

from geometry import InputError
from geometry.sensing import shape_sides
from geometry.shapes import patrol_vertices
from geometry.commandline import SigintDeferred, ignore_interrupts
from geometry.errors import describe
from objectives import FastEvaluator, PatrolObjective
from objectives.metrics import rings_clear
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["INITS", "SearchResult", "Progress", "feasible_population", "population_evaluator",
           "search_de"]

#: Start populations :func:`search_de` knows: scipy's Latin hypercube over the box, or
#: :func:`feasible_population` (each robot's route inside the map).
INITS = ("latinhypercube", "feasible")


@dataclass(frozen=True)
class Progress:
    """What the callback hears after each generation."""

    nit: int
    maxiter: int
    best_f: float
    x: np.ndarray
    stalled: int


@dataclass(frozen=True)
class SearchResult:
    """Result of the global search, scipy-style.

    Attributes
    ----------
    x
        Best decision vector.
    fun
        Its objective value (as scored during the search).
    nit
        Generations run.
    nfev
        Objective evaluations.
    success
        True unless the search was stopped by the user.
    message
        Why the search stopped, as recorded in ``plan.yaml`` (scipy's own message when
        DE ran its course).
    reason
        The same in words for people: ``"DE ran its 2000 generations"``, ``"stopped
        early, best value stalled for 150 generations"``, ...
    seconds
        Wall time of the search, seconds (the workers' start included); depends on the
        machine and its load, so reproducible records leave it out.
    population, population_energies
        DE's last population, (S, dimension), and its values, (S,) (what a refinement
        of several elites starts from); None when not known.
    """

    x: np.ndarray
    fun: float
    nit: int
    nfev: int
    success: bool
    message: str
    reason: str = ""
    seconds: float = 0.0
    population: np.ndarray | None = None
    population_energies: np.ndarray | None = None


Evaluator = Callable[[np.ndarray], "np.ndarray | float"]


def population_evaluator(objective: PatrolObjective) -> Evaluator:
    """The fastest exact evaluator available for this objective, (D, S) -> (S,).

    :class:`~objectives.FastEvaluator` where it computes the objective itself (omni
    sensing), else the objective's own evaluator (an objective of another kind, such as
    :class:`~objectives.investigation.InvestigationObjective`, scores populations itself).
    """
    if not isinstance(objective, PatrolObjective) or not FastEvaluator.supports_objective(
            objective):
        return objective
    return FastEvaluator(objective)


#: Candidates scored together.  A vectorised evaluator may pad a block to its largest
#: member, and numpy's summation order depends on the padded length, so a candidate's
#: value can differ in the last bit between blocks of different make-up.  Scoring in
#: fixed blocks, serially or spread over workers, keeps every value, and so the whole
#: search, identical whatever ``workers`` is.
BLOCK = 16


def _score_blocks(score: Evaluator, x: np.ndarray) -> np.ndarray:
    return np.concatenate([np.atleast_1d(score(x[:, k:k + BLOCK]))
                           for k in range(0, x.shape[1], BLOCK)])


# Worker-process state: the evaluator is built once per process, not pickled per call.
_WORKER_EVAL: Evaluator | None = None


def _init_worker(objective: PatrolObjective) -> None:
    global _WORKER_EVAL
    ignore_interrupts()
    _WORKER_EVAL = population_evaluator(objective)


def _eval_chunk(x: np.ndarray) -> np.ndarray:
    if _WORKER_EVAL is None:
        raise RuntimeError("worker process was not initialised")
    return np.asarray(_WORKER_EVAL(x), dtype=float)


class _Parallel:
    """A vectorised objective that spreads each generation over a process pool."""

    def __init__(self, objective: PatrolObjective, workers: int) -> None:
        ctx = multiprocessing.get_context("spawn" if hasattr(multiprocessing, "get_context")
                                          else None)
        # Ctrl-C reaches the whole process group; the parent alone answers it.  A spawned
        # worker imports the toolkit before its initializer runs, so it must ignore SIGINT
        # from its first instruction (the initializer ignores it again, for start methods
        # that do not exec); a Ctrl-C while the pool starts is answered once it is up.
        guard = SigintDeferred()
        pool = None
        try:
            pool = ctx.Pool(workers, initializer=_init_worker, initargs=(objective,))
            guard.release()  # a pending Ctrl-C raises KeyboardInterrupt here
        except BaseException:
            if pool is not None:
                pool.terminate()
                pool.join()
            raise
        finally:
            guard.release()
        self.pool = pool
        self.workers = workers

    def __call__(self, x: np.ndarray) -> np.ndarray:
        blocks = [x[:, k:k + BLOCK] for k in range(0, x.shape[1], BLOCK)]
        return np.concatenate(self.pool.map(_eval_chunk, blocks, chunksize=1))

    def close(self) -> None:
        self.pool.terminate()
        self.pool.join()


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError("search_de", name, f"an integer >= {minimum}", describe(value))
    return int(value)


def feasible_population(objective: PatrolObjective, n: int, rng: np.random.Generator, *,
                        max_rounds: int = 200) -> np.ndarray:
    """A start population whose robots' routes lie in the map.

    A Latin hypercube over the box (as scipy's default), then, robot by robot, every
    member whose route breaks the clearance (the objective's rule) or comes closer than
    the separation to an earlier robot's route is redrawn uniformly in that robot's box
    until it fits (at most ``max_rounds`` rounds; a member that never fits keeps its
    last draw).  The robots' regions may still overlap one another; the objective's β
    and γ sort that out.

    Parameters
    ----------
    objective
        The objective (its map, shapes, clearance and bounds).
    n
        Members (rows).
    rng
        The generator of every draw.

    Returns
    -------
    ndarray
        (n, dimension) decision vectors.
    """
    bounds = np.asarray(objective.bounds, dtype=float)
    lo, hi = bounds[:, 0], bounds[:, 1]
    pop = lo + qmc.LatinHypercube(d=objective.dimension, rng=rng).random(n) * (hi - lo)
    free = objective.world.free
    boundary = free.boundary
    # The rings of the robots already placed: they do not change while later robots draw.
    placed: list[np.ndarray] = []

    def rings(r: int, rows: np.ndarray) -> np.ndarray:
        cx, cy, w, e = pop[rows, cols_of(r)].T
        verts = patrol_vertices(shape_sides(objective.shapes[r]), np.stack([cx, cy], axis=-1), w, e)
        return shapely.linearrings(verts)

    def fits(r: int, rows: np.ndarray) -> np.ndarray:
        mine = rings(r, rows)
        ok = rings_clear(mine, free, objective.clearance, rule=objective.clearance_rule,
                         boundary=boundary)
        if objective.separation > 0:
            for theirs in placed:
                ok &= shapely.distance(mine, theirs[rows]) >= objective.separation
        return ok

    def cols_of(r: int) -> slice:
        return slice(VARIABLES_PER_ROBOT * r, VARIABLES_PER_ROBOT * (r + 1))

    for r in range(len(objective.shapes)):
        cols = cols_of(r)
        bad = ~fits(r, np.arange(n))
        for _ in range(max_rounds):
            if not bad.any():
                break
            pop[bad, cols] = rng.uniform(lo[cols], hi[cols],
                                         size=(int(bad.sum()), VARIABLES_PER_ROBOT))
            bad[bad] = ~fits(r, np.flatnonzero(bad))
        placed.append(rings(r, np.arange(n)))
    return pop


def search_de(objective: PatrolObjective, *, seed: int = 0, maxiter: int = 100,
              popsize: int = 64, workers: int = 1, stall_generations: int = 150,
              stall_tol: float = 1e-6, mutation: tuple[float, float] = (0.5, 1.0),
              recombination: float = 0.7, time_limit: float | None = None,
              init: str = "latinhypercube",
              callback: Callable[[Progress], bool | None] | None = None) -> SearchResult:
    """Differential evolution over the objective's box bounds.

    Parameters
    ----------
    objective
        The objective to minimise.
    seed
        Seed of the search's random generator.
    maxiter
        Most generations.
    popsize
        Candidates per generation (rounded up to a multiple of the dimension, as scipy
        counts population size per variable).
    workers
        Processes that score each generation.
    stall_generations, stall_tol
        Stop early when the best value has not improved by more than ``stall_tol`` for
        this many generations.
    time_limit
        Stop after the first generation that ends past this many seconds of wall-clock
        time.  For budgeted comparisons only: a time limit makes the result depend on
        the machine, so plans meant to be reproducible leave it None.
    init
        ``"latinhypercube"`` (scipy's start) or ``"feasible"``: a start population whose
        routes all lie in the map (:func:`feasible_population`, drawn from a generator of
        its own seeded by ``[seed, 1]``).  With only a few generations, as directional
        plans get, the start is most of the search, and a start of routes outside the
        map may never reach a feasible plan.
    callback
        Called after each generation with a :class:`Progress`; return True to stop.

    Returns
    -------
    SearchResult
    """
    if init not in INITS:
        raise InputError("search_de", "init", " or ".join(INITS), describe(init))
    seed = _check_int("seed", seed, 0)
    maxiter = _check_int("maxiter", maxiter, 1)
    popsize = _check_int("popsize", popsize, 5)
    workers = _check_int("workers", workers, 1)
    started = time.perf_counter()
    dim = objective.dimension
    per_var = max(1, math.ceil(popsize / dim))
    start_pop: str | np.ndarray = "latinhypercube"
    if init == "feasible":
        start_pop = feasible_population(objective, per_var * dim,
                                        np.random.default_rng([seed, 1]))
    scorer = _Scorer(objective, workers)
    stop = _StopRule(maxiter, stall_generations, stall_tol, time_limit, callback)
    try:
        res = differential_evolution(
            scorer, objective.bounds, strategy="best1bin", maxiter=maxiter, popsize=per_var,
            tol=0.0, atol=0.0, mutation=mutation, recombination=recombination,
            rng=np.random.default_rng(seed), callback=stop, polish=False,
            init=start_pop, updating="deferred", vectorized=True)
    finally:
        scorer.close()
    message, reason = stop.outcome(res)
    return SearchResult(np.array(res.x), float(res.fun), int(res.nit), scorer.count,
                        stop.stopped_by != "callback", message, reason,
                        time.perf_counter() - started,
                        np.array(res.population), np.array(res.population_energies))


class _Scorer:
    """The vectorised objective DE calls: fixed blocks, serially or over a process pool,
    counting the candidates scored."""

    def __init__(self, objective: PatrolObjective, workers: int) -> None:
        self.parallel = _Parallel(objective, workers) if workers > 1 else None
        self.local = population_evaluator(objective) if self.parallel is None else None
        self.count = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.count += x.shape[1]
        if self.parallel is not None:
            return self.parallel(x)
        return _score_blocks(self.local, x)

    def close(self) -> None:
        if self.parallel is not None:
            self.parallel.close()


class _StopRule:
    """DE's per-generation callback: stall, time limit and the caller's own stop."""

    def __init__(self, maxiter: int, stall_generations: int, stall_tol: float,
                 time_limit: float | None,
                 callback: Callable[[Progress], bool | None] | None) -> None:
        self.maxiter = maxiter
        self.stall_generations = stall_generations
        self.stall_tol = stall_tol
        self.time_limit = time_limit
        self.callback = callback
        self.best = math.inf
        self.stalled = 0
        self.nit = 0
        self.stopped_by = ""
        self.start = time.perf_counter()

    def __call__(self, intermediate_result: OptimizeResult) -> bool:
        self.nit += 1
        f = float(intermediate_result.fun)
        if f < self.best - self.stall_tol:
            self.best = f
            self.stalled = 0
        else:
            self.stalled += 1
        stop = False
        if self.callback is not None:
            stop = bool(self.callback(Progress(self.nit, self.maxiter, f,
                                               np.array(intermediate_result.x), self.stalled)))
            if stop:
                self.stopped_by = "callback"
        if self.stalled >= self.stall_generations:
            self.stopped_by = "stall"
            stop = True
        if self.time_limit is not None and time.perf_counter() - self.start >= self.time_limit:
            self.stopped_by = "time"
            stop = True
        return stop

    def outcome(self, res: OptimizeResult) -> tuple[str, str]:
        """Why the search stopped: (the message ``plan.yaml`` records, the same in words)."""
        if self.stopped_by == "time":
            return (f"stopped: time limit of {self.time_limit:g} s reached",
                    f"stopped at its time limit of {self.time_limit:g} s")
        if self.stopped_by == "stall":
            return (f"stopped: no improvement over {self.stall_generations} generations",
                    "stopped early, best value stalled for "
                    f"{_generations(self.stall_generations)}")
        if self.stopped_by == "callback":
            return "stopped by the caller", "stopped by the caller"
        message = str(res.message)
        if int(res.nit) >= self.maxiter:
            return message, f"DE ran its {_generations(self.maxiter)}"
        if res.success:
            return message, "DE converged: every candidate of the population scored the same"
        return message, message


def _generations(n: int) -> str:
    return f"{n} generation" if n == 1 else f"{n} generations"
