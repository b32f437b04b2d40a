"""Radio model of the validation simulator: Friis power, the sinc² pattern, readings.

Notes
-----
Everything here is a pure, vectorised numpy function.  Units are SI: metres, radians,
hertz, dBm and dBi.  The model is the one of ``docs/model.md``:
``Pr = Pt + Gt + Gr(θ) + 20·log10(λ/(4πd))`` with an isotropic emitter (``Gt = 0``),
``λ = c/f``, and ``Gr(θ) = 10·log10(G·sinc²(G·θ))``, ``G = 10^(gain_dbi/10)``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from geometry.errors import SensingError, describe
from geometry.sensing import DEFAULT_THRESHOLD_DBM, SPEED_OF_LIGHT

__all__ = [
    "MIN_DISTANCE",
    "wavelength",
    "wrap_angle",
    "antenna_gain_dbi",
    "received_power_dbm",
    "observe",
]

#: Distances below this (metres) are clamped to it in :func:`received_power_dbm`, so that a
#: receiver sitting exactly on the emitter gets a large but finite power.
MIN_DISTANCE = 1e-6

# A pattern value G·θ within this many ulps of a non-zero integer is treated as an exact null.
_NULL_ULPS = 16.0


def _scalar_or_array(value: np.ndarray) -> np.ndarray | float:
    """Return 0-d results as numpy scalars and anything else unchanged."""
    return value[()] if value.ndim == 0 else value


def _check_finite(owner: str, name: str, value: float) -> float:
    """``value`` as a float; a :class:`SensingError` naming ``owner`` and ``name`` if it is
    not a finite number."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise SensingError(owner, name, "a finite number", describe(value)) from None
    if not math.isfinite(number):
        raise SensingError(owner, name, "a finite number", describe(value))
    return number


def wavelength(freq_hz: ArrayLike) -> np.ndarray | float:
    """Free-space wavelength ``λ = c/f``.

    Parameters
    ----------
    freq_hz
        Frequency or array of frequencies, Hz, each finite and > 0.

    Returns
    -------
    float or ndarray
        Wavelength in metres, same shape as ``freq_hz``.

    Raises
    ------
    SensingError
        If any frequency is not finite or not positive.

    Examples
    --------
    >>> round(float(wavelength(1.4e9)), 6)
    0.214137
    """
    f = np.asarray(freq_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise SensingError("wavelength", "freq_hz", "a frequency > 0 Hz", describe(freq_hz))
    return _scalar_or_array(SPEED_OF_LIGHT / f)


def wrap_angle(angle: ArrayLike) -> np.ndarray | float:
    """Wrap angles (radians) to ``[-π, π)``.

    Examples
    --------
    >>> round(float(wrap_angle(1.5 * math.pi)), 6)
    -1.570796
    """
    a = np.asarray(angle, dtype=float)
    return _scalar_or_array((a + np.pi) % (2.0 * np.pi) - np.pi)


def antenna_gain_dbi(theta: ArrayLike, gain_dbi: float) -> np.ndarray | float:
    """Receiver gain ``Gr(θ) = 10·log10(G·sinc²(G·θ))`` dBi, ``G = 10^(gain_dbi/10)``.

    Parameters
    ----------
    theta
        Angle(s) between the boresight and the line of sight, radians; wrapped to
        ``[-π, π]`` before use, so ``θ`` and ``θ + 2π`` give the same gain.
    gain_dbi
        Peak gain, dBi, ``>= 0``.  ``0`` is an omnidirectional antenna: the result is
        ``0.0`` everywhere.

    Returns
    -------
    float or ndarray
        Gain in dBi, same shape as ``theta``.  The peak (``θ = 0``) is ``gain_dbi``.  At the
        nulls, where ``G·θ`` is a non-zero integer (up to a few ulps of rounding, so that
        ``θ = k/G`` computed in floating point counts), the gain is ``-inf``.  No numpy
        warning escapes.

    Raises
    ------
    SensingError
        If ``gain_dbi`` is negative or not finite.

    Notes
    -----
    ``sinc(x) = sin(πx)/(πx)`` (numpy's normalised sinc) is evaluated after reducing ``x`` to
    its distance from the nearest integer, which is exact in floating point; this is the same
    function as ``np.sinc`` but accurate near the nulls, where ``np.sinc`` returns rounding
    noise (``np.sinc(1.0)`` is ``3.9e-17``, not 0).

    Examples
    --------
    >>> float(antenna_gain_dbi(0.0, 8.0))
    8.0
    >>> float(antenna_gain_dbi(1.0 / 10 ** 0.8, 8.0))  # the first null, θ = 1/G
    -inf
    """
    gain = _check_finite("antenna_gain_dbi", "gain_dbi", gain_dbi)
    if gain < 0:
        raise SensingError("antenna_gain_dbi", "gain_dbi", "a gain >= 0 dBi",
                           describe(gain_dbi))
    t = np.asarray(theta, dtype=float)
    if gain == 0.0:
        return _scalar_or_array(np.where(np.isnan(t), np.nan, 0.0))
    g_lin = 10.0 ** (gain / 10.0)
    x = g_lin * np.asarray(wrap_angle(t))
    k = np.rint(x)
    frac = x - k  # exact: x and k are within a factor of two (or k == 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        sinc = np.where(x == 0.0, 1.0, np.sin(np.pi * frac) / (np.pi * x))
        null = (k != 0.0) & (np.abs(frac) <= _NULL_ULPS * np.finfo(float).eps * np.abs(x))
        sinc = np.where(null, 0.0, sinc)
        value = 10.0 * np.log10(g_lin * sinc * sinc)
    return _scalar_or_array(value)


def received_power_dbm(
    rx_xy: ArrayLike,
    emitter_xy: ArrayLike,
    *,
    pt_dbm: float,
    freq_hz: float,
    boresight: ArrayLike | None = None,
    gain_dbi: float = 0.0,
) -> np.ndarray | float:
    """Noise-free received power from the Friis equation.

    ``Pr = Pt + 0 + Gr(θ) + 20·log10(λ/(4πd))``: the emitter is isotropic (0 dBi), ``θ`` is
    the angle from the receiver's boresight to the line of sight from receiver to emitter.

    Parameters
    ----------
    rx_xy
        Receiver position(s), array ``(..., 2)``, metres, map frame.
    emitter_xy
        Emitter position(s), array ``(..., 2)``, broadcast against ``rx_xy``.
    pt_dbm
        Transmit power, dBm.
    freq_hz
        Carrier frequency, Hz.
    boresight
        Boresight direction(s) of the receiving antenna, radians in the map frame, broadcast
        against ``rx_xy[..., 0]``.  Required when ``gain_dbi > 0``; ignored (except for
        broadcasting) for an omni antenna.
    gain_dbi
        Peak receiver gain, dBi; ``0`` means omnidirectional.

    Returns
    -------
    float or ndarray
        Power in dBm with shape ``broadcast(rx_xy[..., 0], emitter_xy[..., 0], boresight)``.
        May be ``-inf`` at an antenna null.  Distances below :data:`MIN_DISTANCE` (1e-6 m)
        are clamped to it, so a receiver on the emitter gets a large finite power rather
        than ``+inf``; there the line of sight is undefined and ``θ`` is taken from
        ``atan2(0, 0) = 0``.

    Raises
    ------
    SensingError
        If ``freq_hz``, ``pt_dbm`` or ``gain_dbi`` is unusable, or a directional gain is
        given without a boresight.

    Examples
    --------
    An omni receiver 10 m from a 25 dBm emitter at 1.4 GHz:

    >>> round(float(received_power_dbm((0.0, 0.0), (10.0, 0.0), pt_dbm=25.0,
    ...                                freq_hz=1.4e9)), 3)
    -30.37

    An 8 dBi antenna looking straight at the emitter gains its 8 dB:

    >>> p = received_power_dbm([(0.0, 0.0), (0.0, 5.0)], (10.0, 0.0), pt_dbm=25.0,
    ...                        freq_hz=1.4e9, boresight=0.0, gain_dbi=8.0)
    >>> [round(float(v), 3) for v in p]
    [-22.37, -55.29]
    """
    pt = _check_finite("received_power_dbm", "pt_dbm", pt_dbm)
    lam = float(wavelength(_check_finite("received_power_dbm", "freq_hz", freq_hz)))
    gain = _check_finite("received_power_dbm", "gain_dbi", gain_dbi)
    rx = np.asarray(rx_xy, dtype=float)
    em = np.asarray(emitter_xy, dtype=float)
    if rx.shape[-1:] != (2,) or em.shape[-1:] != (2,):
        raise ValueError("rx_xy and emitter_xy must end in an axis of 2, "
                         f"got {rx.shape} and {em.shape}")
    dx = em[..., 0] - rx[..., 0]
    dy = em[..., 1] - rx[..., 1]
    d = np.maximum(np.hypot(dx, dy), MIN_DISTANCE)
    path = 20.0 * np.log10(lam / (4.0 * np.pi * d))
    if boresight is None:
        if gain != 0.0:
            raise SensingError("received_power_dbm", "boresight",
                               "a boresight direction for a directional antenna", "None")
        gr = np.asarray(antenna_gain_dbi(np.zeros_like(d), gain))
    else:
        theta = np.arctan2(dy, dx) - np.asarray(boresight, dtype=float)
        gr = np.asarray(antenna_gain_dbi(theta, gain))
    return _scalar_or_array(np.asarray(pt + gr + path))


def observe(
    power_dbm: ArrayLike,
    *,
    sensitivity_dbm: float = DEFAULT_THRESHOLD_DBM,
    noise_sigma_db: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> np.ndarray | float:
    """Turn noise-free powers into receiver readings.

    Parameters
    ----------
    power_dbm
        Noise-free received power(s), dBm; ``-inf`` (an antenna null) and NaN allowed.
    sensitivity_dbm
        Receiver sensitivity, dBm: readings below it are missing.
    noise_sigma_db
        Standard deviation of the additive Gaussian noise, dB, ``>= 0``.
    rng
        ``numpy.random.Generator`` or integer seed; required when ``noise_sigma_db > 0``.
        One normal draw is taken per element of ``power_dbm`` (in C order), whatever its
        value, so the same seed and shape give the same noise.

    Returns
    -------
    float or ndarray
        Readings in dBm, same shape as ``power_dbm``, NaN where missing.

    Notes
    -----
    The sensitivity threshold is applied to the *noisy* value, as a real receiver would:
    a power just above the sensitivity can be lost to noise and one just below it can be
    read.  ``-inf`` and NaN inputs are always missing.

    Raises
    ------
    SensingError
        If ``noise_sigma_db`` is negative or not finite, or noise is asked for without ``rng``.

    Examples
    --------
    >>> observe([-20.0, -35.0, -np.inf], sensitivity_dbm=-30.0)
    array([-20.,  nan,  nan])
    """
    sens = _check_finite("observe", "sensitivity_dbm", sensitivity_dbm)
    sigma = _check_finite("observe", "noise_sigma_db", noise_sigma_db)
    if sigma < 0:
        raise SensingError("observe", "noise_sigma_db", "a standard deviation >= 0 dB",
                           describe(noise_sigma_db))
    p = np.array(power_dbm, dtype=float)
    if sigma > 0:
        if rng is None:
            raise SensingError("observe", "rng",
                               "a numpy Generator or seed when noise_sigma_db > 0", "None")
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        p = p + gen.normal(0.0, sigma, size=p.shape)
    missing = np.isnan(p) | (p < sens)  # -inf < sens, so nulls are missing too
    p = np.where(missing, np.nan, p)
    return _scalar_or_array(p)
