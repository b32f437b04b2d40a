"""What a tune study is: its problem, search space, sampler, budgets, row type and files.

A tune study searches the objective's weights w1–w4 with Optuna instead of a grid.

Notes
-----
Each Optuna trial is one *task*: a weight vector ``w`` drawn by the sampler from the
search space [0, 10]^4, evaluated exactly as ``run-study sweep`` evaluates it -- the
sweep's task (:class:`studies.sweep.SweepTask`) for each seed 0..K-1, that is DE (+ casadi)
seeded by the seed, then ``trials`` protocol emitters localized with the robust estimator.
The trial's value is the sweep's ranking of one weight vector
(:func:`studies.sweep.summary_rank`) as a number to minimize
(:func:`studies.sweep.summary_score`), so a tuned vector and a swept one compare directly.

A task's result depends on its weights and seeds alone; the sampler is what makes one
study differ from another.  It is seeded per trial, from ``(seed, trial number)``, so
that one process with the same seed draws the same weights (the history the sampler
sees being the same), and two processes on one storage never draw the same random
numbers (trial numbers are unique in a study).

Weights are rounded to :data:`studies.sweep.KEY_DECIMALS` decimals before they are
planned with, as the sweep rounds its task keys.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from geometry.errors import InputError, describe

from ..sweep import KEY_DECIMALS, SweepSpec, Weights, round_weight

__all__ = [
    "PARAMS", "SEARCH_RANGE", "SAMPLERS", "STUDY_NAME", "DB_NAME", "CSV_NAME", "CSV_COLUMNS",
    "REPORT_NAME", "FIGURE_NAMES", "BEST_DIR", "MAX_BUDGET", "TuneSpec", "TuneRow",
]

#: Optuna parameter names, in weight order.
PARAMS = ("w1", "w2", "w3", "w4")
#: The search space of every weight (the sweep's grid range).
SEARCH_RANGE = (0.0, 10.0)
#: Samplers ``--sampler`` accepts.
SAMPLERS = ("tpe", "cmaes")
#: The Optuna study's name inside its storage.
STUDY_NAME = "tune"
#: The default storage, an SQLite file inside ``--out``.
DB_NAME = "tune.db"
#: All trials, the report and its figures, inside ``--out``.
CSV_NAME = "trials.csv"
CSV_COLUMNS = ("number", "state", "w1", "w2", "w3", "w4", "value", "success_rate",
               "mean_error_m", "tau", "infeasible", "f", "plan_seconds", "note")
REPORT_NAME = "tune.md"
FIGURE_NAMES = ("history.png", "importances.png", "slices.png")
BEST_DIR = "best"
#: Most tasks one study may end with (a guard against a typo).
MAX_BUDGET = 100_000


@dataclass(frozen=True)
class TuneSpec:
    """What a tune study is: the problem and budgets of its tasks, and its sampler.

    Attributes
    ----------
    problem
        The sweep the tasks come from: its world, shapes, sensing, clearance, seeds,
        trials, maxiter and popsize (its weight vectors are not used).
    sampler
        ``"tpe"`` (multivariate TPE) or ``"cmaes"`` (CMA-ES; needs the ``cmaes`` package).
    seed
        The sampler's seed.

    Examples
    --------
    >>> from geometry import Sensing, map_from_polygons
    >>> world = map_from_polygons([[0, 0], [20, 0], [20, 20], [0, 20]])
    >>> problem = SweepSpec(world, ("sq", "tri"), Sensing.default("omni"),
    ...                     weights=((2, 1, 1, 0.25),), seeds=(0,), trials=2, maxiter=2,
    ...                     popsize=8)
    >>> spec = TuneSpec(problem, "tpe", seed=0)
    >>> spec.task_spec((1.23456789, 0, 10, 2)).keys()
    [['sweep', 1.234568, 0.0, 10.0, 2.0, 0]]
    """

    problem: SweepSpec
    sampler: str = "tpe"
    seed: int = 0

    def __post_init__(self) -> None:
        if self.sampler not in SAMPLERS:
            raise InputError("TuneSpec", "sampler", " or ".join(SAMPLERS),
                             describe(self.sampler))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError("TuneSpec", "seed", "an integer >= 0", describe(self.seed))

    @property
    def trials_per_vector(self) -> int:
        """Emitters behind one trial's success rate (trials per task × seeds)."""
        return self.problem.trials * len(self.problem.seeds)

    def task_spec(self, weights: Weights) -> SweepSpec:
        """The one-vector sweep whose tasks evaluate ``weights`` (rounded)."""
        p = self.problem
        return SweepSpec(world=p.world, shapes=p.shapes, sensing=p.sensing,
                         weights=(tuple(round_weight(w) for w in weights),),
                         seeds=p.seeds, trials=p.trials, maxiter=p.maxiter,
                         popsize=p.popsize, clearance=p.clearance, refine=p.refine)

    def header(self) -> dict[str, Any]:
        """What the study's results depend on, stored in the Optuna study's user attrs."""
        head = self.problem.header()
        del head["weights"]
        return {**head, "kind": "tune", "sampler": self.sampler, "seed": self.seed,
                "space": {n: list(SEARCH_RANGE) for n in PARAMS},
                "key_decimals": KEY_DECIMALS}


@dataclass(frozen=True)
class TuneRow:
    """One trial of the study, as trials.csv and tune.md show it.

    ``value`` and the outcome fields are None for a trial that did not finish (its
    ``state`` is ``FAIL``, ``RUNNING`` or ``WAITING``); ``note`` says why it failed
    (``stale``: its process died; ``over budget``; an error).
    """

    number: int
    state: str
    weights: Weights | None
    value: float | None
    success_rate: float | None
    mean_error_m: float | None
    tau: float | None
    infeasible: int | None
    f: float | None
    plan_seconds: float | None
    note: str

    @property
    def done(self) -> bool:
        """Whether the trial finished (has a value)."""
        return self.state == "COMPLETE" and self.value is not None

    @classmethod
    def from_trial(cls, number: int, state: str, params: Mapping[str, float],
                   value: float | None, attrs: Mapping[str, Any]) -> "TuneRow":
        """A row from an Optuna trial's number, state name, params, value and user attrs
        (its outcome is the attr ``result``)."""
        weights = (tuple(round_weight(params[n]) for n in PARAMS)
                   if all(n in params for n in PARAMS) else None)
        result = attrs.get("result") or {}

        def num(name: str) -> float | None:
            v = result.get(name)
            return None if v is None else float(v)

        infeasible = result.get("infeasible")
        return cls(number, state, weights, value, num("success_rate"), num("mean_error_m"),
                   num("tau"), None if infeasible is None else int(infeasible), num("f"),
                   num("plan_seconds"), str(attrs.get("note", "")))
