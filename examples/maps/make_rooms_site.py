"""Write rooms_site.yaml, a large synthetic site of rooms and corridors (native YAML).

Run ``python examples/maps/make_rooms_site.py``; the output is byte-for-byte the same every
time (the crates come from a seeded generator, and every coordinate is rounded to 1 cm).

Layout, map-frame metres: a 60 m x 40 m hall (x 0..60, y 0..40) with a corridor 4 m wide
along y 18..22.  Five rooms 12 m wide lie on each side of the corridor, separated by walls
0.2 m thick; each room opens on the corridor through a door 2 m wide, and neighbouring rooms
share a door 2 m wide in their dividing wall.  Two crates (0.8-2 m a side) stand in every
room, away from the doors.  The schedule benchmark (``benchmarks/bench_schedule.py``) plans
on it: it is about 2.5 times the free area of the paper's map, so one placement of four
robots cannot triangulate it and a schedule of phases must.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

WIDTH, HEIGHT = 60.0, 40.0
CORRIDOR = (18.0, 22.0)
ROOM_WIDTH = 12.0
WALL = 0.2
DOOR = 2.0
SEED = 13


def _box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    x0, y0, x1, y1 = (round(float(v), 2) for v in (x0, y0, x1, y1))
    return [[x0, y0], [x1, y0],
            [x1, y1], [x0, y1]]


def _walls() -> list[list[list[float]]]:
    """The corridor walls (a door per room) and the walls between rooms (a door each)."""
    out = []
    n_rooms = int(WIDTH / ROOM_WIDTH)
    for y_wall in (CORRIDOR[0] - WALL, CORRIDOR[1]):
        x = 0.0
        for k in range(n_rooms):
            door = k * ROOM_WIDTH + ROOM_WIDTH / 2 - DOOR / 2
            out.append(_box(x, y_wall, door, y_wall + WALL))
            x = door + DOOR
        out.append(_box(x, y_wall, WIDTH, y_wall + WALL))
    for k in range(1, n_rooms):
        xw = k * ROOM_WIDTH - WALL / 2
        for y0, y1 in ((0.0, CORRIDOR[0] - WALL), (CORRIDOR[1] + WALL, HEIGHT)):
            mid = 0.5 * (y0 + y1)
            out.append(_box(xw, y0, xw + WALL, mid - DOOR / 2))
            out.append(_box(xw, mid + DOOR / 2, xw + WALL, y1))
    return out


def _crates(rng: np.random.Generator) -> list[list[list[float]]]:
    """Two crates per room, 1.5 m clear of its walls and of the room's middle band."""
    out = []
    n_rooms = int(WIDTH / ROOM_WIDTH)
    for k in range(n_rooms):
        for y0, y1 in ((0.0, CORRIDOR[0] - WALL), (CORRIDOR[1] + WALL, HEIGHT)):
            for half in (0, 1):
                w, h = rng.uniform(0.8, 2.0, size=2)
                xa = k * ROOM_WIDTH + 1.5 + half * ROOM_WIDTH / 2
                xb = k * ROOM_WIDTH + ROOM_WIDTH / 2 * (half + 1) - 1.5 - w
                cx = rng.uniform(xa, max(xa, xb))
                cy = rng.uniform(y0 + 1.5, y1 - 1.5 - h)
                out.append(_box(cx, cy, cx + w, cy + h))
    return out


def build() -> dict[str, object]:
    """The map as the native YAML mapping."""
    rng = np.random.default_rng(SEED)
    return {"boundary": _box(0.0, 0.0, WIDTH, HEIGHT), "obstacles": _walls() + _crates(rng)}


def main() -> None:
    header = ("# A synthetic site of rooms and corridors, 60 m x 40 m, written by\n"
              "# examples/maps/make_rooms_site.py (do not edit by hand).\n")
    text = header + yaml.safe_dump(build(), sort_keys=False, default_flow_style=None, width=100)
    Path(__file__).with_name("rooms_site.yaml").write_text(text)


if __name__ == "__main__":
    main()
