"""ROS maps as Nav2's map_server reads them, and their conservative conditioning.

Modes (trinary, scale, raw), negate and alpha on hand-made images; keys map_server
ignores; Nav2's depot SLAM map (tests/data/maps); the subset and one-cell promises of
``geometry.maps.condition`` over random rasters; the rounded ``map`` block of plan.yaml.
"""

from __future__ import annotations

import runpy
import time
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from geometry.errors import MapError
from geometry.maps import load_map, load_ros_map
from geometry.maps.condition import condition_map, round_geometry, simplify_inward
from planner import cli

from _plan_bytes import without_search_seconds
from mapfiles import EXAMPLES, assert_map_error, write_ros

DEPOT = Path(__file__).resolve().parent / "data" / "maps" / "depot.yaml"


def _free_cells(m) -> set[tuple[float, float]]:
    """Centres of the unit cells inside a map of resolution 1 and origin 0."""
    x0, y0, x1, y1 = (int(round(v)) for v in m.bounds)
    pts = [(x + 0.5, y + 0.5) for x in range(x0, x1) for y in range(y0, y1)]
    return {p for p in pts if m.free.contains(shapely.Point(p))}


# --------------------------------------------------------------------------- keys


def test_ignored_keys_are_accepted_and_named(tmp_path: Path) -> None:
    path = write_ros(tmp_path, np.full((3, 3), 254), map_type="occupancy", frame_id="map")
    m = load_map(path)
    assert m.area == pytest.approx(9.0, abs=1e-12)
    assert len(m.notes) == 1
    assert "map_type" in m.notes[0] and "frame_id" in m.notes[0] and str(path) in m.notes[0]
    clean = load_ros_map(write_ros(tmp_path, np.full((3, 3), 254), name="clean"))
    assert clean.notes == ()


def test_typo_of_a_missing_key_is_still_an_error(tmp_path: Path) -> None:
    path = write_ros(tmp_path, np.full((2, 2), 254))
    data = yaml.safe_load(path.read_text())
    data["orign"] = data.pop("origin")
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert "did you mean 'origin'" in str(assert_map_error(excinfo, path, "orign"))


def test_missing_threshold_stays_an_error(tmp_path: Path) -> None:
    path = write_ros(tmp_path, np.full((2, 2), 254))
    data = yaml.safe_load(path.read_text())
    del data["free_thresh"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(MapError) as excinfo:
        load_map(path)
    assert_map_error(excinfo, path, "free_thresh")


def test_plan_routes_prints_the_note_once(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = write_ros(tmp_path, np.full((30, 40), 254), resolution=1.0, map_type="occupancy")
    status = cli.main(["--map", str(path), "--shapes", "sq", "--maxiter", "1", "--popsize", "5",
                       "--refine", "none", "--quiet", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 0
    notes = [line for line in err.splitlines() if "note:" in line]
    assert len(notes) == 1 and "map_type" in notes[0]
    assert notes[0].startswith("plan-routes: note: ")


# --------------------------------------------------------------------------- modes


def test_modes_are_case_blind_and_unknown_mode_is_an_error(tmp_path: Path) -> None:
    m = load_ros_map(write_ros(tmp_path, np.full((2, 2), 254), mode="Trinary"))
    assert m.area == pytest.approx(4.0, abs=1e-12)
    path = write_ros(tmp_path, np.full((2, 2), 254), name="b", mode="binary")
    with pytest.raises(MapError) as excinfo:
        load_ros_map(path)
    assert "trinary, scale, raw" in str(assert_map_error(excinfo, path, "mode"))


def test_scale_mode_frees_only_what_rounds_to_zero(tmp_path: Path) -> None:
    # negate 1: occupancy = value / 255.  Thresholds 0.2 and 0.8: span 0.6, so values
    # above 0.2 by less than 0.003 publish as 0 (free); 0.2 + 1/255 publishes as 1.
    row = np.array([[51, 51, 52, 51, 51, 51, 51]])   # 52/255 = 0.2039: value 1
    common = dict(negate=1, free_thresh=0.2, occupied_thresh=0.8)
    trinary = load_ros_map(write_ros(tmp_path, row, name="t", **common))
    scale = load_ros_map(write_ros(tmp_path, row, name="s", mode="scale", **common))
    np.testing.assert_allclose(trinary.bounds, (3.0, 0.0, 7.0, 1.0), atol=1e-12)
    np.testing.assert_allclose(scale.bounds, (3.0, 0.0, 7.0, 1.0), atol=1e-12)
    # 0.2 + 0.0025 rounds to 0: free in scale mode, unknown in trinary.  A 16-bit image
    # gives the fine level: 0.2025 * 65535 = 13271.
    fine = np.array([[13107, 13271, 13107]], dtype=np.uint16)   # 0.2, 0.2025, 0.2
    Image.fromarray(fine).save(tmp_path / "f.png")
    for mode, area in (("scale", 3.0), ("trinary", 1.0)):
        path = write_ros(tmp_path, np.zeros((1, 1)), name=f"f{mode}", mode=mode, **common)
        data = yaml.safe_load(path.read_text())
        data["image"] = "f.png"
        path.write_text(yaml.safe_dump(data))
        assert load_ros_map(path).area == pytest.approx(area, abs=1e-12), mode


def test_raw_mode_takes_the_value_itself(tmp_path: Path) -> None:
    # Raw: 0 is free, 1..100 are occupancy values (not free), above 100 unknown.
    row = np.array([[0, 0, 1, 0, 0, 0, 100, 254, 0]])
    m = load_ros_map(write_ros(tmp_path, row, mode="raw"))
    np.testing.assert_allclose(m.bounds, (3.0, 0.0, 6.0, 1.0), atol=1e-12)
    # negate and the thresholds play no part in raw mode.
    n = load_ros_map(write_ros(tmp_path, row, name="n", mode="raw", negate=1, free_thresh=0.9,
                               occupied_thresh=0.95))
    assert n.free.equals(m.free)


def test_negate_in_trinary_and_scale(tmp_path: Path) -> None:
    pixels = np.full((3, 4), 254)
    pixels[1, 1] = 0
    for mode in ("trinary", "scale"):
        plain = load_ros_map(write_ros(tmp_path, pixels, name=f"p{mode}", mode=mode))
        negated = load_ros_map(write_ros(tmp_path, 255 - pixels, name=f"n{mode}", mode=mode,
                                         negate=1))
        assert plain.area == pytest.approx(11.0, abs=1e-12)
        assert negated.free.equals(plain.free)
        # White read as occupied: with negate the original image has one free cell.
        flipped = load_ros_map(write_ros(tmp_path, pixels, name=f"f{mode}", mode=mode, negate=1))
        assert flipped.area == pytest.approx(1.0, abs=1e-12)


def test_transparent_pixels_are_unknown_except_in_raw(tmp_path: Path) -> None:
    rgba = np.zeros((1, 4, 4), dtype=np.uint8)
    rgba[0, :, :3] = 254
    rgba[0, :, 3] = (255, 255, 128, 255)      # the third pixel half transparent
    Image.fromarray(rgba).save(tmp_path / "a.png")
    for mode, bounds in (("trinary", (0.0, 0.0, 2.0, 1.0)), ("scale", (0.0, 0.0, 2.0, 1.0))):
        path = write_ros(tmp_path, np.zeros((1, 1)), name=mode, mode=mode, image="a.png")
        np.testing.assert_allclose(load_ros_map(path).bounds, bounds, atol=1e-12)
    grey = np.zeros((1, 4, 4), dtype=np.uint8)
    grey[0, :, 3] = (255, 255, 0, 255)        # raw: value 0 everywhere, alpha ignored
    Image.fromarray(grey).save(tmp_path / "r.png")
    path = write_ros(tmp_path, np.zeros((1, 1)), name="raw", mode="raw", image="r.png")
    assert load_ros_map(path).area == pytest.approx(4.0, abs=1e-12)


# --------------------------------------------------------------------------- the depot


def test_depot_loads() -> None:
    m = load_map(DEPOT)
    # Measured: 174,677 free cells of 0.05 m in the largest part = 436.6925 m2.
    assert m.area == pytest.approx(436.6925, abs=0.01)
    assert len(m.obstacles) == 151
    assert m.resolution == pytest.approx(0.05, rel=1e-12)
    np.testing.assert_allclose(m.bounds[2:], (30.2, 15.35), atol=0.05 + 1e-9)
    assert m.notes == ()


@pytest.mark.slow  # conditioning the depot takes about 4 s on 2 shared cores
def test_depot_conditioned_is_lighter_inside_and_keeps_specks() -> None:
    m = load_map(DEPOT)
    c, report = condition_map(m, speck_size=1.0)
    assert report.vertices_before == 3028
    assert report.vertices_after < 0.6 * report.vertices_before
    assert c.free.within(round_geometry(m.free))
    inner = c.free.buffer(-1e-9)
    shapely.prepare(inner)
    for ring in m.free.interiors:  # every speck stays closed: an obstacle or outside
        assert not inner.intersects(shapely.Polygon(ring)), ring.bounds


@pytest.mark.slow  # conditioning, then a short plan-routes run on the depot
def test_depot_plans(tmp_path: Path) -> None:
    t0 = time.perf_counter()
    status = cli.main(["--map", str(DEPOT), "--shapes", "tri,sq", "--clearance", "0.3",
                       "--maxiter", "2", "--popsize", "8", "--refine", "none", "--quiet",
                       "--out", str(tmp_path)])
    assert status == 0
    plan = yaml.safe_load((tmp_path / "plan.yaml").read_text())
    assert len(plan["robots"]) == 2
    assert time.perf_counter() - t0 < 120.0


# --------------------------------------------------------------------------- conditioning


@st.composite
def rasters(draw: st.DrawFn) -> np.ndarray:
    """A free field with random rectangular blobs and single-cell specks, as 0/254."""
    h, w = draw(st.integers(8, 24)), draw(st.integers(8, 24))
    img = np.full((h, w), 254, dtype=np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = 0
    for _ in range(draw(st.integers(0, 6))):
        r, c = draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))
        img[r:r + draw(st.integers(1, 6)), c:c + draw(st.integers(1, 6))] = 0
    for _ in range(draw(st.integers(0, 8))):
        img[draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1))] = 0
    # A ragged edge: a random walk eats into the free field from the top.
    depth = np.clip(np.cumsum(draw(st.lists(st.integers(-1, 1), min_size=w, max_size=w))), 0, 3)
    for c, d in enumerate(depth):
        img[:1 + d, c] = 0
    return img


def _within(a: shapely.Geometry, b: shapely.Geometry, dist: float) -> bool:
    """Every point of a lies within dist of b (the buffer's chords lose < 0.1 %)."""
    return a.difference(b.buffer(dist * 1.001, quad_segs=32)).length < 1e-9


@settings(max_examples=40, deadline=None)
@given(rasters(), st.sampled_from([1.0, 0.05, 0.03]), st.sampled_from([(0.0, 0.0), (-14.8, 3.33)]))
def test_conditioned_is_inside_and_within_one_cell(tmp_path_factory: pytest.TempPathFactory,
                                                  img: np.ndarray, res: float,
                                                  origin: tuple[float, float]) -> None:
    tmp = tmp_path_factory.mktemp("r")
    if not (img == 254).any():
        return
    raw = load_ros_map(write_ros(tmp, img, resolution=res, origin=[*origin, 0.0]))
    cond, report = condition_map(raw, speck_size=0.0)
    reference = round_geometry(raw.free)
    assert cond.free.is_valid
    assert cond.free.difference(reference).area <= 1e-12 * reference.area   # a subset
    assert cond.free.within(reference.buffer(1e-9))
    assert _within(cond.free.boundary, reference.boundary, res)             # one cell, ...
    assert _within(reference.boundary, cond.free.boundary, res)             # ... both ways
    assert report.vertices_after <= report.vertices_before


@settings(max_examples=25, deadline=None)
@given(rasters())
def test_specks_become_boxes_that_contain_them(tmp_path_factory: pytest.TempPathFactory,
                                               img: np.ndarray) -> None:
    tmp = tmp_path_factory.mktemp("s")
    raw = load_ros_map(write_ros(tmp, img, resolution=0.1))
    cond, report = condition_map(raw, speck_size=0.45)
    assert cond.free.within(round_geometry(raw.free).buffer(1e-9))
    for ring in raw.free.interiors:
        hole = shapely.Polygon(ring)
        assert not hole.buffer(-1e-9).intersects(cond.free)      # never dropped
        if max(np.ptp(np.asarray(ring.coords), axis=0)) < 0.45:
            box = shapely.box(*hole.bounds)
            assert not box.buffer(-1e-9).intersects(cond.free)   # its box is closed too
    assert report.specks >= 0


def test_staircase_loses_vertices_and_stays_inside() -> None:
    # A 45-degree staircase of 20 unit steps: the inner diagonal replaces it.
    pts = [(0.0, 0.0), (20.0, 0.0)]
    for k in range(20):
        pts += [(20.0 - k, k + 1.0), (19.0 - k, k + 1.0)]
    stairs = shapely.Polygon(pts[:-1] + [(0.0, 20.0)])
    poly, n = simplify_inward(stairs, 1.0)
    assert n == 3
    assert poly.within(stairs)
    assert stairs.area - poly.area == pytest.approx(10.0, abs=1e-9)


def test_native_map_is_unchanged() -> None:
    paper = load_map(EXAMPLES / "paper.yaml")
    same, report = condition_map(paper)
    assert same is paper and report.vertices_after == report.vertices_before


def test_bad_speck_size_is_an_error() -> None:
    paper = load_map(EXAMPLES / "paper.yaml")
    with pytest.raises(MapError, match="speck_size"):
        condition_map(paper, speck_size=-1.0)


# --------------------------------------------------------------------------- plan.yaml and fits


def test_plan_yaml_map_block_is_rounded_and_inside(tmp_path: Path) -> None:
    img = np.full((120, 160), 254, dtype=np.uint8)
    img[40:60, 50:90] = 0
    img[:3, :] = 0
    img[100, 20] = 0                                  # a speck
    path = write_ros(tmp_path, img, resolution=0.15, origin=[-14.8, -3.7, 0.0])
    out = tmp_path / "out"
    assert cli.main(["--map", str(path), "--shapes", "sq", "--maxiter", "1", "--popsize", "5",
                     "--refine", "none", "--quiet", "--clearance", "0.2", "--out", str(out)]) == 0
    text = (out / "plan.yaml").read_text()
    plan = yaml.safe_load(text)
    numbers = [v for ring in [plan["map"]["boundary"], *plan["map"]["obstacles"]] for p in ring
               for v in p]
    assert all(v == round(v, 6) for v in numbers)
    assert "99999999" not in text and "00000001" not in text
    written = shapely.Polygon(plan["map"]["boundary"]).difference(
        shapely.union_all([shapely.Polygon(o) for o in plan["map"]["obstacles"]]))
    assert written.within(round_geometry(load_ros_map(path).free).buffer(1e-9))
    again = tmp_path / "again"
    assert cli.main(["--map", str(path), "--shapes", "sq", "--maxiter", "1", "--popsize", "5",
                     "--refine", "none", "--quiet", "--clearance", "0.2", "--out", str(again)]) == 0
    # Same seed, same bytes (but for the search's wall time).
    assert (without_search_seconds((again / "plan.yaml").read_bytes())[0]
            == without_search_seconds(text.encode())[0])


def test_ros_map_where_nothing_fits_is_exit_2(tmp_path: Path,
                                              capsys: pytest.CaptureFixture) -> None:
    path = write_ros(tmp_path, np.full((4, 200), 254), resolution=0.05)   # 10 m x 0.2 m
    status = cli.main(["--map", str(path), "--shapes", "tri", "--quiet",
                       "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and "--shapes" in err[0] and str(path) in err[0]
    assert not (tmp_path / "out").exists()


def test_cluttered_site_matches_its_generator() -> None:
    path = EXAMPLES / "cluttered_site.pgm"
    assert path.stat().st_size < 600_000
    generator = runpy.run_path(str(EXAMPLES / "make_cluttered_site.py"))
    np.testing.assert_array_equal(generator["build_image"](), np.asarray(Image.open(path)))
    assert (EXAMPLES / "cluttered_site.yaml").read_text() == generator["YAML"]
    m = load_map(EXAMPLES / "cluttered_site.yaml")
    assert 1000.0 <= m.area <= 1500.0
    assert 80 <= len(m.obstacles) <= 120
