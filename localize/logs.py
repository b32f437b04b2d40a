"""Reading and validating an RSS log, the contract CSV
``robot,t,x,y,yaw,antenna,offset,rss_dbm`` (one row per reading; ``docs/contracts.md``):
:func:`read_log` and :meth:`RssLog.from_columns` return an :class:`RssLog` or raise one
:class:`~geometry.errors.InputError` naming the file, the row and the column."""

from __future__ import annotations

import contextlib
import csv
import gc
import io
import math
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from geometry import InputError
from geometry.errors import describe

__all__ = ["LOG_COLUMNS", "YAW_LIMIT", "RssLog", "parse_log", "read_log"]

#: The contract columns of an RSS log, in the order the validation simulator writes them.
LOG_COLUMNS = ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss_dbm")
#: Largest accepted ``|yaw|``, radians.
YAW_LIMIT = 2.0 * math.pi

_NUMBER_COLUMNS = ("t", "x", "y", "yaw", "offset", "rss_dbm")
_TEXT_COLUMNS = ("robot", "antenna")
_EXPECTED = {
    "robot": "a non-empty robot id",
    "antenna": "a non-empty antenna id",
    "t": "a finite time in seconds",
    "x": "a finite x in metres",
    "y": "a finite y in metres",
    "yaw": "a finite yaw in radians within [-2π, 2π]",
    "offset": "a finite antenna offset in radians",
    "rss_dbm": "a finite reading in dBm, or an empty field when nothing was received",
}
_FILE_KIND = "a UTF-8 CSV text file"


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class RssLog:
    """A validated RSS log: equal-length columns, one entry per row of the file, file order.

    Attributes
    ----------
    source
        Where the log came from (the file path).
    robot
        (N,) str robot ids.
    t
        (N,) float time, seconds; non-decreasing within each robot.
    x, y
        (N,) float position in the map frame, metres.
    yaw
        (N,) float heading, radians, in [−2π, 2π].
    antenna
        (N,) str antenna ids (``omni``, ``a0``, ``a1``, …).
    offset
        (N,) float boresight offset of the antenna from the heading, radians.
    rss
        (N,) float reading, dBm; NaN where nothing was received.

    The arrays are read-only copies.  Instances compare by identity (``eq=False``): numpy
    arrays have no single truth value.
    """

    source: str
    robot: np.ndarray
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    antenna: np.ndarray
    offset: np.ndarray
    rss: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "source", str(self.source))
        n = None
        for name in ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss"):
            raw = getattr(self, name)
            arr = (np.array(raw, dtype=str) if name in ("robot", "antenna")
                   else np.array(raw, dtype=float))
            if arr.ndim != 1:
                raise InputError("RssLog", name, "a 1-D array", f"shape {arr.shape}")
            if n is None:
                n = arr.shape[0]
            elif arr.shape[0] != n:
                raise InputError("RssLog", name, f"{n} entries, as many as robot",
                                 f"{arr.shape[0]} entries")
            object.__setattr__(self, name, _readonly(arr))

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def robots(self) -> tuple[str, ...]:
        """Robot ids in order of first appearance in the file."""
        if len(self) == 0:
            return ()
        ids, first = np.unique(self.robot, return_index=True)
        return tuple(str(ids[k]) for k in np.argsort(first, kind="stable"))

    def rows_of(self, robot: str) -> np.ndarray:
        """Indices (int, file order, hence time order) of the rows of one robot."""
        return np.flatnonzero(self.robot == str(robot))

    @classmethod
    def from_columns(cls, columns: Mapping[str, Any], source: str = "<columns>") -> "RssLog":
        """Build and validate a log from in-memory columns, as :func:`read_log` would.

        ``columns`` maps at least :data:`LOG_COLUMNS` to equal-length sequences (the dict
        the validation simulator returns; other keys are ignored).  NaN in ``rss_dbm``
        means no reading.  The checks are those of :func:`read_log`, and a problem is
        reported at the row it would have in the file the simulator writes (data row
        ``i``, 0-based, is row ``i + 2``).

        Examples
        --------
        >>> from localize import RssLog
        >>> columns = {"robot": ["r0", "r0"], "t": [0.0, 0.2], "x": [1.0, 1.1],
        ...            "y": [2.0, 2.0], "yaw": [0.0, 7.5], "antenna": ["omni", "omni"],
        ...            "offset": [0.0, 0.0], "rss_dbm": [-41.5, float("nan")]}
        >>> RssLog.from_columns(columns, source="run1")
        Traceback (most recent call last):
        ...
        geometry.errors.InputError: run1: row 3, column yaw: expected a finite yaw in radians within [-2π, 2π], found 7.5
        """
        src = str(source)
        for c in LOG_COLUMNS:
            if c not in columns:
                raise InputError(src, "header", f"the column {c!r} ({','.join(LOG_COLUMNS)})",
                                 "no such column")
        n = len(columns["robot"])
        for c in LOG_COLUMNS:
            if len(columns[c]) != n:
                raise InputError(src, f"column {c}", f"{n} values, like column robot",
                                 f"{len(columns[c])} values")
        text = {c: [str(v).strip() for v in columns[c]] for c in _TEXT_COLUMNS}
        nums: dict[str, np.ndarray] = {}
        unparsed: dict[str, int | None] = {}
        for c in _NUMBER_COLUMNS:
            try:
                nums[c] = np.asarray(columns[c], dtype=float).reshape(-1)
                unparsed[c] = None
            except (TypeError, ValueError):
                values, bad = _floats_slow(list(columns[c]), lambda v: float(v))
                nums[c], unparsed[c] = values, bad
        present = ~np.isnan(nums["rss_dbm"])
        lines = np.arange(2, n + 2)
        return _validated(src, lines, text, nums, unparsed, present,
                          lambda c, i: describe(columns[c][i]))


# --------------------------------------------------------------------------- parsing


def _floats_slow(values: list[Any], conv: Callable[[Any], float]) -> tuple[np.ndarray, int | None]:
    """Convert one by one; NaN where a value does not convert, and the first such index."""
    out = np.empty(len(values))
    first: int | None = None
    for i, v in enumerate(values):
        try:
            out[i] = conv(v)
        except (TypeError, ValueError, OverflowError):
            out[i] = math.nan
            if first is None:
                first = i
    return out, first


def _floats(values: list[str]) -> tuple[np.ndarray, int | None]:
    """Text to floats in one pass; on failure, locate the first bad entry."""
    try:
        return np.fromiter(map(float, values), dtype=float, count=len(values)), None
    except ValueError:
        return _floats_slow(values, float)


def _readings(values: list[str]) -> tuple[np.ndarray, int | None, np.ndarray]:
    """``rss_dbm`` text to floats: an empty (or blank) field means no reading (NaN)."""
    n = len(values)
    try:
        present = np.fromiter(map(bool, values), dtype=bool, count=n)
        if present.all():
            return np.fromiter(map(float, values), dtype=float, count=n), None, present
        out = np.full(n, math.nan)
        idx = np.flatnonzero(present)
        out[idx] = np.fromiter(map(float, [values[i] for i in idx.tolist()]), dtype=float,
                               count=idx.size)
        return out, None, present
    except ValueError:
        pass
    present = np.fromiter((bool(v.strip()) for v in values), dtype=bool, count=n)
    out = np.full(n, math.nan)
    idx = np.flatnonzero(present)
    sub, bad = _floats_slow([values[i] for i in idx.tolist()], float)
    out[idx] = sub
    return out, (int(idx[bad]) if bad is not None else None), present


def _validated(source: str, lines: np.ndarray, text: dict[str, list[str]],
               nums: dict[str, np.ndarray], unparsed: dict[str, int | None],
               rss_present: np.ndarray, raw: Callable[[str, int], str]) -> RssLog:
    """Run every check; raise for the problem in the earliest row, else build the log."""
    order = {c: k for k, c in enumerate(LOG_COLUMNS)}
    problems: list[tuple[int, int, str, str, str]] = []  # (row index, column rank, ...)

    def note(i: int | None, column: str, expected: str, found: str) -> None:
        if i is not None:
            problems.append((int(i), order[column], column, expected, found))

    for c in _TEXT_COLUMNS:
        try:
            note(text[c].index(""), c, _EXPECTED[c], "an empty field")
        except ValueError:
            pass
    for c in _NUMBER_COLUMNS:
        if unparsed[c] is not None:
            i = unparsed[c]
            found = raw(c, i)
            note(i, c, _EXPECTED[c], "an empty field" if found in ("''", "") else found)
        v = nums[c]
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(v)
            if c == "rss_dbm":
                bad &= rss_present
            if unparsed[c] is not None:
                bad[unparsed[c]] = False  # reported above, with its text
            if bad.any():
                note(int(np.argmax(bad)), c, _EXPECTED[c], raw(c, int(np.argmax(bad))))
            if c == "yaw":
                out = np.isfinite(v) & (np.abs(v) > YAW_LIMIT)
                if out.any():
                    note(int(np.argmax(out)), c, _EXPECTED[c], raw(c, int(np.argmax(out))))

    # Time must not go backwards within a robot.
    robot = np.array(text["robot"], dtype=str)
    t = nums["t"]
    if robot.size > 1:
        _, code = np.unique(robot, return_inverse=True)
        rank = np.argsort(code, kind="stable")  # each robot's rows together, in file order
        same = code[rank][1:] == code[rank][:-1]
        with np.errstate(invalid="ignore"):
            back = same & (t[rank][1:] < t[rank][:-1])
        if back.any():
            k = np.flatnonzero(back)
            j = int(np.argmin(rank[1:][k]))
            i, prev = int(rank[1:][k[j]]), int(rank[:-1][k[j]])
            note(i, "t", f"times non-decreasing for robot {text['robot'][i]!r}",
                 f"{raw('t', i)} after {raw('t', prev)} in row {int(lines[prev])}")

    if problems:
        i, _, column, expected, found = min(problems)
        raise InputError(source, f"row {int(lines[i])}, column {column}", expected, found)
    return RssLog(source=source, robot=robot, t=t, x=nums["x"], y=nums["y"], yaw=nums["yaw"],
                  antenna=np.array(text["antenna"], dtype=str), offset=nums["offset"],
                  rss=nums["rss_dbm"])


def _read_text(path: str | os.PathLike[str], source: str) -> str:
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except FileNotFoundError:
        raise InputError(source, "", "an existing RSS log file", "no such file") from None
    except IsADirectoryError:
        raise InputError(source, "", "an RSS log file", "a directory") from None
    except OSError as exc:
        raise InputError(source, "", "a readable RSS log file",
                         " ".join((exc.strerror or str(exc)).split())) from None
    return _decode(source, data)


def _decode(source: str, data: bytes) -> str:
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise InputError(source, "", _FILE_KIND,
                         f"a NUL byte (binary data) at offset {nul}, row {line}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(source, "", _FILE_KIND,
                         f"undecodable byte 0x{data[exc.start]:02x} at offset {exc.start}, "
                         f"row {line}") from None


@contextlib.contextmanager
def _no_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: the parser allocates a list per row and no
    cycles, and the collector's passes over them would otherwise take most of the time."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def read_log(path: str | os.PathLike[str]) -> RssLog:
    """Read and validate an RSS log CSV.

    Parameters
    ----------
    path
        The CSV file (see the Notes for what is accepted).

    Returns
    -------
    RssLog
        Its rows in file order; a header-only file gives a log of zero rows.

    Raises
    ------
    InputError
        One line naming the file, the row and the column (``"header"`` for header problems,
        no field for an unreadable or binary file), what was expected and what was found,
        e.g. ``run1.csv: row 7, column yaw: expected a finite yaw in radians within
        [-2π, 2π], found '7.5'``.

    Notes
    -----
    Rows are numbered as lines of the file, 1-based, the header being row 1 (for a quoted
    field that spans lines, the last line of the record).

    Accepted: UTF-8 text (a leading byte-order mark is ignored), comma separated, ``csv``
    quoting; a header naming every contract column exactly once, in any order (names
    compared after stripping surrounding blanks, case-sensitively), extra columns allowed
    and ignored (their values are not checked); blank lines anywhere (skipped);
    surrounding blanks in a field (ignored); a header and no data rows (a valid, empty
    log).  ``robot`` and ``antenna``: any non-empty text.  ``t``, ``x``, ``y``,
    ``offset``: finite numbers (Python ``float`` syntax); ``t`` in seconds,
    non-decreasing within each robot (equal times are the antennas of one pose).
    ``yaw``: a finite number in [−2π, 2π].  ``rss_dbm``: a finite number, or an empty
    field for "nothing received" (kept as NaN); the text ``nan`` or ``inf`` is an error.

    Refused, each an ``InputError`` (field ``""`` for the whole file, ``"header"`` for
    the header, else ``"row N, column C"``): a missing, unreadable or binary (NUL byte)
    file, text that is not UTF-8, malformed CSV, an empty file, a header without a
    contract column or with one twice, a row with another number of fields than the
    header, text or an empty field in a number column, NaN or ±inf in a number column
    (``rss_dbm`` included), ``yaw`` outside [−2π, 2π], an empty ``robot`` or
    ``antenna``, time going backwards within a robot.  When a file has several problems
    the one in the earliest row is reported (then the leftmost contract column).

    The fields are split by :mod:`csv` with the cyclic garbage collector paused (it would
    otherwise spend most of the time scanning the row lists), each number column is
    converted in one pass, the checks are vectorised and only the failing row is looked
    up.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from localize import read_log
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = pathlib.Path(folder) / "run1.csv"
    ...     _ = path.write_text("robot,t,x,y,yaw,antenna,offset,rss_dbm\\n"
    ...                         "r0,0.0,1.0,2.0,0.0,omni,0.0,-41.5\\n"
    ...                         "r0,0.2,1.1,2.0,0.0,omni,0.0,\\n", encoding="utf-8")
    ...     log = read_log(path)
    >>> len(log), log.robots(), log.rss.tolist()
    (2, ('r0',), [-41.5, nan])
    """
    source = str(path)
    with _no_gc():
        return _parse(source, _read_text(path, source))


def parse_log(source: str, data: bytes) -> RssLog:
    """Validate the bytes of a log as :func:`read_log` validates a file (for a reader that
    reads the file itself, such as :func:`localize.follow.watch_csv`); ``source`` names it
    in errors."""
    with _no_gc():
        return _parse(source, _decode(source, data))


def _column_index(source: str, header: list[str], header_line: int) -> dict[str, int]:
    """The position in the header of every contract column, each present exactly once."""
    where = f"header (row {header_line})"
    index: dict[str, int] = {}
    for c in LOG_COLUMNS:
        hits = [k for k, name in enumerate(header) if name == c]
        if not hits:
            raise InputError(source, "header",
                             f"the column {c!r} (a header with {','.join(LOG_COLUMNS)})",
                             f"no such column in the {where}: {describe(','.join(header))}")
        if len(hits) > 1:
            raise InputError(source, "header", f"the column {c!r} once",
                             f"it in columns {hits[0] + 1} and {hits[1] + 1} of the {where}")
        index[c] = hits[0]
    return index


def _parse(source: str, text: str) -> RssLog:
    if not text.strip():
        raise InputError(source, "header", f"a header row {','.join(LOG_COLUMNS)}",
                         "an empty file")
    reader = csv.reader(io.StringIO(text, newline=""))
    line_nums: list[int] | None = None
    try:
        if '"' in text:
            # A quoted field may span lines: number each record by its last line.
            records, line_nums = [], []
            for record in reader:
                records.append(record)
                line_nums.append(reader.line_num)
        else:
            records = list(reader)  # record k is line k + 1
    except csv.Error as exc:
        raise InputError(source, f"row {reader.line_num}", "valid CSV",
                         " ".join(str(exc).split())) from None
    lens = np.fromiter(map(len, records), dtype=np.int64, count=len(records))
    blank = np.zeros(len(records), dtype=bool)
    for k in np.flatnonzero(lens <= 1).tolist():
        blank[k] = not (records[k] and records[k][0].strip())
    keep = np.flatnonzero(~blank)  # not empty: the text is not blank
    line_no = (np.asarray(line_nums, dtype=np.int64) if line_nums is not None
               else np.arange(1, len(records) + 1, dtype=np.int64))
    h = int(keep[0])
    header = [name.strip() for name in records[h]]
    header_line = int(line_no[h])
    if keep.size == len(records) - h:  # no blank line after the header
        rows = records[h + 1:]
        lines = line_no[h + 1:]
        lens = lens[h + 1:]
    else:
        data = keep[1:]
        rows = [records[k] for k in data.tolist()]
        lines = line_no[data]
        lens = lens[data]
    del records

    index = _column_index(source, header, header_line)
    width = len(header)
    if rows:
        wrong = np.flatnonzero(lens != width)
        if wrong.size:
            i = int(wrong[0])
            k = int(lens[i])
            # A short row lacks the column at position k; a long one has a surplus one.
            col = (header[k] or f"{k + 1}") if k < width else f"{width + 1}"
            raise InputError(source, f"row {int(lines[i])}, column {col}",
                             f"{width} fields, as in the header",
                             f"{k} field{'s' if k != 1 else ''}")
        columns = list(zip(*rows))
    else:
        columns = [() for _ in range(width)]

    def strip(c: str) -> list[str]:
        return list(map(str.strip, columns[index[c]]))

    text_cols = {c: strip(c) for c in _TEXT_COLUMNS}
    nums: dict[str, np.ndarray] = {}
    unparsed: dict[str, int | None] = {}
    for c in ("t", "x", "y", "yaw", "offset"):  # float() ignores surrounding blanks
        nums[c], unparsed[c] = _floats(list(columns[index[c]]))
    nums["rss_dbm"], unparsed["rss_dbm"], present = _readings(list(columns[index["rss_dbm"]]))
    return _validated(source, lines, text_cols, nums, unparsed, present,
                      lambda c, i: describe(columns[index[c]][i].strip()))
