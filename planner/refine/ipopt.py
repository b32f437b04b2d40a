"""The refinement's IPOPT solve: the box, the scaling, the fixed options, the best iterate."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from geometry.sensing import SHAPE_SIDES
from objectives import PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["IpoptRun", "solve"]

_FIRST_STEP = 0.5        # m, length of IPOPT's first quasi-Newton step

#: IPOPT's options: deterministic, silent, limited-memory Hessian.  The start is a good
#: point already: the barrier starts small, and close to it (a large barrier pushes
#: routes off the walls).
_OPTIONS: dict[str, Any] = {
    "print_time": 0,
    "error_on_fail": False,
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.hessian_approximation": "limited-memory",
    "ipopt.tol": 1e-6,
    "ipopt.acceptable_tol": 1e-4,
    "ipopt.mu_init": 1e-5,
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_bound_frac": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_frac": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
}


@dataclass(frozen=True)
class IpoptRun:
    """What one IPOPT solve gave, in the solver's scaled variables.

    Attributes
    ----------
    start
        The start, clipped into the widened box (unscaled).
    scale
        Variable scale D: ``x = D · z``.
    f_scale
        Objective scale: the solver minimised ``f_scale · f̃``.
    fun_surrogate_start
        f̃ at ``start``.
    candidates
        ``(z, f_scale · f̃)`` of the final iterate and, when the surrogate rose on the
        way, of the best feasible iterate seen.
    status, success, nit
        IPOPT's return status, success flag and iteration count.
    """

    start: np.ndarray
    scale: np.ndarray
    f_scale: float
    fun_surrogate_start: float
    candidates: list[tuple[np.ndarray, float]]
    status: str
    success: bool
    nit: int


class _Recorder(ca.Callback):
    """IPOPT iteration callback: remembers the feasible iterate with the lowest surrogate."""

    def __init__(self, nx: int, ng: int, lbg: np.ndarray) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng = nx, ng
        self.lbg = np.asarray(lbg, dtype=float)
        self.best: tuple[np.ndarray, float] | None = None
        self.construct("recorder", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list[Any]) -> list[int]:
        x = np.asarray(arg[0], dtype=float).ravel()
        f = float(arg[1])
        g = np.asarray(arg[2], dtype=float).ravel()
        feasible = not len(g) or bool(np.all(g >= self.lbg - 1e-9))
        if feasible and math.isfinite(f) and np.all(np.isfinite(x)) and (
                self.best is None or f < self.best[1]):
            self.best = (x.copy(), f)
        return [0]


def _box(objective: PatrolObjective) -> tuple[np.ndarray, np.ndarray]:
    """``objective.bounds`` with each rotation box widened to [lo − 1, hi + 1] (any
    rotation is valid; the result is folded back afterwards)."""
    lbx = np.array([lo for lo, _ in objective.bounds], dtype=float)
    ubx = np.array([hi for _, hi in objective.bounds], dtype=float)
    rot = np.arange(objective.dimension) % VARIABLES_PER_ROBOT == 2
    lbx[rot] -= 1.0
    ubx[rot] += 1.0
    return lbx, ubx


def _variable_scale(objective: PatrolObjective, start: np.ndarray) -> np.ndarray:
    """D such that a unit step of z = x / D moves a vertex by about a metre for every
    variable (rotation scaled by the circumradius at the start)."""
    scale = np.ones(objective.dimension)
    for r, shape in enumerate(objective.shapes):
        n = SHAPE_SIDES[shape]
        s0 = start[VARIABLES_PER_ROBOT * r + 3]
        scale[VARIABLES_PER_ROBOT * r + 2] = 2.0 * math.sin(math.pi / n) / s0
    return scale


def solve(objective: PatrolObjective, x_start: np.ndarray, x: ca.MX, f: ca.MX,
          f_fn: ca.Function, g: ca.MX, lbg: np.ndarray, max_iter: int,
          box: tuple[np.ndarray, np.ndarray] | None = None,
          max_seconds: float | None = None) -> IpoptRun:
    """Minimise ``f(x)`` subject to ``g(x) >= lbg`` and the box, from ``x_start``.

    ``box`` replaces the objective's own (rotations widened, :func:`_box`), e.g. with a
    trust region around the start; ``max_seconds`` caps IPOPT's CPU time (for budgeted
    comparisons only: it makes the result depend on the machine).

    Notes
    -----
    The variables are scaled (:func:`_variable_scale`), and the objective so that the
    first quasi-Newton step (B0 = I) is about 0.5 m long.  IPOPT's filter does not force
    the objective down on every step, so an iteration callback keeps the best feasible
    iterate; it and the final iterate are the candidates the caller scores exactly.
    """
    lbx, ubx = _box(objective) if box is None else box
    start = np.clip(x_start, lbx, ubx)
    scale = _variable_scale(objective, start)
    z = ca.MX.sym("z", objective.dimension)
    x_of_z = ca.DM(scale) * z
    grad_fn = ca.Function("grad", [x], [ca.gradient(f, x)])
    grad_z = np.asarray(grad_fn(start), dtype=float).ravel() * scale
    g_inf = float(np.max(np.abs(grad_z))) if np.all(np.isfinite(grad_z)) else 0.0
    f_scale = float(np.clip(_FIRST_STEP / g_inf, 1e-3, 1e4)) if g_inf > 0 else 1.0
    f_z = f_scale * f_fn(x_of_z)
    g_z = ca.Function("con", [x], [g])(x_of_z)

    recorder = _Recorder(objective.dimension, len(lbg), lbg)
    opts = dict(_OPTIONS)
    opts["iteration_callback"] = recorder
    opts["ipopt.max_iter"] = int(max_iter)
    if max_seconds is not None:
        opts["ipopt.max_cpu_time"] = max(float(max_seconds), 1e-3)
    solver = ca.nlpsol("solver", "ipopt", {"x": z, "f": f_z, "g": g_z}, opts)
    fun_sur_start = float(f_fn(start))
    sol = solver(x0=start / scale, lbx=lbx / scale, ubx=ubx / scale, lbg=lbg, ubg=np.inf)
    stats = solver.stats()
    # Candidates for the exact test: the final iterate and, when the surrogate rose on
    # the way (IPOPT's filter does not force descent), the best feasible iterate seen.
    candidates = [(np.asarray(sol["x"], dtype=float).ravel(), float(sol["f"]))]
    if recorder.best is not None and recorder.best[1] < candidates[0][1] - 1e-12 * f_scale:
        candidates.append(recorder.best)
    return IpoptRun(start=start, scale=scale, f_scale=f_scale,
                    fun_surrogate_start=fun_sur_start, candidates=candidates,
                    status=str(stats.get("return_status", "unknown")),
                    success=bool(stats.get("success", False)),
                    nit=int(stats.get("iter_count", 0)))
