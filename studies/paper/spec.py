"""What the paper study is: scenarios, settings, row type, file names, the paper's numbers.

They are as ``docs/protocol.md`` fixes them.  The study's tasks (:mod:`studies.paper.tasks`),
its run (:mod:`studies.paper.run`), its report and its figures all read their constants
from here.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from geometry import load_map
from geometry.errors import InputError, describe
from geometry.maps import PAPER_MAP
from localize import ESTIMATORS
from planner.design import DEFAULT_WEIGHTS
from planner.plan import package_version

from ..runner import code_digest, map_fingerprint
from ..sim import SimOptions
from ..sim.raytrace import RayTraceOptions

__all__ = [
    "PROTOCOL_VERSION", "CONFIGURATIONS", "CONFIG_NAMES", "SENSING_MODES", "PLANNERS",
    "ESTIMATORS", "RESULT_COLUMNS", "STORE_NAME", "RESULTS_NAME", "REPORT_NAME",
    "FIGURE_NAMES", "OUTPUT_NAMES", "PAPER_NUMBERS", "VARIANTS", "Scenario", "SCENARIOS",
    "scenario_named", "planner_folder", "Budgets", "PaperStudy", "TrialRow",
]

#: Revision of the protocol (``docs/protocol.md``) this study implements (in the store
#: header).
PROTOCOL_VERSION = 1

#: The shape configurations, in the protocol's order.
CONFIGURATIONS: tuple[tuple[str, ...], ...] = (
    ("tri", "tri", "tri", "tri"),
    ("sq", "sq", "sq", "sq"),
    ("hex", "hex", "hex", "hex"),
    ("tri", "tri", "sq", "hex"),
)
#: The configurations as ``--shapes`` spells them (``"tri,tri,sq,hex"``), in the same order.
CONFIG_NAMES: tuple[str, ...] = tuple(",".join(c) for c in CONFIGURATIONS)
SENSING_MODES = ("omni", "directional")
PLANNERS = ("de", "de+casadi")

RESULT_COLUMNS = ("scenario", "sensing", "shapes", "planner", "estimator", "trial", "x", "y",
                  "pt_dbm", "f_hz", "success", "est_x", "est_y", "error_m")
STORE_NAME = "tasks.jsonl"
RESULTS_NAME = "results.csv"
REPORT_NAME = "report.md"
FIGURE_NAMES = ("fig1_routes.png", "fig2_error.png", "fig3_power_freq.png",
                "fig4_fail_heatmap.png")
#: What the study writes besides the store; a folder holding any of these but no store is
#: not this study's (or lost its store), and is refused rather than overwritten.
OUTPUT_NAMES = (RESULTS_NAME, REPORT_NAME, "plans", *FIGURE_NAMES)

#: The seed paper's numbers (the protocol's "The paper's numbers").
PAPER_NUMBERS: dict[str, Any] = {
    "success_pct": {"omni": 80.25, "directional": 98.75},
    "mean_error_range_m": {"omni": (1.67, 1.90), "directional": (1.01, 1.30)},
    "logit_omni": {"pt_dbm": 0.1207, "f_ghz": -1.2744},
}

#: (planner, estimator) variants, in the report's order, with their names.
VARIANTS: tuple[tuple[str, str, str], ...] = (
    ("de", "paper", "DE · paper estimator (the paper's method)"),
    ("de", "robust", "DE · robust estimator"),
    ("de+casadi", "paper", "DE+casadi · paper estimator"),
    ("de+casadi", "robust", "DE+casadi · robust estimator (ours)"),
)


@dataclass(frozen=True)
class Scenario:
    """One of the protocol's 8 scenarios: a sensing mode and a shape configuration.

    Examples
    --------
    >>> s = Scenario("omni", ("tri", "tri", "sq", "hex"))
    >>> s.name, s.config
    ('omni_tri_tri_sq_hex', 'tri,tri,sq,hex')
    """

    sensing: str
    shapes: tuple[str, ...]

    @property
    def name(self) -> str:
        """``omni_tri_tri_tri_tri`` and so on (also the plan folder's name)."""
        return f"{self.sensing}_{'_'.join(self.shapes)}"

    @property
    def config(self) -> str:
        """The shape configuration as ``--shapes`` spells it: ``tri,tri,sq,hex``."""
        return ",".join(self.shapes)


#: The 8 scenarios in the protocol's order: omni first, configurations in the listed order.
SCENARIOS: tuple[Scenario, ...] = tuple(Scenario(s, c) for s in SENSING_MODES
                                        for c in CONFIGURATIONS)
_BY_NAME = {s.name: s for s in SCENARIOS}


def scenario_named(name: str) -> Scenario:
    """The scenario of a name such as ``omni_tri_tri_tri_tri``."""
    return _BY_NAME[name]


def planner_folder(planner: str) -> str:
    """A file-system-safe folder name for a planner: ``de`` or ``de_casadi``.

    Examples
    --------
    >>> [planner_folder(p) for p in PLANNERS]
    ['de', 'de_casadi']
    """
    return planner.replace("+", "_")


def _positive_int(owner: str, name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(owner, name, f"an integer >= {minimum}", describe(value))
    return int(value)


@dataclass(frozen=True)
class Budgets:
    """The planner's budgets; the defaults are those of ``plan-routes``.

    Attributes
    ----------
    maxiter_omni, maxiter_directional
        Most DE generations per sensing mode (DE also stops after 150 stalled ones).
    popsize
        DE candidates per generation.
    refine_points, refine_maxiter
        Sobol points and IPOPT iterations of the casadi refinement.

    Examples
    --------
    >>> Budgets(maxiter_directional=5).maxiter("directional")
    5
    >>> Budgets(popsize=4)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: Budgets: popsize: expected an integer >= 5, found 4
    """

    maxiter_omni: int = 2000
    maxiter_directional: int = 3
    popsize: int = 64
    refine_points: int = 1500
    refine_maxiter: int = 60

    def __post_init__(self) -> None:
        for name, low in (("maxiter_omni", 1), ("maxiter_directional", 1), ("popsize", 5),
                          ("refine_points", 1), ("refine_maxiter", 0)):
            object.__setattr__(self, name, _positive_int("Budgets", name,
                                                         getattr(self, name), low))

    def maxiter(self, sensing: str) -> int:
        """DE generations for a sensing mode."""
        return self.maxiter_omni if sensing == "omni" else self.maxiter_directional

    def as_dict(self) -> dict[str, int]:
        """The budgets by name, in the order of the attributes."""
        return {"maxiter_omni": self.maxiter_omni,
                "maxiter_directional": self.maxiter_directional, "popsize": self.popsize,
                "refine_points": self.refine_points, "refine_maxiter": self.refine_maxiter}


def _check_weights(weights: Mapping[str, Sequence[float]]) -> dict[str, tuple[float, ...]]:
    # Errors name "PaperStudy.weights" and, as their field, the configuration at fault.
    out: dict[str, tuple[float, ...]] = {}
    source = "PaperStudy.weights"
    for config in CONFIG_NAMES:
        if config not in weights:
            raise InputError(source, config, "weights for every shape configuration",
                             "none given")
    for config, w in weights.items():
        if config not in CONFIG_NAMES:
            raise InputError(source, describe(config), "one of the configurations "
                             + ", ".join(CONFIG_NAMES), "another")
        try:
            values = tuple(float(v) for v in w)
        except (TypeError, ValueError):
            raise InputError(source, config, "four numbers w1,w2,w3,w4", describe(w)) from None
        if len(values) != 4 or not all(math.isfinite(v) and 0.0 <= v <= 10.0 for v in values):
            raise InputError(source, config, "four numbers in [0, 10]", describe(w))
        out[config] = values
    return {c: out[c] for c in CONFIG_NAMES}


def _default_weights() -> dict[str, tuple[float, ...]]:
    """plan-routes' weights for every configuration.

    The paper tuned w1..w4 by hand per configuration (values "within 1.0 to 5.0") and did
    not publish them; lacking those, every configuration starts from plan-routes' defaults.
    """
    return dict.fromkeys(CONFIG_NAMES, DEFAULT_WEIGHTS)


@dataclass(frozen=True)
class PaperStudy:
    """What fixes a paper study's results: trials, seed, weights and budgets.

    Parameters
    ----------
    trials
        Emitters (trials) per scenario, >= 1.
    seed
        The study seed (>= 0): of the planner, the emitter draws and the log noise.
    weights
        w1..w4 per shape configuration (``"tri,tri,sq,hex"``); missing ones take
        plan-routes' defaults (:data:`planner.design.DEFAULT_WEIGHTS`).
    budgets
        The planner's budgets.
    raytrace
        Ray-trace the logs (:class:`studies.sim.raytrace.RayTraceOptions`, issue 16) instead
        of Friis; None (default) is the paper's free space.  Plans do not depend on it.

    Examples
    --------
    >>> study = PaperStudy(trials=10, weights={"sq,sq,sq,sq": (3, 1, 1, 0.5)})
    >>> study.weights["sq,sq,sq,sq"], study.weights["tri,tri,tri,tri"]
    ((3.0, 1.0, 1.0, 0.5), (2.0, 1.0, 1.0, 0.25))
    >>> PaperStudy(trials=0)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: PaperStudy: trials: expected an integer >= 1, found 0
    """

    trials: int = 100
    seed: int = 0
    weights: Mapping[str, Sequence[float]] = field(default_factory=_default_weights)
    budgets: Budgets = field(default_factory=Budgets)
    raytrace: RayTraceOptions | None = None

    def __post_init__(self) -> None:
        if self.raytrace is not None and not isinstance(self.raytrace, RayTraceOptions):
            raise InputError("PaperStudy", "raytrace", "a RayTraceOptions or None",
                             describe(self.raytrace))
        object.__setattr__(self, "trials", _positive_int("PaperStudy", "trials",
                                                         self.trials, 1))
        object.__setattr__(self, "seed", _positive_int("PaperStudy", "seed", self.seed, 0))
        object.__setattr__(self, "weights", _check_weights({**_default_weights(),
                                                            **dict(self.weights)}))

    def weights_for(self, scenario: Scenario) -> tuple[float, ...]:
        """w1..w4 of a scenario's shape configuration."""
        return tuple(self.weights[scenario.config])

    def simulation(self) -> SimOptions:
        """The protocol's simulator: σ = 0.5 dB, sensitivity −30 dBm, one lap."""
        return SimOptions()

    def header(self) -> dict[str, Any]:
        """The store header: everything that changes the results."""
        sim = self.simulation()
        return {
            "kind": "paper",
            "protocol": PROTOCOL_VERSION,
            "package_version": package_version(),
            "code": code_digest(),
            "trials": self.trials,
            "seed": self.seed,
            "weights": {c: list(w) for c, w in self.weights.items()},
            "budgets": self.budgets.as_dict(),
            "simulation": {"noise_sigma_db": sim.noise_sigma_db,
                           "sensitivity_dbm": sim.sensitivity_dbm, "laps": sim.laps},
            "map": map_fingerprint(load_map(PAPER_MAP)),
            # Only a ray-traced study names its propagation, so a Friis store stays valid.
            **({} if self.raytrace is None
               else {"propagation": {"raytrace": dataclasses.asdict(self.raytrace)}}),
        }


@dataclass(frozen=True)
class TrialRow:
    """One row of ``results.csv`` (full precision; the CSV rounds)."""

    scenario: str
    sensing: str
    shapes: str
    planner: str
    estimator: str
    trial: int
    x: float
    y: float
    pt_dbm: float
    f_hz: float
    success: bool
    est_x: float | None
    est_y: float | None
    error_m: float | None
