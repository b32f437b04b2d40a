"""Geodesy: map-frame points to WGS-84 and back, through East-North-Up at a GeoOrigin.

pymap3d does the ellipsoid; it is loaded when a conversion runs, so that
``import geometry`` stays light.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .model import GeoOrigin

__all__ = ["map_to_geodetic", "geodetic_to_map"]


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
    # pymap3d is loaded only when a conversion runs, so `import geometry` stays light.
    import pymap3d  # noqa: PLC0415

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
    # pymap3d is loaded only when a conversion runs, so `import geometry` stays light.
    import pymap3d  # noqa: PLC0415

    east, north, _ = pymap3d.geodetic2enu(np.asarray(lat, dtype=float), np.asarray(lon, dtype=float),
                                          np.asarray(alt, dtype=float), origin.lat, origin.lon, origin.alt)
    east, north = np.broadcast_arrays(np.asarray(east, dtype=float), np.asarray(north, dtype=float))
    yaw = math.radians(origin.yaw_deg)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.stack([c * east + s * north, -s * east + c * north], axis=-1)
