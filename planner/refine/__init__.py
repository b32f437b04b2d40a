"""Local refinement of a patrol design by casadi + IPOPT.

Two refinements:

- :func:`refine_exact` (omni): IPOPT on the exact f itself, through the fast evaluator and
  a finite-difference gradient, from several distinct elites of DE's last population;
- :func:`refine_casadi` (any sensing): IPOPT on a smooth surrogate of f.

Their parts:

- :mod:`~planner.refine.exact_callback`: the exact f as a casadi ``Callback``;
- :mod:`~planner.refine.distances`: the exact clearance and separation as constraints;
- :mod:`~planner.refine.exact`: the trust-box rounds, the elites, the acceptance test;

- :mod:`~planner.refine.surrogate`: the smooth surrogate f̃;
- :mod:`~planner.refine.constraints`: the clearance constraints that stand in for η;
- :mod:`~planner.refine.ipopt`: the scaled IPOPT solve;
- :mod:`~planner.refine.polish`: the exact acceptance test and the result;
- :mod:`~planner.refine.investigation`: the same polish for an investigation placement
  (:func:`refine_investigation`, on a smooth version of its precision score).
"""

from .exact import ExactRefineResult, refine_exact
from .investigation import refine_investigation
from .polish import RefineResult, refine_casadi

__all__ = ["ExactRefineResult", "RefineResult", "refine_casadi", "refine_exact",
           "refine_investigation"]
