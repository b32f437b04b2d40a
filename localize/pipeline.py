"""One log to one estimate: :func:`localize` chains the segmentation, the line extraction
of the chosen estimator and its solve."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from geometry import InputError
from geometry.errors import describe
from geometry.planfile import PlanFile
from geometry.sensing import DEFAULT_DIRECTIONAL_GAIN_DBI

from .agreement import agree
from .estimate import Estimate
from .lines import BearingLine, HalfPlane
from .logs import RssLog
from .ols import paper_estimate
from .options import PeakOptions
from .peaks import paper_lines, robust_evidence
from .posterior import posterior
from .readings_model import ModelOptions
from .robust_solver import RobustSolver
from .segments import Run, segment_log

if TYPE_CHECKING:  # annotations only
    from shapely.geometry.base import BaseGeometry

    from geometry import Map

__all__ = ["ESTIMATORS", "Located", "crossings", "localize", "infer_gain_dbi", "with_region"]

_Evidence = TypeVar("_Evidence", BearingLine, HalfPlane)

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


def localize(logs: RssLog | Sequence[RssLog], *, world: Map | BaseGeometry | None = None,
             plan: PlanFile | None = None, estimator: str = "robust",
             solver: RobustSolver | None = None, gain_dbi: float | None = None,
             noise_db: float = 0.5, weak: bool | str = False, ranges: bool = True,
             shadowing_db: float = 0.0, shadowing_corr_m: float = 5.0,
             level_drop_db: float = 10.0, region: bool = True) -> Located:
    """Estimate the emitter position from one validated log, or from several logs of the
    same emitter (fused).

    Parameters
    ----------
    logs
        A validated log (:func:`localize.read_log`, :meth:`localize.RssLog.from_columns`),
        or a sequence of them: several patrols, placements, laps or robots' separate files
        of one emitter.  Each log is segmented and its lines extracted on its own, so
        robots of different logs are distinct even when their ids repeat; the lines of
        all logs meet in one solve, and the posterior is the product of their
        likelihoods (each log with its own level, sensitivity and dropouts).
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
        off, and then the posterior also gives each robot its own unknown level (the
        receivers are not taken to share a calibration).
    region
        Robust estimator: also compute the posterior over the map
        (:func:`localize.posterior.posterior`) and attach its 95 % credible region,
        area and maximum-a-posteriori point to the estimate.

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
    many = not isinstance(logs, RssLog)
    group = list(logs) if many else [logs]
    if not group:
        raise InputError("localize", "logs", "at least one log", "an empty sequence")
    gain = infer_gain_dbi(group[0], plan) if gain_dbi is None else gain_dbi
    # Built (and so checked) for either estimator; only the robust one uses it.
    options = _peak_options(noise_db, gain, shadowing_db, shadowing_corr_m, level_drop_db)
    runs_of = [segment_log(log, plan=plan) for log in group]
    runs = [r for rs in runs_of for r in rs]
    if estimator == "paper":
        lines = _distinct([paper_lines(log, rs) for log, rs in zip(group, runs_of)], many)
        return Located(paper_estimate(lines, world), lines, runs)
    evidence = [robust_evidence(log, rs, options, weak=weak, ranges=ranges)
                for log, rs in zip(group, runs_of)]
    lines = _distinct([ev[0] for ev in evidence], many)
    halfplanes = _distinct([ev[1] for ev in evidence], many)
    if solver is None:
        solver = RobustSolver()
    estimate = solver.solve(lines, world, halfplanes)
    if region:
        estimate = with_region(estimate, group, world, _model_options(options), lines)
    return Located(estimate, lines, runs)


def _distinct(per_log: list[list[_Evidence]], many: bool) -> list[_Evidence]:
    """The lines (or half-planes) of all logs; with several logs each robot id gets its
    log's index, so robots of different logs stay distinct."""
    if not many:
        return per_log[0]
    return [replace(ln, robot=f"{k}/{ln.robot}") for k, lines in enumerate(per_log)
            for ln in lines]


def _model_options(options: PeakOptions) -> ModelOptions:
    """The posterior's reading model from the robust fits' options."""
    return ModelOptions(noise_db=options.noise_db, shadowing_db=options.shadowing_db,
                        shadowing_corr_m=options.shadowing_corr_m, gain_dbi=options.gain_dbi,
                        shared_level=math.isfinite(options.level_drop_db))


def with_region(estimate: Estimate, logs: Sequence[RssLog], world: Map | BaseGeometry | None,
                options: ModelOptions, lines: Sequence[BearingLine] = ()) -> Estimate:
    """``estimate`` with the posterior of the readings attached and made to agree with it
    (:func:`localize.posterior.posterior`, seeded at the estimate's point and where the
    lines cross, :func:`crossings`; :func:`localize.agreement.agree`)."""
    return agree(estimate, posterior(logs, world, options=options,
                                     seeds=_seeds(estimate, lines)))


def _seeds(estimate: Estimate, lines: Sequence[BearingLine]) -> np.ndarray:
    """Where the posterior's grid must look closely: the estimate and where the lines
    cross."""
    seeds = crossings(lines)
    if estimate.x is not None:
        seeds = np.concatenate([[[estimate.x, estimate.y]], seeds])
    return seeds


def crossings(lines: Sequence[BearingLine], *, min_angle: float = math.radians(5.0),
              most: int = 64) -> np.ndarray:
    """Points where two lines (range lines on either side of their edge) cross at least
    ``min_angle`` apart: (K, 2), at most ``most`` of them, of the most precise pairs."""
    pts, dirs, sig = [], [], []
    for ln in lines:
        for anchor in (ln.point, ln.mirror):
            if anchor is not None:
                pts.append(anchor)
                dirs.append(ln.direction)
                sig.append(ln.sigma_m if math.isfinite(ln.sigma_m) else 1.0)
    if len(pts) < 2:
        return np.zeros((0, 2))
    p, phi, s = np.asarray(pts, float), np.asarray(dirs, float), np.asarray(sig, float)
    i, j = np.triu_indices(p.shape[0], 1)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    cross = u[i, 0] * u[j, 1] - u[i, 1] * u[j, 0]
    ok = np.abs(cross) >= math.sin(min_angle)
    i, j, cross = i[ok], j[ok], cross[ok]
    d = p[j] - p[i]
    t = (d[:, 0] * u[j, 1] - d[:, 1] * u[j, 0]) / cross
    out = p[i] + t[:, None] * u[i]
    order = np.argsort(s[i] + s[j], kind="stable")[:most]
    return out[order]
