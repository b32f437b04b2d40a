"""Direction classes of a swarm's observation rectangles, and the triangulability tables.

A robot's parallel edges give parallel bearing lines, so for triangulation they count as
one *direction class*.  A set of rectangles containing a point is folded to its set of
classes (bit masks); the point is in T when two independent classes are present, and in
E_r when two independent classes of robot r are.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from geometry.errors import InputError
from geometry.observations import ANGLE_TIE_RAD

__all__ = ["DirectionClasses", "MAX_RECTS"]

#: Largest number of rectangles a bit mask holds (bit 62 is the arrangement's "on ∂M").
MAX_RECTS = 62
# Class tables: a per-candidate table over class subsets up to this many classes; beyond,
# the triangulability test loops over the classes.
_MAX_LUT_CLASSES = 12


def _angular_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """As geometry.observations.angular_distance: angle between directions modulo π."""
    d = np.mod(a - b, np.pi)
    return np.minimum(d, np.pi - d)


def _pack_bits(flags: np.ndarray) -> np.ndarray:
    """Bool array (..., m), m <= 64, to int64 bit masks (bit j = flags[..., j])."""
    packed = np.packbits(flags, axis=-1, bitorder="little")
    nbytes = packed.shape[-1]
    if nbytes < 8:
        pad = np.zeros(packed.shape[:-1] + (8 - nbytes,), dtype=np.uint8)
        packed = np.concatenate([packed, pad], axis=-1)
    return np.ascontiguousarray(packed).view("<i8")[..., 0]


class DirectionClasses:
    """The rectangles of a swarm (one per edge), their direction classes and fixed tables.

    Parameters
    ----------
    sides
        Edges per robot (3, 4 or 6), in robot order.
    theta_min
        Least angle between two independent bearing lines, radians.

    Attributes
    ----------
    n_rects, n_classes, n_robots
        Rectangles (edges of all robots), direction classes and robots.
    rect_robot, rect_class
        (n_rects,) robot and class of each rectangle; rectangle ``rect_offset[r] + k``
        is edge k of robot r.
    class_robot, class_edge, class_rep
        (n_classes,) robot of each class, its first edge, and that edge's rectangle.

    Notes
    -----
    Within a robot the edges' line directions are ``2πk/n`` apart, so whether two of its
    classes are independent is fixed by the shape.  Across robots it depends on the
    headings and is decided per candidate by :meth:`partners`: angular distance modulo π
    at least θmin (less the reference's tie margin ``ANGLE_TIE_RAD``), tested as
    ``|sin Δh| >= sin θmin``.
    """

    def __init__(self, sides: Sequence[int], theta_min: float) -> None:
        self.sides = list(sides)
        self.n_robots = len(self.sides)
        self.theta_min = theta_min
        self._assign_classes()
        self._setup_independence()
        self._setup_tables()

    def _assign_classes(self) -> None:
        rect_robot, rect_class = [], []
        class_robot, class_edge = [], []
        for r, n in enumerate(self.sides):
            n_cls = n // 2 if n % 2 == 0 else n      # parallel edges share a line direction
            base = len(class_robot)
            for k in range(n):
                rect_robot.append(r)
                rect_class.append(base + k % n_cls)
            for k in range(n_cls):
                class_robot.append(r)
                class_edge.append(k)
        self.n_rects = len(rect_robot)
        if self.n_rects > MAX_RECTS:
            raise InputError("FastEvaluator", "shapes",
                             f"at most {MAX_RECTS} patrol edges in total", f"{self.n_rects}")
        self.rect_robot = np.asarray(rect_robot)
        self.rect_class = np.asarray(rect_class)
        self.class_robot = np.asarray(class_robot)
        self.class_edge = np.asarray(class_edge)
        self.n_classes = len(class_robot)
        self.rect_offset = np.concatenate([[0], np.cumsum(self.sides)])
        self.class_rep = np.array([self.rect_offset[class_robot[j]] + class_edge[j]
                                   for j in range(self.n_classes)])

    def _setup_independence(self) -> None:
        """Within-robot class independence from the shape (line directions 2πk/n apart)."""
        nc = self.n_classes
        class_robot, class_edge = self.class_robot.tolist(), self.class_edge.tolist()
        within = np.zeros((nc, nc), dtype=bool)
        for i in range(nc):
            for j in range(nc):
                if i != j and class_robot[i] == class_robot[j]:
                    n = self.sides[class_robot[i]]
                    diff = 2.0 * math.pi * (class_edge[i] - class_edge[j]) / n
                    within[i, j] = (float(_angular_distance(np.float64(diff), 0.0))
                                    >= self.theta_min - ANGLE_TIE_RAD)
        self._within = within
        self._same_robot = self.class_robot[:, None] == self.class_robot[None, :]
        self._pow2 = 2.0 ** np.arange(nc)
        # The reference's tie rule (geometry.observations.ANGLE_TIE_RAD), in sines.
        self._sin_theta = math.sin(self.theta_min - ANGLE_TIE_RAD)

    def _setup_tables(self) -> None:
        """Rect-mask byte -> class mask, E bits -> robot rows, class mask -> E bits."""
        nr, nc = self.n_rects, self.n_classes
        n_bytes = (nr + 7) // 8
        self._cls_bytes = []
        vals = np.arange(256)
        for byte in range(n_bytes):
            table = np.zeros(256, dtype=np.int64)
            for bit in range(8):
                rect = 8 * byte + bit
                if rect < nr:
                    table |= np.where((vals >> bit) & 1, np.int64(1) << int(self.rect_class[rect]),
                                      np.int64(0))
            self._cls_bytes.append(table)
        # E bits -> (R,) 0/1 rows, for the per-robot jumps.
        self._e_bits_table = None
        if self.n_robots <= 16:
            vals = np.arange(1 << self.n_robots)
            self._e_bits_table = ((vals[:, None] >> np.arange(self.n_robots)) & 1).astype(np.int8)
        # Class mask -> E bits (robot r's bit when two independent classes of r are present).
        self._e_lut = None
        if nc <= 16:
            masks = np.arange(1 << nc, dtype=np.int64)
            e = np.zeros(1 << nc, dtype=np.int64)
            for i in range(nc):
                for j in range(i + 1, nc):
                    if self._within[i, j]:
                        both = ((masks >> i) & 1) & ((masks >> j) & 1)
                        e |= both << int(self.class_robot[i])
            self._e_lut = e

    # ------------------------------------------------------------------ per piece

    def of_rects(self, rect_mask: np.ndarray) -> np.ndarray:
        """Class masks of rectangle masks."""
        out = self._cls_bytes[0][rect_mask & 255]
        for byte in range(1, len(self._cls_bytes)):
            out = out | self._cls_bytes[byte][(rect_mask >> (8 * byte)) & 255]
        return out

    def partners(self, direction: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """(S, NC) bit masks of the classes independent of each class; ``direction`` is
        (cos, sin) of the rectangles' edge headings, each (S, NR)."""
        # Angular distance modulo π >= θmin  <=>  |sin(h_i − h_j)| >= sin θmin.
        ux, uy = direction
        cu, su = ux[:, self.class_rep], uy[:, self.class_rep]            # (S, NC)
        indep = np.abs(su[:, :, None] * cu[:, None, :] - cu[:, :, None] * su[:, None, :]) \
            >= self._sin_theta
        indep = np.where(self._same_robot[None], self._within[None], indep)
        if self.n_classes <= 52:                         # exact in a double
            return (indep @ self._pow2).astype(np.int64)
        return _pack_bits(indep)

    def t_table(self, direction: tuple[np.ndarray, np.ndarray]) -> np.ndarray | None:
        """(S, 2^NC) bool: is a class set triangulable (two independent classes); None
        when there are too many classes for a table."""
        nc = self.n_classes
        if nc > _MAX_LUT_CLASSES:
            return None
        partners = self.partners(direction)
        S = len(direction[0])
        tab = np.zeros((S, 1 << nc), dtype=bool)
        for b in range(nc):
            lo = 1 << b
            sub = np.arange(lo, dtype=np.int64)
            tab[:, lo:2 * lo] = tab[:, :lo] | ((sub[None, :] & partners[:, b:b + 1]) != 0)
        return tab

    def t_loop(self, cls: np.ndarray, partners: np.ndarray) -> np.ndarray:
        """As :meth:`t_table`, class by class: ``partners`` is (P, NC), one row per mask."""
        out = np.zeros(len(cls), dtype=bool)
        for b in range(self.n_classes):
            out |= (((cls >> b) & 1) != 0) & ((cls & partners[:, b]) != 0)
        return out

    def e_bits(self, cls: np.ndarray) -> np.ndarray:
        """Robot bit masks: bit r set when two independent classes of robot r are in ``cls``."""
        if self._e_lut is not None:
            return self._e_lut[cls]
        out = np.zeros(len(cls), dtype=np.int64)
        nc = self.n_classes
        for i in range(nc):
            for j in range(i + 1, nc):
                if self._within[i, j]:
                    both = ((cls >> i) & 1) & ((cls >> j) & 1)
                    out |= both << int(self.class_robot[i])
        return out

    def robot_jumps(self, e_l: np.ndarray, e_r: np.ndarray) -> np.ndarray:
        """(P, R) change of each robot's E membership from the right of a piece to its left."""
        if self._e_bits_table is not None:
            return self._e_bits_table[e_l] - self._e_bits_table[e_r]        # (P, R) int8
        shifts = np.arange(self.n_robots, dtype=np.int64)
        return ((e_l[:, None] >> shifts) & 1) - ((e_r[:, None] >> shifts) & 1)
