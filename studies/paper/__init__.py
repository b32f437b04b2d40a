"""``run-study paper``: the seed paper's reproduction, as ``docs/protocol.md`` fixes it.

- :mod:`studies.paper.spec`: scenarios, settings (:class:`PaperStudy`, :class:`Budgets`),
  the row type, file names and the paper's numbers;
- :mod:`studies.paper.tasks`: the plan and trial tasks;
- :mod:`studies.paper.results`: ``results.csv`` from the store;
- :mod:`studies.paper.run`: :func:`run_paper_study`, the two stages and the outputs;
- :mod:`studies.paper.stats`, :mod:`studies.paper.findings`, :mod:`studies.paper.report`:
  ``report.md``;
- :mod:`studies.paper.figures`: the four figures (imported on use: it loads matplotlib).
"""

from .results import results_csv_text, trial_rows
from .run import StageProgress, StudyRun, check_out, run_paper_study
from .spec import (CONFIG_NAMES, CONFIGURATIONS, ESTIMATORS, FIGURE_NAMES, OUTPUT_NAMES,
                   PAPER_NUMBERS, PLANNERS, PROTOCOL_VERSION, REPORT_NAME, RESULT_COLUMNS,
                   RESULTS_NAME, SCENARIOS, SENSING_MODES, STORE_NAME, VARIANTS, Budgets,
                   PaperStudy, Scenario, TrialRow, planner_folder, scenario_named)
from .tasks import TrialContext, plan_task, study_emitters, trial_task

__all__ = [
    "CONFIG_NAMES", "CONFIGURATIONS", "ESTIMATORS", "FIGURE_NAMES", "OUTPUT_NAMES",
    "PAPER_NUMBERS", "PLANNERS", "PROTOCOL_VERSION", "REPORT_NAME", "RESULT_COLUMNS",
    "RESULTS_NAME", "SCENARIOS", "SENSING_MODES", "STORE_NAME", "VARIANTS",
    "Budgets", "PaperStudy", "Scenario", "StageProgress", "StudyRun", "TrialContext",
    "TrialRow", "check_out", "plan_task", "planner_folder", "results_csv_text",
    "run_paper_study", "scenario_named", "study_emitters", "trial_rows", "trial_task",
]
