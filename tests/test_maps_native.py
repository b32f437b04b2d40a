"""Tests for geometry.maps.native: the toolkit's own YAML map form, and bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from geometry.errors import MapError
from geometry.maps import load_map, load_native_yaml
from geometry.maps.native import native_from_data

from mapfiles import EXAMPLES, PAPER_BOUNDARY, SQUARE, assert_map_error, write_text


def test_paper_map_to_dict_is_native_form() -> None:
    d = load_native_yaml(EXAMPLES / "paper.yaml").to_dict()
    assert d["boundary"] == [[float(x), float(y)] for x, y in PAPER_BOUNDARY]
    assert all(type(v) is float for p in d["boundary"] for v in p)
    assert d["obstacles"] == []
    assert d["geo_origin"] == {"lat": 51.4545, "lon": -2.5879, "alt": 10.0, "yaw_deg": 0.0}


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


def test_native_from_data_puts_fields_under_the_prefix() -> None:
    # As for the map section of a plan file: schema and polygon errors name "map.<field>".
    bad_point = {"boundary": [[0, 0], [1, "x"], [0, 1]]}
    outside = {"boundary": SQUARE, "obstacles": [[[1, 1], [20, 1], [1, 2]]]}
    for data, field in ((bad_point, "map.boundary[1][1]"), (outside, "map.obstacles[0]")):
        with pytest.raises(MapError) as excinfo:
            native_from_data(data, "plan.yaml", prefix="map")
        assert excinfo.value.field == field
        assert_map_error(excinfo, "plan.yaml", field)
    with pytest.raises(MapError) as excinfo:
        native_from_data(outside, "m.yaml")
    assert excinfo.value.field == "obstacles[0]"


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
