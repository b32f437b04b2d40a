"""Transit paths: in M, at least the clearance from every wall (exact distance), and short."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import map_from_polygons
from geometry.errors import InputError
from planner.transit import TransitSpace, path_length, transit_path
from mapfiles import PAPER_BOUNDARY

HALL = map_from_polygons([[0, 0], [20, 0], [20, 10], [0, 10]],
                         [[[9, 0], [11, 0], [11, 8], [9, 8]]])


def _holds(world, path: np.ndarray, clearance: float) -> tuple[bool, float]:
    line = shapely.LineString(path)
    return bool(world.free.covers(line)), float(shapely.distance(line, world.free.boundary))


def test_around_a_wall_is_close_to_the_shortest_path() -> None:
    path = transit_path(HALL, (5, 2), (15, 2), clearance=0.5)
    inside, gap = _holds(HALL, path, 0.5)
    assert inside and gap >= 0.5 - 1e-9
    # Any path must pass above y = 8.5 between x = 9 and 11: this bounds it from below.
    bound = 2 * math.hypot(4, 6.5) + 2
    assert bound - 1e-9 <= path_length(path) <= 1.015 * bound
    np.testing.assert_allclose(path[0], (5, 2), atol=1e-12)
    np.testing.assert_allclose(path[-1], (15, 2), atol=1e-12)


def test_in_sight_is_a_straight_segment() -> None:
    path = transit_path(HALL, (2, 2), (2, 8), clearance=0.5)
    np.testing.assert_allclose(path, [[2, 2], [2, 8]], atol=1e-12)


def test_no_way_through_is_an_input_error() -> None:
    closed = map_from_polygons([[0, 0], [20, 0], [20, 10], [0, 10]],
                               [[[9, 0], [11, 0], [11, 10], [9, 10]]])
    with pytest.raises(InputError, match="goal"):
        transit_path(closed, (5, 2), (15, 2), clearance=0.5)
    # A gap narrower than twice the clearance is closed too.
    narrow = map_from_polygons([[0, 0], [20, 0], [20, 10], [0, 10]],
                               [[[9, 0], [11, 0], [11, 9.2], [9, 9.2]]])
    with pytest.raises(InputError, match="0.5 m from the walls"):
        transit_path(narrow, (5, 2), (15, 2), clearance=0.5)


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_bad_clearance(bad: float) -> None:
    with pytest.raises(InputError, match="clearance"):
        transit_path(HALL, (5, 2), (15, 2), clearance=bad)


@pytest.mark.parametrize("bad", [(1, 2, 3), (math.nan, 1), ("a", "b")])
def test_bad_point(bad: object) -> None:
    with pytest.raises(InputError, match="start"):
        transit_path(HALL, bad, (15, 2), clearance=0.5)


def test_an_end_too_close_to_a_wall_has_no_path() -> None:
    with pytest.raises(InputError, match="goal"):
        transit_path(HALL, (5, 2), (10.5, 8.2), clearance=0.5)


def test_space_is_reused_and_gives_the_same_path() -> None:
    space = TransitSpace.build(HALL, 0.5)
    np.testing.assert_array_equal(transit_path(space, (5, 2), (15, 2)),
                                  transit_path(HALL, (5, 2), (15, 2), clearance=0.5))


@st.composite
def _site(draw: st.DrawFn) -> tuple:
    boxes = []
    for _ in range(draw(st.integers(0, 5))):
        x = draw(st.floats(2, 24))
        y = draw(st.floats(2, 14))
        boxes.append([[x, y], [x + draw(st.floats(0.3, 5)), y],
                      [x + draw(st.floats(0.3, 5)), y + draw(st.floats(0.3, 5))],
                      [x, y + draw(st.floats(0.3, 5))]])
    clearance = draw(st.sampled_from([0.0, 0.25, 0.5]))
    ends = [(draw(st.floats(0.7, 29.3)), draw(st.floats(0.7, 19.3))) for _ in range(2)]
    return boxes, clearance, ends


@settings(max_examples=25, deadline=None)
@given(_site())
def test_every_transit_keeps_the_clearance(site: tuple) -> None:
    boxes, clearance, (a, b) = site
    world = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]],
                              [shapely.convex_hull(shapely.Polygon(q)).exterior.coords[:-1]
                               for q in boxes])
    try:
        path = transit_path(world, a, b, clearance=clearance)
    except InputError:
        # Only an end too near a wall, or ends the clearance cuts apart, may fail.
        grown = shapely.buffer(world.free, -clearance) if clearance else world.free
        ends = shapely.points([a, b])
        parts = [g for g in getattr(grown, "geoms", [grown]) if not g.is_empty]
        same = any(bool(np.all(shapely.covers(part, ends))) for part in parts)
        assert not same or min(shapely.distance(world.free.boundary, ends)) < clearance + 0.6
        return
    inside, gap = _holds(world, path, clearance)
    assert inside
    assert gap >= clearance - 1e-9
    np.testing.assert_allclose(path[[0, -1]], [a, b], atol=1e-12)


def test_paper_map_transit_keeps_the_clearance() -> None:
    world = map_from_polygons(PAPER_BOUNDARY)
    path = transit_path(world, (-7, 0), (33, -8), clearance=0.5)
    inside, gap = _holds(world, path, 0.5)
    assert inside and gap >= 0.5 - 1e-9
    assert path_length(path) >= math.hypot(40, 8) - 1e-9
