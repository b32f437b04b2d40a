"""A centroidal Voronoi partition of a map's free space, for schedules of phases.

The paper's future work proposes dividing the map into Voronoi cells and planning one
placement of the swarm per cell.  :func:`voronoi_cells` draws sample points uniformly in the
free space M, runs Lloyd's iterations on them (k-means: each centre moves to the mean of the
samples nearest to it), and clips the Voronoi cells of the final centres to M.  Centres of
mass of the free space, not of the bounding box, so a cell never sits over a wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import MultiPolygon, Polygon

from geometry import InputError, Map
from geometry.errors import describe

__all__ = ["Partition", "free_samples", "voronoi_cells"]

#: Sample points of M for the Lloyd iterations: enough that a cell of 1/8 of the map holds
#: hundreds, few enough that an iteration takes milliseconds.
DEFAULT_SAMPLES = 6000


@dataclass(frozen=True)
class Partition:
    """Cells of the free space and the centres they were grown from.

    Attributes
    ----------
    cells
        One polygonal cell per centre, each inside M; together they cover M.
    centres
        (n, 2) centres, the mean of each cell's sample points.
    nit
        Lloyd iterations run.
    """

    cells: tuple[Polygon | MultiPolygon, ...]
    centres: np.ndarray
    nit: int


def free_samples(world: Map, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points drawn uniformly in the free space M (rejection from the bounding box)."""
    x0, y0, x1, y1 = world.free.bounds
    shapely.prepare(world.free)
    out: list[np.ndarray] = []
    have = 0
    while have < n:
        p = rng.uniform((x0, y0), (x1, y1), size=(2 * n, 2))
        p = p[shapely.contains_xy(world.free, p[:, 0], p[:, 1])]
        out.append(p)
        have += len(p)
    return np.concatenate(out)[:n]


def _kmeanspp(points: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """k-means++ start: each new centre drawn with probability ∝ squared distance."""
    centres = [points[rng.integers(len(points))]]
    for _ in range(1, n):
        d2 = np.min(((points[:, None, :] - np.asarray(centres)[None]) ** 2).sum(-1), axis=1)
        total = d2.sum()
        k = rng.choice(len(points), p=d2 / total) if total > 0 else rng.integers(len(points))
        centres.append(points[k])
    return np.asarray(centres, dtype=float)


def _clip_cells(world: Map, centres: np.ndarray) -> list[Polygon | MultiPolygon]:
    """Voronoi cells of ``centres`` clipped to M, in the order of ``centres``."""
    free = world.free
    if len(centres) == 1:
        return [free]
    x0, y0, x1, y1 = free.bounds
    pad = 2.0 * max(x1 - x0, y1 - y0)
    envelope = shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad)
    regions = shapely.voronoi_polygons(shapely.MultiPoint(centres), extend_to=envelope)
    cells: list[Polygon | MultiPolygon] = [Polygon()] * len(centres)
    parts = list(regions.geoms)
    # GEOS does not promise the regions in the order of the points: match each to its centre.
    for region in parts:
        inside = shapely.contains_xy(region, centres[:, 0], centres[:, 1])
        cells[int(np.flatnonzero(inside)[0])] = shapely.intersection(region, free)
    return cells


def voronoi_cells(world: Map, n: int, *, seed: int = 0, samples: int = DEFAULT_SAMPLES,
                  maxiter: int = 50, tol: float = 1e-3) -> Partition:
    """Partition M into ``n`` centroidal Voronoi cells (Lloyd's iterations on samples of M).

    Parameters
    ----------
    world
        The map; its free space M is partitioned.
    n
        Number of cells, >= 1.
    seed
        Seed of the sample points and of the k-means++ start.
    samples
        Sample points of M.
    maxiter
        Most Lloyd iterations.
    tol
        Stop when no centre moves more than this (metres).

    Returns
    -------
    Partition
        The cells (clipped to M, covering it) and their centres, ordered by centre
        (x, then y) so that the order does not depend on the random start.

    Raises
    ------
    InputError
        ``n`` is not an integer >= 1.

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> world = map_from_polygons([[0, 0], [40, 0], [40, 10], [0, 10]])
    >>> part = voronoi_cells(world, 2, seed=0)
    >>> [round(c.area) for c in part.cells], round(sum(c.area for c in part.cells), 6)
    ([199, 201], 400.0)
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InputError("voronoi_cells", "n", "an integer >= 1", describe(n))
    rng = np.random.default_rng([seed, 13])
    points = free_samples(world, max(int(samples), 10 * int(n)), rng)
    centres = _kmeanspp(points, int(n), rng)
    nit = 0
    for nit in range(1, maxiter + 1):
        _, label = cKDTree(centres).query(points)
        moved = centres.copy()
        for k in range(len(centres)):
            mine = points[label == k]
            if len(mine):
                moved[k] = mine.mean(axis=0)
        shift = float(np.max(np.hypot(*(moved - centres).T)))
        centres = moved
        if shift <= tol:
            break
    centres = centres[np.lexsort((centres[:, 1], centres[:, 0]))]
    return Partition(tuple(_clip_cells(world, centres)), centres, nit)
