"""The robust solve: Huber-weighted least squares of bearing lines and soft half-planes
inside the map, one compiled cvxpy problem (:class:`RobustSolver`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely.ops
from shapely.geometry import Point

from geometry import InputError
from geometry.errors import describe
from geometry.observations import angular_spread

from .estimate import Estimate, inside, verdict
from .huber import huber_cost
from .lines import BearingLine, HalfPlane
from .map_constraint import Halfplanes, map_halfplanes, triangles
from .ols import line_rows, well_posed
from .sides import choose_sides
from .uncertainty import scale_factor, summaries

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["RobustSolver"]

_CONSTRAINTS = ("map", "hull", "box")
_MAX_CACHED_MAPS = 64

#: The scaled rows ``(G, g)`` of the half-planes of one solve: slack ``max(0, g − G·p)``.
_Bounds = tuple[np.ndarray, np.ndarray]


class RobustSolver:
    """Robust weighted least squares of bearing lines, one compiled cvxpy problem.

    Parameters
    ----------
    max_lines
        Lines the compiled problem holds; a call with more lines recompiles with the
        next power of two (kept for later calls).
    huber_k
        Huber threshold in standard deviations of each line (see the Notes).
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
        default): nearly parallel lines meet far from where either was measured,
        wherever noise puts the crossing.  0 disables.
    max_halfplanes
        Half-planes the compiled problem holds (more recompile, as for ``max_lines``).
    range_fix
        Whether a fitted bearing line and a range line whose side is settled (the range
        line of the same edge fit included) also make a fix together (True, the
        default: an edge fit's peak and width are separate parameters, and their lines
        cross at right angles; :func:`localize.localize` then also requires the fix to
        agree with the posterior of the readings, which settles the side); with False
        only two fitted bearing lines of different runs do.

    Raises
    ------
    InputError
        Naming ``RobustSolver`` and the keyword: ``constraint`` not one of the three,
        ``huber_k`` not a finite number > 0, ``reject_k`` not > 0, ``min_angle_deg``
        outside [0, 90).

    Notes
    -----
    One cvxpy problem, compiled once (DPP) for up to ``max_lines`` lines and solved with
    CLARABEL::

        minimise    Σ_i huber(√w_i·(a_i·p − b_i), k)
        subject to  H·p ≤ h                      (the map constraint)

    with the rows of :func:`localize.ols.line_rows`.  The residuals are scaled by the
    square root of each line's weight ``w_i = 1/σ_i²``, so the Huber threshold ``k``
    (default 1.5) is in standard deviations of each line: line ``i`` leaves the quadratic
    regime at ``k·σ_i`` metres (``k`` metres for the paper's weight-1 lines).
    ``cvxpy.huber(x, M)`` is ``x²`` for ``|x| ≤ M`` and ``2M|x| − M²`` beyond.  Unused rows
    are zero (weight 0).  Coordinates are centred on the mean line point before solving
    (better conditioning; the answer is the same).  The threshold is in σ units because
    ``cvxpy.huber`` takes one scalar threshold (a metre threshold on scaled residuals
    would need one per line, and weights outside the atom are not DPP with parameter
    weights); it is also the usual M-estimator choice: a line with σ = 5 cm and one with
    σ = 3 m are down-weighted when they disagree by the same number of their own
    standard deviations.  The cvxpy parameters are filled per call, so re-solving costs
    only the parameter mapping and the CLARABEL solve; each solve runs with
    ``warm_start=False``, so the result does not depend on what the solver object solved
    before (a reused solver gives the bits of a fresh one).

    The map constraint in the compiled problem is the convex hull of the free space M
    (:func:`localize.map_constraint.map_halfplanes`).  With ``constraint="map"`` the
    estimate is then kept inside M itself: when the hull solution falls outside M, the
    same problem is solved over each triangle of a constrained Delaunay triangulation of
    M (cached per map) and the triangle optimum with the lowest objective is taken, which
    is the exact optimum over M (a union of convex pieces); with more than
    ``max_pieces`` triangles (large raster maps) the nearest point of M is taken instead.
    With ``"hull"`` or ``"box"``, whether the estimate is in M is only tested
    (``success``).

    After the first solve the solver (1) re-weights lines with an angular uncertainty
    (turn lines, :attr:`localize.BearingLine.sigma_rad` > 0) with their distance to the
    estimate, ``σ_i² = sigma_m² + (r_i·sigma_rad)²``, and re-solves (``reweight_passes``
    times); (2) drops gross outliers, lines with ``|z_i| > reject_k·max(1, s)`` where
    ``z_i = √w_i·r_i`` and ``s = 1.4826·median|z|`` is a robust scale, when at least two
    non-parallel lines remain, and re-solves once.  The Huber loss bounds an outlier's
    pull but does not remove it (however far off, a line moves the estimate by about
    ``k·√w_o/(½·Σw)`` metres for lines spread in direction: 0.4 m for one outlier among
    eight weight-1 lines); the rejection step removes it.

    Range lines (``kind == "range"``) enter the rows like any line but do not count as
    bearing lines (``lines_used`` counts only bearings); one whose side is open (a
    ``mirror`` anchor) is resolved first by :func:`localize.sides.choose_sides`, with
    the half-planes.  A solve needs one bearing line and two lines in all, two of them
    differing in direction by ``min_angle_deg``.

    Half-planes (:class:`localize.HalfPlane`, from profiles that rise to an end of their
    run) enter the objective as soft linear inequalities: the term
    ``huber(max(0, c_j − n_j·p)/σ_j, k)`` for each, nothing while the estimate lies in
    the half-plane, a one-sided line beyond its boundary; conflicting evidence cannot
    make the problem infeasible.  They do not take part in the outlier step.

    The covariance is ``(AᵀWA)⁻¹`` over the lines used and the half-planes the estimate
    violates, from the weighted normal equations at the solution, times
    :func:`localize.uncertainty.scale_factor` of their standardized residuals.

    A **fix** (``success``) needs two *significant* lines among those used whose
    directions differ by ``min_angle_deg``: two fitted bearing lines (not weak lines,
    :attr:`localize.BearingLine.weak`) of different runs, or, with ``range_fix``, a
    fitted bearing line and a range line (its side settled, by the log's levels or by
    :func:`localize.sides.choose_sides`); and the estimate inside the map
    (:func:`localize.estimate.inside`).  Without them the estimate, its covariance and
    ellipse are still reported, with ``success=False`` and a reason naming what was
    missing.  ``lines_used`` counts the bearing lines used, weak ones included.

    Examples
    --------
    Four lines through (2, 1) (each from a run group of its own) and one 3 m off, inside
    a 10 m square: the Huber loss bounds the stray line's pull, and the rejection step
    drops it:

    >>> import math
    >>> from geometry import map_from_polygons
    >>> from localize import BearingLine, RobustSolver
    >>> def line(point, phi, group, sigma=0.1):
    ...     return BearingLine(point, phi, 1.0 / sigma**2, sigma, "r0", group, "edge",
    ...                        "omni", 0.0)
    >>> lines = [line((2.0, 0.0), math.pi / 2, 0), line((0.0, 1.0), 0.0, 1),
    ...          line((1.0, 0.0), math.pi / 4, 2), line((3.0, 0.0), 3 * math.pi / 4, 3),
    ...          line((0.0, 4.0), 0.0, 4)]
    >>> world = map_from_polygons([[0, 0], [10, 0], [10, 10], [0, 10]], source="square")
    >>> e = RobustSolver().solve(lines, world)
    >>> e.success, round(e.x, 6), round(e.y, 6), e.lines_used
    (True, 2.0, 1.0, 4)

    A half-plane ``x >= 3`` (a profile rising towards larger x) pulls the estimate
    across its boundary as far as the lines let it:

    >>> from localize.lines import HalfPlane
    >>> hp = HalfPlane((1.0, 0.0), 3.0, 0.01, "r1", 0, "edge", "omni")
    >>> round(RobustSolver().solve(lines, world, [hp]).x, 2)
    3.0
    """

    def __init__(self, max_lines: int = 32, *, huber_k: float = 1.5, reject_k: float = 4.0,
                 reweight_passes: int = 1, constraint: str = "map",
                 max_facets: int = 32, max_pieces: int = 256,
                 min_angle_deg: float = 5.0, max_halfplanes: int = 16,
                 range_fix: bool = True) -> None:
        if constraint not in _CONSTRAINTS:
            raise InputError("RobustSolver", "constraint", "'map', 'hull' or 'box'",
                             describe(constraint))
        if not (huber_k > 0 and math.isfinite(huber_k)):
            raise InputError("RobustSolver", "huber_k", "a finite number > 0",
                             describe(huber_k))
        if not reject_k > 0:
            raise InputError("RobustSolver", "reject_k", "a number > 0", describe(reject_k))
        if not (0.0 <= min_angle_deg < 90.0):
            raise InputError("RobustSolver", "min_angle_deg", "a number in [0, 90)",
                             describe(min_angle_deg))
        if not isinstance(range_fix, (bool, np.bool_)):
            raise InputError("RobustSolver", "range_fix", "True or False",
                             describe(range_fix))
        self.range_fix = bool(range_fix)
        self.min_angle = math.radians(float(min_angle_deg))
        self.huber_k = float(huber_k)
        self.reject_k = float(reject_k)
        self.reweight_passes = int(reweight_passes)
        self.constraint = constraint
        self.max_facets = max(4, int(max_facets))
        self.max_pieces = int(max_pieces)
        self._halfplanes: dict[int, tuple[Any, np.ndarray, np.ndarray]] = {}
        self._pieces: dict[int, tuple[Any, list[Halfplanes] | None]] = {}
        self._build(max(2, int(max_lines)), max(1, int(max_halfplanes)))

    # ---------------------------------------------------------------- problem

    def _build(self, n: int, nh: int) -> None:
        import cvxpy as cp  # noqa: PLC0415 - slow to import: loaded by the first solver

        self.max_lines = n
        self.max_halfplanes = nh
        self._p = cp.Variable(2)
        self._a = cp.Parameter((n, 2))
        self._b = cp.Parameter(n)
        self._g_mat = cp.Parameter((nh, 2))
        self._g_vec = cp.Parameter(nh)
        self._h_mat = cp.Parameter((self.max_facets, 2))
        self._h_vec = cp.Parameter(self.max_facets)
        # huber is increasing on the non-negative slack, so the hinge term stays convex.
        slack = cp.pos(self._g_vec - self._g_mat @ self._p)
        objective = cp.Minimize(cp.sum(cp.huber(self._a @ self._p - self._b, self.huber_k))
                                + cp.sum(cp.huber(slack, self.huber_k)))
        self._problem = cp.Problem(objective, [self._h_mat @ self._p <= self._h_vec])
        if not self._problem.is_dcp(dpp=True):  # pragma: no cover - a construction bug
            raise RuntimeError("the robust problem is not DPP")
        self._cp = cp

    def _constraint_rows(self, world: Map | BaseGeometry | None, origin: np.ndarray
                         ) -> Halfplanes:
        hm = np.zeros((self.max_facets, 2))
        hv = np.ones(self.max_facets)
        if world is None:
            return hm, hv
        key = id(world)
        cached = self._halfplanes.get(key)
        if cached is None or cached[0] is not world:
            mode = "box" if self.constraint == "box" else "hull"
            nrm, off = map_halfplanes(world, mode, self.max_facets)
            cached = (world, nrm, off)
            if len(self._halfplanes) > _MAX_CACHED_MAPS:
                self._halfplanes.clear()
            self._halfplanes[key] = cached
        _, nrm, off = cached
        k = nrm.shape[0]
        hm[:k] = nrm
        hv[:k] = off - nrm @ origin
        return hm, hv

    def _solve_once(self, a: np.ndarray, b: np.ndarray, w: np.ndarray,
                    hm: np.ndarray, hv: np.ndarray, bounds: _Bounds) -> np.ndarray | None:
        m = a.shape[0]
        sw = np.sqrt(w)
        am = np.zeros((self.max_lines, 2))
        bm = np.zeros(self.max_lines)
        am[:m] = a * sw[:, None]
        bm[:m] = b * sw
        self._a.value = am
        self._b.value = bm
        k = bounds[0].shape[0]
        gm = np.zeros((self.max_halfplanes, 2))
        gv = np.zeros(self.max_halfplanes)
        gm[:k] = bounds[0]
        gv[:k] = bounds[1]
        self._g_mat.value = gm
        self._g_vec.value = gv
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

    def solve(self, lines: Sequence[BearingLine],
              world: Map | BaseGeometry | None = None,
              halfplanes: Sequence[HalfPlane] = ()) -> Estimate:
        """Estimate the emitter position from ``lines`` and ``halfplanes``.

        Parameters
        ----------
        lines
            Bearing lines (:class:`localize.BearingLine` or anything with ``point``,
            ``direction``, ``weight`` and optionally ``sigma_m``, ``sigma_rad``,
            ``kind``, ``weak``).  Lines with a weight that is not a finite number > 0
            are ignored.
        world
            The map (:class:`geometry.Map`, or any shapely polygon as the free space), or
            None for no constraint and no inside test.
        halfplanes
            Soft half-planes (:class:`localize.HalfPlane`); those whose ``sigma_m`` is not
            a finite number > 0 are ignored.

        Returns
        -------
        Estimate
            Never raises for a valid input: fewer than two lines, parallel lines or a
            solver failure give ``success=False`` with a reason, and so does an estimate
            without two significant lines (see the class Notes), which keeps its point
            and covariance.
        """
        lines = [ln for ln in lines
                 if math.isfinite(float(ln.weight)) and float(ln.weight) > 0.0]
        halfplanes = [hp for hp in halfplanes
                      if math.isfinite(float(hp.sigma_m)) and float(hp.sigma_m) > 0.0
                      and math.isfinite(float(hp.offset))]
        if any(getattr(ln, "mirror", None) is not None for ln in lines):
            lines = choose_sides(lines, world, huber_k=self.huber_k, halfplanes=halfplanes)
        ranged = np.array([getattr(ln, "kind", "") == "range" for ln in lines], dtype=bool)
        m = len(lines)
        bearings = m - int(ranged.sum())
        if m < 2 or bearings < 1:
            return Estimate(False, None, None, bearings,
                            reason=f"{bearings} line(s); at least 2 needed")
        if m > self.max_lines or len(halfplanes) > self.max_halfplanes:
            self._build(max(self.max_lines, 1 << (m - 1).bit_length()),
                        max(self.max_halfplanes, 1 << max(len(halfplanes) - 1, 0).bit_length()))
        origin = np.mean([[float(ln.point[0]), float(ln.point[1])] for ln in lines], axis=0)
        a, b = line_rows(lines, tuple(origin))
        w = np.array([float(ln.weight) for ln in lines])
        if not well_posed(a.T @ (w[:, None] * a)):
            return Estimate(False, None, None, m, reason="lines are parallel")
        if (self.min_angle > 0
                and angular_spread([ln.direction for ln in lines]) < self.min_angle):
            return Estimate(False, None, None, bearings, reason=(
                f"no two lines differ in direction by {math.degrees(self.min_angle):g} "
                "degrees or more (the crossing is not determined)"))
        hm, hv = self._constraint_rows(world, origin)
        bounds = _bound_rows(halfplanes, origin)
        q = self._solve_once(a, b, w, hm, hv, bounds)
        if q is None:
            return Estimate(False, None, None, m, reason="solver failed")
        q, w = self._reweighted(lines, a, b, w, hm, hv, bounds, origin, q)
        q, active = self._without_outliers(a, b, w, hm, hv, bounds, q)
        est = self._estimate(a[active], b[active], w[active], bounds,
                             int((active & ~ranged).sum()), world, origin, q)
        if est.x is None or est.y is None:  # pragma: no cover - _estimate always sets them
            return est
        missing = self._missing_fix([ln for ln, on in zip(lines, active) if on],
                                    len(halfplanes))
        if missing is None and not inside(world, est.x, est.y):
            missing = "estimate outside the map"
        return replace(est, success=missing is None, reason=missing or "ok")

    def _missing_fix(self, used: list[BearingLine], n_halfplanes: int) -> str | None:
        """Why the lines used do not make a fix (None when two significant lines do)."""
        sig = [ln for ln in used if not getattr(ln, "weak", False)]
        bearing = [getattr(ln, "kind", "") != "range" for ln in sig]
        for i, li in enumerate(sig):
            for j in range(i + 1, len(sig)):
                if not (bearing[i] or bearing[j]) or _angle(li, sig[j]) < self.min_angle:
                    continue
                if bearing[i] and bearing[j]:
                    if _run(li) != _run(sig[j]):
                        return None
                elif self.range_fix:
                    return None
        weak = sum(bool(getattr(ln, "weak", False)) for ln in used)
        ranges = sum(not b for b in bearing)
        what = "fitted bearing lines of different runs"
        if self.range_fix:
            what = "fitted bearing lines of different runs, or one and a range line"
        return (f"{sum(bearing)} significant bearing line(s) ({what}, "
                f"{math.degrees(self.min_angle):g} degrees or more apart, needed for a "
                f"fix); the estimate rests on {weak} weak line(s), {ranges} range "
                f"line(s) and {n_halfplanes} half-plane(s) besides")

    def _reweighted(self, lines: list[BearingLine], a: np.ndarray, b: np.ndarray,
                    w: np.ndarray, hm: np.ndarray, hv: np.ndarray, bounds: _Bounds,
                    origin: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Step (1): re-weight the angular lines with their distance to the estimate and
        re-solve; the estimate and the weights."""
        s_m = np.array([float(getattr(ln, "sigma_m", math.nan)) for ln in lines])
        s_r = np.array([float(getattr(ln, "sigma_rad", math.nan)) for ln in lines])
        angular = np.isfinite(s_r) & (s_r > 0)
        if not (angular.any() and self.reweight_passes > 0):
            return q, w
        pts = np.array([[float(ln.point[0]), float(ln.point[1])] for ln in lines]) - origin
        base = np.where(np.isfinite(s_m), s_m, 0.0)
        for _ in range(self.reweight_passes):
            r = np.hypot(*(pts - q).T)
            sig2 = base**2 + (r * s_r) ** 2
            w_new = np.where(angular & (sig2 > 0), 1.0 / np.maximum(sig2, 1e-300), w)
            if np.allclose(w_new, w, rtol=1e-3, atol=0.0):
                break
            w = w_new
            q_new = self._solve_once(a, b, w, hm, hv, bounds)
            if q_new is None:
                break
            q = q_new
        return q, w

    def _without_outliers(self, a: np.ndarray, b: np.ndarray, w: np.ndarray,
                          hm: np.ndarray, hv: np.ndarray, bounds: _Bounds, q: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
        """Step (2): drop gross outliers and re-solve once; the estimate and the mask of
        the lines kept."""
        m = a.shape[0]
        active = np.ones(m, dtype=bool)
        if math.isfinite(self.reject_k) and m >= 3:
            z = np.sqrt(w) * (a @ q - b)
            scale = 1.4826 * float(np.median(np.abs(z)))
            out = np.abs(z) > self.reject_k * max(1.0, scale)
            keep = ~out
            if out.any() and keep.sum() >= 2 and well_posed(a[keep].T @ (w[keep, None] * a[keep])):
                q_new = self._solve_once(a[keep], b[keep], w[keep], hm, hv, bounds)
                if q_new is not None:
                    q, active = q_new, keep
        return q, active

    def _covariance(self, a: np.ndarray, b: np.ndarray, w: np.ndarray, bounds: _Bounds,
                    q: np.ndarray) -> np.ndarray | None:
        """``(AᵀWA)⁻¹`` of the lines and the violated half-planes at ``q``, scaled."""
        z = np.sqrt(w) * (a @ q - b)
        normal = a.T @ (w[:, None] * a)
        slack = bounds[1] - bounds[0] @ q
        hit = slack > 0
        if hit.any():
            normal = normal + bounds[0][hit].T @ bounds[0][hit]
            z = np.concatenate([z, slack[hit]])
        if not well_posed(normal):
            return None
        cov = np.linalg.inv(normal) * scale_factor(z, self.huber_k)
        return 0.5 * (cov + cov.T)

    def _estimate(self, a: np.ndarray, b: np.ndarray, w: np.ndarray, bounds: _Bounds,
                  used: int, world: Map | BaseGeometry | None, origin: np.ndarray,
                  q: np.ndarray) -> Estimate:
        """The estimate from the lines used (rows ``a, b``, weights ``w``) and the
        half-planes: kept inside the map with ``constraint="map"``, its covariance, and
        the paper's verdict."""
        x, y = float(q[0] + origin[0]), float(q[1] + origin[1])
        if world is not None and self.constraint == "map" and not inside(world, x, y):
            q = self._inside_pieces(a, b, w, bounds, world, origin, q)
            x, y = float(q[0] + origin[0]), float(q[1] + origin[1])
        cov = self._covariance(a, b, w, bounds, q)
        ell, cep = summaries(cov)
        ok, why = verdict(world, x, y, used)
        return Estimate(ok, x, y, used, cov, ell, cep, why)

    def _inside_pieces(self, a: np.ndarray, b: np.ndarray, w: np.ndarray, bounds: _Bounds,
                       world: Map | BaseGeometry, origin: np.ndarray, q: np.ndarray
                       ) -> np.ndarray:
        """The constrained optimum over M itself: the best of the optima over the triangles
        of M (the nearest point of M when M has more than ``max_pieces`` triangles)."""
        pieces = self._pieces.get(id(world))
        if pieces is None or pieces[0] is not world:
            pieces = (world, triangles(world, self.max_pieces))
            if len(self._pieces) > _MAX_CACHED_MAPS:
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
            qt = self._solve_once(a, b, w, hm, hv, bounds)
            if qt is None:
                continue
            f = (float(huber_cost(np.sqrt(w) * (a @ qt - b), self.huber_k))
                 + float(huber_cost(np.maximum(bounds[1] - bounds[0] @ qt, 0.0),
                                    self.huber_k)))
            if f < best_f:
                best, best_f = qt, f
        return best


def _bound_rows(halfplanes: Sequence[HalfPlane], origin: np.ndarray) -> _Bounds:
    """The half-planes as scaled rows about ``origin``: slack ``max(0, g − G·q)`` in
    units of each one's ``sigma_m``, ``q`` the centred position."""
    if not halfplanes:
        return np.empty((0, 2)), np.empty(0)
    nrm = np.array([[float(hp.normal[0]), float(hp.normal[1])] for hp in halfplanes])
    sig = np.array([float(hp.sigma_m) for hp in halfplanes])
    off = np.array([float(hp.offset) for hp in halfplanes]) - nrm @ origin
    return nrm / sig[:, None], off / sig


def _run(line: BearingLine) -> tuple[str, int, str, str]:
    """The run group a line comes from."""
    return (str(getattr(line, "robot", "")), int(getattr(line, "group", -1)),
            str(getattr(line, "kind", "")), str(getattr(line, "antenna", "")))


def _angle(a: BearingLine, b: BearingLine) -> float:
    """The angle between two lines' directions, in [0, π/2]."""
    d = abs(float(a.direction) - float(b.direction)) % math.pi
    return min(d, math.pi - d)
