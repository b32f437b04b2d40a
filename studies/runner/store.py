"""An append-only store of finished study tasks, so that a killed study resumes.

Notes
-----
A study (``run-study paper`` or ``sweep``) is a set of independent tasks, each named by a
key (a JSON-able tuple such as ``["trial", "omni_tri_tri_tri_tri", "de", 17]``).  Each task's
result is appended to one JSON Lines file the moment it finishes, flushed and fsynced, so
a study killed at any instant loses at most the tasks that were still running.  The file's
first line is a header that fixes the study (its kind, protocol and seed): a store opened
with another header is refused, so that results of two different studies never mix.

A kill can leave a half-written last line; it is dropped (and cut off the file) on open.
A damaged line anywhere else is an error: the file is not this module's to repair.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from geometry import Map
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe

__all__ = ["ResultStore", "code_digest", "first_difference", "map_fingerprint", "task_key"]

#: The toolkit's packages whose code a study's results depend on.
_PACKAGES = ("geometry", "objectives", "planner", "localize", "studies")


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 (hex, first 16 digits) of the toolkit's Python sources.

    Studies put it in their store header, so that a study resumed after the code changed
    is refused instead of mixing results of two versions of the code (the package
    version alone does not change between commits)."""
    h = hashlib.sha256()
    for name in _PACKAGES:
        root = Path(importlib.import_module(name).__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(f"{name}/{f.relative_to(root).as_posix()}\0".encode())
            h.update(f.read_bytes())
            h.update(b"\0")
    return h.hexdigest()[:16]


def map_fingerprint(world: Map) -> str:
    """sha256 (hex) of a map's boundary and obstacle coordinates, for store headers (not
    its file name or geo origin, which do not change results)."""
    d = world.to_dict()
    text = json.dumps({"boundary": d["boundary"], "obstacles": d["obstacles"]},
                      separators=(",", ":"))
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def task_key(key: Any) -> str:
    """The canonical text of a task key (compact JSON, keys sorted).

    Examples
    --------
    >>> task_key(["trial", "omni_tri_tri_tri_tri", "de", 17])
    '["trial","omni_tri_tri_tri_tri","de",17]'
    """
    return json.dumps(key, sort_keys=True, separators=(",", ":"))


def first_difference(want: Mapping[str, Any], have: Any) -> str:
    """The first field (by name) where a found header ``have`` differs from ``want``."""
    if not isinstance(have, Mapping):
        return f"a header {describe(have)}"
    for name in sorted(set(want) | set(have)):
        if want.get(name) != have.get(name):
            return f"{name} = {describe(have.get(name))} (this run: {describe(want.get(name))})"
    return "the same header"


class ResultStore:
    """Finished tasks of one study, in a JSON Lines file.

    Parameters
    ----------
    path
        The store file; created (with ``header`` as its first line) when missing.
    header
        What identifies the study; JSON-able.  An existing file must carry the same one.
    source
        How error messages name the store; a command maps it to the option that gave the
        folder (``--out``), keeping the file name the message gives as its field.

    Raises
    ------
    InputError
        The file holds another study's results, is damaged, or cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> folder = tempfile.TemporaryDirectory()
    >>> store = ResultStore(Path(folder.name) / "tasks.jsonl", {"kind": "example", "seed": 0})
    >>> store.append(["task", 1], {"x": 1.5}), store.append(["task", 1], {"x": 9.0})
    (True, False)
    >>> ResultStore(store.path, {"kind": "example", "seed": 0}).get(["task", 1])
    {'x': 1.5}
    >>> ResultStore(store.path, {"kind": "example", "seed": 1})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: ResultStore: tasks.jsonl: ... found seed = 0 (this run: 1)
    >>> folder.cleanup()
    """

    def __init__(self, path: str | Path, header: Mapping[str, Any], *,
                 source: str = "ResultStore") -> None:
        self.path = Path(path)
        self.header = json.loads(json.dumps(dict(header)))
        self._source = source
        self._values: dict[str, Any] = {}
        self._keys: dict[str, Any] = {}
        if self.path.exists():
            self._load()
        else:
            try:
                atomic_write_text(self.path, json.dumps(self.header, sort_keys=True) + "\n")
            except OSError as exc:
                raise InputError(source, "", f"a folder where {self.path.name} can be written",
                                 exc.strerror or type(exc).__name__) from None

    def _load(self) -> None:
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            raise InputError(self._source, self.path.name, "a readable results store",
                             exc.strerror or type(exc).__name__) from None
        lines = data.split(b"\n")
        # Everything after the last newline is a line a kill cut short.
        complete, tail = lines[:-1], lines[-1]
        if not complete:
            raise InputError(self._source, self.path.name, "a results store with a header line",
                             "an empty or cut-short file")
        try:
            have = json.loads(complete[0])
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise InputError(self._source, self.path.name,
                             "a results store written by run-study (JSON header line)",
                             describe(complete[0][:40])) from None
        if have != self.header:
            raise InputError(self._source, self.path.name,
                             "results of the same study (same protocol, options and seed)",
                             first_difference(self.header, have))
        for number, raw in enumerate(complete[1:], start=2):
            try:
                record = json.loads(raw)
                key, value = record["key"], record["value"]
            except (UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError):
                raise InputError(self._source, f"{self.path.name} line {number}",
                                 "a task record {key, value}", describe(raw[:40])) from None
            text = task_key(key)
            self._keys[text] = key
            self._values[text] = value
        if tail:
            with open(self.path, "r+b") as fh:
                fh.truncate(len(data) - len(tail))
                fh.flush()
                os.fsync(fh.fileno())

    def __contains__(self, key: Any) -> bool:
        return task_key(key) in self._values

    def __len__(self) -> int:
        return len(self._values)

    def get(self, key: Any, default: Any = None) -> Any:
        """The stored result of ``key``, or ``default``."""
        return self._values.get(task_key(key), default)

    def items(self) -> Iterator[tuple[Any, Any]]:
        """(key, result) pairs in the order they were stored."""
        for text, value in self._values.items():
            yield self._keys[text], value

    def append(self, key: Any, value: Any) -> bool:
        """Store one finished task durably; False (nothing written) if it is already in."""
        text = task_key(key)
        if text in self._values:
            return False
        line = json.dumps({"key": key, "value": value}, sort_keys=True,
                          separators=(",", ":"), allow_nan=True) + "\n"
        with open(self.path, "ab") as fh:
            fh.write(line.encode("utf-8"))
            fh.flush()
            os.fsync(fh.fileno())
        self._keys[text] = json.loads(json.dumps(key))
        self._values[text] = json.loads(line)["value"]
        return True
