"""The paper study's two kinds of task: plan one scenario, and run one trial.

Both are pure functions of the study settings and the task key, so a task gives the same
result in this process, in a local worker or on a Dask worker elsewhere.

Notes
-----
Pairing
    The ``trials`` emitters are drawn once per study seed (:func:`study_emitters`) and are
    the same for all 8 scenarios, both planners and both estimators.  Emitter ``j`` depends
    on the seed and ``j`` only, so a study with fewer trials uses the first emitters of a
    longer one.  The log noise of a trial is seeded by (seed, scenario, planner, trial).

Determinism
    DE and the refinement are seeded by the study seed; each worker process holds one
    robust solver per problem size (a solver's compiled size changes its last bits, so it
    is fixed per plan rather than grown by history).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from geometry import Map, Sensing, load_map
from geometry.maps import PAPER_MAP
from geometry.planfile import PlanFile, load_plan
from geometry.sensing import SHAPE_SIDES
from localize import RobustSolver
from planner.design import DesignOptions, design
from planner.plan import dump_plan

from ..runner import map_fingerprint
from ..sim import Emitter, SimOptions
from ..sim.raytrace import RayTraceOptions, RayTracer
from ..trials import draw_protocol_emitters, run_trial
from .spec import ESTIMATORS, PaperStudy, scenario_named

__all__ = ["TrialContext", "plan_from_text", "plan_task", "study_emitters", "trial_task"]

# Stream ids that keep the study's random draws apart (SeedSequence entropy words).
_EMITTER_STREAM = 1
_NOISE_STREAM = 2


# --------------------------------------------------------------------------- emitters


def study_emitters(world: Map, trials: int, seed: int) -> list[Emitter]:
    """The study's ``trials`` emitters (the protocol's draws), the same for every scenario,
    planner and estimator.  Emitter ``j`` depends on ``seed`` and ``j`` only.

    Examples
    --------
    >>> from geometry import load_map
    >>> from geometry.maps import PAPER_MAP
    >>> world = load_map(PAPER_MAP)
    >>> study_emitters(world, 5, seed=0)[:2] == study_emitters(world, 2, seed=0)
    True
    """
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
    scenario = scenario_named(key[1])
    world = load_map(PAPER_MAP)
    sensing = Sensing.default(scenario.sensing)
    b = study.budgets
    options = DesignOptions(seed=study.seed, maxiter=b.maxiter(scenario.sensing),
                            popsize=b.popsize, workers=1, refine="casadi",
                            refine_points=b.refine_points, refine_maxiter=b.refine_maxiter)
    start = time.perf_counter()
    # The paper's rule (docs/model.md): clearance by the polygonal buffer, routes of
    # different robots free to cross, so that the reproduction stays a reproduction.
    result = design(world, scenario.shapes, sensing, study.weights_for(scenario),
                    separation=0.0, clearance_rule="buffer", options=options)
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
    raytrace: RayTraceOptions | None = None


# Per worker process: plans parsed once, one robust solver per compiled size, and one ray
# tracer per map and options (its scene is loaded and its kernels compiled once).
_PLAN_CACHE: dict[str, PlanFile] = {}
_SOLVERS: dict[int, RobustSolver] = {}
_TRACERS: dict[tuple[str, RayTraceOptions], RayTracer] = {}


def _tracer_for(plan: PlanFile, options: RayTraceOptions | None,
                freq_hz: float) -> RayTracer | None:
    if options is None:
        return None
    key = (map_fingerprint(plan.world), options)
    tracer = _TRACERS.get(key)
    if tracer is None:
        tracer = _TRACERS[key] = RayTracer(plan.world, freq_hz=freq_hz, options=options)
    return tracer


def plan_from_text(text: str) -> PlanFile:
    """The plan of a ``plan.yaml`` text, parsed once per process."""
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
    plan = plan_from_text(context.plans[f"{scenario}/{planner}"])
    em = context.emitters[int(j)]
    fixes = run_trial(plan, em, np.random.default_rng(_noise_seed(context.seed, scenario,
                                                                  planner, int(j))),
                      options=context.simulation, estimators=ESTIMATORS,
                      solver=_solver_for(plan),
                      propagation=_tracer_for(plan, context.raytrace, em.freq_hz))
    out: dict[str, Any] = {"emitter": {"x": em.x, "y": em.y, "pt_dbm": em.pt_dbm,
                                       "f_hz": em.freq_hz}}
    for name, fix in fixes.items():
        out[name] = {"success": bool(fix.success), "x": _num(fix.x), "y": _num(fix.y),
                     "error_m": _num(fix.error_m), "lines_used": int(fix.lines_used)}
    out["seconds"] = round(time.perf_counter() - start, 4)
    return out
