"""The toolkit's exception types, and the one check of a real-number field.

Every error a user can cause by a bad file or argument is a subclass of
:class:`InputError` (itself a :class:`ValueError`).  Its message is one line
that names the source (file or argument), the field, what was expected and
what was found, so the commands can print it as it is.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

__all__ = [
    "InputError",
    "MapError",
    "ShapeError",
    "SensingError",
    "describe",
    "real_number",
]


class InputError(ValueError):
    """Bad input: a file or argument that does not meet its contract.

    Parameters
    ----------
    source
        Where the problem is: a file path, or the class or function whose keyword
        is wrong (``"DesignOptions"``); a command maps keywords to its flags
        (:func:`geometry.commandline.cli_errors`).
    field
        The field or keyword inside it (``"boundary[3]"``, ``"refine"``), or
        ``""`` when the whole source is at fault.
    expected
        What was expected, in words.
    found
        What was found instead, in words (use :func:`describe` for values).
    """

    def __init__(self, source: str, field: str, expected: str, found: str) -> None:
        self.source = str(source)
        self.field = field
        self.expected = expected
        self.found = found
        where = f"{self.source}: {field}" if field else self.source
        super().__init__(f"{where}: expected {expected}, found {found}")


class MapError(InputError):
    """A map file (native YAML, ROS map_server or GeoJSON) is not usable."""


class ShapeError(InputError):
    """A patrol shape name or parameter is not usable."""


class SensingError(InputError):
    """A sensing parameter (range, gain, threshold, frequency) is not usable."""


def describe(value: Any, limit: int = 60) -> str:
    """Short, one-line rendering of a found value for an error message."""
    text = repr(value)
    text = " ".join(text.split())
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text


def real_number(source: str, field: str, value: Any, *, low: float | None = None,
                strict: bool = False, high: float | None = None, allow_inf: bool = False,
                shown: Any = None) -> float:
    """``value`` as a float, if it is a real number (Python's or numpy's, not a bool nor a
    string) within the bounds: ``> low`` (``strict``) or ``>= low``, ``< high``, finite
    unless ``allow_inf``.

    Raises
    ------
    InputError
        Naming ``source`` and ``field``, the bounds in words, and ``shown`` (default:
        ``value``) as found.
    """
    words = "a number" if allow_inf else "a finite number"
    if low is not None:
        words += f" {'>' if strict else '>='} {low:g}"
    if high is not None:
        words += f" and < {high:g}"
    if allow_inf:
        words += " (inf allowed)"
    # numpy's bool_ is not a numbers.Real, Python's bool is.
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    v = float(value) if ok else math.nan
    ok = ok and not math.isnan(v) and (allow_inf or math.isfinite(v))
    if ok and low is not None:
        ok = v > low if strict else v >= low
    if ok and high is not None:
        ok = v < high
    if not ok:
        raise InputError(source, field, words, describe(value if shown is None else shown))
    return v
