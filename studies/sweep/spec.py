"""What a weight sweep is: its problem, weight vectors, seeds, budgets, row type and files.

A weight sweep asks how the objective's weights w1–w4 move what a plan localizes.

Notes
-----
A sweep is a set of weight vectors (a grid, or quasi-random samples) times a set of seeds.
Each (weights, seed) pair is one task:

1. design the plan with differential evolution plus casadi refinement at the stated budget
   (or DE alone, ``refine="none"``), the DE and refinement seeded by ``seed``
   (:func:`planner.design.design`);
2. draw ``trials`` emitters with :func:`studies.trials.draw_protocol_emitters` from
   ``numpy.random.default_rng(seed)`` -- the sweep seed alone, so every weight vector meets
   the same emitters (a paired comparison) -- and localize each simulated log with the
   robust estimator (:func:`studies.trials.run_trial`), the log noise of trial ``k`` drawn
   from ``default_rng([seed, k])``.

A task's result therefore depends on its key alone, which is what lets
:func:`studies.runner.run_tasks` resume a killed sweep, or rerun a dead worker's task
elsewhere, without changing any number.

Weight vectors
    ``--grid "w1=1:5:5,w3=0.5"``: comma-separated parts ``wK=start:stop:count`` (``count``
    evenly spaced values from start to stop, both included) or ``wK=value``; each of w1..w4
    at most once; a weight not named keeps plan-routes' default (2, 1, 1, 0.25).  Weights
    must lie in [0, 10].  ``--samples N``: N points of a scrambled Halton sequence over
    [0, 5]^4 (any N works; seeded).  Every weight is rounded to :data:`KEY_DECIMALS`
    decimals, so that task keys and file headers are stable text.

Results
    ``mean_error_m`` is the mean distance from estimate to emitter over the *successful*
    trials, and None (an empty CSV field) when no trial succeeded.  ``plan_seconds`` is the
    wall time of the design step (DE, and casadi) and is the only field that differs between
    two runs of the same sweep.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from geometry import Map, Sensing
from geometry.errors import InputError, describe
from planner.plan import package_version

from ..runner import code_digest, map_fingerprint

__all__ = [
    "KEY_DECIMALS", "REFINE_METHODS", "WEIGHT_RANGE", "SAMPLE_RANGE", "MAX_WEIGHT_VECTORS", "ESTIMATOR",
    "STORE_NAME", "CSV_NAME", "CSV_COLUMNS", "REPORT_NAME", "FIGURE_NAME", "BEST_DIR",
    "Weights", "SweepSpec", "SweepRow", "round_weight",
]

#: Decimals every weight is rounded to (task keys, headers, files).
KEY_DECIMALS = 6
#: Allowed range of a grid weight.
WEIGHT_RANGE = (0.0, 10.0)
#: The box of ``--samples``: [0, 5] for every weight.
SAMPLE_RANGE = (0.0, 5.0)
#: Most weight vectors one sweep may hold (a guard against a typo such as count 10000).
MAX_WEIGHT_VECTORS = 100_000
#: Refinements a task's plan may get after DE.
REFINE_METHODS = ("casadi", "none")
#: The estimator the trials are scored with.
ESTIMATOR = "robust"
#: The results store and the table, inside ``--out``.
STORE_NAME = "tasks.jsonl"
CSV_NAME = "sweep.csv"
#: sweep.csv columns, in order.
CSV_COLUMNS = ("w1", "w2", "w3", "w4", "seed", "f", "alpha", "beta", "gamma", "delta", "tau",
               "success_rate", "mean_error_m", "plan_seconds")
#: The report, its figure and the best plan's folder, inside ``--out``.
REPORT_NAME = "sweep.md"
FIGURE_NAME = "sweep.png"
BEST_DIR = "best"

Weights = tuple[float, float, float, float]


def round_weight(v: float) -> float:
    """``v`` rounded to :data:`KEY_DECIMALS` decimals, ``-0.0`` written as ``0.0``."""
    out = round(float(v), KEY_DECIMALS)
    return 0.0 if out == 0 else out  # no "-0.0" in keys


def _check_vectors(weights: Iterable[Sequence[float]]) -> tuple[Weights, ...]:
    out: list[Weights] = []
    lo, hi = WEIGHT_RANGE
    for i, w in enumerate(weights):
        w = tuple(float(v) for v in w)
        if len(w) != 4:
            raise InputError("SweepSpec", f"weights[{i}]", "four numbers w1..w4", describe(w))
        for k, v in enumerate(w):
            if not math.isfinite(v) or v < lo or v > hi:
                raise InputError("SweepSpec", f"weights[{i}] w{k + 1}",
                                 f"a number in [{lo:g}, {hi:g}]", describe(v))
        out.append(tuple(round_weight(v) for v in w))  # type: ignore[arg-type]
    if not out:
        raise InputError("SweepSpec", "weights", "at least one weight vector", "none")
    return tuple(dict.fromkeys(out))


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep is: the problem, the weight vectors, the seeds and the budgets.

    Attributes
    ----------
    world, shapes, sensing, clearance
        The planning problem (as plan-routes takes it).
    weights
        The weight vectors, each rounded to :data:`KEY_DECIMALS` decimals (duplicates
        dropped, order kept).
    seeds
        Sweep seeds: each seeds the design and the emitters of its tasks.
    trials
        Simulated emitters per task.
    maxiter, popsize
        Differential evolution budget of each plan.
    refine
        ``"casadi"`` (plan-routes' default) or ``"none"``: DE's placement as it is.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [20, 0], [20, 20], [0, 20]])
    >>> spec = SweepSpec(world, ("sq", "tri"), Sensing.default("omni"),
    ...                  weights=((1, 1, 1, 0.25), (3, 1, 1, 0.25)), seeds=(0,), trials=2,
    ...                  maxiter=2, popsize=8)
    >>> spec.keys()
    [['sweep', 1.0, 1.0, 1.0, 0.25, 0], ['sweep', 3.0, 1.0, 1.0, 0.25, 0]]
    """

    world: Map
    shapes: tuple[str, ...]
    sensing: Sensing
    weights: tuple[Weights, ...]
    seeds: tuple[int, ...]
    trials: int
    maxiter: int
    popsize: int
    clearance: float = 0.5
    refine: str = "casadi"

    def __post_init__(self) -> None:
        if self.refine not in REFINE_METHODS:
            raise InputError("SweepSpec", "refine", " or ".join(REFINE_METHODS),
                             describe(self.refine))
        object.__setattr__(self, "weights", _check_vectors(self.weights))
        object.__setattr__(self, "shapes", tuple(self.shapes))
        seeds = tuple(self.seeds)
        if not seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0
                            for s in seeds):
            raise InputError("SweepSpec", "seeds", "one or more integer seeds >= 0",
                             describe(seeds))
        object.__setattr__(self, "seeds", tuple(dict.fromkeys(seeds)))
        for name, value, low in (("trials", self.trials, 1), ("maxiter", self.maxiter, 1),
                                 ("popsize", self.popsize, 5)):
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise InputError("SweepSpec", name, f"an integer >= {low}", describe(value))

    def keys(self) -> list[list[Any]]:
        """Task keys ``["sweep", w1, w2, w3, w4, seed]``, weights outer, seeds inner."""
        return [["sweep", *w, s] for w in self.weights for s in self.seeds]

    def header(self) -> dict[str, Any]:
        """The results store's header: everything a task's result depends on."""
        s = self.sensing
        return {
            "kind": "sweep",
            "version": package_version(),
            "code": code_digest(),
            "map_sha256": map_fingerprint(self.world),
            "shapes": list(self.shapes),
            "antenna": s.antenna,
            "sensing": {"gain_dbi": s.gain_dbi, "range_m": s.range_m,
                        "threshold_dbm": s.threshold_dbm, "theta_min": s.theta_min},
            "clearance": self.clearance,
            "weights": [list(w) for w in self.weights],
            "seeds": list(self.seeds),
            "trials": self.trials,
            "estimator": ESTIMATOR,
            "method": "de+casadi" if self.refine == "casadi" else "de",
            "maxiter": self.maxiter,
            "popsize": self.popsize,
        }


@dataclass(frozen=True)
class SweepRow:
    """One finished task, as sweep.csv and sweep.md show it."""

    weights: Weights
    seed: int
    f: float
    alpha: float
    beta: float
    gamma: float
    delta: float
    eta: float
    tau: float
    success_rate: float
    successes: int
    trials: int
    mean_error_m: float | None
    plan_seconds: float
    plan_yaml: str

    @classmethod
    def from_record(cls, key: Sequence[Any], value: dict[str, Any]) -> "SweepRow":
        """A row from a stored (key, result) pair."""
        err = value.get("mean_error_m")
        return cls(tuple(float(w) for w in key[1:5]), int(key[5]),  # type: ignore[arg-type]
                   *(float(value[n]) for n in ("f", "alpha", "beta", "gamma", "delta",
                                                "eta", "tau", "success_rate")),
                   int(value["successes"]), int(value["trials"]),
                   None if err is None or not math.isfinite(float(err)) else float(err),
                   float(value["plan_seconds"]), str(value["plan_yaml"]))
