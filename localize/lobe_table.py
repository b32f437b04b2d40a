"""The directional lobe a bin of readings sees, averaged in dB over a Gaussian spread of
its angle (:mod:`localize.readings_model`): the mean and variance of the sinc² pattern in
dB tabulated by FFT against the spread and |θ|, and their bilinear lookup.

Notes
-----
The lookups run on (points, bins) arrays for every candidate point of the posterior, so
they avoid binary searches: the column of |θ| is a product, and the row of the spread
comes from a uniform index over σ checked against the table's geometric rows, bit for
bit what ``np.interp`` over the rows gives.  The steps between neighbouring columns are
tabulated once, the same differences a bilinear lookup would take.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = ["TABLE_SIGMA", "TABLE_THETA", "TABLE_WIDTH", "lookup", "sigma_index", "sigma_row",
           "smoothed_pattern", "stepped_pattern", "theta_index"]

TABLE_THETA = 8192  # samples of the pattern over a full turn
TABLE_SIGMA = np.r_[0.0, np.geomspace(math.radians(0.05), math.radians(30.0), 40)]
TABLE_WIDTH = TABLE_THETA // 2 + 1  # columns of a pattern table: |θ| from 0 to π
# np.interp's slopes against the row numbers, as it computes them.
_SIGMA_SLOPES = 1.0 / np.diff(TABLE_SIGMA)
_SIGMA_PADDED = np.r_[TABLE_SIGMA, np.inf]
_SIGMA_CELL = 0.5 * float(np.min(np.diff(TABLE_SIGMA)))  # at most one row edge per cell
# The row at or below the start of each cell of _SIGMA_CELL (σ beyond the table: the last).
_SIGMA_GUESS = (np.searchsorted(TABLE_SIGMA, _SIGMA_CELL * np.arange(
    int(TABLE_SIGMA[-1] / _SIGMA_CELL) + 2), side="right") - 1).astype(np.intp)


@lru_cache(maxsize=8)
def smoothed_pattern(gain_dbi: float, floor_db: float) -> tuple[np.ndarray, np.ndarray]:
    """The mean (dBi) and variance (dB²) of the directional gain in dB when the angle
    has a Gaussian spread, tabulated against the spread (``TABLE_SIGMA``, rows) and
    |θ| in [0, π] (columns)."""
    g = 10.0 ** (gain_dbi / 10.0)
    theta = np.linspace(-np.pi, np.pi, TABLE_THETA, endpoint=False)
    db = 10.0 * np.log10(np.maximum(np.sinc(g * theta) ** 2, 10.0 ** (-floor_db / 10.0)) * g)
    # A Gaussian smoothing on the circle is a product in Fourier space (the angle wraps).
    k = np.fft.rfftfreq(TABLE_THETA, d=1.0 / TABLE_THETA)
    kernel = np.exp(-0.5 * (TABLE_SIGMA[:, None] * k[None, :]) ** 2)
    mean = np.fft.irfft(np.fft.rfft(db)[None, :] * kernel, n=TABLE_THETA, axis=1)
    mean2 = np.fft.irfft(np.fft.rfft(db * db)[None, :] * kernel, n=TABLE_THETA, axis=1)
    var = np.maximum(mean2 - mean ** 2, 0.0)
    half = TABLE_THETA // 2  # θ = 0 onwards; the pattern is even in θ
    # |θ| = π wraps to -π: the first column again closes the table.
    mean = np.concatenate([mean[:, half:], mean[:, :1]], axis=1)
    var = np.concatenate([var[:, half:], var[:, :1]], axis=1)
    return np.ascontiguousarray(mean), np.ascontiguousarray(var)


def theta_index(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column and weight of |θ| in a :func:`smoothed_pattern` table.

    Parameters
    ----------
    theta
        Angles from the boresight, radians, in [−π, π].

    Returns
    -------
    j0, wt
        The column at or below |θ| (int64) and the weight of the next one.
    """
    ft = np.abs(theta)
    ft *= (TABLE_THETA // 2) / np.pi
    j0 = ft.astype(np.int64)
    np.minimum(j0, TABLE_THETA // 2 - 1, out=j0)
    ft -= j0
    return j0, ft


def sigma_index(sigma: np.ndarray) -> np.ndarray:
    """The fractional row of each spread: ``np.interp(sigma, TABLE_SIGMA, arange)``, bit
    for bit, without its binary search (a uniform index over σ, cells narrower than any
    gap between rows, gives the row below σ, checked against the table).

    Parameters
    ----------
    sigma
        Spreads of the angle, radians, >= 0.

    Returns
    -------
    ndarray
        Row numbers in [0, 40], float.

    Examples
    --------
    >>> s = np.array([0.0, 1e-4, 0.01, 0.3, 2.0])
    >>> bool(np.array_equal(sigma_index(s), np.interp(s, TABLE_SIGMA, np.arange(41.0))))
    True
    """
    t = _SIGMA_PADDED
    top = TABLE_SIGMA.size - 1
    u = sigma * (1.0 / _SIGMA_CELL)
    np.minimum(u, _SIGMA_GUESS.size - 1, out=u)
    k = _SIGMA_GUESS.take(u.astype(np.intp), mode="clip")
    # The guess may be one row off where σ/cell rounded across a cell's edge.
    k -= t.take(k, mode="clip") > sigma
    k += t.take(k + 1, mode="clip") <= sigma
    kk = np.minimum(k, top - 1)
    fs = sigma - t.take(kk, mode="clip")
    fs *= _SIGMA_SLOPES.take(kk, mode="clip")
    fs += kk
    fs[k >= top] = float(top)
    return fs


def sigma_row(sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat offset of the row below each spread in a :func:`smoothed_pattern` table, and
    the weight of the row above.

    Parameters
    ----------
    sigma
        Spreads of the angle, radians, >= 0.

    Returns
    -------
    offset, weight
        ``row · TABLE_WIDTH`` (int64) and the weight of ``row + 1``.
    """
    fs = sigma_index(sigma)
    i0 = np.minimum(fs.astype(np.int64), TABLE_SIGMA.size - 2)
    fs -= i0
    i0 *= TABLE_WIDTH
    return i0, fs


@lru_cache(maxsize=8)
def stepped_pattern(gain_dbi: float, floor_db: float
                    ) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The two :func:`smoothed_pattern` tables, each flat and with the step from each
    column to the next (the differences a bilinear lookup takes; 0 past the last)."""
    out = []
    for table in smoothed_pattern(gain_dbi, floor_db):
        step = np.zeros_like(table)
        step[:, :-1] = table[:, 1:] - table[:, :-1]
        out.append((table.ravel(), step.ravel()))
    return out[0], out[1]


def lookup(table: tuple[np.ndarray, np.ndarray], row: tuple[np.ndarray, np.ndarray],
           j0: np.ndarray, wt: np.ndarray) -> np.ndarray:
    """Bilinear lookup of a pattern table.

    Parameters
    ----------
    table
        One table of :func:`stepped_pattern` (flat values, flat column steps).
    row
        Flat row offsets and weights of the spreads (:func:`sigma_row`), broadcastable to
        the columns' shape.
    j0, wt
        Columns and weights of |θ| (:func:`theta_index`).

    Returns
    -------
    ndarray
        The tabulated value, of the shape of ``j0``.
    """
    flat, step = table
    base, ws = row
    at = base + j0
    lo = flat.take(at, mode="clip")
    d = step.take(at, mode="clip")
    d *= wt
    lo += d
    at += TABLE_WIDTH
    hi = flat.take(at, mode="clip")
    d = step.take(at, out=d, mode="clip")
    d *= wt
    hi += d
    hi -= lo
    hi *= ws
    hi += lo
    return hi
