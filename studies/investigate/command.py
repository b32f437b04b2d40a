"""The ``investigate`` subcommand of ``run-study``: its flags, their checks and the run.

:mod:`studies.cli` adds the subcommand with :func:`add_investigate`; every argument is
checked before any work starts, so bad input ends as one line, exit 2, nothing written.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from geometry import load_map
from geometry.commandline import parse_int, parse_number
from geometry.errors import InputError
from geometry.planfile import load_plan
from planner.design import check_fits

from ..flags import add_pool_flags, parse_workers
from ..runner import TaskProgress, scheduler_client
from ..sim import SimOptions
from .figure import draw_loops
from .report import summarize, write_report, write_results_csv
from .run import open_store, run_investigate_study, stored_trials
from .spec import FIGURE_NAME, HARD, NEAR_M, REPORT_NAME, RESULTS_NAME, InvestigateStudy

__all__ = ["FLAGS", "add_investigate"]

#: Library keywords of this subcommand and the flags that give them.
FLAGS = {
    "InvestigateStudy.trials": "--trials", "InvestigateStudy.seed": "--seed",
    "InvestigateStudy.maxiter": "--maxiter", "InvestigateStudy.popsize": "--popsize",
    "InvestigateStudy.refine": "--refine", "InvestigateStudy.plan": "--plan",
    "draw_loops.loops": "--figure-loops",
}

#: Condition flags: (flag, attribute of the namespace, SimOptions field, bounds).
_CONDITIONS = (
    ("--shadowing", "shadowing", "shadowing_db", {"low": 0.0}),
    ("--dropout", "dropout", "dropout", {"low": 0.0, "high": 1.0}),
    ("--pose-noise", "pose_noise", "pose_noise_m", {"low": 0.0}),
    ("--heading-noise", "heading_noise", "heading_noise_rad", {"low": 0.0}),
    ("--sensitivity", "sensitivity", "sensitivity_dbm", {}),
)


def add_investigate(sub: Any) -> None:
    """Add ``run-study investigate`` to the ``run-study`` sub-parsers ``sub``."""
    p = sub.add_parser(
        "investigate", help="Monte Carlo of the closed loop: patrol, localize, investigate, "
        "patrol again, fuse",
        description="For each of --trials emitters (uniform in the free map): simulate the "
        "starting plan's patrol, localize the log with the map, plan an investigation of "
        "the estimate with the same swarm (plan-routes --investigate), simulate the new "
        "patrol past the same emitter and localize the second log alone and both fused. "
        "Writes OUT/results.csv, OUT/investigate.md and OUT/loops.png; finished trials go "
        "to OUT/tasks.jsonl at once, so a rerun with the same --out resumes.")
    p.add_argument("--plan", required=True, help="the starting plan.yaml (version 1)")
    p.add_argument("--map", default=None, help="map file (default: the plan's map)")
    p.add_argument("--trials", default="100", help="emitters, one loop each (default 100)")
    p.add_argument("--seed", default="0", help="study seed, integer >= 0 (default 0)")
    p.add_argument("--hard", action="store_true",
                   help="the hard conditions: shadowing 1.5 dB, 20 %% dropouts, 5 cm and 1° "
                        "pose noise, -85 dBm (the flags below override single values)")
    for flag, _, name, _ in _CONDITIONS:
        p.add_argument(flag, default=None,
                       help=f"as run-study simulate (default {getattr(SimOptions(), name):g}, "
                            f"--hard {HARD[name]:g})")
    p.add_argument("--maxiter", default=None,
                   help="DE generations of each investigation (default: the planner's)")
    p.add_argument("--popsize", default=None,
                   help="DE candidates per generation (default: the planner's)")
    p.add_argument("--refine", default="casadi", choices=("none", "casadi"),
                   help="refinement of each investigation (default casadi)")
    add_pool_flags(p, "trials")
    p.add_argument("--figure-loops", default="4", help="loops drawn in loops.png (default 4)")
    p.add_argument("--out", default="investigate-study",
                   help="output folder (default ./investigate-study)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(run=_run)


def _conditions(a: argparse.Namespace) -> SimOptions:
    values = dict(HARD) if a.hard else {}
    for flag, attr, name, bounds in _CONDITIONS:
        text = getattr(a, attr)
        if text is not None:
            values[name] = parse_number(flag, text, **bounds)
    return SimOptions(**values)


def _study(a: argparse.Namespace) -> tuple[InvestigateStudy, int, int, Path]:
    """Check every argument and build the study; (study, workers, figure loops, out)."""
    trials = parse_int("--trials", a.trials, minimum=1)
    seed = parse_int("--seed", a.seed, minimum=0)
    conditions = _conditions(a)
    maxiter = None if a.maxiter is None else parse_int("--maxiter", a.maxiter, minimum=1)
    popsize = None if a.popsize is None else parse_int("--popsize", a.popsize, minimum=5)
    workers = parse_workers(a.workers)
    loops = parse_int("--figure-loops", a.figure_loops, minimum=0)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")
    plan = load_plan(a.plan)
    world = plan.world if a.map is None else load_map(a.map)
    study = InvestigateStudy(plan=plan, world=world, trials=trials, seed=seed,
                             conditions=conditions, maxiter=maxiter, popsize=popsize,
                             refine=a.refine, plan_name=str(a.plan), map_name=a.map)
    try:
        check_fits(study.shapes, world, plan.sensing, study.clearance,
                   map_name=str(a.map or a.plan))
    except InputError as exc:  # the shapes come from --plan, the map from --map or --plan
        raise InputError("--map" if a.map else "--plan", exc.field, exc.expected,
                         exc.found) from None
    return study, workers, loops, out


class _Bar:
    """The progress bar on stderr, with the fused share within 2 m so far (None: quiet)."""

    def __init__(self, total: int, done: int, quiet: bool) -> None:
        self.near = self.n = 0
        self.bar = None if quiet else tqdm(total=total, initial=done, unit="loop",
                                           desc="investigate", file=sys.stderr,
                                           dynamic_ncols=True, mininterval=0.5)

    def __call__(self, p: TaskProgress) -> None:
        fused = p.value["fused"]
        self.n += 1
        self.near += bool(fused["success"]) and float(fused["error_m"]) <= NEAR_M
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"fused within {NEAR_M:g} m {self.near}/{self.n} "
                                     "this run")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run(a: argparse.Namespace) -> int:
    study, workers, loops, out = _study(a)
    # Connect before touching --out, so a dead scheduler leaves nothing behind.
    with scheduler_client(a.scheduler) as client:
        store = open_store(study, out)
        bar = _Bar(study.trials, len(stored_trials(study, store)), a.quiet)
        try:
            trials = run_investigate_study(study, store, workers=workers, scheduler=client,
                                           callback=bar)
        finally:
            bar.close()
    write_results_csv(trials, out / RESULTS_NAME)
    write_report(study, trials, out)
    draw_loops(study, trials, out / FIGURE_NAME, loops=loops)
    if not a.quiet:
        first, fused = summarize(trials, "first"), summarize(trials, "fused")
        med = fused.median_error_m
        print(f"{len(trials)} loops: fixed within {NEAR_M:g} m {first.near} -> {fused.near} "
              f"(first pass -> fused); median fused error "
              f"{'-' if med is None or math.isnan(med) else f'{med:.2f} m'}")
        print(f"wrote {RESULTS_NAME}, {REPORT_NAME} and {FIGURE_NAME} to {out}/")
    return 0

