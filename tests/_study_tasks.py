"""Task functions for the study-runner tests (importable by spawned worker processes)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def square_noise(key):
    """A result that depends on the key alone: a seeded draw."""
    kind, n = key
    rng = np.random.default_rng([7, int(n)])
    return {"n": int(n), "value": float(rng.normal()), "kind": kind}


def die_once(marker_dir, key):
    """Kill the worker process the first time key 3 runs; otherwise like square_noise."""
    marker = Path(marker_dir) / "died"
    if key[1] == 3 and not marker.exists():
        marker.write_text("x")
        os._exit(1)
    return square_noise(key)


def slow_marked(marker_dir, key):
    """Write a marker naming this worker's pid, then sleep far longer than any test waits."""
    import time  # noqa: PLC0415

    (Path(marker_dir) / f"started-{os.getpid()}").write_text(str(key))
    time.sleep(120.0)
    return square_noise(key)
