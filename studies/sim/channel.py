"""The random channel of the simulator: correlated shadowing and a transient emitter.

Notes
-----
Shadowing is a zero-mean Gaussian field in dB with an exponential correlation
``ρ(r) = exp(−r / ℓ)`` (the Gudmundson model), built as a sum of cosines with random wave
vectors (random Fourier features, :class:`ShadowingField`).  A transient emitter switches
between on and off as a two-state continuous-time Markov chain (:func:`emitter_off`).
"""

from __future__ import annotations

import math

import numpy as np

from geometry.errors import InputError, describe

from .checks import finite_number

__all__ = ["DROPOUT_MEAN_OFF_S", "SHADOWING_FEATURES", "ShadowingField", "emitter_off"]

#: Mean length of the emitter's silent runs, seconds.
DROPOUT_MEAN_OFF_S = 2.0
#: Number of cosines in the shadowing field.
SHADOWING_FEATURES = 1024

_CHUNK = 4096  # positions per block when evaluating the shadowing field


# --------------------------------------------------------------------------- shadowing


class ShadowingField:
    """A stationary Gaussian-like random field in dB with exponential correlation.

    ``f(p) = σ·√(2/M)·Σ_j cos(k_j·p + φ_j)`` with ``φ_j`` uniform in [0, 2π) and wave
    vectors ``k_j`` drawn from the spectral density of ``exp(−r/ℓ)`` in the plane, a
    bivariate Cauchy law: ``k = z/(ℓ·|g|)``, ``z ~ N(0, I₂)``, ``g ~ N(0, 1)``.  Then
    ``E f = 0``, ``Var f = σ²`` at every point and ``corr(f(p), f(p + r)) → exp(−|r|/ℓ)``
    as M grows (error about 1/√M).  Since each cosine averages ``1/2`` when squared, the
    spatial standard deviation of one field over a region much larger than ℓ is σ too.
    Evaluating it costs ``O(M)`` per position, with no grid and no matrix factorisation.

    Parameters
    ----------
    sigma_db
        Standard deviation, dB, >= 0.
    corr_m
        Correlation length ℓ, metres, > 0.
    rng
        Generator (or seed) of the wave vectors and phases.
    n_features
        M, the number of cosines.

    Examples
    --------
    >>> field = ShadowingField(3.0, 5.0, rng=0)
    >>> field(np.zeros((4, 2))).shape
    (4,)
    """

    def __init__(self, sigma_db: float, corr_m: float, rng: np.random.Generator | int,
                 n_features: int = SHADOWING_FEATURES) -> None:
        self.sigma_db = finite_number("ShadowingField", "sigma_db", sigma_db, low=0.0)
        self.corr_m = finite_number("ShadowingField", "corr_m", corr_m, low=0.0, strict=True)
        if int(n_features) < 1:
            raise InputError("ShadowingField", "n_features", "an integer >= 1",
                             describe(n_features))
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        m = int(n_features)
        z = gen.standard_normal((m, 2))
        g = np.abs(gen.standard_normal(m))
        g = np.maximum(g, np.finfo(float).tiny)
        self.wavevectors = z / (self.corr_m * g[:, None])
        self.phases = gen.uniform(0.0, 2.0 * np.pi, m)
        self._amp = self.sigma_db * math.sqrt(2.0 / m)

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """Field values (dB) at positions ``xy`` of shape ``(..., 2)``."""
        p = np.asarray(xy, dtype=float)
        flat = p.reshape(-1, 2)
        out = np.empty(flat.shape[0])
        for c0 in range(0, flat.shape[0], _CHUNK):
            arg = flat[c0:c0 + _CHUNK] @ self.wavevectors.T + self.phases
            out[c0:c0 + _CHUNK] = self._amp * np.cos(arg).sum(axis=1)
        return out.reshape(p.shape[:-1])


# --------------------------------------------------------------------------- dropouts


def emitter_off(times: np.ndarray, dropout: float, rng: np.random.Generator,
                mean_off_s: float = DROPOUT_MEAN_OFF_S) -> np.ndarray:
    """Whether a transient emitter is silent at each time.

    A two-state continuous-time Markov chain started in its stationary state at ``t = 0``:
    exponential off-runs of mean ``mean_off_s`` and on-runs of mean
    ``mean_off_s·(1 − dropout)/dropout``, so it is off a fraction ``dropout`` of the time.

    Parameters
    ----------
    times
        Times (s), >= 0, any shape and order.
    dropout
        Fraction of the time off, in [0, 1); 0 draws nothing and returns all False.
    rng
        Generator of the chain.
    mean_off_s
        Mean off-run, seconds, > 0.

    Returns
    -------
    ndarray of bool
        True where the emitter is off, same shape as ``times``.

    Examples
    --------
    >>> off = emitter_off(np.arange(0.0, 1000.0, 0.5), 0.25, np.random.default_rng(0))
    >>> bool(0.1 < off.mean() < 0.4)
    True
    """
    t = np.asarray(times, dtype=float)
    p = finite_number("emitter_off", "dropout", dropout, low=0.0, high=1.0)
    if p == 0.0 or t.size == 0:
        return np.zeros(t.shape, dtype=bool)
    mean_off = finite_number("emitter_off", "mean_off_s", mean_off_s, low=0.0, strict=True)
    mean_on = mean_off * (1.0 - p) / p
    t_end = float(t.max())
    off0 = bool(rng.random() < p)
    # Alternating run lengths, first run in the initial state; with exponential runs the
    # first one needs no length-biasing (memoryless), so this is the stationary chain.
    means = np.array([mean_off, mean_on]) if off0 else np.array([mean_on, mean_off])
    ends: list[np.ndarray] = []
    reached = 0.0
    batch = max(16, 2 * int(t_end / (mean_on + mean_off)) + 16)
    while reached <= t_end:
        runs = rng.exponential(1.0, size=2 * batch) * np.tile(means, batch)
        block = reached + np.cumsum(runs)
        ends.append(block)
        reached = float(block[-1])
    boundary = np.concatenate(ends)
    run = np.searchsorted(boundary, t, side="right")  # index of the run holding each time
    return (run % 2 == 0) == off0
