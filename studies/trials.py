"""Monte Carlo trial draws as PROTOCOL.md fixes them."""

from __future__ import annotations

import numpy as np
import shapely

from geometry import Map

from .simulate import Emitter

__all__ = ["draw_protocol_emitters"]


def draw_protocol_emitters(world: Map, n: int, rng: np.random.Generator) -> list[Emitter]:
    """``n`` emitters: position uniform in the free map (rejection sampling in its box),
    Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz, drawn in that order from ``rng``."""
    x0, y0, x1, y1 = world.bounds
    out: list[Emitter] = []
    while len(out) < n:
        p = rng.uniform([x0, y0], [x1, y1])
        if shapely.contains_xy(world.free, p[0], p[1]):
            out.append(Emitter(float(p[0]), float(p[1]), float(rng.uniform(20, 30)),
                               float(rng.uniform(0.4e9, 2.4e9))))
    return out
