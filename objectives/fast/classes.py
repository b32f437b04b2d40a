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

from .masks import BITS_PER_WORD, RectMasks

__all__ = ["DirectionClasses", "MAX_CLASSES"]

#: Most direction classes a swarm may have: a class set is one int64 mask, sign bit unused
#: (21 triangles or hexagons, 31 squares; the rectangles themselves have no limit).
MAX_CLASSES = 63
# Triangulability: a per-candidate table over class subsets up to this many classes;
# beyond, per-candidate tables over each byte of the class mask.
_MAX_LUT_CLASSES = 12
# E bits: one table over class subsets up to this many classes; beyond, one table per
# window of whole robots' classes, windows of at most _E_WINDOW classes.
_MAX_E_LUT_CLASSES = 16
_E_WINDOW = 12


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
    masks
        The word layout of the rectangle masks (:class:`~objectives.fast.masks.RectMasks`).

    Raises
    ------
    InputError
        More than :data:`MAX_CLASSES` direction classes.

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
        if len(class_robot) > MAX_CLASSES:
            raise InputError("FastEvaluator", "shapes",
                             f"at most {MAX_CLASSES} direction classes in total (a triangle "
                             "or hexagon has 3, a square 2)", f"{len(class_robot)}")
        self.masks = RectMasks(self.n_rects)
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
        # (word, shift, table) for every byte of the rectangle masks that holds a rectangle.
        self._cls_bytes = []
        vals = np.arange(256)
        for word in range(self.masks.words):
            for shift in range(0, BITS_PER_WORD, 8):
                table = np.zeros(256, dtype=np.int64)
                for bit in range(min(8, BITS_PER_WORD - shift)):
                    rect = BITS_PER_WORD * word + shift + bit
                    if rect < nr:
                        table |= np.where((vals >> bit) & 1,
                                          np.int64(1) << int(self.rect_class[rect]), np.int64(0))
                if table.any():
                    self._cls_bytes.append((word, shift, table))
        # E bits -> (R,) 0/1 rows, for the per-robot jumps.
        self._e_bits_table = None
        if self.n_robots <= 16:
            vals = np.arange(1 << self.n_robots)
            self._e_bits_table = ((vals[:, None] >> np.arange(self.n_robots)) & 1).astype(np.int8)
        # Class mask -> E bits (robot r's bit when two independent classes of r are present):
        # one table for few classes, else one per window of whole robots' classes.
        self._e_lut = self._e_table(0, nc) if nc <= _MAX_E_LUT_CLASSES else None
        bounds = []
        first = end = 0
        for r in range(self.n_robots):
            own = np.flatnonzero(self.class_robot == r)
            if own[-1] + 1 - first > _E_WINDOW:
                bounds.append((first, end))
                first = int(own[0])
            end = int(own[-1]) + 1
        bounds.append((first, end))
        # (lowest class, window mask, table) per window.
        self._e_windows = [(lo, (1 << (hi - lo)) - 1, self._e_table(lo, hi)) for lo, hi in bounds]

    def _e_table(self, lo: int, hi: int) -> np.ndarray:
        """E bits of every subset of classes ``lo .. hi − 1`` (whole robots), indexed by
        the subset's mask shifted down by ``lo``."""
        masks = np.arange(1 << (hi - lo), dtype=np.int64)
        e = np.zeros(1 << (hi - lo), dtype=np.int64)
        for i in range(lo, hi):
            for j in range(i + 1, hi):
                if self._within[i, j]:
                    both = ((masks >> (i - lo)) & 1) & ((masks >> (j - lo)) & 1)
                    e |= both << int(self.class_robot[i])
        return e

    # ------------------------------------------------------------------ per piece

    def of_rects(self, rect_mask: np.ndarray) -> np.ndarray:
        """Class masks (P,) of rectangle masks (W, P), laid out as
        :class:`~objectives.fast.masks.RectMasks` lays them out."""
        out = None
        for word, shift, table in self._cls_bytes:
            part = table[(rect_mask[word] >> shift) & 255]
            out = part if out is None else out | part
        return np.zeros(rect_mask.shape[1], dtype=np.int64) if out is None else out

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

    def reach_tables(self, direction: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """(S, K, 256): for byte k of a class mask, the classes independent of some class
        in that byte (K = ceil(NC / 8)); the table-free form of :meth:`t_table`."""
        partners = self.partners(direction)
        S, nc = partners.shape
        n_bytes = (nc + 7) // 8
        reach = np.zeros((S, n_bytes, 256), dtype=np.int64)
        for b in range(nc):
            k, bit = divmod(b, 8)
            lo = 1 << bit
            reach[:, k, lo:2 * lo] = reach[:, k, :lo] | partners[:, b:b + 1]
        return reach

    @staticmethod
    def t_reach(cls: np.ndarray, reach: np.ndarray, s_of: np.ndarray) -> np.ndarray:
        """Whether each class mask is triangulable, by :meth:`reach_tables` of its
        candidate ``s_of``: some class of it is independent of another class of it."""
        n_bytes = reach.shape[1]
        flat = reach.reshape(-1)
        base = s_of * (256 * n_bytes)
        acc = flat[base + (cls & 255)]
        for k in range(1, n_bytes):
            acc = acc | flat[base + (256 * k + ((cls >> (8 * k)) & 255))]
        return (cls & acc) != 0

    def e_bits(self, cls: np.ndarray) -> np.ndarray:
        """Robot bit masks: bit r set when two independent classes of robot r are in ``cls``."""
        if self._e_lut is not None:
            return self._e_lut[cls]
        out = None
        for lo, width, table in self._e_windows:
            part = table[(cls >> lo) & width]
            out = part if out is None else out | part
        return out

    def robot_jumps(self, e_l: np.ndarray, e_r: np.ndarray) -> np.ndarray:
        """(P, R) change of each robot's E membership from the right of a piece to its left."""
        if self._e_bits_table is not None:
            return self._e_bits_table[e_l] - self._e_bits_table[e_r]        # (P, R) int8
        shifts = np.arange(self.n_robots, dtype=np.int64)
        return ((e_l[:, None] >> shifts) & 1) - ((e_r[:, None] >> shifts) & 1)
