"""Exact areas of T, E_r and ∪E_r by Green's theorem over the arrangement of curves.

The curves that can bound those regions are the four sides of every observation
rectangle and the segments of ∂M.  :class:`Arrangement` cuts them into pieces on which
the set of containing rectangles is constant, and sums ``∫ x dy`` over the pieces that
separate a region from its outside, for a whole chunk of candidates at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from .boundary import FreeBoundary
from .classes import DirectionClasses
from .green import segment_integral
from .masks import RectMasks

__all__ = ["Arrangement", "rectangles"]

# Corner k -> corner k + 1 around a rectangle.
_NEXT = [1, 2, 3, 0]
_TREE_SEGMENTS = 64  # outlines longer than this are searched through an R-tree

Corners = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def rectangles(verts: list[np.ndarray], range_m: float) -> tuple[np.ndarray, Corners]:
    """Rectangle corners and edge headings, as :mod:`geometry.observations` builds them.

    ``verts`` holds one (S, n, 2) vertex array per robot; the result is the (S, NR)
    headings and the four (S, NR, 2) corners ``a + n, b + n, b − n, a − n`` of the
    rectangle of each edge a → b, ``n`` its left normal scaled by the range.
    """
    sr = range_m
    a = np.concatenate(verts, axis=1)                                   # (S, NR, 2)
    b = np.concatenate([np.roll(v, -1, axis=1) for v in verts], axis=1)
    heading = np.arctan2(b[..., 1] - a[..., 1], b[..., 0] - a[..., 0])  # (S, NR)
    ang = heading + np.pi / 2
    normal = np.stack([np.cos(ang), np.sin(ang)], axis=-1) * sr
    p0, p1, p2, p3 = a + normal, b + normal, b - normal, a - normal
    return heading, (p0, p1, p2, p3)


@dataclass(frozen=True)
class _Sides:
    """The rectangles' sides of a chunk of S candidates (flattened rectangle k = s·NR + i)."""

    S: int
    qx: np.ndarray          # (4, S·NR) corners, CCW: side k runs corner k -> k + 1
    qy: np.ndarray
    ux: np.ndarray          # (S·NR,) unit edge direction
    uy: np.ndarray
    cu: np.ndarray          # centre in the rectangle's (u, v) frame
    cv: np.ndarray
    hl: np.ndarray          # half length along u
    x0: np.ndarray          # (S, NR) boxes, inflated by tol
    y0: np.ndarray
    x1: np.ndarray
    y1: np.ndarray
    rect_g0: np.ndarray     # curve id of side 0 of each rectangle


class _Events:
    """The cut points of every curve: where a rectangle's membership toggles, or ∂M cuts.

    Curve ``g`` of candidate s is ``s·C + c``; an event is (g, t, toggled bits), the
    toggles (W, n) rectangle masks (:class:`~objectives.fast.masks.RectMasks`).
    """

    def __init__(self, masks: RectMasks) -> None:
        self.masks = masks
        self.g: list[np.ndarray] = []
        self.t: list[np.ndarray] = []
        self.tog: list[np.ndarray] = []
        # (curve ids, rectangle J, left_out) of curves lying on a side of J.
        self.flags: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def add_intervals(self, g: np.ndarray, enter: np.ndarray, leave: np.ndarray,
                      tog: np.ndarray) -> None:
        """Parameter intervals [enter, leave] ∩ [0, 1] of curves g inside a rectangle."""
        lo = np.maximum(enter, 0.0)
        hi = np.minimum(leave, 1.0)
        ok = lo < hi
        g, lo, hi, tog = g[ok], lo[ok], hi[ok], self.masks.take(tog, ok)
        self.g.extend((g, g))
        self.t.extend((lo, hi))
        self.tog.extend((tog, tog))

    def add_cuts(self, g: np.ndarray, t: np.ndarray) -> None:
        """Points where a curve is cut without a membership change."""
        self.g.append(g)
        self.t.append(t)
        self.tog.append(self.masks.zeros(len(g)))

    def pieces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Curve id, ends t1 < t2 and containing rectangle set of every piece.

        The events of all candidates are sorted as one list (curve id + t/2); every
        interval toggles its rectangle's bit twice inside its curve, so a global prefix
        XOR of the toggles resets per curve and is, between consecutive events, the set
        of rectangles containing the piece.
        """
        G = np.concatenate(self.g)
        Tt = np.concatenate(self.t)
        TOG = np.concatenate(self.tog, axis=1)
        order = np.argsort(G + 0.5 * Tt)
        G, Tt, TOG = G[order], Tt[order], self.masks.take(TOG, order)
        X = np.bitwise_xor.accumulate(TOG, axis=1)
        pk = np.flatnonzero((G[1:] == G[:-1]) & self.masks.nonempty(X[:, :-1]))
        return G[pk], Tt[pk], Tt[pk + 1], self.masks.take(X, pk)


class Arrangement:
    """Areas of T ∩ M, ∪E_r ∩ M, ∪E_r and each E_r for chunks of candidates.

    Parameters
    ----------
    classes
        The swarm's rectangles and direction classes.
    boundary
        ∂M.
    range_m
        Sensing range S_R: each rectangle is ``2·S_R`` wide.
    tol
        Distance below which two things coincide.

    Notes
    -----
    ``area(R) = Σ over boundary pieces p of (F_R(left of p) − F_R(right of p)) · ∫_p x dy``
    (Green's theorem).  For all candidates of a chunk together:

    1. Every rectangle side and every segment of ∂M is clipped (Liang–Barsky on the two
       slabs) against every rectangle whose box meets it (boxes inflated by tol,
       rectangle pairs also pruned by J's separating axes).  A rectangle is convex, so a
       segment meets it in one parameter interval, whose ends are the only places where
       that rectangle's membership changes along the segment.  Rectangle sides are also
       cut where they cross ∂M.
    2. The interval ends form one sorted event list; a prefix XOR of the toggles gives
       each piece's set of containing rectangles (:meth:`_Events.pieces`), a bit mask of
       as many int64 words as the swarm's edges need (:class:`~objectives.fast.masks.RectMasks`:
       one word up to 62 edges, two up to 125).
    3. A side lying on another rectangle's side or on ∂M (collinear within tol: the
       opposite-edge rectangles of a square share their end lines, a square of edge
       2·S_R shares its centre line, identical patrols share everything) is cut at the
       overlap's ends and counted once: ∂M takes priority, then the lower rectangle
       index; the kept piece knows on which side the coinciding rectangle lies.
    4. T, E_r and ∪E_r on each side of a piece follow from the bit masks folded to
       direction classes (:class:`~objectives.fast.classes.DirectionClasses`).
    5. M-membership of a rectangle piece is constant along it (pieces are cut at ∂M) and
       is tested at its midpoint with the slab point-in-polygon over ∂M.
    """

    def __init__(self, classes: DirectionClasses, boundary: FreeBoundary, range_m: float,
                 tol: float) -> None:
        self.classes = classes
        self.boundary = boundary
        self.range_m = range_m
        self.tol = tol
        nr = classes.n_rects
        self.n_rects = nr
        masks = self.masks = classes.masks
        # Curves: 4 sides per rectangle (CCW, interior on the left), then M's segments.
        self.n_curves = 4 * nr + boundary.n
        c_own = np.full(self.n_curves, -1)
        c_own[:4 * nr] = np.repeat(np.arange(nr), 4)
        # (W, C): each curve's own rectangle, and the rectangles below it.
        own_bit = masks.zeros(self.n_curves)
        lower = masks.zeros(self.n_curves)
        for c in range(4 * nr):
            own_bit[:, c] = masks.rect_bits[:, c_own[c]]
            lower[:, c] = masks.below(c_own[c])
        self._own_bit = own_bit
        self._lower = lower
        self._is_map = c_own < 0
        self._bit = masks.rect_bits
        # A long outline (a SLAM map's) is searched through an R-tree of its segments'
        # boxes; a short one (the paper's 14 segments) by the dense box test, which is
        # faster there and keeps the paper's plans exactly as they were.
        self._tree = (shapely.STRtree(shapely.box(*boundary.box.T))
                      if boundary.n > _TREE_SEGMENTS else None)

    def _map_pairs(self, sd: _Sides) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(candidate, rectangle, segment of ∂M) for every pair whose boxes meet, in
        candidate, segment, rectangle order."""
        mb = self.boundary.box
        x0, y0, x1, y1 = sd.x0, sd.y0, sd.x1, sd.y1
        if self._tree is None:
            overlap = ((mb[None, :, None, 0] <= x1[:, None, :])
                       & (mb[None, :, None, 2] >= x0[:, None, :])
                       & (mb[None, :, None, 1] <= y1[:, None, :])
                       & (mb[None, :, None, 3] >= y0[:, None, :]))
            s, k, j = np.nonzero(overlap)
            return s, j, k
        # Envelope queries are inclusive, as the dense test's <= and >= are.
        rect, k = self._tree.query(shapely.box(x0.ravel(), y0.ravel(), x1.ravel(), y1.ravel()))
        s, j = np.divmod(rect, self.n_rects)
        order = np.lexsort((j, k, s))
        return s[order], j[order], k[order]

    def areas(self, heading: np.ndarray, corners: Corners) -> dict[str, np.ndarray]:
        """'T_M', 'U_M', 'U' (S,) and 'E' (S, R) of one chunk, from :func:`rectangles`."""
        sides = self._sides(heading, corners)
        events = _Events(self.masks)
        self._sides_in_rectangles(sides, events)
        pairs = self._map_pairs(sides)
        self._boundary_in_rectangles(sides, events, pairs)
        self._sides_across_boundary(sides, events, pairs)
        g, t1, t2, base = events.pieces()
        keep0, left, right = self._piece_sets(sides.S, g, base, events.flags)
        return self._integrate(sides, g, t1, t2, keep0, left, right)

    # ------------------------------------------------------------------ 1. events

    def _sides(self, heading: np.ndarray, corners: Corners) -> _Sides:
        p0, p1, p2, p3 = corners
        S = heading.shape[0]
        nr, C = self.n_rects, self.n_curves
        tol = self.tol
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
        x0, y0, x1, y1 = (b.reshape(S, nr) for b in box)
        return _Sides(S, qx, qy, ux, uy, cu, cv, hl, x0, y0, x1, y1, rect_g0)

    def _sides_in_rectangles(self, sd: _Sides, events: _Events) -> None:
        """Rectangle sides against other rectangles whose boxes overlap theirs."""
        nr, tol = self.n_rects, self.tol
        x0, y0, x1, y1 = sd.x0, sd.y0, sd.x1, sd.y1
        overlap = ((x0[:, :, None] <= x1[:, None, :]) & (x1[:, :, None] >= x0[:, None, :])
                   & (y0[:, :, None] <= y1[:, None, :]) & (y1[:, :, None] >= y0[:, None, :]))
        overlap[:, np.arange(nr), np.arange(nr)] = False
        s_p, i_p, j_p = np.nonzero(overlap)
        ri = s_p * nr + i_p                                      # the side's rectangle
        rj = s_p * nr + j_p                                      # the clipping rectangle
        if not len(ri):
            return
        pqx, pqy = np.take(sd.qx, ri, axis=1), np.take(sd.qy, ri, axis=1)
        jux, juy = sd.ux[rj], sd.uy[rj]
        qs = pqx * jux + pqy * juy - sd.cu[rj]
        qv = pqy * jux - pqx * juy - sd.cv[rj]
        # Separating axes of J: drop pairs with I wholly beyond one of J's sides (by
        # more than tol, so touching and coinciding sides stay).
        hlj = sd.hl[rj]
        hw = self.range_m
        apart = ((qs.min(axis=0) >= hlj + tol) | (qs.max(axis=0) <= -hlj - tol)
                 | (qv.min(axis=0) >= hw + tol) | (qv.max(axis=0) <= -hw - tol))
        if apart.any():
            keep = np.flatnonzero(~apart)
            qs, qv = np.take(qs, keep, axis=1), np.take(qv, keep, axis=1)
            ri, rj, j_p = ri[keep], rj[keep], j_p[keep]
        enter, leave, fl = self._clip(qs, qs[_NEXT] - qs, qv, qv[_NEXT] - qv, sd.hl[rj],
                                      symmetric=True)
        g = sd.rect_g0[ri][None, :] + np.arange(4)[:, None]
        jj = np.broadcast_to(j_p, (4, len(j_p)))
        if fl is not None:
            events.flags.append((g.reshape(-1)[fl[0]], jj.reshape(-1)[fl[0]], fl[1]))
        events.add_intervals(g.reshape(-1), enter.reshape(-1), leave.reshape(-1),
                             self.masks.take(self._bit, jj.reshape(-1)))

    def _boundary_in_rectangles(self, sd: _Sides, events: _Events,
                                pairs: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        """M's segments against rectangles whose boxes overlap theirs."""
        nr, C = self.n_rects, self.n_curves
        m = self.boundary
        s_m, j_m, k_m = pairs
        if not len(s_m):
            return
        rj = s_m * nr + j_m
        jux, juy = sd.ux[rj], sd.uy[rj]
        max_, may_ = m.a[k_m, 0], m.a[k_m, 1]
        mdx, mdy = m.d[k_m, 0], m.d[k_m, 1]
        qs = max_ * jux + may_ * juy - sd.cu[rj]
        qv = may_ * jux - max_ * juy - sd.cv[rj]
        dqs = mdx * jux + mdy * juy
        dqv = mdy * jux - mdx * juy
        enter, leave, fl = self._clip(qs, dqs, qv, dqv, sd.hl[rj])
        g = s_m * C + 4 * nr + k_m
        if fl is not None:
            events.flags.append((g[fl[0]], j_m[fl[0]], fl[1]))
        events.add_intervals(g, enter, leave, self.masks.take(self._bit, j_m))

    def _sides_across_boundary(self, sd: _Sides, events: _Events,
                               pairs: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        """Rectangle sides against M's segments: crossings cut them (M-membership changes
        there); collinear overlaps are marked, M's segment carries that piece."""
        if self._tree is not None:
            side, ri, k_x = self._side_pairs(sd)
        else:
            s_x, i_x, k_x = pairs
            # The same pairs as M's segments against rectangles, in candidate,
            # rectangle, segment order, for each of the four sides.
            order = np.lexsort((k_x, i_x, s_x))
            ri = s_x[order] * self.n_rects + i_x[order]
            n = len(ri)
            side = np.repeat(np.arange(4), n)
            ri, k_x = np.tile(ri, 4), np.tile(k_x[order], 4)
        if not len(ri):
            return
        pax, pay = sd.qx[side, ri], sd.qy[side, ri]
        nxt = np.asarray(_NEXT)[side]
        rdx, rdy = sd.qx[nxt, ri] - pax, sd.qy[nxt, ri] - pay
        self._cut_sides(events, sd.rect_g0[ri] + side, pax, pay, rdx, rdy, k_x)

    def _side_pairs(self, sd: _Sides) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(side 0-3, flat rectangle, segment of ∂M) for every side whose own box meets a
        segment's: a side's box is far smaller than its rectangle's, which on a map
        smaller than the sensing range meets nearly every segment."""
        tol = self.tol
        ax, ay = sd.qx, sd.qy
        bx, by = ax[_NEXT], ay[_NEXT]
        boxes = shapely.box((np.minimum(ax, bx) - tol).ravel(), (np.minimum(ay, by) - tol).ravel(),
                            (np.maximum(ax, bx) + tol).ravel(), (np.maximum(ay, by) + tol).ravel())
        flat, k = self._tree.query(boxes)
        order = np.lexsort((k, flat))
        side, ri = np.divmod(flat[order], ax.shape[1])
        return side, ri, k[order]

    def _cut_sides(self, events: _Events, g: np.ndarray, pax: np.ndarray, pay: np.ndarray,
                   rdx: np.ndarray, rdy: np.ndarray, k_x: np.ndarray) -> None:
        """Cuts and collinear overlaps of rectangle sides ``g`` (start, direction) with
        the segments ``k_x`` of ∂M, pair by pair."""
        tol = self.tol
        m = self.boundary
        ex, ey = m.d[k_x, 0], m.d[k_x, 1]
        wx = m.a[k_x, 0] - pax
        wy = m.a[k_x, 1] - pay
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            den = rdx * ey - rdy * ex
            wxd = wx * rdy - wy * rdx
            t = (wx * ey - wy * ex) / den
            u = wxd / den
            slack = tol / m.length[k_x]
            hit = (t > 0) & (t < 1) & (u >= -slack) & (u <= 1 + slack)
        events.add_cuts(g[hit], t[hit])
        rlen = np.hypot(rdx, rdy)
        col = (np.abs(wxd) <= tol * rlen) & (np.abs(wxd - den) <= tol * rlen)
        if col.any():
            gc, k_c = g[col], k_x[col]
            ddx, ddy, l2 = rdx[col], rdy[col], rlen[col] ** 2
            u0 = (wx[col] * ddx + wy[col] * ddy) / l2
            u1 = u0 + (m.d[k_c, 0] * ddx + m.d[k_c, 1] * ddy) / l2
            events.add_intervals(gc, np.minimum(u0, u1), np.maximum(u0, u1),
                                 self.masks.repeat(self.masks.onmap, len(gc)))

    def _clip(self, qs: np.ndarray, dqs: np.ndarray, qv: np.ndarray, dqv: np.ndarray,
              hl: np.ndarray, *, symmetric: bool = False
              ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray] | None]:
        """Parameter interval of segments q(t) = q0 + t·dq inside |q_s| <= hl, |q_v| <= S_R.

        Returns enter, leave (same shape as the inputs) and, for segments lying on a side
        of the rectangle (collinear within tol), ``(flat indices, left_out)``: that slab
        is then no constraint and ``left_out`` tells whether the rectangle is on the
        segment's right (its left normal ℓ has ℓ·û = −dqv/|d|, ℓ·n̂ = dqs/|d|).

        ``symmetric`` (a rectangle's side against another rectangle): the pair is tested
        the same way from both rectangles, so that the two sides agree on whether they
        coincide.  Otherwise a short side could count as lying on a long one that tilts
        away from it by more than tol over its own length, and the long side as crossing
        the short one: the shared piece was then counted from neither side or from both
        (a DE run converged onto such a pair, where T came out 0.13 of the map too
        large).  The angle ε must then satisfy ``sin ε · max(both lengths) <= tol`` and
        the two lines must lie within tol of each other midway between the two sides'
        midpoints.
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
        for q0, dq, half, o0, dother, lo_o, hi_o, sign, side in (
                (qs, dqs, hl, qv, dqv, lo_v, hi_v, -1.0, 2.0 * hw),
                (qv, dqv, hw, qs, dqs, lo_s, hi_s, 1.0, 2.0 * hl)):
            cand = np.flatnonzero(np.abs(dq) <= tol)
            if len(cand) == 0:
                continue
            q0f = q0.reshape(-1)[cand]
            halff = np.broadcast_to(half, q0.shape).reshape(-1)[cand]
            if symmetric:
                dqf, dof = dq.reshape(-1)[cand], dother.reshape(-1)[cand]
                length = np.hypot(dqf, dof)
                sidef = np.broadcast_to(side, q0.shape).reshape(-1)[cand]
                # The side's midpoint is at 0 along it; the other's at o_mid.
                o_mid = o0.reshape(-1)[cand] + 0.5 * dof
                with np.errstate(divide="ignore", invalid="ignore"):
                    gap = q0f + 0.5 * dqf - 0.5 * o_mid * dqf / dof
                on = ((np.abs(dqf) * np.maximum(length, sidef) <= tol * length)
                      & (np.abs(np.abs(gap) - halff) <= tol))
            else:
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

    # ------------------------------------------------------------------ 3. pieces

    def _piece_sets(self, S: int, g: np.ndarray, base: np.ndarray,
                    flags: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rectangle sets left and right of each piece; coinciding pieces counted once.

        Returns ``keep0`` (the piece is not a duplicate of one on ∂M or on a lower
        rectangle's side), and the left and right rectangle masks.
        """
        C = self.n_curves
        masks = self.masks
        c_of_g = np.tile(np.arange(C), S)
        left_keep = masks.repeat(~masks.onmap, S * C)
        right_keep = left_keep.copy()
        flagged = masks.zeros(S * C)
        for gg, rect, left_out in flags:
            for w in range(masks.words):       # ufunc.at on each word's (contiguous) row
                bit = self._bit[w]
                np.bitwise_and.at(left_keep[w], gg[left_out], ~bit[rect[left_out]])
                np.bitwise_and.at(right_keep[w], gg[~left_out], ~bit[rect[~left_out]])
                np.bitwise_or.at(flagged[w], gg, bit[rect])
        drop_mask = masks.onmap | (flagged & masks.take(self._lower, c_of_g))
        keep0 = masks.empty(base & masks.take(drop_mask, g))
        left = (base & masks.take(left_keep, g)) | masks.take(self._own_bit, c_of_g[g])
        right = base & masks.take(right_keep, g)
        return keep0, left, right

    # ------------------------------------------------------------------ 4-5. integrate

    def _triangulable(self, sd: _Sides, s_of: np.ndarray, cls_l: np.ndarray,
                      cls_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Whether each piece's left and right class sets are in T."""
        S, nr = sd.S, self.n_rects
        direction = (sd.ux.reshape(S, nr), sd.uy.reshape(S, nr))
        tab = self.classes.t_table(direction)
        if tab is not None:
            stride = tab.shape[1]
            flat = tab.reshape(-1)
            off = s_of * stride
            return flat[off + cls_l], flat[off + cls_r]
        reach = self.classes.reach_tables(direction)
        return (self.classes.t_reach(cls_l, reach, s_of),
                self.classes.t_reach(cls_r, reach, s_of))

    def _integrate(self, sd: _Sides, g: np.ndarray, t1: np.ndarray, t2: np.ndarray,
                   keep0: np.ndarray, left: np.ndarray, right: np.ndarray
                   ) -> dict[str, np.ndarray]:
        """T, E_r on both sides of each piece, then the jumps times ∫ x dy, summed."""
        S, nr, C = sd.S, self.n_rects, self.n_curves
        cls_l = self.classes.of_rects(left)
        cls_r = self.classes.of_rects(right)
        s_of = g // C
        t_l, t_r = self._triangulable(sd, s_of, cls_l, cls_r)
        e_l = self.classes.e_bits(cls_l)
        e_r = self.classes.e_bits(cls_r)
        c_of_g = np.tile(np.arange(C), S)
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
        fax, fay, fdx, fdy = self._piece_lines(sd, c, s_of, rect_piece)
        integral = segment_integral(fax, fdx, fdy, t1, t2)
        m_l, m_r = self._in_map_sides(rect_piece, t1, t2, fax, fay, fdx, fdy)

        def total(jump: np.ndarray) -> np.ndarray:
            return np.bincount(s_of, weights=jump * integral, minlength=S)

        i8 = np.int8
        out = {
            "T_M": total((t_l & m_l).astype(i8) - (t_r & m_r).astype(i8)),
            "U_M": total((u_l & m_l).astype(i8) - (u_r & m_r).astype(i8)),
            "U": total(u_l.astype(i8) - u_r.astype(i8)),
        }
        R = self.classes.n_robots
        jump = self.classes.robot_jumps(e_l, e_r)
        e = np.bincount((s_of[:, None] * R + np.arange(R)).reshape(-1),
                        weights=(jump * integral[:, None]).reshape(-1), minlength=S * R)
        out["E"] = e.reshape(S, R)
        return out

    def _piece_lines(self, sd: _Sides, c: np.ndarray, s_of: np.ndarray,
                     rect_piece: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Start and direction of the curve each piece lies on."""
        nr = self.n_rects
        m = self.boundary
        qx, qy = sd.qx, sd.qy
        rc = np.where(rect_piece, c, 0)
        side = rc % 4
        rk = (s_of * nr + rc // 4)
        fax = np.where(rect_piece, qx[side, rk], m.a[np.maximum(c - 4 * nr, 0), 0])
        fay = np.where(rect_piece, qy[side, rk], m.a[np.maximum(c - 4 * nr, 0), 1])
        nside = (side + 1) % 4
        fdx = np.where(rect_piece, qx[nside, rk] - qx[side, rk],
                       m.d[np.maximum(c - 4 * nr, 0), 0])
        fdy = np.where(rect_piece, qy[nside, rk] - qy[side, rk],
                       m.d[np.maximum(c - 4 * nr, 0), 1])
        return fax, fay, fdx, fdy

    def _in_map_sides(self, rect_piece: np.ndarray, t1: np.ndarray, t2: np.ndarray,
                      fax: np.ndarray, fay: np.ndarray, fdx: np.ndarray, fdy: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """M on each side: 1/0 across M's own segments, else the midpoint's."""
        m_l = np.ones(len(t1), dtype=bool)
        m_r = np.zeros(len(t1), dtype=bool)
        rp = np.flatnonzero(rect_piece)
        if len(rp):
            tm = 0.5 * (t1[rp] + t2[rp])
            inside = self.boundary.contains(fax[rp] + tm * fdx[rp], fay[rp] + tm * fdy[rp])
            m_l[rp] = inside
            m_r[rp] = inside
        return m_l, m_r
