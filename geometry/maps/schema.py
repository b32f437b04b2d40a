"""The map files' validation schema (pydantic), and its errors in the toolkit's words.

The pydantic models say what the native YAML, the ROS map_server YAML and GeoJSON
coordinates must hold; :func:`validate` runs one and turns pydantic's error list into
one :class:`~geometry.errors.MapError` about the most telling problem, with the field
named as the user wrote it (``boundary[3][1]``) and the expectation in words.

This is the only module of :mod:`geometry` that imports pydantic; the readers load it
when they read a file, so that ``import geometry`` stays light.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable, Sequence
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, field_validator

from ..errors import MapError, describe
from .model import GeoOrigin
from .structure import DEFAULT_WALLS, MATERIALS, Walls
from .reading import join_field, one_line_error

__all__ = [
    "GeoOriginModel",
    "NativeModel",
    "RosModel",
    "WallsModel",
    "geo_origin_kind",
    "multipolygon_coords",
    "native_kind",
    "polygon_coords",
    "ros_kind",
    "validate",
]

_M = TypeVar("_M", bound=BaseModel)

#: What a location holds, in words, for an error message (None: let the error type say).
Kind = Callable[[tuple[Any, ...]], str | None]


# --------------------------------------------------------------------------- error translation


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
                      kind: Kind, prefix: str = "") -> MapError:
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
        return one_line_error(source, join_field(prefix, loc), expected, found)

    if typ == "missing":
        if loc and isinstance(loc[-1], int):
            # A too-short point such as [1]: the point is at fault, not a missing element.
            return one_line_error(source, join_field(prefix, loc[:-1]),
                                  kind(loc[:-1]) or "more items", describe(value))
        return one_line_error(source, join_field(prefix, loc),
                              f"the required key {loc[-1]!r}", "no such key")

    field = join_field(prefix, loc)
    if typ in ("too_short", "too_long"):
        n = ctx.get("actual_length")
        flat = isinstance(value, (list, tuple)) and not any(isinstance(v, (list, tuple, dict)) for v in value)
        # A point is short enough to show; a ring is better summarised by its length.
        found = describe(value) if flat or n is None else f"{n} items"
        return one_line_error(source, field, kind(loc) or err["msg"], found)
    if typ in ("list_type", "tuple_type", "dict_type", "model_type", "model_attributes_type"):
        return one_line_error(source, field, kind(loc) or _LEAF_WORDS[typ], describe(value))
    if typ in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op, key = {"greater_than": (">", "gt"), "greater_than_equal": (">=", "ge"),
                   "less_than": ("<", "lt"), "less_than_equal": ("<=", "le")}[typ]
        return one_line_error(source, field, kind(loc) or f"a number {op} {ctx.get(key)}",
                              describe(value))
    if typ == "literal_error":
        return one_line_error(source, field, kind(loc) or err["msg"], describe(value))
    if typ in _LEAF_WORDS:
        return one_line_error(source, field, _LEAF_WORDS[typ], describe(value))
    msg = err["msg"]
    return one_line_error(source, field, msg[:1].lower() + msg[1:], describe(value))


def validate(model: type[_M], data: Any, source: str, kind: Kind, prefix: str = "") -> _M:
    """``data`` validated by ``model``, or the one MapError that says what is wrong.

    ``kind`` words what belongs at a location; ``prefix`` is put before every field name
    (``"map"`` for the map section of a plan file).
    """
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise _validation_error(exc.errors(include_url=False), source, model, kind, prefix) from None


# --------------------------------------------------------------------------- native YAML

_Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
_Point = tuple[_Num, _Num]
_Ring = Annotated[list[_Point], Field(min_length=3)]


class GeoOriginModel(BaseModel):
    """``geo_origin: {lat, lon, alt, yaw_deg}``."""

    model_config = ConfigDict(extra="forbid")

    lat: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-90.0, le=90.0)]
    lon: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-180.0, le=180.0)]
    alt: _Num = 0.0
    yaw_deg: _Num = 0.0

    def build(self) -> GeoOrigin:
        return GeoOrigin(lat=self.lat, lon=self.lon, alt=self.alt, yaw_deg=self.yaw_deg)


_Positive = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0.0)]


class WallsModel(BaseModel):
    """``walls: {height_m, thickness_m, material}``, each optional."""

    model_config = ConfigDict(extra="forbid")

    height_m: _Positive = DEFAULT_WALLS.height_m
    thickness_m: _Positive = DEFAULT_WALLS.thickness_m
    material: Literal[MATERIALS] = DEFAULT_WALLS.material  # type: ignore[valid-type]

    def build(self) -> Walls:
        return Walls(height_m=self.height_m, thickness_m=self.thickness_m,
                     material=self.material)


class NativeModel(BaseModel):
    """The native map form: ``boundary``, optional ``obstacles``, ``geo_origin``, ``walls``
    and ``obstacle_height_m``."""

    model_config = ConfigDict(extra="forbid")

    boundary: _Ring
    obstacles: list[_Ring] | None = None
    geo_origin: GeoOriginModel | None = None
    walls: WallsModel | None = None
    obstacle_height_m: _Positive | None = None


def geo_origin_kind(loc: tuple[Any, ...]) -> str | None:
    """Words for what belongs at ``loc`` inside a ``geo_origin`` mapping."""
    if not loc or loc[-1] == "geo_origin":
        return "a mapping with lat, lon and optional alt, yaw_deg"
    return None


def native_kind(loc: tuple[Any, ...]) -> str | None:
    """Words for what belongs at ``loc`` of a native map."""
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
        return geo_origin_kind(loc[1:])
    if loc == ("walls",):
        return "a mapping with optional height_m, thickness_m, material"
    if loc == ("walls", "material"):
        return "one of " + ", ".join(MATERIALS)
    if loc in (("walls", "height_m"), ("walls", "thickness_m"), ("obstacle_height_m",)):
        return "a finite number > 0 (metres)"
    return None


# --------------------------------------------------------------------------- ROS map_server


class RosModel(BaseModel):
    """A ROS map_server map YAML (the image is checked by the reader)."""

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


def ros_kind(loc: tuple[Any, ...]) -> str | None:
    """Words for what belongs at ``loc`` of a ROS map YAML."""
    if loc == ("origin",):
        return "an [x, y, yaw] list of 3 numbers"
    if loc == ("negate",):
        return "0 or 1"
    return None


# --------------------------------------------------------------------------- GeoJSON coordinates

_Position = Annotated[list[_Num], Field(min_length=2, max_length=3)]
_GeoRing = Annotated[list[_Position], Field(min_length=3)]
_PolygonCoords = TypeAdapter(Annotated[list[_GeoRing], Field(min_length=1)])
_MultiCoords = TypeAdapter(Annotated[list[Annotated[list[_GeoRing], Field(min_length=1)]], Field(min_length=1)])


def _geojson_kind(ring_depth: int) -> Kind:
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


def polygon_coords(coords: Any, source: str, prefix: str) -> list[list[list[float]]]:
    """A Polygon's ``coordinates``: a non-empty list of rings of [lon, lat(, alt)] positions."""
    return _geojson_coords(_PolygonCoords, coords, source, prefix, 1)


def multipolygon_coords(coords: Any, source: str, prefix: str) -> list[list[list[list[float]]]]:
    """A MultiPolygon's ``coordinates``: a non-empty list of polygons' coordinates."""
    return _geojson_coords(_MultiCoords, coords, source, prefix, 2)
