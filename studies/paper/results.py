"""``results.csv`` of the paper study: the trial rows from the store, and their text.

The file is written from the store, sorted and with fixed float formats, so an
interrupted and resumed study writes the same file byte for byte as an uninterrupted one.
Run times stay out of it (they go in the report).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence

from ..runner import ResultStore
from .spec import ESTIMATORS, PLANNERS, RESULT_COLUMNS, SCENARIOS, PaperStudy, TrialRow

__all__ = ["results_csv_text", "trial_rows"]


def trial_rows(store: ResultStore, study: PaperStudy) -> list[TrialRow]:
    """Every trial row of a finished study, in the order of ``results.csv``: scenario
    (the protocol's order), planner, estimator, trial."""
    rows: list[TrialRow] = []
    for scenario in SCENARIOS:
        for planner in PLANNERS:
            values = []
            for j in range(study.trials):
                value = store.get(["trial", scenario.name, planner, j])
                if value is None:
                    raise RuntimeError(f"trial {scenario.name}/{planner}/{j} is not stored")
                values.append(value)
            for estimator in ESTIMATORS:
                for j, value in enumerate(values):
                    em, fix = value["emitter"], value[estimator]
                    rows.append(TrialRow(scenario.name, scenario.sensing, scenario.config,
                                         planner, estimator, j, em["x"], em["y"],
                                         em["pt_dbm"], em["f_hz"], bool(fix["success"]),
                                         fix["x"], fix["y"], fix["error_m"]))
    return rows


def _f6(v: float | None) -> str:
    if v is None:
        return ""
    text = f"{float(v):.6f}"
    return "0.000000" if text == "-0.000000" else text


def results_csv_text(rows: Sequence[TrialRow]) -> str:
    """``results.csv``: the columns of :data:`RESULT_COLUMNS`; lengths and dBm with 6
    decimals, frequency in whole Hz, success 1/0, estimates empty when there is none and
    ``error_m`` empty for a failure."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(RESULT_COLUMNS)
    for r in rows:
        w.writerow([r.scenario, r.sensing, r.shapes, r.planner, r.estimator, r.trial,
                    _f6(r.x), _f6(r.y), _f6(r.pt_dbm), f"{r.f_hz:.0f}", int(r.success),
                    _f6(r.est_x), _f6(r.est_y), _f6(r.error_m if r.success else None)])
    return buf.getvalue()
