"""``refine_exact``: IPOPT on the exact f (fast evaluator, finite-difference gradient) from
several distinct elites of DE's last population; a refined plan is kept only if its exact f
is lower and it stays feasible."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Integral, Real

import casadi as ca
import numpy as np

from geometry.errors import InputError, describe
from objectives import FastEvaluator, PatrolObjective

from .distances import DistanceConstraints
from .exact_callback import DEFAULT_STEP, ExactObjective
from .ipopt import _box, _variable_scale, solve
from .polish import _tidy, start_vector
from .simplex import polish_simplex

__all__ = ["ExactRefineResult", "refine_exact", "distinct_elites"]

#: Two elites are distinct when some variable differs by more than this share of its box.
DISTINCT = 0.02

#: A refined f must be lower than the start's by more than this to be kept: below it, the
#: difference is the areas' rounding, not a better plan.
ROUNDING = 1e-10

#: A trust-box round that lowers f by less than this is the last one.
ROUND_GAIN = 1e-7


@dataclass(frozen=True)
class ExactRefineResult:
    """What :func:`refine_exact` did (an ``OptimizeResult``-like record).

    Attributes
    ----------
    x
        The kept decision vector: the best refined one if its exact f is lower than at
        x0 and its η is 0 (or, from an infeasible x0, no higher), else x0 itself.
    fun, fun_start
        Exact f (the reference objective) of ``x`` and of x0.
    improved
        ``fun < fun_start``.
    success
        IPOPT reported success on the start that gave ``x`` (on x0's start when none
        improved).
    status
        That start's IPOPT return status.
    message
        One line saying what happened.
    nit
        IPOPT iterations, all starts together.
    nfev
        Candidates the fast evaluator scored, gradients included.
    starts
        The starts refined (x0 first, then the other elites).
    """

    x: np.ndarray
    fun: float
    fun_start: float
    improved: bool
    success: bool
    status: str
    message: str
    nit: int
    nfev: int
    starts: int


def _check(objective: PatrolObjective, x0: object, elites: object, max_iter: object,
           step: object) -> np.ndarray:
    if not isinstance(objective, PatrolObjective):
        raise InputError("refine_exact", "objective", "a PatrolObjective", describe(objective))
    if not FastEvaluator.supports_objective(objective):
        raise InputError("refine_exact", "objective", "omni sensing (the fast evaluator)",
                         objective.sensing.antenna)
    for name, value, low in (("elites", elites, 1), ("max_iter", max_iter, 0)):
        if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
            raise InputError("refine_exact", name, f"an integer >= {low}", describe(value))
    if (isinstance(step, bool) or not isinstance(step, Real) or not math.isfinite(step)
            or not 0 < step < 1e-2):
        raise InputError("refine_exact", "step", "a number in (0, 0.01)", describe(step))
    return start_vector("refine_exact", objective, x0)


def _check_rounds(rounds: object, radius: object, time_limit: object) -> None:
    if isinstance(rounds, bool) or not isinstance(rounds, Integral) or rounds < 1:
        raise InputError("refine_exact", "rounds", "an integer >= 1", describe(rounds))
    for name, value, none_ok in (("radius", radius, False), ("time_limit", time_limit, True)):
        if value is None and none_ok:
            continue
        if (isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value)
                or value <= 0):
            raise InputError("refine_exact", name, "a number > 0" + (", or None" if none_ok
                                                                      else ""), describe(value))


def distinct_elites(objective: PatrolObjective, x0: np.ndarray,
                    population: np.ndarray | None, energies: np.ndarray | None,
                    count: int) -> list[np.ndarray]:
    """x0, then up to ``count − 1`` more members of ``population``, best first, each
    distinct from those already chosen (:data:`DISTINCT`) and feasible (η = 0).

    Parameters
    ----------
    population
        (S, D) members; None: x0 alone.
    energies
        (S,) their values (the order of choice); None: scored here.
    """
    chosen = [np.array(x0, dtype=float)]
    if population is None or count <= 1:
        return chosen
    pop = np.asarray(population, dtype=float)
    if pop.ndim != 2 or pop.shape[1] != objective.dimension:
        raise InputError("refine_exact", "population", f"(S, {objective.dimension}) members",
                         f"shape {pop.shape}")
    m = FastEvaluator(objective).metrics(pop.T)
    vals = m["f"] if energies is None else np.asarray(energies, dtype=float)
    if vals.shape != (len(pop),):
        raise InputError("refine_exact", "population_energies", f"({len(pop)},) values",
                         f"shape {vals.shape}")
    span = np.array([hi - lo for lo, hi in objective.bounds], dtype=float)
    for k in np.argsort(vals, kind="stable"):
        if len(chosen) >= count:
            break
        if m["eta"][k] != 0 or not np.isfinite(vals[k]):
            continue
        if all(np.max(np.abs(pop[k] - c) / span) > DISTINCT for c in chosen):
            chosen.append(pop[k].copy())
    return chosen


def _trust_box(objective: PatrolObjective, center: np.ndarray, radius: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """The objective's box (rotations widened) cut to ``radius`` metres of vertex motion
    around ``center``."""
    lbx, ubx = _box(objective)
    reach = radius * _variable_scale(objective, center)
    return np.maximum(lbx, center - reach), np.minimum(ubx, center + reach)


class _Problem:
    """The pieces every solve of one refinement shares: f, the distance rows."""

    def __init__(self, objective: PatrolObjective, exact: ExactObjective, x_start: np.ndarray,
                 reach: float) -> None:
        xs = ca.SX.sym("x", objective.dimension)
        self.x = ca.MX.sym("x", objective.dimension)
        self.con = DistanceConstraints(objective, xs, self.x, x_start, reach=reach)
        self.f = exact.function(self.x)
        self.f_fn = ca.Function("exact", [self.x], [self.f])


def _refine_one(objective: PatrolObjective, exact: ExactObjective, problem: _Problem,
                start: np.ndarray, max_iter: int, rounds: int, radius: float,
                deadline: float | None) -> tuple[str, bool, int]:
    """IPOPT in a trust box around ``start``, re-centred on the best feasible point each
    round while it improves by more than :data:`ROUND_GAIN`; the best point is left in
    ``exact.best``.  Returns the last status, success and the iterations."""
    exact.reset(start)
    center, nit, status, success = np.array(start, dtype=float), 0, "not run", False
    for _ in range(rounds):
        left = None if deadline is None else deadline - time.process_time()
        if left is not None and left <= 0:
            break
        before = exact.best[1]
        run = solve(objective, center, problem.x, problem.f, problem.f_fn, problem.con.g,
                    problem.con.bounds(center), max_iter,
                    box=_trust_box(objective, center, radius), max_seconds=left)
        nit += run.nit
        status, success = run.status, run.success
        if not exact.best[1] < before - ROUND_GAIN:
            break
        center = exact.best[0]
    return status, success, nit


def _better(objective: PatrolObjective, x: np.ndarray, best_f: float, eta_start: float
            ) -> tuple[np.ndarray, float] | None:
    """``x`` tidied and its exact f, when that f is lower than ``best_f`` by more than
    :data:`ROUNDING` and the plan is feasible (or no less feasible than the start)."""
    c = _tidy(objective, x)
    m = objective.metrics(c)
    if m.f < best_f - ROUNDING and (m.eta == 0 or m.eta <= eta_start):
        return c, float(m.f)
    return None


def refine_exact(objective: PatrolObjective, x0: Sequence[float] | np.ndarray, *,
                 population: np.ndarray | None = None,
                 population_energies: np.ndarray | None = None, elites: int = 4,
                 max_iter: int = 50, rounds: int = 8, radius: float = 2.0,
                 step: float = DEFAULT_STEP, polish_fev: int = 0,
                 time_limit: float | None = None) -> ExactRefineResult:
    """Polish a DE result with IPOPT on the exact f, from it and from distinct elites.

    Parameters
    ----------
    objective
        The exact objective; omni sensing (the fast evaluator scores it).
    x0
        DE's best decision vector, ``(4·robots,)``.
    population, population_energies
        DE's last population (S, D) and its values (S,); the best ``elites − 1``
        distinct feasible members besides x0 are refined too (:func:`distinct_elites`).
    elites
        Starts at most, x0 included (>= 1).
    max_iter
        IPOPT iterations per round.
    rounds
        Trust-box rounds per start at most: each round solves in a box of ``radius``
        metres of vertex motion around the best point so far, and the next is centred on
        the point it found (none after a round that did not improve).
    radius
        Half-width of the trust box, metres of vertex motion (rotation scaled by the
        circumradius).
    step
        Relative step of the finite-difference gradient.
    polish_fev
        Candidates the derivative-free polish after IPOPT may score
        (:func:`~planner.refine.simplex.polish_simplex`, scipy's adaptive Nelder-Mead
        from the best point so far); 0: none.
    time_limit
        CPU seconds at most (rounds, starts and the polish stop when it runs out).  For budgeted
        comparisons only: it makes the result depend on the machine, so plans meant to be
        reproducible leave it None.

    Returns
    -------
    ExactRefineResult
        ``x`` is the refined vector of lowest exact f when that f is lower than at x0 by
        more than :data:`ROUNDING` and the plan is feasible (η = 0; from an infeasible x0,
        η no higher), else x0 itself; ``fun`` is never above ``fun_start``.

    Raises
    ------
    InputError
        A bad argument, or directional sensing (no fast evaluator).

    Notes
    -----
    f − η is computed exactly by :class:`~objectives.FastEvaluator` behind a casadi
    ``Callback`` (:class:`~planner.refine.exact_callback.ExactObjective`) whose gradient
    is a central difference.  The areas are piecewise smooth in the decision variables,
    so IPOPT (limited-memory Hessian, :func:`~planner.refine.ipopt.solve`) descends them
    directly, with the clearance and separation as exact distance constraints
    (:class:`~planner.refine.distances.DistanceConstraints`) in place of η.  With
    ``polish_fev > 0`` a derivative-free polish follows
    (:func:`~planner.refine.simplex.polish_simplex`), for the creases of the area pieces
    where the quasi-Newton steps stop (it gained 1e-8 to 1e-6 on converged DE results,
    benchmarks/RESULTS.md, hence off by default).  Every kept point is scored by the reference
    objective.  Deterministic (no random draws), and silent.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [12, 0], [12, 8], [0, 8]])
    >>> objective = PatrolObjective(world, ("sq",), Sensing.default("omni"),
    ...                             (2.0, 1.0, 1.0, 0.25))
    >>> res = refine_exact(objective, np.array([6.0, 4.0, 0.3, 3.0]), max_iter=5)
    >>> bool(res.fun <= res.fun_start), res.starts
    (True, 1)
    """
    x_start = _check(objective, x0, elites, max_iter, step)
    _check_rounds(rounds, radius, time_limit)
    if isinstance(polish_fev, bool) or not isinstance(polish_fev, Integral) or polish_fev < 0:
        raise InputError("refine_exact", "polish_fev", "an integer >= 0", describe(polish_fev))
    deadline = None if time_limit is None else time.process_time() + float(time_limit)
    fun_start = float(objective(x_start))
    eta_start = objective.metrics(x_start).eta
    exact = ExactObjective(objective, step=float(step))
    starts = distinct_elites(objective, x_start, population, population_energies,
                             int(elites))
    # The distance rows cover every pair the rounds can bring within reach.
    problem = _Problem(objective, exact, x_start, 4.0 + float(radius) * int(rounds))
    best_x, best_f = x_start, fun_start
    nit, status, success, ran = 0, "not run", False, 0
    for k, start in enumerate(starts):
        if deadline is not None and k > 0 and time.process_time() >= deadline:
            break
        st, ok, n = _refine_one(objective, exact, problem, start, int(max_iter), int(rounds),
                                float(radius), deadline)
        nit, ran = nit + n, ran + 1
        if k == 0:
            status, success = st, ok
        found = _better(objective, exact.best[0], best_f, eta_start)
        if found is not None:
            (best_x, best_f), status, success = found, st, ok
    ipopt_f = best_f
    polished = polish_fev > 0 and (deadline is None or time.process_time() < deadline)
    if polished:
        x_p, _, n_p = polish_simplex(objective, exact.fast, best_x, int(polish_fev), deadline)
        exact.evaluations += n_p
        found = _better(objective, x_p, best_f, eta_start)
        if found is not None:
            best_x, best_f = found
    improved = best_f < fun_start
    then = ", then Nelder-Mead" if polished else ""
    if improved:
        message = (f"IPOPT on the exact f from {ran} start(s) ({status}): {fun_start:.6g} -> "
                   f"{ipopt_f:.6g}" + (f"{then} -> {best_f:.6g}" if polished else "")
                   + "; refined point kept")
    else:
        message = (f"IPOPT on the exact f from {ran} start(s) ({status}){then}: "
                   "no lower feasible f, start kept")
    return ExactRefineResult(x=best_x, fun=best_f, fun_start=fun_start,
                             improved=bool(improved), success=success, status=status,
                             message=message, nit=nit, nfev=exact.evaluations,
                             starts=ran)
