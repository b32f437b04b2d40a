"""Running independent phase designs of a schedule: here, on a process pool, or on Dask."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

from geometry import InputError
from geometry.commandline import ignore_interrupts, stop_workers

__all__ = ["phase_runner"]


def _connect(address: str) -> Any:
    """A ``distributed.Client`` on ``address``, or an InputError naming the address."""
    from distributed import Client  # noqa: PLC0415 - only for cluster runs

    try:
        return Client(address, timeout=10, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError("connect_scheduler", "address",
                         "a Dask scheduler answering within 10 s", f"{address!r} ({exc})"
                         ) from None


def phase_runner(design: Callable[[Any], Any], workers: int, scheduler: Any = None
                 ) -> Callable[[Sequence[Any]], list[Any]]:
    """A function that runs ``design`` on each of a list of phase jobs, in job order.

    In this process, on a spawned pool of ``workers`` processes, or on the Dask
    ``scheduler`` (an address or a ``distributed.Client``).  A job has ``options`` (its
    :class:`~planner.design.DesignOptions`) and ``region`` (the map it is designed on).
    """
    def run(jobs: Sequence[Any]) -> list[Any]:
        if scheduler is not None:
            from distributed import Client  # noqa: PLC0415 - only for cluster runs

            client = scheduler if isinstance(scheduler, Client) else _connect(scheduler)
            futures = client.map(design, list(jobs), pure=False)
            return list(client.gather(futures))
        if workers > 1 and len(jobs) == 1:
            # One cell: its search scores each generation over the workers instead (the
            # plan does not depend on the workers).
            jobs = [replace(jobs[0], options=replace(jobs[0].options, workers=workers))]
        if workers <= 1 or len(jobs) <= 1:
            return [design(j) for j in jobs]
        ctx = multiprocessing.get_context("spawn")
        pool = cf.ProcessPoolExecutor(min(workers, len(jobs)), mp_context=ctx,
                                      initializer=ignore_interrupts)
        # Largest regions first, so that the workers finish together (a design's cost grows
        # with its region); the plans do not depend on the order.
        order = sorted(range(len(jobs)), key=lambda i: (-jobs[i].region.area, i))
        try:
            done = dict(zip(order, pool.map(design, [jobs[i] for i in order])))
            return [done[i] for i in range(len(jobs))]
        except BaseException:
            # Ctrl-C or a failed cell: stop the other cells now instead of waiting for them.
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    return run
