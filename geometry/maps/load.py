"""One reader for every map file: :func:`load_map` picks the format, and the packaged
paper map :data:`PAPER_MAP`."""

from __future__ import annotations

from pathlib import Path

from .geojson import load_geojson
from .model import Map
from .native import native_from_data
from .reading import PathLike, read_yaml_mapping
from .ros import ros_from_data

__all__ = ["PAPER_MAP", "load_map"]

#: The map of the paper-reproduction protocol, shipped inside the package.
PAPER_MAP = Path(__file__).resolve().parents[1] / "data" / "paper.yaml"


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

    Examples
    --------
    The paper's map, shipped with the package:

    >>> from geometry import PAPER_MAP
    >>> paper = load_map(PAPER_MAP)
    >>> paper.area, paper.bounds
    (901.0, (-9.0, -12.0, 35.0, 22.0))
    >>> paper.geo_origin
    GeoOrigin(lat=51.4545, lon=-2.5879, alt=10.0, yaw_deg=0.0)
    """
    if Path(path).suffix.lower() in (".geojson", ".json"):
        return load_geojson(path)
    data = read_yaml_mapping(path)
    if "image" in data:
        return ros_from_data(data, path)
    return native_from_data(data, str(path))
