"""The shared set of test geometries: swarms, including degenerate ones.

Each entry is ``name -> (patrols, antenna)``; tests parametrise over ``SWARMS`` so every
geometric property is checked on the same ordinary and awkward configurations.
"""

from __future__ import annotations

import math

from geometry import Patrol, Sensing
from geometry.sensing import edge_length_bounds

OMNI = Sensing.default("omni")
DIRECTIONAL = Sensing.default("directional")


def at_bound(shape: str, sensing: Sensing, factor: float = 1.0) -> float:
    """Edge length at ``factor`` times the paper's upper bound for this shape and sensing."""
    return factor * edge_length_bounds(shape, sensing.antenna, sensing.range_m)[1]


def _paper_swarm(sensing: Sensing) -> list[Patrol]:
    # Roughly where a planner puts tri, tri, sq, hex on the paper map.
    f = 0.8
    return [
        Patrol("tri", (0.0, 2.0), 0.2, at_bound("tri", sensing, f)),
        Patrol("tri", (12.0, 6.0), 1.1, at_bound("tri", sensing, f)),
        Patrol("sq", (26.0, -2.0), 0.4, at_bound("sq", sensing, 0.5)),
        Patrol("hex", (28.0, 10.0), 0.3, at_bound("hex", sensing, f)),
    ]


SWARMS: dict[str, tuple[list[Patrol], Sensing]] = {
    "tri-omni": ([Patrol("tri", (0.0, 0.0), 0.0, at_bound("tri", OMNI))], OMNI),
    "sq-omni": ([Patrol("sq", (3.0, -1.0), 0.5, at_bound("sq", OMNI))], OMNI),
    "hex-omni": ([Patrol("hex", (-2.0, 4.0), 0.9, at_bound("hex", OMNI))], OMNI),
    "tri-dir": ([Patrol("tri", (0.0, 0.0), 0.7, at_bound("tri", DIRECTIONAL, 0.5))], DIRECTIONAL),
    "sq-dir": ([Patrol("sq", (1.0, 2.0), 0.3, at_bound("sq", DIRECTIONAL, 0.7))], DIRECTIONAL),
    "hex-dir": ([Patrol("hex", (5.0, 0.0), 0.1, at_bound("hex", DIRECTIONAL, 0.7))], DIRECTIONAL),
    "paper-omni": (_paper_swarm(OMNI), OMNI),
    "paper-dir": (_paper_swarm(DIRECTIONAL), DIRECTIONAL),
    # Degenerate and awkward ones.
    "tiny-edge": ([Patrol("tri", (0.0, 0.0), 0.0, 1e-3), Patrol("sq", (0.0, 0.0), 0.0, 1e-3)], OMNI),
    "coincident": ([Patrol("sq", (1.0, 1.0), 0.2, 5.0), Patrol("sq", (1.0, 1.0), 0.2, 5.0)], OMNI),
    "far-from-origin": ([Patrol("hex", (1.0e5, -2.0e5), 0.4, 6.0),
                         Patrol("tri", (1.0e5 + 7.0, -2.0e5), 0.1, 6.0)], OMNI),
    "beyond-bound": ([Patrol("tri", (0.0, 0.0), math.pi / 7, at_bound("tri", OMNI, 2.5))], OMNI),
    "touching-dir": ([Patrol("tri", (0.0, 0.0), 0.0, 4.0), Patrol("tri", (4.0, 0.0), 0.0, 4.0)],
                     DIRECTIONAL),
}
