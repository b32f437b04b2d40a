"""Tests for geometry.maps.load: load_map on every kind of file, and the packaged paper map."""

from __future__ import annotations

import pytest

from geometry.errors import MapError
from geometry.maps import PAPER_MAP, GeoOrigin, load_map

from mapfiles import EXAMPLES, assert_map_error


def test_paper_map_area_bounds_and_origin(capsys: pytest.CaptureFixture[str]) -> None:
    m = load_map(EXAMPLES / "paper.yaml")
    assert m.area == pytest.approx(901.0, rel=1e-9)
    assert m.bounds == pytest.approx((-9.0, -12.0, 35.0, 22.0), abs=1e-12)
    assert m.obstacles == ()
    assert m.resolution is None
    assert m.geo_origin == GeoOrigin(lat=51.4545, lon=-2.5879, alt=10.0, yaw_deg=0.0)
    assert m.source == str(EXAMPLES / "paper.yaml")
    assert capsys.readouterr() == ("", "")


def test_packaged_paper_map_is_the_example_map() -> None:
    packaged, example = load_map(PAPER_MAP), load_map(EXAMPLES / "paper.yaml")
    assert packaged.source == str(PAPER_MAP)
    assert packaged.to_dict() == example.to_dict()
    assert packaged.area == example.area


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
