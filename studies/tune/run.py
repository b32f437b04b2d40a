"""Run a tune study: the task of one trial, and the ask-and-tell loop over local processes
or a Dask cluster.

Notes
-----
The loop asks the sampler for a trial, runs its task (in this process, in one of
``n_jobs`` local processes, or on a Dask cluster), and tells Optuna the value, until the
study holds ``budget`` finished trials -- counting those of every process that shares
the storage.  It never starts a trial that could take the study past ``budget``: a
process that finds the budget taken by the running trials of others waits for them.
Two processes asking at once may both start the last trial; the later one (by trial
number) gives its trial up (note ``over budget``) before it runs anything.

A trial cut short (the process killed, a worker lost) is failed as stale by the next
process that looks (:func:`studies.tune.study.fail_stale`) and its weights queued again;
Ctrl-C fails and queues this process's running trials itself.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import optuna
from optuna.study import Study
from optuna.trial import FrozenTrial, Trial, TrialState

from geometry.commandline import ignore_interrupts, stop_workers
from geometry.errors import InputError, describe

from ..sweep import SweepRow, SweepTask, summarize, summary_score
from .spec import MAX_BUDGET, PARAMS, TuneRow, TuneSpec
from .study import DISTRIBUTIONS, HEARTBEAT_S, fail_stale, process_owner, queue_again

if TYPE_CHECKING:  # distributed loads late, for cluster runs only
    from distributed import Client

__all__ = ["TrialTask", "TuneProgress", "TuneRun", "evaluate", "run_tune", "study_rows"]

#: Seconds between looks at the running tasks and the shared study.
POLL_S = 0.5


class TrialTask:
    """The picklable task of one trial: ``task(weights)`` -> the sweep task result of each
    seed (see :class:`studies.sweep.SweepTask`)."""

    def __init__(self, spec: TuneSpec) -> None:
        self.spec = spec

    def __call__(self, weights: Sequence[float]) -> list[dict[str, Any]]:
        sweep = self.spec.task_spec(tuple(weights))  # type: ignore[arg-type]
        task = SweepTask(sweep)
        return [task(key) for key in sweep.keys()]


def evaluate(spec: TuneSpec, weights: Sequence[float], results: Sequence[dict[str, Any]]
             ) -> tuple[float, dict[str, Any]]:
    """A trial's value and its user attr ``result`` from its tasks' results.

    The value is :func:`studies.sweep.summary_score` of the sweep's summary of the
    weight vector over its seeds; ``result`` holds that summary, the summed planning time
    and the tasks' results (with their plan files).
    """
    sweep = spec.task_spec(tuple(weights))  # type: ignore[arg-type]
    rows = [SweepRow.from_record(k, v) for k, v in zip(sweep.keys(), results)]
    s = summarize(rows)[0]
    attrs = {"success_rate": s.success_rate, "mean_error_m": s.mean_error_m, "tau": s.tau,
             "infeasible": s.infeasible, "f": s.f,
             "plan_seconds": float(sum(r.plan_seconds for r in rows)),
             "tasks": [dict(v) for v in results]}
    return summary_score(s, spec.trials_per_vector), attrs


@dataclass(frozen=True)
class TuneProgress:
    """What :func:`run_tune` hands its ``callback`` after each trial this process told.

    ``done`` counts the study's finished trials (every process's), ``best`` is the best of
    them (None while there is none).
    """

    row: TuneRow
    best: TuneRow | None
    done: int
    total: int


@dataclass(frozen=True)
class TuneRun:
    """What :func:`run_tune` did: every trial of the study, and this run's share."""

    rows: list[TuneRow]
    ran: int
    resumed: int
    seconds: float

    @property
    def finished(self) -> list[TuneRow]:
        """The finished trials, best first."""
        return sorted((r for r in self.rows if r.done), key=lambda r: (r.value, r.number))


def _row(t: FrozenTrial) -> TuneRow:
    value = t.value if t.state == TrialState.COMPLETE else None
    return TuneRow.from_trial(t.number, t.state.name, t.params, value, t.user_attrs)


def study_rows(study: Study) -> list[TuneRow]:
    """Every trial of ``study`` as a row, by trial number."""
    return [_row(t) for t in study.get_trials(deepcopy=False)]


def _best(study: Study) -> TuneRow | None:
    done = [t for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))]
    return None if not done else _row(min(done, key=lambda t: (t.value, t.number)))


# --------------------------------------------------------------------------- executors


class _Deferred:
    """A task run in this process when its result is asked for (so that the trial is
    already in flight, and abandoned on Ctrl-C, while it runs)."""

    def __init__(self, fn: Callable[..., Any], args: tuple[Any, ...]) -> None:
        self.fn, self.args = fn, args

    def done(self) -> bool:
        return True

    def result(self) -> Any:
        return self.fn(*self.args)


class _InProcess:
    """Runs each task in this process, one at a time."""

    def submit(self, fn: Callable[..., Any], *args: Any) -> _Deferred:
        return _Deferred(fn, args)

    def stop(self) -> None:
        """Nothing runs in the background."""


class _Pool:
    """A pool of spawned local processes that ignore Ctrl-C (the parent answers it)."""

    def __init__(self, workers: int) -> None:
        self.pool = cf.ProcessPoolExecutor(max_workers=workers, initializer=ignore_interrupts,
                                           mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        future = self.pool.submit(fn, *args)
        self.running = [f for f in getattr(self, "running", []) if not f.done()] + [future]
        return future

    def stop(self) -> None:
        if any(not f.done() for f in getattr(self, "running", ())):
            stop_workers(self.pool)  # Ctrl-C or an error: do not wait for the tasks
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Dask:
    """Tasks on a Dask cluster, through a connected ``distributed.Client``."""

    def __init__(self, client: Client) -> None:
        self.client = client

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        # pure=False: two trials with equal weights would still be two tasks.
        return self.client.submit(fn, *args, pure=False)

    def stop(self) -> None:
        """The client belongs to the caller; nothing of its own to stop."""


class _Heartbeat(threading.Thread):
    """Records a heartbeat for each of this process's running trials every interval."""

    def __init__(self, study: Study, interval: float) -> None:
        super().__init__(daemon=True, name="tune-heartbeat")
        self.study, self.interval = study, interval
        self.ids: set[int] = set()
        self.lock = threading.Lock()
        self.halt = threading.Event()

    def add(self, trial: Trial) -> None:
        with self.lock:
            self.ids.add(trial._trial_id)  # Optuna's heartbeat API takes the storage id
        self.study._storage.record_heartbeat(trial._trial_id)

    def discard(self, trial: Trial) -> None:
        with self.lock:
            self.ids.discard(trial._trial_id)

    def run(self) -> None:
        while not self.halt.wait(self.interval):
            with self.lock:
                ids = sorted(self.ids)
            for trial_id in ids:
                self.study._storage.record_heartbeat(trial_id)


# --------------------------------------------------------------------------- the loop


def _check(budget: int, n_jobs: int) -> None:
    for name, value, high in (("budget", budget, MAX_BUDGET), ("n_jobs", n_jobs, 1024)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= high:
            raise InputError("run_tune", name, f"an integer in [1, {high}]", describe(value))


def _weights(trial: Trial) -> tuple[float, ...]:
    return tuple(float(trial.params[n]) for n in PARAMS)


class _Loop:
    """One process's share of a study: asks, runs, tells (see the module notes)."""

    def __init__(self, spec: TuneSpec, study: Study, budget: int, slots: int,
                 executor: Any, task: Callable[[Sequence[float]], Any],
                 callback: Callable[[TuneProgress], None] | None) -> None:
        self.spec, self.study, self.budget, self.slots = spec, study, budget, slots
        self.executor, self.task, self.callback = executor, task, callback
        self.owner = process_owner()
        self.flight: dict[Any, Trial] = {}
        self.ran = 0
        self.heart = _Heartbeat(study, HEARTBEAT_S)

    def counts(self) -> tuple[int, int]:
        """Finished and running trials of the study (every process's)."""
        trials = self.study.get_trials(deepcopy=False,
                                       states=(TrialState.COMPLETE, TrialState.RUNNING))
        done = sum(t.state == TrialState.COMPLETE for t in trials)
        return done, len(trials) - done

    def ask(self) -> Trial | None:
        """A new trial, or None when a trial asked at the same moment took the budget."""
        with warnings.catch_warnings():
            # Optuna warns that heartbeats are meant for Study.optimize; this loop keeps them.
            warnings.simplefilter("ignore", UserWarning)
            trial = self.study.ask(DISTRIBUTIONS)
        trial.set_user_attr("owner", self.owner)
        earlier = [t for t in self.study.get_trials(
            deepcopy=False, states=(TrialState.COMPLETE, TrialState.RUNNING))
            if t.number < trial.number]
        if len(earlier) >= self.budget:
            trial.set_user_attr("note", "over budget")
            self.study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
            if "retry_of" in trial.user_attrs:
                queue_again(self.study, self.study._storage.get_trial(trial._trial_id))
            return None
        self.heart.add(trial)
        return trial

    def start(self) -> bool:
        """Start trials while this process has room and the budget allows; any started."""
        done, running = self.counts()
        started = False
        while len(self.flight) < self.slots and done + running < self.budget:
            trial = self.ask()
            if trial is None:
                break
            running += 1
            self.flight[self.executor.submit(self.task, _weights(trial))] = trial
            started = True
        return started

    def finish(self, future: Any, trial: Trial) -> None:
        """Tell Optuna the value of a finished task (or that it failed, then raise)."""
        try:
            results = future.result()
        except Exception as exc:
            # A task's error (a bug): recorded, then raised.  An interrupt is not caught
            # here: the trial stays in flight, and run() abandons and queues it again.
            del self.flight[future]
            self.heart.discard(trial)
            trial.set_user_attr("note", describe(f"{type(exc).__name__}: {exc}", 200))
            self.study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
            raise
        del self.flight[future]
        self.heart.discard(trial)
        value, attrs = evaluate(self.spec, _weights(trial), results)
        trial.set_user_attr("result", attrs)  # one attr: one write to the storage
        self.study.tell(trial, value, skip_if_finished=True)
        self.ran += 1
        if self.callback is not None:
            row = _row(self.study._storage.get_trial(trial._trial_id))
            self.callback(TuneProgress(row, _best(self.study), self.counts()[0],
                                       self.budget))

    def abandon(self, note: str) -> None:
        """Fail this process's running trials and queue their weights again."""
        for trial in list(self.flight.values()):
            try:
                trial.set_user_attr("note", note)
                self.study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
                queue_again(self.study, self.study._storage.get_trial(trial._trial_id))
            except optuna.exceptions.UpdateFinishedTrialError:
                pass  # another process found it stale and queued it
        self.flight.clear()

    def run(self) -> None:
        self.heart.start()
        try:
            while True:
                fail_stale(self.study)
                started = self.start()
                ready = [f for f in self.flight if f.done()]
                for future in ready:
                    self.finish(future, self.flight[future])
                if not self.flight and self.counts()[0] >= self.budget:
                    return
                if not started and not ready:
                    time.sleep(POLL_S)  # tasks of this or another process are running
        except BaseException:
            self.abandon("interrupted")
            raise
        finally:
            self.heart.halt.set()


def run_tune(spec: TuneSpec, study: Study, *, budget: int, n_jobs: int = 1,
             scheduler: Client | None = None,
             callback: Callable[[TuneProgress], None] | None = None,
             task: Callable[[Sequence[float]], Any] | None = None) -> TuneRun:
    """Run trials of ``study`` until it holds ``budget`` finished ones.

    Parameters
    ----------
    spec
        The study (:class:`~studies.tune.spec.TuneSpec`).
    study
        Its Optuna study (:func:`studies.tune.study.open_tune_study`); other processes may
        share it.
    budget
        Finished trials (tasks) the study ends with, counting those already in it.
    n_jobs
        Trials run at once by this process: 1 runs them here, more in as many local
        processes.  With ``scheduler``, the trials in flight on the cluster.
    scheduler
        A connected ``distributed.Client``: tasks run on its cluster.
    callback
        Called with a :class:`TuneProgress` after each trial this process finished.
    task
        ``task(weights)`` -> the results of :meth:`TrialTask.__call__` (the default);
        picklable when run elsewhere.

    Returns
    -------
    TuneRun
        Every trial of the study, and how many this call ran.
    """
    _check(budget, n_jobs)
    t0 = time.perf_counter()
    resumed = sum(t.state == TrialState.COMPLETE for t in study.get_trials(deepcopy=False))
    if scheduler is not None:
        executor: Any = _Dask(scheduler)
    else:
        executor = _InProcess() if n_jobs == 1 else _Pool(n_jobs)
    loop = _Loop(spec, study, budget, n_jobs, executor, task or TrialTask(spec), callback)
    try:
        loop.run()
    finally:
        executor.stop()
    return TuneRun(study_rows(study), loop.ran, min(resumed, budget),
                   time.perf_counter() - t0)
