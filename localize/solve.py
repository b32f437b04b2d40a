"""The emitter position from bearing lines: the paper's least squares, and a robust,
weighted, map-constrained estimate with its uncertainty.

Each line ``i`` (point ``(x0, y0)``, direction ``φ``) gives the row ``a_i = [−sin φ, cos φ]``
and ``b_i = −x0·sin φ + y0·cos φ`` (the paper's Eq. "lse"): ``a_i·p − b_i`` is the signed
perpendicular distance, in metres, from a position ``p`` to the line.

:func:`paper_solve`
    Ordinary least squares ``p = (AᵀA)⁻¹Aᵀb``; None with fewer than two lines or when
    ``AᵀA`` is singular (all lines parallel).

:class:`RobustSolver`
    One cvxpy problem, compiled once (DPP) for up to ``max_lines`` lines and solved with
    CLARABEL::

        minimise    Σ_i huber(√w_i·(a_i·p − b_i), k)
        subject to  H·p ≤ h                      (the map constraint)

    The residuals are scaled by the square root of each line's weight ``w_i = 1/σ_i²``, so
    the Huber threshold ``k`` (default 1.5) is in standard deviations of each line: line
    ``i`` leaves the quadratic regime at ``k·σ_i`` metres (``k`` metres for the paper's
    weight-1 lines).  ``cvxpy.huber(x, M)`` is ``x²`` for ``|x| ≤ M`` and ``2M|x| − M²``
    beyond.  Unused rows are zero (weight 0).  Coordinates are centred on the mean line
    point before solving (better conditioning; the answer is the same).

    Why the threshold is in σ units rather than one metre value for all lines:
    ``cvxpy.huber`` takes one scalar threshold, so a metre threshold ``M`` on residuals
    scaled by ``√w_i`` would need the per-line threshold ``M·√w_i`` (not expressible), or
    the weights outside the atom (``w_i·huber(r_i, M)``, not DPP with parameter weights).
    Thresholds in σ units are also the usual M-estimator choice: a line with σ = 5 cm and
    one with σ = 3 m are down-weighted when they disagree by the same number of their own
    standard deviations.

    Each solve runs with ``warm_start=False``: the result does not depend on what the
    solver object solved before (a reused solver gives the bits of a fresh one).  Measured
    on this machine: compiling the problem ≈ 15 ms once; a solve of 20 lines, including
    the re-solves below, 2.0 ms median.

    The map constraint in the compiled problem is the **convex hull of the free space** as
    linear inequalities; the free space M may be non-convex (and have obstacles), and the
    hull is the tightest convex set that holds all of M and keeps the problem a small QP.
    With ``constraint="map"`` (default) the estimate is then kept inside M itself: when the
    hull solution falls outside M, the same problem is solved over each triangle of a
    constrained Delaunay triangulation of M (3 half-planes each; cached per map) and the
    triangle optimum with the lowest objective is taken, which is the exact optimum over
    M (a union of convex pieces); with more than ``max_pieces`` triangles (large raster
    maps) the nearest point of M is taken instead.  ``constraint="hull"`` stops at the
    hull, and ``"box"`` uses the bounding box; with those, whether the estimate is in M is
    only tested (``success``).  A hull with more than ``max_facets`` edges is replaced by
    the hull of a buffered, simplified copy (still containing M), and by the box if that
    does not get small enough.

    After the first solve the solver (1) re-weights lines with an angular uncertainty
    (turn lines, :attr:`localize.peaks.BearingLine.sigma_rad` > 0) with their distance to
    the estimate, ``σ_i² = sigma_m² + (r_i·sigma_rad)²``, and re-solves
    (``reweight_passes`` times); (2) drops gross outliers, lines with ``|z_i| >
    reject_k·max(1, s)`` where ``z_i = √w_i·r_i`` and ``s = 1.4826·median|z|`` is a robust
    scale, when at least two non-parallel lines remain, and re-solves once.  The Huber loss
    bounds an outlier's pull but does not remove it (however far off, a line moves the
    estimate by about ``k·√w_o/(½·Σw)`` metres for lines spread in direction: 0.4 m for
    one outlier among eight weight-1 lines); the rejection step removes it.

Range lines and the independence angle
    Lines of ``kind == "range"`` (:mod:`localize.peaks`) enter the rows like any line but
    do not count as bearing lines (``lines_used`` and the paper's "two lines" count only
    bearings).  One whose side of its edge is open (a ``mirror`` anchor) is resolved first
    by :func:`choose_sides`.  A fix also needs two of its lines (bearings or ranges) to
    differ in direction by ``min_angle_deg`` (5°): nearly parallel lines cross wherever
    the noise puts them, and on the protocol trials such crossings were the largest
    errors (27 m for two lines 0.2 m from the truth).  5° rather than DESIGN.md's θmin of
    15° because the check cost the directional hexagon scenario 4 points of success at
    15° and 2 at 5° and 10° (50 trials); a range line usually supplies the missing
    direction.

Covariance (:class:`Estimate`)
    From the weighted normal equations at the solution, over the ``m`` lines used,
    ``C = (AᵀWA)⁻¹`` scaled as below, where ``h`` is Huber's robust analogue of the reduced
    chi-square (Huber 1981, §7.6) for the standardized residuals ``z_i = √w_i·r_i``:
    ``h = K²·[Σψ(z_i)²/(m − 2)] / [mean ψ'(z_i)]²``, ψ the Huber score (z clipped at ±k),
    ``K = 1 + (2/m)·Var(ψ')/mean(ψ')²``.  For the plain least-squares case (k → ∞) ``h`` is
    exactly the reduced chi-square ``Σ w_i r_i²/(m − 2)``; with Huber it also covers the
    lines in the linear regime (whose plain chi-square would be misleading) and includes
    the estimator's efficiency loss.  When the lines scatter more than their weights
    claim (``h ≥ 1``) the covariance follows the scatter, ``C = (AᵀWA)⁻¹·h``; when they
    agree better, ``h`` is pooled with the claim ``h = 1`` worth ``SCALE_PRIOR_DOF`` (4)
    residuals, ``C = (AᵀWA)⁻¹·(4 + (m − 2)·h)/(4 + m − 2)``: a few lines agreeing by
    chance do not shrink the ellipse much, many do.  (Never shrinking, the earlier rule,
    made the 95 % ellipses hold the truth in up to 100 % of the protocol's fixes; pooling
    both ways made 15 lines scattering 3× their claim hold it in only 82 %.)  With two
    lines (no residual degrees of freedom) ``C = (AᵀWA)⁻¹``.
    The 95 % error ellipse has semi-axes ``√(5.991·λ)`` for the eigenvalues λ of C
    (5.991 = the 95 % quantile of χ²(2)) and ``angle_deg`` the direction of the major axis
    from +x, in (−90, 90].  CEP50 (radius of the circle about the estimate holding the
    truth with probability 1/2) is exact for the Gaussian: with σ₁ ≥ σ₂ the axis standard
    deviations, ``P(R ≤ r) = 1 − E_θ[exp(−r²/(2(σ₁²cos²θ + σ₂²sin²θ)))]`` for θ uniform
    (polar coordinates of the standard normal), integrated by the midpoint rule (128 nodes,
    spectrally accurate for this smooth periodic integrand) and solved for 1/2 by Brent's
    method.

Success follows the paper: at least two (non-parallel) lines used and the estimate inside
the map, ``world.free`` covering the point (within 1e-6 m, the solver's tolerance, so that
a point the constraint put on the boundary counts); without a map, two lines suffice.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import shapely
import shapely.ops
from scipy.optimize import brentq
from shapely.geometry import Point, Polygon

from geometry.observations import angular_spread

__all__ = [
    "CHI2_2_95",
    "Estimate",
    "RobustSolver",
    "cep50",
    "ellipse95",
    "line_rows",
    "paper_estimate",
    "paper_solve",
    "choose_sides",
]

#: 95 % quantile of the chi-square law with 2 degrees of freedom, ``−2·ln(0.05)``.
CHI2_2_95 = -2.0 * math.log(0.05)

_INSIDE_TOL_M = 1e-6
_RANK_TOL = 1e-10  # smallest/largest eigenvalue of the normal matrix


# --------------------------------------------------------------------------- helpers


def line_rows(lines: Sequence[Any], origin: tuple[float, float] = (0.0, 0.0)
              ) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares rows of lines: ``A`` (m, 2) with rows ``[−sin φ, cos φ]`` and ``b``
    (m,) ``= a_i·(point_i − origin)``."""
    if not lines:
        return np.empty((0, 2)), np.empty(0)
    phi = np.array([float(ln.direction) for ln in lines])
    pts = np.array([[float(ln.point[0]), float(ln.point[1])] for ln in lines])
    a = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    b = np.einsum("ij,ij->i", a, pts - np.asarray(origin, dtype=float))
    return a, b


def _well_posed(normal: np.ndarray) -> bool:
    ev = np.linalg.eigvalsh(normal)
    return bool(np.all(np.isfinite(ev)) and ev[-1] > 0 and ev[0] > _RANK_TOL * ev[-1])


def ellipse95(cov: np.ndarray) -> dict[str, float]:
    """The 95 % error ellipse of a 2×2 covariance: ``{"a_m", "b_m", "angle_deg"}``
    (semi-major, semi-minor axis in metres; major-axis direction from +x in (−90, 90])."""
    c = 0.5 * (np.asarray(cov, dtype=float) + np.asarray(cov, dtype=float).T)
    ev, vec = np.linalg.eigh(c)
    ev = np.maximum(ev, 0.0)
    v = vec[:, 1]
    ang = math.degrees(math.atan2(v[1], v[0]))
    if ang <= -90.0:
        ang += 180.0
    elif ang > 90.0:
        ang -= 180.0
    return {"a_m": float(math.sqrt(CHI2_2_95 * ev[1])),
            "b_m": float(math.sqrt(CHI2_2_95 * ev[0])), "angle_deg": float(ang)}


_CEP_NODES = (np.arange(128) + 0.5) * (0.5 * math.pi / 128)


def cep50(cov: np.ndarray) -> float:
    """Exact circular error probable (50 %) of a zero-mean bivariate Gaussian, metres."""
    c = 0.5 * (np.asarray(cov, dtype=float) + np.asarray(cov, dtype=float).T)
    ev = np.maximum(np.linalg.eigvalsh(c), 0.0)
    s1 = math.sqrt(ev[1])
    if s1 == 0.0:
        return 0.0
    g = ev[1] * np.cos(_CEP_NODES) ** 2 + ev[0] * np.sin(_CEP_NODES) ** 2
    g = np.maximum(g, 1e-300)

    def f(r: float) -> float:
        return 0.5 - float(np.mean(np.exp(-r * r / (2.0 * g))))

    # CEP50 lies between 0.6745·σ₁ (σ₂ = 0) and 1.1774·σ₁ (σ₂ = σ₁).
    return float(brentq(f, 0.6744 * s1, 1.1775 * s1, xtol=1e-12 * s1, rtol=1e-12))


@dataclass(frozen=True, eq=False)
class Estimate:
    """A position estimate from one log.

    Attributes
    ----------
    success
        The paper's success: at least two lines and the estimate inside the map.
    x, y
        The estimate, metres (None when no point could be formed).
    lines_used
        Bearing lines that entered the final solve (after outlier rejection); range lines
        (:mod:`localize.peaks`) are not counted, as they are not bearings.
    covariance
        (2, 2) covariance of ``(x, y)``, m², or None.
    ellipse95
        ``{"a_m", "b_m", "angle_deg"}`` 95 % error ellipse, or None.
    cep50_m
        Circular error probable (50 %), metres, or None.
    reason
        ``"ok"`` or why the estimate is not a success.
    """

    success: bool
    x: float | None
    y: float | None
    lines_used: int
    covariance: np.ndarray | None = field(default=None)
    ellipse95: dict[str, float] | None = None
    cep50_m: float | None = None
    reason: str = ""

    def to_json_dict(self, log_name: str) -> dict[str, Any]:
        """The DESIGN.md estimate object, plus ``cep50_m`` and ``reason``; plain Python
        values, ready for ``json.dumps``."""
        cov = None if self.covariance is None else [[float(v) for v in row]
                                                    for row in np.asarray(self.covariance)]
        return {
            "log": str(log_name),
            "success": bool(self.success),
            "x": None if self.x is None else float(self.x),
            "y": None if self.y is None else float(self.y),
            "lines_used": int(self.lines_used),
            "covariance": cov,
            "error_ellipse_95": None if self.ellipse95 is None else dict(self.ellipse95),
            "cep50_m": None if self.cep50_m is None else float(self.cep50_m),
            "reason": str(self.reason),
        }


def _inside(world: Any, x: float, y: float) -> bool:
    if world is None:
        return True
    free = getattr(world, "free", world)
    pt = Point(x, y)
    return bool(free.covers(pt) or free.distance(pt) <= _INSIDE_TOL_M)


def _uncertainty(cov: np.ndarray | None) -> tuple[dict[str, float] | None, float | None]:
    if cov is None or not np.all(np.isfinite(cov)):
        return None, None
    return ellipse95(cov), cep50(cov)


def _verdict(world: Any, x: float, y: float, used: int) -> tuple[bool, str]:
    if used < 2:
        return False, f"{used} line(s) used; at least 2 needed"
    if not _inside(world, x, y):
        return False, "estimate outside the map"
    return True, "ok"


# --------------------------------------------------------------------------- paper


def paper_solve(lines: Sequence[Any]) -> tuple[float, float] | None:
    """The paper's least-squares intersection ``p = (AᵀA)⁻¹Aᵀb``.

    Parameters
    ----------
    lines
        Bearing lines (anything with ``point`` and ``direction``); weights are ignored.

    Returns
    -------
    (x, y) or None
        None with fewer than two lines or when the lines are all parallel (``AᵀA``
        singular: smallest eigenvalue below 1e-10 of the largest).
    """
    lines = list(lines)
    if len(lines) < 2:
        return None
    a, b = line_rows(lines)
    n = a.T @ a
    if not _well_posed(n):
        return None
    p = np.linalg.solve(n, a.T @ b)
    return float(p[0]), float(p[1])


def paper_estimate(lines: Sequence[Any], world: Any = None) -> Estimate:
    """:func:`paper_solve` as an :class:`Estimate`: success as the paper defines it.  The
    covariance is the OLS one, ``s²(AᵀA)⁻¹`` with ``s² = Σr²/(m − 2)``, for m > 2 lines
    (None for two)."""
    lines = list(lines)
    m = len(lines)
    if m < 2:
        return Estimate(False, None, None, m, reason=f"{m} line(s); at least 2 needed")
    p = paper_solve(lines)
    if p is None:
        return Estimate(False, None, None, m, reason="lines are parallel")
    cov = None
    if m > 2:
        a, b = line_rows(lines)
        r = a @ np.asarray(p) - b
        cov = float(r @ r) / (m - 2) * np.linalg.inv(a.T @ a)
    ell, cep = _uncertainty(cov)
    ok, why = _verdict(world, p[0], p[1], m)
    return Estimate(ok, p[0], p[1], m, cov, ell, cep, why)


# --------------------------------------------------------------------------- robust


def _map_halfplanes(world: Any, mode: str, max_facets: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals H (K, 2) and offsets h (K,) with ``H·p ≤ h`` the hull (or box) of M."""
    free = getattr(world, "free", world)
    xmin, ymin, xmax, ymax = (float(v) for v in free.bounds)
    box = (np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]]),
           np.array([-xmin, xmax, -ymin, ymax]))
    if mode == "box":
        return box
    hull = free.convex_hull
    if not isinstance(hull, Polygon) or hull.is_empty or hull.area <= 0:
        return box
    size = max(xmax - xmin, ymax - ymin)
    tol = 1e-3 * size
    while len(hull.exterior.coords) - 1 > max_facets and tol < 0.2 * size:
        hull = hull.buffer(tol, join_style="mitre").simplify(tol).convex_hull
        tol *= 2.0
    ring = np.asarray(hull.exterior.coords)[:-1]
    if ring.shape[0] > max_facets or ring.shape[0] < 3:
        return box
    # Counter-clockwise ring (shapely hulls are): the outward normal of edge p→q is
    # (dy, −dx).
    if Polygon(ring).exterior.is_ccw is False:
        ring = ring[::-1]
    q = np.roll(ring, -1, axis=0)
    d = q - ring
    nrm = np.stack([d[:, 1], -d[:, 0]], axis=-1)
    length = np.hypot(nrm[:, 0], nrm[:, 1])
    keep = length > 1e-12
    nrm = nrm[keep] / length[keep, None]
    return nrm, np.einsum("ij,ij->i", nrm, ring[keep])


def _triangles(world: Any, max_pieces: int) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """Half-planes of the triangles of a constrained Delaunay triangulation of M (None when
    there are more than ``max_pieces``)."""
    free = getattr(world, "free", world)
    tris = [g for g in shapely.get_parts(shapely.constrained_delaunay_triangles(free))
            if g.area > 0]
    if not tris or len(tris) > max_pieces:
        return None
    return [_map_halfplanes(tri, "hull", 3) for tri in tris]


def _huber_scale(z: np.ndarray, k: float) -> float:
    """Huber's (1981, §7.6) variance factor of the M-estimate for standardized residuals
    ``z`` (p = 2 parameters): ``K²·[Σψ(z)²/(m − 2)] / [mean ψ'(z)]²``,
    ``K = 1 + (2/m)·Var(ψ')/mean(ψ')²``; 1.0 with no residual degrees of freedom.  With
    Gaussian residuals of unit variance it is about 1.05–1.15 (the Huber loss's efficiency
    loss); with residuals c times their claimed σ it grows like c²."""
    m = z.size
    if m <= 2:
        return 1.0
    psi = np.clip(z, -k, k)
    dpsi = (np.abs(z) <= k).astype(float)
    mu = max(float(dpsi.mean()), 1.0 / m)
    kk = 1.0 + (2.0 / m) * float(dpsi.var()) / mu**2
    return kk * kk * float(np.sum(psi * psi)) / (m - 2) / mu**2


def _huber_cost(z: np.ndarray, k: float) -> np.ndarray:
    """Σ huber(z, k) over the last axis, in cvxpy's scaling (z² inside, 2k|z| − k² beyond)."""
    a = np.abs(z)
    return np.sum(np.where(a <= k, a * a, 2.0 * k * a - k * k), axis=-1)


#: Most ambiguous range lines whose sides are searched jointly (2**this combinations).
MAX_SIDE_SEARCH = 10
#: Smallest Huber-cost margin by which one side must beat the other to be chosen.
SIDE_MARGIN = 1.0


def choose_sides(lines: Sequence[Any], world: Any = None, *, huber_k: float = 1.5
                 ) -> list[Any]:
    """Resolve the side of each range line (a line with a ``mirror`` anchor).

    An omni edge tells how far the emitter is from the edge, not on which side, so its
    range line comes with two anchors.  Every combination of sides (up to
    :data:`MAX_SIDE_SEARCH` range lines; the rest by their own best side) is scored by
    the Huber cost of the weighted least-squares point of all lines, a side whose anchor
    lies more than 3 σ outside the map being ruled out.  The best combination is kept
    for every range line whose side it decides by at least :data:`SIDE_MARGIN` over the
    best combination with that line flipped; a range line the other lines cannot place
    on one side is dropped.

    Returns
    -------
    list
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
    if not _well_posed(normal):
        return [ln for i, ln in enumerate(lines) if i not in ambiguous]
    allowed = np.ones((len(amb), 2), dtype=bool)  # [near, far]
    if world is not None:
        free = getattr(world, "free", world)
        for j, ln in enumerate(mirrored):
            for side, pt in enumerate((ln.point, ln.mirror)):
                if free.distance(Point(*pt)) > 3.0 * float(ln.sigma_m):
                    allowed[j, side] = False
    k = min(len(amb), MAX_SIDE_SEARCH)
    combos = (np.arange(1 << k)[:, None] >> np.arange(k)[None, :]) & 1  # 1 = far side
    combos = np.concatenate([combos, np.zeros((combos.shape[0], len(amb) - k), int)], 1)
    b = np.broadcast_to(b_near, (combos.shape[0], len(lines))).copy()
    amb_idx = np.array(amb)
    b[:, amb_idx] = np.where(combos == 1, b_far[None, :], b_near[amb_idx][None, :])
    p = np.linalg.solve(normal, ((b * w[None, :]) @ a).T).T  # (C, 2)
    cost = _huber_cost(sw[None, :] * (p @ a.T - b), huber_k)
    ok = allowed[np.arange(len(amb))[None, :], combos].all(axis=1)
    cost = np.where(ok, cost, np.inf)
    if not np.isfinite(cost).any():
        return [ln for i, ln in enumerate(lines) if i not in ambiguous]
    best = int(np.argmin(cost))
    keep: dict[int, Any] = {}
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


def _reanchor(line: Any, point: tuple[float, float]) -> Any:
    return replace(line, point=(float(point[0]), float(point[1])), mirror=None)


#: Pseudo degrees of freedom of the prior that the lines' claimed σ are right.
SCALE_PRIOR_DOF = 4.0


def _scale_factor(z: np.ndarray, k: float) -> float:
    """The covariance scale from Huber's variance factor ``h`` of the residuals: ``h``
    itself when the lines scatter more than they claim (``h ≥ 1``); when they agree
    better (``h < 1``), ``h`` pooled with the claim ``h = 1`` worth
    :data:`SCALE_PRIOR_DOF` residuals, ``(ν₀ + (m − 2)·h)/(ν₀ + m − 2)``."""
    dof = max(int(z.size) - 2, 0)
    if dof == 0:
        return 1.0
    h = _huber_scale(z, k)
    if h >= 1.0:
        return h
    return (SCALE_PRIOR_DOF + dof * h) / (SCALE_PRIOR_DOF + dof)


class RobustSolver:
    """Robust weighted least squares of bearing lines, one compiled cvxpy problem.

    Parameters
    ----------
    max_lines
        Lines the compiled problem holds; a call with more lines recompiles with the
        next power of two (kept for later calls).
    huber_k
        Huber threshold in standard deviations of each line (see the module notes).
    reject_k
        Outlier cut, in robust standard deviations; ``inf`` disables the rejection step.
    reweight_passes
        Re-solves that re-weight angular (turn) lines with their distance to the
        estimate; 0 disables.
    constraint
        ``"map"`` (default: inside the free space itself, via its hull and, when needed,
        its triangles), ``"hull"`` (its convex hull) or ``"box"`` (its bounding box); the
        map is passed to :meth:`solve`.
    max_facets
        Largest number of hull edges the problem holds.
    max_pieces
        Largest triangulation searched by ``constraint="map"``.
    min_angle_deg
        Two of the lines must differ in direction by at least this much for a fix (5° by
        default; see the module notes): nearly parallel lines meet far from where either
        was measured, wherever noise puts the crossing.  0 disables.

    Notes
    -----
    The cvxpy parameters are filled per call, so re-solving costs only the parameter
    mapping and the CLARABEL solve (see the module notes for the problem).
    """

    def __init__(self, max_lines: int = 32, *, huber_k: float = 1.5, reject_k: float = 4.0,
                 reweight_passes: int = 1, constraint: str = "map",
                 max_facets: int = 32, max_pieces: int = 256,
                 min_angle_deg: float = 5.0) -> None:
        if constraint not in ("map", "hull", "box"):
            raise ValueError(f"constraint must be 'map', 'hull' or 'box', got {constraint!r}")
        if not (huber_k > 0 and math.isfinite(huber_k)):
            raise ValueError(f"huber_k must be a finite number > 0, got {huber_k!r}")
        if not reject_k > 0:
            raise ValueError(f"reject_k must be > 0, got {reject_k!r}")
        if not (0.0 <= min_angle_deg < 90.0):
            raise ValueError(f"min_angle_deg must be in [0, 90), got {min_angle_deg!r}")
        self.min_angle = math.radians(float(min_angle_deg))
        self.huber_k = float(huber_k)
        self.reject_k = float(reject_k)
        self.reweight_passes = int(reweight_passes)
        self.constraint = constraint
        self.max_facets = max(4, int(max_facets))
        self.max_pieces = int(max_pieces)
        self._halfplanes: dict[int, tuple[Any, np.ndarray, np.ndarray]] = {}
        self._pieces: dict[int, tuple[Any, list[tuple[np.ndarray, np.ndarray]] | None]] = {}
        self._build(max(2, int(max_lines)))

    # ---------------------------------------------------------------- problem

    def _build(self, n: int) -> None:
        import cvxpy as cp

        self.max_lines = n
        self._p = cp.Variable(2)
        self._a = cp.Parameter((n, 2))
        self._b = cp.Parameter(n)
        self._h_mat = cp.Parameter((self.max_facets, 2))
        self._h_vec = cp.Parameter(self.max_facets)
        objective = cp.Minimize(cp.sum(cp.huber(self._a @ self._p - self._b, self.huber_k)))
        self._problem = cp.Problem(objective, [self._h_mat @ self._p <= self._h_vec])
        if not self._problem.is_dcp(dpp=True):  # pragma: no cover - a construction bug
            raise RuntimeError("the robust problem is not DPP")
        self._cp = cp

    def _constraint_rows(self, world: Any, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        hm = np.zeros((self.max_facets, 2))
        hv = np.ones(self.max_facets)
        if world is None:
            return hm, hv
        key = id(world)
        cached = self._halfplanes.get(key)
        if cached is None or cached[0] is not world:
            mode = "box" if self.constraint == "box" else "hull"
            nrm, off = _map_halfplanes(world, mode, self.max_facets)
            cached = (world, nrm, off)
            if len(self._halfplanes) > 64:
                self._halfplanes.clear()
            self._halfplanes[key] = cached
        _, nrm, off = cached
        k = nrm.shape[0]
        hm[:k] = nrm
        hv[:k] = off - nrm @ origin
        return hm, hv

    def _solve_once(self, a: np.ndarray, b: np.ndarray, w: np.ndarray,
                    hm: np.ndarray, hv: np.ndarray) -> np.ndarray | None:
        m = a.shape[0]
        sw = np.sqrt(w)
        am = np.zeros((self.max_lines, 2))
        bm = np.zeros(self.max_lines)
        am[:m] = a * sw[:, None]
        bm[:m] = b * sw
        self._a.value = am
        self._b.value = bm
        self._h_mat.value = hm
        self._h_vec.value = hv
        try:
            self._problem.solve(solver=self._cp.CLARABEL, warm_start=False)
        except self._cp.error.SolverError:
            return None
        if self._problem.status not in ("optimal", "optimal_inaccurate") or self._p.value is None:
            return None
        return np.asarray(self._p.value, dtype=float).copy()

    # ---------------------------------------------------------------- solve

    def solve(self, lines: Sequence[Any], world: Any = None) -> Estimate:
        """Estimate the emitter position from ``lines``.

        Parameters
        ----------
        lines
            Bearing lines (:class:`localize.peaks.BearingLine` or anything with ``point``,
            ``direction``, ``weight`` and optionally ``sigma_m`` and ``sigma_rad``).
            Lines with a weight that is not a finite number > 0 are ignored.
        world
            The map (:class:`geometry.Map`, or any shapely polygon as the free space), or
            None for no constraint and no inside test.

        Returns
        -------
        Estimate
            Never raises for a valid input: fewer than two lines, parallel lines or a
            solver failure give ``success=False`` with a reason.
        """
        lines = [ln for ln in lines
                 if math.isfinite(float(ln.weight)) and float(ln.weight) > 0.0]
        if any(getattr(ln, "mirror", None) is not None for ln in lines):
            lines = choose_sides(lines, world, huber_k=self.huber_k)
        ranged = np.array([getattr(ln, "kind", "") == "range" for ln in lines], dtype=bool)
        m = len(lines)
        bearings = m - int(ranged.sum())
        if bearings < 2:
            return Estimate(False, None, None, bearings,
                            reason=f"{bearings} line(s); at least 2 needed")
        if m > self.max_lines:
            self._build(1 << (m - 1).bit_length())
        origin = np.mean([[float(ln.point[0]), float(ln.point[1])] for ln in lines], axis=0)
        a, b = line_rows(lines, tuple(origin))
        w = np.array([float(ln.weight) for ln in lines])
        if not _well_posed(a.T @ (w[:, None] * a)):
            return Estimate(False, None, None, m, reason="lines are parallel")
        if (self.min_angle > 0
                and angular_spread([ln.direction for ln in lines]) < self.min_angle):
            return Estimate(False, None, None, bearings, reason=(
                f"no two lines differ in direction by {math.degrees(self.min_angle):g} "
                "degrees or more (the crossing is not determined)"))
        hm, hv = self._constraint_rows(world, origin)

        q = self._solve_once(a, b, w, hm, hv)
        if q is None:
            return Estimate(False, None, None, m, reason="solver failed")

        # (1) Re-weight the angular lines with their distance to the estimate.
        s_m = np.array([float(getattr(ln, "sigma_m", math.nan)) for ln in lines])
        s_r = np.array([float(getattr(ln, "sigma_rad", math.nan)) for ln in lines])
        angular = np.isfinite(s_r) & (s_r > 0)
        if angular.any() and self.reweight_passes > 0:
            pts = np.array([[float(ln.point[0]), float(ln.point[1])] for ln in lines]) - origin
            base = np.where(np.isfinite(s_m), s_m, 0.0)
            for _ in range(self.reweight_passes):
                r = np.hypot(*(pts - q).T)
                sig2 = base**2 + (r * s_r) ** 2
                w_new = np.where(angular & (sig2 > 0), 1.0 / np.maximum(sig2, 1e-300), w)
                if np.allclose(w_new, w, rtol=1e-3, atol=0.0):
                    break
                w = w_new
                q_new = self._solve_once(a, b, w, hm, hv)
                if q_new is None:
                    break
                q = q_new

        # (2) Drop gross outliers and re-solve once.
        active = np.ones(m, dtype=bool)
        if math.isfinite(self.reject_k) and m >= 3:
            z = np.sqrt(w) * (a @ q - b)
            scale = 1.4826 * float(np.median(np.abs(z)))
            out = np.abs(z) > self.reject_k * max(1.0, scale)
            keep = ~out
            if out.any() and keep.sum() >= 2 and _well_posed(a[keep].T @ (w[keep, None] * a[keep])):
                q_new = self._solve_once(a[keep], b[keep], w[keep], hm, hv)
                if q_new is not None:
                    q, active = q_new, keep

        # Covariance: the weighted normal equations at the solution, scaled by the
        # residuals' scatter (_scale_factor).
        aa, ww = a[active], w[active]
        z = np.sqrt(ww) * (aa @ q - b[active])
        used = int((active & ~ranged).sum())
        normal = aa.T @ (ww[:, None] * aa)
        cov = None
        if _well_posed(normal):
            cov = np.linalg.inv(normal) * _scale_factor(z, self.huber_k)
            cov = 0.5 * (cov + cov.T)
        x, y = float(q[0] + origin[0]), float(q[1] + origin[1])
        if world is not None and self.constraint == "map" and not _inside(world, x, y):
            q = self._inside_pieces(a[active], b[active], w[active], world, origin, q)
            x, y = float(q[0] + origin[0]), float(q[1] + origin[1])
            z = np.sqrt(ww) * (aa @ q - b[active])
            if cov is not None:
                cov = np.linalg.inv(normal) * _scale_factor(z, self.huber_k)
                cov = 0.5 * (cov + cov.T)
        ell, cep = _uncertainty(cov)
        ok, why = _verdict(world, x, y, used)
        return Estimate(ok, x, y, used, cov, ell, cep, why)

    def _inside_pieces(self, a: np.ndarray, b: np.ndarray, w: np.ndarray, world: Any,
                       origin: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The constrained optimum over M itself: the best of the optima over the triangles
        of M (the nearest point of M when M has more than ``max_pieces`` triangles)."""
        pieces = self._pieces.get(id(world))
        if pieces is None or pieces[0] is not world:
            pieces = (world, _triangles(world, self.max_pieces))
            if len(self._pieces) > 64:
                self._pieces.clear()
            self._pieces[id(world)] = pieces
        tris = pieces[1]
        if tris is None:
            free = getattr(world, "free", world)
            near = shapely.ops.nearest_points(free, Point(*(q + origin)))[0]
            return np.array([near.x, near.y]) - origin
        best, best_f = q, math.inf
        for nrm, off in tris:
            hm = np.zeros((self.max_facets, 2))
            hv = np.ones(self.max_facets)
            hm[:3] = nrm
            hv[:3] = off - nrm @ origin
            qt = self._solve_once(a, b, w, hm, hv)
            if qt is None:
                continue
            f = float(_huber_cost(np.sqrt(w) * (a @ qt - b), self.huber_k))
            if f < best_f:
                best, best_f = qt, f
        return best
