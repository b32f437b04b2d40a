"""Tests for geometry.maps.ros: ROS map_server maps (YAML plus PGM/PNG), and bad input."""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml
from PIL import Image

from geometry.errors import MapError
from geometry.maps import load_map, load_ros_map

from mapfiles import EXAMPLES, assert_map_error, cluttered_raster, write_ros, write_text


def test_warehouse_area_and_position() -> None:
    m = load_map(EXAMPLES / "warehouse.yaml")
    res = 0.05
    assert m.resolution == pytest.approx(res, rel=1e-12)
    shelves = 6 * 8.0 * 1.0
    blob = math.pi * 0.5 ** 2
    tol = m.free.length * res  # pixelation error is at most one cell along the perimeter
    assert m.area == pytest.approx(30 * 20 - shelves - blob, abs=tol)
    # Exactly the free pixels of the image: they all lie in one connected interior.
    pixels = np.asarray(Image.open(EXAMPLES / "warehouse.pgm"))
    assert m.area == pytest.approx((pixels == 254).sum() * res * res, rel=1e-9)
    assert m.area == pytest.approx(551.21, rel=1e-9)
    np.testing.assert_allclose(m.bounds, (0.0, 0.0, 30.0, 20.0), atol=res)
    assert len(m.obstacles) == 7  # six shelves and the grey blob
    shelf_bounds = sorted(ob.bounds for ob in m.obstacles if ob.area > 1.0)
    expected = sorted((x0, y0, x0 + 8.0, y0 + 1.0) for y0 in (5.0, 14.0) for x0 in (2.0, 11.0, 20.0))
    np.testing.assert_allclose(shelf_bounds, expected, atol=res)
    (blob_poly,) = [ob for ob in m.obstacles if ob.area < 1.0]
    np.testing.assert_allclose(np.asarray(blob_poly.centroid.coords)[0], (1.0, 19.0), atol=res)
    assert m.free.is_valid and m.boundary.exterior.is_ccw


def test_warehouse_pgm_matches_generator() -> None:
    path = EXAMPLES / "warehouse.pgm"
    assert path.stat().st_size < 1_000_000
    assert path.read_bytes()[:2] == b"P5"
    generator = runpy.run_path(str(EXAMPLES / "make_warehouse.py"))
    np.testing.assert_array_equal(generator["build_image"](), np.asarray(Image.open(path)))


def test_ros_row_flip_and_no_column_mirror(tmp_path: Path) -> None:
    pixels = np.zeros((3, 4))  # 3 rows, 4 columns, all occupied
    pixels[0, 0] = 254  # only the top-left pixel is free
    m = load_ros_map(write_ros(tmp_path, pixels))
    np.testing.assert_allclose(m.bounds, (0.0, 2.0, 1.0, 3.0), atol=1e-12)
    m = load_ros_map(write_ros(tmp_path, pixels, name="o", resolution=0.5, origin=[10.0, -20.0, 0.0]))
    np.testing.assert_allclose(m.bounds, (10.0, -19.0, 10.5, -18.5), atol=1e-12)
    assert m.area == pytest.approx(0.25, rel=1e-12)


def test_ros_asymmetric_shape_and_yaw(tmp_path: Path) -> None:
    pixels = np.zeros((3, 4))
    pixels[0, 0:3] = 254  # the top row, columns 0-2
    pixels[1, 0] = 254  # and the pixel below its left end: an L
    m = load_ros_map(write_ros(tmp_path, pixels, origin=[10.0, 20.0, 0.0]))
    assert m.area == pytest.approx(4.0, rel=1e-12)
    np.testing.assert_allclose(m.bounds, (10.0, 21.0, 13.0, 23.0), atol=1e-12)
    assert m.free.contains(shapely.Point(10.5, 21.5))  # left end, second row
    assert not m.free.contains(shapely.Point(12.5, 21.5))
    # A quarter turn about the origin: map (dx, dy) -> (-dy, dx).
    r = load_ros_map(write_ros(tmp_path, pixels, name="r", origin=[10.0, 20.0, math.pi / 2]))
    np.testing.assert_allclose(r.bounds, (7.0, 20.0, 9.0, 23.0), atol=1e-9)
    assert r.free.contains(shapely.Point(8.5, 20.5))
    assert r.area == pytest.approx(4.0, rel=1e-9)


def test_ros_negate_and_colour_channels(tmp_path: Path) -> None:
    pixels = np.full((3, 3), 254)
    pixels[1, 1] = 0
    plain = load_ros_map(write_ros(tmp_path, pixels, name="plain"))
    negated = load_ros_map(write_ros(tmp_path, 254 - pixels, name="neg", negate=1))
    assert plain.area == pytest.approx(8.0, rel=1e-12)
    assert negated.area == pytest.approx(plain.area, rel=1e-12)
    assert len(plain.obstacles) == 1

    rgba = np.zeros((1, 3, 4), dtype=np.uint8)
    rgba[0, 0] = (254, 254, 254, 0)  # transparent: unknown, as Nav2 reads it
    rgba[0, 1] = (254, 254, 254, 255)  # the only free pixel
    rgba[0, 2] = (254, 0, 254, 255)  # mean 169: occupancy 0.34, unknown
    Image.fromarray(rgba).save(tmp_path / "c.png")
    cfg = {"image": "c.png", "resolution": 1.0, "origin": [0.0, 0.0, 0.0],
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    m = load_map(write_text(tmp_path, "c.yaml", yaml.safe_dump(cfg)))
    np.testing.assert_allclose(m.bounds, (1.0, 0.0, 2.0, 1.0), atol=1e-12)


def test_ros_thresholds_are_inclusive(tmp_path: Path) -> None:
    # negate 1: occupancy = shade = value / 255, and 51/255 is exactly 0.2.
    pixels = np.array([[51, 52, 51, 51]])
    m = load_ros_map(write_ros(tmp_path, pixels, negate=1, free_thresh=0.2, occupied_thresh=0.9))
    np.testing.assert_allclose(m.bounds, (2.0, 0.0, 4.0, 1.0), atol=1e-12)  # largest free run
    m = load_ros_map(write_ros(tmp_path, np.array([[51, 204]]), name="b", negate=1,
                               free_thresh=0.2, occupied_thresh=0.8))
    assert m.area == pytest.approx(1.0, rel=1e-12)


def test_ros_grey_205_is_free_with_nav2_default_threshold(tmp_path: Path) -> None:
    pixels = np.array([[205, 205, 0, 254]])
    assert load_ros_map(write_ros(tmp_path, pixels, free_thresh=0.25)).area == pytest.approx(2.0, rel=1e-12)
    assert load_ros_map(write_ros(tmp_path, pixels, name="s")).area == pytest.approx(1.0, rel=1e-12)


def test_ros_keeps_largest_component_and_holes(tmp_path: Path) -> None:
    pixels = np.zeros((6, 8))
    pixels[0:4, 0:4] = 254  # 16 cells
    pixels[1, 1] = 205  # an unknown cell inside: a hole
    pixels[5, 6:8] = 254  # an isolated pocket of 2 cells
    m = load_ros_map(write_ros(tmp_path, pixels))
    assert m.area == pytest.approx(15.0, rel=1e-12)
    assert len(m.obstacles) == 1 and m.obstacles[0].area == pytest.approx(1.0, rel=1e-12)
    assert m.boundary.area == pytest.approx(16.0, rel=1e-12)
    assert m.free.geom_type == "Polygon"


@pytest.mark.parametrize("seed", range(6))
def test_ros_free_space_matches_pixel_union(tmp_path: Path, seed: int) -> None:
    # Random masks, checkerboard corners included, against a plain union of pixel squares.
    rng = np.random.default_rng(seed)
    free = rng.random((17, 23)) < 0.7
    pixels = np.where(free, 254, 0)
    m = load_ros_map(write_ros(tmp_path, pixels, resolution=0.5, origin=[1.0, 2.0, 0.0]))
    rows, cols = np.nonzero(free)
    squares = shapely.box(1.0 + cols * 0.5, 2.0 + (16 - rows) * 0.5,
                          1.0 + (cols + 1) * 0.5, 2.0 + (17 - rows) * 0.5)
    union = shapely.union_all(squares)
    parts = getattr(union, "geoms", [union])
    largest = max(parts, key=lambda g: g.area)
    assert m.free.is_valid
    assert m.area == pytest.approx(largest.area, rel=1e-12)
    assert m.free.symmetric_difference(largest).area == pytest.approx(0.0, abs=1e-9)
    rebuilt = m.boundary.difference(shapely.union_all(list(m.obstacles))) if m.obstacles else m.boundary
    assert rebuilt.area == pytest.approx(m.area, rel=1e-9)


@pytest.mark.slow  # a 1000 x 1000 raster; its timing: benchmarks/bench_speed_checks.py
def test_ros_large_image_reads(tmp_path: Path) -> None:
    pixels = cluttered_raster()
    path = write_ros(tmp_path, pixels, resolution=0.05)
    m = load_ros_map(path)
    assert m.free.is_valid
    assert m.area <= (pixels == 254).sum() * 0.05 ** 2 + 1e-6


BAD_ROS = {
    "occupied_above_one": ({"occupied_thresh": 1.5}, "occupied_thresh"),
    "free_negative": ({"free_thresh": -0.1}, "free_thresh"),
    "free_not_below_occupied": ({"free_thresh": 0.7, "occupied_thresh": 0.65}, "free_thresh"),
    "free_equals_occupied": ({"free_thresh": 0.5, "occupied_thresh": 0.5}, "free_thresh"),
    "threshold_string": ({"free_thresh": "0.2"}, "free_thresh"),
    "resolution_zero": ({"resolution": 0.0}, "resolution"),
    "resolution_negative": ({"resolution": -0.05}, "resolution"),
    "resolution_nan": ({"resolution": math.nan}, "resolution"),
    "resolution_inf": ({"resolution": math.inf}, "resolution"),
    "origin_two_values": ({"origin": [0.0, 0.0]}, "origin"),
    "origin_string": ({"origin": [0.0, "a", 0.0]}, "origin[1]"),
    "negate_two": ({"negate": 2}, "negate"),
    "mode_unknown": ({"mode": "grey"}, "mode"),
    "missing_image_file": ({"image": "elsewhere.pgm"}, "image"),
}


@pytest.mark.parametrize("case", sorted(BAD_ROS))
def test_bad_ros_yaml(tmp_path: Path, case: str) -> None:
    keys, field = BAD_ROS[case]
    path = write_ros(tmp_path, np.full((2, 2), 254), **keys)
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert_map_error(excinfo, path, field)
    with pytest.raises(MapError):
        load_ros_map(path)


def test_ros_missing_and_unreadable_image(tmp_path: Path) -> None:
    path = write_ros(tmp_path, np.full((2, 2), 254), image="sub/none.pgm")
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert str(tmp_path / "sub" / "none.pgm") in str(assert_map_error(excinfo, path, "image"))

    (tmp_path / "text.pgm").write_text("this is not an image\n")
    path = write_ros(tmp_path, np.full((2, 2), 254), name="t", image="text.pgm")
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert str(tmp_path / "text.pgm") in str(assert_map_error(excinfo, path, "image"))

    (tmp_path / "cut.pgm").write_bytes(b"P5\n100 100\n255\n" + b"\xfe" * 50)  # truncated
    path = write_ros(tmp_path, np.full((2, 2), 254), name="c", image="cut.pgm")
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert_map_error(excinfo, path, "image")


def test_ros_without_free_cells(tmp_path: Path) -> None:
    path = write_ros(tmp_path, np.full((3, 3), 205))
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert_map_error(excinfo, path, "image")
