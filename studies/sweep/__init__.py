"""``run-study sweep``: how the objective's weights w1–w4 move what a plan localizes.

- :mod:`studies.sweep.spec`: the sweep (:class:`SweepSpec`), its row type and files;
- :mod:`studies.sweep.weights`: weight vectors from a grid text or quasi-random samples;
- :mod:`studies.sweep.run`: the task of one (weights, seed) pair and :func:`run_sweep`;
- :mod:`studies.sweep.results`: the ranking of tasks and weight vectors (also the tune
  study's objective) and ``sweep.csv``;
- :mod:`studies.sweep.report`: ``sweep.md``, its figure and the best plan (imported on use:
  it loads matplotlib).
"""

from .results import (CRITERION, WeightSummary, best_row, format_row, row_rank, summarize,
                      summary_rank, summary_score, sweep_csv_text, write_sweep_csv)
from .run import SweepTask, open_store, run_sweep, stored_rows
from .spec import (BEST_DIR, CSV_COLUMNS, CSV_NAME, ESTIMATOR, FIGURE_NAME, KEY_DECIMALS,
                   MAX_WEIGHT_VECTORS, REFINE_METHODS, REPORT_NAME, SAMPLE_RANGE, STORE_NAME, WEIGHT_RANGE,
                   SweepRow, SweepSpec, Weights, round_weight)
from .weights import parse_grid, sample_weights

__all__ = [
    "CRITERION", "WeightSummary", "summarize", "summary_rank", "summary_score",
    "BEST_DIR", "CSV_COLUMNS", "CSV_NAME", "ESTIMATOR", "FIGURE_NAME", "KEY_DECIMALS",
    "MAX_WEIGHT_VECTORS", "REFINE_METHODS", "REPORT_NAME", "SAMPLE_RANGE", "STORE_NAME", "WEIGHT_RANGE",
    "SweepRow", "SweepSpec", "SweepTask", "Weights", "best_row", "format_row", "open_store",
    "parse_grid", "round_weight", "row_rank", "run_sweep", "sample_weights", "stored_rows",
    "sweep_csv_text", "write_sweep_csv",
]
