"""Many logs at once: :func:`localize_batch`, :func:`localize.localize` over worker processes."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from collections.abc import Iterator, Sequence
from typing import Any

from geometry import InputError
from geometry.commandline import ignore_interrupts, stop_workers
from geometry.errors import describe

from .logs import RssLog
from .pipeline import Located, localize
from .robust_solver import RobustSolver

__all__ = ["localize_batch"]

#: This worker process's :func:`localize` keywords and its own solver (a
#: :class:`RobustSolver` holds a compiled cvxpy problem, which does not pickle).
_WORKER: dict[str, Any] = {}


def _start_worker(options: dict[str, Any]) -> None:
    ignore_interrupts()
    _WORKER.clear()
    _WORKER.update(options)
    if options.get("estimator", "robust") == "robust":
        _WORKER["solver"] = RobustSolver()


def _localize_one(item: RssLog | Sequence[RssLog]) -> Located:
    return localize(item, **_WORKER)


def _check_workers(workers: Any) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("localize_batch", "workers", "an integer >= 1", describe(workers))
    return workers


def localize_batch(items: Sequence[RssLog | Sequence[RssLog]], *, workers: int = 1,
                   **options: Any) -> Iterator[Located]:
    """:func:`localize.localize` on each item, in input order, on ``workers`` processes.

    Parameters
    ----------
    items
        Validated logs; an item that is a sequence of logs is one emitter's logs, fused
        (as :func:`localize.localize` takes them).
    workers
        Processes, an integer >= 1.  With 1 (or a single item) everything runs in this
        process with one solver; else a spawned pool of ``min(workers, len(items))``
        processes, each with its own :class:`RobustSolver`, localizes the items.  The
        results do not depend on ``workers``.
    **options
        The keywords of :func:`localize.localize` (``world``, ``plan``, ``estimator``,
        ``region``, ...), the same for every item.  A ``solver`` is used only in this
        process (``workers`` 1).

    Yields
    ------
    Located
        One per item, in the order of ``items``, each as soon as it and every item before
        it are done.

    Raises
    ------
    InputError
        ``localize_batch: workers`` for a ``workers`` that is not an integer >= 1; any
        error of :func:`localize.localize` (then the other workers are stopped).

    Examples
    --------
    >>> import numpy as np
    >>> from localize import RssLog
    >>> x = np.linspace(0.0, 10.0, 101)
    >>> def edge(robot, y0, horizontal):
    ...     px, py = (x, 0 * x + y0) if horizontal else (0 * x + y0, x)
    ...     return {"robot": [robot] * 101, "t": 0.2 * np.arange(101), "x": px, "y": py,
    ...             "yaw": 0 * x + (0.0 if horizontal else np.pi / 2),
    ...             "antenna": ["omni"] * 101, "offset": 0 * x,
    ...             "rss_dbm": 20 - 10 * np.log10((px - 4) ** 2 + (py - 3) ** 2)}
    >>> a, b = edge("r0", 0.0, True), edge("r1", 9.0, False)
    >>> log = RssLog.from_columns({k: np.concatenate([a[k], b[k]]) for k in a})
    >>> [(round(r.estimate.x, 3), round(r.estimate.y, 3))
    ...  for r in localize_batch([log, log], region=False)]
    [(4.0, 3.0), (4.0, 3.0)]
    """
    n = _check_workers(workers)
    items = list(items)
    if n == 1 or len(items) <= 1:
        if options.get("estimator", "robust") == "robust" and options.get("solver") is None:
            options = {**options, "solver": RobustSolver()}
        for item in items:
            yield localize(item, **options)
        return
    options = {k: v for k, v in options.items() if k != "solver"}
    n = min(n, len(items))
    pool = cf.ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_start_worker, initargs=(options,))
    # Chunks of a few items: one result's pickling is small against its solve.
    chunk = max(1, min(8, len(items) // (4 * n)))
    try:
        yield from pool.map(_localize_one, items, chunksize=chunk)
    except BaseException:
        stop_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
