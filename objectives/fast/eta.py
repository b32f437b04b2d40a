"""η, the route penalty, for whole populations: each route's exact distance to ∂M and to
the other robots' routes, the route grown by the clearance measured outside M by Green's
theorem (to rank infeasible ones), with the reference deciding the doubtful cases."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..metrics import ETA_CONSTANT, route_penalty
from ..objective import VARIABLES_PER_ROBOT, PatrolObjective
from .boundary import FreeBoundary
from .green import segment_integral

__all__ = ["RoutePenalty", "segment_distance"]

# GEOS buffer parameters used by objectives.metrics.route_penalty.
_QUAD_SEGS = 4

#: A convex polygon per route, laid out (m, routes): "x", "y" its vertices (CCW),
#: "ex", "ey" its edges, "ck" = ex·y − ey·x, "elen" edge lengths, "integ" ∫x dy per
#: edge, "gcum" the running ∫x dy before each edge, "total" ∮ x dy (the area).
Polygons = dict[str, np.ndarray]


def _poly_from_xy(px: np.ndarray, py: np.ndarray) -> Polygons:
    px, py = np.ascontiguousarray(px), np.ascontiguousarray(py)
    ex = np.roll(px, -1, axis=0) - px
    ey = np.roll(py, -1, axis=0) - py
    integ = segment_integral(px, ex, ey, 0.0, 1.0)
    return {"x": px, "y": py, "ex": ex, "ey": ey, "ck": ex * py - ey * px,
            "elen": np.hypot(ex, ey), "integ": integ,
            "gcum": np.cumsum(integ, axis=0) - integ, "total": integ.sum(axis=0)}


def _polys(per_robot: list[np.ndarray]) -> Polygons:
    """Convex CCW polygons of every route, padded to one vertex count by repeating the
    last vertex (zero-length edges bound nothing and integrate to 0); laid out
    (m, S*R) so that per-pair gathers are contiguous along the long axis."""
    m = max(p.shape[1] for p in per_robot)
    padded = [np.concatenate([p, np.repeat(p[:, -1:], m - p.shape[1], axis=1)], axis=1)
              for p in per_robot]
    poly = np.stack(padded, axis=1)                       # (S, R, m, 2)
    S, R = poly.shape[:2]
    return _poly_from_xy(poly[..., 0].reshape(S * R, m).T, poly[..., 1].reshape(S * R, m).T)


def _stack_routes(xs: list[np.ndarray], ys: list[np.ndarray]) -> Polygons:
    """Per-robot (m_r, S) arrays to (m, S*R) (route q = s*R + r), padded by repeating
    the last vertex (zero-length edges bound nothing and integrate to 0)."""
    m = max(a.shape[0] for a in xs)
    S, R = xs[0].shape[1], len(xs)
    px = np.empty((m, S, R))
    py = np.empty((m, S, R))
    for r, (ax_, ay_) in enumerate(zip(xs, ys)):
        k = ax_.shape[0]
        px[:k, :, r], py[:k, :, r] = ax_, ay_
        px[k:, :, r], py[k:, :, r] = ax_[-1], ay_[-1]
    return _poly_from_xy(px.reshape(m, S * R), py.reshape(m, S * R))


def _point_segment(p: np.ndarray, a: np.ndarray, d: np.ndarray) -> np.ndarray:
    dd = (d * d).sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(((p - a) * d).sum(axis=-1) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    r = p - a - t[..., None] * d
    return np.hypot(r[..., 0], r[..., 1])


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                     ) -> np.ndarray:
    """Distance between segments p0p1 and q0q1, broadcast over leading axes (last axis xy).

    Two segments that do not cross are closest at an end of one of them; a proper
    crossing (each segment's ends strictly on both sides of the other) is distance 0.

    Examples
    --------
    >>> a, b = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    >>> float(segment_distance(a, b, np.array([1.0, 1.0]), np.array([3.0, 2.0])))
    1.0
    >>> float(segment_distance(a, b, np.array([1.0, 1.0]), np.array([1.0, -1.0])))
    0.0
    """
    d1, d2 = p1 - p0, q1 - q0
    dist = np.minimum(np.minimum(_point_segment(p0, q0, d2), _point_segment(p1, q0, d2)),
                      np.minimum(_point_segment(q0, p0, d1), _point_segment(q1, p0, d1)))

    def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    crossing = ((cross(d1, q0 - p0) * cross(d1, q1 - p0) < 0)
                & (cross(d2, p0 - q0) * cross(d2, p1 - q0) < 0))
    return np.where(crossing, 0.0, dist)


def _bounds(f0: np.ndarray, fd: np.ndarray) -> tuple[np.ndarray, ...]:
    """Where ``f0 + t·fd >= 0`` holds for every edge (row): the clipped interval
    ``lo, hi`` in [0, 1], the per-edge bounds ``lb, ub`` and the unclipped ``t_in, t_out``."""
    pos, neg = fd > 0, fd < 0
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -f0 / fd
    lb = np.where(pos, bound, -np.inf)
    ub = np.where(neg, bound, np.inf)
    t_in, t_out = lb.max(axis=0), ub.min(axis=0)
    lo = np.maximum(t_in, 0.0)
    hi = np.where((~pos & ~neg & (f0 < 0)).any(axis=0), -np.inf, np.minimum(t_out, 1.0))
    return lo, hi, lb, ub, t_in, t_out


class RoutePenalty:
    """η of :func:`objectives.metrics.route_penalty` per candidate, exactly.

    Parameters
    ----------
    objective
        The objective (shapes, clearance, map, and the reference's decoder).
    boundary
        ∂M.
    tol
        Distance below which two things coincide.

    Notes
    -----
    By the exact rule (the default) a route is feasible when its first vertex lies in M
    and the distance from its ring to ∂M, the least distance between a route edge and a
    nearby ∂M segment (:func:`segment_distance`), is at least the clearance; the routes
    of two robots, when their rings keep the separation.  Infeasible routes rank by the
    reference's amount: their grown route's area outside M plus each shortfall.

    The reference's grown route is GEOS's buffer of the closed route with
    ``quad_segs=4``.  For a regular polygon that buffer is rebuilt here point for point
    (:meth:`_grown_polygons`: offset edges, fillets of ``int(turn / (π/8) + 0.5)`` equal
    chords, the mitred inner offset as a hole when the inradius exceeds the clearance),
    and its area outside M is exact by Green's theorem (:meth:`_area_in_map`).  By the
    ``"buffer"`` rule (the paper's) that area alone decides: a route is surely *out* when
    it exceeds 1e-9 m², surely *covered* when ∂M stays more than tol away from it and its
    first vertex lies in M.  Only an undecided or near-degenerate candidate (a distance
    within tol of the clearance or the separation, the grown route touching ∂M within
    tol, a vertex of M on a polygon's boundary), or one with zero clearance that is not
    surely covered, goes through the reference ``route_penalty``.
    """

    def __init__(self, objective: PatrolObjective, sides: Sequence[int], boundary: FreeBoundary,
                 tol: float) -> None:
        self.objective = objective
        self.sides = list(sides)
        self.boundary = boundary
        self.tol = tol
        self.clearance = float(objective.clearance)
        self.separation = float(objective.separation)
        self.rule = objective.clearance_rule
        self._patterns: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def __call__(self, x: np.ndarray, verts: list[np.ndarray]) -> np.ndarray:
        """(S,) η of the candidates ``x`` (D, S), whose route vertices are ``verts``."""
        c = self.clearance
        if self.rule == "exact" and c > 0:
            bad, amount, ref = self._exact_walls(x, verts)
        else:
            eta, ref = self._buffer_walls(x, verts)
            bad, amount = eta > 0, np.maximum(eta - ETA_CONSTANT, 0.0)
        if self.separation > 0 and len(self.sides) > 1:
            s_bad, s_amount, s_doubt = self._separation(verts)
            bad, amount, ref = bad | s_bad, amount + s_amount, ref | s_doubt
            eta = np.where(bad, ETA_CONSTANT + amount, 0.0)
        elif self.rule == "exact" and c > 0:
            eta = np.where(bad, ETA_CONSTANT + amount, 0.0)
        for k in np.flatnonzero(ref):
            eta[k] = route_penalty(self.objective.decode(x[:, k]), self.objective.world.free, c,
                                   separation=self.separation, rule=self.rule)
        return eta

    def _separation(self, verts: list[np.ndarray]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per candidate: some pair of routes closer than the separation, the summed
        shortfall, and a doubt flag (a distance within tol of the separation)."""
        sep = self.separation
        m = max(v.shape[1] for v in verts)
        # Every ring padded to m vertices by repeating its last one (zero-length edges
        # are points of the ring), so that all pairs go through one call.
        ring = np.stack([np.concatenate([v, np.repeat(v[:, -1:], m - v.shape[1], axis=1)],
                                        axis=1) for v in verts], axis=1)      # (S, R, m, 2)
        i, j = np.triu_indices(len(verts), 1)
        lo, hi = ring.min(axis=2), ring.max(axis=2)                            # (S, R, 2)
        gap = np.maximum(lo[:, j] - hi[:, i], lo[:, i] - hi[:, j]).max(axis=2)  # (S, P)
        d = np.where(gap > 0, gap, 0.0)        # a lower bound; exact where it matters:
        s_k, p_k = np.nonzero(gap <= sep + 4 * self.tol)
        if len(s_k):
            a, b = ring[s_k, i[p_k]], ring[s_k, j[p_k]]                         # (K, m, 2)
            d[s_k, p_k] = segment_distance(
                a[:, :, None], np.roll(a, -1, axis=1)[:, :, None],
                b[:, None, :], np.roll(b, -1, axis=1)[:, None, :]).min(axis=(1, 2))
        close = d < sep
        return (close.any(axis=1), np.where(close, sep - d, 0.0).sum(axis=1),
                (np.abs(d - sep) <= 4 * self.tol).any(axis=1))

    def _exact_walls(self, x: np.ndarray, verts: list[np.ndarray]
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per candidate: some route inside M closer than c to ∂M or not inside M, the
        ranking amount (grown route outside M plus the shortfall), and a doubt flag."""
        S, R = x.shape[1], len(self.sides)
        n_routes = S * R
        c = self.clearance
        ring = _stack_routes([v[:, :, 0].T for v in verts], [v[:, :, 1].T for v in verts])
        rx, ry = ring["x"], ring["y"]
        pad = c + 4 * self.tol
        mb = self.boundary.box
        near = ((mb[None, :, 0] <= rx.max(axis=0)[:, None] + pad)
                & (mb[None, :, 2] >= rx.min(axis=0)[:, None] - pad)
                & (mb[None, :, 1] <= ry.max(axis=0)[:, None] + pad)
                & (mb[None, :, 3] >= ry.min(axis=0)[:, None] - pad))
        q_p, k_p = np.nonzero(near)
        wall = np.full(n_routes, np.inf)
        if len(q_p):
            a, b = self.boundary.a[k_p], self.boundary.b[k_p]
            px, py = np.take(rx, q_p, axis=1), np.take(ry, q_p, axis=1)      # (m, P)
            p0 = np.stack([px, py], axis=-1)
            p1 = np.roll(p0, -1, axis=0)
            d = segment_distance(p0, p1, a[None], b[None]).min(axis=0)
            np.minimum.at(wall, q_p, d)
        inside = self.boundary.contains(rx[0], ry[0])
        ok = inside & (wall >= c)
        doubt = np.abs(wall - c) <= 4 * self.tol
        amount = np.zeros(n_routes)
        bad_routes = np.flatnonzero(~ok)
        if len(bad_routes):
            outer, hole, has_hole = self._grown_polygons(x)
            sel = ~ok[q_p]
            g_amount, g_doubt = self._outside(outer, hole, has_hole, q_p[sel], k_p[sel],
                                              n_routes)
            short = c - np.where(inside, np.minimum(wall, c), 0.0)
            amount = np.where(ok, 0.0, np.maximum(g_amount, 0.0) + short)
            doubt |= ~ok & g_doubt
        return ((~ok).reshape(S, R).any(axis=1), amount.reshape(S, R).sum(axis=1),
                doubt.reshape(S, R).any(axis=1))

    def _buffer_walls(self, x: np.ndarray, verts: list[np.ndarray]
                      ) -> tuple[np.ndarray, np.ndarray]:
        """(S,) η of the wall rule ``"buffer"`` (the paper's; also any rule at zero
        clearance), and which candidates the reference must decide."""
        S = x.shape[1]
        R = len(self.sides)
        c = self.clearance
        if c > 0:
            outer, hole, has_hole = self._grown_polygons(x)
        else:
            ccw = [v[:, ::-1] for v in verts]                 # routes are clockwise
            outer = _polys(ccw)
            hole = outer
            has_hole = np.ones(S * R, dtype=bool)
        # ∂M segments whose boxes meet a grown route's box: the only ones that can touch it.
        ox, oy = outer["x"], outer["y"]
        lo_x, hi_x = ox.min(axis=0) - self.tol, ox.max(axis=0) + self.tol
        lo_y, hi_y = oy.min(axis=0) - self.tol, oy.max(axis=0) + self.tol
        mb = self.boundary.box
        near = ((mb[None, :, 0] <= hi_x[:, None]) & (mb[None, :, 2] >= lo_x[:, None])
                & (mb[None, :, 1] <= hi_y[:, None]) & (mb[None, :, 3] >= lo_y[:, None]))
        q_p, k_p = np.nonzero(near)
        n_routes = S * R
        in_o = self.boundary.contains(ox[0], oy[0])
        has_pairs = np.bincount(q_p, minlength=n_routes) > 0
        amount = np.zeros(n_routes)
        doubt = np.zeros(n_routes, dtype=bool)
        if c > 0:
            amount, doubt = self._outside(outer, hole, has_hole, q_p, k_p, n_routes)
            out = amount > 1e-9
        else:
            out = np.zeros(n_routes, dtype=bool)
        covered = self._covered(outer, hole, has_hole, q_p, k_p, has_pairs, out,
                                in_o).reshape(S, R)
        out = (out | (~has_pairs & ~in_o)).reshape(S, R)
        doubt = doubt.reshape(S, R).any(axis=1)
        amount = np.maximum(amount, 0.0).reshape(S, R)
        eta = np.zeros(S)
        if c > 0:
            any_out = out.any(axis=1)
            eta[any_out] = ETA_CONSTANT + np.where(covered, 0.0, amount)[any_out].sum(axis=1)
            ref = doubt | (~covered.all(axis=1) & ~any_out)
        else:
            ref = ~covered.all(axis=1)
        return eta, ref

    def _outside(self, outer: Polygons, hole: Polygons, has_hole: np.ndarray, q_p: np.ndarray,
                 k_p: np.ndarray, n_routes: int) -> tuple[np.ndarray, np.ndarray]:
        """Area of each grown route outside M, and a doubt flag."""
        amount, doubt = self._amount(outer, hole, has_hole, q_p, k_p, n_routes)
        # A first vertex on ∂M (say a hexagon at ω = 0 with its centroid on a wall)
        # only makes G's origin ambiguous: retry those routes starting elsewhere.
        again = np.flatnonzero(doubt)
        if len(again):
            pos = np.full(n_routes, -1)
            pos[again] = np.arange(len(again))
            sel = pos[q_p] >= 0
            shift = outer["x"].shape[0] // 3 + 1
            sub_o = _poly_from_xy(np.roll(outer["x"][:, again], shift, axis=0),
                                  np.roll(outer["y"][:, again], shift, axis=0))
            sub_h = _poly_from_xy(np.roll(hole["x"][:, again], 1, axis=0),
                                  np.roll(hole["y"][:, again], 1, axis=0))
            amount[again], doubt[again] = self._amount(
                sub_o, sub_h, has_hole[again], pos[q_p[sel]], k_p[sel], len(again))
        return amount, doubt

    def _covered(self, outer: Polygons, hole: Polygons, has_hole: np.ndarray, q_p: np.ndarray,
                 k_p: np.ndarray, has_pairs: np.ndarray, out: np.ndarray, in_o: np.ndarray
                 ) -> np.ndarray:
        """Whether each grown route surely lies in M.

        A route far from ∂M is covered when its first vertex is in M.  A route near ∂M and
        not surely out: does ∂M come within tol of the grown route (inside the outer ring
        inflated by tol, and not inside the hole shrunk by tol)?
        """
        n_routes = len(in_o)
        covered = ~has_pairs & in_o
        check = np.flatnonzero(has_pairs & ~out)
        if len(check):
            pair_sel = np.flatnonzero(np.isin(q_p, check))
            qq, kk = q_p[pair_sel], k_p[pair_sel]
            o_lo, o_hi = self._clip_interval(outer, qq, kk, -self.tol)
            h_lo, h_hi = self._clip_interval(hole, qq, kk, self.tol)
            hidden = has_hole[qq] & (h_lo < o_lo) & (h_hi > o_hi)
            touch = (o_lo <= o_hi) & ~hidden
            touched = np.bincount(qq, weights=touch, minlength=n_routes) > 0
            covered[check] = ~touched[check] & in_o[check]
        return covered

    def _amount(self, outer: Polygons, hole: Polygons, has_hole: np.ndarray, q: np.ndarray,
                k: np.ndarray, n_routes: int) -> tuple[np.ndarray, np.ndarray]:
        """Area of grown = outer \\ hole outside M per route, and a doubt flag."""
        contains = self.boundary.contains
        in_o = contains(outer["x"][0], outer["y"][0])
        area_o, doubt_o = self._area_in_map(outer, q, k, in_o, n_routes)
        sel = has_hole[q]
        in_h = contains(hole["x"][0], hole["y"][0])
        area_h, doubt_h = self._area_in_map(hole, q[sel], k[sel], in_h, n_routes)
        amount = (outer["total"] - area_o) - np.where(has_hole, hole["total"] - area_h, 0.0)
        return amount, doubt_o | (doubt_h & has_hole)

    def _half_planes(self, poly: Polygons, q: np.ndarray, k: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """f(t) = f0 + t·fd >= 0 per edge (rows) for the M segment k[i] against polygon q[i]."""
        ex, ey = np.take(poly["ex"], q, axis=1), np.take(poly["ey"], q, axis=1)
        ax, ay = self.boundary.a[k, 0], self.boundary.a[k, 1]
        dx, dy = self.boundary.d[k, 0], self.boundary.d[k, 1]
        f0 = ex * ay - ey * ax - np.take(poly["ck"], q, axis=1)
        fd = ex * dy - ey * dx
        return ex, ey, f0, fd

    def _clip_interval(self, poly: Polygons, q: np.ndarray, k: np.ndarray, shift: float
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Closed interval of M segment k[i] inside polygon q[i] moved inwards by shift."""
        _, _, f0, fd = self._half_planes(poly, q, k)
        if shift:
            f0 = f0 - shift * np.take(poly["elen"], q, axis=1)
        lo, hi = _bounds(f0, fd)[:2]
        return lo, hi

    def _area_in_map(self, poly: Polygons, q: np.ndarray, k: np.ndarray, v0_in: np.ndarray,
                     n_routes: int) -> tuple[np.ndarray, np.ndarray]:
        """area(P ∩ M) per convex polygon P, and a doubt flag.

        Green's theorem: ∂M clipped to P, plus the arcs of ∂P inside M.  Those run (CCW)
        from each exit of ∂M out of P to the next entry, so their integral is
        Σ G(entries) − Σ G(exits) + [P's first vertex in M]·∮_∂P x dy, with G the running
        ∫x dy along ∂P from its first vertex.
        """
        base = np.where(v0_in, poly["total"], 0.0)
        if len(q) == 0:
            return base, np.zeros(n_routes, dtype=bool)
        tol = self.tol
        ex, ey, f0, fd = self._half_planes(poly, q, k)
        lo, hi, lb, ub, t_in, t_out = _bounds(f0, fd)
        ok = lo <= hi
        ax, ay = self.boundary.a[k, 0], self.boundary.a[k, 1]
        dx, dy = self.boundary.d[k, 0], self.boundary.d[k, 1]
        seg = np.where(ok, segment_integral(ax, dx, dy, lo, np.where(ok, hi, lo)), 0.0)
        n_pairs = len(q)
        m = f0.shape[0]
        cols = np.arange(n_pairs)

        def g_at(t: np.ndarray, edge: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            flat = edge * n_pairs + cols
            px, py = ax + t * dx, ay + t * dy
            wx = np.take(poly["x"], q, axis=1).reshape(-1)[flat]
            wy = np.take(poly["y"], q, axis=1).reshape(-1)[flat]
            exk, eyk = ex.reshape(-1)[flat], ey.reshape(-1)[flat]
            elen2 = exk * exk + eyk * eyk
            with np.errstate(divide="ignore", invalid="ignore"):
                lam = np.clip(((px - wx) * exk + (py - wy) * eyk) / elen2, 0.0, 1.0)
            g = poly["gcum"][edge, q] + segment_integral(wx, exk, eyk, 0.0, lam)
            elen = np.sqrt(elen2)
            # Near the first vertex G jumps by the total: ambiguous.
            at_v0 = ((edge == 0) & (lam * elen <= 4 * tol)) | (
                (edge == m - 1) & ((1.0 - lam) * elen <= 4 * tol))
            return g, at_v0

        has_in = ok & (t_in > 0) & (t_in <= 1)
        has_out = ok & (t_out < 1) & (t_out >= 0)
        g_in, in_v0 = g_at(np.where(has_in, t_in, 0.0), np.argmax(lb, axis=0))
        g_out, out_v0 = g_at(np.where(has_out, t_out, 0.0), np.argmin(ub, axis=0))
        arcs = np.where(has_in, g_in, 0.0) - np.where(has_out, g_out, 0.0)
        area = base + np.bincount(q, weights=seg + arcs, minlength=n_routes)
        # Doubt: an end of ∂M's segment within tol of ∂P, an entry/exit at P's first
        # vertex, or P's first vertex within tol of ∂M.
        dt = 4 * tol / self.boundary.length[k]
        near_end = ((np.abs(t_in) <= dt) | (np.abs(t_in - 1) <= dt) | (np.abs(t_out) <= dt)
                    | (np.abs(t_out - 1) <= dt))
        susp = (ok & near_end) | (has_in & in_v0) | (has_out & out_v0)
        vx, vy = poly["x"][0, q] - ax, poly["y"][0, q] - ay
        tt = np.clip((vx * dx + vy * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        susp |= np.hypot(vx - tt * dx, vy - tt * dy) <= 4 * tol
        doubt = np.bincount(q, weights=susp, minlength=n_routes) > 0
        return area, doubt

    def _grown_polygons(self, x: np.ndarray) -> tuple[Polygons, Polygons, np.ndarray]:
        """GEOS's buffer polygons of every route, as (m, S*R) coordinate arrays.

        For a convex ring GEOS offsets each edge outwards by c and joins consecutive
        offset edges at a vertex with a fillet of q = int(turn / (π/2 / quad_segs) + 0.5)
        equal chords whose points lie on the circle of radius c; inside, the offset edges
        meet in mitre points, a hole when the inradius exceeds c.  For a regular polygon
        both are fixed patterns, turned by ω and scaled by the circumradius (vertices) and
        c (offsets): outer = C + rot(ω)·(R·U + c·N), hole = C + rot(ω)·R·(1 − c/r_in)·U.
        """
        c = self.clearance
        outer_x, outer_y, hole_x, hole_y, has_hole = [], [], [], [], []
        for r, n in enumerate(self.sides):
            u, nrm, uh = self._buffer_pattern(n)
            v = x[VARIABLES_PER_ROBOT * r: VARIABLES_PER_ROBOT * (r + 1)]
            cx, cy, w, s = v[0], v[1], v[2], v[3]
            radius = s / (2.0 * math.sin(math.pi / n))
            cw, sw = np.cos(w), np.sin(w)
            lx = radius[None, :] * u[:, :1] + c * nrm[:, :1]            # (m, S)
            ly = radius[None, :] * u[:, 1:] + c * nrm[:, 1:]
            outer_x.append(cx + cw * lx - sw * ly)
            outer_y.append(cy + sw * lx + cw * ly)
            inradius = radius * math.cos(math.pi / n)
            scale = radius * (1.0 - c / inradius)
            hx, hy = scale[None, :] * uh[:, :1], scale[None, :] * uh[:, 1:]
            hole_x.append(cx + cw * hx - sw * hy)
            hole_y.append(cy + sw * hx + cw * hy)
            # A hole within tol of vanishing (a 1 m square at 0.5 m clearance) is dropped:
            # its area is below tol², its mitre points too degenerate to clip against.
            has_hole.append(inradius > c + self.tol)
        return (_stack_routes(outer_x, outer_y), _stack_routes(hole_x, hole_y),
                np.stack(has_hole, axis=1).reshape(-1))

    def _buffer_pattern(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit patterns of a regular n-gon at ω = 0, centroid 0, circumradius 1, CCW:
        outer ring points as vertex U plus offset direction N; hole vertices."""
        cached = self._patterns.get(n)
        if cached is not None:
            return cached
        k = np.arange(n)
        ang = math.pi / 2 + math.pi / n - 2.0 * math.pi * k / n
        vert = np.stack([np.cos(ang), np.sin(ang)], axis=1)[::-1]      # CCW
        nxt = np.roll(vert, -1, axis=0)
        d = nxt - vert
        normal = np.stack([d[:, 1], -d[:, 0]], axis=1) / np.hypot(d[:, 0], d[:, 1])[:, None]
        q = int(2.0 * math.pi / n / (math.pi / 2.0 / _QUAD_SEGS) + 0.5)
        u_pts, n_pts = [], []
        for j in range(n):
            u_pts += [vert[j], nxt[j]]                  # offset edge j
            n_pts += [normal[j], normal[j]]
            for i in range(1, q):                       # fillet at vertex j+1
                a = 2.0 * math.pi / n * i / q
                ca, sa = math.cos(a), math.sin(a)
                nx, ny = normal[j]
                u_pts.append(nxt[j])
                n_pts.append(np.array([ca * nx - sa * ny, sa * nx + ca * ny]))
        out = (np.array(u_pts), np.array(n_pts), vert)
        self._patterns[n] = out
        return out
