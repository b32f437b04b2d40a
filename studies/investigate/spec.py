"""What an investigation study is: its starting plan, conditions, budgets, seeds and files.

The study is a Monte Carlo of the closed loop of issue 14: a swarm patrols, hears an
emitter, localizes it, re-plans its patrols around the estimate
(:func:`planner.investigate.design_investigation`), patrols again and fuses both logs.

Notes
-----
Trial ``j`` is one task (key ``["investigate", j]``); every random draw of it comes from a
stream named by ``(seed, j)`` alone, so a trial's result does not depend on the number of
trials, the number of workers or the order the tasks run in:

- the emitter: :func:`studies.trials.draw_protocol_emitters` (position uniform in the free
  map, Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz) from ``default_rng([seed, j, 0])``;
- the first log's noise: ``default_rng([seed, j, 1])``;
- the investigation's search seed: the first 32-bit word of ``SeedSequence([seed, j, 2])``;
- the second log's noise: ``default_rng([seed, j, 3])`` (independent of the first).

``plan_seconds`` (the wall time of the investigation's design) is the only result that
differs between two runs of the same study.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from geometry import Map
from geometry.errors import InputError, describe
from geometry.planfile import PlanFile
from planner.design import REFINEMENTS
from planner.plan import package_version

from ..runner import code_digest, map_fingerprint
from ..sim import SimOptions

__all__ = [
    "CSV_COLUMNS", "FIGURE_NAME", "HARD", "NEAR_M", "PASSES", "REPORT_NAME", "RESULTS_NAME",
    "STORE_NAME", "InvestigateStudy", "conditions_name", "plan_fingerprint", "trial_streams",
]

#: The results store, the table, the report and the figure, inside ``--out``.
STORE_NAME = "tasks.jsonl"
RESULTS_NAME = "results.csv"
REPORT_NAME = "investigate.md"
FIGURE_NAME = "loops.png"

#: "Within 2 m", the distance a user cares about.
NEAR_M = 2.0

#: The issue's hard conditions (``--hard``): shadowing 1.5 dB over 5 m, 20 % dropouts,
#: 5 cm and 1° pose noise, −85 dBm, as ``benchmarks/bench_partial.py`` is run for them.
HARD = {"shadowing_db": 1.5, "dropout": 0.2, "pose_noise_m": 0.05,
        "heading_noise_rad": math.radians(1.0), "sensitivity_dbm": -85.0}

#: The three estimates of a trial: the first log alone, the second log alone, both fused.
PASSES = ("first", "second", "fused")

#: Per pass, the columns of results.csv (prefixed ``first_``, ``second_``, ``fused_``).
_PASS_COLUMNS = ("success", "x", "y", "error_m", "region_area_m2", "region_holds",
                 "ellipse_holds", "lines_used")
#: results.csv columns, in order.
CSV_COLUMNS = ("trial", "emitter_x", "emitter_y", "pt_dbm", "freq_hz", "investigated",
               *(f"{p}_{c}" for p in PASSES for c in _PASS_COLUMNS),
               "plan_f", "plan_seconds")


def conditions_name(options: SimOptions) -> str:
    """``"protocol"`` (the simulator's defaults), ``"hard"`` (:data:`HARD`) or ``"custom"``.

    Examples
    --------
    >>> conditions_name(SimOptions()), conditions_name(SimOptions(**HARD))
    ('protocol', 'hard')
    >>> conditions_name(SimOptions(dropout=0.1))
    'custom'
    """
    if options == SimOptions():
        return "protocol"
    if options == SimOptions(**HARD):
        return "hard"
    return "custom"


def plan_fingerprint(plan: PlanFile) -> str:
    """sha256 (hex) of what the simulator reads of a starting plan: robots, patrols,
    antenna offsets and sensing (not its file name)."""
    s = plan.sensing
    data = {
        "robots": list(plan.robot_ids),
        "patrols": [[p.shape, *np.round(np.asarray(p.waypoints, float), 6).ravel().tolist()]
                    for p in plan.patrols],
        "offsets": [[round(float(v), 9) for v in o] for o in plan.antenna_offsets],
        "sensing": [s.antenna, s.gain_dbi, s.range_m, s.threshold_dbm, s.theta_min],
    }
    text = json.dumps(data, separators=(",", ":"))
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def trial_streams(seed: int, j: int) -> tuple[np.random.Generator, np.random.Generator, int,
                                              np.random.Generator]:
    """Trial ``j``'s random streams: (emitter, first log, investigation seed, second log).

    Examples
    --------
    >>> a = trial_streams(0, 3)
    >>> b = trial_streams(0, 3)
    >>> a[2] == b[2] and a[0].random() == b[0].random()
    True
    """
    design_seed = int(np.random.SeedSequence([seed, j, 2]).generate_state(1)[0])
    return (np.random.default_rng([seed, j, 0]), np.random.default_rng([seed, j, 1]),
            design_seed, np.random.default_rng([seed, j, 3]))


def _positive_int(name: str, value: Any, low: int, optional: bool = False) -> None:
    if optional and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError("InvestigateStudy", name, f"an integer >= {low}", describe(value))


@dataclass(frozen=True)
class InvestigateStudy:
    """One investigation study: the starting plan, the map, the trials and the budgets.

    Attributes
    ----------
    plan
        The starting plan (version 1: one placement), whose swarm patrols first.  Its
        shapes and antenna are the investigation's swarm.
    world
        The map the emitters are drawn in, the logs localized on and the investigation
        planned on (the plan's map unless ``--map`` gives another).
    trials
        Emitters (one loop each).
    seed
        Study seed (see the module notes for the streams of a trial).
    conditions
        The simulator's options of both patrols.
    maxiter, popsize, refine
        The investigation's search budget (:class:`planner.design.DesignOptions`); None:
        the planner's default.
    clearance
        Robot clearance from walls, metres (plan-routes' default).
    plan_name, map_name
        How the report names the starting plan and the map (their paths as given;
        ``map_name`` None: the plan's map).

    Examples
    --------
    >>> from pathlib import Path
    >>> from geometry.planfile import load_plan
    >>> root = Path(__file__).resolve().parents[2]  # the source tree
    >>> plan = load_plan(root / "benchmarks" / "plans" / "partial_omni_a.yaml")
    >>> study = InvestigateStudy(plan, plan.world, trials=2, seed=0)
    >>> study.keys(), study.shapes
    ([['investigate', 0], ['investigate', 1]], ('tri', 'tri', 'sq', 'hex'))
    """

    plan: PlanFile
    world: Map
    trials: int
    seed: int = 0
    conditions: SimOptions = field(default_factory=SimOptions)
    maxiter: int | None = None
    popsize: int | None = None
    refine: str = "casadi"
    clearance: float = 0.5
    plan_name: str = ""
    map_name: str | None = None

    def __post_init__(self) -> None:
        if self.plan.version != 1:
            raise InputError("InvestigateStudy", "plan", "a version 1 plan (one placement of "
                             "the swarm)", f"a version {self.plan.version} schedule")
        _positive_int("trials", self.trials, 1)
        _positive_int("seed", self.seed, 0)
        _positive_int("maxiter", self.maxiter, 1, optional=True)
        _positive_int("popsize", self.popsize, 5, optional=True)
        if self.refine not in REFINEMENTS:
            raise InputError("InvestigateStudy", "refine", " or ".join(REFINEMENTS),
                             describe(self.refine))

    @property
    def shapes(self) -> tuple[str, ...]:
        """The swarm's patrol shapes, in the starting plan's robot order."""
        return tuple(p.shape for p in self.plan.patrols)

    def keys(self) -> list[list[Any]]:
        """Task keys ``["investigate", j]``, ``j`` = 0 .. trials - 1."""
        return [["investigate", j] for j in range(self.trials)]

    def design_options(self) -> dict[str, Any]:
        """The keywords of :class:`planner.design.DesignOptions` the study sets (all but
        the seed, which is the trial's)."""
        out: dict[str, Any] = {"refine": self.refine, "workers": 1}
        if self.maxiter is not None:
            out["maxiter"] = self.maxiter
        if self.popsize is not None:
            out["popsize"] = self.popsize
        return out

    def header(self) -> dict[str, Any]:
        """The results store's header: everything a trial's result depends on."""
        return {
            "kind": "investigate",
            "version": package_version(),
            "code": code_digest(),
            "map_sha256": map_fingerprint(self.world),
            "plan_sha256": plan_fingerprint(self.plan),
            "trials": self.trials,
            "seed": self.seed,
            "conditions": asdict(self.conditions),
            "estimator": "robust",
            "design": {**self.design_options(), "clearance": self.clearance,
                       "maxiter": self.maxiter, "popsize": self.popsize},
        }
