"""Directional sensing point by point: which points lie in T and in each E_r, by the
reference's own rules, in numpy.

The first part of a fast directional evaluator (issue 15): an arrangement that cuts the
regions' boundary curves into pieces needs, for each piece, what lies on either side; this
answers that for any points.  It reproduces :mod:`geometry.observations` exactly, not the
ideal geometry it approximates:

- the turn sectors are the reference's polygons (chords every ``arc_step`` from the sweep's
  start), the parallelograms are the same corners;
- sources are merged as the reference merges them (one per robot and fixed line direction,
  one per robot and turn vertex);
- a turn against a fixed line loses the double wedge of bearings within θmin of the line,
  when some bearing of the turn's sweeps comes that close (else nothing);
- two turns at distinct vertices are independent where the point lies in exactly one of
  the two inscribed-angle discs *as GEOS polygonises them* (256-gons from the east,
  clockwise, ``quad_segs=64``) when their sweeps can come within θmin, else everywhere.
  The reference keeps or drops a region wholly inside or outside the exact discs without
  the polygons; taking the polygons for every such pair changes no metric by more than
  2e-13 (``benchmarks/probe_directional.py hard``), while exact circles would move α by up
  to 1e-4 (``probe_directional.py discs``), a thousand times the evaluator's tolerance.

Points on a boundary (within rounding) may fall either way; the areas do not see them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from geometry import Patrol, Sensing
from geometry.observations import ANGLE_TIE_RAD
from geometry.sensing import antenna_offsets

__all__ = ["DirectionalPoints", "DISC_SIDES", "chord_circles", "in_disc_polygon",
           "interval_distance"]

#: Sides of the reference's inscribed-angle disc polygons (GEOS buffer, quad_segs = 64).
DISC_SIDES = 256
# Turn apexes closer than this are one vertex (geometry.observations.independence).
_SAME_APEX = 1e-9


def _angle_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between line directions modulo π, in [0, π/2]."""
    d = np.mod(a - b, np.pi)
    return np.minimum(d, np.pi - d)


def interval_distance(start: np.ndarray, width: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """As the reference: smallest angle modulo π between φ and [start, start + width]."""
    x = np.mod(phi - start, np.pi)
    inside = x <= width
    return np.where(inside | (width >= np.pi), 0.0, np.minimum(x - width, np.pi - x))


@dataclass(frozen=True)
class _Sector:
    """One antenna's turn at one vertex: the reference's polygon, apex + chords."""

    apex: np.ndarray        # (2,)
    start: float
    width: float
    arc: np.ndarray         # (n_arc + 1, 2) arc vertices, counter-clockwise


@dataclass(frozen=True)
class _Edge:
    """One antenna's edge: the parallelogram a, b, b + w, a + w."""

    a: np.ndarray
    e: np.ndarray           # b − a
    w: np.ndarray           # the boresight segment


def _member_box(m: "_Sector | _Edge") -> tuple[float, float, float, float]:
    """x0, y0, x1, y1 of a member's polygon."""
    if isinstance(m, _Sector):
        pts = np.concatenate([m.apex[None, :], m.arc])
    else:
        pts = np.array([m.a, m.a + m.e, m.a + m.e + m.w, m.a + m.w])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def _in_sector(sec: _Sector, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    dx, dy = px - sec.apex[0], py - sec.apex[1]
    off = np.mod(np.arctan2(dy, dx) - sec.start, 2.0 * np.pi)
    n_arc = len(sec.arc) - 1
    k = np.clip(np.floor(off / (sec.width / n_arc)).astype(int), 0, n_arc - 1)
    v0, v1 = sec.arc[k], sec.arc[k + 1]
    # Inside the chord's half-plane: the arc runs counter-clockwise, the apex on its left.
    cross = (v1[:, 0] - v0[:, 0]) * (py - v0[:, 1]) - (v1[:, 1] - v0[:, 1]) * (px - v0[:, 0])
    return (off < sec.width) & (cross > 0.0)


def _in_edge(edge: _Edge, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    qx, qy = px - edge.a[0], py - edge.a[1]
    det = edge.e[0] * edge.w[1] - edge.e[1] * edge.w[0]
    s = (qx * edge.w[1] - qy * edge.w[0]) / det
    t = (edge.e[0] * qy - edge.e[1] * qx) / det
    return (s > 0.0) & (s < 1.0) & (t > 0.0) & (t < 1.0)


def in_disc_polygon(centre: np.ndarray, radius: float, px: np.ndarray,
                     py: np.ndarray) -> np.ndarray:
    """Inside GEOS's 256-gon of the disc: vertex k at angle −2πk/256 from the centre."""
    step = 2.0 * np.pi / DISC_SIDES
    dx, dy = px - centre[0], py - centre[1]
    k = np.floor(np.mod(-np.arctan2(dy, dx), 2.0 * np.pi) / step)
    a0, a1 = -k * step, -(k + 1.0) * step
    x0, y0 = radius * np.cos(a0), radius * np.sin(a0)
    x1, y1 = radius * np.cos(a1), radius * np.sin(a1)
    # Vertices run clockwise, so the centre lies on the right of each chord.
    return (x1 - x0) * (dy - y0) - (y1 - y0) * (dx - x0) < 0.0


class DirectionalPoints:
    """Membership of points in T and in each E_r of one directional swarm.

    Parameters
    ----------
    patrols
        One patrol per robot.
    sensing
        Directional sensing (range S_R, θmin).
    arc_step
        The reference's polygonisation step of the turn sectors, radians.

    Examples
    --------
    >>> sq = Patrol("sq", (0.0, 0.0), 0.0, 10.0)
    >>> pts = DirectionalPoints([sq], Sensing.default("directional"))
    >>> t, e = pts(np.array([0.0, 8.0, 200.0]), np.array([6.0, 6.0, 0.0]))
    >>> t.tolist(), e[0].tolist()      # as coverage([sq], ...).explicit[0] holds them
    ([True, False, False], [True, False, False])
    """

    def __init__(self, patrols: Sequence[Patrol], sensing: Sensing, *,
                 arc_step: float = math.radians(2.0)) -> None:
        self.n_robots = len(patrols)
        self.theta = float(sensing.theta_min)
        sr = self.range_m = float(sensing.range_m)
        # Fixed sources: (robot, direction, member edges); turn sources: (robot, apex,
        # member sectors).
        self.fixed: list[tuple[int, float, list[_Edge]]] = []
        self.turns: list[tuple[int, np.ndarray, list[_Sector]]] = []
        for r, p in enumerate(patrols):
            a = p.waypoints
            b = np.roll(a, -1, axis=0)
            heading = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0])
            n = p.n
            turn = 2.0 * np.pi / n
            n_arc = max(1, math.ceil(turn / arc_step))
            sectors: dict[int, list[_Sector]] = {}
            for psi in antenna_offsets(p.shape, sensing.antenna):
                for k in range(n):
                    h = heading[k] + psi
                    w = np.array([np.cos(h), np.sin(h)]) * sr
                    self._add_fixed(r, float(np.mod(h, np.pi)), _Edge(a[k], b[k] - a[k], w))
                    start = heading[k] - turn + psi
                    t = start + np.linspace(0.0, turn, n_arc + 1)
                    arc = b[k][None, :] + sr * np.stack([np.cos(t), np.sin(t)], axis=1)
                    sectors.setdefault((k + 1) % n, []).append(
                        _Sector(b[k], float(start), float(turn), arc))
            for _, members in sorted(sectors.items()):
                self.turns.append((r, members[0].apex, members))

    def _add_fixed(self, r: int, phi: float, edge: _Edge) -> None:
        for robot, direction, members in self.fixed:
            if robot == r and float(_angle_distance(np.float64(direction), phi)) <= ANGLE_TIE_RAD:
                members.append(edge)
                return
        self.fixed.append((r, phi, [edge]))

    def _memberships(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        in_f = np.zeros((len(self.fixed), len(px)), dtype=bool)
        in_t = np.zeros((len(self.turns), len(px)), dtype=bool)
        for out, sources, test in ((in_f, self.fixed, _in_edge), (in_t, self.turns, _in_sector)):
            for k, (_, _, members) in enumerate(sources):
                for m in members:
                    # Only the points in the member's box are tested.
                    x0, y0, x1, y1 = _member_box(m)
                    idx = np.flatnonzero((px >= x0) & (px <= x1) & (py >= y0) & (py <= y1))
                    out[k, idx] |= test(m, px[idx], py[idx])
        return in_f, in_t

    def _pairs(self, px: np.ndarray, py: np.ndarray):
        """Yield (robot i, robot j, independent-and-in-both mask) for every source pair."""
        in_f, in_t = self._memberships(px, py)
        tie = self.theta - ANGLE_TIE_RAD
        for i in range(len(self.fixed)):
            for j in range(i + 1, len(self.fixed)):
                if _angle_distance(self.fixed[i][1], self.fixed[j][1]) >= tie:
                    yield self.fixed[i][0], self.fixed[j][0], in_f[i] & in_f[j]
        for ti, (rt, apex, members) in enumerate(self.turns):
            sweeps = np.array([[s.start, s.width] for s in members])
            bearing = np.arctan2(py - apex[1], px - apex[0])
            for fi, (rf, phi, _) in enumerate(self.fixed):
                both = in_t[ti] & in_f[fi]
                gap = interval_distance(sweeps[:, 0], sweeps[:, 1], np.float64(phi)).min()
                if gap < tie:
                    idx = np.flatnonzero(both)
                    both[idx] = _angle_distance(bearing[idx], phi) >= self.theta
                yield rt, rf, both
        yield from self._turn_pairs(px, py, in_t, tie)

    def _turn_pairs(self, px: np.ndarray, py: np.ndarray, in_t: np.ndarray, tie: float):
        for i, (ri, v1, mi) in enumerate(self.turns):
            for j in range(i + 1, len(self.turns)):
                rj, v2, mj = self.turns[j]
                if math.hypot(*(v2 - v1)) <= _SAME_APEX:
                    continue
                both = in_t[i] & in_t[j]
                si = np.array([[s.start, s.width] for s in mi])[:, None, :]
                sj = np.array([[s.start, s.width] for s in mj])[None, :, :]
                gap = interval_distance(si[..., 0] - sj[..., 0] - sj[..., 1],
                                         si[..., 1] + sj[..., 1], np.float64(0.0)).min()
                if gap < tie:
                    # The disc test on the points in both turns only: it costs most here.
                    idx = np.flatnonzero(both)
                    c1, c2, radius = chord_circles(v1, v2, self.theta)
                    both[idx] = (in_disc_polygon(c1, radius, px[idx], py[idx])
                                 ^ in_disc_polygon(c2, radius, px[idx], py[idx]))
                yield ri, rj, both

    def __call__(self, px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P,) in T and (R, P) in E_r for the points ``(px, py)``."""
        px = np.asarray(px, dtype=float).reshape(-1)
        py = np.asarray(py, dtype=float).reshape(-1)
        in_t = np.zeros(len(px), dtype=bool)
        in_e = np.zeros((self.n_robots, len(px)), dtype=bool)
        for ri, rj, hit in self._pairs(px, py):
            in_t |= hit
            if ri == rj:
                in_e[ri] |= hit
        return in_t, in_e


def chord_circles(v1: np.ndarray, v2: np.ndarray, theta: float
                   ) -> tuple[np.ndarray, np.ndarray, float]:
    """As the reference: the two circles through V1, V2 where V1V2 subtends θ."""
    chord = v2 - v1
    d = math.hypot(chord[0], chord[1])
    radius = d / (2.0 * math.sin(theta))
    offset = math.sqrt(max(radius**2 - (d / 2.0) ** 2, 0.0))
    normal = np.array([-chord[1], chord[0]]) / d
    mid = 0.5 * (v1 + v2)
    return mid + offset * normal, mid - offset * normal, radius
