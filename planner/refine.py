"""Local refinement of a patrol design: a smooth surrogate of f, polished by casadi + IPOPT.

The exact objective ``f = −w1·α + w2·β − w3·γ − w4·δ + η`` of
:class:`objectives.PatrolObjective` is piecewise-smooth polygon geometry: a global search
(DE) finds a good decision vector, and :func:`refine_casadi` polishes it with a gradient
method on a smooth stand-in, then keeps the result only if the *exact* f got lower.

Smooth formulation
------------------
Decision vector: 4 variables per robot, ``[cx, cy, ω, s]``, as in ``PatrolObjective``.
Everything below is a casadi expression of it.

* **Shapes.**  The vertex formula of :func:`geometry.shapes.patrol_vertices`: vertex k at
  angle ``ω + π/2 + π/n − 2πk/n`` from the centroid, circumradius ``s/(2 sin(π/n))``;
  the heading of edge k (vertex k → k+1) is ``h_k = ω − 2πk/n`` (the same direction,
  written in closed form).
* **Sample points.**  A fixed scrambled Sobol set (``scipy.stats.qmc.Sobol``, seeded by
  ``seed``) of ``n_points`` points over the map's bounding box.  Points inside M
  (``shapely.contains_xy(world.free, ...)``) carry weight ``area(M)/n_kept`` and give α, γ;
  β uses all bounding-box points, since E_r may leave M.  (Parts of E_r beyond the
  bounding box are not seen by the surrogate's β.)
* **Soft membership** of a point p in an observation, with ``σ(z) = (1 + tanh(z/2))/2``
  and sharpness k (default ``4/spacing``, spacing = ``sqrt(area(bbox)/n_points)``):

  - omni edge rectangle and directional edge parallelogram: ``Π σ(k·d_i(p))`` over the
    signed distances (metres, positive inside) to its four sides;
  - directional turn sector at apex V, bearings [a0, a1] (width 2π/n < π):
    ``σ(k·(S_R − |p−V|)) · σ(k·cross(u(a0), p−V)) · σ(−k·cross(u(a1), p−V))``, the
    crosses being signed distances to the two bounding rays' lines.
* **Independence** of two observations (line directions ≥ θmin apart modulo π):

  - two edges of one robot: fixed by the shape (their directions turn together), so it
    is decided once, exactly, and such a pair enters with weight 1 or not at all;
  - two edges of different robots: a smooth weight of the rotations,
    ``σ(k_ang·(|sin(φ_i − φ_j)|_ε − sin θmin))`` (|sin| is the angular distance
    modulo π; ``|z|_ε = sqrt(z² + ε²)``), k_ang = 60 per unit of sine (≈ ±2° wide);
  - any pair with a turn (directional only, within a robot and across robots): the turn's
    line is taken as the bearing from its apex to the point (as the exact geometry
    does), so the weight is the same sigmoid of ``|sin|`` of the angle between that
    bearing and the edge's line (``|cross(e_φ, p−V)| / |p−V|``) or between the two
    bearings (``|cross(p−V1, p−V2)| / (|p−V1| |p−V2|)``); two turns at the same vertex
    of one robot are never independent and are left out.
* **Soft triangulability.**  Observations that are never independent of each other (the
  edges of one robot whose lines are parallel; the two antennas' turns at one vertex) form
  a group with the soft OR ``M_G = 1 − Π_{i∈G} (1 − μ_i)``, and pairs run over groups:
  robot r, ``m_r(p) = 1 − Π_{group pairs (G, H) of r} (1 − w_GH M_G M_H)``; union
  ``u(p) = 1 − Π_r (1 − m_r(p))``; joint ``T(p) = 1 − Π_{all group pairs} (1 − w_GH M_G M_H)``.
  On 0/1 memberships this is exactly "two independent observations contain p", and it
  costs ~6× fewer pair terms than observation pairs (directional, 4 robots: 27 groups,
  351 pairs instead of 64 observations, ~2,000 pairs).
  ``α̃ = Σ_{p∈M} w_p u(p)/area(M)``, ``τ̃`` likewise with T, ``γ̃ = τ̃ − α̃``,
  ``β̃ = 1 − Σ_p u(p) / Σ_p Σ_r m_r(p)`` over the bounding-box points, and δ̃ the formula
  of :func:`objectives.metrics.direction_diversity`,
  ``1 − sqrt(C² + S² + ε²)`` with ``C, S`` the mean cos/sin of ``m·φ_r``.
  The surrogate is ``f̃ = −w1·α̃ + w2·β̃ − w3·γ̃ − w4·δ̃``; η is replaced by constraints.
  It is one SX function of a point, mapped (serially) over the point set, so the graph
  does not grow with ``n_points``.
* **Clearance constraints.**  A signed distance of M (positive inside; shapely distance to
  M's boundary on a grid of ~0.25 m over the bounding box plus a 2 m margin, sign from
  ``contains_xy``) becomes a casadi ``interpolant('sdf', 'bspline', ...)`` (the
  ``smooth_linear`` algorithm: C¹, no overshoot at the creases of a distance function,
  and ~6× faster to build than the default cubic fit).  Every route is sampled at its
  vertices plus at least 5 points per edge (spacing ≤ 1 m at the largest allowed edge),
  and ``sdf(q) ≥ clearance + 0.02 m`` is imposed (the small margin absorbs the
  interpolation error so that an accepted point also passes the exact η test).
* **Bounds.**  ``objective.bounds``, with each rotation box widened to ``[lo − 1, hi + 1]``
  (any rotation is valid); the result's rotation is folded back into ``[0, 2π/n)``, and
  the other variables clipped into their boxes.
* **Solver.**  ``casadi.nlpsol('solver', 'ipopt', ...)`` with a limited-memory Hessian and
  fixed options (deterministic; all output suppressed).  The variables are scaled so that
  a unit step moves a vertex by about a metre (rotation times the circumradius at x0), the
  objective so that the first quasi-Newton step is about 0.5 m, and the barrier starts
  small (``mu_init`` 1e-5, warm-start pushes 1e-6): the start is a good point already,
  and a large barrier pushes routes off the walls.  IPOPT's filter does not force the
  objective down on every step, so an iteration callback keeps the best feasible iterate;
  it and the final iterate are scored exactly.

The refined vector is kept only if the exact f of :class:`PatrolObjective` is strictly
lower than at x0; otherwise x0 itself is returned.  A worse exact f is never returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real

import casadi as ca
import numpy as np
import shapely
from scipy.stats import qmc

from geometry.errors import InputError, describe
from geometry.sensing import SHAPE_SIDES, antenna_offsets
from objectives import PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["RefineResult", "refine_casadi"]

_K_ANGLE = 60.0          # independence sigmoid slope, per unit of |sin Δ|
_EPS_ABS = 1e-3          # |z|_ε = sqrt(z² + ε²) for |sin Δ|
_EPS_DIST = 1e-3         # m; |p − V| smoothed at the apex
_EPS_DELTA = 1e-6        # resultant length smoothed at 0
_SDF_STEP = 0.25         # m, grid of the signed distance
_SDF_MAX_NODES = 400     # grid nodes per axis at most (the step grows on big maps)
_SDF_PAD = 2.0           # m, grid margin around the map's bounding box
_SDF_MARGIN = 0.02       # m, added to the clearance in the constraints
_EDGE_SAMPLE_STEP = 1.0  # m, route sample spacing at the largest allowed edge
_MIN_EDGE_SAMPLES = 5
_FIRST_STEP = 0.5        # m, length of IPOPT's first quasi-Newton step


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


def _sigmoid(z):
    return 0.5 + 0.5 * ca.tanh(0.5 * z)


def _sobol_points(bounds: tuple[float, float, float, float], n: int, seed: int) -> np.ndarray:
    try:
        sampler = qmc.Sobol(d=2, scramble=True, rng=seed)
    except TypeError:  # scipy < 1.15 names it seed
        sampler = qmc.Sobol(d=2, scramble=True, seed=seed)
    # A power-of-two draw keeps scipy quiet; the first n points of it are used.
    unit = sampler.random_base2(max(0, math.ceil(math.log2(n))))[:n]
    x0, y0, x1, y1 = bounds
    return qmc.scale(unit, [x0, y0], [x1, y1])


class _Obs:
    """One observation: its parameters for the per-point function, and its structure."""

    __slots__ = ("robot", "kind", "params", "direction", "group")

    def __init__(self, robot: int, kind: str, params: list, direction, group: tuple) -> None:
        self.robot = robot
        self.kind = kind            # "edge" (4 sides) or "turn" (sector)
        self.params = params        # list of SX scalars
        self.direction = direction  # SX line direction (edges) or None
        # Observations of one group never give independent lines: (robot, "edge", line
        # direction at ω = 0 modulo π) or (robot, "turn", vertex).
        self.group = group


def _angular_distance(a: float, b: float) -> float:
    d = (a - b) % math.pi
    return min(d, math.pi - d)


def _edge_group(robot: int, base_direction: float) -> tuple:
    """Group key of an edge whose line direction is ``ω + base_direction``."""
    d = base_direction % math.pi
    if math.pi - d < 1e-9:
        d = 0.0
    return (robot, "edge", round(d, 9))


def _side(start_x, start_y, dir_x, dir_y, orient: float) -> list:
    """(a, b, c) with a·px + b·py + c = orient · cross(dir, p − start)."""
    return [-orient * dir_y, orient * dir_x, -orient * (dir_x * start_y - dir_y * start_x)]


def _observations(xsym: ca.SX, shapes: tuple[str, ...], antenna: str, range_m: float
                  ) -> list[_Obs]:
    obs: list[_Obs] = []
    sr = range_m
    for r, shape in enumerate(shapes):
        n = SHAPE_SIDES[shape]
        base = VARIABLES_PER_ROBOT * r
        cx, cy, w, s = (xsym[base + q] for q in range(VARIABLES_PER_ROBOT))
        radius = s / (2.0 * math.sin(math.pi / n))
        vx, vy = [], []
        for k in range(n):
            ang = w + math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n
            vx.append(cx + radius * ca.cos(ang))
            vy.append(cy + radius * ca.sin(ang))
        for k in range(n):
            ax, ay, bx, by = vx[k], vy[k], vx[(k + 1) % n], vy[(k + 1) % n]
            h = w - 2.0 * math.pi * k / n
            tx, ty = ca.cos(h), ca.sin(h)
            if antenna == "omni":
                nx, ny = -ty, tx          # left normal
                px, py = sr * nx, sr * ny
                sides = (_side(ax + px, ay + py, tx, ty, -1.0)
                         + _side(bx + px, by + py, -nx, -ny, -1.0)
                         + _side(bx - px, by - py, -tx, -ty, -1.0)
                         + _side(ax - px, ay - py, nx, ny, -1.0))
                phi = h + math.pi / 2
                group = _edge_group(r, math.pi / 2 - 2.0 * math.pi * k / n)
                obs.append(_Obs(r, "edge", sides + [ca.cos(phi), ca.sin(phi)], phi, group))
                continue
            for psi in antenna_offsets(shape, antenna):
                orient = 1.0 if psi > 0 else -1.0
                phi = h + psi
                ux, uy = ca.cos(phi), ca.sin(phi)
                fx, fy = sr * ux, sr * uy
                sides = (_side(ax, ay, tx, ty, orient)
                         + _side(bx, by, ux, uy, orient)
                         + _side(bx + fx, by + fy, -tx, -ty, orient)
                         + _side(ax + fx, ay + fy, -ux, -uy, orient))
                group = _edge_group(r, psi - 2.0 * math.pi * k / n)
                obs.append(_Obs(r, "edge", sides + [ux, uy], phi, group))
                # Clockwise turn at vertex k+1: boresight bearings [h_k + ψ − 2π/n, h_k + ψ].
                a0 = phi - 2.0 * math.pi / n
                u0x, u0y = ca.cos(a0), ca.sin(a0)
                params = [bx, by] + _side(bx, by, u0x, u0y, 1.0) + _side(bx, by, ux, uy, -1.0)
                obs.append(_Obs(r, "turn", params, None, (r, "turn", (k + 1) % n)))
    return obs


def _soft_abs(z):
    return ca.sqrt(z * z + _EPS_ABS**2)


class _Surrogate:
    """The smooth surrogate and the clearance constraints, as casadi functions of x."""

    def __init__(self, objective: PatrolObjective, n_points: int, sharpness: float | None,
                 seed: int, clearance: float) -> None:
        world = objective.world
        sensing = objective.sensing
        shapes = tuple(objective.shapes)
        antenna = sensing.antenna
        sr = sensing.range_m
        theta_min = sensing.theta_min
        sin_min = math.sin(theta_min)
        bbox = world.bounds
        bx0, by0, bx1, by1 = bbox
        bbox_area = (bx1 - bx0) * (by1 - by0)

        pts = _sobol_points(bbox, n_points, seed)
        inside = shapely.contains_xy(world.free, pts[:, 0], pts[:, 1])
        n_kept = int(np.count_nonzero(inside))
        if n_kept == 0:
            raise InputError("n_points", "", "enough points that some fall inside the map",
                             f"{n_points} points, none inside")
        spacing = math.sqrt(bbox_area / n_points)
        k = 4.0 / spacing if sharpness is None else float(sharpness)
        self.sharpness = k
        self.n_kept = n_kept

        dim = objective.dimension
        xs = ca.SX.sym("x", dim)
        obs = _observations(xs, shapes, antenna, sr)
        sizes = [len(o.params) for o in obs]
        offs = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        gvec = ca.vertcat(*[v for o in obs for v in o.params])

        # ---- groups and pairs ----------------------------------------------------------------
        # Observations that can never be independent of each other (edges of one robot with
        # the same line direction modulo π; turns at the same vertex of one robot) form a
        # group, softly OR-ed: M_G = 1 − Π_{i∈G} (1 − μ_i).  Pairs run over groups; on 0/1
        # memberships this is the same "two independent observations" test as over pairs
        # of observations, at a fraction of the cost.
        keys: list[tuple] = []
        members: dict[tuple, list[int]] = {}
        for q, o in enumerate(obs):
            if o.group not in members:
                keys.append(o.group)
                members[o.group] = []
            members[o.group].append(q)
        within: dict[int, list[tuple[int, int, str]]] = {r: [] for r in range(len(shapes))}
        cross: list[tuple[int, int, str]] = []
        cross_edge_pairs: list[tuple[int, int]] = []
        for i in range(len(keys)):
            for j in range(i + 1, len(keys)):
                ki, kj = keys[i], keys[j]
                same = ki[0] == kj[0]
                edge_i, edge_j = ki[1] == "edge", kj[1] == "edge"
                if edge_i and edge_j:
                    if same:
                        if _angular_distance(ki[2], kj[2]) >= theta_min - 1e-9:
                            within[ki[0]].append((i, j, "one"))
                    else:
                        cross.append((i, j, f"w{len(cross_edge_pairs)}"))
                        cross_edge_pairs.append((i, j))
                    continue
                kind = "tt" if edge_i == edge_j else "te"
                (within[ki[0]] if same else cross).append((i, j, kind))
        rep = [obs[members[key][0]] for key in keys]

        # Cross-robot edge-edge independence weights depend on x only.
        wc_list = []
        for i, j in cross_edge_pairs:
            d = rep[i].direction - rep[j].direction
            wc_list.append(_sigmoid(_K_ANGLE * (_soft_abs(ca.sin(d)) - sin_min)))
        n_wc = len(wc_list)
        wc_expr = ca.vertcat(*wc_list) if wc_list else ca.SX(0, 1)

        # ---- per-point function ----------------------------------------------------------
        g = ca.SX.sym("g", int(offs[-1]))
        wc = ca.SX.sym("wc", n_wc)
        p = ca.SX.sym("p", 2)
        px, py = p[0], p[1]
        mu = []
        for q, o in enumerate(obs):
            gp = [g[int(offs[q]) + t] for t in range(sizes[q])]
            if o.kind == "edge":
                val = 1
                for side in range(4):
                    a, b, c = gp[3 * side: 3 * side + 3]
                    val = val * _sigmoid(k * (a * px + b * py + c))
                mu.append(val)
            else:
                vx, vy = gp[0], gp[1]
                dx, dy = px - vx, py - vy
                dist = ca.sqrt(dx * dx + dy * dy + _EPS_DIST**2)
                a0, b0, c0, a1, b1, c1 = gp[2:8]
                mu.append(_sigmoid(k * (sr - dist)) * _sigmoid(k * (a0 * px + b0 * py + c0))
                          * _sigmoid(k * (a1 * px + b1 * py + c1)))
        group_mu, bearing, edge_dir = [], [], []
        for key in keys:
            idx = members[key]
            miss_g = 1
            for q in idx:
                miss_g = miss_g * (1 - mu[q])
            group_mu.append(1 - miss_g if len(idx) > 1 else mu[idx[0]])
            first = obs[idx[0]]
            gp0 = int(offs[idx[0]])
            if first.kind == "edge":
                edge_dir.append((g[gp0 + 12], g[gp0 + 13]))
                bearing.append(None)
            else:
                dx, dy = px - g[gp0], py - g[gp0 + 1]
                dist = ca.sqrt(dx * dx + dy * dy + _EPS_DIST**2)
                bearing.append((dx / dist, dy / dist))   # unit bearing apex → p
                edge_dir.append(None)

        def weight(i: int, j: int, kind: str):
            if kind == "one":
                return 1
            if kind.startswith("w"):
                return wc[int(kind[1:])]
            if kind == "te":
                t, e = (i, j) if bearing[i] is not None else (j, i)
                (bx_, by_), (ex, ey) = bearing[t], edge_dir[e]
                sin_d = ex * by_ - ey * bx_
            else:
                (b1x, b1y), (b2x, b2y) = bearing[i], bearing[j]
                sin_d = b1x * b2y - b1y * b2x
            return _sigmoid(_K_ANGLE * (_soft_abs(sin_d) - sin_min))

        def survive(pairs):
            prod = 1
            for i, j, kind in pairs:
                prod = prod * (1 - weight(i, j, kind) * group_mu[i] * group_mu[j])
            return prod

        miss = [survive(within[r]) for r in range(len(shapes))]   # 1 − m_r
        miss_all = 1
        for v in miss:
            miss_all = miss_all * v
        u = 1 - miss_all
        t_joint = 1 - miss_all * survive(cross)
        m_sum = sum(1 - v for v in miss)
        point_fn = ca.Function("point", [g, wc, p], [ca.vertcat(u, t_joint, m_sum)])
        self.n_groups = len(keys)
        self.n_pairs = len(cross) + sum(len(v) for v in within.values())

        # ---- assemble on MX --------------------------------------------------------------
        x = ca.MX.sym("x", dim)
        geo_fn = ca.Function("geo", [xs], [gvec, wc_expr])
        g_mx, wc_mx = geo_fn(x)
        n = len(pts)
        out = point_fn.map(n, "serial")(g_mx, wc_mx, ca.DM(pts.T))       # 3 × n
        w_in = ca.DM(inside.astype(float) / n_kept)
        alpha = ca.mtimes(out[0, :], w_in)
        tau = ca.mtimes(out[1, :], w_in)
        gamma = tau - alpha
        union_sum = ca.sum2(out[0, :])
        total = ca.sum2(out[2, :])
        beta = (total - union_sum) / (total + 1e-9)
        delta = self._delta(xs, shapes, antenna)
        delta_mx = ca.Function("delta", [xs], [delta])(x)
        w1, w2, w3, w4 = objective.weights
        f_sur = -w1 * alpha + w2 * beta - w3 * gamma - w4 * delta_mx

        # ---- clearance constraints ---------------------------------------------------------
        q_fn, n_q = self._route_samples(xs, objective)
        sdf = self._sdf(world)
        g_con = ca.transpose(sdf.map(n_q, "serial")(q_fn(x)))
        self.x = x
        self.f = f_sur
        self.g = g_con
        self.lbg = np.full(n_q, clearance + _SDF_MARGIN)
        self.f_fn = ca.Function("fsur", [x], [f_sur])

    @staticmethod
    def _delta(xs: ca.SX, shapes: tuple[str, ...], antenna: str):
        if len(shapes) < 2:
            return ca.SX(0)
        ks = [2 if SHAPE_SIDES[s] == 4 else 3 for s in shapes]
        harmonic = 2 * math.lcm(*ks)  # as objectives.metrics._phase_harmonic
        c = s_ = 0
        for r, shape in enumerate(shapes):
            off = math.pi / 2 if antenna == "omni" else antenna_offsets(shape, antenna)[0]
            phase = harmonic * (xs[VARIABLES_PER_ROBOT * r + 2] + off)
            c = c + ca.cos(phase)
            s_ = s_ + ca.sin(phase)
        c, s_ = c / len(shapes), s_ / len(shapes)
        return 1 - ca.sqrt(c * c + s_ * s_ + _EPS_DELTA**2)

    @staticmethod
    def _route_samples(xs: ca.SX, objective: PatrolObjective):
        cols = []
        bounds = objective.bounds
        for r, shape in enumerate(objective.shapes):
            n = SHAPE_SIDES[shape]
            base = VARIABLES_PER_ROBOT * r
            cx, cy, w, s = (xs[base + q] for q in range(VARIABLES_PER_ROBOT))
            radius = s / (2.0 * math.sin(math.pi / n))
            s_hi = bounds[base + 3][1]
            per_edge = max(_MIN_EDGE_SAMPLES, math.ceil(s_hi / _EDGE_SAMPLE_STEP))
            ang = [w + math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n for k in range(n)]
            verts = [(cx + radius * ca.cos(a), cy + radius * ca.sin(a)) for a in ang]
            for k in range(n):
                (ax, ay), (bx, by) = verts[k], verts[(k + 1) % n]
                for t in np.arange(per_edge + 1) / (per_edge + 1):  # vertex k, then interior
                    cols.append(ca.vertcat(ax + t * (bx - ax), ay + t * (by - ay)))
        q = ca.horzcat(*cols)
        return ca.Function("route_samples", [xs], [q]), len(cols)

    @staticmethod
    def _sdf(world) -> ca.Function:
        x0, y0, x1, y1 = world.bounds
        x0, y0, x1, y1 = x0 - _SDF_PAD, y0 - _SDF_PAD, x1 + _SDF_PAD, y1 + _SDF_PAD
        step = max(_SDF_STEP, max(x1 - x0, y1 - y0) / (_SDF_MAX_NODES - 1))
        xs = np.linspace(x0, x1, max(2, math.ceil((x1 - x0) / step) + 1))
        ys = np.linspace(y0, y1, max(2, math.ceil((y1 - y0) / step) + 1))
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        free = world.free
        dist = shapely.distance(free.boundary, shapely.points(gx.ravel(), gy.ravel()))
        dist = dist.reshape(gx.shape)
        values = np.where(shapely.contains_xy(free, gx, gy), dist, -dist)
        return ca.interpolant("sdf", "bspline", [xs, ys], values.ravel(order="F"),
                              {"algorithm": "smooth_linear"})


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

    def eval(self, arg):
        x = np.asarray(arg[0], dtype=float).ravel()
        f = float(arg[1])
        g = np.asarray(arg[2], dtype=float).ravel()
        feasible = not len(g) or bool(np.all(g >= self.lbg - 1e-9))
        if feasible and math.isfinite(f) and np.all(np.isfinite(x)) and (
                self.best is None or f < self.best[1]):
            self.best = (x.copy(), f)
        return [0]


def _check_inputs(objective, x0, n_points, sharpness, max_iter, seed, clearance):
    if not isinstance(objective, PatrolObjective):
        raise InputError("objective", "", "a PatrolObjective", describe(objective))
    if isinstance(n_points, bool) or not isinstance(n_points, Integral) or n_points <= 0:
        raise InputError("n_points", "", "an integer > 0", describe(n_points))
    if isinstance(max_iter, bool) or not isinstance(max_iter, Integral) or max_iter < 0:
        raise InputError("max_iter", "", "an integer >= 0", describe(max_iter))
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise InputError("seed", "", "an integer >= 0", describe(seed))
    if sharpness is not None and (isinstance(sharpness, bool) or not isinstance(sharpness, Real)
                                  or not math.isfinite(sharpness) or sharpness <= 0):
        raise InputError("sharpness", "", "a number > 0 per metre, or None", describe(sharpness))
    if clearance is not None and (isinstance(clearance, bool) or not isinstance(clearance, Real)
                                  or not math.isfinite(clearance) or clearance < 0):
        raise InputError("clearance", "", "a distance >= 0 m, or None", describe(clearance))
    try:
        x = np.array(x0, dtype=float)
    except (TypeError, ValueError):
        raise InputError("x0", "", f"a vector of {objective.dimension} numbers",
                         describe(x0)) from None
    if x.shape != (objective.dimension,):
        raise InputError("x0", "", f"a vector of {objective.dimension} numbers",
                         f"shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError("x0", "", "finite numbers", describe(x0))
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


def refine_casadi(objective: PatrolObjective, x0, *, n_points: int = 1500,
                  sharpness: float | None = None, max_iter: int = 60, seed: int = 0,
                  clearance: float | None = None) -> RefineResult:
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
    """
    x_start = _check_inputs(objective, x0, n_points, sharpness, max_iter, seed, clearance)
    clearance = objective.clearance if clearance is None else float(clearance)
    fun_start = float(objective(x_start))

    sur = _Surrogate(objective, int(n_points), sharpness, int(seed), clearance)
    lbx = np.array([lo for lo, _ in objective.bounds], dtype=float)
    ubx = np.array([hi for _, hi in objective.bounds], dtype=float)
    rot = np.arange(objective.dimension) % VARIABLES_PER_ROBOT == 2
    lbx[rot] -= 1.0
    ubx[rot] += 1.0
    # Scaled variables z = x / D: a unit step moves a vertex by about a metre for every
    # variable (rotation scaled by the circumradius), and the objective is scaled so that
    # the first quasi-Newton step (B0 = I) is about _FIRST_STEP metres long.
    start = np.clip(x_start, lbx, ubx)
    scale = np.ones(objective.dimension)
    for r, shape in enumerate(objective.shapes):
        n = SHAPE_SIDES[shape]
        s0 = start[VARIABLES_PER_ROBOT * r + 3]
        scale[VARIABLES_PER_ROBOT * r + 2] = 2.0 * math.sin(math.pi / n) / s0
    z = ca.MX.sym("z", objective.dimension)
    x_of_z = ca.DM(scale) * z
    grad_fn = ca.Function("grad", [sur.x], [ca.gradient(sur.f, sur.x)])
    grad_z = np.asarray(grad_fn(start), dtype=float).ravel() * scale
    g_inf = float(np.max(np.abs(grad_z))) if np.all(np.isfinite(grad_z)) else 0.0
    f_scale = float(np.clip(_FIRST_STEP / g_inf, 1e-3, 1e4)) if g_inf > 0 else 1.0
    f_z = f_scale * sur.f_fn(x_of_z)
    g_z = ca.Function("con", [sur.x], [sur.g])(x_of_z)

    recorder = _Recorder(objective.dimension, len(sur.lbg), sur.lbg)
    opts = {
        "print_time": 0,
        "error_on_fail": False,
        "iteration_callback": recorder,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": int(max_iter),
        "ipopt.hessian_approximation": "limited-memory",
        "ipopt.tol": 1e-6,
        "ipopt.acceptable_tol": 1e-4,
        # The start is a good point already: start the barrier small, and close to it.
        "ipopt.mu_init": 1e-5,
        "ipopt.warm_start_init_point": "yes",
        "ipopt.warm_start_bound_push": 1e-6,
        "ipopt.warm_start_bound_frac": 1e-6,
        "ipopt.warm_start_slack_bound_push": 1e-6,
        "ipopt.warm_start_slack_bound_frac": 1e-6,
        "ipopt.warm_start_mult_bound_push": 1e-6,
    }
    solver = ca.nlpsol("solver", "ipopt", {"x": z, "f": f_z, "g": g_z}, opts)
    fun_sur_start = float(sur.f_fn(start))
    sol = solver(x0=start / scale, lbx=lbx / scale, ubx=ubx / scale, lbg=sur.lbg, ubg=np.inf)
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    success = bool(stats.get("success", False))
    nit = int(stats.get("iter_count", 0))

    # Candidates for the exact test: the final iterate and, when the surrogate rose on
    # the way (IPOPT's filter does not force descent), the best feasible iterate seen.
    candidates = [(np.asarray(sol["x"], dtype=float).ravel(), float(sol["f"]))]
    if recorder.best is not None and recorder.best[1] < candidates[0][1] - 1e-12 * f_scale:
        candidates.append(recorder.best)
    x_ref, fun_end, fun_sur_end = x_start, math.inf, fun_sur_start
    for z_c, f_c in candidates:
        x_c = z_c * scale
        if not (np.all(np.isfinite(x_c)) and math.isfinite(f_c)):
            continue
        x_c = _tidy(objective, x_c)
        exact = float(objective(x_c))
        if exact < fun_end:
            x_ref, fun_end, fun_sur_end = x_c, exact, f_c / f_scale
    improved = fun_end < fun_start
    if improved:
        x_out, fun_out = x_ref, fun_end
        message = f"IPOPT {status}; exact f {fun_start:.6g} -> {fun_end:.6g}, refined point kept"
    else:
        x_out, fun_out = x_start, fun_start
        message = (f"IPOPT {status}; exact f {fun_start:.6g} -> {fun_end:.6g} did not improve, "
                   "start kept")
    return RefineResult(x=x_out, fun=fun_out, fun_start=fun_start,
                        fun_surrogate_start=fun_sur_start, fun_surrogate_end=fun_sur_end,
                        improved=bool(improved), success=success, status=status,
                        message=message, nit=nit)
