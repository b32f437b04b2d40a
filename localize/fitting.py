"""What the three model fits share: the least-squares call, the standard errors, the
acceptance tests, the censored fallback and the sinc² pattern in dB."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from .angles import wrap_angle
from .groups import RunGroup
from .lines import BearingLine, HalfPlane, PeakFit
from .options import PeakOptions

__all__ = [
    "DB10", "DB20", "HALFPLANE_K", "PRIOR_DOF", "BoundBuilder", "LineBuilder", "accept",
    "censored", "correlation_inflation", "covariance", "edge_bound", "edge_builder",
    "edge_frame", "fit_least_squares", "log_sinc_db",
    "or_censored", "pooled_sigma2", "reject", "shadowing_cov", "sidelobe_excess", "sidelobe_worst",
    "spacing",
]

#: Pseudo-readings of the nominal noise pooled into each fit's residual variance.
PRIOR_DOF = 3.0

DB20 = 20.0 / math.log(10.0)  # d(20·log10 x)/d(ln x)
DB10 = 10.0 / math.log(10.0)
_TINY_SINC = 1e-6  # |sinc| floor inside the fits (−120 dB), keeps logs finite off the lobe
_MAX_NFEV = 100  # least_squares evaluations per fit
_CENSORED_INFLATION = 2.0  # on the uniform-law standard error of the censored midpoint
#: Largest lag-1 correlation of a fit's residuals taken into account.
_MAX_RHO = 0.9

#: Makes a group's line from a fitted peak position and its standard error.
LineBuilder = Callable[[float, float], BearingLine]

#: Makes a group's half-plane from a fitted peak beyond an end of the run: the peak, its
#: standard error, the end's position along the run and the side (+1 the far end ``hi``,
#: −1 the near end ``lo``).
BoundBuilder = Callable[[float, float, float, int], HalfPlane]

#: Standard errors of the fitted peak by which a half-plane's boundary may lie inside
#: the run's end (``docs/notes-localize.md``, Half-planes).
HALFPLANE_K = 2.0


def fit_least_squares(fun: Callable[[np.ndarray], np.ndarray],
                      jac: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                      bounds: tuple[Any, Any], st: PeakOptions) -> OptimizeResult:
    """``scipy.optimize.least_squares`` as every fit calls it: the options' loss with a
    3σ scale (σ the nominal noise), analytic Jacobian, at most 100 evaluations."""
    return least_squares(fun, x0, jac=jac, bounds=bounds, loss=st.loss,
                         f_scale=3.0 * st.noise_db, x_scale="jac", max_nfev=_MAX_NFEV)


def log_sinc_db(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``20·log10|sinc x|`` (floored at −120 dB) and its derivative in x."""
    s = np.abs(np.sinc(x))
    val = DB20 * np.log(np.maximum(s, _TINY_SINC))
    small = np.abs(x) < 1e-4
    px = np.pi * x
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(small, -(np.pi**2) * x / 3.0, np.pi / np.tan(px) - 1.0 / x)
    d = np.where(s <= _TINY_SINC, 0.0, d)
    return val, DB20 * d


def pooled_sigma2(resid: np.ndarray, n_params: int, noise_db: float) -> float:
    """The residual variance pooled with the nominal noise as a prior worth
    :data:`PRIOR_DOF` readings: ``(Σr² + ν₀·noise_db²)/(n − p + ν₀)``."""
    dof = resid.size - n_params
    return float((np.sum(resid**2) + PRIOR_DOF * noise_db**2) / (max(dof, 0) + PRIOR_DOF))


def correlation_inflation(resid: np.ndarray) -> float:
    """Variance factor ``(1 + ρ)/(1 − ρ)`` for residuals with lag-1 correlation ``ρ``
    (in reading order, clipped to [0, 0.9]): correlated misfit, such as shadowing that
    moves a stretch of the profile together, carries fewer independent readings than
    its count."""
    r = np.asarray(resid, dtype=float)
    if r.size < 8:
        return 1.0
    r = r - r.mean()
    den = float(r @ r)
    if den <= 0:
        return 1.0
    rho = min(max(float(r[:-1] @ r[1:]) / den, 0.0), _MAX_RHO)
    return (1.0 + rho) / (1.0 - rho)


def covariance(jac: np.ndarray, sigma2: float) -> np.ndarray | None:
    """``σ²·(JᵀJ)⁻¹``, or None when ``JᵀJ`` is singular."""
    jtj = jac.T @ jac
    try:
        ev = np.linalg.eigvalsh(jtj)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(ev)) or ev[0] <= 1e-12 * max(ev[-1], 1e-300):
        return None
    return sigma2 * np.linalg.inv(jtj)


def shadowing_cov(jac: np.ndarray, positions: np.ndarray, st: PeakOptions) -> np.ndarray:
    """The parameters' covariance from a correlated shadowing field at the readings:
    ``A·K·Aᵀ`` with ``A = (JᵀJ)⁻¹Jᵀ`` (the fit's linearised map from readings to
    parameters) and ``K_ij = σ_s²·exp(−|p_i − p_j|/ℓ)``.

    Notes
    -----
    A field smooth over the main lobe tilts it and moves the fitted peak while the
    residuals stay white, which neither the residual variance nor its correlation factor
    can see.  The part of the field common to all readings only moves the free level P0.
    Readings repeated on later laps share the field, so laps do not average it away.  A
    turn reads at one position, so turns do not use it.  The fitted values are unchanged;
    their standard errors grow, and with them the lines' and range lines' σ, and the
    flat-profile and ``z_min`` tests of :func:`accept` see the larger errors, so a fit
    that only just passed them can be rejected.
    """
    pos = np.asarray(positions, dtype=float)
    dist = np.hypot(pos[:, None, 0] - pos[None, :, 0], pos[:, None, 1] - pos[None, :, 1])
    k = st.shadowing_db**2 * np.exp(-dist / st.shadowing_corr_m)
    a = np.linalg.solve(jac.T @ jac, jac.T)
    return a @ k @ a.T


def reject(g: RunGroup, reason: str, **kw: Any) -> PeakFit:
    """The fit of a group that gives no line, and why."""
    return PeakFit(g.robot, g.group, g.kind, g.antenna, None, reason, **kw)


def _interior(peak: float, se: float, lo: float, hi: float) -> float:
    """Smallest distance of ``peak`` from ``lo`` or ``hi`` in standard errors."""
    gap = min(peak - lo, hi - peak)
    if se > 0:
        return gap / se
    return math.inf if gap > 0 else -math.inf


def spacing(g: RunGroup, coord: np.ndarray) -> float:
    """Median spacing of consecutive readings of a run along ``coord``."""
    steps = []
    for k in range(len(g.runs)):
        c = coord[g.run_id == k]
        if c.size > 1:
            steps.append(np.abs(np.diff(c)))
    d = np.concatenate(steps) if steps else np.empty(0)
    d = d[d > 1e-12]
    return float(np.median(d)) if d.size else 0.0


def censored(g: RunGroup, coord: np.ndarray, build: LineBuilder, why: str,
             keep: np.ndarray | None = None) -> PeakFit:
    """The turn fallback for too few readings to fit: the midpoint of the visible stretch.

    Readings exist only where the profile clears the receiver sensitivity, a stretch
    centred (for a symmetric profile) on the peak.  Its midpoint is the estimate, with
    twice the standard error of a uniform law over the stretch widened by one reading
    spacing, ``2·(span + spacing)/√12`` (the factor 2 from simulation: which readings of a
    lobe top at the sensitivity clear it is random).  Like the paper's rule, no line when a
    valid reading is the first or last of its run.  ``keep`` (a mask over the valid
    readings) limits the stretch to the main lobe.
    """
    n = int(g.valid.sum())
    if n == 0:
        return reject(g, "no readings")
    use = g.valid.copy()
    if keep is not None:
        use[np.flatnonzero(g.valid)[~keep]] = False
    at_end = use & ((g.pos == 0) | (g.pos == g.length - 1))
    if at_end.any():
        return reject(g, f"{why}; a reading at an end of the run", n_readings=n)
    c = coord[use]
    lo, hi = float(c.min()), float(c.max())
    peak = 0.5 * (lo + hi)
    se = _CENSORED_INFLATION * (hi - lo + spacing(g, coord)) / math.sqrt(12.0)
    if not se > 0:
        return reject(g, f"{why}; no spacing", n_readings=n)
    line = build(peak, se)
    return PeakFit(g.robot, g.group, g.kind, g.antenna, line,
                   f"ok: midpoint of the visible stretch ({why})", n_readings=n,
                   n_fit=int(use.sum()),
                   peak=peak, peak_se=se)


def or_censored(fit: PeakFit, g: RunGroup, coord: np.ndarray, build: LineBuilder,
                keep: np.ndarray | None) -> PeakFit:
    """A rejected fit falls back on the censored midpoint when the visible stretch lies
    inside the run (a profile truncated by the sensitivity on both sides peaks inside)."""
    if fit.line is not None:
        return fit
    alt = censored(g, coord, build, fit.reason, keep)
    return alt if alt.line is not None else fit


def _fit_sigma2_cov(res: OptimizeResult, st: PeakOptions, positions: np.ndarray | None
                    ) -> tuple[float, np.ndarray | None]:
    """The fit's residual variance (pooled, inflated for correlation) and its parameters'
    covariance, with the expected shadowing added when ``positions`` are given."""
    sigma2 = (pooled_sigma2(res.fun, res.x.size, st.noise_db)
              * correlation_inflation(res.fun))
    cov = covariance(res.jac, sigma2)
    if cov is not None and positions is not None and st.shadowing_db > 0:
        cov = cov + shadowing_cov(res.jac, positions, st)
    return sigma2, cov


def _straight_lr(straight: tuple[np.ndarray, np.ndarray], res: OptimizeResult,
                 sigma2: float) -> float | None:
    """The likelihood-ratio statistic of the fit against a straight profile (a line in
    dB) on the fitted readings ``straight`` = (positions, values); None when fewer than 3
    readings or no spread."""
    sx, sy = straight
    if not (sx.size >= 3 and np.ptp(sx) > 0):
        return None
    xc = sx - sx.mean()
    slope = float(xc @ (sy - sy.mean())) / float(xc @ xc)
    rss_line = float(np.sum((sy - sy.mean() - slope * xc) ** 2))
    return (rss_line - float(np.sum(res.fun**2))) / sigma2


def accept(g: RunGroup, st: PeakOptions, res: OptimizeResult, build: LineBuilder, *,
           n: int, n_fit: int, lo: float, hi: float,
           straight: tuple[np.ndarray, np.ndarray] | None = None,
           positions: np.ndarray | None = None,
           bound: BoundBuilder | None = None) -> PeakFit:
    """The tests a finished fit must pass to give its line.

    Standard error of the peak (parameter 1), the interior and flatness tests, and (with
    ``straight`` = the fitted readings' positions and values) the likelihood-ratio test
    against a straight profile.  ``positions`` (the fitted readings' map positions, edges)
    adds the expected shadowing to the covariance.  ``bound`` (edges) makes the
    half-plane of a fit whose peak lies beyond an end (:func:`edge_bound`).

    Notes
    -----
    Standard errors come from the Jacobian at the solution, ``cov = σ̂²·(JᵀJ)⁻¹``, with the
    residual variance pooled with the nominal receiver noise as a prior worth
    :data:`PRIOR_DOF` readings, ``σ̂² = (Σr² + ν₀·noise_db²)/(n − p + ν₀)`` (so fits on a
    handful of readings neither claim a tiny error nor fail), then multiplied by
    ``(1 + ρ)/(1 − ρ)`` for the lag-1 correlation ρ of the residuals in reading order
    (:func:`correlation_inflation`): misfit that moves a stretch of the profile together,
    such as correlated shadowing, holds fewer independent readings than its count (the
    same σ̂² scales the likelihood-ratio test below, so shadowing bumps are also less
    often taken for peaks).  With ``shadowing_db > 0``, edge fits add
    :func:`shadowing_cov`.

    A group gives no line when the fit fails or its Jacobian is singular; when the fitted
    peak lies outside the run's extent ``[lo, hi]`` (first to last reading, missing ones
    included: a monotone profile whose peak lies beyond an end, which gives the
    half-plane beyond that end instead, with ``bound``); when the profile is
    flat, ``se ≥ extent/√12`` (the fit places the peak no better than "somewhere on the
    run", an emitter far from a short edge); or when the peak lies less than ``z_min``
    standard errors inside an end (default 0: inside is enough).  The fit's status 0 (the
    evaluation cap, a slow, ill-conditioned valley on few readings) is kept: the tests
    and the Jacobian's standard error still apply where it stopped.

    Edges must also pass a likelihood-ratio test against a straight profile (a line in
    dB, which holds flat and monotone profiles): ``LR = (RSS_straight − RSS_peak)/σ̂² ≥
    min_lr`` on the fitted readings.  The peak position is not defined under the null, so
    ``LR`` is not χ²(1); ``min_lr = 6`` lies above its 99 % quantile on pure noise
    (``docs/notes-localize.md``).  Real peaks score from tens to hundreds.
    """
    p = res.x
    rms = float(np.sqrt(np.mean(res.fun**2)))
    sigma2, cov = _fit_sigma2_cov(res, st, positions)
    common: dict[str, Any] = dict(n_readings=n, n_fit=n_fit, peak=float(p[1]),
                                  params=tuple(map(float, p)), rms_db=rms)
    if res.status < 0 or not np.all(np.isfinite(p)):
        return reject(g, "fit failed", **common)
    if cov is None:
        return reject(g, "singular fit (peak not determined)", **common)
    se = float(math.sqrt(max(cov[1, 1], 0.0)))
    z = _interior(float(p[1]), se, lo, hi)
    common.update(peak_se=se, z=z,
                  params_se=tuple(float(math.sqrt(max(v, 0.0))) for v in np.diag(cov)))
    if not (lo < p[1] < hi):
        side = 1 if p[1] >= hi else -1
        hp = None if bound is None else bound(float(p[1]), se, hi if side > 0 else lo, side)
        return reject(g, "peak outside the run", halfplane=hp, **common)
    if se >= (hi - lo) / math.sqrt(12.0):
        return reject(g, "flat profile: peak no better placed than anywhere on the run",
                      **common)
    if not z >= st.z_min:
        return reject(g, f"peak not significantly interior (z = {z:.2f})", **common)
    if straight is not None and st.min_lr > 0:
        lr = _straight_lr(straight, res, sigma2)
        if lr is not None and not lr >= st.min_lr:
            return reject(g, f"no significant peak (LR = {lr:.2f} against a straight "
                          "profile)", **common)
    return PeakFit(g.robot, g.group, g.kind, g.antenna, build(float(p[1]), se), "ok",
                   floor_m=g.floor(st), **common)


def edge_builder(g: RunGroup, st: PeakOptions, o: np.ndarray, u: np.ndarray,
                 direction: float, sin_psi: float) -> LineBuilder:
    """The line of an edge fit: through the point at ``peak`` along the edge (origin
    ``o``, unit vector ``u``) with ``direction``; its perpendicular standard deviation
    ``hypot(se·|sin ψ|, floor)`` (moving the peak by δ shifts the line by δ·|sin ψ|, ψ
    the angle between the line and the edge)."""
    floor = g.floor(st)

    def build(peak: float, se: float) -> BearingLine:
        sigma = math.hypot(se * sin_psi, floor)
        foot = o + peak * u
        return BearingLine(point=(float(foot[0]), float(foot[1])),
                           direction=float(wrap_angle(direction)), weight=1.0 / sigma**2,
                           sigma_m=sigma, robot=g.robot, group=g.group, kind=g.kind,
                           antenna=g.antenna, sigma_rad=0.0)
    return build


def edge_bound(g: RunGroup, st: PeakOptions, o: np.ndarray, u: np.ndarray,
               direction: float, sin_psi: float) -> BoundBuilder:
    """The half-plane of an edge fit whose peak lies beyond an end of the run.

    The edge's frame is that of :func:`edge_builder`: origin ``o``, unit vector ``u``,
    the bearing lines' ``direction`` (perpendicular to the edge for omni, the boresight
    for a directional antenna) and ``|sin ψ|`` between the two.

    Notes
    -----
    A free-space omni profile ``P0 − 10·log10((s − s0)² + d²)`` rises monotonically up to
    the foot ``s0``; a directional one up to the boresight crossing ``s_c``.  A fitted
    peak beyond the end ``e`` (on ``side``) therefore says ``s ≥ e`` for the emitter's
    foot or crossing, the half-plane beyond the bearing line through the end.  Its
    boundary is moved back into the run by the margin ``max(0, K·se − excess)`` (``K`` =
    :data:`HALFPLANE_K`, ``excess`` how far beyond the end the peak was fitted): a peak
    fitted just beyond the end with a large standard error may well lie just inside,
    one fitted far beyond it hardly.  The boundary is not moved beyond the end, where
    the fitted peak is an extrapolation.  Moving the foot by δ along the edge moves the
    bearing line by ``δ·|sin ψ|``, so margin and scale are multiplied by it; the scale of
    the soft inequality is ``hypot(se·|sin ψ|, floor)``.
    """
    floor = g.floor(st)
    nrm = np.array([-math.sin(direction), math.cos(direction)])
    if float(nrm @ u) < 0:  # the normal of the bearing lines, towards +u
        nrm = -nrm

    def build(peak: float, se: float, end: float, side: int) -> HalfPlane:
        excess = (peak - end) * side
        margin = max(0.0, HALFPLANE_K * se - excess) * sin_psi
        n = side * nrm
        offset = float(n @ (o + end * u)) - margin
        return HalfPlane(normal=(float(n[0]), float(n[1])), offset=offset,
                         sigma_m=math.hypot(se * sin_psi, floor, 1e-6), robot=g.robot,
                         group=g.group, kind=g.kind, antenna=g.antenna)
    return build


def edge_frame(g: RunGroup) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Heading, unit vector, origin (mean pose), positions and along-edge coordinates."""
    h = g.heading()
    u = np.array([math.cos(h), math.sin(h)])
    xy = np.stack([g.x, g.y], axis=-1)
    o = xy.mean(axis=0)
    return h, u, o, xy, (xy - o) @ u


def sidelobe_excess(y: np.ndarray, level: np.ndarray, x: np.ndarray, st: PeakOptions
                    ) -> str | None:
    """Why the fitted lobe cannot be the main lobe, or None.

    ``level`` is the fitted boresight level at each reading (P0 less the path loss) and
    ``x = G·θ``.  Outside the main lobe (``|x| > 1``) the sinc² pattern never exceeds its
    sidelobe envelope ``1/(π·x)²``; a reading stronger than the envelope plus
    ``sidelobe_margin_db`` means the fitted "main lobe" is a sidelobe (several lobes of
    similar strength were heard, e.g. on a close pass).

    Notes
    -----
    A lone sidelobe, with the main lobe never heard (the boresight crosses the emitter
    beyond the end of the edge), looks like a weak main lobe and passes; such a line is
    left to the robust solver's Huber loss and outlier rejection.
    """
    if not st.sidelobe_check:
        return None
    worst = sidelobe_worst(y, level, x)
    if worst is not None and worst[0] > st.sidelobe_margin_db:
        return (f"a reading {worst[0]:.1f} dB above the sidelobe envelope of the fitted lobe: "
                "the fitted lobe is a sidelobe")
    return None


def sidelobe_worst(y: np.ndarray, level: np.ndarray, x: np.ndarray
                   ) -> tuple[float, int] | None:
    """The largest excess (dB) of a reading outside the main lobe (``|x| > 1``) over the
    sinc² sidelobe envelope of :func:`sidelobe_excess` (same arguments), and that
    reading's index; None when every reading lies in the main lobe.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([0.0, 0.5, 2.0, 3.0])
    >>> excess, i = sidelobe_worst(np.array([0.0, -1.0, -5.0, -30.0]), np.zeros(4), x)
    >>> round(excess, 2), i
    (10.96, 2)
    """
    out = np.flatnonzero(np.abs(x) > 1.0)
    if out.size == 0:
        return None
    env = level[out] - DB20 * np.log(np.pi * np.abs(x[out]))
    k = int(np.argmax(y[out] - env))
    return float(y[out[k]] - env[k]), int(out[k])
