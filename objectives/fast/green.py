"""Green's theorem along a straight segment: the one integral every area here is made of."""

from __future__ import annotations

import numpy as np

__all__ = ["segment_integral"]


def segment_integral(ax: np.ndarray, dx: np.ndarray, dy: np.ndarray, t1: np.ndarray | float,
                     t2: np.ndarray | float) -> np.ndarray:
    """∫ x dy along ``a + t·d`` from ``t1`` to ``t2``.

    Notes
    -----
    With ``x(t) = ax + t·dx`` and ``dy = dy·dt`` the integral is
    ``dy · (ax·(t2 − t1) + dx·(t2² − t1²)/2)``.  Summed over the oriented boundary of a
    region it gives the region's area (Green's theorem, ``area = ∮ x dy``).

    Examples
    --------
    >>> float(segment_integral(1.0, 0.0, 2.0, 0.0, 1.0))   # x = 1 while y climbs 2
    2.0
    """
    return dy * (ax * (t2 - t1) + 0.5 * dx * (t2 * t2 - t1 * t1))
