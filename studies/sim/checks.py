"""The simulator's check of a numeric option: a finite float within bounds."""

from __future__ import annotations

import math

from geometry.errors import InputError, describe

__all__ = ["finite_number"]


def finite_number(owner: str, name: str, value: float, *, low: float | None = None,
                  strict: bool = False, high: float | None = None) -> float:
    """``value`` as a float, if it converts to one that is finite, not a bool, and within
    the bounds: ``> low`` (``strict``) or ``>= low``, and ``< high``.

    Raises
    ------
    InputError
        Naming ``owner`` (the class or function) and ``name`` (its keyword), the bounds in
        words, and the value found.

    Examples
    --------
    >>> finite_number("SimOptions", "dropout", 0.25, low=0.0, high=1.0)
    0.25
    >>> finite_number("SimOptions", "dropout", 1.0, low=0.0, high=1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: SimOptions: dropout: expected a finite number >= 0 and < 1, ...
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(owner, name, "a finite number", describe(value)) from None
    words = "a finite number"
    if low is not None:
        words += f" {'>' if strict else '>='} {low:g}"
    if high is not None:
        words += f" and < {high:g}"
    bad = not math.isfinite(v)
    if low is not None and not bad:
        bad = v <= low if strict else v < low
    if high is not None and not bad:
        bad = v >= high
    if bad or isinstance(value, bool):
        raise InputError(owner, name, words, describe(value))
    return v
