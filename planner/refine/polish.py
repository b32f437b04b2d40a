"""``refine_casadi``: polish a decision vector on the smooth surrogate, keep it only if the
exact objective improves."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Integral, Real

import casadi as ca
import numpy as np

from geometry.errors import InputError, describe
from geometry.sensing import SHAPE_SIDES
from objectives import PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

from .constraints import ClearanceConstraints
from .ipopt import IpoptRun, solve
from .surrogate import SmoothSurrogate

__all__ = ["RefineResult", "refine_casadi"]


@dataclass(frozen=True)
class RefineResult:
    """What :func:`refine_casadi` did (an ``OptimizeResult``-like record).

    Attributes
    ----------
    x
        The kept decision vector: the refined one only if the exact f improved, else x0.
    fun
        Exact f of ``x``.
    fun_start
        Exact f of x0.
    fun_surrogate_start, fun_surrogate_end
        The smooth surrogate f̃ at x0, and at the solver's point that was scored exactly
        (the final iterate, or the best feasible one if its exact f was lower).
    improved
        The exact f of the refined point is strictly lower than ``fun_start``.
    success
        IPOPT reported success.
    status
        IPOPT's return status (``"Solve_Succeeded"``, ``"Maximum_Iterations_Exceeded"``, ...).
    message
        One line saying what happened.
    nit
        IPOPT iterations.
    """

    x: np.ndarray
    fun: float
    fun_start: float
    fun_surrogate_start: float
    fun_surrogate_end: float
    improved: bool
    success: bool
    status: str
    message: str
    nit: int


def _check_integer(name: str, value: object, low: int, strict: bool) -> None:
    if (isinstance(value, bool) or not isinstance(value, Integral)
            or (value <= low if strict else value < low)):
        raise InputError("refine_casadi", name, f"an integer {'>' if strict else '>='} {low}",
                         describe(value))


def _check_inputs(objective: PatrolObjective, x0: Sequence[float] | np.ndarray, n_points: int,
                  sharpness: float | None, max_iter: int, seed: int,
                  clearance: float | None) -> np.ndarray:
    if not isinstance(objective, PatrolObjective):
        raise InputError("refine_casadi", "objective", "a PatrolObjective", describe(objective))
    _check_integer("n_points", n_points, 0, strict=True)
    _check_integer("max_iter", max_iter, 0, strict=False)
    _check_integer("seed", seed, 0, strict=False)
    if sharpness is not None and (isinstance(sharpness, bool) or not isinstance(sharpness, Real)
                                  or not math.isfinite(sharpness) or sharpness <= 0):
        raise InputError("refine_casadi", "sharpness", "a number > 0 per metre, or None",
                         describe(sharpness))
    if clearance is not None and (isinstance(clearance, bool) or not isinstance(clearance, Real)
                                  or not math.isfinite(clearance) or clearance < 0):
        raise InputError("refine_casadi", "clearance", "a distance >= 0 m, or None",
                         describe(clearance))
    return start_vector("refine_casadi", objective, x0)


def start_vector(owner: str, objective: PatrolObjective, x0: object) -> np.ndarray:
    """``x0`` as a refinement's start: ``objective.dimension`` finite numbers, else an
    InputError naming ``owner`` and ``x0``."""
    try:
        x = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise InputError(owner, "x0", f"a vector of {objective.dimension} numbers",
                         describe(x0)) from None
    if x.shape != (objective.dimension,):
        raise InputError(owner, "x0", f"a vector of {objective.dimension} numbers",
                         f"shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError(owner, "x0", "finite numbers", describe(x0))
    return x


def _tidy(objective: PatrolObjective, x: np.ndarray) -> np.ndarray:
    """Fold rotations into [0, 2π/n) and clip the other variables into their boxes."""
    x = np.array(x, dtype=float)
    bounds = objective.bounds
    for r, shape in enumerate(objective.shapes):
        period = 2.0 * math.pi / SHAPE_SIDES[shape]
        q = VARIABLES_PER_ROBOT * r
        rot = x[q + 2] % period
        x[q + 2] = rot if rot < period else 0.0
        for v in (0, 1, 3):
            lo, hi = bounds[q + v]
            x[q + v] = min(max(x[q + v], lo), hi)
    return x


def _accept(objective: PatrolObjective, x_start: np.ndarray, fun_start: float,
            run: IpoptRun) -> RefineResult:
    """Score the solver's candidates exactly; keep the best only if it beats the start."""
    x_ref, fun_end, fun_sur_end = x_start, math.inf, run.fun_surrogate_start
    for z_c, f_c in run.candidates:
        x_c = z_c * run.scale
        if not (np.all(np.isfinite(x_c)) and math.isfinite(f_c)):
            continue
        x_c = _tidy(objective, x_c)
        exact = float(objective(x_c))
        if exact < fun_end:
            x_ref, fun_end, fun_sur_end = x_c, exact, f_c / run.f_scale
    improved = fun_end < fun_start
    status = run.status
    if improved:
        x_out, fun_out = x_ref, fun_end
        message = f"IPOPT {status}; exact f {fun_start:.6g} -> {fun_end:.6g}, refined point kept"
    else:
        x_out, fun_out = x_start, fun_start
        message = (f"IPOPT {status}; exact f {fun_start:.6g} -> {fun_end:.6g} did not improve, "
                   "start kept")
    return RefineResult(x=x_out, fun=fun_out, fun_start=fun_start,
                        fun_surrogate_start=run.fun_surrogate_start,
                        fun_surrogate_end=fun_sur_end, improved=bool(improved),
                        success=run.success, status=status, message=message, nit=run.nit)


def refine_casadi(objective: PatrolObjective, x0: Sequence[float] | np.ndarray, *,
                  n_points: int = 1500, sharpness: float | None = None, max_iter: int = 60,
                  seed: int = 0, clearance: float | None = None) -> RefineResult:
    """Polish a decision vector with IPOPT on the smooth surrogate of f.

    Parameters
    ----------
    objective
        The exact objective (map, shapes, sensing, weights, clearance).
    x0
        Starting decision vector, ``(4·robots,)``: ``[cx, cy, ω, s]`` per robot.
    n_points
        Sobol sample points over the map's bounding box (> 0).
    sharpness
        Slope k of the membership sigmoids, per metre; default ``4/spacing`` with
        ``spacing = sqrt(area(bbox)/n_points)``.
    max_iter
        IPOPT iteration limit.
    seed
        Seed of the scrambled Sobol set.
    clearance
        Route clearance from walls and obstacles, metres; default ``objective.clearance``.

    Returns
    -------
    RefineResult
        ``x`` is the refined vector when its exact f is strictly lower than at x0,
        else x0 itself; ``fun`` is the exact f of ``x``, never above ``fun_start``.

    Raises
    ------
    InputError
        A bad argument (``n_points <= 0``, a wrong-sized or non-finite x0, ...), or a
        point set so small that none of its points falls in the map.

    Notes
    -----
    The exact objective ``f = −w1·α + w2·β − w3·γ − w4·δ + η`` is piecewise-smooth polygon
    geometry.  This polishes x0 with a gradient method on a smooth stand-in
    (:class:`~planner.refine.surrogate.SmoothSurrogate`, η replaced by the constraints of
    :class:`~planner.refine.constraints.ClearanceConstraints`), solved by IPOPT
    (:func:`~planner.refine.ipopt.solve`).  The result's rotations are folded back into
    ``[0, 2π/n)`` and the other variables clipped into their boxes; the refined vector is
    kept only if the exact f is strictly lower than at x0, otherwise x0 itself is
    returned.  A worse exact f is never returned.  Deterministic, and silent.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [12, 0], [12, 8], [0, 8]])
    >>> objective = PatrolObjective(world, ("sq",), Sensing.default("omni"),
    ...                             (2.0, 1.0, 1.0, 0.25))
    >>> x0 = np.array([6.0, 4.0, 0.3, 3.0])
    >>> res = refine_casadi(objective, x0, n_points=32, max_iter=2)
    >>> bool(res.fun <= res.fun_start)
    True
    """
    x_start = _check_inputs(objective, x0, n_points, sharpness, max_iter, seed, clearance)
    clearance = objective.clearance if clearance is None else float(clearance)
    fun_start = float(objective(x_start))
    sur = SmoothSurrogate(objective, int(n_points), sharpness, int(seed))
    con = ClearanceConstraints(objective, sur.xs, sur.x, clearance, x_start=x_start)
    f_fn = ca.Function("fsur", [sur.x], [sur.f])
    run = solve(objective, x_start, sur.x, sur.f, f_fn, con.g, con.lbg, max_iter)
    return _accept(objective, x_start, fun_start, run)
