"""The emitter position from bearing lines, in one place: the paper's least squares
(:mod:`localize.ols`), the robust solver (:mod:`localize.robust_solver`), the side of range
lines (:mod:`localize.sides`) and the uncertainty summaries (:mod:`localize.uncertainty`).
"""

from __future__ import annotations

from .estimate import Estimate
from .ols import line_rows, paper_estimate, paper_solve
from .robust_solver import RobustSolver
from .sides import choose_sides
from .uncertainty import CHI2_2_95, cep50, ellipse95

__all__ = [
    "CHI2_2_95",
    "Estimate",
    "RobustSolver",
    "cep50",
    "ellipse95",
    "line_rows",
    "paper_estimate",
    "paper_solve",
    "choose_sides",
]
