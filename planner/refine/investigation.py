"""``refine_investigation``: polish an investigation placement with IPOPT on a smooth
version of its precision score, kept only if the exact objective improves.

The exact score (:mod:`objectives.investigation`) counts a line through a point when the
point lies in the observation's polygon, a step.  Here each step is a logistic of the
point's signed margin to the polygon's sides (slope ``sharpness`` per metre), and the rest
(the lines' normals, their standard errors, q = det J / (det J + tr J / r0²)) is the exact
model written in casadi.  One SX function gives q̃ at one point; it is mapped over the
target's points.  The route rules are the constraints every refinement uses
(:class:`~planner.refine.constraints.ClearanceConstraints`).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from geometry.errors import InputError, describe
from geometry.sensing import antenna_offsets
from objectives.investigation import InvestigationObjective

from .constraints import ClearanceConstraints, _vertices
from .ipopt import solve
from .polish import RefineResult, _accept

__all__ = ["refine_investigation"]

#: Default slope of the membership logistics, per metre.
_SHARPNESS = 8.0


def _sig(z: ca.SX) -> ca.SX:
    return 0.5 * (1.0 + ca.tanh(0.5 * z))


def _edge_sigma(objective: InvestigationObjective, t: ca.SX, length: ca.SX, d: ca.SX, *,
                directional: bool) -> ca.SX:
    noise = objective.noise
    dd = ca.fmax(d, 0.1)
    if directional:
        sigma = ca.sqrt(noise.position_m ** 2 + (dd * noise.angle_rad) ** 2)
    else:
        sigma = noise.position_m * ca.sqrt(1.0 + dd)
    share = ca.fmin(1.0, ca.fmax(0.1, ca.fmin(t, length - t) / (noise.end_m * ca.fmax(dd, 1.0))))
    return sigma / share


def _point_precision(objective: InvestigationObjective, xs: ca.SX, k: float) -> ca.Function:
    """q̃(x, p): the smooth precision of the lines through one point p."""
    p = ca.SX.sym("p", 2)
    jxx = jxy = jyy = 0
    sr = float(objective.sensing.range_m)
    omni = objective.sensing.antenna == "omni"

    def add(nx: ca.SX, ny: ca.SX, weight: ca.SX, sigma: ca.SX) -> None:
        nonlocal jxx, jxy, jyy
        w = weight / sigma ** 2
        jxx, jxy, jyy = jxx + w * nx * nx, jxy + w * nx * ny, jyy + w * ny * ny

    for verts, shape in zip(_vertices(xs, objective), objective.shapes):
        n = len(verts)
        turn = 2.0 * math.pi / n
        for e in range(n):
            (ax, ay), (bx, by) = verts[e], verts[(e + 1) % n]
            length = ca.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
            ux, uy = (bx - ax) / length, (by - ay) / length
            rx, ry = p[0] - ax, p[1] - ay
            if omni:
                t = rx * ux + ry * uy
                h = ux * ry - uy * rx
                inside = (_sig(k * t) * _sig(k * (length - t)) * _sig(k * (sr - h))
                          * _sig(k * (sr + h)))
                add(ux, uy, inside, _edge_sigma(objective, t, length, ca.fabs(h),
                                                directional=False))
                continue
            heading = ca.atan2(uy, ux)
            for psi in antenna_offsets(shape, "directional"):
                cx, cy = ca.cos(heading + psi), ca.sin(heading + psi)
                den = ux * cy - uy * cx
                r = (ux * ry - uy * rx) / den
                t = (rx * cy - ry * cx) / den
                inside = (_sig(k * t) * _sig(k * (length - t)) * _sig(k * r)
                          * _sig(k * (sr - r)))
                add(-cy, cx, inside, _edge_sigma(objective, t, length, r, directional=True))
                # The turn at the edge's end sweeps the boresight clockwise through turn.
                vx, vy = p[0] - bx, p[1] - by
                dist = ca.sqrt(vx ** 2 + vy ** 2 + 1e-12)
                s0, s1 = heading - turn + psi, heading + psi
                inside = (_sig(k * (ca.cos(s0) * vy - ca.sin(s0) * vx))
                          * _sig(k * (vx * ca.sin(s1) - vy * ca.cos(s1))) * _sig(k * (sr - dist)))
                sigma = ca.sqrt(objective.noise.position_m ** 2
                                + (ca.fmax(dist, 0.5) * objective.noise.angle_rad) ** 2)
                add(-vy / dist, vx / dist, inside, sigma)
    det = jxx * jyy - jxy ** 2
    q = det / (det + (jxx + jyy) / objective.resolution_m ** 2 + 1e-12)
    return ca.Function("q", [xs, p], [q])


def refine_investigation(objective: InvestigationObjective, x0: np.ndarray, *,
                         max_iter: int = 60, sharpness: float = _SHARPNESS) -> RefineResult:
    """Polish an investigation placement with IPOPT; never return a worse exact f.

    Parameters
    ----------
    objective
        The exact investigation objective.
    x0
        The start (DE's best), ``(4·robots,)``.
    max_iter
        IPOPT iteration limit.
    sharpness
        Slope of the membership logistics, per metre.

    Returns
    -------
    RefineResult
        ``x`` is the refined vector when its exact f is strictly lower than at x0, else x0.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    >>> objective = InvestigationObjective(world, ("sq", "sq"), Sensing.default("omni"),
    ...                                    np.array([[20.0, 15.0], [21.0, 16.0]]), np.ones(2))
    >>> x0 = np.array([18.0, 15.0, 0.1, 4.0, 23.0, 14.0, 0.5, 4.0])
    >>> res = refine_investigation(objective, x0, max_iter=3)
    >>> bool(res.fun <= res.fun_start)
    True
    """
    if not isinstance(objective, InvestigationObjective):
        raise InputError("refine_investigation", "objective", "an InvestigationObjective",
                         describe(objective))
    if isinstance(max_iter, bool) or not isinstance(max_iter, int) or max_iter < 0:
        raise InputError("refine_investigation", "max_iter", "an integer >= 0",
                         describe(max_iter))
    if not (sharpness > 0 and math.isfinite(sharpness)):
        raise InputError("refine_investigation", "sharpness", "a slope > 0 per metre",
                         describe(sharpness))
    x_start = np.asarray(x0, dtype=float)
    if x_start.shape != (objective.dimension,) or not np.all(np.isfinite(x_start)):
        raise InputError("refine_investigation", "x0",
                         f"{objective.dimension} finite numbers", f"shape {x_start.shape}")
    fun_start = float(objective(x_start))
    xs = ca.SX.sym("x", objective.dimension)
    x = ca.MX.sym("x", objective.dimension)
    q_fn = _point_precision(objective, xs, float(sharpness))
    pts = objective.points
    q_all = q_fn.map(len(pts), "serial")(x, ca.DM(pts.T))
    f = -ca.mtimes(q_all, ca.DM(objective.weights))
    con = ClearanceConstraints(objective, xs, x, objective.clearance, x_start=x_start)
    f_fn = ca.Function("fsur", [x], [f])
    run = solve(objective, x_start, x, f, f_fn, con.g, con.lbg, max_iter)
    return _accept(objective, x_start, fun_start, run)
