"""The study task runner: independent tasks run locally or on Dask, each result kept.

Each result is stored the moment it is done, so a killed study resumes.

- :mod:`studies.runner.store`: the append-only results store (:class:`ResultStore`);
- :mod:`studies.runner.execute`: :func:`run_tasks` over a local process pool or a Dask
  cluster.
"""

from .execute import (SCHEDULER_TIMEOUT_S, TaskProgress, connect_scheduler, run_tasks,
                      scheduler_client)
from .store import ResultStore, code_digest, map_fingerprint, task_key

__all__ = [
    "SCHEDULER_TIMEOUT_S", "ResultStore", "TaskProgress", "code_digest", "connect_scheduler",
    "scheduler_client",
    "map_fingerprint", "run_tasks", "task_key",
]
