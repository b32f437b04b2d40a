"""The result of a solve, :class:`Estimate`, and the paper's success rule."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
import shapely.geometry
from shapely.geometry import Point

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["Estimate", "inside", "rounded_geometry", "verdict"]

_INSIDE_TOL_M = 1e-6


@dataclass(frozen=True, eq=False)
class Estimate:
    """A position estimate from one log.

    Attributes
    ----------
    success
        The paper's success: at least two lines and the estimate inside the map
        (:func:`verdict`).
    x, y
        The estimate, metres (None when no point could be formed).
    lines_used
        Bearing lines that entered the final solve (after outlier rejection); range lines
        (:mod:`localize.range_lines`) are not counted, as they are not bearings.
    covariance
        (2, 2) covariance of ``(x, y)``, m², or None.
    ellipse95
        ``{"a_m", "b_m", "angle_deg"}`` 95 % error ellipse, or None.
    cep50_m
        Circular error probable (50 %), metres, or None.
    reason
        ``"ok"`` or why the estimate is not a success.
    region
        The 95 % credible region of the emitter position (:mod:`localize.posterior`), a
        Polygon or MultiPolygon in map-frame metres, or None when none was computed.
    region_area_m2
        Area of ``region``, m², or None.
    posterior
        ``{"x", "y", "radius95_m"}``: the maximum-a-posteriori point and the radius about
        it that holds 95 % of the posterior, when the region is compact; else None.  It is
        the best place to look, not the paper's success.
    """

    success: bool
    x: float | None
    y: float | None
    lines_used: int
    covariance: np.ndarray | None = field(default=None)
    ellipse95: dict[str, float] | None = None
    cep50_m: float | None = None
    reason: str = ""
    region: BaseGeometry | None = None
    region_area_m2: float | None = None
    posterior: dict[str, float] | None = None

    def to_json_dict(self, log_name: str) -> dict[str, Any]:
        """The estimate object of ``docs/contracts.md``, plus ``cep50_m``, ``reason``,
        ``region`` (a GeoJSON geometry object or null), ``region_area_m2`` and
        ``posterior``; plain Python values, ready for ``json.dumps``."""
        rounded = None if self.region is None else rounded_geometry(self.region)
        cov = None if self.covariance is None else [[float(v) for v in row]
                                                    for row in np.asarray(self.covariance)]
        return {
            "log": str(log_name),
            "success": bool(self.success),
            "x": None if self.x is None else float(self.x),
            "y": None if self.y is None else float(self.y),
            "lines_used": int(self.lines_used),
            "covariance": cov,
            "error_ellipse_95": None if self.ellipse95 is None else dict(self.ellipse95),
            "cep50_m": None if self.cep50_m is None else float(self.cep50_m),
            "reason": str(self.reason),
            "region": None if rounded is None else shapely.geometry.mapping(rounded),
            # The area of the region as written (corners rounded to 1 mm), so that the
            # object agrees with itself.
            "region_area_m2": None if rounded is None else float(rounded.area),
            "posterior": (None if self.posterior is None
                          else {k: float(v) for k, v in self.posterior.items()}),
        }


def rounded_geometry(geom: BaseGeometry, digits: int = 3) -> BaseGeometry:
    """``geom`` with its coordinates on a grid of ``10**-digits`` metres (1 mm by
    default), as the JSON writes it: short, and still a valid geometry."""
    return shapely.set_precision(geom, 10.0 ** -digits)


def inside(world: Map | BaseGeometry | None, x: float, y: float) -> bool:
    """Whether ``(x, y)`` lies in the map's free space, within 1e-6 m (the solver's
    tolerance, so that a point the constraint put on the boundary counts); True
    without a map."""
    if world is None:
        return True
    free = getattr(world, "free", world)
    pt = Point(x, y)
    return bool(free.covers(pt) or free.distance(pt) <= _INSIDE_TOL_M)


def verdict(world: Map | BaseGeometry | None, x: float, y: float, used: int
            ) -> tuple[bool, str]:
    """The paper's success and its reason: at least two (non-parallel) lines used and the
    estimate inside the map (:func:`inside`); without a map, two lines suffice."""
    if used < 2:
        return False, f"{used} line(s) used; at least 2 needed"
    if not inside(world, x, y):
        return False, "estimate outside the map"
    return True, "ok"
