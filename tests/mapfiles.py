"""Shared helpers of the map tests: example paths, small maps and writers of map files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from geometry.errors import MapError
from geometry.maps import GeoOrigin

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "maps"
PAPER_BOUNDARY = [(-9, -4), (17, -4), (17, -10), (23, -12), (29, -12), (35, -9), (35, 12),
                  (29, 12), (29, 22), (21, 22), (21, 14), (3, 14), (3, 8), (-9, 8)]
SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]
#: A map origin with a yaw, for the geodesy and GeoJSON tests.
ORIGIN = GeoOrigin(lat=51.4545, lon=-2.5879, alt=10.0, yaw_deg=30.0)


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


def cluttered_raster(size: int = 1000, seed: int = 7) -> np.ndarray:
    """A ``size`` × ``size`` free occupancy image with 300 random rectangles of obstacle
    and 1 % unknown speckle, as a scanner leaves it (map_saver's 254 / 0 / 205)."""
    rng = np.random.default_rng(seed)
    pixels = np.full((size, size), 254, dtype=np.uint8)
    for _ in range(300):
        r, c = rng.integers(0, size - 30, 2)
        h, w = rng.integers(2, 30, 2)
        pixels[r:r + h, c:c + w] = 0
    pixels[rng.random((size, size)) < 0.01] = 205  # scanner speckle
    return pixels
