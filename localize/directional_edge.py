"""The directional edge fit: the Friis + sinc² profile of the main lobe along an edge,
where the boresight crosses the emitter."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import OptimizeResult

from .angles import wrap_angle
from .fitting import (
    DB10,
    DB20,
    accept,
    edge_bound,
    edge_builder,
    edge_frame,
    fit_least_squares,
    log_sinc_db,
    reject,
    sidelobe_worst,
    spacing,
)
from .groups import RunGroup
from .lines import PeakFit
from .options import PeakOptions

__all__ = ["fit_directional_edge"]


def _lobe_readings(s: np.ndarray, y: np.ndarray, i_peak: int, spacing: float,
                   drop_db: float = 15.0, rise_db: float = 3.0) -> np.ndarray:
    """The readings of the main lobe around reading ``i_peak``, found from the data.

    Walking away from the peak in ``s`` (both ways), a reading is kept while the readings
    are contiguous (no gap over 2.5 spacings, where readings are missing), within
    ``drop_db`` of the peak, and not rising again by ``rise_db`` over the lowest reading
    passed (beyond a null, a sidelobe).
    """
    order = np.argsort(s, kind="stable")
    pos = int(np.flatnonzero(order == i_peak)[0])
    keep = np.zeros(s.size, dtype=bool)
    keep[i_peak] = True
    top = float(y[i_peak])
    gap = 2.5 * spacing if spacing > 0 else np.inf
    for step in (-1, 1):
        j, low = pos, top
        while 0 <= j + step < order.size:
            a, b = order[j], order[j + step]
            v = float(y[b])
            if abs(float(s[b] - s[a])) > gap or v < top - drop_db or v > low + rise_db:
                break
            low = min(low, v)
            keep[b] = True
            j += step
    return keep


class _LobeModel:
    """The main-lobe profile of an edge: ``RSS_i = P0 − 20·log10|E − p_i| +
    20·log10|sinc(G·θ_i)|`` with the emitter at ``E = o + s_c·u + ρ·b`` and ``θ_i`` the
    angle of ``E − p_i`` from the boresight ``phi``; parameters ``(P0, s_c, ρ)``."""

    def __init__(self, o: np.ndarray, u: np.ndarray, phi: float, gain: float,
                 positions: np.ndarray, rss: np.ndarray) -> None:
        self.o, self.u, self.phi, self.gain = o, u, phi, gain
        self.b = np.array([math.cos(phi), math.sin(phi)])
        self.positions, self.rss = positions, rss

    def parts(self, p: np.ndarray, m: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For the readings ``m``: ``E − p_i``, its squared length and ``G·θ_i``."""
        v = (self.o + p[1] * self.u + p[2] * self.b) - self.positions[m]
        r2 = np.maximum(np.einsum("ij,ij->i", v, v), 1e-12)
        x = self.gain * wrap_angle(np.arctan2(v[:, 1], v[:, 0]) - self.phi)
        return v, r2, x

    def fit(self, m: np.ndarray, x0: np.ndarray, bounds: tuple[Any, Any],
            st: PeakOptions) -> OptimizeResult:
        """Least squares on the readings ``m`` from ``x0``."""
        y = self.rss[m]
        G, u, b = self.gain, self.u, self.b

        def fun(p: np.ndarray) -> np.ndarray:
            _, r2, x = self.parts(p, m)
            val, _ = log_sinc_db(x)
            return p[0] - DB10 * np.log(r2) + val - y

        def jac(p: np.ndarray) -> np.ndarray:
            v, r2, x = self.parts(p, m)
            _, dx = log_sinc_db(x)
            # d f / d v = −(20/ln10)·v/r² + G·f'(x)·(−v_y, v_x)/r²
            gv = (-DB20 * v + (G * dx)[:, None] * np.stack([-v[:, 1], v[:, 0]], -1))
            gv = gv / r2[:, None]
            return np.stack([np.ones(v.shape[0]), gv @ u, gv @ b], axis=-1)

        return fit_least_squares(fun, jac, x0, bounds, st)

    def start(self, lobe: np.ndarray, s_lobe: np.ndarray) -> np.ndarray:
        """The best ``(P0, s_c, ρ)`` of a grid over the lobe's extent × ρ ∈ [0.1, 300] m,
        with P0 the mean offset (ρ trades off against P0 and sets the lobe width: the
        fit alone finds local minima)."""
        grid_s = np.linspace(float(s_lobe.min()), float(s_lobe.max()), 13)
        grid_r = np.geomspace(0.1, 300.0, 31)
        gs, gr = (v.reshape(-1) for v in np.meshgrid(grid_s, grid_r))
        e = self.o[None, :] + gs[:, None] * self.u[None, :] + gr[:, None] * self.b[None, :]
        v = e[:, None, :] - self.positions[lobe][None, :, :]
        xg = self.gain * wrap_angle(np.arctan2(v[..., 1], v[..., 0]) - self.phi)
        model = log_sinc_db(xg)[0] - DB10 * np.log(np.maximum((v * v).sum(-1), 1e-12))
        y = self.rss[lobe]
        off = (y[None, :] - model).mean(axis=1)
        cost = ((y[None, :] - model - off[:, None]) ** 2).sum(axis=1)
        k = int(np.argmin(cost))
        return np.array([float(off[k]), float(gs[k]), float(gr[k])])


def fit_directional_edge(g: RunGroup, st: PeakOptions) -> PeakFit:
    """Fit the main lobe of a directional edge group; its line runs along the boresight
    ``heading + offset`` through the point of the edge where it crosses the emitter.

    Notes
    -----
    The full Friis + sinc² model of :class:`_LobeModel`, parameters ``(P0, s_c, ρ)``
    (``s_c`` the crossing along the edge, ``ρ`` the emitter's distance along the
    boresight from it, ``G = 10^(gain_dbi/10)``), which also removes the bias of the raw
    maximum towards the emitter's foot (the path-loss slope across the lobe).  Only the
    main lobe is fitted.  Its readings are found from the data: contiguous readings
    around the strongest one (no gap over 2.5 spacings) within 15 dB of it, stopping
    where the profile rises 3 dB again (past a null).  The start is the best point of a
    grid over the lobe's extent × ρ ∈ [0.1, 300] m (P0 profiled out), since ρ, which sets
    the lobe width, trades off against P0 and a local fit finds false minima.  Readings
    the fit then puts beyond ``|G·θ| ≤ lobe_window`` are dropped and the fit redone once.

    No line with fewer than 4 main-lobe readings, a boresight within about 6° of the edge
    (no lobe crossing), a fitted lobe that is the sidelobe, or the weaker, of another
    lobe heard above its sidelobe envelope (:func:`_two_lobes`), or a failed acceptance test
    (:func:`localize.fitting.accept`).  The direction is exact; moving the crossing by δ
    shifts the line by ``δ·|sin ψ|``: ``σ_perp² = (se(s_c)·|sin ψ|)² + floor²``.  A fit
    whose crossing lies beyond an end of the run gives the half-plane beyond the
    boresight through that end (:func:`localize.fitting.edge_bound`).
    """
    h, u, o, xy, s_all = edge_frame(g)
    psi = g.offset()
    sin_psi = abs(math.sin(psi))
    if sin_psi < 0.1:
        return reject(g, "boresight along the edge: no lobe crossing")
    phi = h + psi
    build = edge_builder(g, st, o, u, phi, sin_psi)
    bound = edge_bound(g, st, o, u, phi, sin_psi)
    lo, hi = float(s_all.min()), float(s_all.max())
    model = _LobeModel(o, u, phi, st.gain, xy[g.valid], g.rss[g.valid])
    y_all = model.rss
    s_valid = s_all[g.valid]
    n = int(y_all.size)
    if n == 0:
        return reject(g, "no readings")
    length = max(hi - lo, 1e-3)
    i_raw = int(np.argmax(y_all))
    lobe = _lobe_readings(s_valid, y_all, i_raw, spacing(g, s_all))
    if int(lobe.sum()) < 4:
        return reject(g, f"too few readings in the main lobe ({int(lobe.sum())})",
                      n_readings=n, n_fit=int(lobe.sum()))
    bounds = ([-np.inf, lo - 2.0 * length, 0.05], [np.inf, hi + 2.0 * length, 1000.0])
    try:
        res, lobe = _fit_lobe(model, lobe, s_valid, bounds, st)
        side = _two_lobes(model, res, s_valid, spacing(g, s_all), bounds, st)
    except (ValueError, np.linalg.LinAlgError):
        return reject(g, "fit failed", n_readings=n)
    if side is not None:
        return reject(g, side, n_readings=n, n_fit=int(lobe.sum()), peak=float(res.x[1]),
                      params=tuple(map(float, res.x)))
    return accept(g, st, res, build, n=n, n_fit=int(lobe.sum()), lo=lo, hi=hi,
                  straight=(s_valid[lobe], y_all[lobe]), positions=model.positions[lobe],
                  bound=bound)


def _fit_lobe(model: _LobeModel, lobe: np.ndarray, s_valid: np.ndarray,
              bounds: tuple[Any, Any], st: PeakOptions) -> tuple[OptimizeResult, np.ndarray]:
    """The lobe model fitted on the readings ``lobe`` from its grid start; readings the
    fitted model puts beyond ``lobe_window`` are dropped and the fit redone once."""
    res = model.fit(lobe, model.start(lobe, s_valid[lobe]), bounds, st)
    inside = np.zeros_like(lobe)
    inside[lobe] = np.abs(model.parts(res.x, lobe)[2]) <= st.lobe_window
    if int(inside.sum()) >= 4 and not np.array_equal(inside, lobe):
        lobe = inside
        res = model.fit(lobe, res.x, bounds, st)
    return res, lobe


def _worst(model: _LobeModel, res: OptimizeResult) -> tuple[float, int] | None:
    """The fitted lobe's largest sidelobe-envelope excess over all readings, and where."""
    n = model.rss.size
    _, r2_all, x_all = model.parts(res.x, np.ones(n, dtype=bool))
    return sidelobe_worst(model.rss, float(res.x[0]) - DB10 * np.log(r2_all), x_all)


def _two_lobes(model: _LobeModel, res: OptimizeResult, s_valid: np.ndarray, step: float,
               bounds: tuple[Any, Any], st: PeakOptions) -> str | None:
    """Why the fitted lobe ``res`` is not the emitter's main lobe, or None.

    A reading above the fitted lobe's sidelobe envelope
    (:func:`localize.fitting.sidelobe_excess`) may be the true main lobe, the fitted one
    being its sidelobe; or, under multipath, the main lobe of a reflection (the antenna
    sweeping over a wall's image of the emitter), or a fading crest.  The lobe around
    that reading is fitted too: when it holds fewer than 4 readings it cannot be
    told from a main lobe cut by the sensitivity, and the fitted lobe is refused as
    before; when its own envelope holds the fitted lobe, the fitted lobe
    is its sidelobe and is refused; when neither lobe is a sidelobe of the other, they
    are two main lobes, the emitter's and a reflection's, and the emitter's is the one
    of the higher level ``P0`` (a reflection loses power in the wall and travels
    further), so the fitted lobe is refused only when it is the weaker.
    """
    worst = _worst(model, res) if st.sidelobe_check else None
    if worst is None or worst[0] <= st.sidelobe_margin_db:
        return None
    why = (f"a reading {worst[0]:.1f} dB above the sidelobe envelope of the fitted lobe: "
           "the fitted lobe is a sidelobe")
    other = _lobe_readings(s_valid, model.rss, worst[1], step)
    if int(other.sum()) < 4:
        return why
    alt, _ = _fit_lobe(model, other, s_valid, bounds, st)
    alt_worst = _worst(model, alt)
    if alt_worst is None or alt_worst[0] <= st.sidelobe_margin_db:
        return why
    if float(alt.x[0]) > float(res.x[0]):
        return why + f" (two main lobes; the other is {alt.x[0] - res.x[0]:.1f} dB stronger)"
    return None
