"""Monte Carlo trials of the protocol (``docs/protocol.md``): emitter draws, a trial's fixes.

Both the paper reproduction and the weight sweeps draw emitters with
:func:`draw_protocol_emitters` and localize each simulated log with :func:`run_trial`, so
that every estimator of a trial sees the very same log.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely

from geometry import Map
from geometry.planfile import PlanFile
from localize import ESTIMATORS, Estimate, RobustSolver, RssLog, localize

from .sim import Emitter, SimOptions, simulate_log
from .sim.simulate import Propagation

__all__ = ["CHI2_2_95", "TrialOutcome", "draw_protocol_emitters", "ellipse_holds", "run_trial"]

#: χ²(2) quantile at 95 %: the reported 95 % ellipse is d·Σ⁻¹·d <= this.
CHI2_2_95 = 5.991464547107979


def draw_protocol_emitters(world: Map, n: int, rng: np.random.Generator) -> list[Emitter]:
    """``n`` emitters: position uniform in the free map (rejection sampling in its box),
    Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz, drawn in that order from ``rng``.

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> world = map_from_polygons([[0, 0], [10, 0], [10, 10], [0, 10]])
    >>> [e.pt_dbm >= 20.0 for e in draw_protocol_emitters(world, 3, np.random.default_rng(0))]
    [True, True, True]
    """
    x0, y0, x1, y1 = world.bounds
    out: list[Emitter] = []
    while len(out) < n:
        p = rng.uniform([x0, y0], [x1, y1])
        if shapely.contains_xy(world.free, p[0], p[1]):
            out.append(Emitter(float(p[0]), float(p[1]), float(rng.uniform(20, 30)),
                               float(rng.uniform(0.4e9, 2.4e9))))
    return out


def ellipse_holds(estimate: Estimate, x: float, y: float) -> bool:
    """Whether the estimate's 95 % error ellipse holds the point (False without one).

    A singular covariance (the paper's OLS on lines that meet exactly in one point gives
    ``s² = 0``) is an ellipse shrunk to a segment or a point: it holds only the points on
    it, tested to 1e-9 m."""
    if estimate.covariance is None or estimate.x is None or estimate.y is None:
        return False
    d = np.array([x - estimate.x, y - estimate.y])
    cov = np.asarray(estimate.covariance, dtype=float)
    vals, vecs = np.linalg.eigh(0.5 * (cov + cov.T))
    along = vecs.T @ d
    flat = vals <= 1e-12 * max(float(vals.max()), 1e-300)
    if np.any(np.abs(along[flat]) > 1e-9):
        return False
    return float(np.sum(along[~flat] ** 2 / vals[~flat])) <= CHI2_2_95


@dataclass(frozen=True)
class TrialOutcome:
    """One estimator's fix of one trial.

    ``error_m`` is the distance from the estimate to the emitter for a success, else None;
    ``ellipse_holds`` whether the reported 95 % ellipse holds the emitter (None without a
    success); ``region_holds`` whether the 95 % credible region covers it (None when the
    estimator computed no region)."""

    estimator: str
    success: bool
    x: float | None
    y: float | None
    error_m: float | None
    ellipse_holds: bool | None
    lines_used: int
    region_holds: bool | None = None


def run_trial(plan: PlanFile, emitter: Emitter, rng: np.random.Generator | int, *,
              options: SimOptions = SimOptions(), estimators: Sequence[str] = ESTIMATORS,
              solver: RobustSolver | None = None, propagation: Propagation | None = None,
              **localize_options: Any) -> dict[str, TrialOutcome]:
    """Simulate the plan's log for ``emitter`` once and localize it with each estimator.

    Parameters
    ----------
    plan
        The plan whose robots patrol.
    emitter
        The emitter of this trial.
    rng
        Seed or generator of the log's noise (the only random draw of a trial).
    options
        Simulator options (the protocol's defaults when omitted).
    estimators
        Which estimators to run on the same log.
    solver
        A :class:`localize.RobustSolver` to reuse across trials.
    propagation
        The log's propagation model (:func:`studies.sim.simulate_log`); None is Friis.
    **localize_options
        Further keywords of :func:`localize.localize` (the robust fits' knobs, such as
        ``shadowing_db``), the same for every estimator.

    Returns
    -------
    dict of str to TrialOutcome
        One outcome per estimator, in the order of ``estimators``.
    """
    cols = simulate_log(plan, emitter, options, rng=rng, propagation=propagation)
    log = RssLog.from_columns(cols, source="trial")
    solver = RobustSolver() if solver is None else solver
    out: dict[str, TrialOutcome] = {}
    for name in estimators:
        est = localize(log, plan=plan, estimator=name, solver=solver,
                       **localize_options).estimate
        err = (float(np.hypot(est.x - emitter.x, est.y - emitter.y))
               if est.success and est.x is not None and est.y is not None else None)
        region = (None if est.region is None
                  else bool(est.region.covers(shapely.Point(emitter.x, emitter.y))))
        out[name] = TrialOutcome(name, bool(est.success), est.x, est.y, err,
                                 ellipse_holds(est, emitter.x, emitter.y) if err is not None
                                 else None, int(est.lines_used), region)
    return out
