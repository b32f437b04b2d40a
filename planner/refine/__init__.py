"""Local refinement of a patrol design: a smooth surrogate of f, polished by casadi + IPOPT.

:func:`refine_casadi` is the facade.  Its parts:

- :mod:`~planner.refine.surrogate`: the smooth surrogate f̃;
- :mod:`~planner.refine.constraints`: the clearance constraints that stand in for η;
- :mod:`~planner.refine.ipopt`: the scaled IPOPT solve;
- :mod:`~planner.refine.polish`: the exact acceptance test and the result;
- :mod:`~planner.refine.investigation`: the same polish for an investigation placement
  (:func:`refine_investigation`, on a smooth version of its precision score).
"""

from .investigation import refine_investigation
from .polish import RefineResult, refine_casadi

__all__ = ["RefineResult", "refine_casadi", "refine_investigation"]
