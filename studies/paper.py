"""``run-study paper``: the seed paper's reproduction as ../shared/PROTOCOL.md fixes it.

The study has two stages of independent tasks, each stored in ``--out/tasks.jsonl``
(:class:`studies.store.ResultStore`) the moment it finishes, so a killed run resumes:

1. **Plans**: one task per scenario (``["plan", scenario]``).  It runs differential
   evolution once and the casadi refinement once on its result, and returns both plans
   (``de``: the search alone; ``de+casadi``: refined) as ``plan.yaml`` texts.  The study
   writes them to ``plans/<scenario>/<de|de_casadi>/plan.yaml`` from the store, so they are
   there after a resume too.
2. **Trials**: one task per (scenario, planner, trial) (``["trial", scenario, planner, j]``).
   It simulates the plan's RSS log once and localizes it with both estimators, so that
   ``paper`` and ``robust`` see the very same log.

Pairing
    The ``trials`` emitters are drawn once per study seed (:func:`study_emitters`) and are
    the same for all 8 scenarios, both planners and both estimators.  Emitter ``j`` depends
    on the seed and ``j`` only, so a study with fewer trials uses the first emitters of a
    longer one.  The log noise of a trial is seeded by (seed, scenario, planner, trial).

Determinism
    Every task's result depends on its key and the study's settings alone: DE and the
    refinement are seeded by the study seed, each worker process holds one robust solver
    per problem size (a solver's compiled size changes its last bits, so it is fixed per
    plan rather than grown by history).  ``results.csv`` is written from the store, sorted
    and with fixed float formats, so an interrupted and resumed study writes the same file
    byte for byte as an uninterrupted one.  Run times stay out of it (they go in the report).
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import math
import os
import tempfile
import time
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from geometry import Sensing, load_map
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe
from geometry.maps import PAPER_MAP, Map
from geometry.planfile import PlanFile, load_plan
from geometry.sensing import SHAPE_SIDES
from localize import RobustSolver
from planner.design import DEFAULT_WEIGHTS as PLAN_ROUTES_WEIGHTS

from .execute import TaskProgress, run_tasks
from .simulate import Emitter, SimOptions
from .store import ResultStore, code_digest, map_fingerprint
from .trials import draw_protocol_emitters, run_trial

__all__ = [
    "PROTOCOL_VERSION", "CONFIGURATIONS", "SENSING_MODES", "PLANNERS", "ESTIMATORS",
    "DEFAULT_WEIGHTS", "RESULT_COLUMNS", "STORE_NAME", "RESULTS_NAME", "REPORT_NAME",
    "FIGURE_NAMES", "Scenario", "SCENARIOS", "Budgets", "PaperStudy", "TrialRow",
    "StageProgress", "StudyRun", "planner_folder", "study_emitters", "plan_task",
    "trial_task", "TrialContext", "check_out", "trial_rows", "results_csv_text",
    "run_paper_study",
]

#: Revision of ../shared/PROTOCOL.md this module implements (in the store header).
PROTOCOL_VERSION = 1

#: The shape configurations, in PROTOCOL.md's order.
CONFIGURATIONS: tuple[tuple[str, ...], ...] = (
    ("tri", "tri", "tri", "tri"),
    ("sq", "sq", "sq", "sq"),
    ("hex", "hex", "hex", "hex"),
    ("tri", "tri", "sq", "hex"),
)
SENSING_MODES = ("omni", "directional")
PLANNERS = ("de", "de+casadi")
ESTIMATORS = ("paper", "robust")

#: Weights w1..w4 per shape configuration.  The paper tuned them by hand per configuration
#: (values "within 1.0 to 5.0") and did not publish them; lacking those, every configuration
#: starts from plan-routes' defaults, and ``--weights CONFIG=W1,W2,W3,W4`` changes one.
DEFAULT_WEIGHTS: dict[str, tuple[float, float, float, float]] = {
    ",".join(c): PLAN_ROUTES_WEIGHTS for c in CONFIGURATIONS}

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

# Stream ids that keep the study's random draws apart (SeedSequence entropy words).
_EMITTER_STREAM = 1
_NOISE_STREAM = 2


@dataclass(frozen=True)
class Scenario:
    """One of the protocol's 8 scenarios: a sensing mode and a shape configuration."""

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


#: The 8 scenarios in PROTOCOL.md's order: omni first, configurations in the listed order.
SCENARIOS: tuple[Scenario, ...] = tuple(Scenario(s, c) for s in SENSING_MODES
                                        for c in CONFIGURATIONS)
_BY_NAME = {s.name: s for s in SCENARIOS}


def planner_folder(planner: str) -> str:
    """A file-system-safe folder name for a planner: ``de`` or ``de_casadi``."""
    return planner.replace("+", "_")


def _positive_int(source: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(source, "", f"an integer >= {minimum}", describe(value))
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
    """

    maxiter_omni: int = 2000
    maxiter_directional: int = 3
    popsize: int = 64
    refine_points: int = 1500
    refine_maxiter: int = 60

    def __post_init__(self) -> None:
        for name, low in (("maxiter_omni", 1), ("maxiter_directional", 1), ("popsize", 5),
                          ("refine_points", 1), ("refine_maxiter", 0)):
            object.__setattr__(self, name, _positive_int(f"--{name.replace('_', '-')}",
                                                         getattr(self, name), low))

    def maxiter(self, sensing: str) -> int:
        """DE generations for a sensing mode."""
        return self.maxiter_omni if sensing == "omni" else self.maxiter_directional

    def as_dict(self) -> dict[str, int]:
        return {"maxiter_omni": self.maxiter_omni,
                "maxiter_directional": self.maxiter_directional, "popsize": self.popsize,
                "refine_points": self.refine_points, "refine_maxiter": self.refine_maxiter}


def _check_weights(weights: Mapping[str, Sequence[float]]) -> dict[str, tuple[float, ...]]:
    out: dict[str, tuple[float, ...]] = {}
    for config in DEFAULT_WEIGHTS:
        if config not in weights:
            raise InputError("--weights", config, "weights for every shape configuration",
                             "none given")
    for config, w in weights.items():
        if config not in DEFAULT_WEIGHTS:
            raise InputError("--weights", describe(config), "one of the configurations "
                             + ", ".join(DEFAULT_WEIGHTS), "another")
        try:
            values = tuple(float(v) for v in w)
        except (TypeError, ValueError):
            raise InputError("--weights", config, "four numbers w1,w2,w3,w4",
                             describe(w)) from None
        if len(values) != 4 or not all(math.isfinite(v) and 0.0 <= v <= 10.0 for v in values):
            raise InputError("--weights", config, "four numbers in [0, 10]", describe(w))
        out[config] = values
    return {c: out[c] for c in DEFAULT_WEIGHTS}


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
        :data:`DEFAULT_WEIGHTS`.
    budgets
        The planner's budgets.
    """

    trials: int = 100
    seed: int = 0
    weights: Mapping[str, Sequence[float]] = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    budgets: Budgets = field(default_factory=Budgets)

    def __post_init__(self) -> None:
        object.__setattr__(self, "trials", _positive_int("--trials", self.trials, 1))
        object.__setattr__(self, "seed", _positive_int("--seed", self.seed, 0))
        object.__setattr__(self, "weights", _check_weights({**DEFAULT_WEIGHTS,
                                                            **dict(self.weights)}))

    def weights_for(self, scenario: Scenario) -> tuple[float, ...]:
        """w1..w4 of a scenario's shape configuration."""
        return tuple(self.weights[scenario.config])

    def simulation(self) -> SimOptions:
        """The protocol's simulator: σ = 0.5 dB, sensitivity −30 dBm, one lap."""
        return SimOptions()

    def header(self) -> dict[str, Any]:
        """The store header: everything that changes the results."""
        from planner.plan import package_version  # noqa: PLC0415 - the generator's version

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
        }


# --------------------------------------------------------------------------- emitters


def study_emitters(world: Map, trials: int, seed: int) -> list[Emitter]:
    """The study's ``trials`` emitters (PROTOCOL.md draws), the same for every scenario,
    planner and estimator.  Emitter ``j`` depends on ``seed`` and ``j`` only."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), _EMITTER_STREAM]))
    return draw_protocol_emitters(world, int(trials), rng)


def _noise_seed(seed: int, scenario: str, planner: str, trial: int) -> np.random.SeedSequence:
    # crc32 of the names rather than list positions: a stable id per name.
    return np.random.SeedSequence([int(seed), _NOISE_STREAM, zlib.crc32(scenario.encode()),
                                   zlib.crc32(planner.encode()), int(trial)])


# --------------------------------------------------------------------------- plan tasks


def _rounded(metrics: Mapping[str, float]) -> dict[str, float]:
    return {k: round(float(v), 9) for k, v in metrics.items()}


def plan_task(study: PaperStudy, key: Sequence[Any]) -> dict[str, Any]:
    """Plan one scenario (task key ``["plan", scenario]``) with DE and DE + casadi.

    One DE run and one refinement of its result (one process: ``workers=1``).

    Returns
    -------
    dict
        ``plans``: per planner, ``yaml`` (the plan.yaml text) and ``metrics``; plus the
        search record and ``seconds`` (wall time of the task; not part of the results).
    """
    from planner.design import DesignOptions, design  # noqa: PLC0415 - workers only
    from planner.plan import dump_plan  # noqa: PLC0415

    scenario = _BY_NAME[key[1]]
    world = load_map(PAPER_MAP)
    sensing = Sensing.default(scenario.sensing)
    b = study.budgets
    options = DesignOptions(seed=study.seed, maxiter=b.maxiter(scenario.sensing),
                            popsize=b.popsize, workers=1, refine="casadi",
                            refine_points=b.refine_points, refine_maxiter=b.refine_maxiter)
    start = time.perf_counter()
    result = design(world, scenario.shapes, sensing, study.weights_for(scenario),
                    options=options)
    seconds = time.perf_counter() - start
    if result.search_plan is None:  # design always sets it; a guard for the type
        raise RuntimeError("design returned no search plan")
    return {
        "scenario": scenario.name,
        "seed": study.seed,
        "plans": {
            "de": {"yaml": dump_plan(result.search_plan),
                   "metrics": _rounded(result.search_plan.metrics.as_dict())},
            "de+casadi": {"yaml": dump_plan(result.plan),
                          "metrics": _rounded(result.plan.metrics.as_dict())},
        },
        "generations": int(result.search.nit),
        "candidates": int(result.search.nfev),
        "stop": result.search.message,
        "refine_status": result.refine_status,
        "refine_improved": bool(result.refine_improved),
        "seconds": round(seconds, 3),
    }


# --------------------------------------------------------------------------- trial tasks


@dataclass(frozen=True)
class TrialContext:
    """What a trial task needs besides its key: the study seed, the plan texts by
    ``"scenario/planner"``, and the emitters.  Self-contained, so a task runs the same in
    a local process or on a Dask worker elsewhere."""

    seed: int
    plans: Mapping[str, str]
    emitters: tuple[Emitter, ...]
    simulation: SimOptions = SimOptions()


# Per worker process: plans parsed once, and one robust solver per compiled size.
_PLAN_CACHE: dict[str, PlanFile] = {}
_SOLVERS: dict[int, RobustSolver] = {}


def _plan_from_text(text: str) -> PlanFile:
    digest = hashlib.sha256(text.encode()).hexdigest()
    plan = _PLAN_CACHE.get(digest)
    if plan is None:
        # load_plan reads a path; the text goes through a private temporary file.
        fd, tmp = tempfile.mkstemp(prefix="plan.", suffix=".yaml")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            plan = load_plan(tmp)
        finally:
            os.unlink(tmp)
        _PLAN_CACHE[digest] = plan
    return plan


def _solver_for(plan: PlanFile) -> RobustSolver:
    """One solver per size, the size fixed by the plan's most possible lines: a solver
    that grew on an earlier, larger log would give other last bits."""
    most = 0
    for patrol, offsets in zip(plan.patrols, plan.antenna_offsets):
        n = SHAPE_SIDES[patrol.shape]
        most += n * len(offsets) * (1 if plan.sensing.antenna == "omni" else 2)
    size = max(128, 1 << max(0, (most - 1)).bit_length())
    solver = _SOLVERS.get(size)
    if solver is None:
        solver = _SOLVERS[size] = RobustSolver(max_lines=size)
    return solver


def _num(v: float | None) -> float | None:
    return None if v is None else float(v)


def trial_task(context: TrialContext, key: Sequence[Any]) -> dict[str, Any]:
    """One trial (task key ``["trial", scenario, planner, j]``): the log of emitter ``j``
    under the scenario's plan, localized by both estimators.

    Returns
    -------
    dict
        ``emitter`` (x, y, pt_dbm, f_hz), per estimator ``success``, ``x``, ``y``,
        ``error_m``, ``lines_used``, and ``seconds`` (not part of the results).
    """
    _, scenario, planner, j = key
    start = time.perf_counter()
    plan = _plan_from_text(context.plans[f"{scenario}/{planner}"])
    em = context.emitters[int(j)]
    fixes = run_trial(plan, em, np.random.default_rng(_noise_seed(context.seed, scenario,
                                                                  planner, int(j))),
                      options=context.simulation, estimators=ESTIMATORS,
                      solver=_solver_for(plan))
    out: dict[str, Any] = {"emitter": {"x": em.x, "y": em.y, "pt_dbm": em.pt_dbm,
                                       "f_hz": em.freq_hz}}
    for name, fix in fixes.items():
        out[name] = {"success": bool(fix.success), "x": _num(fix.x), "y": _num(fix.y),
                     "error_m": _num(fix.error_m), "lines_used": int(fix.lines_used)}
    out["seconds"] = round(time.perf_counter() - start, 4)
    return out


# --------------------------------------------------------------------------- results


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


def trial_rows(store: ResultStore, study: PaperStudy) -> list[TrialRow]:
    """Every trial row of a finished study, in the order of ``results.csv``: scenario
    (PROTOCOL.md order), planner, estimator, trial."""
    rows: list[TrialRow] = []
    for scenario in SCENARIOS:
        for planner in PLANNERS:
            values = []
            for j in range(study.trials):
                value = store.get(["trial", scenario.name, planner, j])
                if value is None:
                    raise RuntimeError(f"trial {scenario.name}/{planner}/{j} is not stored")
                values.append(value)
            for estimator in ESTIMATORS:
                for j, value in enumerate(values):
                    em, fix = value["emitter"], value[estimator]
                    rows.append(TrialRow(scenario.name, scenario.sensing, scenario.config,
                                         planner, estimator, j, em["x"], em["y"],
                                         em["pt_dbm"], em["f_hz"], bool(fix["success"]),
                                         fix["x"], fix["y"], fix["error_m"]))
    return rows


def _f6(v: float | None) -> str:
    if v is None:
        return ""
    text = f"{float(v):.6f}"
    return "0.000000" if text == "-0.000000" else text


def results_csv_text(rows: Sequence[TrialRow]) -> str:
    """``results.csv``: the columns of :data:`RESULT_COLUMNS`; lengths and dBm with 6
    decimals, frequency in whole Hz, success 1/0, estimates empty when there is none and
    ``error_m`` empty for a failure."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(RESULT_COLUMNS)
    for r in rows:
        w.writerow([r.scenario, r.sensing, r.shapes, r.planner, r.estimator, r.trial,
                    _f6(r.x), _f6(r.y), _f6(r.pt_dbm), f"{r.f_hz:.0f}", int(r.success),
                    _f6(r.est_x), _f6(r.est_y), _f6(r.error_m if r.success else None)])
    return buf.getvalue()


# --------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class StageProgress:
    """What :func:`run_paper_study` tells its ``progress`` callback.

    ``stage`` is ``"plans"`` or ``"trials"``.  The first call of a stage has ``key`` None
    (``done`` tasks were found in the store, of ``total``); each later call follows one
    stored task, with its key and result.
    """

    stage: str
    done: int
    total: int
    key: Any = None
    value: Any = None


@dataclass(frozen=True)
class StudyRun:
    """What a finished :func:`run_paper_study` wrote and did."""

    out: Path
    files: tuple[Path, ...]
    rows: int
    tasks_run: int
    tasks_resumed: int
    seconds: float


def check_out(out: str | Path) -> Path:
    """The ``--out`` folder, created if missing.

    Raises
    ------
    InputError
        ``out`` is a file or cannot be created or written, or holds this study's outputs
        (results.csv, report.md, plans/, figures) without its store ``tasks.jsonl``: then it
        is another tool's folder, or its store was lost, and it is left alone.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")
    if out.is_dir() and not (out / STORE_NAME).exists():
        ours = sorted(n for n in OUTPUT_NAMES if (out / n).exists())
        if ours:
            raise InputError("--out", "", f"a new folder, or one holding {STORE_NAME} of this "
                             "study", f"{', '.join(ours)} without {STORE_NAME} in {out}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("--out", "", "a folder that can be created",
                         f"{exc.strerror or type(exc).__name__} for {out}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise InputError("--out", "", "a writable folder", f"no write permission on {out}")
    return out


def _stage(stage: str, fn: Callable[[Any], Any], keys: list[Any], store: ResultStore, *,
           workers: int, scheduler: Any, progress: Callable[[StageProgress], None] | None
           ) -> int:
    stored = sum(1 for k in keys if k in store)
    if progress is not None:
        progress(StageProgress(stage, stored, len(keys)))

    def callback(p: TaskProgress) -> None:
        if progress is not None:
            progress(StageProgress(stage, p.done, p.total, p.key, p.value))

    run_tasks(fn, keys, store, workers=max(1, min(workers, len(keys))), scheduler=scheduler,
              callback=callback)
    return stored


def run_paper_study(study: PaperStudy, out: str | Path, *, workers: int = 1,
                    scheduler: Any = None,
                    progress: Callable[[StageProgress], None] | None = None) -> StudyRun:
    """Run (or resume) the paper study into ``out`` and write its files.

    Parameters
    ----------
    study
        Trials, seed, weights and budgets.
    out
        The output folder: ``tasks.jsonl`` (the store), ``plans/``, ``results.csv``,
        ``report.md`` and the four figures.
    workers
        Local processes (1: this process).  Plan tasks use at most 8 (one per scenario).
    scheduler
        A Dask scheduler address or client instead of local processes.
    progress
        Called at the start of each stage and after each stored task.

    Raises
    ------
    InputError
        ``out`` is unusable or holds another study's results (checked before anything is
        written), or ``workers`` is not an integer >= 1.
    """
    from . import paper_figures, report  # noqa: PLC0415 - matplotlib, statsmodels late

    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("--workers", "", "an integer >= 1", describe(workers))
    start = time.perf_counter()
    out = check_out(out)
    # The store's header check comes first: a folder of another study is refused here,
    # before anything in it is touched.
    store = ResultStore(out / STORE_NAME, study.header())

    # Longest first (directional plans cost the most), so the pool ends together.
    plan_keys = [["plan", s.name] for s in sorted(SCENARIOS, key=lambda s: s.sensing == "omni")]
    resumed = _stage("plans", functools.partial(plan_task, study), plan_keys, store,
                     workers=workers, scheduler=scheduler, progress=progress)
    texts: dict[str, str] = {}
    files: list[Path] = []
    for s in SCENARIOS:
        value = store.get(["plan", s.name])
        for planner in PLANNERS:
            text = value["plans"][planner]["yaml"]
            texts[f"{s.name}/{planner}"] = text
            files.append(atomic_write_text(out / "plans" / s.name / planner_folder(planner)
                                           / "plan.yaml", text))

    world = load_map(PAPER_MAP)
    emitters = tuple(study_emitters(world, study.trials, study.seed))
    context = TrialContext(study.seed, texts, emitters, study.simulation())
    trial_keys = [["trial", s.name, planner, j] for s in SCENARIOS for planner in PLANNERS
                  for j in range(study.trials)]
    resumed += _stage("trials", functools.partial(trial_task, context), trial_keys, store,
                      workers=workers, scheduler=scheduler, progress=progress)

    rows = trial_rows(store, study)
    files.append(atomic_write_text(out / RESULTS_NAME, results_csv_text(rows)))
    plans = {s.name: {planner: _plan_from_text(texts[f"{s.name}/{planner}"])
                      for planner in PLANNERS} for s in SCENARIOS}
    files += paper_figures.draw_figures(out, rows, plans, world)
    total = len(plan_keys) + len(trial_keys)
    timing = report.Timing(
        plan_seconds={s.name: float(store.get(["plan", s.name])["seconds"]) for s in SCENARIOS},
        trial_seconds=float(sum(store.get(k)["seconds"] for k in trial_keys)),
        wall_seconds=time.perf_counter() - start, workers=workers,
        tasks_run=total - resumed, tasks_resumed=resumed)
    plan_info = {s.name: store.get(["plan", s.name]) for s in SCENARIOS}
    files.append(report.write_report(out / REPORT_NAME, study, rows, plan_info, timing,
                                     world))
    return StudyRun(out, tuple(files), len(rows), total - resumed, resumed,
                    time.perf_counter() - start)
