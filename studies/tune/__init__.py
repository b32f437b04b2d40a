"""``run-study tune``: a model-based search of the objective's weights w1–w4 with Optuna.

- :mod:`studies.tune.spec`: the study (:class:`TuneSpec`), its row type and files;
- :mod:`studies.tune.study`: the Optuna storage, the per-trial seeded sampler and stale
  trials;
- :mod:`studies.tune.run`: the task of one trial and :func:`run_tune`, the ask-and-tell
  loop;
- :mod:`studies.tune.report` and :mod:`studies.tune.figure`: ``tune.md``, ``trials.csv``,
  the figures and the best plan;
- :mod:`studies.tune.command`: the subcommand's flags.

The task of a trial and its ranking are the weight sweep's (:mod:`studies.sweep`).
"""

from .run import TrialTask, TuneProgress, TuneRun, evaluate, run_tune, study_rows
from .spec import (BEST_DIR, CSV_COLUMNS, CSV_NAME, DB_NAME, FIGURE_NAMES, MAX_BUDGET, PARAMS,
                   REPORT_NAME, SAMPLERS, SEARCH_RANGE, STUDY_NAME, TuneRow, TuneSpec)
from .study import (DISTRIBUTIONS, TrialSeededSampler, fail_stale, make_sampler, open_storage,
                    open_tune_study, storage_url)

__all__ = [
    "BEST_DIR", "CSV_COLUMNS", "CSV_NAME", "DB_NAME", "DISTRIBUTIONS", "FIGURE_NAMES",
    "MAX_BUDGET", "PARAMS", "REPORT_NAME", "SAMPLERS", "SEARCH_RANGE", "STUDY_NAME",
    "TrialSeededSampler", "TrialTask", "TuneProgress", "TuneRow", "TuneRun", "TuneSpec",
    "evaluate", "fail_stale", "make_sampler", "open_storage", "open_tune_study", "run_tune",
    "storage_url", "study_rows",
]
