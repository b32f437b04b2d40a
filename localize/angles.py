"""Angle helpers shared by the segmenter and the peak fits."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["circular_mean", "wrap_angle"]


def wrap_angle(a: float | np.ndarray) -> np.ndarray:
    """``a`` wrapped to ``[-π, π)``, as a float array (0-d for a scalar)."""
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def circular_mean(a: np.ndarray) -> float:
    """The mean direction of the angles ``a``, radians."""
    return float(math.atan2(float(np.mean(np.sin(a))), float(np.mean(np.cos(a)))))
