"""Maps, candidates and the reference comparison shared by the fast evaluator's tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

from geometry import Sensing, load_map, map_from_polygons
from objectives import PatrolObjective, route_penalty
from objectives.fast import FastEvaluator

PAPER = load_map(Path(__file__).resolve().parents[1] / "examples" / "maps" / "paper.yaml")
OBSTACLES = map_from_polygons(
    [[-20, -15], [25, -15], [25, 18], [-20, 18]],
    [[[-5, -5], [3, -5], [3, 2], [-5, 2]], [[10, 5], [16, 5], [13, 12]]])
# An obstacle band cuts the free area into two parts (a MultiPolygon).

def _ragged() -> object:
    """A SLAM-like outline: a 36 m x 24 m hall whose walls are 0.25 m pixel staircases,
    with twelve small boxes: far more segments than the dense box test handles."""
    rng = np.random.default_rng(3)
    steps = np.arange(0.0, 36.0, 1.5)
    south = [(x + dx, 0.25 * k) for x in steps for dx, k in ((0.0, rng.integers(0, 3)),
                                                           (0.75, rng.integers(0, 3)))]
    south = [p for a, b in zip(south, south[1:] + [(36.0, 0.0)])
             for p in (a, (b[0], a[1]))]
    outline = [(0.0, 0.0), *south[1:], (36.0, 24.0), (0.0, 24.0)]
    boxes = [[[x, y], [x + 0.5, y], [x + 0.5, y + 0.5], [x, y + 0.5]]
             for x, y in rng.uniform((3, 3), (33, 21), (12, 2))]
    return map_from_polygons(outline, boxes)


RAGGED = _ragged()
SPLIT = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], [[[18, 0], [22, 0], [22, 30], [18, 30]]])
OMNI = Sensing.default("omni")
SHAPES = ("tri", "tri", "sq", "hex")
WEIGHTS = (1.0, 2.0, 3.0, 4.0)
KEYS = ("alpha", "beta", "gamma", "delta", "eta", "tau", "f")
ABS = 1e-7


def objective_for(world=PAPER, shapes=SHAPES, clearance=0.5, sensing=OMNI):
    return PatrolObjective(world, shapes, sensing, WEIGHTS, clearance)


def random_candidates(obj, n, seed):
    b = np.array(obj.bounds)
    return np.random.default_rng(seed).uniform(b[:, 0], b[:, 1], (n, obj.dimension)).T


def feasible_candidates(obj, n, seed):
    """Candidates with small patrols placed inside M, kept when the reference η is 0."""
    rng = np.random.default_rng(seed)
    b = np.array(obj.bounds)
    free = obj.world.free
    out = []
    while len(out) < n:
        x = rng.uniform(b[:, 0], b[:, 1])
        x[3::4] = rng.uniform(1.0, 3.0, len(obj.shapes))
        pats = obj.decode(x)
        if all(free.contains(shapely.Point(p.centroid)) for p in pats) and \
                route_penalty(pats, free, obj.clearance) == 0.0:
            out.append(x)
    return np.array(out).T


def assert_matches(obj, x, fast=None):
    fast = FastEvaluator(obj) if fast is None else fast
    got = fast.metrics(x)
    for k in range(x.shape[1]):
        ref = obj.metrics(x[:, k]).as_dict()
        for key in KEYS:
            assert got[key][k] == pytest.approx(ref[key], abs=ABS), (k, key)
    return got


def vector_of(obj, patrols):
    return np.array([[p.centroid[0], p.centroid[1], p.rotation, p.edge_length]
                     for p in patrols]).ravel()
