"""ROS map_server maps: a YAML file plus a PGM/PNG occupancy image, read as Nav2 reads it.

Each pixel is free when Nav2's map_server would publish it as free (trinary, scale or
raw mode), and the free cells are merged into one exact polygon: the free area, whose
holes are the obstacles.
"""

from __future__ import annotations

import difflib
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

__all__ = ["MODES", "free_cells", "load_ros_map"]


# --------------------------------------------------------------------------- the image

#: The values of ``mode:`` that Nav2's map_server knows (it reads the key case-blind).
MODES = ("trinary", "scale", "raw")


def _image_planes(img: Image.Image) -> tuple[np.ndarray, np.ndarray | None]:
    """Grey level in [0, 1] per pixel (the mean of the colour channels), and the opacity
    mask (alpha == full scale) when the image has an alpha channel, else None."""
    mode = img.mode
    if mode.startswith("I;16") or mode == "I":
        # Pillow gives 16-bit PNGs mode "I"; their full scale is 65535.
        return np.asarray(img, dtype=np.float64) / 65535.0, None
    if mode == "1":
        img = img.convert("L")
    elif mode in ("P", "PA"):
        img = img.convert("RGBA")
    elif mode not in ("L", "LA", "RGB", "RGBA", "RGBX", "La", "RGBa"):
        img = img.convert("RGB")
    arr = np.asarray(img, dtype=np.float64)
    if arr.ndim != 3:
        return arr / 255.0, None
    bands = img.getbands()
    colour = [i for i, band in enumerate(bands) if band not in ("A", "a", "X")]
    opaque = None
    if "A" in bands or "a" in bands:
        alpha = bands.index("A") if "A" in bands else bands.index("a")
        opaque = arr[..., alpha] >= 255.0
    return arr[..., colour].mean(axis=-1) / 255.0, opaque


def _read_image(image_path: Path, source: str) -> tuple[np.ndarray, np.ndarray | None]:
    # Pillow is loaded only when a raster map is read, so `import geometry` stays light.
    from PIL import Image  # noqa: PLC0415

    if not image_path.is_file():
        raise one_line_error(source, "image", "an existing image file", f"no file at {image_path}")
    try:
        with Image.open(image_path) as img:
            img.load()
            return _image_planes(img)
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        raise one_line_error(source, "image", "a readable PGM/PNG image",
                             f"{image_path} ({exc})") from None


def free_cells(shade: np.ndarray, opaque: np.ndarray | None, mode: str, negate: bool,
               free_thresh: float, occupied_thresh: float) -> np.ndarray:
    """The cells Nav2's map_server publishes as free (OccupancyGrid value 0).

    Parameters
    ----------
    shade
        Grey level per pixel in [0, 1].
    opaque
        Per pixel, whether its alpha is full scale; None for an image without alpha.
    mode
        ``"trinary"``, ``"scale"`` or ``"raw"``.
    negate
        Whether white means occupied (trinary and scale only).
    free_thresh, occupied_thresh
        The occupancy thresholds (trinary and scale only).

    Returns
    -------
    numpy.ndarray
        Boolean mask, True where the cell is free.

    Notes
    -----
    trinary and scale: occupancy ``p = shade`` if negate else ``1 - shade``; value 0
    when ``p <= free_thresh``.  In scale mode a cell between the thresholds gets
    ``round(100 (p - free_thresh) / (occupied_thresh - free_thresh))``, which is 0
    (free) for ``p`` within half a percent of the span above free_thresh; those cells
    are free too, and every other in-between value is not.  A pixel that is not fully
    opaque is unknown in both modes (Nav2 since Kilted; earlier releases averaged the
    alpha into trinary's grey level, which also leaves a transparent pixel unknown).
    raw: the grey level itself, ``round(255 shade)``, is the value; only 0 is free;
    negate, the thresholds and alpha play no part.

    Examples
    --------
    >>> shade = np.array([254, 205, 128, 0]) / 255.0
    >>> free_cells(shade, None, "trinary", False, 0.196, 0.65).tolist()
    [True, False, False, False]
    >>> free_cells(shade, None, "raw", False, 0.196, 0.65).tolist()
    [False, False, False, True]
    """
    if mode == "raw":
        return np.rint(shade * 255.0) == 0
    occ = shade if negate else 1.0 - shade
    free = occ <= free_thresh
    if mode == "scale":
        # Scaled to [0, 100] and rounded; below one half it publishes as 0 (free).
        span = occupied_thresh - free_thresh
        free |= (occ < occupied_thresh) & ((occ - free_thresh) * 100.0 < 0.5 * span)
    if opaque is not None:
        free &= opaque
    return free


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


def _known_keys(data: dict[str, Any], source: str) -> tuple[dict[str, Any], tuple[str, ...]]:
    """The keys map_server reads, and the names of the others (which it ignores).

    An ignored key that looks like a missing one is a typo, and it is the error.
    """
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import RosModel  # noqa: PLC0415

    fields = list(RosModel.model_fields)
    ignored = tuple(str(k) for k in data if k not in fields)
    missing = [f for f in fields if f not in data and RosModel.model_fields[f].is_required()]
    for key in ignored:
        close = difflib.get_close_matches(key, missing, n=1)
        if close:
            raise one_line_error(source, key, "one of the keys " + ", ".join(fields),
                                 f"unknown key {key!r} (did you mean {close[0]!r}?)")
    return {k: v for k, v in data.items() if k in fields}, ignored


def ros_from_data(data: dict[str, Any], path: PathLike) -> Map:
    """The map of a ROS map YAML mapping already read from ``path``."""
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import RosModel, ros_kind, validate  # noqa: PLC0415

    source = str(path)
    known, ignored = _known_keys(data, source)
    cfg = validate(RosModel, known, source, ros_kind)
    mode = cfg.mode.lower()
    if mode not in MODES:
        raise one_line_error(source, "mode", "one of " + ", ".join(MODES), describe(cfg.mode))
    if not cfg.free_thresh < cfg.occupied_thresh:
        raise one_line_error(source, "free_thresh",
                             f"a value below occupied_thresh ({cfg.occupied_thresh:g})",
                             describe(cfg.free_thresh))
    image_path = Path(path).parent / cfg.image
    shade, opaque = _read_image(image_path, source)
    # Occupied and unknown cells are both closed to the robots, so only "free" shapes
    # the geometry.
    free = free_cells(shade, opaque, mode, bool(cfg.negate), cfg.free_thresh, cfg.occupied_thresh)
    if not free.any():
        raise one_line_error(source, "image", "at least one free cell",
                             f"no pixel that Nav2 would publish as free ({mode} mode) in {image_path}")
    ox, oy, yaw = cfg.origin
    space = _free_polygon(free, cfg.resolution, ox, oy)
    if isinstance(space, MultiPolygon):
        space = max(space.geoms, key=lambda part: part.area)
    if yaw != 0.0:
        space = shapely.affinity.rotate(space, yaw, origin=(ox, oy), use_radians=True)
    space = shapely.orient_polygons(space)
    boundary = shapely.orient_polygons(Polygon(space.exterior))
    obstacles = tuple(shapely.orient_polygons(Polygon(r)) for r in space.interiors)
    notes: tuple[str, ...] = ()
    if ignored:
        words = "the key" if len(ignored) == 1 else "the keys"
        notes = (f"{source}: ignored {words} {', '.join(ignored)} (Nav2's map_server "
                 f"does not read {'it' if len(ignored) == 1 else 'them'})",)
    return Map(boundary=boundary, obstacles=obstacles, free=space, geo_origin=None,
               source=source, resolution=float(cfg.resolution), notes=notes)


def load_ros_map(path: PathLike) -> Map:
    """Read a ROS map_server map: a YAML file plus a PGM/PNG occupancy image.

    Parameters
    ----------
    path
        The map YAML file.

    Returns
    -------
    Map
        The map of the free cells exactly (pixel outlines), with ``resolution`` set,
        no geo_origin, and in ``notes`` one line naming the keys map_server ignores,
        if the file has any.  :func:`geometry.maps.condition_map` turns it into the
        lighter, conservative planning map.

    Raises
    ------
    MapError
        A bad or missing key that map_server reads, thresholds out of [0, 1] or not
        free < occupied, resolution <= 0, a mode other than trinary, scale or raw, a
        missing or unreadable image, or no free cell.

    Notes
    -----
    The keys map_server reads are ``image`` (relative to the YAML file),
    ``resolution`` (m/pixel), ``origin: [x, y, yaw]`` (the pose of the lower-left
    corner of the lower-left pixel), ``negate`` (0/1; map_server needs it, this
    reader takes 0 when it is missing), ``occupied_thresh``, ``free_thresh`` and
    ``mode`` (``trinary``, the default, ``scale`` or ``raw``, in any case).  Any other
    key (``map_type:``, ``name:``...) is ignored, as map_server ignores it, and named
    in ``Map.notes``; a key that looks like a typo of a missing one is an error.

    A cell is free exactly when map_server would publish it as free, the value 0 of
    the OccupancyGrid; every other cell, occupied, unknown or an intermediate value
    of the scale and raw modes, is closed to the robots (conservative: a value of 1
    is already "maybe occupied").  :func:`free_cells` gives the rule per mode.  The
    grey level is the mean of the colour channels, as map_server documents it (Nav2
    since Kilted converts colour with ImageMagick's luminance instead; the two agree
    on grey images, which is what map_saver writes).

    The free area is the union of the free cells, and only its largest connected
    part is kept: robots cannot reach isolated free pockets.  Cells enclosed by it
    that are not free become obstacles.  The bottom image row is at
    ``y = origin_y``; the yaw turns the grid about ``(origin_x, origin_y)``.

    The Nav2 map_saver default ``free_thresh: 0.25`` classifies the unknown grey
    205 (occupancy 0.196) as free; ``0.196`` keeps it unknown.
    """
    return ros_from_data(read_yaml_mapping(path), path)
