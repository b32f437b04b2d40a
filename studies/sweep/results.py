"""Which task and which weight vector of a sweep is best, and ``sweep.csv``.

The ranking of weight vectors (:func:`summarize`) is also the objective of
``run-study tune``, which needs it as one number: :func:`summary_score`.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from geometry.atomic import atomic_write_text

from .spec import CSV_COLUMNS, SweepRow, Weights

__all__ = ["CRITERION", "WeightSummary", "best_row", "csv_float", "format_row", "row_rank",
           "summarize", "summary_rank", "summary_score", "sweep_csv_text", "write_sweep_csv"]


# --------------------------------------------------------------------------- ranking


def row_rank(row: SweepRow) -> tuple[Any, ...]:
    """Sort key of "best" (smallest first) for one task.

    A plan whose routes break the clearance (eta > 0) ranks after every feasible one; then
    higher success rate; then lower mean error (none last); then higher tau.  f is not a
    tie-breaker: each weight vector defines its own f, so f values of different vectors
    do not compare.  Weights and seed make the order total.
    """
    err = math.inf if row.mean_error_m is None else row.mean_error_m
    return (row.eta > 0, -row.success_rate, err, -row.tau, row.weights, row.seed)


def best_row(rows: Iterable[SweepRow]) -> SweepRow | None:
    """The best task by :func:`row_rank`, or None for no rows."""
    return min(rows, key=row_rank, default=None)


def format_row(row: SweepRow) -> str:
    """A short one-line summary of a row (the progress bar's "best so far")."""
    w = ",".join(f"{v:g}" for v in row.weights)
    err = "-" if row.mean_error_m is None else f"{row.mean_error_m:.2f}m"
    return f"w={w} s={row.seed} success={row.success_rate:.0%} err={err}"


# --------------------------------------------------------------------------- weight vectors


CRITERION = (
    "Weight vectors are ranked on their tasks (all seeds) by, in turn: fewer plans whose "
    "routes break the clearance (eta > 0); higher success rate (all trials of all seeds); "
    "lower mean localization error (over the successful trials; a vector without any "
    "success ranks after those with one); higher tau (the plan's noise-free localizable "
    "share). f is not used: each weight vector defines its own f, so f values of different "
    "vectors do not compare. The best plan is the best seed of the best vector by the same "
    "rules."
)


@dataclass(frozen=True)
class WeightSummary:
    """One weight vector over its seeds."""

    weights: Weights
    seeds: int
    infeasible: int
    success_rate: float
    mean_error_m: float | None
    tau: float
    f: float


def summarize(rows: Sequence[SweepRow]) -> list[WeightSummary]:
    """Per weight vector: trials pooled over seeds; best first (see :data:`CRITERION`)."""
    groups: dict[Weights, list[SweepRow]] = {}
    for r in rows:
        groups.setdefault(r.weights, []).append(r)
    out = []
    for w, rs in groups.items():
        trials = sum(r.trials for r in rs)
        hits = sum(r.successes for r in rs)
        err_sum = sum(r.mean_error_m * r.successes for r in rs if r.mean_error_m is not None)
        out.append(WeightSummary(w, len(rs), sum(r.eta > 0 for r in rs), hits / trials,
                                 err_sum / hits if hits else None,
                                 float(np.mean([r.tau for r in rs])),
                                 float(np.mean([r.f for r in rs]))))
    return sorted(out, key=summary_rank)


def summary_rank(s: WeightSummary) -> tuple[Any, ...]:
    """Sort key of "best" (smallest first) for one weight vector (see :data:`CRITERION`)."""
    err = math.inf if s.mean_error_m is None else s.mean_error_m
    return (s.infeasible, -s.success_rate, err, -round(s.tau, _TAU_DIGITS), s.weights)


#: The share of a success-rate step that the error and tau terms of :func:`summary_score`
#: may span, and the share of that which tau may span.
_ERROR_SPAN = 0.5
_TAU_SPAN = 1e-6
#: tau is ranked to 1e-6 of the map's area: finer differences are below what one float
#: score can hold beside the success and error terms (1e-6 of tau is 1e-12 of the score's
#: tail), and below anything a patrol's coverage means.
_TAU_DIGITS = 6


def summary_score(s: WeightSummary, trials: int) -> float:
    """:func:`summary_rank` as one number to minimize (the tune study's objective).

    Parameters
    ----------
    s
        One weight vector's summary.
    trials
        Simulated emitters behind ``s.success_rate`` (trials per task × seeds), so that
        its step 1/trials is known.

    Returns
    -------
    float
        ``infeasible + 0.5 * (miss + step * 0.5 * (g(err) * (1 - 1e-6) + 1e-6 * (1 - tau)))``
        with ``miss = 1 - success_rate``, ``step = 1 / (trials + 1)`` and
        ``g(err) = err / (err + 1 m)`` (1 without a success).  Each term spans less than
        one step of the term before it, so the score orders summaries as
        :func:`summary_rank` does: by infeasible plans, then success, then error; tau
        breaks ties of the error (exactly when no trial succeeded, else only between
        errors closer than about 1e-6 of g), compared to 1e-6 as :func:`summary_rank` does.  Optuna's TPE and CMA-ES samplers use only
        the order of the values, so nothing else of the score matters to them.

    Examples
    --------
    >>> a = WeightSummary((1, 1, 1, 1), 1, 0, 0.9, 0.4, 0.6, 0.1)
    >>> b = WeightSummary((2, 1, 1, 1), 1, 0, 0.9, 0.3, 0.5, 0.1)
    >>> summary_score(b, 20) < summary_score(a, 20)
    True
    """
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be an integer >= 1, not {trials!r}")
    miss = 1.0 - s.success_rate
    err = s.mean_error_m
    g = 1.0 if err is None else err / (err + 1.0)
    tail = g * (1.0 - _TAU_SPAN) + _TAU_SPAN * (1.0 - round(s.tau, _TAU_DIGITS))
    return float(s.infeasible + 0.5 * (miss + _ERROR_SPAN * tail / (trials + 1)))


# --------------------------------------------------------------------------- sweep.csv


def csv_float(v: float | None) -> str:
    """A float as the study CSVs write it (``%.10g``, no ``-0``); empty for None or
    non-finite.

    >>> csv_float(0.1 + 0.2), csv_float(-0.0), csv_float(None)
    ('0.3', '0', '')
    """
    if v is None or not math.isfinite(v):
        return ""
    text = f"{v:.10g}"
    return "0" if text == "-0" else text


def sweep_csv_text(rows: Iterable[SweepRow]) -> str:
    """sweep.csv: one line per (weights, seed), sorted by weights then seed.

    Floats as ``%.10g`` (plan_seconds to the millisecond); an empty ``mean_error_m`` means
    no trial of the task succeeded.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in sorted(rows, key=lambda r: (r.weights, r.seed)):
        writer.writerow([*(csv_float(w) for w in r.weights), r.seed,
                         *(csv_float(v) for v in (r.f, r.alpha, r.beta, r.gamma, r.delta, r.tau,
                                             r.success_rate, r.mean_error_m)),
                         f"{r.plan_seconds:.3f}"])
    return buf.getvalue()


def write_sweep_csv(rows: Iterable[SweepRow], path: str | Path) -> Path:
    """Write :func:`sweep_csv_text` atomically."""
    return atomic_write_text(path, sweep_csv_text(rows))
