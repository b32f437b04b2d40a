"""A fast, exact population evaluator of the patrol objective (omni sensing).

:class:`FastEvaluator` scores a whole population of decision vectors at once with the
same metrics as :class:`objectives.PatrolObjective`, by Green's theorem in numpy instead
of GEOS overlays.  Its parts, one concept each:

- :mod:`~objectives.fast.boundary`: ∂M as segments, and point-in-M;
- :mod:`~objectives.fast.masks`: sets of rectangles as bit masks of int64 words;
- :mod:`~objectives.fast.classes`: the rectangles' direction classes and the
  triangulability tables;
- :mod:`~objectives.fast.arrangement`: the areas of T, E_r and ∪E_r;
- :mod:`~objectives.fast.eta`: the route penalty η;
- :mod:`~objectives.fast.green`: ∫ x dy along a segment;
- :mod:`~objectives.fast.directional`: directional sensing point by point (T, E_r), by
  the reference's rules;
- :mod:`~objectives.fast.directional_areas`: the directional areas by Green's theorem over
  GEOS-noded curves, exact but slower than the reference (not used by the evaluator yet).
"""

from .evaluator import FastEvaluator

__all__ = ["FastEvaluator"]
