"""The narrowband power of a set of propagation paths, seen through the model's antennas.

Notes
-----
A ray tracer gives, for each receiver, paths ``k`` with a complex amplitude ``a_k`` (the
field transfer of an isotropic transmitter and receiver, without the carrier phase), a delay
``τ_k`` and an azimuth of arrival ``φ_k`` (world frame: the direction the path comes from,
seen from the receiver).  A receiver whose antenna points along ``β`` hears the coherent sum

    Pr = Pt · |Σ_k a_k · g(φ_k − β) · exp(−j2πf·τ_k)|²

where ``g`` is the antenna's field pattern: ``g(θ) = √G · sinc(G·θ)``, the signed square root
of the power pattern ``G·sinc²(G·θ)`` of ``docs/model.md`` (a uniform aperture's; the sign
flips from lobe to lobe), ``G = 10^(gain_dbi/10)``, and ``g = 1`` for an omni antenna.  The
pattern is applied in azimuth only, as the model's antenna is a planar one.  Since ``g`` is
applied after the solve, one isotropic solve serves every heading and both antennas.

With a single line-of-sight path, ``|a|² = (λ/4πd)²`` and this is the Friis power of
:func:`studies.sim.rf.received_power_dbm` exactly.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .rf import wrap_angle

__all__ = ["coherent_power_dbm", "field_pattern", "phased"]


def field_pattern(theta: ArrayLike, gain_dbi: float) -> np.ndarray:
    """The antenna's signed field gain ``√G·sinc(G·θ)`` (1 for ``gain_dbi == 0``).

    Its square in dB is :func:`studies.sim.rf.antenna_gain_dbi` (away from the nulls, where
    this is about 1e-17 instead of 0).

    Examples
    --------
    >>> g = field_pattern([0.0, 0.1], 8.0)
    >>> [round(float(v), 4) for v in 20 * np.log10(np.abs(g))]
    [8.0, 1.3002]
    """
    t = np.asarray(theta, dtype=float)
    if gain_dbi == 0.0:
        return np.ones_like(t)
    g_lin = 10.0 ** (gain_dbi / 10.0)
    return np.sqrt(g_lin) * np.sinc(g_lin * np.asarray(wrap_angle(t)))


def phased(a: np.ndarray, tau: np.ndarray, freq_hz: float, valid: np.ndarray) -> np.ndarray:
    """``a·exp(−j2πfτ)`` where ``valid``, 0 elsewhere: the paths' carrier phase put back."""
    return np.where(valid, a * np.exp(-2j * np.pi * freq_hz * np.where(valid, tau, 0.0)), 0.0)


def coherent_power_dbm(amplitude: np.ndarray, azimuth: np.ndarray, boresight: ArrayLike, *,
                       pt_dbm: float, gain_dbi: float) -> np.ndarray:
    """The coherent narrowband power (dBm) of each receiver's paths through an antenna.

    Parameters
    ----------
    amplitude
        ``(n, p)`` complex path amplitudes with the carrier phase (:func:`phased`), 0 for
        padding.
    azimuth
        ``(n, p)`` azimuths of arrival, radians, world frame.
    boresight
        ``(n,)`` or ``(n, k)`` antenna directions, radians, world frame.
    pt_dbm
        Transmit power, dBm.
    gain_dbi
        Peak gain of the receiving antenna, dBi (0: omni).

    Returns
    -------
    ndarray
        ``boresight``'s shape; ``-inf`` where no path arrives or the paths cancel exactly.

    Examples
    --------
    Two equal paths in phase add 6 dB, in antiphase cancel:

    >>> a = np.array([[1e-3, 1e-3], [1e-3, -1e-3]], dtype=complex)
    >>> p = coherent_power_dbm(a, np.zeros((2, 2)), np.zeros(2), pt_dbm=0.0, gain_dbi=0.0)
    >>> [round(float(v), 2) for v in p]
    [-53.98, -inf]
    """
    b = np.asarray(boresight, dtype=float)
    flat = b.reshape(b.shape[0], -1)  # (n, k)
    g = field_pattern(azimuth[:, None, :] - flat[:, :, None], gain_dbi)  # (n, k, p)
    total = np.einsum("nkp,np->nk", g, amplitude)
    with np.errstate(divide="ignore"):
        power = pt_dbm + 10.0 * np.log10(np.abs(total) ** 2)
    return power.reshape(b.shape)
