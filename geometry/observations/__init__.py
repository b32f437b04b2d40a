"""Exact observation geometry: where an emitter must be for a patrol to give a bearing line.

An *observation* is the region of emitter positions from which one element of a patrol
(an edge, or an in-place turn at a vertex) and one antenna yield a bearing line:

* omni edge A→B: the rectangle of points whose foot on AB lies inside the segment and
  within S_R of it; its line is perpendicular to AB;
* directional edge A→B, antenna offset ψ: the parallelogram swept by the boresight
  segment of length S_R; its line runs along the boresight, heading + ψ;
* directional turn at vertex V: the sector of radius S_R the boresight sweeps; its line
  passes through V towards the emitter, so its direction depends on the emitter.

Two lines are independent when their directions differ by at least θmin modulo π.
A point is triangulable when two independent observations contain it.  For a turn the
independence test is point-dependent, and it is still exact in polygons:

* turn at V against a fixed direction φ: the points whose bearing from V lies within θmin
  of φ (mod π) form a double wedge at V, which is removed;
* turns at V1 ≠ V2: the angle V1-p-V2 is the angle between the two lines, and by the
  inscribed-angle theorem the points where it lies in [θmin, π − θmin] are the symmetric
  difference of the two discs of radius |V1V2| / (2 sin θmin) through V1 and V2;
* turns at the same vertex give the same line, so never an independent pair.

E_r is what robot r triangulates from its own observations; T from all of them together.
Circular arcs are polygonised with chords every ``arc_step`` radians (vertices on the
true circle, so the polygons lie inside the exact regions).

The modules: :mod:`~geometry.observations.polygons` builds the observations,
:mod:`~geometry.observations.independence` the region where a pair of them is
independent, :mod:`~geometry.observations.regions` E_r and T from those;
:mod:`~geometry.observations.angles` and :mod:`~geometry.observations.overlay` are the
angle and overlay primitives they share.
"""

from .angles import ANGLE_TIE_RAD, angular_distance, angular_spread
from .independence import pair_regions
from .polygons import Observations, observations
from .regions import (Coverage, coverage, coverage_from_observations, explicit_regions,
                      triangulable_region)

__all__ = [
    "Observations",
    "Coverage",
    "observations",
    "angular_distance",
    "pair_regions",
    "explicit_regions",
    "triangulable_region",
    "coverage",
    "coverage_from_observations",
    "angular_spread",
    "ANGLE_TIE_RAD",
]
