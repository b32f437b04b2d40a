"""ROS map_server maps: a YAML file plus a PGM/PNG occupancy image, read as Nav2 reads it.

Each pixel is classified free, occupied or unknown (trinary mode), and the free cells
are merged into one exact polygon: the free area, whose holes are the obstacles.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
import shapely.affinity
from shapely.errors import GEOSException
from shapely.geometry import MultiPolygon, Polygon

from ..errors import describe
from .model import Map, polygonal
from .reading import PathLike, one_line_error, read_yaml_mapping

if TYPE_CHECKING:
    from PIL import Image

__all__ = ["load_ros_map"]


# --------------------------------------------------------------------------- the image


def _image_shade(img: Image.Image) -> np.ndarray:
    """Grey level in [0, 1] per pixel: the mean of the colour channels, alpha ignored."""
    mode = img.mode
    if mode.startswith("I;16"):
        return np.asarray(img, dtype=np.float64) / 65535.0
    if mode == "I":
        # Pillow gives 16-bit PNGs mode "I"; their full scale is 65535.
        return np.asarray(img, dtype=np.float64) / 65535.0
    if mode == "1":
        img = img.convert("L")
    elif mode in ("P", "PA"):
        img = img.convert("RGBA")
    elif mode not in ("L", "LA", "RGB", "RGBA", "RGBX", "La", "RGBa"):
        img = img.convert("RGB")
    arr = np.asarray(img, dtype=np.float64)
    if arr.ndim == 3:
        colour = [i for i, band in enumerate(img.getbands()) if band not in ("A", "a", "X")]
        arr = arr[..., colour].mean(axis=-1)
    return arr / 255.0


def _read_image_shade(image_path: Path, source: str) -> np.ndarray:
    # Pillow is loaded only when a raster map is read, so `import geometry` stays light.
    from PIL import Image  # noqa: PLC0415

    if not image_path.is_file():
        raise one_line_error(source, "image", "an existing image file", f"no file at {image_path}")
    try:
        with Image.open(image_path) as img:
            img.load()
            return _image_shade(img)
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        raise one_line_error(source, "image", "a readable PGM/PNG image",
                             f"{image_path} ({exc})") from None


# --------------------------------------------------------------------------- cells to polygons


def _free_cell_runs(free: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per image row, the [start, stop) columns of each run of free pixels."""
    padded = np.zeros((free.shape[0], free.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = free
    step = np.diff(padded, axis=1)
    rows, starts = np.nonzero(step == 1)
    _, stops = np.nonzero(step == -1)
    return rows, starts, stops


def _run_rings(rows: np.ndarray, starts: np.ndarray, stops: np.ndarray,
               height: int, width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rings of the run rectangles, in pixel units, noded for coverage union.

    A coverage union only merges edges that match vertex for vertex, so each
    rectangle gets extra vertices on its top and bottom edges where a run of the
    neighbouring row starts or stops.  Returns (ring index, x, y) per vertex,
    with y counted up from the bottom of the image.
    """
    n = len(rows)
    stride = width + 2
    keys = np.sort(np.concatenate([rows * stride + starts, rows * stride + stops]))

    def breaks(neighbour: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo = np.searchsorted(keys, neighbour * stride + starts, side="right")
        hi = np.searchsorted(keys, neighbour * stride + stops, side="left")
        count = hi - lo
        ring = np.repeat(np.arange(n), count)
        first = np.cumsum(count) - count
        index = np.arange(int(count.sum())) - np.repeat(first, count) + np.repeat(lo, count)
        return ring, keys[index] - neighbour[ring] * stride

    below_ring, below_x = breaks(rows + 1)
    above_ring, above_x = breaks(rows - 1)
    every = np.arange(n)
    ring = np.concatenate([every, below_ring, every, every, above_ring, every])
    x = np.concatenate([starts, below_x, stops, stops, above_x, starts])
    # Walk counter-clockwise: bottom edge left to right, then top edge right to left.
    section = np.concatenate([np.full(n, 0), np.full(len(below_ring), 1), np.full(n, 2),
                              np.full(n, 3), np.full(len(above_ring), 4), np.full(n, 5)])
    on_bottom = section <= 2
    along = np.where(section == 1, x, np.where(section == 4, -x, 0))
    order = np.lexsort((along, section, ring))
    ring, x, on_bottom = ring[order], x[order], on_bottom[order]
    image_row = rows[ring]
    y = np.where(on_bottom, height - 1 - image_row, height - image_row)
    return ring, x, y


def _free_polygon(free: np.ndarray, resolution: float, ox: float, oy: float) -> Polygon | MultiPolygon:
    height, width = free.shape
    rows, starts, stops = _free_cell_runs(free)
    ring, x, y = _run_rings(rows, starts, stops, height, width)
    # Pixel corners as integers times the resolution, so shared edges match exactly.
    rings = shapely.linearrings(ox + x * resolution, oy + y * resolution, indices=ring)
    boxes = shapely.polygons(rings)
    try:
        union = shapely.coverage_union_all(boxes)
    except GEOSException:  # pragma: no cover - a safety net, slower but general
        union = shapely.union_all(boxes)
    # Drop the noding vertices left on straight edges.
    return polygonal(union.simplify(0.0))


# --------------------------------------------------------------------------- the map


def ros_from_data(data: dict[str, Any], path: PathLike) -> Map:
    """The map of a ROS map YAML mapping already read from ``path``."""
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import RosModel, ros_kind, validate  # noqa: PLC0415

    source = str(path)
    cfg = validate(RosModel, data, source, ros_kind)
    if cfg.mode != "trinary":
        raise one_line_error(source, "mode", "'trinary' (scale and raw are not supported)",
                             describe(cfg.mode))
    if not cfg.free_thresh < cfg.occupied_thresh:
        raise one_line_error(source, "free_thresh",
                             f"a value below occupied_thresh ({cfg.occupied_thresh:g})",
                             describe(cfg.free_thresh))
    image_path = Path(path).parent / cfg.image
    shade = _read_image_shade(image_path, source)
    occ = shade if cfg.negate else 1.0 - shade
    # Trinary classification with inclusive thresholds; occupied and unknown cells
    # are both closed to the robots, so only "free" shapes the geometry.
    free = occ <= cfg.free_thresh
    if not free.any():
        raise one_line_error(source, "image", "at least one free cell",
                             f"no pixel with occupancy <= free_thresh ({cfg.free_thresh:g}) in {image_path}")
    ox, oy, yaw = cfg.origin
    space = _free_polygon(free, cfg.resolution, ox, oy)
    if isinstance(space, MultiPolygon):
        space = max(space.geoms, key=lambda part: part.area)
    if yaw != 0.0:
        space = shapely.affinity.rotate(space, yaw, origin=(ox, oy), use_radians=True)
    space = shapely.orient_polygons(space)
    boundary = shapely.orient_polygons(Polygon(space.exterior))
    obstacles = tuple(shapely.orient_polygons(Polygon(r)) for r in space.interiors)
    return Map(boundary=boundary, obstacles=obstacles, free=space, geo_origin=None,
               source=source, resolution=float(cfg.resolution))


def load_ros_map(path: PathLike) -> Map:
    """Read a ROS map_server map: a YAML file plus a PGM/PNG occupancy image.

    Parameters
    ----------
    path
        The map YAML file.

    Returns
    -------
    Map
        The map, with ``resolution`` set and no geo_origin.

    Raises
    ------
    MapError
        Bad or unknown keys, thresholds out of [0, 1] or not free < occupied,
        resolution <= 0, a mode other than trinary, a missing or unreadable image,
        or no free cell.

    Notes
    -----
    The YAML keys are ``image`` (relative to the YAML file), ``resolution``
    (m/pixel), ``origin: [x, y, yaw]`` (the pose of the lower-left corner of the
    lower-left pixel), ``negate`` (0/1, default 0), ``occupied_thresh``,
    ``free_thresh`` and ``mode`` (only ``trinary``, the default).  Each pixel's
    shade is the mean of its colour channels in [0, 1] (alpha ignored); its
    occupancy is ``shade`` if negate else ``1 - shade``; it is free when
    occupancy <= free_thresh, occupied when >= occupied_thresh, else unknown.

    The free area is the union of the free cells, and only its largest connected
    part is kept: robots cannot reach isolated free pockets.  Occupied and unknown
    cells enclosed by it become obstacles.  The bottom image row is at
    ``y = origin_y``; the yaw turns the grid about ``(origin_x, origin_y)``.

    The Nav2 map_saver default ``free_thresh: 0.25`` classifies the unknown grey
    205 (occupancy 0.196) as free; ``0.196`` keeps it unknown.
    """
    return ros_from_data(read_yaml_mapping(path), path)
