"""``run-study investigate``: a Monte Carlo of the closed loop (issue 14).

Patrol, localize, re-plan the swarm around the estimate, patrol again, fuse both logs.

- :mod:`studies.investigate.spec`: the study (:class:`InvestigateStudy`), its seeds and files;
- :mod:`studies.investigate.run`: the task of one loop and :func:`run_investigate_study`;
- :mod:`studies.investigate.report`: ``results.csv`` and ``investigate.md``;
- :mod:`studies.investigate.figure`: ``loops.png``;
- :mod:`studies.investigate.command`: the ``run-study investigate`` subcommand.
"""

from .report import (TARGETS, PassSummary, report_text, reproduce_command, results_csv_text,
                     summarize, summary_rows, write_report, write_results_csv)
from .run import InvestigateTask, open_store, outcome, run_investigate_study, stored_trials
from .spec import (CSV_COLUMNS, FIGURE_NAME, HARD, NEAR_M, PASSES, REPORT_NAME, RESULTS_NAME,
                   STORE_NAME, InvestigateStudy, conditions_name, plan_fingerprint,
                   trial_streams)

__all__ = [
    "CSV_COLUMNS", "FIGURE_NAME", "HARD", "NEAR_M", "PASSES", "REPORT_NAME", "RESULTS_NAME",
    "STORE_NAME", "TARGETS", "InvestigateStudy", "InvestigateTask", "PassSummary",
    "conditions_name", "open_store", "outcome", "plan_fingerprint", "report_text",
    "reproduce_command", "results_csv_text", "run_investigate_study", "stored_trials",
    "summarize", "summary_rows", "trial_streams", "write_report", "write_results_csv",
]
