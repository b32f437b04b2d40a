"""The directional turn fit: the sinc² main lobe against the boresight angle of a turn in
place, the bearing at which the RSS peaks."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import OptimizeResult

from .angles import wrap_angle
from .fitting import (
    accept,
    censored,
    fit_least_squares,
    log_sinc_db,
    or_censored,
    reject,
    sidelobe_worst,
)
from .groups import RunGroup
from .lines import BearingLine, PeakFit
from .options import PeakOptions

__all__ = ["fit_directional_turn"]


class _TooFew(Exception):
    pass


def _fit_windowed(fun_full: Callable[[np.ndarray], np.ndarray],
                  jac_full: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                  window: Callable[[np.ndarray], np.ndarray], min_fit: int,
                  st: PeakOptions, bounds: tuple[Any, Any]
                  ) -> tuple[OptimizeResult, np.ndarray]:
    """Fit on the main-lobe window, re-selecting the window until it is stable.

    Raises _TooFew when the window holds fewer than ``min_fit`` readings and ValueError
    when the fit fails."""
    sel = window(x0)
    res = None
    x = x0
    for _ in range(5):
        if int(sel.sum()) < min_fit:
            raise _TooFew(f"{int(sel.sum())} readings in the main lobe")
        m = sel.copy()
        res = fit_least_squares(lambda p: fun_full(p)[m], lambda p: jac_full(p)[m], x,
                                bounds, st)
        x = res.x
        new = window(x)
        if np.array_equal(new, sel):
            break
        sel = new
    if res is None:  # the loop above runs at least once; unreachable
        raise RuntimeError("the windowed fit never ran")
    return res, m


def _boresight_angles(g: RunGroup) -> np.ndarray:
    """The boresight angle (logged yaw + offset) of every reading, each run unwrapped in
    time order and brought next to the first run."""
    beta = g.yaw + g.offset_rows
    ref = None
    for k in range(len(g.runs)):
        m = g.run_id == k
        if not m.any():
            continue
        bk = np.unwrap(beta[m])
        if ref is None:
            ref = float(np.mean(bk))
        else:
            bk = bk - 2.0 * np.pi * round((float(np.mean(bk)) - ref) / (2.0 * np.pi))
        beta[m] = bk
    return beta


def fit_directional_turn(g: RunGroup, st: PeakOptions) -> PeakFit:
    """Fit the main lobe of a directional turn group; its line runs through the vertex
    (the run's apex) along the fitted boresight of the peak.

    Notes
    -----
    The range is constant during a turn in place, so with ``β`` the boresight angle
    (logged yaw + offset, unwrapped) the parameters ``(P0, β_e)`` of ::

        RSS_i = P0 + 20·log10|sinc(G·(β_i − β_e))|

    are fitted on the readings with ``|G·(β_i − β_e)| ≤ lobe_window`` at the current
    estimate (from the strongest reading, re-selected until stable, at most 5 rounds).

    With fewer than 2 main-lobe readings (one, at the sensing limit) the group gets the
    censored fallback (:func:`localize.fitting.censored`): the midpoint of the visible
    main-lobe readings with standard error ``2·(span + spacing)/√12``, no line when one of
    them is the first or last reading of its run.  A fit rejected by an acceptance test
    (:func:`localize.fitting.accept`, no likelihood-ratio test) still gives the censored
    line when its visible stretch lies strictly inside the turn; one rejected as a
    sidelobe, or as the weaker of two main lobes (:func:`_two_lobes`), does not.

    The anchor is exact up to the floor and the angle has standard error ``se(β_e)``
    (:attr:`localize.BearingLine.sigma_rad`); at distance ``r`` from the vertex
    ``σ_perp² = floor² + (r·se(β_e))²``.  The range is not observable from one turn, so
    the weight uses ``turn_range_m``; :class:`localize.RobustSolver` re-weights such lines
    with the distance to its estimate.
    """
    beta = _boresight_angles(g)
    apex = g.apex()
    floor = g.floor(st)

    def build(peak: float, se: float) -> BearingLine:
        sigma = math.hypot(floor, st.turn_range_m * se)
        return BearingLine(point=apex, direction=float(wrap_angle(peak)),
                           weight=1.0 / sigma**2, sigma_m=floor, robot=g.robot,
                           group=g.group, kind=g.kind, antenna=g.antenna, sigma_rad=se)

    lo, hi = float(beta.min()), float(beta.max())
    bv, y = beta[g.valid], g.rss[g.valid]
    n = int(y.size)
    if n < 2:
        return censored(g, beta, build, f"{n} readings")
    G = st.gain
    i0 = int(np.argmax(y))
    b0 = float(bv[i0])

    def fun(p: np.ndarray) -> np.ndarray:
        val, _ = log_sinc_db(G * (bv - p[1]))
        return p[0] + val - y

    def jac(p: np.ndarray) -> np.ndarray:
        _, dx = log_sinc_db(G * (bv - p[1]))
        return np.stack([np.ones_like(bv), -G * dx], axis=-1)

    def window(p: np.ndarray) -> np.ndarray:
        return np.abs(G * (bv - p[1])) <= st.lobe_window

    x0 = np.array([float(y[i0]), b0])
    span = max(hi - lo, 1e-3)
    bounds = ([-np.inf, lo - span], [np.inf, hi + span])
    keep = np.abs(G * (bv - bv[i0])) <= 1.0  # the main lobe, null to null
    try:
        res, sel = _fit_windowed(fun, jac, x0, window, 2, st, bounds)
    except _TooFew as exc:
        return censored(g, beta, build, str(exc), keep)
    except (ValueError, np.linalg.LinAlgError):
        return reject(g, "fit failed", n_readings=n)
    side = _two_lobes(fun, jac, window, res, y, bv, G, st, bounds)
    if side is not None:
        return reject(g, side, n_readings=n, n_fit=int(sel.sum()), peak=float(res.x[1]),
                      params=tuple(map(float, res.x)))
    return or_censored(accept(g, st, res, build, n=n, n_fit=int(sel.sum()), lo=lo, hi=hi),
                       g, beta, build, keep)


def _two_lobes(fun: Callable[[np.ndarray], np.ndarray],
               jac: Callable[[np.ndarray], np.ndarray],
               window: Callable[[np.ndarray], np.ndarray], res: OptimizeResult,
               y: np.ndarray, bv: np.ndarray, G: float, st: PeakOptions,
               bounds: tuple[Any, Any]) -> str | None:
    """Why the fitted lobe ``res`` of a turn is not the emitter's main lobe, or None: the
    rule of :func:`localize.directional_edge.fit_directional_edge`'s two lobes.

    A reading above the fitted lobe's sidelobe envelope starts a second fit there.  Fewer
    than 2 readings in its window: it cannot be told from a main lobe cut by the
    sensitivity, and the fitted lobe is refused as before.  A second lobe whose envelope
    holds every reading: the fitted lobe is its sidelobe, refused.  Two lobes
    neither a sidelobe of the other (a reflection's and the emitter's): the stronger
    level is the emitter's.
    """
    if not st.sidelobe_check:
        return None
    n = y.size

    def worst(p: np.ndarray) -> tuple[float, int] | None:
        return sidelobe_worst(y, np.full(n, float(p[0])), G * (bv - p[1]))

    w = worst(res.x)
    if w is None or w[0] <= st.sidelobe_margin_db:
        return None
    why = (f"a reading {w[0]:.1f} dB above the sidelobe envelope of the fitted lobe: "
           "the fitted lobe is a sidelobe")
    try:
        alt, _ = _fit_windowed(fun, jac, np.array([float(y[w[1]]), float(bv[w[1]])]),
                               window, 2, st, bounds)
    except (_TooFew, ValueError, np.linalg.LinAlgError):
        return why
    alt_w = worst(alt.x)
    if alt_w is None or alt_w[0] <= st.sidelobe_margin_db or float(alt.x[0]) > float(res.x[0]):
        return why
    return None
