"""A fast, exact population evaluator for :class:`~objectives.objective.PatrolObjective` (omni).

The reference evaluator builds E_r and T from pairwise GEOS overlays, about 7 ms per
candidate.  This module computes the same areas exactly with Green's theorem, in numpy,
for a whole population at once:

    area(R) = Σ over boundary pieces p of (F_R(left of p) − F_R(right of p)) · ∫_p x dy,

where the pieces come from the arrangement of every curve that can bound R: the four
sides of every observation rectangle and the boundary rings of the free area M (oriented
so that M lies on their left).  For all candidates of a chunk together:

1. Every rectangle side and every segment of ∂M is clipped (Liang–Barsky on the two slabs)
   against every rectangle whose box meets it (boxes inflated by a tolerance, rectangle
   pairs also pruned by J's separating axes).  A rectangle is convex, so a segment meets
   it in one parameter interval, and the interval's ends are the only places where that
   rectangle's membership changes along the segment.  Rectangle sides are also cut where
   they cross ∂M.
2. The interval ends of all candidates form one sorted event list (curve id + t/2).  Each
   interval toggles its rectangle's bit twice inside its curve, so a global prefix XOR of
   the toggles is, on each piece between consecutive events, the exact set of rectangles
   containing the piece.
3. A side lying on another rectangle's side or on ∂M (collinear within tol: the
   opposite-edge rectangles of a square share their end lines, a square of edge 2·S_R
   shares its centre line, identical patrols share everything) is cut at the overlap's
   ends and counted once: ∂M takes priority, then the lower rectangle index; the kept
   piece knows on which side the coinciding rectangle lies.
4. T, E_r and ∪E_r on each side of a piece follow from the bit masks folded to *direction
   classes* (a robot's parallel edges share a line direction): a per-candidate table over
   class sets says whether two independent classes are present.  Within a robot,
   independence is fixed by the shape; across robots it uses the actual headings
   (angular distance modulo π >= θmin, tested as |sin Δh| >= sin θmin).
5. M-membership of a rectangle piece is constant along it (pieces are cut at ∂M) and is
   tested at its midpoint with a slab point-in-polygon over M's fixed segments.

η matches :func:`objectives.metrics.route_penalty`, whose grown route is GEOS's buffer of
the closed route with ``quad_segs=4``.  For a regular polygon that buffer is rebuilt here
point for point (offset edges, fillets of ``int(turn / (π/8) + 0.5)`` equal chords, the
mitred inner offset as a hole when the inradius exceeds the clearance), and its area
outside M is again exact by Green's theorem: ∂M clipped to the convex outer and inner
polygons, plus the arcs of their boundaries inside M, which run from each exit of ∂M to
the next entry and so reduce to a sum over entry and exit points.  A route is surely out
when that area exceeds 1e-9 m², surely covered when ∂M stays more than tol away from it
and it lies in M; only an undecided or near-degenerate candidate (the grown route
touching ∂M within tol, a vertex of M on the polygon's boundary), or one with zero
clearance that is not surely covered, goes through the reference ``route_penalty``.

Directional sensing (parallelograms, turn sectors with point-dependent lines, wedge and
inscribed-angle boundaries) is not implemented: :attr:`FastEvaluator.supports` is False
there, :meth:`FastEvaluator.areas` raises, and :meth:`FastEvaluator.metrics` and
``__call__`` fall back to the reference evaluator candidate by candidate.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from geometry.errors import InputError
from geometry.observations import ANGLE_TIE_RAD
from geometry.sensing import SHAPE_SIDES
from geometry.shapes import patrol_vertices

from .metrics import ETA_CONSTANT, _phase_harmonic, route_penalty
from .objective import VARIABLES_PER_ROBOT, PatrolObjective

__all__ = ["FastEvaluator"]

# GEOS buffer parameters used by objectives.metrics.route_penalty.
_QUAD_SEGS = 4
# Largest number of rectangles a bit mask can hold (bit 62 marks "on M's boundary").
_MAX_RECTS = 62
_ONMAP = np.int64(1 << 62)
# Class tables: a per-candidate table over class subsets up to this many classes; beyond,
# the triangulability test loops over the classes.
_MAX_LUT_CLASSES = 12


def _angular_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """As geometry.observations.angular_distance: angle between directions modulo π."""
    d = np.mod(a - b, np.pi)
    return np.minimum(d, np.pi - d)


def _pack_bits(flags: np.ndarray) -> np.ndarray:
    """Bool array (..., m), m <= 64, to int64 bit masks (bit j = flags[..., j])."""
    packed = np.packbits(flags, axis=-1, bitorder="little")
    nbytes = packed.shape[-1]
    if nbytes < 8:
        pad = np.zeros(packed.shape[:-1] + (8 - nbytes,), dtype=np.uint8)
        packed = np.concatenate([packed, pad], axis=-1)
    return np.ascontiguousarray(packed).view("<i8")[..., 0]


def _segment_integral(ax, dx, dy, t1, t2):
    """∫ x dy along a + t·d from t1 to t2."""
    return dy * (ax * (t2 - t1) + 0.5 * dx * (t2 * t2 - t1 * t1))


class FastEvaluator:
    """Exact metrics and f of a :class:`PatrolObjective` for whole populations.

    Parameters
    ----------
    objective
        The objective to reproduce (map, shapes, sensing, weights, clearance).
    chunk
        Candidates processed together; bounds the memory (a few MB per 64 candidates).

    Notes
    -----
    ``supports`` is True for omni sensing.  For directional sensing the areas are not
    implemented; :meth:`metrics` and :meth:`__call__` then fall back to the reference
    evaluator candidate by candidate.
    """

    def __init__(self, objective: PatrolObjective, *, chunk: int = 64) -> None:
        self.objective = objective
        self.chunk = max(1, int(chunk))
        sensing = objective.sensing
        self._supports = sensing.antenna == "omni"
        self.shapes = tuple(objective.shapes)
        self.n_robots = len(self.shapes)
        self.sides = [SHAPE_SIDES[s] for s in self.shapes]
        self.range_m = float(sensing.range_m)
        self.theta_min = float(sensing.theta_min)
        self.weights = tuple(float(w) for w in objective.weights)
        self.clearance = float(objective.clearance)
        self.dimension = objective.dimension
        world = objective.world
        self.area_m = float(world.area)
        self.harmonic = _phase_harmonic(list(self.shapes)) if self.n_robots >= 2 else 0
        x0, y0, x1, y1 = world.bounds
        scale = max(x1 - x0, y1 - y0, self.range_m, 1.0)
        # Distances below tol count as coincidence (collinear overlap, point on a line).
        self.tol = 1e-9 * scale
        self._setup_map(world)
        self._setup_layout()

    # ------------------------------------------------------------------ setup

    @property
    def supports(self) -> bool:
        """True when the areas are computed here (omni sensing)."""
        return self._supports

    @classmethod
    def supports_objective(cls, objective: PatrolObjective) -> bool:
        """Whether :class:`FastEvaluator` computes ``objective`` itself (omni sensing)."""
        return objective.sensing.antenna == "omni"

    def _setup_map(self, world) -> None:
        free = shapely.orient_polygons(world.free)  # exteriors CCW, holes CW: M on the left
        starts, ends = [], []
        for poly in shapely.get_parts(free):
            for ring in [poly.exterior, *poly.interiors]:
                pts = np.asarray(ring.coords, dtype=float)[:, :2]
                a, b = pts[:-1], pts[1:]
                keep = np.hypot(*(b - a).T) > 0
                starts.append(a[keep])
                ends.append(b[keep])
        a = np.concatenate(starts)
        b = np.concatenate(ends)
        self.m_a = a
        self.m_d = b - a
        self.m_b = b
        self.n_map = len(a)
        self.m_len = np.hypot(self.m_d[:, 0], self.m_d[:, 1])
        # Slab point-in-polygon: y-slabs between distinct vertex ordinates, each with the
        # segments spanning it.
        ys = np.unique(np.concatenate([a[:, 1], b[:, 1]]))
        ylo = np.minimum(a[:, 1], b[:, 1])
        yhi = np.maximum(a[:, 1], b[:, 1])
        span = (ylo[None, :] <= ys[:-1, None]) & (yhi[None, :] >= ys[1:, None])
        width = max(1, int(span.sum(axis=1).max()) if len(ys) > 1 else 1)
        n_slab = max(len(ys) - 1, 0)
        # Column j of slab i: x = x0 + (y − y0)·k of the j-th spanning segment; unused
        # columns never lie right of a point (x0 = −inf).
        sx0 = np.full((width, n_slab), -np.inf)
        sy0 = np.zeros((width, n_slab))
        sk = np.zeros((width, n_slab))
        for i in range(n_slab):
            idx = np.flatnonzero(span[i])
            sx0[:len(idx), i] = a[idx, 0]
            sy0[:len(idx), i] = a[idx, 1]
            sk[:len(idx), i] = self.m_d[idx, 0] / self.m_d[idx, 1]
        self._slab_y = ys
        self._slab_x0, self._slab_y0, self._slab_k = sx0, sy0, sk
        bx0 = np.minimum(a[:, 0], b[:, 0])
        bx1 = np.maximum(a[:, 0], b[:, 0])
        self._m_box = np.stack([bx0 - self.tol, ylo - self.tol, bx1 + self.tol, yhi + self.tol],
                               axis=1)

    def _setup_layout(self) -> None:
        """Rectangles, direction classes and the fixed tables."""
        rect_robot, rect_edge, rect_class = [], [], []
        class_robot, class_edge = [], []
        for r, n in enumerate(self.sides):
            n_cls = n // 2 if n % 2 == 0 else n      # parallel edges share a line direction
            base = len(class_robot)
            for k in range(n):
                rect_robot.append(r)
                rect_edge.append(k)
                rect_class.append(base + k % n_cls)
            for k in range(n_cls):
                class_robot.append(r)
                class_edge.append(k)
        self.n_rects = len(rect_robot)
        if self.n_rects > _MAX_RECTS:
            raise InputError("shapes", "", f"at most {_MAX_RECTS} patrol edges in total",
                             f"{self.n_rects}")
        self.rect_robot = np.asarray(rect_robot)
        self.rect_class = np.asarray(rect_class)
        self.class_robot = np.asarray(class_robot)
        self.class_edge = np.asarray(class_edge)
        self.n_classes = len(class_robot)
        self.rect_offset = np.concatenate([[0], np.cumsum(self.sides)])
        nr, nc = self.n_rects, self.n_classes
        self.class_rep = np.array([self.rect_offset[class_robot[j]] + class_edge[j]
                                   for j in range(nc)])
        # Within-robot class independence from the shape (line directions 2π k / n apart).
        within = np.zeros((nc, nc), dtype=bool)
        for i in range(nc):
            for j in range(nc):
                if i != j and class_robot[i] == class_robot[j]:
                    n = self.sides[class_robot[i]]
                    diff = 2.0 * math.pi * (class_edge[i] - class_edge[j]) / n
                    within[i, j] = (float(_angular_distance(np.float64(diff), 0.0))
                                    >= self.theta_min - ANGLE_TIE_RAD)
        self._within = within
        self._same_robot = self.class_robot[:, None] == self.class_robot[None, :]
        # Rect-mask byte -> class-mask tables.
        n_bytes = (nr + 7) // 8
        self._cls_bytes = []
        vals = np.arange(256)
        for byte in range(n_bytes):
            table = np.zeros(256, dtype=np.int64)
            for bit in range(8):
                rect = 8 * byte + bit
                if rect < nr:
                    table |= np.where((vals >> bit) & 1, np.int64(1) << int(self.rect_class[rect]),
                                      np.int64(0))
            self._cls_bytes.append(table)
        # E bits -> (R,) 0/1 rows, for the per-robot jumps.
        self._e_bits_table = None
        if self.n_robots <= 16:
            vals = np.arange(1 << self.n_robots)
            self._e_bits_table = ((vals[:, None] >> np.arange(self.n_robots)) & 1).astype(np.int8)
        self._pow2 = 2.0 ** np.arange(nc)
        # The reference's tie rule (geometry.observations.ANGLE_TIE_RAD), in sines.
        self._sin_theta = math.sin(self.theta_min - ANGLE_TIE_RAD)
        self._patterns: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        # Class mask -> E bits (robot r's bit when two independent classes of r are present).
        self._e_lut = None
        if nc <= 16:
            masks = np.arange(1 << nc, dtype=np.int64)
            e = np.zeros(1 << nc, dtype=np.int64)
            for i in range(nc):
                for j in range(i + 1, nc):
                    if within[i, j]:
                        both = ((masks >> i) & 1) & ((masks >> j) & 1)
                        e |= both << int(class_robot[i])
            self._e_lut = e
        # Curves: 4 sides per rectangle (CCW, interior on the left), then M's segments.
        self.n_curves = 4 * nr + self.n_map
        c_own = np.full(self.n_curves, -1)
        c_own[:4 * nr] = np.repeat(np.arange(nr), 4)
        own_bit = np.zeros(self.n_curves, dtype=np.int64)
        lower = np.zeros(self.n_curves, dtype=np.int64)
        for c in range(4 * nr):
            own_bit[c] = np.int64(1) << int(c_own[c])
            lower[c] = (np.int64(1) << int(c_own[c])) - 1
        self._own_bit = own_bit
        self._lower = lower
        self._is_map = c_own < 0
        self._bit = np.int64(1) << np.arange(nr, dtype=np.int64)

    # ------------------------------------------------------------------ candidates

    def _check(self, x) -> tuple[np.ndarray, bool]:
        x = np.asarray(x, dtype=float)
        single = x.ndim == 1
        if single:
            x = x[:, None]
        if x.ndim != 2 or x.shape[0] != self.dimension:
            raise InputError("x", "", f"shape ({self.dimension},) or ({self.dimension}, S)",
                             f"shape {np.shape(x)}")
        return x, single

    def _patrols(self, x: np.ndarray) -> list[np.ndarray]:
        """Vertices (S, n, 2) per robot, exactly as Patrol.waypoints computes them."""
        out = []
        for r, n in enumerate(self.sides):
            v = x[VARIABLES_PER_ROBOT * r: VARIABLES_PER_ROBOT * (r + 1)]
            out.append(patrol_vertices(n, np.stack([v[0], v[1]], axis=-1), v[2], v[3]))
        return out

    def _rectangles(self, verts: list[np.ndarray]):
        """Rectangle corners and frames, as geometry.observations builds them."""
        sr = self.range_m
        a = np.concatenate(verts, axis=1)                                   # (S, NR, 2)
        b = np.concatenate([np.roll(v, -1, axis=1) for v in verts], axis=1)
        heading = np.arctan2(b[..., 1] - a[..., 1], b[..., 0] - a[..., 0])  # (S, NR)
        ang = heading + np.pi / 2
        normal = np.stack([np.cos(ang), np.sin(ang)], axis=-1) * sr
        p0, p1, p2, p3 = a + normal, b + normal, b - normal, a - normal
        return heading, (p0, p1, p2, p3)

    # ------------------------------------------------------------------ areas

    def areas(self, x) -> dict[str, np.ndarray]:
        """Exact areas per candidate: 'T_M' = |T ∩ M|, 'U_M' = |∪E ∩ M|, 'U' = |∪E|,
        'E' = |E_r| (S, R)."""
        if not self._supports:
            raise NotImplementedError("FastEvaluator computes omni sensing only")
        x, _ = self._check(x)
        parts = [self._areas_chunk(x[:, k:k + self.chunk])
                 for k in range(0, x.shape[1], self.chunk)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def _areas_chunk(self, x: np.ndarray, verts: list[np.ndarray] | None = None
                     ) -> dict[str, np.ndarray]:
        S = x.shape[1]
        nr, C = self.n_rects, self.n_curves
        tol = self.tol
        verts = self._patrols(x) if verts is None else verts
        heading, (p0, p1, p2, p3) = self._rectangles(verts)
        # Rectangle sides, CCW (interior on the left): corner k -> corner k+1 of
        # (p0, p3, p2, p1); curve 4I + k.  Corner arrays are (4, S*NR).
        qx = np.stack([p0[..., 0], p3[..., 0], p2[..., 0], p1[..., 0]]).reshape(4, S * nr)
        qy = np.stack([p0[..., 1], p3[..., 1], p2[..., 1], p1[..., 1]]).reshape(4, S * nr)
        ux, uy = np.cos(heading).reshape(-1), np.sin(heading).reshape(-1)
        cx, cy = qx.mean(axis=0), qy.mean(axis=0)
        cu = cx * ux + cy * uy
        cv = cy * ux - cx * uy
        hl = 0.5 * np.hypot(qx[3] - qx[0], qy[3] - qy[0])         # |p1 − p0| / 2
        # Boxes inflated by tol: sides that coincide (up to rounding) must stay paired.
        box = (qx.min(axis=0) - tol, qy.min(axis=0) - tol, qx.max(axis=0) + tol,
               qy.max(axis=0) + tol)
        rect_s = np.repeat(np.arange(S), nr)
        rect_i = np.tile(np.arange(nr), S)
        rect_g0 = rect_s * C + 4 * rect_i                        # curve id of side 0

        ev_g, ev_t, ev_tog = [], [], []
        flags: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []   # (g, rect J, left_out)

        def add_intervals(g, j, enter, leave, tog):
            lo = np.maximum(enter, 0.0)
            hi = np.minimum(leave, 1.0)
            ok = lo < hi
            g, lo, hi, tog = g[ok], lo[ok], hi[ok], tog[ok]
            ev_g.extend((g, g))
            ev_t.extend((lo, hi))
            ev_tog.extend((tog, tog))

        # ---- 1. rectangle sides against other rectangles whose boxes overlap theirs
        x0, y0, x1, y1 = (b.reshape(S, nr) for b in box)
        overlap = ((x0[:, :, None] <= x1[:, None, :]) & (x1[:, :, None] >= x0[:, None, :])
                   & (y0[:, :, None] <= y1[:, None, :]) & (y1[:, :, None] >= y0[:, None, :]))
        overlap[:, np.arange(nr), np.arange(nr)] = False
        s_p, i_p, j_p = np.nonzero(overlap)
        ri = s_p * nr + i_p                                      # the side's rectangle
        rj = s_p * nr + j_p                                      # the clipping rectangle
        if len(ri):
            pqx, pqy = np.take(qx, ri, axis=1), np.take(qy, ri, axis=1)
            jux, juy = ux[rj], uy[rj]
            qs = pqx * jux + pqy * juy - cu[rj]
            qv = pqy * jux - pqx * juy - cv[rj]
            # Separating axes of J: drop pairs with I wholly beyond one of J's sides (by
            # more than tol, so touching and coinciding sides stay).
            hlj = hl[rj]
            hw = self.range_m
            apart = ((qs.min(axis=0) >= hlj + tol) | (qs.max(axis=0) <= -hlj - tol)
                     | (qv.min(axis=0) >= hw + tol) | (qv.max(axis=0) <= -hw - tol))
            if apart.any():
                keep = np.flatnonzero(~apart)
                qs, qv = np.take(qs, keep, axis=1), np.take(qv, keep, axis=1)
                ri, rj, j_p = ri[keep], rj[keep], j_p[keep]
            nxt = [1, 2, 3, 0]
            enter, leave, fl = self._clip(qs, qs[nxt] - qs, qv, qv[nxt] - qv, hl[rj])
            g = rect_g0[ri][None, :] + np.arange(4)[:, None]
            jj = np.broadcast_to(j_p, (4, len(j_p)))
            if fl is not None:
                flags.append((g.reshape(-1)[fl[0]], jj.reshape(-1)[fl[0]], fl[1]))
            add_intervals(g.reshape(-1), jj.reshape(-1), enter.reshape(-1), leave.reshape(-1),
                          self._bit[jj.reshape(-1)])

        # ---- M's segments against rectangles whose boxes overlap theirs
        mb = self._m_box
        overlap = ((mb[None, :, None, 0] <= x1[:, None, :]) & (mb[None, :, None, 2] >= x0[:, None, :])
                   & (mb[None, :, None, 1] <= y1[:, None, :]) & (mb[None, :, None, 3] >= y0[:, None, :]))
        s_m, k_m, j_m = np.nonzero(overlap)
        if len(s_m):
            rj = s_m * nr + j_m
            jux, juy = ux[rj], uy[rj]
            max_, may_ = self.m_a[k_m, 0], self.m_a[k_m, 1]
            mdx, mdy = self.m_d[k_m, 0], self.m_d[k_m, 1]
            qs = max_ * jux + may_ * juy - cu[rj]
            qv = may_ * jux - max_ * juy - cv[rj]
            dqs = mdx * jux + mdy * juy
            dqv = mdy * jux - mdx * juy
            enter, leave, fl = self._clip(qs, dqs, qv, dqv, hl[rj])
            g = s_m * C + 4 * nr + k_m
            if fl is not None:
                flags.append((g[fl[0]], j_m[fl[0]], fl[1]))
            add_intervals(g, j_m, enter, leave, self._bit[j_m])

        # ---- rectangle sides against M's segments: crossings cut them (M-membership
        # changes there); collinear overlaps are marked, M's segment carries that piece
        overlap = ((x0[:, :, None] <= mb[None, None, :, 2]) & (x1[:, :, None] >= mb[None, None, :, 0])
                   & (y0[:, :, None] <= mb[None, None, :, 3]) & (y1[:, :, None] >= mb[None, None, :, 1]))
        s_x, i_x, k_x = np.nonzero(overlap)
        if len(s_x):
            ri = s_x * nr + i_x
            pax, pay = np.take(qx, ri, axis=1), np.take(qy, ri, axis=1)
            nxt = [1, 2, 3, 0]
            rdx, rdy = pax[nxt] - pax, pay[nxt] - pay
            ex, ey = self.m_d[k_x, 0], self.m_d[k_x, 1]
            wx = self.m_a[k_x, 0] - pax
            wy = self.m_a[k_x, 1] - pay
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                den = rdx * ey - rdy * ex
                wxd = wx * rdy - wy * rdx
                t = (wx * ey - wy * ex) / den
                u = wxd / den
                slack = tol / self.m_len[k_x]
                hit = (t > 0) & (t < 1) & (u >= -slack) & (u <= 1 + slack)
            g = rect_g0[ri][None, :] + np.arange(4)[:, None]
            ev_g.append(g[hit])
            ev_t.append(t[hit])
            ev_tog.append(np.zeros(int(hit.sum()), dtype=np.int64))
            rlen = np.hypot(rdx, rdy)
            col = (np.abs(wxd) <= tol * rlen) & (np.abs(wxd - den) <= tol * rlen)
            if col.any():
                gc, k_c = g[col], np.broadcast_to(k_x, g.shape)[col]
                ddx, ddy, l2 = rdx[col], rdy[col], rlen[col] ** 2
                u0 = (wx[col] * ddx + wy[col] * ddy) / l2
                u1 = u0 + (self.m_d[k_c, 0] * ddx + self.m_d[k_c, 1] * ddy) / l2
                add_intervals(gc, k_c, np.minimum(u0, u1), np.maximum(u0, u1),
                              np.full(len(gc), _ONMAP))

        # ---- 2. sort the events; a prefix XOR of the toggles is each piece's rect set
        # (every interval toggles twice inside its curve, so the XOR resets per curve)
        G = np.concatenate(ev_g)
        Tt = np.concatenate(ev_t)
        TOG = np.concatenate(ev_tog)
        order = np.argsort(G + 0.5 * Tt)
        G, Tt, TOG = G[order], Tt[order], TOG[order]
        X = np.bitwise_xor.accumulate(TOG)
        pk = np.flatnonzero((G[1:] == G[:-1]) & (X[:-1] != 0))
        g = G[pk]
        t1, t2 = Tt[pk], Tt[pk + 1]
        base = X[pk]

        # ---- 3. sides of each piece; coinciding pieces counted once
        c_of_g = np.tile(np.arange(C), S)
        own = self._own_bit[c_of_g]
        left_keep = np.full(S * C, ~_ONMAP, dtype=np.int64)
        right_keep = left_keep.copy()
        flagged = np.zeros(S * C, dtype=np.int64)
        for gg, rect, left_out in flags:
            np.bitwise_and.at(left_keep, gg[left_out], ~self._bit[rect[left_out]])
            np.bitwise_and.at(right_keep, gg[~left_out], ~self._bit[rect[~left_out]])
            np.bitwise_or.at(flagged, gg, self._bit[rect])
        drop_mask = _ONMAP | (flagged & self._lower[c_of_g])
        keep0 = (base & drop_mask[g]) == 0
        left = (base & left_keep[g]) | own[g]
        right = base & right_keep[g]

        # ---- 4. T, E_r on both sides, from direction classes
        cls_l = self._classes(left)
        cls_r = self._classes(right)
        s_of = g // C
        tab = self._t_table((ux.reshape(S, nr), uy.reshape(S, nr)))
        if tab is not None:
            stride = tab.shape[1]
            flat = tab.reshape(-1)
            off = s_of * stride
            t_l = flat[off + cls_l]
            t_r = flat[off + cls_r]
        else:
            partners = self._partners((ux.reshape(S, nr), uy.reshape(S, nr)))
            t_l = self._t_loop(cls_l, partners[s_of])
            t_r = self._t_loop(cls_r, partners[s_of])
        e_l = self._e_bits(cls_l)
        e_r = self._e_bits(cls_r)
        is_map = self._is_map[c_of_g[g]]
        u_l = e_l != 0
        keep = keep0 & ((t_l != t_r) | (e_l != e_r) | (is_map & (t_l | u_l)))
        idx = np.flatnonzero(keep)
        g, t1, t2 = g[idx], t1[idx], t2[idx]
        t_l, t_r, e_l, e_r, is_map, s_of = (t_l[idx], t_r[idx], e_l[idx], e_r[idx],
                                            is_map[idx], s_of[idx])
        u_l, u_r = e_l != 0, e_r != 0
        c = c_of_g[g]
        rect_piece = ~is_map
        rc = np.where(rect_piece, c, 0)
        side = rc % 4
        rk = (s_of * nr + rc // 4)
        fax = np.where(rect_piece, qx[side, rk], self.m_a[np.maximum(c - 4 * nr, 0), 0])
        fay = np.where(rect_piece, qy[side, rk], self.m_a[np.maximum(c - 4 * nr, 0), 1])
        nside = (side + 1) % 4
        fdx = np.where(rect_piece, qx[nside, rk] - qx[side, rk],
                       self.m_d[np.maximum(c - 4 * nr, 0), 0])
        fdy = np.where(rect_piece, qy[nside, rk] - qy[side, rk],
                       self.m_d[np.maximum(c - 4 * nr, 0), 1])
        integral = _segment_integral(fax, fdx, fdy, t1, t2)

        # ---- 5. M on each side: 1/0 across M's own segments, else the midpoint's
        m_l = np.ones(len(g), dtype=bool)
        m_r = np.zeros(len(g), dtype=bool)
        rp = np.flatnonzero(rect_piece)
        if len(rp):
            tm = 0.5 * (t1[rp] + t2[rp])
            inside = self._in_map(fax[rp] + tm * fdx[rp], fay[rp] + tm * fdy[rp])
            m_l[rp] = inside
            m_r[rp] = inside

        def total(jump):
            return np.bincount(s_of, weights=jump * integral, minlength=S)

        i8 = np.int8
        out = {
            "T_M": total((t_l & m_l).astype(i8) - (t_r & m_r).astype(i8)),
            "U_M": total((u_l & m_l).astype(i8) - (u_r & m_r).astype(i8)),
            "U": total(u_l.astype(i8) - u_r.astype(i8)),
        }
        R = self.n_robots
        if self._e_bits_table is not None:
            jump = self._e_bits_table[e_l] - self._e_bits_table[e_r]        # (P, R) int8
        else:
            shifts = np.arange(R, dtype=np.int64)
            jump = ((e_l[:, None] >> shifts) & 1) - ((e_r[:, None] >> shifts) & 1)
        e = np.bincount((s_of[:, None] * R + np.arange(R)).reshape(-1),
                        weights=(jump * integral[:, None]).reshape(-1), minlength=S * R)
        out["E"] = e.reshape(S, R)
        return out

    def _clip(self, qs, dqs, qv, dqv, hl):
        """Parameter interval of segments q(t) = q0 + t·dq inside |q_s| <= hl, |q_v| <= S_R.

        Returns enter, leave (same shape as the inputs) and, for segments lying on a side
        of the rectangle (collinear within tol), ``(flat indices, left_out)``: that slab
        is then no constraint and ``left_out`` tells whether the rectangle is on the
        segment's right (its left normal ℓ has ℓ·û = −dqv/|d|, ℓ·n̂ = dqs/|d|).
        """
        hw = self.range_m
        tol = self.tol
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            r = 1.0 / dqs
            s1 = (-hl - qs) * r
            s2 = (hl - qs) * r
            r = 1.0 / dqv
            v1 = (-hw - qv) * r
            v2 = (hw - qv) * r
            lo_s, hi_s = np.minimum(s1, s2), np.maximum(s1, s2)
            lo_v, hi_v = np.minimum(v1, v2), np.maximum(v1, v2)
            enter = np.ascontiguousarray(np.maximum(lo_s, lo_v))
            leave = np.ascontiguousarray(np.minimum(hi_s, hi_v))
        found_idx, found_out = [], []
        for q0, dq, half, dother, lo_o, hi_o, sign in (
                (qs, dqs, hl, dqv, lo_v, hi_v, -1.0), (qv, dqv, hw, dqs, lo_s, hi_s, 1.0)):
            cand = np.flatnonzero(np.abs(dq) <= tol)
            if len(cand) == 0:
                continue
            q0f = q0.reshape(-1)[cand]
            halff = np.broadcast_to(half, q0.shape).reshape(-1)[cand]
            on = np.abs(np.abs(q0f) - halff) <= tol
            cand, q0f = cand[on], q0f[on]
            if len(cand) == 0:
                continue
            np.put(enter, cand, lo_o.reshape(-1)[cand])    # flat C-order, in place
            np.put(leave, cand, hi_o.reshape(-1)[cand])
            found_idx.append(cand)
            found_out.append(np.sign(q0f) * sign * dother.reshape(-1)[cand] > 0)
        if not found_idx:
            return enter, leave, None
        return enter, leave, (np.concatenate(found_idx), np.concatenate(found_out))

    # ------------------------------------------------------------------ helpers

    def _classes(self, rect_mask: np.ndarray) -> np.ndarray:
        out = self._cls_bytes[0][rect_mask & 255]
        for byte in range(1, len(self._cls_bytes)):
            out = out | self._cls_bytes[byte][(rect_mask >> (8 * byte)) & 255]
        return out

    def _partners(self, direction: np.ndarray) -> np.ndarray:
        """(S, NC) bit masks of the classes independent of each class; ``direction`` is
        (cos, sin) of the rectangles' edge headings."""
        # Angular distance modulo π >= θmin  <=>  |sin(h_i − h_j)| >= sin θmin.
        ux, uy = direction
        cu, su = ux[:, self.class_rep], uy[:, self.class_rep]            # (S, NC)
        indep = np.abs(su[:, :, None] * cu[:, None, :] - cu[:, :, None] * su[:, None, :]) \
            >= self._sin_theta
        indep = np.where(self._same_robot[None], self._within[None], indep)
        if self.n_classes <= 52:                         # exact in a double
            return (indep @ self._pow2).astype(np.int64)
        return _pack_bits(indep)

    def _t_table(self, direction: np.ndarray) -> np.ndarray | None:
        """(S, 2^NC) bool: is a class set triangulable (two independent classes)."""
        nc = self.n_classes
        if nc > _MAX_LUT_CLASSES:
            return None
        partners = self._partners(direction)
        S = len(direction[0])
        tab = np.zeros((S, 1 << nc), dtype=bool)
        for b in range(nc):
            lo = 1 << b
            sub = np.arange(lo, dtype=np.int64)
            tab[:, lo:2 * lo] = tab[:, :lo] | ((sub[None, :] & partners[:, b:b + 1]) != 0)
        return tab

    def _t_loop(self, cls: np.ndarray, partners: np.ndarray) -> np.ndarray:
        out = np.zeros(len(cls), dtype=bool)
        for b in range(self.n_classes):
            out |= (((cls >> b) & 1) != 0) & ((cls & partners[:, b]) != 0)
        return out

    def _e_bits(self, cls: np.ndarray) -> np.ndarray:
        if self._e_lut is not None:
            return self._e_lut[cls]
        out = np.zeros(len(cls), dtype=np.int64)
        nc = self.n_classes
        for i in range(nc):
            for j in range(i + 1, nc):
                if self._within[i, j]:
                    both = ((cls >> i) & 1) & ((cls >> j) & 1)
                    out |= both << int(self.class_robot[i])
        return out

    def _in_map(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Point in M (crossing number over the slab's segments); points off ∂M only."""
        ys = self._slab_y
        if len(ys) < 2:
            return np.zeros(len(px), dtype=bool)
        i = np.searchsorted(ys, py, side="right") - 1
        valid = (i >= 0) & (i < len(ys) - 1)
        i = np.clip(i, 0, len(ys) - 2)
        odd = np.zeros(len(px), dtype=bool)
        for x0, y0, k in zip(self._slab_x0, self._slab_y0, self._slab_k):
            odd ^= x0[i] + (py - y0[i]) * k[i] > px
        return valid & odd

    # ------------------------------------------------------------------ metrics

    def metrics(self, x) -> dict[str, np.ndarray]:
        """α, β, γ, δ, η, τ and f per candidate, each (S,), as the reference computes them."""
        x, _ = self._check(x)
        if not self._supports:
            rows = [self.objective.metrics(x[:, k]).as_dict() for k in range(x.shape[1])]
            return {key: np.array([row[key] for row in rows]) for key in
                    ("alpha", "beta", "gamma", "delta", "eta", "tau", "f")}
        parts = [self._metrics_chunk(x[:, k:k + self.chunk])
                 for k in range(0, x.shape[1], self.chunk)]
        return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}

    def __call__(self, x) -> float | np.ndarray:
        """f of one vector (D,) -> float, or of a population (D, S) -> (S,)."""
        x, single = self._check(x)
        f = self.metrics(x)["f"]
        return float(f[0]) if single else f

    def _metrics_chunk(self, x: np.ndarray) -> dict[str, np.ndarray]:
        verts = self._patrols(x)
        a = self._areas_chunk(x, verts)
        m_area = self.area_m
        alpha = a["U_M"] / m_area
        tau = a["T_M"] / m_area
        total = a["E"].sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            beta = np.where(total > 0, 1.0 - a["U"] / np.where(total > 0, total, 1.0), 0.0)
        gamma = np.maximum(tau - alpha, 0.0)
        delta = self._delta(x, verts)
        eta = self._eta(x, verts)
        w1, w2, w3, w4 = self.weights
        # As objectives.metrics.metrics: f takes β before it is clipped at 0.
        f = -w1 * alpha + w2 * beta - w3 * gamma - w4 * delta + eta
        return {"alpha": alpha, "beta": np.maximum(beta, 0.0), "gamma": gamma, "delta": delta,
                "eta": eta, "tau": tau, "f": f}

    def _delta(self, x: np.ndarray, verts: list[np.ndarray] | None = None) -> np.ndarray:
        """δ of objectives.metrics.direction_diversity, vectorised (omni lines)."""
        S = x.shape[1]
        if self.n_robots < 2:
            return np.zeros(S)
        phases = []
        for v in (self._patrols(x) if verts is None else verts):
            h0 = np.arctan2(v[:, 1, 1] - v[:, 0, 1], v[:, 1, 0] - v[:, 0, 0])
            phases.append(np.mod(h0 + np.pi / 2, np.pi))
        phases = np.stack(phases, axis=1)
        resultant = np.abs(np.mean(np.exp(1j * self.harmonic * phases), axis=1))
        return np.clip(1.0 - resultant, 0.0, 1.0)

    # ------------------------------------------------------------------ η

    def _eta(self, x: np.ndarray, verts: list[np.ndarray] | None = None) -> np.ndarray:
        """η of objectives.metrics.route_penalty per candidate.

        Each route grown by the clearance is GEOS's buffer polygon (outer ring, and the
        inner offset as a hole), rebuilt here.  Its area outside M is exact; a route is
        surely *out* when that area exceeds 1e-9 m², surely *covered* when no segment of
        ∂M comes within tol of the grown route and its first vertex lies in M.  A
        candidate with an undecided route and none surely out, or with a near-degenerate
        contact (an M vertex within tol of a polygon's boundary), is handed to the
        reference route_penalty.
        """
        S = x.shape[1]
        R = self.n_robots
        c = self.clearance
        if c > 0:
            outer, hole, has_hole = self._grown_polygons(x)
        else:
            verts = self._patrols(x) if verts is None else verts
            ccw = [v[:, ::-1] for v in verts]                 # routes are clockwise
            outer = self._polys(ccw)
            hole = outer
            has_hole = np.ones(S * R, dtype=bool)
        # ∂M segments whose boxes meet a grown route's box: the only ones that can touch it.
        ox, oy = outer["x"], outer["y"]
        lo_x, hi_x = ox.min(axis=0) - self.tol, ox.max(axis=0) + self.tol
        lo_y, hi_y = oy.min(axis=0) - self.tol, oy.max(axis=0) + self.tol
        mb = self._m_box
        near = ((mb[None, :, 0] <= hi_x[:, None]) & (mb[None, :, 2] >= lo_x[:, None])
                & (mb[None, :, 1] <= hi_y[:, None]) & (mb[None, :, 3] >= lo_y[:, None]))
        q_p, k_p = np.nonzero(near)
        n_routes = S * R
        in_o = self._in_map(ox[0], oy[0])
        has_pairs = np.bincount(q_p, minlength=n_routes) > 0
        amount = np.zeros(n_routes)
        doubt = np.zeros(n_routes, dtype=bool)
        if c > 0:
            amount, doubt = self._amount(outer, hole, has_hole, q_p, k_p, n_routes)
            # A first vertex on ∂M (say a hexagon at ω = 0 with its centroid on a wall)
            # only makes G's origin ambiguous: retry those routes starting elsewhere.
            again = np.flatnonzero(doubt)
            if len(again):
                pos = np.full(n_routes, -1)
                pos[again] = np.arange(len(again))
                sel = pos[q_p] >= 0
                shift = outer["x"].shape[0] // 3 + 1
                sub_o = self._poly_from_xy(np.roll(outer["x"][:, again], shift, axis=0),
                                           np.roll(outer["y"][:, again], shift, axis=0))
                sub_h = self._poly_from_xy(np.roll(hole["x"][:, again], 1, axis=0),
                                           np.roll(hole["y"][:, again], 1, axis=0))
                amount[again], doubt[again] = self._amount(
                    sub_o, sub_h, has_hole[again], pos[q_p[sel]], k_p[sel], len(again))
            out = amount > 1e-9
        else:
            out = np.zeros(n_routes, dtype=bool)
        # Routes near ∂M and not surely out: does ∂M come within tol of the grown route
        # (inside the outer ring inflated by tol, and not inside the hole shrunk by tol)?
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
        covered = covered.reshape(S, R)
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
        for k in np.flatnonzero(ref):
            eta[k] = route_penalty(self.objective.decode(x[:, k]), self.objective.world.free, c)
        return eta

    def _amount(self, outer, hole, has_hole, q, k, n_routes):
        """Area of grown = outer \\ hole outside M per route, and a doubt flag."""
        in_o = self._in_map(outer["x"][0], outer["y"][0])
        area_o, doubt_o = self._area_in_map(outer, q, k, in_o, n_routes)
        sel = has_hole[q]
        in_h = self._in_map(hole["x"][0], hole["y"][0])
        area_h, doubt_h = self._area_in_map(hole, q[sel], k[sel], in_h, n_routes)
        amount = (outer["total"] - area_o) - np.where(has_hole, hole["total"] - area_h, 0.0)
        return amount, doubt_o | (doubt_h & has_hole)

    @staticmethod
    def _polys(per_robot: list[np.ndarray]) -> dict[str, np.ndarray]:
        """Convex CCW polygons of every route, padded to one vertex count by repeating the
        last vertex (zero-length edges bound nothing and integrate to 0); laid out
        (m, S*R) so that per-pair gathers are contiguous along the long axis."""
        m = max(p.shape[1] for p in per_robot)
        padded = [np.concatenate([p, np.repeat(p[:, -1:], m - p.shape[1], axis=1)], axis=1)
                  for p in per_robot]
        poly = np.stack(padded, axis=1)                       # (S, R, m, 2)
        S, R = poly.shape[:2]
        return FastEvaluator._poly_from_xy(poly[..., 0].reshape(S * R, m).T,
                                           poly[..., 1].reshape(S * R, m).T)

    @staticmethod
    def _poly_from_xy(px: np.ndarray, py: np.ndarray) -> dict[str, np.ndarray]:
        px, py = np.ascontiguousarray(px), np.ascontiguousarray(py)
        ex = np.roll(px, -1, axis=0) - px
        ey = np.roll(py, -1, axis=0) - py
        integ = _segment_integral(px, ex, ey, 0.0, 1.0)
        return {"x": px, "y": py, "ex": ex, "ey": ey, "ck": ex * py - ey * px,
                "elen": np.hypot(ex, ey), "integ": integ,
                "gcum": np.cumsum(integ, axis=0) - integ, "total": integ.sum(axis=0)}

    def _half_planes(self, poly, q, k):
        """f(t) = f0 + t·fd >= 0 per edge (rows) for the M segment k[i] against polygon q[i]."""
        ex, ey = np.take(poly["ex"], q, axis=1), np.take(poly["ey"], q, axis=1)
        ax, ay = self.m_a[k, 0], self.m_a[k, 1]
        dx, dy = self.m_d[k, 0], self.m_d[k, 1]
        f0 = ex * ay - ey * ax - np.take(poly["ck"], q, axis=1)
        fd = ex * dy - ey * dx
        return ex, ey, f0, fd

    def _clip_interval(self, poly, q, k, shift):
        """Closed interval of M segment k[i] inside polygon q[i] moved inwards by shift."""
        _, _, f0, fd = self._half_planes(poly, q, k)
        if shift:
            f0 = f0 - shift * np.take(poly["elen"], q, axis=1)
        return self._bounds(f0, fd)[:2]

    @staticmethod
    def _bounds(f0, fd):
        pos, neg = fd > 0, fd < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = -f0 / fd
        lb = np.where(pos, bound, -np.inf)
        ub = np.where(neg, bound, np.inf)
        t_in, t_out = lb.max(axis=0), ub.min(axis=0)
        lo = np.maximum(t_in, 0.0)
        hi = np.where((~pos & ~neg & (f0 < 0)).any(axis=0), -np.inf, np.minimum(t_out, 1.0))
        return lo, hi, lb, ub, t_in, t_out

    def _area_in_map(self, poly, q, k, v0_in, n_routes):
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
        lo, hi, lb, ub, t_in, t_out = self._bounds(f0, fd)
        ok = lo <= hi
        ax, ay = self.m_a[k, 0], self.m_a[k, 1]
        dx, dy = self.m_d[k, 0], self.m_d[k, 1]
        seg = np.where(ok, _segment_integral(ax, dx, dy, lo, np.where(ok, hi, lo)), 0.0)
        n_pairs = len(q)
        m = f0.shape[0]
        cols = np.arange(n_pairs)

        def g_at(t, edge):
            flat = edge * n_pairs + cols
            px, py = ax + t * dx, ay + t * dy
            wx = np.take(poly["x"], q, axis=1).reshape(-1)[flat]
            wy = np.take(poly["y"], q, axis=1).reshape(-1)[flat]
            exk, eyk = ex.reshape(-1)[flat], ey.reshape(-1)[flat]
            elen2 = exk * exk + eyk * eyk
            with np.errstate(divide="ignore", invalid="ignore"):
                lam = np.clip(((px - wx) * exk + (py - wy) * eyk) / elen2, 0.0, 1.0)
            g = poly["gcum"][edge, q] + _segment_integral(wx, exk, eyk, 0.0, lam)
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
        dt = 4 * tol / self.m_len[k]
        near_end = ((np.abs(t_in) <= dt) | (np.abs(t_in - 1) <= dt) | (np.abs(t_out) <= dt)
                    | (np.abs(t_out - 1) <= dt))
        susp = (ok & near_end) | (has_in & in_v0) | (has_out & out_v0)
        vx, vy = poly["x"][0, q] - ax, poly["y"][0, q] - ay
        tt = np.clip((vx * dx + vy * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        susp |= np.hypot(vx - tt * dx, vy - tt * dy) <= 4 * tol
        doubt = np.bincount(q, weights=susp, minlength=n_routes) > 0
        return area, doubt

    def _grown_polygons(self, x: np.ndarray):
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
        return (self._stack_routes(outer_x, outer_y), self._stack_routes(hole_x, hole_y),
                np.stack(has_hole, axis=1).reshape(-1))

    def _stack_routes(self, xs: list[np.ndarray], ys: list[np.ndarray]) -> dict[str, np.ndarray]:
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
        return self._poly_from_xy(px.reshape(m, S * R), py.reshape(m, S * R))

    def _buffer_pattern(self, n: int):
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
