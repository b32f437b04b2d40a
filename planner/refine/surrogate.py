"""The smooth surrogate f̃ of the patrol objective, as a casadi function of the decision vector.

:class:`SmoothSurrogate` replaces the exact, piecewise-smooth polygon geometry of
:class:`objectives.PatrolObjective` by soft memberships over a fixed point set, so that a
gradient method can polish a design.  η is not part of it: the refinement imposes
clearance as constraints instead (:mod:`planner.refine.constraints`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np
import shapely
from scipy.stats import qmc

from geometry import Map
from geometry.errors import InputError
from geometry.sensing import SHAPE_SIDES, antenna_offsets
from objectives import PatrolObjective
from objectives.objective import VARIABLES_PER_ROBOT

__all__ = ["SmoothSurrogate", "sobol_points"]

_K_ANGLE = 60.0          # independence sigmoid slope, per unit of |sin Δ|
_EPS_ABS = 1e-3          # |z|_ε = sqrt(z² + ε²) for |sin Δ|
_EPS_DIST = 1e-3         # m; |p − V| smoothed at the apex
_EPS_DELTA = 1e-6        # resultant length smoothed at 0

#: A group key: (robot, "edge", line direction at ω = 0 modulo π) or (robot, "turn", vertex).
GroupKey = tuple[int, str, Any]
#: A pair of groups (i, j) and how its independence weight is formed: "one" (fixed 1),
#: "w<k>" (the k-th cross-robot edge weight), "te" (turn and edge), "tt" (two turns).
Pair = tuple[int, int, str]


def _sigmoid(z: Any) -> Any:
    return 0.5 + 0.5 * ca.tanh(0.5 * z)


def _soft_abs(z: Any) -> Any:
    return ca.sqrt(z * z + _EPS_ABS**2)


def sobol_points(bounds: tuple[float, float, float, float], n: int, seed: int) -> np.ndarray:
    """The first ``n`` points of a scrambled Sobol set over ``bounds`` (x0, y0, x1, y1)."""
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

    def __init__(self, robot: int, kind: str, params: list, direction: Any,
                 group: GroupKey) -> None:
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


def _edge_group(robot: int, base_direction: float) -> GroupKey:
    """Group key of an edge whose line direction is ``ω + base_direction``."""
    d = base_direction % math.pi
    if math.pi - d < 1e-9:
        d = 0.0
    return (robot, "edge", round(d, 9))


def _side(start_x: Any, start_y: Any, dir_x: Any, dir_y: Any, orient: float) -> list:
    """(a, b, c) with a·px + b·py + c = orient · cross(dir, p − start)."""
    return [-orient * dir_y, orient * dir_x, -orient * (dir_x * start_y - dir_y * start_x)]


def _observations(xsym: ca.SX, shapes: tuple[str, ...], antenna: str, range_m: float
                  ) -> list[_Obs]:
    """Every observation of the swarm, as parameters (SX expressions of ``xsym``)."""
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
            if antenna == "omni":
                obs.append(_omni_edge(r, k, n, h, ax, ay, bx, by, sr))
            else:
                obs += _directional_edge(r, k, n, h, shape, antenna, ax, ay, bx, by, sr)
    return obs


def _omni_edge(r: int, k: int, n: int, h: Any, ax: Any, ay: Any, bx: Any, by: Any,
               sr: float) -> _Obs:
    """The rectangle of edge k (heading h, a → b) of robot r."""
    tx, ty = ca.cos(h), ca.sin(h)
    nx, ny = -ty, tx          # left normal
    px, py = sr * nx, sr * ny
    sides = (_side(ax + px, ay + py, tx, ty, -1.0)
             + _side(bx + px, by + py, -nx, -ny, -1.0)
             + _side(bx - px, by - py, -tx, -ty, -1.0)
             + _side(ax - px, ay - py, nx, ny, -1.0))
    phi = h + math.pi / 2
    group = _edge_group(r, math.pi / 2 - 2.0 * math.pi * k / n)
    return _Obs(r, "edge", sides + [ca.cos(phi), ca.sin(phi)], phi, group)


def _directional_edge(r: int, k: int, n: int, h: Any, shape: str, antenna: str, ax: Any,
                      ay: Any, bx: Any, by: Any, sr: float) -> list[_Obs]:
    """Per antenna of edge k of robot r: the edge's parallelogram, then the turn sector at
    vertex k+1."""
    out = []
    tx, ty = ca.cos(h), ca.sin(h)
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
        out.append(_Obs(r, "edge", sides + [ux, uy], phi, group))
        # Clockwise turn at vertex k+1: boresight bearings [h_k + ψ − 2π/n, h_k + ψ].
        a0 = phi - 2.0 * math.pi / n
        u0x, u0y = ca.cos(a0), ca.sin(a0)
        params = [bx, by] + _side(bx, by, u0x, u0y, 1.0) + _side(bx, by, ux, uy, -1.0)
        out.append(_Obs(r, "turn", params, None, (r, "turn", (k + 1) % n)))
    return out


def _group_pairs(obs: list[_Obs], n_robots: int, theta_min: float
                 ) -> tuple[list[GroupKey], dict[GroupKey, list[int]], dict[int, list[Pair]],
                            list[Pair], list[tuple[int, int]]]:
    """Groups of observations and the pairs of groups that can triangulate.

    Observations that can never be independent of each other (edges of one robot with
    the same line direction modulo π; turns at the same vertex of one robot) form a
    group, softly OR-ed: M_G = 1 − Π_{i∈G} (1 − μ_i).  Pairs run over groups; on 0/1
    memberships this is the same "two independent observations" test as over pairs of
    observations, at a fraction of the cost.

    Returns the group keys in order, their members, the within-robot pairs per robot,
    the cross-robot pairs, and the cross-robot edge-edge pairs (whose weights depend on
    x only).
    """
    keys: list[GroupKey] = []
    members: dict[GroupKey, list[int]] = {}
    for q, o in enumerate(obs):
        if o.group not in members:
            keys.append(o.group)
            members[o.group] = []
        members[o.group].append(q)
    within: dict[int, list[Pair]] = {r: [] for r in range(n_robots)}
    cross: list[Pair] = []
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
    return keys, members, within, cross, cross_edge_pairs


class SmoothSurrogate:
    """The smooth surrogate f̃ of f, over a fixed Sobol point set.

    Parameters
    ----------
    objective
        The exact objective (map, shapes, sensing, weights).
    n_points
        Sobol points over the map's bounding box.
    sharpness
        Slope k of the membership sigmoids, per metre; None: ``4/spacing``.
    seed
        Seed of the scrambled Sobol set.

    Attributes
    ----------
    xs
        The SX decision vector of the per-observation expressions.
    x
        The MX decision vector ``f`` is an expression of.
    f
        f̃ as an MX expression of ``x``.
    sharpness, n_kept, n_groups, n_pairs
        The sigmoid slope used, the points inside M, the observation groups and the
        group pairs.

    Raises
    ------
    InputError
        ``n_points``: none of the points falls inside the map.

    Notes
    -----
    Decision vector: 4 variables per robot, ``[cx, cy, ω, s]``, as in ``PatrolObjective``.

    * **Shapes.**  The vertex formula of :func:`geometry.shapes.patrol_vertices`: vertex k
      at angle ``ω + π/2 + π/n − 2πk/n`` from the centroid, circumradius
      ``s/(2 sin(π/n))``; the heading of edge k (vertex k → k+1) is ``h_k = ω − 2πk/n``.
    * **Sample points.**  A fixed scrambled Sobol set (:func:`sobol_points`) of
      ``n_points`` points over the map's bounding box.  Points inside M carry weight
      ``area(M)/n_kept`` and give α, γ; β uses all bounding-box points, since E_r may
      leave M.  (Parts of E_r beyond the bounding box are not seen by the surrogate's β.)
    * **Soft membership** of a point p in an observation, with
      ``σ(z) = (1 + tanh(z/2))/2`` and sharpness k (default ``4/spacing``, spacing =
      ``sqrt(area(bbox)/n_points)``):

      - omni edge rectangle and directional edge parallelogram: ``Π σ(k·d_i(p))`` over
        the signed distances (metres, positive inside) to its four sides;
      - directional turn sector at apex V, bearings [a0, a1] (width 2π/n < π):
        ``σ(k·(S_R − |p−V|)) · σ(k·cross(u(a0), p−V)) · σ(−k·cross(u(a1), p−V))``.
    * **Independence** of two observations (line directions ≥ θmin apart modulo π):

      - two edges of one robot: fixed by the shape, decided once, exactly (weight 1 or
        the pair is left out);
      - two edges of different robots: ``σ(k_ang·(|sin(φ_i − φ_j)|_ε − sin θmin))``
        (``|z|_ε = sqrt(z² + ε²)``), k_ang = 60 per unit of sine (≈ ±2° wide);
      - any pair with a turn (directional only): the turn's line is the bearing from its
        apex to the point, so the weight is the same sigmoid of ``|sin|`` of the angle
        between that bearing and the edge's line, or between the two bearings; two turns
        at the same vertex of one robot are never independent and are left out.
    * **Soft triangulability.**  Groups (:func:`_group_pairs`) with the soft OR
      ``M_G = 1 − Π_{i∈G} (1 − μ_i)``; robot r,
      ``m_r(p) = 1 − Π_{group pairs (G, H) of r} (1 − w_GH M_G M_H)``; union
      ``u(p) = 1 − Π_r (1 − m_r(p))``; joint
      ``T(p) = 1 − Π_{all group pairs} (1 − w_GH M_G M_H)``.  On 0/1 memberships this is
      exactly "two independent observations contain p".
      ``α̃ = Σ_{p∈M} w_p u(p)/area(M)``, ``τ̃`` likewise with T, ``γ̃ = τ̃ − α̃``,
      ``β̃ = 1 − Σ_p u(p) / Σ_p Σ_r m_r(p)`` over the bounding-box points, and δ̃ the
      formula of :func:`objectives.metrics.direction_diversity`,
      ``1 − sqrt(C² + S² + ε²)`` with ``C, S`` the mean cos/sin of ``m·φ_r``.
      ``f̃ = −w1·α̃ + w2·β̃ − w3·γ̃ − w4·δ̃``.  It is one SX function of a point, mapped
      (serially) over the point set, so the graph does not grow with ``n_points``.
    """

    def __init__(self, objective: PatrolObjective, n_points: int, sharpness: float | None,
                 seed: int) -> None:
        world = objective.world
        sensing = objective.sensing
        shapes = tuple(objective.shapes)
        pts, inside = self._points(world, n_points, seed, sharpness)
        xs = ca.SX.sym("x", objective.dimension)
        obs = _observations(xs, shapes, sensing.antenna, sensing.range_m)
        sizes = [len(o.params) for o in obs]
        offs = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        gvec = ca.vertcat(*[v for o in obs for v in o.params])
        keys, members, within, cross, cross_edge_pairs = _group_pairs(obs, len(shapes),
                                                                      sensing.theta_min)
        rep = [obs[members[key][0]] for key in keys]
        sin_min = math.sin(sensing.theta_min)
        # Cross-robot edge-edge independence weights depend on x only.
        wc_list = []
        for i, j in cross_edge_pairs:
            d = rep[i].direction - rep[j].direction
            wc_list.append(_sigmoid(_K_ANGLE * (_soft_abs(ca.sin(d)) - sin_min)))
        wc_expr = ca.vertcat(*wc_list) if wc_list else ca.SX(0, 1)
        point_fn = self._point_function(obs, offs, sizes, keys, members, within, cross,
                                        len(wc_list), sensing.range_m, sin_min)
        self.n_groups = len(keys)
        self.n_pairs = len(cross) + sum(len(v) for v in within.values())
        self.xs = xs
        self.x = ca.MX.sym("x", objective.dimension)
        self.f = self._assemble(objective, xs, gvec, wc_expr, point_fn, pts, inside)

    def _points(self, world: Map, n_points: int, seed: int, sharpness: float | None
                ) -> tuple[np.ndarray, np.ndarray]:
        """The Sobol points, which of them lie in M, and the sigmoid slope."""
        bbox = world.bounds
        bx0, by0, bx1, by1 = bbox
        bbox_area = (bx1 - bx0) * (by1 - by0)
        pts = sobol_points(bbox, n_points, seed)
        inside = shapely.contains_xy(world.free, pts[:, 0], pts[:, 1])
        n_kept = int(np.count_nonzero(inside))
        if n_kept == 0:
            raise InputError("refine_casadi", "n_points",
                             "enough points that some fall inside the map",
                             f"{n_points} points, none inside")
        spacing = math.sqrt(bbox_area / n_points)
        self.sharpness = 4.0 / spacing if sharpness is None else float(sharpness)
        self.n_kept = n_kept
        return pts, inside

    def _point_function(self, obs: list[_Obs], offs: np.ndarray, sizes: list[int],
                        keys: list[GroupKey], members: dict[GroupKey, list[int]],
                        within: dict[int, list[Pair]], cross: list[Pair], n_wc: int,
                        sr: float, sin_min: float) -> ca.Function:
        """``point(g, wc, p) -> [u, T, Σ m_r]`` at one point p, for observation parameters
        g and cross-robot weights wc."""
        k = self.sharpness
        g = ca.SX.sym("g", int(offs[-1]))
        wc = ca.SX.sym("wc", n_wc)
        p = ca.SX.sym("p", 2)
        px, py = p[0], p[1]
        mu = _memberships(obs, offs, sizes, g, px, py, k, sr)
        group_mu, bearing, edge_dir = _groups(obs, offs, keys, members, mu, g, px, py)

        def weight(i: int, j: int, kind: str) -> Any:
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

        def survive(pairs: list[Pair]) -> Any:
            prod = 1
            for i, j, kind in pairs:
                prod = prod * (1 - weight(i, j, kind) * group_mu[i] * group_mu[j])
            return prod

        miss = [survive(within[r]) for r in range(len(within))]   # 1 − m_r
        miss_all = 1
        for v in miss:
            miss_all = miss_all * v
        u = 1 - miss_all
        t_joint = 1 - miss_all * survive(cross)
        m_sum = sum(1 - v for v in miss)
        return ca.Function("point", [g, wc, p], [ca.vertcat(u, t_joint, m_sum)])

    def _assemble(self, objective: PatrolObjective, xs: ca.SX, gvec: ca.SX, wc_expr: ca.SX,
                  point_fn: ca.Function, pts: np.ndarray, inside: np.ndarray) -> ca.MX:
        """f̃ on MX: the per-point function mapped over the points, then the metrics."""
        x = self.x
        shapes = tuple(objective.shapes)
        geo_fn = ca.Function("geo", [xs], [gvec, wc_expr])
        g_mx, wc_mx = geo_fn(x)
        n = len(pts)
        out = point_fn.map(n, "serial")(g_mx, wc_mx, ca.DM(pts.T))       # 3 × n
        w_in = ca.DM(inside.astype(float) / self.n_kept)
        alpha = ca.mtimes(out[0, :], w_in)
        tau = ca.mtimes(out[1, :], w_in)
        gamma = tau - alpha
        union_sum = ca.sum2(out[0, :])
        total = ca.sum2(out[2, :])
        beta = (total - union_sum) / (total + 1e-9)
        delta = _delta(xs, shapes, objective.sensing.antenna)
        delta_mx = ca.Function("delta", [xs], [delta])(x)
        w1, w2, w3, w4 = objective.weights
        return -w1 * alpha + w2 * beta - w3 * gamma - w4 * delta_mx


def _memberships(obs: list[_Obs], offs: np.ndarray, sizes: list[int], g: ca.SX, px: Any,
                 py: Any, k: float, sr: float) -> list[Any]:
    """μ of the point (px, py) in every observation."""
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
    return mu


def _groups(obs: list[_Obs], offs: np.ndarray, keys: list[GroupKey],
            members: dict[GroupKey, list[int]], mu: list[Any], g: ca.SX, px: Any, py: Any
            ) -> tuple[list[Any], list[Any], list[Any]]:
    """Per group: its soft OR membership, and the bearing apex → p (turns) or the edge's
    line direction (edges)."""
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
    return group_mu, bearing, edge_dir


def _delta(xs: ca.SX, shapes: Sequence[str], antenna: str) -> ca.SX:
    """δ̃: the smoothed direction diversity of :func:`objectives.metrics.direction_diversity`."""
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
