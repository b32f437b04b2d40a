"""The Cramér–Rao bound of the free-space model on one log: how well any unbiased
estimator could place the emitter from the readings the log holds.

The model of a reading ``i`` (receiver at ``p_i``, boresight ``b_i`` = logged yaw +
antenna offset), with the emitter at ``e = (x, y)`` and the level ``L`` unknown (transmit
power, wavelength and calibration in one dB constant shared by every receiver of the log)::

    μ_i(x, y, L) = L + Gr(θ_i) − 20·log10(d_i),   d_i = |e − p_i|,
    θ_i = atan2(y − p_iy, x − p_ix) − b_i,
    r_i = μ_i + n_i,   n_i ~ N(0, σ²) white.

``Gr`` is 0 for an omni antenna and the sinc² pattern of :func:`studies.sim.rf.antenna_gain_dbi`
for a directional one, ``Gr(θ) = 10·log10(G·sinc²(G·θ))``, ``G = 10^(gain_dbi/10)``.

With ``k = 20/ln 10``, ``u = G·θ`` and ``Gr'(θ) = k·G·(π·cot(π·u) − 1/u)`` (0 at ``u = 0``),
the Jacobian rows are::

    ∂μ_i/∂x = (−k·Δx_i − Gr'(θ_i)·Δy_i) / d_i²
    ∂μ_i/∂y = (−k·Δy_i + Gr'(θ_i)·Δx_i) / d_i²
    ∂μ_i/∂L = 1,                                  Δ = e − p_i,

the Fisher information is ``F = JᵀJ / σ²`` (3 × 3) and the bound on the covariance of any
unbiased estimate of the position is the 2 × 2 position block of ``F⁻¹`` (the level is a
nuisance parameter, so the bound is the Schur complement, larger than with ``L`` known).
Only the readings present in the log count: what the absence of a reading says (the
power fell below the sensitivity) is left out, so this is the bound of the readings
heard.

The issue's "within reach of 2 m" for a trial is ``sqrt(trace(CRB)) <= 2 m``
(:func:`within_reach`): the bound's RMS position error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from geometry.errors import InputError, describe
from localize import RssLog

from .sim.rf import wrap_angle

__all__ = ["LOG_SLOPE_DB", "crb_position", "fisher_information", "log_readings",
           "reach_m", "within_reach"]

#: ``k = 20/ln 10``: the slope of ``20·log10(d)`` against ``ln d``, dB.
LOG_SLOPE_DB = 20.0 / math.log(10.0)

# Below this |u| = |G·θ| the pattern's log-slope π·cot(πu) − 1/u is taken from its series.
_SERIES_U = 1e-4


def log_readings(log: RssLog | Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The present readings of a log: logged positions ``(n, 2)``, boresights ``(n,)``
    (yaw + offset, radians) and readings ``(n,)`` dBm.

    ``log`` is a :class:`localize.RssLog` or the columns :func:`studies.sim.simulate_log`
    returns (``x``, ``y``, ``yaw``, ``offset``, ``rss_dbm``); NaN readings are dropped."""
    if isinstance(log, RssLog):
        x, y, yaw, off, rss = log.x, log.y, log.yaw, log.offset, log.rss
    elif isinstance(log, Mapping):
        missing = [c for c in ("x", "y", "yaw", "offset", "rss_dbm") if c not in log]
        if missing:
            raise InputError("crb", "log", "columns x, y, yaw, offset, rss_dbm",
                             f"no column {missing[0]!r}")
        x, y, yaw, off, rss = (np.asarray(log[c], dtype=float)
                               for c in ("x", "y", "yaw", "offset", "rss_dbm"))
    else:
        raise InputError("crb", "log", "an RssLog or a mapping of columns", describe(log))
    keep = np.isfinite(rss)
    xy = np.stack([np.asarray(x, dtype=float)[keep], np.asarray(y, dtype=float)[keep]], axis=-1)
    bore = (np.asarray(yaw, dtype=float) + np.asarray(off, dtype=float))[keep]
    return xy, bore, np.asarray(rss, dtype=float)[keep]


def _pattern_slope(theta: np.ndarray, gain_dbi: float) -> np.ndarray:
    """``dGr/dθ`` of the sinc² pattern, dB per radian (0 everywhere for omni)."""
    if gain_dbi == 0.0:
        return np.zeros_like(theta)
    g = 10.0 ** (gain_dbi / 10.0)
    u = g * np.asarray(wrap_angle(theta))
    small = np.abs(u) < _SERIES_U
    safe = np.where(small, 1.0, u)  # keeps cot and 1/u finite off the series branch
    with np.errstate(divide="ignore", invalid="ignore"):
        exact = np.pi / np.tan(np.pi * safe) - 1.0 / safe
    series = -(np.pi ** 2) * u / 3.0 - (np.pi ** 4) * u ** 3 / 45.0
    return LOG_SLOPE_DB * g * np.where(small, series, exact)


def _checked(sigma_db: float, gain_dbi: float) -> tuple[float, float]:
    """σ and the gain as floats; an :class:`InputError` when unusable."""
    try:
        sigma, gain = float(sigma_db), float(gain_dbi)
    except (TypeError, ValueError):
        raise InputError("crb", "sigma_db, gain_dbi", "numbers",
                         f"{describe(sigma_db)}, {describe(gain_dbi)}") from None
    if not math.isfinite(sigma) or sigma <= 0.0:
        raise InputError("crb", "sigma_db", "a standard deviation > 0 dB", describe(sigma_db))
    if not math.isfinite(gain) or gain < 0.0:
        raise InputError("crb", "gain_dbi", "a gain >= 0 dBi", describe(gain_dbi))
    return sigma, gain


def fisher_information(rx_xy: ArrayLike, boresight: ArrayLike, emitter_xy: ArrayLike,
                       sigma_db: float, *, gain_dbi: float = 0.0) -> np.ndarray:
    """The 3 × 3 Fisher information of ``(x, y, L)`` for readings at ``rx_xy``.

    Parameters
    ----------
    rx_xy
        ``(n, 2)`` receiver positions, metres, map frame.
    boresight
        ``(n,)`` boresight directions, radians (unused for omni).
    emitter_xy
        The true emitter position ``(x, y)``, where the information is evaluated.
    sigma_db
        Standard deviation of the white reading noise, dB, > 0.
    gain_dbi
        Peak gain of the directional antennas, dBi; 0 for omni.

    Returns
    -------
    ndarray
        ``F = JᵀJ / σ²`` with the Jacobian of the module notes, rows and columns
        ``(x, y, L)``.
    """
    sigma, gain = _checked(sigma_db, gain_dbi)
    p = np.asarray(rx_xy, dtype=float).reshape(-1, 2)
    e = np.asarray(emitter_xy, dtype=float).reshape(2)
    delta = e[None, :] - p
    d2 = np.maximum(np.sum(delta ** 2, axis=1), 1e-12)
    theta = np.arctan2(delta[:, 1], delta[:, 0]) - np.asarray(boresight, dtype=float).reshape(-1)
    slope = _pattern_slope(theta, gain)
    jac = np.empty((p.shape[0], 3))
    jac[:, 0] = (-LOG_SLOPE_DB * delta[:, 0] - slope * delta[:, 1]) / d2
    jac[:, 1] = (-LOG_SLOPE_DB * delta[:, 1] + slope * delta[:, 0]) / d2
    jac[:, 2] = 1.0
    return jac.T @ jac / sigma ** 2


def crb_position(log: RssLog | Mapping[str, Any], emitter_xy: ArrayLike, sigma_db: float, *,
                 gain_dbi: float = 0.0) -> np.ndarray:
    """The Cramér–Rao bound on the emitter position from one log (module notes).

    Parameters
    ----------
    log
        A :class:`localize.RssLog` or the columns of :func:`studies.sim.simulate_log`; its
        present readings, at their logged poses, are the data.
    emitter_xy
        The true emitter position, metres.
    sigma_db
        White noise of a reading, dB (a benchmark passes ``sqrt(noise² + shadowing²)``).
    gain_dbi
        Peak gain of the directional antennas (the plan's ``sensing.gain_dbi``); 0 omni.

    Returns
    -------
    ndarray
        ``(2, 2)`` position block of ``F⁻¹``, m²; every entry ``inf`` when the readings
        cannot determine ``(x, y, L)`` (fewer than three, or a singular ``F``).

    Examples
    --------
    Eight omni readings on a 5 m circle around the emitter, σ = 0.5 dB: the bound is
    ``σ²·2R²/(n·k²)·I`` with ``k = 20/ln 10``.

    >>> a = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)
    >>> cols = {"x": 5 * np.cos(a), "y": 5 * np.sin(a), "yaw": np.zeros(8),
    ...         "offset": np.zeros(8), "rss_dbm": np.full(8, -40.0)}
    >>> crb = crb_position(cols, (0.0, 0.0), 0.5)
    >>> bool(np.allclose(crb, 0.25 * 2 * 25 / (8 * LOG_SLOPE_DB ** 2) * np.eye(2)))
    True
    """
    _checked(sigma_db, gain_dbi)
    xy, bore, _ = log_readings(log)
    if xy.shape[0] < 3:
        return np.full((2, 2), np.inf)
    fisher = fisher_information(xy, bore, emitter_xy, sigma_db, gain_dbi=gain_dbi)
    # Scale to unit diagonal before judging rank: x, y and L have very different units.
    scale = 1.0 / np.sqrt(np.maximum(np.diag(fisher), 1e-300))
    unit = fisher * scale[:, None] * scale[None, :]
    if np.linalg.cond(unit) > 1e12:
        return np.full((2, 2), np.inf)
    inv = np.linalg.inv(unit) * scale[:, None] * scale[None, :]
    block = inv[:2, :2]
    return 0.5 * (block + block.T)


def reach_m(crb: ArrayLike) -> float:
    """The bound's RMS position error ``sqrt(trace(CRB))``, metres (inf when unbounded)."""
    c = np.asarray(crb, dtype=float)
    tr = float(c[0, 0] + c[1, 1])
    return math.sqrt(tr) if math.isfinite(tr) and tr >= 0.0 else math.inf


def within_reach(crb: ArrayLike, radius_m: float = 2.0) -> bool:
    """Whether the bound puts the emitter within reach of ``radius_m``:
    ``sqrt(trace(CRB)) <= radius_m``.

    Examples
    --------
    >>> within_reach(np.diag([1.0, 2.0])), within_reach(np.diag([3.0, 2.0]))
    (True, False)
    """
    return reach_m(crb) <= radius_m
