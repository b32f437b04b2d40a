"""Tests for geometry.maps.geodesy: map frame to WGS-84 and back."""

from __future__ import annotations

import numpy as np
import pytest

from geometry.maps import GeoOrigin, geodetic_to_map, map_to_geodetic

from mapfiles import ORIGIN


def test_geodetic_conversions_are_inverse() -> None:
    rng = np.random.default_rng(3)
    xy = rng.uniform(-2000.0, 2000.0, size=(50, 2))
    geo = map_to_geodetic(xy, ORIGIN)
    assert geo.shape == (50, 3)
    back = geodetic_to_map(geo[:, 0], geo[:, 1], geo[:, 2], ORIGIN)
    np.testing.assert_allclose(back, xy, atol=1e-6)
    np.testing.assert_allclose(map_to_geodetic([0.0, 0.0], ORIGIN), (51.4545, -2.5879, 10.0), atol=1e-9)


def test_yaw_turns_map_x_axis_from_east() -> None:
    north = GeoOrigin(lat=0.0, lon=0.0, yaw_deg=90.0)
    lat, lon, _ = map_to_geodetic(np.array([1000.0, 0.0]), north)
    assert lat > 0.0
    assert lon == pytest.approx(0.0, abs=1e-9)
