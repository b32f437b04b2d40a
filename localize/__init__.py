"""localize: the emitter position from RSS logs.

The chain, one log at a time: :func:`read_log` (validated CSV) → :func:`segment_log`
(edge and turn runs per antenna) → bearing lines (:func:`paper_lines`, the paper's raw
maxima, or :func:`robust_lines`, model-fitted peaks with :class:`PeakOptions`) →
:func:`paper_estimate` or :class:`RobustSolver` (robust weighted least squares inside the
map, with the :class:`HalfPlane` of rising profiles, :func:`robust_evidence`) →
:class:`Estimate`; beside the lines, :func:`localize.posterior.posterior` (with the
reading model of :class:`ModelOptions`; the module keeps its name) gives the 95 % credible region of every log, fix or not, and
:func:`localize.agreement.agree` makes a fix and the region agree.  :func:`localize` runs the
whole chain, for one log or several fused, and :func:`localize_batch` for many logs on
worker processes; ``localize-emitter`` (:mod:`localize.cli`) is the
command; :func:`draw_located` draws one result.  :func:`read_bag` reads a ROS 2 bag into the
same :class:`RssLog` (:class:`BagOptions`: which topics hold what), and :func:`follow`
re-estimates as a log grows (live mode).

``localize`` imports only :mod:`geometry` from this project (never ``planner``,
``objectives`` or ``studies``).
"""

from __future__ import annotations

from typing import Any

from .bags import BagLog, BagOptions, read_bag
from .batch import localize_batch
from .estimate import Estimate
from .follow import Update, follow
from .lines import BearingLine, HalfPlane, PeakFit
from .logs import LOG_COLUMNS, RssLog, read_log
from .ols import line_rows, paper_estimate, paper_solve
from .options import PeakOptions
from .peaks import fit_peaks, paper_lines, robust_evidence, robust_lines
from .pipeline import ESTIMATORS, Located, localize
from .posterior import Posterior
from .readings_model import ModelOptions
from .robust_solver import RobustSolver
from .segments import Run, segment_log
from .sides import choose_sides
from .uncertainty import CHI2_2_95, cep50, ellipse95

__all__ = [
    "CHI2_2_95", "ESTIMATORS", "LOG_COLUMNS",
    "BagLog", "BagOptions", "BearingLine", "Estimate", "HalfPlane", "Located", "ModelOptions", "PeakFit",
    "PeakOptions", "Posterior", "RobustSolver", "Run", "RssLog", "Update",
    "cep50", "choose_sides", "draw_located", "ellipse95", "fit_peaks", "follow", "line_rows",
    "localize", "localize_batch", "paper_estimate", "paper_lines", "paper_solve", "read_bag", "read_log",
    "robust_evidence", "robust_lines", "segment_log",
]


def __getattr__(name: str) -> Any:
    if name == "draw_located":
        from .figure import draw_located  # noqa: PLC0415 - matplotlib only when drawing

        return draw_located
    raise AttributeError(f"module 'localize' has no attribute {name!r}")
