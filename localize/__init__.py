"""localize: the emitter position from RSS logs.

The chain, one log at a time: :func:`read_log` (validated CSV) → :func:`segment_log`
(edge and turn runs per antenna) → bearing lines (:func:`paper_lines`, the paper's raw
maxima, or :func:`robust_lines`, model-fitted peaks) → :func:`paper_estimate` or
:class:`RobustSolver` (robust weighted least squares inside the map) → :class:`Estimate`.
:func:`localize` runs the whole chain; ``localize-emitter`` (:mod:`localize.cli`) is the
command; :func:`localize.figure.draw_located` draws one result.

``localize`` imports only :mod:`geometry` (never ``planner``, ``objectives`` or ``studies``).
"""

from __future__ import annotations

from typing import Any

from .logs import RssLog, read_log
from .peaks import BearingLine, paper_lines, robust_lines
from .pipeline import ESTIMATORS, Located, localize
from .segments import Run, segment_log
from .solve import Estimate, RobustSolver, paper_estimate

__all__ = [
    "ESTIMATORS", "BearingLine", "Estimate", "Located", "RobustSolver", "Run", "RssLog",
    "draw_located", "localize", "paper_estimate", "paper_lines", "read_log", "robust_lines",
    "segment_log",
]


def __getattr__(name: str) -> Any:
    # matplotlib is imported only when a picture is wanted.
    if name == "draw_located":
        from .figure import draw_located

        return draw_located
    raise AttributeError(f"module 'localize' has no attribute {name!r}")
