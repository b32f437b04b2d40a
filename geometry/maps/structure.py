"""The building a map stands for, in 3D: wall height, thickness and material, obstacle height.

The planner and the estimators work in the plane and never read these.  They exist for the
ray-traced validation model (``run-study simulate --propagation raytrace``), which extrudes
the map's boundary and obstacles into walls and pillars standing on a floor.  A map that
does not give them gets :data:`DEFAULT_WALLS` and :data:`DEFAULT_OBSTACLE_HEIGHT_M`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

from ..errors import MapError, describe

__all__ = ["DEFAULT_OBSTACLE_HEIGHT_M", "DEFAULT_WALLS", "MATERIALS", "Walls",
           "check_obstacle_height"]

#: The ITU-R P.2040 materials a wall may be made of (the names Sionna RT gives them, without
#: its ``itu_`` prefix).
MATERIALS = ("concrete", "brick", "plasterboard", "wood", "glass", "ceiling_board",
             "chipboard", "plywood", "marble", "floorboard", "metal", "very_dry_ground",
             "medium_dry_ground", "wet_ground")

#: Height of an obstacle that gives none, metres.
DEFAULT_OBSTACLE_HEIGHT_M = 2.0


def _positive(source: str, field: str, value: Any) -> float:
    ok = (isinstance(value, numbers.Real) and not isinstance(value, bool)
          and math.isfinite(float(value)) and float(value) > 0.0)
    if not ok:
        raise MapError(source, field, "a finite number > 0 (metres)", describe(value))
    return float(value)


@dataclass(frozen=True)
class Walls:
    """The walls standing on a map's boundary and around its obstacles.

    Attributes
    ----------
    height_m
        Height of the boundary walls, metres, > 0.
    thickness_m
        Thickness of every wall, metres, > 0 (the slab the ray tracer reflects from and
        transmits through).
    material
        One of :data:`MATERIALS`.

    Examples
    --------
    >>> Walls()
    Walls(height_m=3.0, thickness_m=0.2, material='concrete')
    >>> Walls(material="cheese")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.MapError: Walls: material: expected one of concrete, brick, ...
    """

    height_m: float = 3.0
    thickness_m: float = 0.2
    material: str = "concrete"

    def __post_init__(self) -> None:
        object.__setattr__(self, "height_m", _positive("Walls", "height_m", self.height_m))
        object.__setattr__(self, "thickness_m",
                           _positive("Walls", "thickness_m", self.thickness_m))
        if self.material not in MATERIALS:
            raise MapError("Walls", "material", "one of " + ", ".join(MATERIALS),
                           describe(self.material))

    def to_dict(self) -> dict[str, Any]:
        """The ``walls`` mapping of the native YAML form."""
        return {"height_m": float(self.height_m), "thickness_m": float(self.thickness_m),
                "material": self.material}


#: The walls of a map that gives none.
DEFAULT_WALLS = Walls()


def check_obstacle_height(value: Any, source: str,
                          field: str = "obstacle_height_m") -> float | None:
    """``value`` as a height in metres (> 0), or None when it is None."""
    return None if value is None else _positive(source, field, value)
