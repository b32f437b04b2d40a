"""The areas of T, E_r and ∪E_r of a directional swarm by Green's theorem, correctness first.

The curves that can bound those regions are all straight: the parallelograms' sides, the
turn sectors' radii and chords (the reference's polygons), the rays of the double wedges
that turn-against-fixed pairs lose, the chords of the 256-gon inscribed-angle discs of
turn-turn pairs, and ∂M.  GEOS nodes them into pieces (``union_all`` of the segments on
the reference's 1 nm grid, which also counts coinciding pieces once); each piece is tested
on both sides, ``ε`` off its midpoint, by :class:`~objectives.fast.directional.DirectionalPoints`
and the slab point-in-M test, and ``Σ (F(left) − F(right)) · ∫ x dy`` gives each area.

This is the first, slow step towards a fast directional evaluator (issue 15): it agrees
with the GEOS reference (``tests/test_fast_directional.py``), but the curves number some
thousands per candidate (``benchmarks/probe_directional.py counts``), and noding and
testing them takes longer than the reference's overlays.  :class:`FastEvaluator` does not
use it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely

from geometry import Patrol, Sensing
from geometry.observations import ANGLE_TIE_RAD

from .boundary import FreeBoundary
from .directional import DISC_SIDES, DirectionalPoints, chord_circles, interval_distance

__all__ = ["directional_areas"]

# The reference's overlay grid (geometry.observations.overlay.GRID).
_GRID = 1e-9


def _segments_of_ring(ring: np.ndarray) -> np.ndarray:
    """(k, 2, 2) segments of a closed ring given by its k vertices."""
    return np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)


def _box(points: np.ndarray) -> np.ndarray:
    return np.concatenate([points.min(axis=0), points.max(axis=0)])


def _observation_curves(pts: DirectionalPoints) -> list[np.ndarray]:
    out = []
    for _, _, members in pts.fixed:
        for e in members:
            out.append(_segments_of_ring(np.array([e.a, e.a + e.e, e.a + e.e + e.w, e.a + e.w])))
    for _, apex, members in pts.turns:
        for s in members:
            out.append(_segments_of_ring(np.concatenate([apex[None, :], s.arc])))
    return out


def _wedge_curves(pts: DirectionalPoints, reach: float) -> list[np.ndarray]:
    """The rays of every double wedge a turn-fixed pair loses (the reference's triangles'
    sides through the apex)."""
    theta = pts.theta
    side = reach / math.cos(theta)
    out = []
    for _, apex, members in pts.turns:
        sweeps = np.array([[s.start, s.width] for s in members])
        for _, phi, _ in pts.fixed:
            gap = interval_distance(sweeps[:, 0], sweeps[:, 1], np.float64(phi)).min()
            if gap >= theta - ANGLE_TIE_RAD:
                continue
            ang = phi + np.array([-theta, theta, np.pi - theta, np.pi + theta])
            ends = apex[None, :] + side * np.stack([np.cos(ang), np.sin(ang)], axis=1)
            out.append(np.stack([np.broadcast_to(apex, ends.shape), ends], axis=1))
    return out


def _disc_curves(pts: DirectionalPoints) -> list[np.ndarray]:
    """Chords of the 256-gon discs of every turn-turn pair that needs the angle test,
    those whose box meets both turns' boxes."""
    step = 2.0 * np.pi / DISC_SIDES
    k = np.arange(DISC_SIDES + 1)
    unit = np.stack([np.cos(-k * step), np.sin(-k * step)], axis=1)
    boxes = [_box(np.concatenate([apex[None, :]] + [s.arc for s in m]))
             for _, apex, m in pts.turns]
    out = []
    tie = pts.theta - ANGLE_TIE_RAD
    for i, (_, v1, mi) in enumerate(pts.turns):
        for j in range(i + 1, len(pts.turns)):
            _, v2, mj = pts.turns[j]
            if math.hypot(*(v2 - v1)) <= 1e-9:
                continue
            lo = np.maximum(boxes[i][:2], boxes[j][:2])
            hi = np.minimum(boxes[i][2:], boxes[j][2:])
            if np.any(lo > hi):
                continue
            si = np.array([[s.start, s.width] for s in mi])[:, None, :]
            sj = np.array([[s.start, s.width] for s in mj])[None, :, :]
            gap = interval_distance(si[..., 0] - sj[..., 0] - sj[..., 1],
                                     si[..., 1] + sj[..., 1], np.float64(0.0)).min()
            if gap >= tie:
                continue
            c1, c2, radius = chord_circles(v1, v2, pts.theta)
            for c in (c1, c2):
                ring = c[None, :] + radius * unit
                seg = np.stack([ring[:-1], ring[1:]], axis=1)
                s_lo, s_hi = seg.min(axis=1), seg.max(axis=1)
                keep = np.all(s_lo <= hi, axis=1) & np.all(s_hi >= lo, axis=1)
                # A chord farther than the range (plus its half length) from either apex
                # lies outside that turn's sectors.
                mid = seg.mean(axis=1)
                reach = pts.range_m + 0.5 * radius * step
                for v in (v1, v2):
                    keep &= np.hypot(*(mid - v).T) <= reach
                out.append(seg[keep])
    return out


def directional_areas(patrols: Sequence[Patrol], sensing: Sensing, free: shapely.Geometry,
                      *, eps: float = 1e-8) -> dict[str, np.ndarray | float]:
    """'T_M' = |T ∩ M|, 'U_M' = |∪E ∩ M|, 'U' = |∪E| and 'E' = |E_r| (R,) of one swarm.

    Parameters
    ----------
    patrols
        One patrol per robot.
    sensing
        Directional sensing.
    free
        The free map M.
    eps
        How far off a piece's midpoint its two sides are tested, metres.

    Examples
    --------
    >>> from geometry.observations import coverage
    >>> sq, s = Patrol("sq", (0.0, 0.0), 0.2, 10.0), Sensing.default("directional")
    >>> got = directional_areas([sq], s, shapely.box(-50, -50, 50, 50))
    >>> bool(abs(got["E"][0] - coverage([sq], s).explicit[0].area) < 1e-6)
    True
    """
    pts = DirectionalPoints(patrols, sensing)
    boundary = FreeBoundary(free, 1e-9)
    curves = _observation_curves(pts) + _wedge_curves(pts, 1.05 * sensing.range_m)
    curves += _disc_curves(pts)
    curves.append(np.stack([boundary.a, boundary.b], axis=1))
    seg = np.concatenate(curves)
    seg = seg[np.hypot(*(seg[:, 1] - seg[:, 0]).T) > 0.0]
    noded = shapely.union_all(shapely.linestrings(seg), grid_size=_GRID)
    xy, part = shapely.get_coordinates(shapely.get_parts(noded), return_index=True)
    same = part[1:] == part[:-1]
    p0, p1 = xy[:-1][same], xy[1:][same]
    d = p1 - p0
    length = np.hypot(d[:, 0], d[:, 1])
    ok = length > 0.0
    p0, p1, d, length = p0[ok], p1[ok], d[ok], length[ok]
    mid = 0.5 * (p0 + p1)
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None] * eps
    left, right = mid + normal, mid - normal
    both = np.concatenate([left, right])
    in_t, in_e = pts(both[:, 0], both[:, 1])
    in_m = boundary.contains(both[:, 0], both[:, 1])
    integral = 0.5 * (p0[:, 0] + p1[:, 0]) * d[:, 1]         # ∫ x dy along the piece
    n = len(p0)

    def area(flag: np.ndarray) -> float:
        return float(np.sum((flag[:n].astype(np.int8) - flag[n:].astype(np.int8)) * integral))

    union = in_e.any(axis=0)
    return {"T_M": area(in_t & in_m), "U_M": area(union & in_m), "U": area(union),
            "E": np.array([area(e) for e in in_e])}
