"""Live localization: the estimate re-made as a log grows (``localize-emitter --follow``).

:func:`follow` yields one :class:`Update` per re-estimate and ends with the final one (over
all the input).  Its input is a sequence of *snapshots*, the log as known at one moment:
:func:`replay` gives the single snapshot of a complete log (a bag), :func:`watch_csv` the
successive contents of a CSV that another process is still writing.  Updates fall every
``every_s`` seconds of log time: at each cut-off ``t_first + k · every_s`` that the data
has passed, the estimate from the readings up to it.  The library never prints; the
command prints each update as it comes.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry import InputError

from .logs import RssLog, parse_log

__all__ = ["Snapshot", "Update", "follow", "replay", "watch_csv"]


@dataclass(frozen=True, eq=False)
class Snapshot:
    """The log as known at one moment; ``done``: nothing more will come."""

    log: RssLog
    done: bool


@dataclass(frozen=True, eq=False)
class Update:
    """One re-estimate.

    Attributes
    ----------
    index
        0, 1, ... in output order.
    final
        The estimate over all the input (the last update).
    log_time_s
        The readings used are those with ``t <= log_time_s`` (the log's own clock).
    readings
        How many rows of the log that is.
    result
        What the estimate function returned (for the command, a :class:`~localize.Located`).
    """

    index: int
    final: bool
    log_time_s: float
    readings: int
    result: object


def _head(log: RssLog, keep: np.ndarray) -> RssLog:
    """The rows ``keep`` of ``log`` (already validated: no checks again)."""
    return RssLog(source=log.source, robot=log.robot[keep], t=log.t[keep], x=log.x[keep],
                  y=log.y[keep], yaw=log.yaw[keep], antenna=log.antenna[keep],
                  offset=log.offset[keep], rss=log.rss[keep])


def follow(snapshots: Iterable[Snapshot], estimate: Callable[[RssLog], object], *,
           every_s: float = 10.0) -> Iterator[Update]:
    """Re-estimate as the snapshots come; the last update is the final one.

    Parameters
    ----------
    snapshots
        The log as it grows (:func:`replay`, :func:`watch_csv`); each holds all rows so
        far.  The last should be ``done``; if the iteration just stops, the last snapshot
        is taken as complete.
    estimate
        Log to result (e.g. ``lambda log: localize(log, ...)``).
    every_s
        Log time between updates, seconds, >= 0; 0: one update per snapshot.  Rows at a
        cut-off are complete only once a later row has arrived, so a growing log gets the
        update of a cut-off when the data has passed it.

    Yields
    ------
    Update
        In time order; the final one covers every row (reusing the last result when no
        row came since).

    Examples
    --------
    >>> import numpy as np
    >>> from localize import RssLog
    >>> n = 50
    >>> log = RssLog.from_columns({"robot": ["r0"] * n, "t": np.arange(n) * 1.0,
    ...     "x": np.zeros(n), "y": np.zeros(n), "yaw": np.zeros(n), "antenna": ["omni"] * n,
    ...     "offset": np.zeros(n), "rss_dbm": np.full(n, -40.0)})
    >>> [(u.log_time_s, u.readings, u.final)
    ...  for u in follow(replay(log), lambda g: len(g), every_s=20.0)]
    [(20.0, 21, False), (40.0, 41, False), (49.0, 50, True)]
    """
    if not (isinstance(every_s, (int, float)) and math.isfinite(every_s) and every_s >= 0):
        raise InputError("follow", "every_s", "a finite number of seconds >= 0", repr(every_s))
    index, done_rows, last = 0, 0, None
    next_cut: float | None = None
    snap: Snapshot | None = None
    for snap in snapshots:
        log = snap.log
        if len(log) == 0:
            continue
        t = log.t
        t_max = float(t.max())
        if next_cut is None:
            next_cut = float(t.min()) + every_s
        cuts: list[float] = []
        if every_s == 0:
            cuts = [t_max]
        else:
            while next_cut < t_max:
                cuts.append(next_cut)
                next_cut += every_s
        for cut in cuts:
            keep = t <= cut
            n = int(keep.sum())
            if n == done_rows or (snap.done and n == len(log)):
                continue  # no new rows; the whole log is the final update below
            last = estimate(_head(log, keep) if n < len(log) else log)
            done_rows = n
            yield Update(index, False, cut, n, last)
            index += 1
        if snap.done:
            break
    if snap is None or len(snap.log) == 0:
        return
    log = snap.log
    if done_rows != len(log) or last is None:
        last = estimate(log)
    yield Update(index, True, float(log.t.max()), len(log), last)


def replay(log: RssLog) -> Iterator[Snapshot]:
    """A complete log (a bag, a finished CSV) as one snapshot."""
    yield Snapshot(log, True)


def watch_csv(path: str | os.PathLike[str], *, idle_s: float = 10.0, poll_s: float = 0.2,
              clock: Callable[[], float] = time.monotonic,
              sleep: Callable[[float], None] = time.sleep) -> Iterator[Snapshot]:
    """The successive contents of a CSV log that another process is writing.

    A snapshot is yielded each time the file has grown, holding its complete lines (a
    half-written last line waits for its end).  When the file has not grown for
    ``idle_s`` seconds of wall time the writer is taken to be done: the whole file is read
    (a last line without its newline included) and yielded with ``done``.  ``idle_s =
    inf`` waits for ever (until Ctrl-C).  A file that shrinks, or a bad row, is an
    InputError naming the file, as :func:`~localize.read_log` would.
    """
    p = Path(path)
    source = str(path)
    size, seen = -1, clock()
    while True:
        try:
            now_size = p.stat().st_size
        except FileNotFoundError:
            raise InputError(source, "", "an existing RSS log file", "no such file") from None
        if now_size < size:
            raise InputError(source, "", "a log that only grows while followed",
                             f"it shrank from {size} to {now_size} bytes")
        if now_size > size:
            size, seen = now_size, clock()
            data = p.read_bytes()
            end = data.rfind(b"\n")
            log = parse_log(source, data[:end + 1]) if end > 0 else None
            if log is not None:
                yield Snapshot(log, False)
        elif clock() - seen >= idle_s:
            yield Snapshot(parse_log(source, p.read_bytes()), True)
            return
        sleep(poll_s)
