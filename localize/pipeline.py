"""One log to one estimate: segments, bearing lines, then the paper's or the robust solve.

:func:`localize` chains :func:`localize.segments.segment_log`, the line extraction of the
chosen estimator (:func:`localize.peaks.paper_lines` or :func:`localize.peaks.robust_lines`)
and the solve (:func:`localize.solve.paper_estimate` or :meth:`RobustSolver.solve`).

Defaults
    * ``world``: the plan's map when a plan is given, else None (no map: success only needs
      two usable lines).
    * ``gain_dbi`` (robust estimator only): the plan's ``sensing.gain_dbi`` when a plan is
      given.  Without a plan: a log whose antennas are all ``omni`` needs no gain (the omni
      fit does not use it); a directional log is assumed to use the DESIGN.md default
      antenna, 8 dBi (:data:`geometry.sensing.DEFAULT_DIRECTIONAL_GAIN_DBI`).
    * ``weak=True``: the robust estimator falls back on the paper's raw-maximum lines,
      with a large standard deviation, for the groups its model fit rejected when the
      fitted lines alone do not hold two independent directions, so that it forms an
      estimate wherever the paper would (see :func:`localize.peaks.robust_lines`).
    * ``ranges=True``: the robust estimator also uses the range lines of its edge fits
      (the emitter's fitted distance; see :mod:`localize.peaks`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from geometry.errors import InputError, describe
from geometry.sensing import DEFAULT_DIRECTIONAL_GAIN_DBI

from .logs import RssLog
from .peaks import BearingLine, PeakOptions, paper_lines, robust_lines
from .segments import Run, segment_log
from .solve import Estimate, RobustSolver, paper_estimate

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


def infer_gain_dbi(log: RssLog, plan: Any = None) -> float:
    """The directional peak gain to fit with: the plan's when given, else the DESIGN.md
    default (8 dBi); for an all-omni log without a plan the value is unused and the
    default is returned too."""
    if plan is not None:
        gain = float(plan.sensing.gain_dbi)
        if gain > 0:
            return gain
    return float(DEFAULT_DIRECTIONAL_GAIN_DBI)


def localize(log: RssLog, *, world: Any = None, plan: Any = None, estimator: str = "robust",
             solver: RobustSolver | None = None, gain_dbi: float | None = None,
             noise_db: float = 0.5, weak: bool | str = True, ranges: bool = True,
             shadowing_db: float = 0.0, shadowing_corr_m: float = 5.0,
             level_drop_db: float = 10.0) -> Located:
    """Estimate the emitter position from one validated log.

    Parameters
    ----------
    log
        A validated log (:func:`localize.logs.read_log`).
    world
        The map (:class:`geometry.Map`) the estimate must lie in; defaults to the plan's.
    plan
        Optional :class:`geometry.planfile.PlanFile`: snaps runs to the planned patrols and
        supplies the map and antenna gain.
    estimator
        ``"paper"`` (raw maxima, ordinary least squares) or ``"robust"`` (model-fitted
        peaks, robust weighted least squares inside the map).
    solver
        A :class:`RobustSolver` to reuse (a batch compiles the problem once); a new one
        when None.  Unused by the paper estimator.
    gain_dbi
        Directional peak gain for the robust fits; see the module notes for the default.
    noise_db
        Nominal receiver noise, dB (robust fits).
    weak
        Keep weak lines for rejected fits (robust estimator; see the module notes).
    ranges
        Add the range lines of omni edge fits (robust estimator; see the module notes).
    shadowing_db, shadowing_corr_m
        Expected shadowing of the environment (robust fits,
        :class:`localize.peaks.PeakOptions`): 0 dB, the default, assumes none.
    level_drop_db
        The robust fits' level check (:class:`localize.peaks.PeakOptions`); ``inf``
        switches it off.

    Raises
    ------
    InputError
        An unknown estimator name, or a robust knob out of range
        (:class:`localize.peaks.PeakOptions`), whichever the estimator.
    """
    if estimator not in ESTIMATORS:
        raise InputError("--estimator", "", "paper or robust", describe(estimator))
    if world is None and plan is not None:
        world = plan.world
    gain = infer_gain_dbi(log, plan) if gain_dbi is None else gain_dbi
    # Built (and so checked) for either estimator; only the robust one uses it.
    options = PeakOptions(noise_db=noise_db, gain_dbi=gain, shadowing_db=shadowing_db,
                          shadowing_corr_m=shadowing_corr_m, level_drop_db=level_drop_db)
    runs = segment_log(log, plan=plan)
    if estimator == "paper":
        lines = paper_lines(log, runs)
        return Located(paper_estimate(lines, world), lines, runs)
    lines = robust_lines(log, runs, options, weak=weak, ranges=ranges)
    if solver is None:
        solver = RobustSolver()
    return Located(solver.solve(lines, world), lines, runs)
