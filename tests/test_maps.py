"""Tests for geometry.maps: native YAML, ROS map_server and GeoJSON maps, and bad input."""

from __future__ import annotations

import json
import math
import runpy
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml
from PIL import Image

from geometry.errors import MapError
from geometry.maps import (
    GeoOrigin,
    Map,
    geodetic_to_map,
    load_geojson,
    load_map,
    load_native_yaml,
    load_ros_map,
    map_from_polygons,
    map_to_geodetic,
    write_geojson,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "maps"
PAPER_BOUNDARY = [(-9, -4), (17, -4), (17, -10), (23, -12), (29, -12), (35, -9), (35, 12),
                  (29, 12), (29, 22), (21, 22), (21, 14), (3, 14), (3, 8), (-9, 8)]
SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]


def assert_map_error(excinfo: pytest.ExceptionInfo, path: Path | str, field: str | None) -> MapError:
    """The error is a one-line MapError naming the file and (when given) the field."""
    err = excinfo.value
    assert isinstance(err, MapError) and isinstance(err, ValueError)
    text = str(err)
    assert "\n" not in text
    assert str(path) in text
    if field is not None:
        assert field in err.field, (field, err.field)
        assert field in text
    return err


def write_text(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def write_ros(tmp_path: Path, pixels: np.ndarray, name: str = "m", image_suffix: str = ".pgm",
              **keys: object) -> Path:
    """A ROS map in tmp_path: the image from ``pixels`` and a YAML with map_saver defaults."""
    image = tmp_path / f"{name}{image_suffix}"
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(image)
    cfg: dict[str, object] = {"image": image.name, "resolution": 1.0, "origin": [0.0, 0.0, 0.0],
                              "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
    cfg.update(keys)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    return path


# --------------------------------------------------------------------------- example maps


def test_paper_map_area_bounds_and_origin(capsys: pytest.CaptureFixture[str]) -> None:
    m = load_map(EXAMPLES / "paper.yaml")
    assert m.area == pytest.approx(901.0, rel=1e-9)
    assert m.bounds == pytest.approx((-9.0, -12.0, 35.0, 22.0), abs=1e-12)
    assert m.obstacles == ()
    assert m.resolution is None
    assert m.geo_origin == GeoOrigin(lat=51.4545, lon=-2.5879, alt=10.0, yaw_deg=0.0)
    assert m.source == str(EXAMPLES / "paper.yaml")
    assert capsys.readouterr() == ("", "")


def test_paper_map_to_dict_is_native_form() -> None:
    d = load_native_yaml(EXAMPLES / "paper.yaml").to_dict()
    assert d["boundary"] == [[float(x), float(y)] for x, y in PAPER_BOUNDARY]
    assert all(type(v) is float for p in d["boundary"] for v in p)
    assert d["obstacles"] == []
    assert d["geo_origin"] == {"lat": 51.4545, "lon": -2.5879, "alt": 10.0, "yaw_deg": 0.0}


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


# --------------------------------------------------------------------------- native YAML


def test_native_winding_does_not_matter(tmp_path: Path) -> None:
    ccw = {"boundary": SQUARE, "obstacles": [[[2, 2], [2, 4], [4, 4], [4, 2]]]}
    cw = {"boundary": SQUARE[::-1], "obstacles": [[[2, 2], [4, 2], [4, 4], [2, 4]]]}
    a = load_native_yaml(write_text(tmp_path, "a.yaml", yaml.safe_dump(ccw)))
    b = load_native_yaml(write_text(tmp_path, "b.yaml", yaml.safe_dump(cw)))
    assert a.area == pytest.approx(96.0, rel=1e-12)
    assert b.area == pytest.approx(a.area, rel=1e-12)
    assert a.boundary.exterior.is_ccw and b.boundary.exterior.is_ccw
    assert all(ob.exterior.is_ccw for ob in a.obstacles + b.obstacles)


def test_native_to_dict_round_trip(tmp_path: Path) -> None:
    src = {"boundary": SQUARE + [[0, 0]],  # a repeated closing point is fine
           "obstacles": [[[1, 1], [3, 1], [3, 3]], [[9, 9], [10, 9], [10, 10], [9, 10]]],
           "geo_origin": {"lat": 10.5, "lon": 20.25, "yaw_deg": 30}}
    m = load_map(write_text(tmp_path, "m.yaml", yaml.safe_dump(src)))
    assert m.area == pytest.approx(100.0 - 2.0 - 1.0, rel=1e-12)
    d = m.to_dict()
    assert len(d["boundary"]) == 4 and len(d["obstacles"]) == 2
    assert d["geo_origin"] == {"lat": 10.5, "lon": 20.25, "alt": 0.0, "yaw_deg": 30.0}
    again = load_map(write_text(tmp_path, "again.yaml", yaml.safe_dump(d)))
    assert again.area == pytest.approx(m.area, rel=1e-12)
    assert again.to_dict() == d


def test_obstacles_splitting_the_boundary_give_a_multipolygon() -> None:
    m = map_from_polygons(SQUARE, [[(4, -0.0), (6, 0), (6, 10), (4, 10)]])
    assert m.free.geom_type == "MultiPolygon"
    assert m.area == pytest.approx(80.0, rel=1e-12)


def test_map_from_polygons_accepts_shapely() -> None:
    outer = shapely.Polygon(SQUARE, holes=[[(1, 1), (2, 1), (2, 2), (1, 2)]])
    m = map_from_polygons(outer, [shapely.box(5, 5, 6, 7)], source="mine")
    assert m.area == pytest.approx(100.0 - 1.0 - 2.0, rel=1e-12)
    assert len(m.obstacles) == 2 and m.source == "mine"


# --------------------------------------------------------------------------- ROS maps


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
    rgba[0, 0] = (254, 254, 254, 0)  # free; alpha is ignored
    rgba[0, 1] = (254, 254, 254, 255)
    rgba[0, 2] = (254, 0, 254, 255)  # mean 169: occupancy 0.34, unknown
    Image.fromarray(rgba).save(tmp_path / "c.png")
    cfg = {"image": "c.png", "resolution": 1.0, "origin": [0.0, 0.0, 0.0],
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    m = load_map(write_text(tmp_path, "c.yaml", yaml.safe_dump(cfg)))
    np.testing.assert_allclose(m.bounds, (0.0, 0.0, 2.0, 1.0), atol=1e-12)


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


def test_ros_large_image_is_fast(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    pixels = np.full((1000, 1000), 254, dtype=np.uint8)
    for _ in range(300):
        r, c = rng.integers(0, 970, 2)
        h, w = rng.integers(2, 30, 2)
        pixels[r:r + h, c:c + w] = 0
    pixels[rng.random((1000, 1000)) < 0.01] = 205  # scanner speckle
    path = write_ros(tmp_path, pixels, resolution=0.05)
    start = time.perf_counter()
    m = load_ros_map(path)
    elapsed = time.perf_counter() - start
    assert elapsed < 2.0
    assert m.free.is_valid
    assert m.area <= (pixels == 254).sum() * 0.05 ** 2 + 1e-6


# --------------------------------------------------------------------------- GeoJSON and geodesy


ORIGIN = GeoOrigin(lat=51.4545, lon=-2.5879, alt=10.0, yaw_deg=30.0)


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


def test_geojson_round_trip(tmp_path: Path) -> None:
    m = map_from_polygons(PAPER_BOUNDARY, [[(0, 0), (2, 0), (2, 1), (0, 1)]], geo_origin=ORIGIN)
    path = tmp_path / "m.geojson"
    write_geojson(m, path)
    for back in (load_geojson(path, ORIGIN), load_geojson(path), load_map(path)):
        np.testing.assert_allclose(np.asarray(back.boundary.exterior.coords),
                                   np.asarray(m.boundary.exterior.coords), atol=1e-6)
        np.testing.assert_allclose(np.asarray(back.obstacles[0].exterior.coords),
                                   np.asarray(m.obstacles[0].exterior.coords), atol=1e-6)
        assert back.area == pytest.approx(901.0 - 2.0, rel=1e-9)
        assert back.geo_origin == ORIGIN


def test_write_geojson_needs_geo_origin(tmp_path: Path) -> None:
    with pytest.raises(MapError) as excinfo:
        write_geojson(map_from_polygons(SQUARE, source="sq"), tmp_path / "x.geojson")
    assert_map_error(excinfo, "sq", "geo_origin")
    assert not (tmp_path / "x.geojson").exists()


def _lonlat_square(origin: GeoOrigin, size: float = 100.0) -> list[list[float]]:
    geo = map_to_geodetic(np.array([[0, 0], [size, 0], [size, size], [0, size], [0, 0]], float), origin)
    return [[float(lon), float(lat)] for lat, lon, _ in geo]


@pytest.mark.parametrize("wrap", ["bare", "feature", "collection", "multi"])
def test_geojson_containers_and_centroid_origin(tmp_path: Path, wrap: str) -> None:
    ring = _lonlat_square(GeoOrigin(lat=45.0, lon=7.0))
    geometry = {"type": "Polygon", "coordinates": [ring]}
    if wrap == "multi":
        geometry = {"type": "MultiPolygon", "coordinates": [[ring]]}
    doc: dict = geometry
    if wrap in ("feature", "collection"):
        doc = {"type": "Feature", "properties": {}, "geometry": geometry}
    if wrap == "collection":
        doc = {"type": "FeatureCollection", "features": [doc]}
    path = write_text(tmp_path, "m.json", json.dumps(doc))
    m = load_map(path)
    assert m.area == pytest.approx(10_000.0, rel=1e-6)
    centre = shapely.Polygon(ring).centroid
    assert m.geo_origin == GeoOrigin(lat=centre.y, lon=centre.x, alt=0.0, yaw_deg=0.0)
    np.testing.assert_allclose(m.free.centroid.coords[0], (0.0, 0.0), atol=0.01)


def test_geojson_origin_from_feature_properties(tmp_path: Path) -> None:
    origin = GeoOrigin(lat=45.0, lon=7.0, alt=0.0, yaw_deg=0.0)
    doc = {"type": "Feature", "properties": {"geo_origin": {"lat": 45.0, "lon": 7.0}},
           "geometry": {"type": "Polygon", "coordinates": [_lonlat_square(origin)]}}
    m = load_geojson(write_text(tmp_path, "m.geojson", json.dumps(doc)))
    assert m.geo_origin == origin
    np.testing.assert_allclose(m.bounds, (0.0, 0.0, 100.0, 100.0), atol=1e-6)


# --------------------------------------------------------------------------- bad input

BAD_NATIVE = {
    "empty": ("", None),
    "only_comments": ("# nothing here\n", None),
    "invalid_yaml": ("boundary: [[0, 0], [1, 0]\nobstacles: x\n", "line"),
    "tab_yaml": ("boundary:\n\t- [0, 0]\n", "line"),
    "top_level_list": ("- [0, 0]\n- [1, 0]\n", None),
    "top_level_scalar": ("just words\n", None),
    "too_few_points": ("boundary: [[0, 0], [1, 0]]\n", "boundary"),
    "duplicate_points": ("boundary: [[0, 0], [1, 0], [1, 0]]\n", "boundary"),
    "self_intersecting": ("boundary: [[0, 0], [2, 2], [0, 2], [2, 0]]\n", "boundary"),
    "zero_area": ("boundary: [[0, 0], [1, 1], [2, 2]]\n", "boundary"),
    "nan": ("boundary: [[0, 0], [1, .nan], [0, 1]]\n", "boundary[1][1]"),
    "inf": ("boundary: [[0, 0], [1, 0], [-.inf, 1]]\n", "boundary[2][0]"),
    "non_numeric": ("boundary: [[0, 0], [abc, 0], [0, 1]]\n", "boundary[1][0]"),
    "quoted_number": ("boundary: [[0, 0], ['3', 0], [0, 1]]\n", "boundary[1][0]"),
    "boolean": ("boundary: [[0, 0], [true, 0], [0, 1]]\n", "boundary[1][0]"),
    "three_coords": ("boundary: [[0, 0, 0], [1, 0], [0, 1]]\n", "boundary[0]"),
    "one_coord": ("boundary: [[0, 0], [1], [0, 1]]\n", "boundary[1]"),
    "boundary_not_list": ("boundary: 5\n", "boundary"),
    "missing_boundary": ("obstacles: []\n", "boundary"),
    "unknown_key": ("boundary: [[0, 0], [1, 0], [0, 1]]\nobstacle: []\n", "obstacle"),
    "unknown_geo_key": ("boundary: [[0, 0], [1, 0], [0, 1]]\ngeo_origin: {lat: 1, lon: 2, yaw: 3}\n",
                        "geo_origin.yaw"),
    "geo_lat_range": ("boundary: [[0, 0], [1, 0], [0, 1]]\ngeo_origin: {lat: 91, lon: 2}\n",
                      "geo_origin.lat"),
    "geo_lat_string": ("boundary: [[0, 0], [1, 0], [0, 1]]\ngeo_origin: {lat: 'x', lon: 2}\n",
                       "geo_origin.lat"),
    "obstacle_outside": ("boundary: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
                         "obstacles: [[[1, 1], [2, 1], [2, 2]], [[3, 3], [5, 3], [5, 5], [3, 5]]]\n",
                         "obstacles[1]"),
    "obstacle_self_intersecting": ("boundary: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
                                   "obstacles: [[[1, 1], [2, 2], [1, 2], [2, 1]]]\n", "obstacles[0]"),
    "obstacle_two_points": ("boundary: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
                            "obstacles: [[[1, 1], [2, 2]]]\n", "obstacles[0]"),
    "obstacle_nan": ("boundary: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
                     "obstacles: [[[1, 1], [2, .nan], [1, 2]]]\n", "obstacles[0][1][1]"),
    "obstacles_cover_all": ("boundary: [[0, 0], [4, 0], [4, 4], [0, 4]]\n"
                            "obstacles: [[[0, 0], [4, 0], [4, 4], [0, 4]]]\n", "obstacles"),
}


@pytest.mark.parametrize("case", sorted(BAD_NATIVE))
def test_bad_native_yaml(tmp_path: Path, case: str) -> None:
    text, field = BAD_NATIVE[case]
    path = write_text(tmp_path, f"{case}.yaml", text)
    for loader in (load_map, load_native_yaml):
        with pytest.raises(MapError) as excinfo:
            loader(path)
        assert_map_error(excinfo, path, field)


def test_bad_native_messages_say_what_was_found(tmp_path: Path) -> None:
    cases = {
        "self_intersecting": "Self-intersection",
        "zero_area": "zero area",
        "unknown_key": "did you mean 'obstacles'",
        "non_numeric": "'abc'",
        "nan": "nan",
        "empty": "empty file",
    }
    for case, words in cases.items():
        with pytest.raises(MapError) as excinfo:
            load_map(write_text(tmp_path, f"{case}.yaml", BAD_NATIVE[case][0]))
        assert words in str(excinfo.value)
    with pytest.raises(MapError) as excinfo:
        load_map(write_text(tmp_path, "syntax.yaml", BAD_NATIVE["invalid_yaml"][0]))
    assert "line 2" in excinfo.value.field


def test_missing_and_binary_files(tmp_path: Path) -> None:
    for name in ("nope.yaml", "nope.geojson"):
        with pytest.raises(MapError) as excinfo:
            load_map(tmp_path / name)
        assert_map_error(excinfo, tmp_path / name, None)
    for name in ("bin.yaml", "bin.geojson"):
        path = tmp_path / name
        path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00\x01binary")
        with pytest.raises(MapError) as excinfo:
            load_map(path)
        assert_map_error(excinfo, path, None)
    with pytest.raises(MapError) as excinfo:
        load_map(tmp_path)
    assert_map_error(excinfo, tmp_path, None)
    with pytest.raises(MapError) as excinfo:  # the PGM itself is not a map file
        load_map(EXAMPLES / "warehouse.pgm")
    assert_map_error(excinfo, EXAMPLES / "warehouse.pgm", None)


def test_map_from_polygons_bad_input() -> None:
    with pytest.raises(MapError) as excinfo:
        map_from_polygons([(0, 0), (1, 0)], source="arg")
    assert_map_error(excinfo, "arg", "boundary")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons([(0, 0), (1, 0), (math.nan, 1)])
    assert_map_error(excinfo, "map", "boundary[2]")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons(SQUARE, [[(1, 1), (20, 1), (1, 2)]])
    assert_map_error(excinfo, "map", "obstacles[0]")
    with pytest.raises(MapError) as excinfo:
        map_from_polygons(SQUARE, geo_origin=GeoOrigin(lat=100.0, lon=0.0))
    assert_map_error(excinfo, "map", "geo_origin.lat")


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
    "mode_scale": ({"mode": "scale"}, "mode"),
    "unknown_key": ({"orign": [0, 0, 0]}, "orign"),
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


def _geojson(tmp_path: Path, doc: object, name: str = "m.geojson") -> Path:
    return write_text(tmp_path, name, doc if isinstance(doc, str) else json.dumps(doc))


RING = [[7.0, 45.0], [7.001, 45.0], [7.001, 45.001], [7.0, 45.001], [7.0, 45.0]]
FAR_RING = [[8.0, 46.0], [8.001, 46.0], [8.001, 46.001], [8.0, 46.001], [8.0, 46.0]]
BAD_GEOJSON = {
    "wrong_type_feature": ({"type": "Feature", "properties": {},
                            "geometry": {"type": "Point", "coordinates": [7.0, 45.0]}}, "geometry.type"),
    "wrong_type_collection": ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "LineString", "coordinates": RING}}]}, "geometry.type"),
    "wrong_type_bare": ({"type": "Point", "coordinates": [7.0, 45.0]}, "type"),
    "not_geojson": ({"hello": 1}, "type"),
    "top_level_list": ([1, 2], None),
    "two_features": ({"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [RING]}}] * 2}, "features"),
    "multipolygon_two_parts": ({"type": "MultiPolygon", "coordinates": [[RING], [FAR_RING]]}, "coordinates"),
    "invalid_json": ('{"type": "Polygon",\n "coordinates": [[1, 2]', "line 2"),
    "empty": ("", "line 1"),
    "string_coordinate": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], ["7", 45.0], [7.0, 45.001]]]},
                          "coordinates[0][1][0]"),
    "latitude_range": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], [7.1, 95.0], [7.0, 45.1]]]},
                       "coordinates[0][1]"),
    "self_intersecting": ({"type": "Polygon", "coordinates": [[[7.0, 45.0], [7.001, 45.001],
                                                              [7.0, 45.001], [7.001, 45.0]]]},
                          "coordinates[0]"),
    "bad_geo_origin": ({"type": "Polygon", "coordinates": [RING], "geo_origin": {"lat": 45.0}},
                       "geo_origin.lon"),
    "hole_outside": ({"type": "Polygon", "coordinates": [RING, FAR_RING]}, "coordinates[1]"),
}


@pytest.mark.parametrize("case", sorted(BAD_GEOJSON))
def test_bad_geojson(tmp_path: Path, case: str) -> None:
    doc, field = BAD_GEOJSON[case]
    path = _geojson(tmp_path, doc)
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    err = assert_map_error(excinfo, path, field)
    if case.startswith("wrong_type"):
        assert err.expected == "Polygon or MultiPolygon"
    if case == "multipolygon_two_parts":
        assert "2 disjoint polygons" in err.found and "a single polygon" in err.expected


def test_map_is_frozen() -> None:
    m = map_from_polygons(SQUARE)
    assert isinstance(m, Map)
    with pytest.raises(AttributeError):
        m.source = "other"  # type: ignore[misc]
