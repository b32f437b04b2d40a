"""Line directions modulo π: the angle between two lines, and the tie tolerance."""

from __future__ import annotations

import numpy as np

__all__ = ["ANGLE_TIE_RAD", "angular_distance", "angular_spread", "unit"]

#: Directions closer than this to θmin apart count as exactly θmin apart (independent).
ANGLE_TIE_RAD = 1e-9


def angular_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between line directions ``a`` and ``b`` modulo π, in [0, π/2]."""
    d = np.mod(np.asarray(a) - np.asarray(b), np.pi)
    return np.minimum(d, np.pi - d)


def angular_spread(directions: np.ndarray) -> float:
    """Largest angle modulo π between two of the line ``directions``, in [0, π/2]
    (0 for fewer than two)."""
    phi = np.asarray(directions, dtype=float).reshape(-1)
    if phi.size < 2:
        return 0.0
    return float(angular_distance(phi[:, None], phi[None, :]).max())


def unit(angle: np.ndarray) -> np.ndarray:
    """Unit vectors (..., 2) at the given angles, radians."""
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)
