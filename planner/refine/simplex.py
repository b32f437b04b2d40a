"""The derivative-free polish after IPOPT: scipy's adaptive Nelder-Mead on the exact f."""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import minimize

from objectives import FastEvaluator, PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["polish_simplex"]


def polish_simplex(objective: PatrolObjective, fast: FastEvaluator, x0: np.ndarray,
                   max_fev: int, deadline: float | None = None) -> tuple[np.ndarray, float, int]:
    """Minimise the exact f (η included) from ``x0`` by adaptive Nelder-Mead in the box.

    Parameters
    ----------
    objective
        The objective (its box; rotations are left free, they are periodic).
    fast
        Its fast evaluator (one candidate at a time).
    x0
        The start (IPOPT's result).
    max_fev
        Candidates to score at most.
    deadline
        ``time.process_time()`` past which the simplex stops (None: no limit).

    Returns
    -------
    (x, f, nfev)
        The best vector found (``x0`` when nothing was lower), its exact f by the fast
        evaluator, and the candidates scored.

    Notes
    -----
    At a converged DE result f often sits on a crease, where pieces of the area functions
    meet: the one-sided slopes differ, a quasi-Newton method sees a zero or inconsistent
    gradient and stops.  A simplex of steps of about 5 % of each variable (scipy's
    default start) walks along such creases, and η, a jump of 100 where a route breaks
    the clearance, keeps it feasible.  Deterministic.
    """
    lo, hi = np.array(objective.bounds, dtype=float).T
    rot = np.arange(objective.dimension) % VARIABLES_PER_ROBOT == 2
    lo, hi = np.where(rot, -np.inf, lo), np.where(rot, np.inf, hi)
    best = [np.array(x0, dtype=float), float(fast(x0))]

    def f(z: np.ndarray) -> float:
        value = float(fast(z))
        if value < best[1]:
            best[0], best[1] = np.array(z, dtype=float), value
        return value

    def stop(_: object) -> None:
        if deadline is not None and time.process_time() >= deadline:
            raise StopIteration

    res = minimize(f, best[0], method="Nelder-Mead", bounds=list(zip(lo, hi)), callback=stop,
                   options={"maxfev": int(max_fev), "xatol": 1e-6, "fatol": 1e-12,
                            "adaptive": True})
    return best[0], best[1], int(res.nfev)
