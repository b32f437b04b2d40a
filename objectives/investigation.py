"""The investigation objective: how precisely a placement would fix an emitter believed to
lie near some points, for whole populations at once.

A second patrol is planned around an estimate (a credible region, or a fix with its
covariance) that is already known.  What it should maximise is not the share of the map it
triangulates but the precision of the next fix *there*.  So the estimate is summarised by
weighted points p_k, and each candidate placement by the bearing lines its observations
(:mod:`geometry.observations`: omni edges, directional edges and turns) would give through
each point, with a standard error that grows with the distance from the route.  The lines
through p add up to a Fisher information J(p) (a line of unit normal n and standard error σ
adds n nᵀ / σ²), and the point scores

    q(p) = 1 / (1 + tr J(p)⁻¹ / r0²)  =  det J / (det J + tr J / r0²),

about the chance that the fix lands within r0 of p: 0 with fewer than two independent
lines, near 1 with several well-crossed close ones.  The objective is

    f = −Σ_k w_k q(p_k) + η,

η the route penalty of :class:`~objectives.PatrolObjective` (walls, separation).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from geometry import Map, Patrol, Sensing
from geometry.errors import InputError, describe
from geometry.sensing import SHAPE_SIDES, antenna_offsets
from geometry.shapes import patrol_vertices

from .fast.boundary import FreeBoundary
from .fast.eta import RoutePenalty
from .objective import VARIABLES_PER_ROBOT, PatrolObjective, population_vertices

__all__ = ["InvestigationObjective", "InvestigationScore", "LineNoise", "line_information",
           "precision"]

#: Weights the inner :class:`PatrolObjective` needs to exist; only its decoder, bounds and
#: route penalty are used, never its f.
_UNUSED_WEIGHTS = (1.0, 1.0, 1.0, 1.0)


@dataclass(frozen=True)
class LineNoise:
    """The planner's model of a bearing line's standard error (metres, across the line).

    Attributes
    ----------
    position_m
        Error of the peak's position along a route at 1 m from it.
    angle_rad
        Error of a directional line's direction.
    end_m
        Distance from an edge's end, in units of the point's distance from the edge, below
        which the edge's profile is cut short and its peak less sure (the error grows as
        1 / share, the share floored at 0.1).

    Notes
    -----
    An omni edge's peak sits at the foot of the emitter on the edge; a free-space
    profile's curvature there falls as 1/d², and the readings within ±d of it carry the
    fix, so the foot's error grows as √d.  A directional line's error across the line is
    the peak's position error plus the direction's error times the distance.  These are a
    ranking model for planning, not the localizer's uncertainty.  The defaults are those of
    a log with a few dB of correlated shadowing rather than of clean free space: with
    clean-log errors (a few cm) two robots already saturate q, and the others would be
    left anywhere; with these, each further well-placed line still raises q.
    """

    position_m: float = 0.15
    angle_rad: float = math.radians(3.0)
    end_m: float = 1.0


def _add_fixed(J: np.ndarray, nx: np.ndarray, ny: np.ndarray, w: np.ndarray) -> None:
    """J (S, K, 3) += Σ_e w n nᵀ for lines whose normal (S, e) does not depend on the point;
    ``w`` (S, e, K) is 1/σ² where the line exists, else 0."""
    J[..., 0] += np.einsum("sek,se->sk", w, nx * nx)
    J[..., 1] += np.einsum("sek,se->sk", w, nx * ny)
    J[..., 2] += np.einsum("sek,se->sk", w, ny * ny)


def line_information(vertices: Sequence[np.ndarray], shapes: Sequence[str], sensing: Sensing,
                     points: np.ndarray, noise: LineNoise = LineNoise()) -> np.ndarray:
    """Fisher information of the lines a placement would give through each point.

    Parameters
    ----------
    vertices
        Per robot, (S, n, 2) route vertices of S candidates, clockwise
        (:func:`geometry.shapes.patrol_vertices`).
    shapes
        The robots' shape names (their antenna offsets).
    sensing
        Antenna kind and range S_R.
    points
        (K, 2) points.
    noise
        The line error model.

    Returns
    -------
    ndarray
        (S, K, 3): J_xx, J_xy, J_yy per candidate and point, m⁻².

    Examples
    --------
    A square of 4 m sides around the origin: the origin lies in all four omni strips,
    whose lines cross at right angles, so J is isotropic.

    >>> from geometry import Sensing
    >>> v = patrol_vertices(4, np.zeros((1, 2)), 0.0, 4.0)
    >>> J = line_information([v], ["sq"], Sensing.default("omni"), np.zeros((1, 2)))
    >>> bool(abs(J[0, 0, 0] - J[0, 0, 2]) < 1e-9 and abs(J[0, 0, 1]) < 1e-9)
    True
    """
    p = np.asarray(points, dtype=float)
    S = vertices[0].shape[0] if vertices else 0
    J = np.zeros((S, len(p), 3))
    sr = float(sensing.range_m)
    px, py = p[:, 0], p[:, 1]
    for verts, shape in zip(vertices, shapes):
        ax, ay = verts[..., 0], verts[..., 1]                 # (S, n)
        bx, by = np.roll(ax, -1, axis=1), np.roll(ay, -1, axis=1)
        length = np.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        rx = px[None, None] - ax[..., None]                   # (S, n, K)
        ry = py[None, None] - ay[..., None]
        L = length[..., None]
        if sensing.antenna == "omni":
            t = rx * ux[..., None] + ry * uy[..., None]
            d = np.abs(ux[..., None] * ry - uy[..., None] * rx)
            inside = (t > 0) & (t < L) & (d <= sr)
            w = np.where(inside, _edge_sigma(t, length, d, noise, directional=False) ** -2.0, 0.0)
            _add_fixed(J, ux, uy, w)
            continue
        turn = 2.0 * math.pi / SHAPE_SIDES[shape]
        # The turn at the edge's end: vector and distance from its apex b to each point.
        vx = px[None, None] - bx[..., None]
        vy = py[None, None] - by[..., None]
        dist = np.sqrt(vx * vx + vy * vy)
        near = (dist <= sr) & (dist > 0)
        turn_w = np.hypot(noise.position_m, np.maximum(dist, 0.5) * noise.angle_rad) ** -2.0
        inv = 1.0 / np.where(dist > 0, dist, 1.0)
        tnx, tny = -vy * inv, vx * inv                        # the turn line's normal
        cross_u = ux[..., None] * ry - uy[..., None] * rx      # u × r
        for psi in antenna_offsets(shape, "directional"):
            c, s_ = math.cos(psi), math.sin(psi)
            cx, cy = ux * c - uy * s_, ux * s_ + uy * c           # boresight, (S, n)
            den = (ux * cy - uy * cx)[..., None]
            r = cross_u / den
            t = (rx * cy[..., None] - ry * cx[..., None]) / den
            inside = (t >= 0) & (t <= L) & (r >= 0) & (r <= sr)
            w = np.where(inside, _edge_sigma(t, length, r, noise, directional=True) ** -2.0, 0.0)
            _add_fixed(J, -cy, cx, w)
            # The turn sweeps the boresight clockwise through ``turn``, from heading + ψ
            # to heading + ψ − turn; the sector is bounded by those two rays (turn < π).
            c0, s0 = math.cos(psi - turn), math.sin(psi - turn)
            d0x, d0y = ux * c0 - uy * s0, ux * s0 + uy * c0
            inside = (near & (d0x[..., None] * vy - d0y[..., None] * vx >= 0)
                      & (vx * cy[..., None] - vy * cx[..., None] >= 0))
            w = np.where(inside, turn_w, 0.0)
            J[..., 0] += (w * tnx * tnx).sum(axis=1)
            J[..., 1] += (w * tnx * tny).sum(axis=1)
            J[..., 2] += (w * tny * tny).sum(axis=1)
    return J


def _edge_sigma(t: np.ndarray, length: np.ndarray, d: np.ndarray, noise: LineNoise, *,
                directional: bool) -> np.ndarray:
    """σ of an edge's line at distance ``d`` whose peak sits ``t`` along an edge."""
    dd = np.maximum(d, 0.1)
    if directional:
        sigma = np.hypot(noise.position_m, dd * noise.angle_rad)
    else:
        sigma = noise.position_m * np.sqrt(1.0 + dd)
    margin = np.minimum(t, length[..., None] - t)
    share = np.clip(margin / (noise.end_m * np.maximum(dd, 1.0)), 0.1, 1.0)
    return sigma / share


def precision(J: np.ndarray, resolution_m: float) -> np.ndarray:
    """q = det J / (det J + tr J / r0²) per entry of ``J`` (..., 3); 0 where J is empty."""
    det = J[..., 0] * J[..., 2] - J[..., 1] ** 2
    trace = J[..., 0] + J[..., 2]
    den = det + trace / resolution_m ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.where(den > 0, np.maximum(det, 0.0) / np.where(den > 0, den, 1.0), 0.0)
    return q


@dataclass(frozen=True)
class InvestigationScore:
    """One candidate's score: ``f = −score + eta``.

    ``score`` is Σ w_k q(p_k) in [0, 1]; ``covered`` the weight of the points with a q of
    at least one half (the expected share fixed within about r0).
    """

    score: float
    covered: float
    eta: float
    f: float


@dataclass(frozen=True)
class InvestigationObjective:
    """f = −Σ_k w_k q(p_k) + η for a fixed map, swarm, sensing and estimate.

    Attributes
    ----------
    world, shapes, sensing, clearance, separation, clearance_rule
        As in :class:`~objectives.PatrolObjective`.
    points
        (K, 2) points summarising the estimate, map frame.
    weights
        (K,) their weights (normalised here to sum to 1).
    resolution_m
        r0 of the precision score.
    box
        (x0, y0, x1, y1): the box of the robots' centroids; None: the map's bounds.
    noise
        The line error model.

    Notes
    -----
    The decision vector, its decoder and its route penalty are those of the
    :class:`~objectives.PatrolObjective` of the same swarm; only the centroids' box may be
    smaller, since only placements near the estimate can see it.  The score is evaluated
    for whole populations in numpy (the vectorised contract: ``x`` of shape (D, S) gives
    S values), for both antennas.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
    >>> objective = InvestigationObjective(world, ("sq", "sq"), Sensing.default("omni"),
    ...                                    np.array([[20.0, 15.0]]), np.ones(1))
    >>> near = np.array([19.0, 15.0, 0.1, 4.0, 21.5, 14.0, 0.5, 4.0])
    >>> far = np.array([5.0, 5.0, 0.1, 4.0, 35.0, 25.0, 0.5, 4.0])
    >>> bool(objective(near) < objective(far) == 0.0)
    True
    """

    world: Map
    shapes: tuple[str, ...]
    sensing: Sensing
    points: np.ndarray
    weights: np.ndarray
    clearance: float = 0.5
    separation: float = 0.0
    clearance_rule: str = "exact"
    resolution_m: float = 0.5
    box: tuple[float, float, float, float] | None = None
    noise: LineNoise = LineNoise()
    _inner: PatrolObjective = field(init=False, repr=False)
    _penalty: RoutePenalty = field(init=False, repr=False)
    _bounds: tuple[tuple[float, float], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        w = np.asarray(self.weights, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0 or not np.all(np.isfinite(pts)):
            raise InputError("InvestigationObjective", "points", "a (K, 2) array of finite "
                             "map coordinates, K >= 1", f"shape {pts.shape}")
        if w.shape != (len(pts),) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise InputError("InvestigationObjective", "weights", f"{len(pts)} weights >= 0 "
                             "with a positive sum", describe(self.weights))
        if not (self.resolution_m > 0 and math.isfinite(self.resolution_m)):
            raise InputError("InvestigationObjective", "resolution_m", "a length > 0",
                             describe(self.resolution_m))
        object.__setattr__(self, "shapes", tuple(self.shapes))
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "weights", w / w.sum())
        inner = PatrolObjective(self.world, self.shapes, self.sensing, _UNUSED_WEIGHTS,
                                self.clearance, self.separation, self.clearance_rule)
        x0, y0, x1, y1 = self.world.bounds
        scale = max(x1 - x0, y1 - y0, self.sensing.range_m, 1.0)
        tol = 1e-9 * scale
        penalty = RoutePenalty(inner, [SHAPE_SIDES[s] for s in self.shapes],
                               FreeBoundary(self.world.free, tol), tol)
        rows = list(inner.bounds)
        if self.box is not None:
            bx0, by0, bx1, by1 = (float(v) for v in self.box)
            if not (bx0 < bx1 and by0 < by1):
                raise InputError("InvestigationObjective", "box", "(x0, y0, x1, y1) with "
                                 "x0 < x1 and y0 < y1", describe(self.box))
            for r in range(len(self.shapes)):
                q = VARIABLES_PER_ROBOT * r
                rows[q] = (max(rows[q][0], bx0), min(rows[q][1], bx1))
                rows[q + 1] = (max(rows[q + 1][0], by0), min(rows[q + 1][1], by1))
                if rows[q][0] >= rows[q][1] or rows[q + 1][0] >= rows[q + 1][1]:
                    raise InputError("InvestigationObjective", "box", "a box that meets the "
                                     "map's bounds", describe(self.box))
        object.__setattr__(self, "_inner", inner)
        object.__setattr__(self, "_penalty", penalty)
        object.__setattr__(self, "_bounds", tuple(rows))

    @property
    def dimension(self) -> int:
        return self._inner.dimension

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """Box bounds per variable, in the order of the decision vector."""
        return list(self._bounds)

    @property
    def patrol_objective(self) -> PatrolObjective:
        """The swarm's :class:`PatrolObjective` (its decoder and route rules)."""
        return self._inner

    def decode(self, x: Sequence[float] | np.ndarray) -> list[Patrol]:
        """Patrols of one decision vector."""
        return self._inner.decode(x)

    def encode(self, patrols: Sequence[Patrol]) -> np.ndarray:
        """Decision vector of patrols."""
        return self._inner.encode(patrols)

    def _population(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per candidate of ``x`` (D, S): q at every point (S, K), η (S,), f (S,)."""
        verts = population_vertices([SHAPE_SIDES[s] for s in self.shapes], x)
        q = precision(line_information(verts, self.shapes, self.sensing, self.points,
                                       self.noise), self.resolution_m)
        eta = self._penalty(x, verts)
        return q, eta, eta - q @ self.weights

    def scores(self, x: Sequence[float] | np.ndarray) -> list[InvestigationScore]:
        """The score of each candidate of ``x`` ((D,) or (D, S))."""
        x = self._check(x)
        q, eta, f = self._population(x)
        covered = (q >= 0.5).astype(float) @ self.weights
        return [InvestigationScore(float(s), float(c), float(e), float(v))
                for s, c, e, v in zip(q @ self.weights, covered, eta, f)]

    def _check(self, x: Sequence[float] | np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            x = x[:, None]
        if x.ndim != 2 or x.shape[0] != self.dimension:
            raise InputError("InvestigationObjective", "x",
                             f"shape ({self.dimension},) or ({self.dimension}, S)",
                             f"shape {np.shape(x)}")
        return x

    def __call__(self, x: Sequence[float] | np.ndarray) -> float | np.ndarray:
        """f of one vector (D,) -> float, or of a population (D, S) -> (S,)."""
        single = np.ndim(x) == 1
        f = self._population(self._check(x))[2]
        return float(f[0]) if single else f
