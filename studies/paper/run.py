"""``run-study paper``: the seed paper's reproduction, run (or resumed) into one folder.

Notes
-----
The study has two stages of independent tasks (:mod:`studies.paper.tasks`), each stored
in ``out/tasks.jsonl`` (:class:`studies.runner.ResultStore`) the moment it finishes, so a
killed run resumes:

1. **Plans**: one task per scenario (``["plan", scenario]``).  It runs differential
   evolution once and the casadi refinement once on its result, and returns both plans
   (``de``: the search alone; ``de+casadi``: refined) as ``plan.yaml`` texts.  The study
   writes them to ``plans/<scenario>/<de|de_casadi>/plan.yaml`` from the store, so they are
   there after a resume too.
2. **Trials**: one task per (scenario, planner, trial) (``["trial", scenario, planner, j]``).
   It simulates the plan's RSS log once and localizes it with both estimators, so that
   ``paper`` and ``robust`` see the very same log.

Every task's result depends on its key and the study's settings alone, and
``results.csv`` is written from the store (:mod:`studies.paper.results`), so an
interrupted and resumed study writes the same files as an uninterrupted one.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from geometry import Map, load_map
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe
from geometry.maps import PAPER_MAP

from ..runner import ResultStore, TaskProgress, run_tasks
from .report import Timing, write_report
from .results import results_csv_text, trial_rows
from .spec import (OUTPUT_NAMES, PLANNERS, REPORT_NAME, RESULTS_NAME, SCENARIOS, STORE_NAME,
                   PaperStudy, TrialRow, planner_folder)
from .tasks import TrialContext, plan_from_text, plan_task, study_emitters, trial_task

if TYPE_CHECKING:  # distributed loads late, for cluster runs only
    from distributed import Client

__all__ = ["StageProgress", "StudyRun", "check_out", "run_paper_study"]


@dataclass(frozen=True)
class StageProgress:
    """What :func:`run_paper_study` tells its ``progress`` callback.

    ``stage`` is ``"plans"`` or ``"trials"``.  The first call of a stage has ``key`` None
    (``done`` tasks were found in the store, of ``total``); each later call follows one
    stored task, with its key and result.
    """

    stage: str
    done: int
    total: int
    key: Any = None
    value: Any = None


@dataclass(frozen=True)
class StudyRun:
    """What a finished :func:`run_paper_study` wrote and did."""

    out: Path
    files: tuple[Path, ...]
    rows: int
    tasks_run: int
    tasks_resumed: int
    seconds: float


def check_out(out: str | Path) -> Path:
    """The output folder, created if missing.

    Raises
    ------
    InputError
        ``out`` is a file or cannot be created or written, or holds this study's outputs
        (results.csv, report.md, plans/, figures) without its store ``tasks.jsonl``: then it
        is another tool's folder, or its store was lost, and it is left alone.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("check_out", "out", "a folder", f"a file at {out}")
    if out.is_dir() and not (out / STORE_NAME).exists():
        ours = sorted(n for n in OUTPUT_NAMES if (out / n).exists())
        if ours:
            raise InputError("check_out", "out", f"a new folder, or one holding {STORE_NAME} "
                             "of this study", f"{', '.join(ours)} without {STORE_NAME} in {out}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("check_out", "out", "a folder that can be created",
                         f"{exc.strerror or type(exc).__name__} for {out}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise InputError("check_out", "out", "a writable folder",
                         f"no write permission on {out}")
    return out


Progress = Callable[[StageProgress], None]


def _stage(stage: str, fn: Callable[[Any], Any], keys: list[Any], store: ResultStore, *,
           workers: int, scheduler: str | Client | None, progress: Progress | None) -> int:
    stored = sum(1 for k in keys if k in store)
    if progress is not None:
        progress(StageProgress(stage, stored, len(keys)))

    def callback(p: TaskProgress) -> None:
        if progress is not None:
            progress(StageProgress(stage, p.done, p.total, p.key, p.value))

    run_tasks(fn, keys, store, workers=max(1, min(workers, len(keys))), scheduler=scheduler,
              callback=callback)
    return stored


def _write_plans(out: Path, store: ResultStore) -> tuple[dict[str, str], list[Path]]:
    """Every stored plan written to ``plans/``; the texts by ``"scenario/planner"``."""
    texts: dict[str, str] = {}
    files: list[Path] = []
    for s in SCENARIOS:
        value = store.get(["plan", s.name])
        for planner in PLANNERS:
            text = value["plans"][planner]["yaml"]
            texts[f"{s.name}/{planner}"] = text
            files.append(atomic_write_text(out / "plans" / s.name / planner_folder(planner)
                                           / "plan.yaml", text))
    return texts, files


def _draw_figures(out: Path, rows: list[TrialRow], texts: dict[str, str],
                  world: Map) -> list[Path]:
    # matplotlib loads here, not when the package is imported: worker processes import
    # this package for its task functions and never draw.
    from .figures import draw_figures  # noqa: PLC0415

    plans = {s.name: {planner: plan_from_text(texts[f"{s.name}/{planner}"])
                      for planner in PLANNERS} for s in SCENARIOS}
    return draw_figures(out, rows, plans, world)


def run_paper_study(study: PaperStudy, out: str | Path, *, workers: int = 1,
                    scheduler: str | Client | None = None,
                    progress: Progress | None = None) -> StudyRun:
    """Run (or resume) the paper study into ``out`` and write its files.

    Parameters
    ----------
    study
        Trials, seed, weights and budgets.
    out
        The output folder: ``tasks.jsonl`` (the store), ``plans/``, ``results.csv``,
        ``report.md`` and the four figures.
    workers
        Local processes (1: this process).  Plan tasks use at most 8 (one per scenario).
    scheduler
        A Dask scheduler address or a ``distributed.Client`` instead of local processes.
    progress
        Called at the start of each stage and after each stored task.

    Raises
    ------
    InputError
        ``out`` is unusable or holds another study's results (checked before anything is
        written), or ``workers`` is not an integer >= 1.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("run_paper_study", "workers", "an integer >= 1", describe(workers))
    start = time.perf_counter()
    out = check_out(out)
    # The store's header check comes first: a folder of another study is refused here,
    # before anything in it is touched.
    store = ResultStore(out / STORE_NAME, study.header())
    stages = functools.partial(_stage, store=store, workers=workers, scheduler=scheduler,
                               progress=progress)

    # Longest first (directional plans cost the most), so the pool ends together.
    plan_keys = [["plan", s.name] for s in sorted(SCENARIOS, key=lambda s: s.sensing == "omni")]
    resumed = stages("plans", functools.partial(plan_task, study), plan_keys)
    texts, files = _write_plans(out, store)

    world = load_map(PAPER_MAP)
    emitters = tuple(study_emitters(world, study.trials, study.seed))
    context = TrialContext(study.seed, texts, emitters, study.simulation(), study.raytrace)
    trial_keys = [["trial", s.name, planner, j] for s in SCENARIOS for planner in PLANNERS
                  for j in range(study.trials)]
    resumed += stages("trials", functools.partial(trial_task, context), trial_keys)

    rows = trial_rows(store, study)
    files.append(atomic_write_text(out / RESULTS_NAME, results_csv_text(rows)))
    files += _draw_figures(out, rows, texts, world)
    total = len(plan_keys) + len(trial_keys)
    timing = Timing(
        plan_seconds={s.name: float(store.get(["plan", s.name])["seconds"]) for s in SCENARIOS},
        trial_seconds=float(sum(store.get(k)["seconds"] for k in trial_keys)),
        wall_seconds=time.perf_counter() - start, workers=workers,
        tasks_run=total - resumed, tasks_resumed=resumed)
    plan_info = {s.name: store.get(["plan", s.name]) for s in SCENARIOS}
    files.append(write_report(out / REPORT_NAME, study, rows, plan_info, timing, world))
    return StudyRun(out, tuple(files), len(rows), total - resumed, resumed,
                    time.perf_counter() - start)
