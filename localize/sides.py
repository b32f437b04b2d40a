"""The side of each range line: an omni edge fit tells how far the emitter is from the
edge but not on which side, and the other lines decide."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import Point

from .huber import huber_cost
from .lines import BearingLine, HalfPlane
from .ols import line_rows, well_posed

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["MAX_SIDE_SEARCH", "SIDE_MARGIN", "choose_sides"]

#: Most ambiguous range lines whose sides are searched jointly (2**this combinations).
MAX_SIDE_SEARCH = 10
#: Smallest Huber-cost margin by which one side must beat the other to be chosen.
SIDE_MARGIN = 1.0


def choose_sides(lines: Sequence[BearingLine], world: Map | BaseGeometry | None = None, *,
                 huber_k: float = 1.5, halfplanes: Sequence[HalfPlane] = ()
                 ) -> list[BearingLine]:
    """Resolve the side of each range line (a line with a ``mirror`` anchor).

    An omni edge tells how far the emitter is from the edge, not on which side, so its
    range line comes with two anchors.  Every combination of sides (up to
    :data:`MAX_SIDE_SEARCH` range lines; the rest by their own best side) is scored by
    the Huber cost of the weighted least-squares point of all lines, plus the Huber cost
    of the slack of that point beyond each half-plane (:class:`localize.HalfPlane`, in
    its ``sigma_m``), a side whose anchor lies more than 3 σ outside the map, or more
    than 3 of the half-plane's ``sigma_m`` outside a half-plane, being ruled out.  The best combination is kept
    for every range line whose side it decides by at least :data:`SIDE_MARGIN` over the
    best combination with that line flipped; a range line the other lines cannot place
    on one side is dropped.

    Returns
    -------
    list of BearingLine
        The lines, range lines re-anchored on their chosen side (``mirror`` None) or
        removed; other lines unchanged and in their order.
    """
    lines = list(lines)
    amb = [i for i, ln in enumerate(lines) if getattr(ln, "mirror", None) is not None]
    if not amb:
        return lines
    ambiguous = set(amb)
    a, b_near = line_rows(lines)
    mirrored = [lines[i] for i in amb]
    _, b_far = line_rows([_reanchor(ln, ln.mirror) for ln in mirrored])
    w = np.array([float(ln.weight) for ln in lines])
    sw = np.sqrt(w)
    normal = a.T @ (w[:, None] * a)
    if not well_posed(normal):
        return [ln for i, ln in enumerate(lines) if i not in ambiguous]
    allowed = np.ones((len(amb), 2), dtype=bool)  # [near, far]
    free = None if world is None else getattr(world, "free", world)
    for j, ln in enumerate(mirrored):
        for side, pt in enumerate((ln.point, ln.mirror)):
            if free is not None and free.distance(Point(*pt)) > 3.0 * float(ln.sigma_m):
                allowed[j, side] = False
            if any(hp.slack(pt) > 3.0 * float(hp.sigma_m) for hp in halfplanes):
                allowed[j, side] = False
    k = min(len(amb), MAX_SIDE_SEARCH)
    combos = (np.arange(1 << k)[:, None] >> np.arange(k)[None, :]) & 1  # 1 = far side
    combos = np.concatenate([combos, np.zeros((combos.shape[0], len(amb) - k), int)], 1)
    b = np.broadcast_to(b_near, (combos.shape[0], len(lines))).copy()
    amb_idx = np.array(amb)
    b[:, amb_idx] = np.where(combos == 1, b_far[None, :], b_near[amb_idx][None, :])
    p = np.linalg.solve(normal, ((b * w[None, :]) @ a).T).T  # (C, 2)
    cost = huber_cost(sw[None, :] * (p @ a.T - b), huber_k)
    if halfplanes:
        nrm = np.array([[float(h.normal[0]), float(h.normal[1])] for h in halfplanes])
        sig = np.array([float(h.sigma_m) for h in halfplanes])
        off = np.array([float(h.offset) for h in halfplanes])
        cost = cost + huber_cost(np.maximum(off[None, :] - p @ nrm.T, 0.0) / sig, huber_k)
    ok = allowed[np.arange(len(amb))[None, :], combos].all(axis=1)
    cost = np.where(ok, cost, np.inf)
    if not np.isfinite(cost).any():
        return [ln for i, ln in enumerate(lines) if i not in ambiguous]
    best = int(np.argmin(cost))
    keep: dict[int, BearingLine] = {}
    for j, i in enumerate(amb):
        side = int(combos[best, j])
        if j < k:
            flipped = combos[:, j] != side
            rival = float(np.min(cost[flipped])) if flipped.any() else math.inf
            if not rival - cost[best] >= SIDE_MARGIN:
                continue
        elif not allowed[j, side]:
            continue
        ln = mirrored[j]
        keep[i] = _reanchor(ln, ln.mirror if side == 1 else ln.point)
    return [keep.get(i, ln) for i, ln in enumerate(lines)
            if i not in ambiguous or i in keep]


def _reanchor(line: BearingLine, point: tuple[float, float]) -> BearingLine:
    return replace(line, point=(float(point[0]), float(point[1])), mirror=None)
