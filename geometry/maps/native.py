"""The toolkit's own map format: a YAML boundary, obstacles and geo_origin in metres."""

from __future__ import annotations

from typing import Any

from ..errors import MapError
from .model import Map, map_from_polygons
from .reading import PathLike, one_line_error, read_yaml_mapping

__all__ = ["load_native_yaml"]


def native_from_data(data: dict[str, Any], source: str, prefix: str = "") -> Map:
    """The map of a native-form mapping already read from ``source``.

    With a ``prefix`` (``"map"`` for the map section of a plan file) every field an
    error names is put under it.
    """
    # pydantic is loaded only when a map file is read, so `import geometry` stays light.
    from .schema import NativeModel, native_kind, validate  # noqa: PLC0415

    model = validate(NativeModel, data, source, native_kind, prefix)
    origin = model.geo_origin.build() if model.geo_origin is not None else None
    try:
        walls = model.walls.build() if model.walls is not None else None
        return map_from_polygons(model.boundary, model.obstacles or (), geo_origin=origin,
                                 source=source, walls=walls,
                                 obstacle_height_m=model.obstacle_height_m)
    except MapError as exc:
        if not prefix:
            raise
        field = f"{prefix}.{exc.field}" if exc.field else prefix
        raise one_line_error(exc.source, field, exc.expected, exc.found) from None


def load_native_yaml(path: PathLike) -> Map:
    """Read a map in the toolkit's own YAML form.

    The file holds ``boundary: [[x, y], ...]`` (metres, either winding), optional
    ``obstacles: [[[x, y], ...], ...]`` and optional
    ``geo_origin: {lat, lon, alt, yaw_deg}``, and for the ray-traced validation model
    optional ``walls: {height_m, thickness_m, material}`` and ``obstacle_height_m``
    (:mod:`geometry.maps.structure`).  Unknown keys are errors (they are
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
    return native_from_data(read_yaml_mapping(path), str(path))
