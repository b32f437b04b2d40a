"""studies: the RF validation simulator, a task runner, and the studies built on them.

The simulator exists to validate plans and estimators; the planner never simulates radio.
``studies`` may import every other package of the toolkit, and nothing imports ``studies``.

Three rooms:

- :mod:`studies.sim`: the simulator (radio model, traversals, RSS logs);
- :mod:`studies.runner`: independent tasks run locally or on Dask, each result stored at
  once so a killed study resumes;
- the studies: :mod:`studies.paper` (the seed paper's reproduction) and
  :mod:`studies.sweep` (weight sweeps), on the Monte Carlo trials of
  :mod:`studies.trials`; ``run-study`` (:mod:`studies.cli`) is their command.

Examples
--------
>>> from studies import Emitter, SimOptions, simulate_log
>>> SimOptions().noise_sigma_db, Emitter(1.0, 2.0).pt_dbm
(0.5, 25.0)
"""

from .paper import (SCENARIOS, Budgets, PaperStudy, Scenario, StageProgress, StudyRun,
                    TrialRow, run_paper_study)
from .runner import ResultStore, TaskProgress, connect_scheduler, run_tasks
from .sim import (Emitter, Poses, SimOptions, antenna_gain_dbi, observe, received_power_dbm,
                  simulate_log, traverse, wavelength, wrap_angle, write_log)
from .sweep import (SweepRow, SweepSpec, best_row, open_store, parse_grid, run_sweep,
                    sample_weights, stored_rows, sweep_csv_text, write_sweep_csv)
from .trials import TrialOutcome, draw_protocol_emitters, run_trial

__all__ = [
    # the paper study
    "SCENARIOS", "Budgets", "PaperStudy", "Scenario", "StageProgress", "StudyRun", "TrialRow",
    "run_paper_study",
    # the sweep
    "SweepRow", "SweepSpec", "best_row", "open_store", "parse_grid", "run_sweep",
    "sample_weights", "stored_rows", "sweep_csv_text", "write_sweep_csv",
    # the trials both run
    "TrialOutcome", "draw_protocol_emitters", "run_trial",
    # the simulator
    "Emitter", "Poses", "SimOptions", "antenna_gain_dbi", "observe", "received_power_dbm",
    "simulate_log", "traverse", "wavelength", "wrap_angle", "write_log",
    # the runner
    "ResultStore", "TaskProgress", "connect_scheduler", "run_tasks",
]
