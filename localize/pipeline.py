"""One log to one estimate: :func:`localize` chains the segmentation, the line extraction
of the chosen estimator and its solve."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from geometry import InputError
from geometry.errors import describe
from geometry.planfile import PlanFile
from geometry.sensing import DEFAULT_DIRECTIONAL_GAIN_DBI

from .estimate import Estimate
from .lines import BearingLine
from .logs import RssLog
from .ols import paper_estimate
from .options import PeakOptions
from .peaks import paper_lines, robust_evidence
from .robust_solver import RobustSolver
from .segments import Run, segment_log

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["ESTIMATORS", "Located", "localize", "infer_gain_dbi"]

#: Estimator names :func:`localize` accepts.
ESTIMATORS = ("paper", "robust")


@dataclass(frozen=True, eq=False)
class Located:
    """The result of :func:`localize` for one log.

    Attributes
    ----------
    estimate
        The position estimate (``success`` False with a reason when there is none).
    lines
        The bearing lines given to the solver, in extraction order.
    runs
        The runs the log was segmented into.
    """

    estimate: Estimate
    lines: list[BearingLine]
    runs: list[Run]


def infer_gain_dbi(log: RssLog, plan: PlanFile | None = None) -> float:
    """The directional peak gain to fit with: the plan's when given, else the default
    antenna's 8 dBi (:data:`geometry.sensing.DEFAULT_DIRECTIONAL_GAIN_DBI`); for an
    all-omni log without a plan the value is unused (the omni fit does not use it) and
    the default is returned too."""
    if plan is not None:
        gain = float(plan.sensing.gain_dbi)
        if gain > 0:
            return gain
    return float(DEFAULT_DIRECTIONAL_GAIN_DBI)


def _peak_options(noise_db: float, gain_dbi: float, shadowing_db: float,
                  shadowing_corr_m: float, level_drop_db: float) -> PeakOptions:
    """The robust fits' options from :func:`localize`'s keywords; a bad value is reported
    under ``localize`` and the keyword."""
    try:
        return PeakOptions(noise_db=noise_db, gain_dbi=gain_dbi, shadowing_db=shadowing_db,
                           shadowing_corr_m=shadowing_corr_m, level_drop_db=level_drop_db)
    except InputError as exc:  # its fields are localize's keywords of the same name
        raise InputError("localize", exc.field, exc.expected, exc.found) from None


def localize(log: RssLog, *, world: Map | BaseGeometry | None = None,
             plan: PlanFile | None = None, estimator: str = "robust",
             solver: RobustSolver | None = None, gain_dbi: float | None = None,
             noise_db: float = 0.5, weak: bool | str = False, ranges: bool = True,
             shadowing_db: float = 0.0, shadowing_corr_m: float = 5.0,
             level_drop_db: float = 10.0) -> Located:
    """Estimate the emitter position from one validated log.

    Parameters
    ----------
    log
        A validated log (:func:`localize.read_log`, :meth:`localize.RssLog.from_columns`).
    world
        The map (:class:`geometry.Map`) the estimate must lie in; defaults to the plan's
        map when a plan is given, else None (no map: success only needs two usable
        lines).
    plan
        Optional :class:`geometry.planfile.PlanFile`: snaps runs to the planned patrols and
        supplies the map and antenna gain.
    estimator
        ``"paper"`` (raw maxima, ordinary least squares) or ``"robust"`` (model-fitted
        peaks, robust weighted least squares inside the map); :data:`ESTIMATORS`.
    solver
        A :class:`RobustSolver` to reuse (a batch compiles the problem once); a new one
        when None.  Unused by the paper estimator.
    gain_dbi
        Directional peak gain for the robust fits; by default the plan's
        ``sensing.gain_dbi``, and without a plan 8 dBi (:func:`infer_gain_dbi`).
    noise_db
        Nominal receiver noise, dB (robust fits).
    weak
        Fall back on the paper's raw-maximum lines, with a large standard deviation, for
        the groups the robust fit rejected when the fitted lines alone do not hold two
        independent directions (:func:`localize.robust_lines`).  Off by default: such
        lines are biased towards the end of a rising profile, and never count towards a
        fix (``docs/notes-localize.md``, Weak lines).
    ranges
        Also use the range lines of the robust edge fits (:func:`localize.robust_lines`).
        The robust solve also gets the half-planes of the profiles that rise to an end of
        their run (:func:`localize.peaks.robust_evidence`).
    shadowing_db, shadowing_corr_m
        Expected shadowing of the environment (robust fits, :class:`localize.PeakOptions`):
        0 dB, the default, assumes none.
    level_drop_db
        The robust fits' level check (:class:`localize.PeakOptions`); ``inf`` switches it
        off.

    Returns
    -------
    Located
        The estimate, the lines it was formed from and the runs.

    Raises
    ------
    InputError
        ``localize: <keyword>`` for an unknown estimator name or a robust knob out of
        range (:class:`localize.PeakOptions`), whichever the estimator.

    Examples
    --------
    An omni robot drives 10 m east, turns in place and drives 10 m north, reading every
    0.1 m; the emitter at (4, 3) follows free-space loss (20 dBm at 1 m):

    >>> import numpy as np
    >>> from localize import RssLog, localize
    >>> s = np.linspace(0.0, 10.0, 101)
    >>> turn = np.linspace(0.0, np.pi / 2, 19)
    >>> x = np.r_[s, np.full(19, 10.0), np.full(101, 10.0)]
    >>> y = np.r_[np.zeros(101), np.zeros(19), s]
    >>> yaw = np.r_[np.zeros(101), turn, np.full(101, np.pi / 2)]
    >>> n = x.size
    >>> log = RssLog.from_columns({
    ...     "robot": ["r0"] * n, "t": 0.2 * np.arange(n), "x": x, "y": y, "yaw": yaw,
    ...     "antenna": ["omni"] * n, "offset": np.zeros(n),
    ...     "rss_dbm": 20.0 - 20.0 * np.log10(np.hypot(x - 4.0, y - 3.0))})
    >>> paper = localize(log, estimator="paper").estimate
    >>> paper.success, round(paper.x, 6), round(paper.y, 6)
    (True, 4.0, 3.0)
    >>> robust = localize(log).estimate
    >>> robust.success, round(robust.x, 3), round(robust.y, 3), robust.lines_used
    (True, 4.0, 3.0, 2)
    """
    if estimator not in ESTIMATORS:
        raise InputError("localize", "estimator", "paper or robust", describe(estimator))
    if world is None and plan is not None:
        world = plan.world
    gain = infer_gain_dbi(log, plan) if gain_dbi is None else gain_dbi
    # Built (and so checked) for either estimator; only the robust one uses it.
    options = _peak_options(noise_db, gain, shadowing_db, shadowing_corr_m, level_drop_db)
    runs = segment_log(log, plan=plan)
    if estimator == "paper":
        lines = paper_lines(log, runs)
        return Located(paper_estimate(lines, world), lines, runs)
    lines, halfplanes = robust_evidence(log, runs, options, weak=weak, ranges=ranges)
    if solver is None:
        solver = RobustSolver()
    return Located(solver.solve(lines, world, halfplanes), lines, runs)
