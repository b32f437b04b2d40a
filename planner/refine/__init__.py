"""Local refinement of a patrol design: a smooth surrogate of f, polished by casadi + IPOPT.

:func:`refine_casadi` is the facade.  Its parts:

- :mod:`~planner.refine.surrogate`: the smooth surrogate f̃;
- :mod:`~planner.refine.constraints`: the clearance constraints that stand in for η;
- :mod:`~planner.refine.ipopt`: the scaled IPOPT solve;
- :mod:`~planner.refine.polish`: the exact acceptance test and the result.
"""

from .polish import RefineResult, refine_casadi

__all__ = ["RefineResult", "refine_casadi"]
