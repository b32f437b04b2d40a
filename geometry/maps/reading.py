"""What every map reader shares: a file's text or YAML mapping, and one-line errors.

Each reader raises one :class:`~geometry.errors.MapError` (or the ``cls`` it is given)
whose message names the file, the field, what was expected and what was found, all on
one line whatever the file or a parser put into them.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import yaml

from ..errors import InputError, MapError, describe

__all__ = ["PathLike", "join_field", "one_line_error", "read_text", "read_yaml_mapping"]

PathLike = str | os.PathLike[str]


def one_line_error(source: Any, field: str, expected: str, found: str,
                   cls: type[InputError] = MapError) -> InputError:
    """A ``cls`` error with each part squeezed onto one line."""
    # Messages must stay on one line whatever a parser or a file put into them.
    def one(text: Any) -> str:
        return " ".join(str(text).split())

    return cls(one(source), one(field), one(expected), one(found))


def _format_loc(loc: Sequence[Any]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def join_field(prefix: str, loc: Sequence[Any]) -> str:
    """The field name of location ``loc`` (keys and list indices) under ``prefix``:
    ``join_field("map", ("boundary", 3))`` is ``"map.boundary[3]"``."""
    tail = _format_loc(loc)
    if not prefix:
        return tail
    if not tail:
        return prefix
    return prefix + tail if tail.startswith("[") else f"{prefix}.{tail}"


def read_text(path: PathLike, kind: str = "map", cls: type[InputError] = MapError) -> str:
    """The whole text of a ``kind`` file, or one-line errors for every way reading fails."""
    source = str(path)
    try:
        with open(path, encoding="utf-8-sig") as handle:
            return handle.read()
    except FileNotFoundError:
        raise one_line_error(source, "", f"an existing {kind} file", "no such file", cls) from None
    except IsADirectoryError:
        raise one_line_error(source, "", f"a {kind} file", "a directory", cls) from None
    except UnicodeDecodeError as exc:
        raise one_line_error(source, "", "a UTF-8 text file",
                             f"undecodable byte 0x{exc.object[exc.start]:02x} at offset {exc.start}",
                             cls) from None
    except OSError as exc:
        raise one_line_error(source, "", f"a readable {kind} file", exc.strerror or str(exc),
                             cls) from None


def read_yaml_mapping(path: PathLike, kind: str = "map",
                      top: str = "a YAML mapping describing a map",
                      cls: type[InputError] = MapError) -> dict[str, Any]:
    """A YAML file's top-level mapping, read with the safe loader only."""
    source = str(path)
    text = read_text(path, kind, cls)
    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise one_line_error(source, where, "valid YAML",
                             exc.problem or exc.context or "a syntax error", cls) from None
    except yaml.YAMLError as exc:
        raise one_line_error(source, "", "valid YAML", str(exc), cls) from None
    if data is None:
        raise one_line_error(source, "", top, "an empty file", cls)
    if not isinstance(data, dict):
        raise one_line_error(source, "", f"{top} (key: value lines) at the top level"
                             if kind == "map" else top,
                             f"a {type(data).__name__}: {describe(data)}", cls)
    return data
