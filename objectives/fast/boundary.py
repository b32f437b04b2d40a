"""The free area's boundary ∂M as oriented segments, and a vectorised point-in-M test."""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ["FreeBoundary"]


class FreeBoundary:
    """∂M as segments oriented with M on their left, and the slab point-in-polygon test.

    Parameters
    ----------
    free
        The free area M (a Polygon or MultiPolygon, holes allowed).
    tol
        Distance below which two things coincide; the segments' boxes are inflated by it.

    Attributes
    ----------
    a, d, b
        (n, 2) start, direction (``b − a``) and end of every segment; zero-length
        segments are dropped.  Exteriors run counter-clockwise, holes clockwise.
    n
        Number of segments.
    length
        (n,) segment lengths.
    box
        (n, 4) ``x0, y0, x1, y1`` of each segment, inflated by ``tol``.
    """

    def __init__(self, free: shapely.Geometry, tol: float) -> None:
        free = shapely.orient_polygons(free)  # exteriors CCW, holes CW: M on the left
        starts, ends = [], []
        for poly in shapely.get_parts(free):
            for ring in [poly.exterior, *poly.interiors]:
                pts = np.asarray(ring.coords, dtype=float)[:, :2]
                a, b = pts[:-1], pts[1:]
                keep = np.hypot(*(b - a).T) > 0
                starts.append(a[keep])
                ends.append(b[keep])
        a = np.concatenate(starts)
        b = np.concatenate(ends)
        self.a = a
        self.d = b - a
        self.b = b
        self.n = len(a)
        self.length = np.hypot(self.d[:, 0], self.d[:, 1])
        ylo = np.minimum(a[:, 1], b[:, 1])
        yhi = np.maximum(a[:, 1], b[:, 1])
        self._setup_slabs(a, b, ylo, yhi)
        bx0 = np.minimum(a[:, 0], b[:, 0])
        bx1 = np.maximum(a[:, 0], b[:, 0])
        self.box = np.stack([bx0 - tol, ylo - tol, bx1 + tol, yhi + tol], axis=1)

    def _setup_slabs(self, a: np.ndarray, b: np.ndarray, ylo: np.ndarray, yhi: np.ndarray
                     ) -> None:
        """y-slabs between distinct vertex ordinates, each with the segments spanning it."""
        ys = np.unique(np.concatenate([a[:, 1], b[:, 1]]))
        span = (ylo[None, :] <= ys[:-1, None]) & (yhi[None, :] >= ys[1:, None])
        width = max(1, int(span.sum(axis=1).max()) if len(ys) > 1 else 1)
        n_slab = max(len(ys) - 1, 0)
        # Column j of slab i: x = x0 + (y − y0)·k of the j-th spanning segment; unused
        # columns never lie right of a point (x0 = −inf).
        sx0 = np.full((width, n_slab), -np.inf)
        sy0 = np.zeros((width, n_slab))
        sk = np.zeros((width, n_slab))
        for i in range(n_slab):
            idx = np.flatnonzero(span[i])
            sx0[:len(idx), i] = a[idx, 0]
            sy0[:len(idx), i] = a[idx, 1]
            sk[:len(idx), i] = self.d[idx, 0] / self.d[idx, 1]
        self._slab_y = ys
        self._slab_x0, self._slab_y0, self._slab_k = sx0, sy0, sk

    def contains(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Point in M (crossing number over the slab's segments); for points off ∂M only.

        Examples
        --------
        >>> square = shapely.box(0.0, 0.0, 2.0, 2.0)
        >>> FreeBoundary(square, 1e-9).contains(np.array([1.0, 3.0]), np.array([1.0, 1.0]))
        array([ True, False])
        """
        ys = self._slab_y
        if len(ys) < 2:
            return np.zeros(len(px), dtype=bool)
        i = np.searchsorted(ys, py, side="right") - 1
        valid = (i >= 0) & (i < len(ys) - 1)
        i = np.clip(i, 0, len(ys) - 2)
        odd = np.zeros(len(px), dtype=bool)
        for x0, y0, k in zip(self._slab_x0, self._slab_y0, self._slab_k):
            odd ^= x0[i] + (py - y0[i]) * k[i] > px
        return valid & odd
