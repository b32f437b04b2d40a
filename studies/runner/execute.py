"""Run a study's tasks in parallel, storing each result the moment it is done.

Notes
-----
:func:`run_tasks` takes a picklable function of one task key, the keys, and a
:class:`studies.runner.store.ResultStore`.  Keys already in the store are skipped, so a
study started again with the same store resumes without repeating a task; every other
result is appended to the store as it arrives, so a kill loses at most the tasks in flight.

Where the tasks run:

- ``workers=1`` and no scheduler: in this process, one after another;
- ``workers=K``: a pool of K local processes (spawned, so no solver state is shared by
  fork; they ignore Ctrl-C, which the parent alone answers).  A worker process that dies
  takes the pool down with it; the pool is rebuilt and the unfinished tasks run again, up
  to ``max_restarts`` times.  An interrupt (or any other error) terminates the workers at
  once instead of waiting for the tasks in flight;
- ``scheduler="tcp://host:port"``: an existing Dask distributed cluster.  Its scheduler
  reruns a task whose worker died on another worker.

A task's result must depend on its key alone (the function seeds every random draw from
it), which is what makes a resumed or re-run study equal to an uninterrupted one.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from geometry.commandline import ignore_interrupts, stop_workers
from geometry.errors import InputError, describe

from .store import ResultStore, task_key

if TYPE_CHECKING:  # distributed loads late, for cluster runs only
    from distributed import Client

__all__ = ["TaskProgress", "run_tasks", "connect_scheduler", "scheduler_client",
           "SCHEDULER_TIMEOUT_S"]

#: How long to wait for a Dask scheduler before giving up with a clear message.
SCHEDULER_TIMEOUT_S = 10.0


@dataclass(frozen=True)
class TaskProgress:
    """What :func:`run_tasks` hands its ``callback`` after each stored task.

    Attributes
    ----------
    key, value
        The task just stored and its result.
    done, total
        Tasks stored so far (including those found in the store at the start) and in all.
    resumed
        Tasks that were already in the store when the run started.
    """

    key: Any
    value: Any
    done: int
    total: int
    resumed: int


def connect_scheduler(address: str, *, timeout: float = SCHEDULER_TIMEOUT_S) -> Client:
    """A ``distributed.Client`` on the scheduler at ``address``.

    Raises
    ------
    InputError
        ``address`` is not a scheduler address, or no scheduler answers within ``timeout``.
    """
    if not isinstance(address, str) or "://" not in address:
        raise InputError("connect_scheduler", "address", "a Dask scheduler address such as "
                         "tcp://host:8786", describe(address))
    from distributed import Client  # noqa: PLC0415 - only for cluster runs

    try:
        return Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError("connect_scheduler", "address",
                         f"a Dask scheduler answering at {address} within {timeout:g} s",
                         describe(reason, 120)) from None


@contextmanager
def scheduler_client(address: str | None) -> Iterator[Client | None]:
    """A ``distributed.Client`` on ``address`` for the ``with`` block, closed after it;
    None when ``address`` is None.  Connects on entry (:func:`connect_scheduler`), so a
    command that enters it before touching its output leaves nothing behind for a dead
    scheduler."""
    client = connect_scheduler(address) if address is not None else None
    try:
        yield client
    finally:
        if client is not None:
            client.close()


def _check_workers(workers: int) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("run_tasks", "workers", "an integer >= 1", describe(workers))
    return workers


def run_tasks(fn: Callable[[Any], Any], keys: Iterable[Any], store: ResultStore, *,
              workers: int = 1, scheduler: str | Client | None = None,
              callback: Callable[[TaskProgress], None] | None = None,
              max_restarts: int = 3) -> dict[str, Any]:
    """Run ``fn(key)`` for every key not yet in ``store`` and store each result.

    Parameters
    ----------
    fn
        A picklable function of one key returning a JSON-able result.
    keys
        The study's task keys (JSON-able); duplicates run once.
    store
        Where results go; keys already in it are not run again.
    workers
        Local processes (1: in this process).  Ignored with ``scheduler``.
    scheduler
        A Dask scheduler address, or a ``distributed.Client`` to use as it is.
    callback
        Called with a :class:`TaskProgress` after each stored task (and never for the
        tasks found in the store).
    max_restarts
        How often a local process pool broken by a dying worker is rebuilt.

    Returns
    -------
    dict
        Canonical key text (:func:`studies.runner.store.task_key`) to result, for every key.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from studies.runner.store import ResultStore
    >>> folder = tempfile.TemporaryDirectory()
    >>> store = ResultStore(Path(folder.name) / "tasks.jsonl", {"kind": "example"})
    >>> run_tasks(abs, [-1, 2, -3], store)
    {'-1': 1, '2': 2, '-3': 3}
    >>> run_tasks(abs, [-1, 2, -3, 4], store, callback=lambda p: print(p.key, p.resumed))
    4 3
    {'-1': 1, '2': 2, '-3': 3, '4': 4}
    >>> folder.cleanup()
    """
    ordered: dict[str, Any] = {}
    for key in keys:
        ordered.setdefault(task_key(key), key)
    pending = [k for k in ordered.values() if k not in store]
    total = len(ordered)
    resumed = total - len(pending)
    done = resumed

    def record(key: Any, value: Any) -> None:
        nonlocal done
        if store.append(key, value):
            done += 1
            if callback is not None:
                callback(TaskProgress(key, store.get(key), done, total, resumed))

    if pending:
        if scheduler is not None:
            _run_dask(fn, pending, scheduler, record)
        elif _check_workers(workers) == 1:
            for key in pending:
                record(key, fn(key))
        else:
            _run_pool(fn, pending, store, workers, max_restarts, record)
    return {text: store.get(key) for text, key in ordered.items()}


def _run_pool(fn: Callable[[Any], Any], pending: Sequence[Any], store: ResultStore,
              workers: int, max_restarts: int, record: Callable[[Any, Any], None]) -> None:
    context = multiprocessing.get_context("spawn")
    restarts = 0
    while True:
        todo = [k for k in pending if k not in store]
        if not todo:
            return
        pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=context,
                                      initializer=ignore_interrupts)
        try:
            futures = {pool.submit(fn, key): key for key in todo}
            for future in cf.as_completed(futures):
                record(futures[future], future.result())
            return
        except BrokenProcessPool:
            # A worker died (killed, or out of memory): what finished is stored; rebuild.
            restarts += 1
            if restarts > max_restarts:
                raise RuntimeError(f"the local process pool broke {restarts} times; "
                                   "a task may be crashing its worker") from None
        except BaseException:
            # Ctrl-C, or an error in a task or in record: stop now rather than wait for
            # the tasks in flight (a plan task runs for up to a minute).  What finished is
            # stored, so running the study again resumes from there.
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(fn: Callable[[Any], Any], pending: Sequence[Any], scheduler: str | Client,
              record: Callable[[Any, Any], None]) -> None:
    from distributed import as_completed  # noqa: PLC0415 - only for cluster runs

    own = isinstance(scheduler, str)
    client = connect_scheduler(scheduler) if own else scheduler
    try:
        # pure=False: every key is a distinct task even if fn and key repeat.
        futures = {client.submit(fn, key, pure=False): task_key(key) for key in pending}
        by_text = {task_key(k): k for k in pending}
        for future in as_completed(list(futures), loop=client.loop):
            record(by_text[futures[future]], future.result())
    finally:
        if own:
            client.close()
