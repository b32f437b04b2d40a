"""Shapely geometries as matplotlib patches, for the toolkit's pictures.

Shared by ``planner.figure`` and ``localize.figure``; matplotlib is imported only when a
geometry is drawn, so importing :mod:`geometry` stays light.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["polygon_parts", "fill_geometry"]


def polygon_parts(geom: shapely.Geometry | None) -> Iterator[shapely.Polygon]:
    """The polygon parts of any shapely geometry (empty and non-areal parts dropped)."""
    if geom is None or geom.is_empty:
        return
    if isinstance(geom, shapely.Polygon):
        yield geom
    elif hasattr(geom, "geoms"):
        for part in geom.geoms:
            yield from polygon_parts(part)


def fill_geometry(ax: Axes, geom: shapely.Geometry | None, **kwargs: Any) -> None:
    """Add one matplotlib patch per polygon part of ``geom`` to ``ax``, holes left open.

    ``kwargs`` go to :class:`matplotlib.patches.PathPatch` (``facecolor``, ``alpha``, ...).
    """
    # matplotlib is loaded only when something is drawn, so `import geometry` stays light.
    from matplotlib.patches import PathPatch  # noqa: PLC0415
    from matplotlib.path import Path as MplPath  # noqa: PLC0415

    for poly in polygon_parts(geom):
        verts, codes = [], []
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords)[:, :2]
            c = np.full(len(xy), MplPath.LINETO, dtype=np.uint8)
            c[0], c[-1] = MplPath.MOVETO, MplPath.CLOSEPOLY
            verts.append(xy)
            codes.append(c)
        ax.add_patch(PathPatch(MplPath(np.concatenate(verts), np.concatenate(codes)), **kwargs))
