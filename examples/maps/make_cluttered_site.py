"""Write cluttered_site.pgm and .yaml: a synthetic cluttered SLAM map of about 1,200 m².

Run ``python examples/maps/make_cluttered_site.py``; the output is byte-for-byte the
same every time (seeded).  It imitates what a robot's SLAM leaves of a warehouse floor,
at 0.05 m cells:

* a 40 m x 32 m hall whose walls are ragged (the wall face wanders by up to two cells,
  and scanner noise sticks single occupied cells onto it), inside unknown grey;
* two partition walls with doorways, ragged the same way;
* about 60 boxes (pallets, racks: 0.3-2.5 m sides) and about 45 specks (1-4 cells:
  table legs, poles, noise), scattered over the floor.

``tests/test_maps_nav2.py`` checks that the committed image is this generator's output.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

RESOLUTION = 0.05
SEED = 13
FREE, OCCUPIED, UNKNOWN = 254, 0, 205
HALL = (800, 640)            # pixels: 40 m x 32 m
MARGIN = 10
WALL = 3
BOXES, SPECKS = 60, 45

YAML = f"""# A synthetic cluttered SLAM map (examples/maps/make_cluttered_site.py, seed {SEED}).
image: cluttered_site.pgm
mode: trinary
resolution: {RESOLUTION}
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def _ragged(rng: np.random.Generator, n: int) -> np.ndarray:
    """A wall face's offset per cell along it: a slow random walk in [-2, 2] cells."""
    steps = rng.choice([-1, 0, 0, 0, 0, 0, 1], size=n)
    return np.clip(np.cumsum(steps), -2, 2)


def _wall(img: np.ndarray, rng: np.random.Generator, r: int, c0: int, c1: int,
          vertical: bool) -> None:
    """An occupied wall WALL cells thick along row r (or column r), face ragged both sides."""
    n = c1 - c0
    lo, hi = _ragged(rng, n), _ragged(rng, n)
    for k in range(n):
        a, b = r - WALL // 2 + lo[k], r + WALL // 2 + 1 + hi[k]
        if vertical:
            img[c0 + k, a:b] = OCCUPIED
        else:
            img[a:b, c0 + k] = OCCUPIED


def build_image(seed: int = SEED) -> np.ndarray:
    """The site's occupancy image, row 0 at the top, as uint8 grey levels."""
    rng = np.random.default_rng(seed)
    w, h = HALL
    img = np.full((h + 2 * MARGIN, w + 2 * MARGIN), UNKNOWN, dtype=np.uint8)
    top, left, bottom, right = MARGIN, MARGIN, MARGIN + h, MARGIN + w
    img[top:bottom, left:right] = FREE
    _wall(img, rng, top, left - 2, right + 2, vertical=False)
    _wall(img, rng, bottom - 1, left - 2, right + 2, vertical=False)
    _wall(img, rng, left, top - 2, bottom + 2, vertical=True)
    _wall(img, rng, right - 1, top - 2, bottom + 2, vertical=True)
    # Partitions with 2 m doorways: a vertical one at x = 14 m, a horizontal one at y = 20 m.
    col = left + 280
    _wall(img, rng, col, top, top + 200, vertical=True)
    _wall(img, rng, col, top + 240, bottom, vertical=True)
    row = top + 240
    _wall(img, rng, row, col, col + 200, vertical=False)
    _wall(img, rng, row, col + 240, right, vertical=False)
    # Scanner noise: single occupied cells stuck onto the free side of a wall.
    occupied = img == OCCUPIED
    edge = (img == FREE) & (np.roll(occupied, 1, 0) | np.roll(occupied, -1, 0)
                            | np.roll(occupied, 1, 1) | np.roll(occupied, -1, 1))
    er, ec = np.nonzero(edge)
    pick = rng.random(len(er)) < 0.02
    img[er[pick], ec[pick]] = OCCUPIED
    for _ in range(BOXES):
        bh, bw = rng.integers(6, 50, 2)
        r0 = rng.integers(top + 20, bottom - 20 - bh)
        c0 = rng.integers(left + 20, right - 20 - bw)
        img[r0:r0 + bh, c0:c0 + bw] = OCCUPIED
    for _ in range(SPECKS):
        sh, sw = rng.integers(1, 5, 2)
        r0 = rng.integers(top + 10, bottom - 10)
        c0 = rng.integers(left + 10, right - 10)
        img[r0:r0 + sh, c0:c0 + sw] = OCCUPIED
    return img


def main() -> None:
    here = Path(__file__).parent
    Image.fromarray(build_image()).save(here / "cluttered_site.pgm")
    (here / "cluttered_site.yaml").write_text(YAML, encoding="utf-8")


if __name__ == "__main__":
    main()
