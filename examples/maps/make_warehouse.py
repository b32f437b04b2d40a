"""Write warehouse.pgm, the ROS map_server image of the example warehouse map.

Run ``python examples/maps/make_warehouse.py``; the output is byte-for-byte the
same every time.  Layout (resolution 0.05 m, origin [-2.0, -1.0, 0.0]):

* an unknown (grey 205) margin outside the walls: 38 pixels on the left, 18 on
  the other sides, so the free interior starts exactly at map (0, 0);
* an occupied outer wall, 2 pixels thick, around a free interior of exactly
  30 m x 20 m (600 x 400 pixels), x 0..30, y 0..20;
* six occupied shelves of 8 m x 1 m in two rows (y 5..6 and 14..15), at
  x 2..10, 11..19 and 20..28;
* an unknown grey disc of radius 0.5 m centred at (1, 19), near the top-left corner.

Free area: 600 - 6 * 8 - disc = 600 - 48 - 0.79 = 551.21 m^2 (the disc covers
316 pixels = 0.79 m^2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

RESOLUTION = 0.05
ORIGIN = (-2.0, -1.0)
FREE, OCCUPIED, UNKNOWN = 254, 0, 205
WALL = 2
MARGIN_LEFT, MARGIN = 38, 18
INTERIOR = (600, 400)  # pixels: 30 m x 20 m
SHELVES = [(x0, y0, x0 + 8.0, y0 + 1.0) for y0 in (5.0, 14.0) for x0 in (2.0, 11.0, 20.0)]
BLOB_CENTRE, BLOB_RADIUS = (1.0, 19.0), 0.5


def build_image() -> np.ndarray:
    """The warehouse occupancy image, row 0 at the top, as uint8 grey levels."""
    width = MARGIN_LEFT + WALL + INTERIOR[0] + WALL + MARGIN
    height = MARGIN + WALL + INTERIOR[1] + WALL + MARGIN
    img = np.full((height, width), UNKNOWN, dtype=np.uint8)
    # Pixel (row, col) covers x in [ox + col*res, ...), y in [oy + (height-1-row)*res, ...).
    col_of = lambda x: int(round((x - ORIGIN[0]) / RESOLUTION))  # noqa: E731
    row_of = lambda y: height - int(round((y - ORIGIN[1]) / RESOLUTION))  # noqa: E731

    c0, c1 = col_of(0.0), col_of(30.0)
    r0, r1 = row_of(20.0), row_of(0.0)
    img[r0 - WALL:r1 + WALL, c0 - WALL:c1 + WALL] = OCCUPIED
    img[r0:r1, c0:c1] = FREE
    for x0, y0, x1, y1 in SHELVES:
        img[row_of(y1):row_of(y0), col_of(x0):col_of(x1)] = OCCUPIED

    rows, cols = np.mgrid[0:height, 0:width]
    cx = ORIGIN[0] + (cols + 0.5) * RESOLUTION
    cy = ORIGIN[1] + (height - 1 - rows + 0.5) * RESOLUTION
    blob = (cx - BLOB_CENTRE[0]) ** 2 + (cy - BLOB_CENTRE[1]) ** 2 <= BLOB_RADIUS ** 2
    img[blob] = UNKNOWN
    return img


def main() -> None:
    out = Path(__file__).with_name("warehouse.pgm")
    Image.fromarray(build_image()).save(out)


if __name__ == "__main__":
    main()
