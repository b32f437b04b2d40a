"""Tests of localize.sides: the side of each range line, from the other lines and the map."""

from __future__ import annotations

import math

from geometry import map_from_polygons
from localize import choose_sides

from _profiles import bearing, range_line, ranges_of

EXACT = 1e-9


def test_choose_sides_follows_the_other_lines() -> None:
    truth = (5.0, 4.0)
    lines = [bearing((5.0, 0.0), math.pi / 2, 0.1), bearing((0.0, 4.3), 0.0, 2.0),
             range_line((5.0, 4.0), (5.0, -4.0))]
    for order in (lines, [lines[0], lines[1], range_line((5.0, -4.0), (5.0, 4.0))]):
        out = choose_sides(order)
        (chosen,) = ranges_of(out)
        assert chosen.mirror is None and abs(chosen.point[1] - truth[1]) <= EXACT
        assert len(out) == 3


def test_choose_sides_drops_a_range_it_cannot_place() -> None:
    # Only the bearing through the foot: both sides fit it equally well.
    lines = [bearing((5.0, 0.0), math.pi / 2, 0.1), bearing((5.0, 1.0), math.pi / 2, 0.1),
             range_line((5.0, 4.0), (5.0, -4.0))]
    out = choose_sides(lines)
    assert ranges_of(out) == [] and len(out) == 2


def test_choose_sides_uses_the_map() -> None:
    world = map_from_polygons([[0, 0], [10, 0], [10, 10], [0, 10]], source="box")
    lines = [bearing((5.0, 0.0), math.pi / 2, 0.1), bearing((5.0, 1.0), math.pi / 2, 0.1),
             range_line((5.0, -4.0), (5.0, 4.0))]
    (chosen,) = ranges_of(choose_sides(lines, world))
    assert abs(chosen.point[1] - 4.0) <= EXACT
