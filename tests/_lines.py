"""Bearing lines built by hand, and two maps, for the tests of the solvers."""

from __future__ import annotations

import itertools
import math

import numpy as np

from geometry import map_from_polygons
from localize import BearingLine, Estimate

EXACT = 1e-9
SOLVER_TOL = 1e-6

BOX = map_from_polygons([[0, 0], [10, 0], [10, 8], [0, 8]], source="box")
L_SHAPE = map_from_polygons([[0, 0], [10, 0], [10, 3], [3, 3], [3, 10], [0, 10]], source="L")


_GROUPS = itertools.count()


def line(point, phi, weight=1.0, *, sigma_rad=0.0, kind="edge", group=None,
         weak=False) -> BearingLine:
    """A line of robot r0; each call a run group of its own unless ``group`` is given
    (a fix needs two significant lines of different runs)."""
    sigma = 1.0 / math.sqrt(weight)
    g = next(_GROUPS) if group is None else group
    return BearingLine((float(point[0]), float(point[1])), float(phi), float(weight), sigma,
                       "r0", g, kind, "omni", sigma_rad, weak=weak)


def lines_through(truth, n, rng, *, sigma=None, weight=1.0, spread=5.0):
    """n lines of random directions through ``truth`` (anchors up to ``spread`` m away
    along the line), shifted perpendicular by N(0, sigma²) when ``sigma`` is given."""
    out = []
    for phi in rng.uniform(-np.pi, np.pi, n):
        u = np.array([math.cos(phi), math.sin(phi)])
        nrm = np.array([-math.sin(phi), math.cos(phi)])
        p = np.asarray(truth, float) + rng.uniform(-spread, spread) * u
        if sigma is not None:
            p = p + rng.normal(0.0, sigma) * nrm
        out.append(line(p, phi, weight))
    return out


def dist(e: Estimate, truth) -> float:
    return math.hypot(e.x - truth[0], e.y - truth[1])
