"""The weight vectors of a sweep: a ``--grid`` text, or quasi-random samples.

Errors name ``parse_grid`` with the part of the text at fault as their field (the
command shows them under ``--grid``), and ``sample_weights``' keyword ``n``.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence

import numpy as np

from geometry.errors import InputError, describe
from planner.design import DEFAULT_WEIGHTS

from .spec import MAX_WEIGHT_VECTORS, SAMPLE_RANGE, WEIGHT_RANGE, Weights, round_weight

__all__ = ["parse_grid", "sample_weights"]

_NAMES = ("w1", "w2", "w3", "w4")
_PART = re.compile(r"^(w[1-4])=(.*)$")


def _grid_value(text: str, field: str, what: str) -> float:
    lo, hi = WEIGHT_RANGE
    try:
        v = float(text)
    except ValueError:
        raise InputError("parse_grid", field, f"{what} to be a weight in [{lo:g}, {hi:g}]",
                         describe(text)) from None
    if not math.isfinite(v) or v < lo or v > hi:
        raise InputError("parse_grid", field, f"{what} to be a weight in [{lo:g}, {hi:g}]",
                         describe(text))
    return v


def _grid_axis(spec: str, field: str) -> list[float]:
    pieces = spec.split(":")
    if len(pieces) == 1:
        return [round_weight(_grid_value(pieces[0].strip(), field, "the value"))]
    if len(pieces) != 3:
        raise InputError("parse_grid", field, "start:stop:count or a single value",
                         describe(spec))
    start = _grid_value(pieces[0].strip(), field, "start")
    stop = _grid_value(pieces[1].strip(), field, "stop")
    try:
        count = int(pieces[2].strip(), 10)
    except ValueError:
        raise InputError("parse_grid", field, "count to be an integer >= 1",
                         describe(pieces[2].strip())) from None
    if count < 1 or count > MAX_WEIGHT_VECTORS:
        raise InputError("parse_grid", field,
                         f"count to be an integer in [1, {MAX_WEIGHT_VECTORS}]",
                         describe(pieces[2].strip()))
    if count == 1 and start != stop:
        raise InputError("parse_grid", field, "count >= 2 for a range (or start == stop)",
                         describe(spec))
    values = np.linspace(start, stop, count)
    # Rounding may merge neighbours of a very fine range: keep each key once.
    return list(dict.fromkeys(round_weight(v) for v in values))


def parse_grid(text: str, *, defaults: Sequence[float] = DEFAULT_WEIGHTS) -> list[Weights]:
    """The weight vectors of a ``--grid`` text.

    Parameters
    ----------
    text
        Comma-separated parts ``wK=start:stop:count`` or ``wK=value`` (K in 1..4, each at
        most once; spaces allowed).
    defaults
        The value of each weight the text does not name (plan-routes' 2, 1, 1, 0.25).

    Returns
    -------
    list of (w1, w2, w3, w4)
        The Cartesian product of the four axes, w1 varying slowest, each weight rounded to
        :data:`~studies.sweep.spec.KEY_DECIMALS` decimals.

    Raises
    ------
    InputError
        Naming ``parse_grid``, the part, what was expected and what was found.

    Examples
    --------
    >>> parse_grid("w1=1:3:3, w4=0.5")
    [(1.0, 1.0, 1.0, 0.5), (2.0, 1.0, 1.0, 0.5), (3.0, 1.0, 1.0, 0.5)]
    >>> parse_grid("w5=1")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: parse_grid: part 1 ('w5=1'): expected wK=start:stop:count ...
    """
    if not isinstance(text, str) or not text.strip():
        raise InputError("parse_grid", "", "comma-separated parts wK=start:stop:count or "
                         "wK=value, K in 1..4", describe(text))
    axes: dict[str, list[float]] = {}
    for k, raw in enumerate(text.split(","), start=1):
        part = "".join(raw.split())
        field = f"part {k} ({describe(raw.strip(), 30)})"
        match = _PART.match(part)
        if match is None:
            raise InputError("parse_grid", field, "wK=start:stop:count or wK=value with K in 1..4",
                             describe(raw.strip()))
        name, spec = match.groups()
        if name in axes:
            raise InputError("parse_grid", field, "each of w1..w4 at most once",
                             f"{name} a second time")
        axes[name] = _grid_axis(spec, field)
    lists = [axes.get(n, [round_weight(d)]) for n, d in zip(_NAMES, defaults)]
    size = math.prod(len(v) for v in lists)
    if size > MAX_WEIGHT_VECTORS:
        raise InputError("parse_grid", "", f"at most {MAX_WEIGHT_VECTORS} weight vectors",
                         f"{size}")
    return [tuple(w) for w in itertools.product(*lists)]  # type: ignore[misc]


def sample_weights(n: int, *, seed: int = 0) -> list[Weights]:
    """``n`` quasi-random weight vectors over [0, 5]^4: a scrambled Halton sequence.

    Halton, unlike Sobol, is balanced for any ``n`` (no power-of-two warning); scrambling
    with ``seed`` makes the set reproducible and free of the plain sequence's
    correlations between dimensions.

    Raises
    ------
    InputError
        ``n`` is not an integer in [1, :data:`~studies.sweep.spec.MAX_WEIGHT_VECTORS`].

    Examples
    --------
    >>> vectors = sample_weights(3, seed=0)
    >>> len(vectors), all(0.0 <= w <= 5.0 for v in vectors for w in v)
    (3, True)
    """
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_WEIGHT_VECTORS:
        raise InputError("sample_weights", "n", f"an integer in [1, {MAX_WEIGHT_VECTORS}]",
                         describe(n))
    # scipy.stats takes about a second to import; only sampled sweeps need it.
    from scipy.stats import qmc  # noqa: PLC0415

    try:
        sampler = qmc.Halton(d=4, scramble=True, rng=seed)
    except TypeError:  # scipy < 1.15 names it seed
        sampler = qmc.Halton(d=4, scramble=True, seed=seed)
    lo, hi = SAMPLE_RANGE
    points = qmc.scale(sampler.random(n), [lo] * 4, [hi] * 4)
    vectors = (tuple(round_weight(v) for v in p) for p in points)
    return list(dict.fromkeys(vectors))  # type: ignore[arg-type]
