"""Maps: the free area a swarm may patrol, read from native YAML, ROS map_server or GeoJSON files.

A :class:`Map` is a boundary polygon minus obstacle polygons, in the map frame of
REP 103 (x east, y north, metres).  Every loader either returns a fully built,
validated map or raises one :class:`~geometry.errors.MapError` whose one-line
message names the file, the field, what was expected and what was found.

Three file kinds are read:

* native YAML -- ``boundary: [[x, y], ...]``, optional ``obstacles`` and ``geo_origin``;
* ROS map_server YAML plus a PGM/PNG occupancy image (trinary mode, as Nav2 reads it);
* GeoJSON -- one Polygon (or a MultiPolygon with one part) in lon/lat.

:func:`map_to_geodetic` and :func:`geodetic_to_map` convert between the map frame
and WGS-84 through a local East-North-Up frame at a :class:`GeoOrigin`.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import pymap3d
import shapely
import shapely.affinity
import yaml
from PIL import Image
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, field_validator
from shapely.errors import GEOSException
from shapely.geometry import MultiPolygon, Polygon

from .atomic import atomic_write_text
from .errors import InputError, MapError, describe

#: The map of the paper-reproduction protocol, shipped inside the package.
PAPER_MAP = Path(__file__).resolve().parent / "data" / "paper.yaml"

__all__ = [
    "GeoOrigin",
    "Map",
    "map_from_polygons",
    "load_map",
    "load_native_yaml",
    "load_ros_map",
    "load_geojson",
    "map_to_geodetic",
    "geodetic_to_map",
    "write_geojson",
]

PathLike = str | os.PathLike[str]


# --------------------------------------------------------------------------- data types


@dataclass(frozen=True)
class GeoOrigin:
    """Where the map frame sits on the Earth.

    Attributes
    ----------
    lat, lon
        WGS-84 latitude and longitude of the map origin, degrees.
    alt
        Ellipsoidal height of the map origin, metres.
    yaw_deg
        Angle of the map x-axis from east, counter-clockwise, degrees.
    """

    lat: float
    lon: float
    alt: float = 0.0
    yaw_deg: float = 0.0

    def to_dict(self) -> dict[str, float]:
        """The ``geo_origin`` mapping of the native YAML form, plain floats."""
        return {"lat": float(self.lat), "lon": float(self.lon),
                "alt": float(self.alt), "yaw_deg": float(self.yaw_deg)}


@dataclass(frozen=True)
class Map:
    """A patrol map: the free area M = boundary minus the union of the obstacles.

    Build one with :func:`map_from_polygons` or a loader rather than directly,
    so that it is validated.

    Attributes
    ----------
    boundary
        Outer limit, exterior ring counter-clockwise.
    obstacles
        Obstacle polygons (each counter-clockwise), inside the boundary; they may
        overlap each other and touch the boundary.
    free
        The free area M.  A MultiPolygon when obstacles cut the boundary apart.
    geo_origin
        Where the map frame sits on the Earth, or None.
    source
        Path the map was read from (or the name given to :func:`map_from_polygons`).
    resolution
        Grid cell size (m) of a ROS map, else None.
    """

    boundary: Polygon
    obstacles: tuple[Polygon, ...]
    free: Polygon | MultiPolygon
    geo_origin: GeoOrigin | None = None
    source: str = ""
    resolution: float | None = None

    @property
    def area(self) -> float:
        """Area of the free space M, m²."""
        return float(self.free.area)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the boundary, metres."""
        xmin, ymin, xmax, ymax = self.boundary.bounds
        return float(xmin), float(ymin), float(xmax), float(ymax)

    def to_dict(self) -> dict[str, Any]:
        """The map in the native YAML form.

        Returns
        -------
        dict
            ``{"boundary": [[x, y], ...], "obstacles": [[[x, y], ...], ...]}`` plus
            ``"geo_origin": {lat, lon, alt, yaw_deg}`` when the map has one.  Plain
            Python floats; rings are not closed (the first point is not repeated).
        """
        out: dict[str, Any] = {
            "boundary": _ring_list(self.boundary.exterior),
            "obstacles": [_ring_list(ob.exterior) for ob in self.obstacles],
        }
        if self.geo_origin is not None:
            out["geo_origin"] = self.geo_origin.to_dict()
        return out


def _ring_list(ring: shapely.LinearRing) -> list[list[float]]:
    coords = np.asarray(ring.coords)[:-1, :2]
    return [[float(x), float(y)] for x, y in coords]


# --------------------------------------------------------------------------- errors


def _err(source: Any, field: str, expected: str, found: str,
         cls: type[InputError] = MapError) -> InputError:
    # Messages must stay on one line whatever a parser or a file put into them.
    def one(text: Any) -> str:
        return " ".join(str(text).split())

    return cls(one(source), one(field), one(expected), one(found))


def _format_loc(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _join_field(prefix: str, loc: Sequence[Any]) -> str:
    tail = _format_loc(loc)
    if not prefix:
        return tail
    if not tail:
        return prefix
    return prefix + tail if tail.startswith("[") else f"{prefix}.{tail}"


def _model_at(model: type[BaseModel], path: Sequence[Any]) -> type[BaseModel] | None:
    """The pydantic model that validates the mapping at ``path`` (list indices skipped)."""
    current: Any = model
    for part in path:
        if isinstance(part, int):
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        info = current.model_fields.get(part)
        if info is None:
            return None
        current = _find_model(info.annotation)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _find_model(annotation: Any) -> Any:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in getattr(annotation, "__args__", ()) or ():
        found = _find_model(arg)
        if found is not None:
            return found
    return None


_LEAF_WORDS = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "finite_number": "a finite number",
    "string_type": "a string",
    "bool_type": "true or false",
    "dict_type": "a mapping",
    "model_type": "a mapping",
    "model_attributes_type": "a mapping",
    "list_type": "a list",
    "tuple_type": "a list",
}


def _validation_error(errors: list[Any], source: str, model: type[BaseModel] | None,
                      kind: Callable[[tuple[Any, ...]], str | None], prefix: str = "") -> MapError:
    """Turn pydantic's error list into one MapError about the most telling problem."""
    errors = list(errors)
    # A typo shows up both as an unknown key and as a missing one; the unknown key is the clue.
    errors.sort(key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = tuple(err["loc"])
    typ = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")

    if typ == "extra_forbidden":
        key = str(loc[-1])
        owner = _model_at(model, loc[:-1]) if model is not None else None
        allowed = list(owner.model_fields) if owner is not None else []
        found = f"unknown key {key!r}"
        close = difflib.get_close_matches(key, allowed, n=1)
        if close:
            found += f" (did you mean {close[0]!r}?)"
        expected = "one of the keys " + ", ".join(allowed) if allowed else "no such key"
        return _err(source, _join_field(prefix, loc), expected, found)

    if typ == "missing":
        if loc and isinstance(loc[-1], int):
            # A too-short point such as [1]: the point is at fault, not a missing element.
            return _err(source, _join_field(prefix, loc[:-1]),
                        kind(loc[:-1]) or "more items", describe(value))
        return _err(source, _join_field(prefix, loc),
                    f"the required key {loc[-1]!r}", "no such key")

    field = _join_field(prefix, loc)
    if typ in ("too_short", "too_long"):
        n = ctx.get("actual_length")
        flat = isinstance(value, (list, tuple)) and not any(isinstance(v, (list, tuple, dict)) for v in value)
        # A point is short enough to show; a ring is better summarised by its length.
        found = describe(value) if flat or n is None else f"{n} items"
        return _err(source, field, kind(loc) or err["msg"], found)
    if typ in ("list_type", "tuple_type", "dict_type", "model_type", "model_attributes_type"):
        return _err(source, field, kind(loc) or _LEAF_WORDS[typ], describe(value))
    if typ in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op, key = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"),
                   "less_than": ("<", "lt"), "less_than_equal": ("<=", "le")}[typ]
        return _err(source, field, kind(loc) or f"a number {op} {ctx.get(key)}", describe(value))
    if typ in _LEAF_WORDS:
        return _err(source, field, _LEAF_WORDS[typ], describe(value))
    msg = err["msg"]
    return _err(source, field, msg[:1].lower() + msg[1:], describe(value))


def _validate(model: type[BaseModel], data: Any, source: str,
              kind: Callable[[tuple[Any, ...]], str | None], prefix: str = "") -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise _validation_error(exc.errors(include_url=False), source, model, kind, prefix) from None


# --------------------------------------------------------------------------- pydantic models

_Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
_Point = tuple[_Num, _Num]
_Ring = Annotated[list[_Point], Field(min_length=3)]


class _GeoOriginModel(BaseModel):
    model_config = ConfigDict(extra="forbid")

    lat: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-90.0, le=90.0)]
    lon: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-180.0, le=180.0)]
    alt: _Num = 0.0
    yaw_deg: _Num = 0.0

    def build(self) -> GeoOrigin:
        return GeoOrigin(lat=self.lat, lon=self.lon, alt=self.alt, yaw_deg=self.yaw_deg)


class _NativeModel(BaseModel):
    model_config = ConfigDict(extra="forbid")

    boundary: _Ring
    obstacles: list[_Ring] | None = None
    geo_origin: _GeoOriginModel | None = None


def _geo_origin_kind(loc: tuple[Any, ...]) -> str | None:
    if not loc or loc[-1] == "geo_origin":
        return "a mapping with lat, lon and optional alt, yaw_deg"
    return None


def _native_kind(loc: tuple[Any, ...]) -> str | None:
    ring = "a list of at least 3 [x, y] points"
    point = "an [x, y] pair of numbers"
    if loc == ("boundary",):
        return ring
    if loc == ("obstacles",):
        return "a list of obstacle polygons"
    if len(loc) == 2 and loc[0] == "obstacles":
        return ring
    if (len(loc) == 2 and loc[0] == "boundary") or (len(loc) == 3 and loc[0] == "obstacles"):
        return point
    if loc and loc[0] == "geo_origin":
        return _geo_origin_kind(loc[1:])
    return None


class _RosModel(BaseModel):
    model_config = ConfigDict(extra="forbid")

    image: Annotated[str, Field(strict=True, min_length=1)]
    resolution: Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0.0)]
    origin: tuple[_Num, _Num, _Num]
    negate: Annotated[int, Field(strict=True, ge=0, le=1)] = 0
    occupied_thresh: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0, le=1.0)]
    free_thresh: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0, le=1.0)]
    mode: Annotated[str, Field(strict=True)] = "trinary"

    @field_validator("negate", mode="before")
    @classmethod
    def _bool_negate(cls, value: Any) -> Any:
        # map_server files say 0/1, but `negate: false` means the same and is common.
        return int(value) if isinstance(value, bool) else value


def _ros_kind(loc: tuple[Any, ...]) -> str | None:
    if loc == ("origin",):
        return "an [x, y, yaw] list of 3 numbers"
    if loc == ("negate",):
        return "0 or 1"
    return None


# --------------------------------------------------------------------------- file reading


def _read_text(path: PathLike, kind: str = "map", cls: type[InputError] = MapError) -> str:
    """The whole text of a ``kind`` file, or one-line errors for every way reading fails."""
    source = str(path)
    try:
        with open(path, encoding="utf-8-sig") as handle:
            return handle.read()
    except FileNotFoundError:
        raise _err(source, "", f"an existing {kind} file", "no such file", cls) from None
    except IsADirectoryError:
        raise _err(source, "", f"a {kind} file", "a directory", cls) from None
    except UnicodeDecodeError as exc:
        raise _err(source, "", "a UTF-8 text file",
                   f"undecodable byte 0x{exc.object[exc.start]:02x} at offset {exc.start}",
                   cls) from None
    except OSError as exc:
        raise _err(source, "", f"a readable {kind} file", exc.strerror or str(exc), cls) from None


def _read_yaml_mapping(path: PathLike, kind: str = "map",
                       top: str = "a YAML mapping describing a map",
                       cls: type[InputError] = MapError) -> dict[str, Any]:
    """A YAML file's top-level mapping, read with the safe loader only."""
    source = str(path)
    text = _read_text(path, kind, cls)
    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise _err(source, where, "valid YAML", exc.problem or exc.context or "a syntax error",
                   cls) from None
    except yaml.YAMLError as exc:
        raise _err(source, "", "valid YAML", str(exc), cls) from None
    if data is None:
        raise _err(source, "", top, "an empty file", cls)
    if not isinstance(data, dict):
        raise _err(source, "", f"{top} (key: value lines) at the top level"
                   if kind == "map" else top, f"a {type(data).__name__}: {describe(data)}", cls)
    return data


def _ring_array(points: Any, source: str, field: str) -> np.ndarray:
    """Points as an (n, 2) float array without a repeated closing point."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise _err(source, field, "a list of [x, y] points", describe(points)) from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise _err(source, field, "a list of [x, y] points", describe(points))
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise _err(source, f"{field}[{bad[0]}]", "finite coordinates", describe(arr[bad[0]].tolist()))
    if len(arr) >= 2 and np.array_equal(arr[0], arr[-1]):
        arr = arr[:-1]
    distinct = len(np.unique(arr, axis=0)) if len(arr) else 0
    if distinct < 3:
        raise _err(source, field, "a polygon of at least 3 distinct points", f"{distinct} distinct points")
    return arr


def _polygon(arr: np.ndarray, source: str, field: str) -> Polygon:
    poly = Polygon(arr)
    if poly.is_valid and poly.area > 0.0:
        return shapely.orient_polygons(poly)
    extent = float(np.ptp(arr, axis=0).max())
    # A bow-tie also has zero signed area, so only a flat hull means collinear points.
    if poly.convex_hull.area <= 1e-12 * extent * extent:
        raise _err(source, field, "a polygon with non-zero area", "zero area (all points on one line)")
    raise _err(source, field, "a simple polygon (edges must not cross)", shapely.is_valid_reason(poly))


def _polygonal(geom: shapely.Geometry) -> Polygon | MultiPolygon:
    if isinstance(geom, (Polygon, MultiPolygon)):
        return geom
    parts = [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon) and not g.is_empty]
    if len(parts) == 1:
        return parts[0]
    return MultiPolygon(parts)


def _check_geo_origin(origin: Any, source: str, field: str = "geo_origin") -> GeoOrigin | None:
    if origin is None:
        return None
    if not isinstance(origin, GeoOrigin):
        raise _err(source, field, "a GeoOrigin", describe(origin))
    checks = (("lat", -90.0, 90.0), ("lon", -180.0, 180.0),
              ("alt", -math.inf, math.inf), ("yaw_deg", -math.inf, math.inf))
    for name, lo, hi in checks:
        value = getattr(origin, name)
        ok = (isinstance(value, numbers.Real) and not isinstance(value, bool)
              and math.isfinite(value) and lo <= value <= hi)
        if not ok:
            words = f"a finite number in [{lo:g}, {hi:g}]" if math.isfinite(lo) else "a finite number"
            raise _err(source, f"{field}.{name}", words, describe(value))
    return origin


def _assemble(boundary: Polygon, obstacles: Sequence[Polygon], obstacle_fields: Sequence[str],
              geo_origin: GeoOrigin | None, source: str, resolution: float | None = None) -> Map:
    shapely.prepare(boundary)
    for ob, field in zip(obstacles, obstacle_fields):
        if not boundary.covers(ob):
            outside = ob.difference(boundary).area
            raise _err(source, field, "an obstacle inside the boundary",
                       f"a polygon reaching outside it ({outside:.3g} m^2 outside)")
    if obstacles:
        free = _polygonal(boundary.difference(shapely.union_all(list(obstacles))))
    else:
        free = boundary
    if free.is_empty or free.area <= 0.0:
        raise _err(source, "obstacles", "some free space inside the boundary",
                   "obstacles covering the whole boundary")
    return Map(boundary=boundary, obstacles=tuple(obstacles), free=shapely.orient_polygons(free),
               geo_origin=geo_origin, source=source, resolution=resolution)


def map_from_polygons(boundary: Polygon | Sequence[Sequence[float]] | np.ndarray,
                      obstacles: Iterable[Polygon | Sequence[Sequence[float]] | np.ndarray] = (),
                      *, geo_origin: GeoOrigin | None = None, source: str = "map") -> Map:
    """Validate a boundary and obstacles and build a :class:`Map`.

    Parameters
    ----------
    boundary
        The outer limit: a shapely Polygon or a sequence of ``(x, y)`` points in
        metres, either winding; a repeated closing point is allowed.  Holes of a
        Polygon boundary are taken as extra obstacles.
    obstacles
        Obstacle polygons or point sequences, each inside the boundary (touching
        it is allowed; obstacles may overlap).
    geo_origin
        Where the map frame sits on the Earth, or None.
    source
        Name used as the source in error messages and kept in ``Map.source``.

    Returns
    -------
    Map
        The map, with every polygon oriented counter-clockwise.

    Raises
    ------
    MapError
        Fewer than 3 distinct points, non-finite coordinates, a self-intersecting
        or zero-area polygon, an obstacle outside the boundary, no free space left,
        or a geo_origin out of range.
    """
    source = str(source)
    holes: list[Any] = []
    if isinstance(boundary, Polygon):
        holes = [np.asarray(r.coords) for r in boundary.interiors]
        boundary = np.asarray(boundary.exterior.coords) if not boundary.is_empty else np.empty((0, 2))
    outer = _polygon(_ring_array(boundary, source, "boundary"), source, "boundary")
    polys: list[Polygon] = []
    fields: list[str] = []
    for i, ob in enumerate([*obstacles, *holes]):
        field = f"obstacles[{i}]"
        if isinstance(ob, Polygon):
            if len(ob.interiors):
                raise _err(source, field, "an obstacle polygon without holes",
                           f"a polygon with {len(ob.interiors)} holes")
            ob = np.asarray(ob.exterior.coords) if not ob.is_empty else np.empty((0, 2))
        polys.append(_polygon(_ring_array(ob, source, field), source, field))
        fields.append(field)
    origin = _check_geo_origin(geo_origin, source)
    return _assemble(outer, polys, fields, origin, source)


# --------------------------------------------------------------------------- native YAML


def _native_from_data(data: dict[str, Any], source: str) -> Map:
    model = _validate(_NativeModel, data, source, _native_kind)
    origin = model.geo_origin.build() if model.geo_origin is not None else None
    return map_from_polygons(model.boundary, model.obstacles or (), geo_origin=origin, source=source)


def load_native_yaml(path: PathLike) -> Map:
    """Read a map in the toolkit's own YAML form.

    The file holds ``boundary: [[x, y], ...]`` (metres, either winding), optional
    ``obstacles: [[[x, y], ...], ...]`` and optional
    ``geo_origin: {lat, lon, alt, yaw_deg}``.  Unknown keys are errors (they are
    usually typos), and every coordinate must be a finite number, not a string.

    Parameters
    ----------
    path
        The YAML file.

    Returns
    -------
    Map
        The validated map; ``source`` is ``str(path)``.

    Raises
    ------
    MapError
        The file is missing, undecodable, not YAML, not a mapping, or breaks the
        contract; the message names the field, e.g. ``boundary[3][1]``.
    """
    return _native_from_data(_read_yaml_mapping(path), str(path))


# --------------------------------------------------------------------------- ROS map_server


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
    if not image_path.is_file():
        raise _err(source, "image", "an existing image file", f"no file at {image_path}")
    try:
        with Image.open(image_path) as img:
            img.load()
            return _image_shade(img)
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        raise _err(source, "image", "a readable PGM/PNG image", f"{image_path} ({exc})") from None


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
    return _polygonal(union.simplify(0.0))


def _ros_from_data(data: dict[str, Any], path: PathLike) -> Map:
    source = str(path)
    cfg = _validate(_RosModel, data, source, _ros_kind)
    if cfg.mode != "trinary":
        raise _err(source, "mode", "'trinary' (scale and raw are not supported)", describe(cfg.mode))
    if not cfg.free_thresh < cfg.occupied_thresh:
        raise _err(source, "free_thresh", f"a value below occupied_thresh ({cfg.occupied_thresh:g})",
                   describe(cfg.free_thresh))
    image_path = Path(path).parent / cfg.image
    shade = _read_image_shade(image_path, source)
    occ = shade if cfg.negate else 1.0 - shade
    # Trinary classification with inclusive thresholds; occupied and unknown cells
    # are both closed to the robots, so only "free" shapes the geometry.
    free = occ <= cfg.free_thresh
    if not free.any():
        raise _err(source, "image", "at least one free cell",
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

    Note that the Nav2 map_saver default ``free_thresh: 0.25`` classifies the
    unknown grey 205 (occupancy 0.196) as free; ``0.196`` keeps it unknown.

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
    """
    return _ros_from_data(_read_yaml_mapping(path), path)


# --------------------------------------------------------------------------- geodetic conversion


def map_to_geodetic(xy: np.ndarray | Sequence[float], origin: GeoOrigin) -> np.ndarray:
    """Map-frame points to WGS-84 latitude, longitude and height.

    The map frame is turned by ``origin.yaw_deg`` into East-North-Up at the
    origin, and the points (at zero up) are converted with pymap3d.

    Parameters
    ----------
    xy
        Array (..., 2) of map-frame points, metres.
    origin
        The geodetic pose of the map frame.

    Returns
    -------
    ndarray
        Array (..., 3) of latitude (deg), longitude (deg), ellipsoidal height (m).
    """
    xy = np.asarray(xy, dtype=float)
    if xy.shape[-1:] != (2,):
        raise ValueError(f"xy must have shape (..., 2), got {xy.shape}")
    yaw = math.radians(origin.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    east = c * xy[..., 0] - s * xy[..., 1]
    north = s * xy[..., 0] + c * xy[..., 1]
    lat, lon, alt = pymap3d.enu2geodetic(east, north, np.zeros_like(east),
                                         origin.lat, origin.lon, origin.alt)
    return np.stack(np.broadcast_arrays(lat, lon, alt), axis=-1).astype(float)


def geodetic_to_map(lat: np.ndarray | float, lon: np.ndarray | float, alt: np.ndarray | float,
                    origin: GeoOrigin) -> np.ndarray:
    """WGS-84 points to the map frame; the inverse of :func:`map_to_geodetic`.

    Parameters
    ----------
    lat, lon
        Latitude and longitude, degrees (broadcastable arrays).
    alt
        Ellipsoidal height, metres; the up component is dropped.
    origin
        The geodetic pose of the map frame.

    Returns
    -------
    ndarray
        Array (..., 2) of map-frame points, metres.
    """
    east, north, _ = pymap3d.geodetic2enu(np.asarray(lat, dtype=float), np.asarray(lon, dtype=float),
                                          np.asarray(alt, dtype=float), origin.lat, origin.lon, origin.alt)
    east, north = np.broadcast_arrays(np.asarray(east, dtype=float), np.asarray(north, dtype=float))
    yaw = math.radians(origin.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([c * east + s * north, -s * east + c * north], axis=-1)


# --------------------------------------------------------------------------- GeoJSON

_Position = Annotated[list[_Num], Field(min_length=2, max_length=3)]
_GeoRing = Annotated[list[_Position], Field(min_length=3)]
_PolygonCoords = TypeAdapter(Annotated[list[_GeoRing], Field(min_length=1)])
_MultiCoords = TypeAdapter(Annotated[list[Annotated[list[_GeoRing], Field(min_length=1)]], Field(min_length=1)])


def _geojson_kind(ring_depth: int) -> Callable[[tuple[Any, ...]], str | None]:
    """Words for what belongs at a ``("coordinates", ...)`` location; rings sit at ``ring_depth``."""
    def kind(loc: tuple[Any, ...]) -> str | None:
        depth = len(loc) - 1
        if depth == 0:
            return "a list of rings" if ring_depth == 1 else "a list of polygons, each a list of rings"
        if depth < ring_depth:
            return "a list of rings"
        if depth == ring_depth:
            return "a ring of at least 3 [lon, lat] positions"
        if depth == ring_depth + 1:
            return "a [lon, lat] or [lon, lat, alt] position"
        return None
    return kind


def _geojson_coords(adapter: TypeAdapter, coords: Any, source: str, prefix: str, ring_depth: int) -> Any:
    try:
        return adapter.validate_python(coords)
    except ValidationError as exc:
        errors = [{**e, "loc": ("coordinates", *e["loc"])} for e in exc.errors(include_url=False)]
        raise _validation_error(errors, source, None, _geojson_kind(ring_depth), prefix) from None


def _geojson_parts(doc: dict[str, Any], source: str) -> tuple[dict[str, Any], str, Any, str]:
    """The geometry object, its field prefix, and the feature properties (with their prefix)."""
    kind = doc.get("type")
    if kind == "FeatureCollection":
        features = doc.get("features")
        if not isinstance(features, list):
            raise _err(source, "features", "a list of features", describe(features))
        if len(features) != 1:
            raise _err(source, "features", "exactly one feature", f"{len(features)} features")
        feature = features[0]
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            raise _err(source, "features[0].type", "a Feature",
                       describe(feature.get("type") if isinstance(feature, dict) else feature))
        geometry = feature.get("geometry")
        prefix, props, props_field = "features[0].geometry", feature.get("properties"), "features[0].properties"
    elif kind == "Feature":
        geometry = doc.get("geometry")
        prefix, props, props_field = "geometry", doc.get("properties"), "properties"
    elif kind in ("Polygon", "MultiPolygon", "Point", "MultiPoint", "LineString",
                  "MultiLineString", "GeometryCollection"):
        geometry, prefix, props, props_field = doc, "", None, ""
    else:
        raise _err(source, "type", "a GeoJSON Polygon, MultiPolygon, Feature or FeatureCollection",
                   describe(kind))
    if not isinstance(geometry, dict):
        raise _err(source, prefix, "a Polygon or MultiPolygon geometry", describe(geometry))
    if geometry.get("type") not in ("Polygon", "MultiPolygon"):
        raise _err(source, _join_field(prefix, ("type",)), "Polygon or MultiPolygon",
                   describe(geometry.get("type")))
    return geometry, prefix, props, props_field


def _check_lonlat(rings: list[list[list[float]]], source: str, field_of: Callable[[int], str]) -> None:
    for k, ring in enumerate(rings):
        arr = np.asarray([p[:2] for p in ring], dtype=float)
        bad = np.flatnonzero((np.abs(arr[:, 0]) > 180.0) | (np.abs(arr[:, 1]) > 90.0))
        if bad.size:
            raise _err(source, f"{field_of(k)}[{bad[0]}]", "[lon, lat] with |lon| <= 180 and |lat| <= 90",
                       describe(ring[bad[0]]))


def load_geojson(path: PathLike, geo_origin: GeoOrigin | None = None) -> Map:
    """Read a map from GeoJSON: one Polygon in lon/lat, holes as obstacles.

    The file holds a bare Polygon or MultiPolygon geometry, a Feature with one, or
    a FeatureCollection with exactly one such Feature.  Coordinates are
    ``[lon, lat]`` or ``[lon, lat, alt]`` (a missing alt is taken as the origin's).
    The exterior ring is the boundary and the holes are the obstacles.  A
    MultiPolygon is accepted only when it has a single part: a patrol map is one
    connected area, so several disjoint parts are an error (the message gives
    how many there are and which is the largest).

    The map origin is, in this order: the ``geo_origin`` argument; a top-level
    ``"geo_origin": {lat, lon, alt, yaw_deg}`` member; ``properties.geo_origin`` of
    the Feature; else the lon/lat centroid of the outer ring (alt 0, yaw 0).
    Points are converted to East-North-Up about the origin with pymap3d, then
    turned by ``-yaw`` into the map frame.

    Parameters
    ----------
    path
        The GeoJSON file.
    geo_origin
        Overrides any origin in the file.

    Returns
    -------
    Map
        The map, with ``geo_origin`` set to the origin used.

    Raises
    ------
    MapError
        Missing or undecodable file, invalid JSON (with line and column), a
        geometry that is not a Polygon/MultiPolygon, several disjoint polygons,
        bad coordinates, or an invalid polygon.
    """
    source = str(path)
    text = _read_text(path)
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _err(source, f"line {exc.lineno}, column {exc.colno}", "valid JSON", exc.msg) from None
    if not isinstance(doc, dict):
        raise _err(source, "", "a GeoJSON object", f"a {type(doc).__name__}: {describe(doc)}")
    geometry, prefix, props, props_field = _geojson_parts(doc, source)
    coords_field = _join_field(prefix, ("coordinates",))

    if geometry["type"] == "Polygon":
        rings = _geojson_coords(_PolygonCoords, geometry.get("coordinates"), source, prefix, 1)

        def field_of(k: int) -> str:
            return f"{coords_field}[{k}]"
    else:
        parts = _geojson_coords(_MultiCoords, geometry.get("coordinates"), source, prefix, 2)
        if len(parts) > 1:
            areas = [Polygon(np.asarray(p[0])[:, :2]).area for p in parts]
            raise _err(source, coords_field, "a single polygon",
                       f"{len(parts)} disjoint polygons (the largest is part {int(np.argmax(areas))})")
        rings = parts[0]

        def field_of(k: int) -> str:
            return f"{coords_field}[0][{k}]"

    _check_lonlat(rings, source, field_of)
    lonlats = [_ring_array([p[:2] for p in ring], source, field_of(k)) for k, ring in enumerate(rings)]

    if geo_origin is not None:
        origin = _check_geo_origin(geo_origin, source)
    elif "geo_origin" in doc:
        origin = _validate(_GeoOriginModel, doc["geo_origin"], source, _geo_origin_kind, "geo_origin").build()
    elif isinstance(props, dict) and "geo_origin" in props:
        origin = _validate(_GeoOriginModel, props["geo_origin"], source, _geo_origin_kind,
                           f"{props_field}.geo_origin").build()
    else:
        centre = _polygon(lonlats[0], source, field_of(0)).centroid
        origin = GeoOrigin(lat=float(centre.y), lon=float(centre.x))

    polys: list[Polygon] = []
    for k, (ring, lonlat) in enumerate(zip(rings, lonlats)):
        # _ring_array dropped a repeated closing point, which is always the last one.
        alts = np.asarray([p[2] if len(p) == 3 else origin.alt for p in ring[: len(lonlat)]], dtype=float)
        xy = geodetic_to_map(lonlat[:, 1], lonlat[:, 0], alts, origin)
        polys.append(_polygon(_ring_array(xy, source, field_of(k)), source, field_of(k)))
    fields = [field_of(k) for k in range(1, len(rings))]
    return _assemble(polys[0], polys[1:], fields, origin, source)


def write_geojson(map: Map, path: PathLike) -> None:
    """Write a map as a GeoJSON Feature with a Polygon in lon/lat.

    The boundary is the exterior ring (counter-clockwise) and each obstacle a
    hole (clockwise), as ``[lon, lat, alt]`` positions at full precision; the
    origin is kept in a top-level ``geo_origin`` member so :func:`load_geojson`
    reads the same map frame back.  The file is written to a temporary name and
    renamed, so a failure never leaves half a file.

    Parameters
    ----------
    map
        The map; it must have a ``geo_origin``.
    path
        The file to write.

    Raises
    ------
    MapError
        The map has no geo_origin.
    """
    origin = map.geo_origin
    if origin is None:
        raise _err(map.source or "map", "geo_origin", "a map with a geo_origin", "none")

    def ring_positions(ring: shapely.LinearRing, ccw: bool) -> list[list[float]]:
        xy = np.asarray(ring.coords)[:, :2]
        if shapely.LinearRing(xy).is_ccw != ccw:
            xy = xy[::-1]
        geo = map_to_geodetic(xy, origin)
        return [[float(lon), float(lat), float(alt)] for lat, lon, alt in geo]

    rings = [ring_positions(map.boundary.exterior, True)]
    rings += [ring_positions(ob.exterior, False) for ob in map.obstacles]
    doc = {
        "type": "Feature",
        "geo_origin": origin.to_dict(),
        "properties": {"source": map.source},
        "geometry": {"type": "Polygon", "coordinates": rings},
    }
    atomic_write_text(path, json.dumps(doc, allow_nan=False) + "\n")


# --------------------------------------------------------------------------- dispatch


def load_map(path: PathLike) -> Map:
    """Read a map file of any supported kind.

    ``.geojson`` and ``.json`` files are read by :func:`load_geojson`; a YAML file
    with an ``image:`` key by :func:`load_ros_map`; any other YAML by
    :func:`load_native_yaml`.

    Parameters
    ----------
    path
        The map file.

    Returns
    -------
    Map
        The validated map.

    Raises
    ------
    MapError
        The file is missing or breaks its contract.
    """
    if Path(path).suffix.lower() in (".geojson", ".json"):
        return load_geojson(path)
    data = _read_yaml_mapping(path)
    if "image" in data:
        return _ros_from_data(data, path)
    return _native_from_data(data, str(path))
