"""Which task of a sweep is best, and ``sweep.csv``."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from geometry.atomic import atomic_write_text

from .spec import CSV_COLUMNS, SweepRow

__all__ = ["best_row", "format_row", "row_rank", "sweep_csv_text", "write_sweep_csv"]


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


# --------------------------------------------------------------------------- sweep.csv


def _fmt(v: float | None) -> str:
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
        writer.writerow([*(_fmt(w) for w in r.weights), r.seed,
                         *(_fmt(v) for v in (r.f, r.alpha, r.beta, r.gamma, r.delta, r.tau,
                                             r.success_rate, r.mean_error_m)),
                         f"{r.plan_seconds:.3f}"])
    return buf.getvalue()


def write_sweep_csv(rows: Iterable[SweepRow], path: str | Path) -> Path:
    """Write :func:`sweep_csv_text` atomically."""
    return atomic_write_text(path, sweep_csv_text(rows))
