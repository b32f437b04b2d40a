"""``run-study``: the validation studies' command line.

Subcommands:

- ``simulate``: drive every robot of a ``plan.yaml`` around its patrol and write the RSS log
  (the contract CSV) one emitter would give, with optional shadowing, dropouts, pose noise
  and several laps (:mod:`studies.sim.simulate`);
- ``paper``: the paper reproduction of ``docs/protocol.md`` (:mod:`studies.paper`);
- ``sweep``: studies of the objective's weights w1–w4 (:mod:`studies.sweep`);
- ``investigate``: a Monte Carlo of the closed loop, patrol -> localize -> investigate ->
  patrol -> fuse (:mod:`studies.investigate`);
- ``tune``: an Optuna search of the weights w1–w4, scored as the sweep scores them
  (:mod:`studies.tune`).

Every argument is checked before any work starts; bad input ends as one stderr line naming
the argument or file and what was expected, exit status 2, nothing written.  Ctrl-C ends
as one line, exit status 130.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from geometry.commandline import cli_errors, make_parser, parse_int, parse_number
from geometry.errors import InputError, describe
from geometry.planfile import load_plan

from .flags import add_pool_flags, add_problem_flags, parse_budgets, parse_workers, weight_study
from .investigate.command import FLAGS as INVESTIGATE_FLAGS
from .investigate.command import add_investigate
from .tune.command import FLAGS as TUNE_FLAGS
from .tune.command import add_tune
from .paper import (CONFIG_NAMES, FIGURE_NAMES, REPORT_NAME, RESULTS_NAME, Budgets, PaperStudy,
                    StageProgress, run_paper_study)
from .runner import TaskProgress, scheduler_client
from .sim import Emitter, SimOptions, antenna_ids, simulate_log, write_log
from .sim.bags import BAG_FORMATS, rss_topic_flags, write_bag
from .sim.raytrace import RayTraceOptions, RayTracer
from .sim.raytrace_env import require_raytrace
from .sweep import (CSV_NAME, MAX_WEIGHT_VECTORS, SweepRow, SweepSpec, best_row, format_row,
                    open_store, parse_grid, run_sweep, sample_weights, stored_rows, summarize,
                    write_sweep_csv)
from .sweep import REPORT_NAME as SWEEP_REPORT_NAME
from .sweep.report import write_report

__all__ = ["FLAGS", "LOCATED", "PROG", "build_parser", "main"]

PROG = "run-study"

#: Library keywords (``"Class.keyword"`` or ``"function.keyword"``) and the flags that give
#: them.
FLAGS = {
    # simulate
    "Emitter.x": "--emitter", "Emitter.y": "--emitter", "Emitter.pt_dbm": "--pt",
    "Emitter.freq_hz": "--freq",
    "SimOptions.noise_sigma_db": "--sigma", "SimOptions.sensitivity_dbm": "--sensitivity",
    "SimOptions.shadowing_db": "--shadowing", "SimOptions.shadowing_corr_m": "--shadowing-corr",
    "SimOptions.dropout": "--dropout", "SimOptions.pose_noise_m": "--pose-noise",
    "SimOptions.heading_noise_rad": "--heading-noise", "SimOptions.laps": "--laps",
    "SimOptions.edge_step_m": "--edge-step", "simulate_log.rng": "--seed",
    "write_streams.path": "--out",
    "raytrace.propagation": "--propagation",
    "RayTraceOptions.emitter_height_m": "--emitter-height",
    "RayTraceOptions.antenna_height_m": "--antenna-height",
    "RayTraceOptions.max_depth": "--rt-depth", "RayTraceOptions.samples_per_src": "--rt-samples",
    # paper
    "PaperStudy.trials": "--trials", "PaperStudy.seed": "--seed",
    "Budgets.maxiter_omni": "--maxiter-omni",
    "Budgets.maxiter_directional": "--maxiter-directional", "Budgets.popsize": "--popsize",
    "Budgets.refine_points": "--refine-points", "Budgets.refine_maxiter": "--refine-maxiter",
    "run_paper_study.workers": "--workers", "check_out.out": "--out",
    # sweep
    "SweepSpec.seeds": "--seeds", "SweepSpec.trials": "--trials",
    "SweepSpec.maxiter": "--maxiter", "SweepSpec.popsize": "--popsize",
    "SweepSpec.refine": "--refine",
    "sample_weights.n": "--samples", "open_store.out": "--out",
    # both studies
    "run_tasks.workers": "--workers", "connect_scheduler.address": "--scheduler",
    "parse_shapes.shapes": "--shapes", "check_fits.shapes": "--shapes",
    **INVESTIGATE_FLAGS,
    **TUNE_FLAGS,
}

#: Error sources whose field is a place inside one flag's value (a part of ``--grid``, the
#: store file in ``--out``, a configuration of ``--weights``): the
#: flag replaces the source and the field stays, since :func:`cli_errors` keeps only the
#: flag of a keyword.
LOCATED = {
    "parse_grid": "--grid",
    "ResultStore": "--out",
    "PaperStudy.weights": "--weights",
}


def _emitter_xy(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise InputError("--emitter", "", "two numbers X,Y (metres, map frame)", describe(text))
    out = []
    for axis, p in zip("XY", parts):
        try:
            v = float(p)
        except ValueError:
            raise InputError("--emitter", axis, "a number", describe(p.strip())) from None
        if not math.isfinite(v):
            raise InputError("--emitter", axis, "a finite number", describe(p.strip()))
        out.append(v)
    return out[0], out[1]


def _checked_out(text: str) -> Path:
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")
    return out


# --- simulate ---------------------------------------------------------------------------

def _add_propagation_flags(p: argparse.ArgumentParser) -> None:
    """``--propagation`` and the ray tracer's flags (simulate and paper)."""
    p.add_argument("--propagation", default="friis",
                   help="friis (default: free space) or raytrace (Sionna RT in the map's "
                        "walls, obstacles and floor; needs the [raytrace] extra and a system "
                        "libLLVM >= 17)")
    p.add_argument("--emitter-height", default="1.0",
                   help="raytrace: emitter height above the floor, m (default 1.0)")
    p.add_argument("--antenna-height", default="0.3",
                   help="raytrace: robots' antenna height above the floor, m (default 0.3)")
    p.add_argument("--rt-depth", default="2",
                   help="raytrace: most reflections/transmissions per path (default 2)")
    p.add_argument("--rt-samples", default="10000",
                   help="raytrace: rays shot from the emitter (default 10000)")


def _add_simulate(sub: Any) -> None:
    p = sub.add_parser("simulate", help="write the RSS log of one emitter for a plan",
                       description="Drive every robot of a plan once (or --laps times) around "
                       "its patrol and write the RSS log: the CSV (robot,t,x,y,yaw,antenna,"
                       "offset,rss_dbm), or a ROS 2 bag (--format sqlite3|mcap) with "
                       "nav_msgs/Odometry on /ROBOT/odom and std_msgs/Float32 on /ROBOT/rss "
                       "(omni) or /ROBOT/rss_a0, /ROBOT/rss_a1, ... (directional).")
    p.add_argument("--plan", required=True, help="plan.yaml written by plan-routes")
    p.add_argument("--emitter", required=True,
                   help="emitter position X,Y in metres, map frame")
    p.add_argument("--pt", default="25", help="emitter power, dBm (default 25)")
    p.add_argument("--freq", default="1.4e9", help="emitter frequency, Hz (default 1.4e9)")
    p.add_argument("--sigma", default="0.5", help="receiver noise std, dB (default 0.5)")
    p.add_argument("--sensitivity", default="-30",
                   help="receiver sensitivity, dBm (default -30)")
    p.add_argument("--shadowing", default="0",
                   help="correlated log-normal shadowing std, dB (default 0: off)")
    p.add_argument("--shadowing-corr", default="5",
                   help="shadowing correlation length, m (default 5)")
    p.add_argument("--dropout", default="0",
                   help="fraction of the time the emitter is silent, in [0, 1) (default 0)")
    p.add_argument("--pose-noise", default="0", help="logged x, y noise std, m (default 0)")
    p.add_argument("--heading-noise", default="0", help="logged yaw noise std, rad (default 0)")
    p.add_argument("--laps", default="1", help="loops of each patrol (default 1)")
    p.add_argument("--edge-step", default="0.1",
                   help="spacing of readings along an edge, m (default 0.1)")
    p.add_argument("--turn-step-deg", default="5",
                   help="angle between readings while turning, degrees (default 5)")
    p.add_argument("--seed", default="0", help="random seed, integer >= 0 (default 0)")
    _add_propagation_flags(p)
    p.add_argument("--format", default="csv",
                   help="csv (default), sqlite3 or mcap (a rosbag2 bag folder; a .mcap or "
                        ".db3 --out writes the single storage file)")
    p.add_argument("--out", required=True,
                   help="the log CSV, or the bag folder (or .mcap / .db3 file), to write")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(run=_run_simulate)


def _sim_options(a: argparse.Namespace) -> SimOptions:
    return SimOptions(
        noise_sigma_db=parse_number("--sigma", a.sigma, low=0.0),
        sensitivity_dbm=parse_number("--sensitivity", a.sensitivity),
        shadowing_db=parse_number("--shadowing", a.shadowing, low=0.0),
        shadowing_corr_m=parse_number("--shadowing-corr", a.shadowing_corr, low=0.0,
                                      strict=True),
        dropout=parse_number("--dropout", a.dropout, low=0.0, high=1.0),
        pose_noise_m=parse_number("--pose-noise", a.pose_noise, low=0.0),
        heading_noise_rad=parse_number("--heading-noise", a.heading_noise, low=0.0),
        laps=parse_int("--laps", a.laps, minimum=1),
        edge_step_m=parse_number("--edge-step", a.edge_step, low=0.0, strict=True),
        turn_step_rad=math.radians(parse_number("--turn-step-deg", a.turn_step_deg,
                                                low=0.0, strict=True)),
    )


def _raytrace_options(a: argparse.Namespace, seed: int) -> RayTraceOptions | None:
    """The ray tracer's options for ``--propagation raytrace`` (checked to run here), or
    None for Friis."""
    if a.propagation not in ("friis", "raytrace"):
        raise InputError("--propagation", "", "friis or raytrace", describe(a.propagation))
    heights = (parse_number("--emitter-height", a.emitter_height, low=0.0, strict=True),
               parse_number("--antenna-height", a.antenna_height, low=0.0, strict=True))
    depth = parse_int("--rt-depth", a.rt_depth, minimum=0)
    samples = parse_int("--rt-samples", a.rt_samples, minimum=1)
    if a.propagation == "friis":
        return None
    require_raytrace()
    return RayTraceOptions(max_depth=depth, samples_per_src=samples, emitter_height_m=heights[0],
                           antenna_height_m=heights[1], seed=seed)


def _run_simulate(a: argparse.Namespace) -> int:
    ex, ey = _emitter_xy(a.emitter)
    pt = parse_number("--pt", a.pt)
    freq = parse_number("--freq", a.freq, low=0.0, strict=True)
    options = _sim_options(a)
    seed = parse_int("--seed", a.seed, minimum=0)
    out = Path(a.out)
    if a.format not in ("csv", *BAG_FORMATS):
        raise InputError("--format", "", "csv, sqlite3 or mcap", describe(a.format))
    if a.format == "csv" and out.is_dir():
        raise InputError("--out", "", "a CSV file path", f"a folder at {out}")
    raytrace = _raytrace_options(a, seed)
    plan = load_plan(a.plan)
    emitter = Emitter(ex, ey, pt_dbm=pt, freq_hz=freq)
    tracer = None
    if raytrace is not None:
        tracer = RayTracer(plan.world, freq_hz=freq, options=raytrace)
        if not a.quiet:
            for note in tracer.notes:
                print(f"note: {note}")
    rows = simulate_log(plan, emitter, options, rng=seed, propagation=tracer)
    if a.format == "csv":
        write_log(rows, out)
    else:
        write_bag(rows, out, storage=a.format)
    if not a.quiet:
        rss = rows["rss_dbm"]
        heard = int((rss == rss).sum())
        print(f"wrote {len(rss)} readings ({heard} received) of {len(plan.robot_ids)} robots, "
              f"{options.laps} lap(s), to {out}")
        if a.format != "csv":
            omni = plan.sensing.antenna == "omni"
            offsets = {r: dict(zip(antenna_ids(omni, len(o)), o))
                       for r, o in zip(plan.robot_ids, plan.antenna_offsets)}
            flags = " ".join(f"--rss-topic '{f}'" for f in rss_topic_flags(offsets))
            print(f"read it with: localize-emitter {out} --pose-topic '/{{robot}}/odom' "
                  f"{flags}")
    return 0


# --- paper ------------------------------------------------------------------------------

def _add_paper(sub: Any) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the seed paper's study (docs/protocol.md)",
        description="Plan the protocol's 8 scenarios (DE, and DE + casadi from the same DE "
        "run), then simulate --trials emitters per scenario (the same emitters everywhere) "
        "and localize each log with the paper's and the robust estimator. Writes "
        "OUT/results.csv, OUT/report.md, four figures and OUT/plans/; finished tasks go to "
        "OUT/tasks.jsonl at once, so a rerun with the same --out resumes.")
    p.add_argument("--trials", default="100", help="emitters per scenario (default 100)")
    p.add_argument("--seed", default="0",
                   help="study seed: planner, emitters and log noise (default 0)")
    add_pool_flags(p)
    p.add_argument("--out", default="paper-study", help="output folder (default ./paper-study)")
    p.add_argument("--weights", action="append", default=[], metavar="CONFIG=W1,W2,W3,W4",
                   help="weights of one shape configuration, e.g. tri,tri,tri,tri=3,1,1,0.5 "
                        "(repeatable; default 2,1,1,0.25 for every configuration)")
    p.add_argument("--maxiter-omni", default="2000",
                   help="DE generations of an omni plan (default 2000)")
    p.add_argument("--maxiter-directional", default="3",
                   help="DE generations of a directional plan (default 3)")
    p.add_argument("--popsize", default="64", help="DE candidates per generation (default 64)")
    p.add_argument("--refine-points", default="1500",
                   help="Sobol points of the casadi refinement (default 1500)")
    p.add_argument("--refine-maxiter", default="60",
                   help="IPOPT iterations of the casadi refinement (default 60)")
    _add_propagation_flags(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(run=_run_paper)


def _paper_weights(items: Sequence[str]) -> dict[str, tuple[float, ...]]:
    out: dict[str, tuple[float, ...]] = {}
    for item in items:
        config, sep, values = item.partition("=")
        config = ",".join(part.strip() for part in config.split(","))
        if not sep or config not in CONFIG_NAMES:
            raise InputError("--weights", "", "CONFIG=W1,W2,W3,W4 with CONFIG one of "
                             + ", ".join(CONFIG_NAMES), describe(item))
        parts = values.split(",")
        if len(parts) != 4:
            raise InputError("--weights", config, "four numbers w1,w2,w3,w4", describe(values))
        out[config] = tuple(parse_number("--weights", v.strip(), low=0.0) for v in parts)
    return out


def _paper_args(a: argparse.Namespace) -> tuple[PaperStudy, int]:
    """The study and the worker count; the first bad flag in this order is reported."""
    trials = parse_int("--trials", a.trials, minimum=1)
    seed = parse_int("--seed", a.seed, minimum=0)
    workers = parse_workers(a.workers)
    budgets = Budgets(maxiter_omni=parse_int("--maxiter-omni", a.maxiter_omni, minimum=1),
                      maxiter_directional=parse_int("--maxiter-directional",
                                                    a.maxiter_directional, minimum=1),
                      popsize=parse_int("--popsize", a.popsize, minimum=5),
                      refine_points=parse_int("--refine-points", a.refine_points, minimum=1),
                      refine_maxiter=parse_int("--refine-maxiter", a.refine_maxiter, minimum=0))
    study = PaperStudy(trials=trials, seed=seed, weights=_paper_weights(a.weights),
                       budgets=budgets, raytrace=_raytrace_options(a, seed))
    return study, workers


class _PaperBars:
    """The paper study's progress bars on stderr: one per stage, the last result after it."""

    def __init__(self) -> None:
        self.bars: dict[str, Any] = {}
        self.successes = 0
        self.trials = 0

    def __call__(self, p: StageProgress) -> None:
        if p.key is None:
            for bar in self.bars.values():
                bar.close()
            self.bars[p.stage] = tqdm(total=p.total, initial=p.done, desc=p.stage,
                                      unit="plan" if p.stage == "plans" else "trial",
                                      file=sys.stderr, dynamic_ncols=True, mininterval=0.5)
            return
        bar = self.bars[p.stage]
        bar.update(1)
        if p.stage == "plans":
            m = p.value["plans"]["de+casadi"]["metrics"]
            bar.set_postfix_str(f"last {p.key[1]}: f {m['f']:.3f}, tau {m['tau']:.3f}")
        else:
            self.successes += bool(p.value["robust"]["success"])
            self.trials += 1
            bar.set_postfix_str(f"robust success {self.successes}/{self.trials} this run")

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()


def _run_paper(a: argparse.Namespace) -> int:
    study, workers = _paper_args(a)
    out = _checked_out(a.out)
    # Connect before touching --out, so a dead scheduler leaves nothing behind.
    with scheduler_client(a.scheduler) as client:
        bars = None if a.quiet else _PaperBars()
        try:
            run = run_paper_study(study, out, workers=workers, scheduler=client, progress=bars)
        finally:
            if bars is not None:
                bars.close()
    if not a.quiet:
        print(f"{run.rows} result rows ({run.tasks_run} tasks run, {run.tasks_resumed} "
              f"resumed) in {run.seconds:.0f} s; wrote {RESULTS_NAME}, {REPORT_NAME}, "
              f"{len(FIGURE_NAMES)} figures and 16 plans to {out}/")
    return 0


# --- sweep ------------------------------------------------------------------------------

def _add_sweep(sub: Any) -> None:
    p = sub.add_parser(
        "sweep", help="plan and score many weight vectors w1-w4 (locally or on Dask)",
        description="For each weight vector (a --grid, or --samples quasi-random points over "
        "[0, 5]^4) and seed: design the plan (DE + casadi), then localize --trials simulated "
        "emitters (the same for every weight vector of a seed) with the robust estimator. "
        "Writes OUT/sweep.csv, OUT/sweep.md (+ sweep.png, best/plan.yaml, best/routes.png); "
        "finished tasks go to OUT/tasks.jsonl at once, so a rerun with the same --out "
        "resumes.")
    add_problem_flags(p)
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--grid", help='weights on a grid: "w1=start:stop:count,w2=value,..."; '
                       "each of w1..w4 at most once, in [0, 10]; weights not named keep "
                       "plan-routes' defaults 2,1,1,0.25")
    which.add_argument("--samples", help="N quasi-random weight vectors (scrambled Halton) "
                       "over [0, 5]^4")
    p.add_argument("--sample-seed", default="0",
                   help="seed of the --samples sequence (default 0)")
    add_pool_flags(p)
    p.add_argument("--out", default="sweep-out", help="output folder (default ./sweep-out)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(run=_run_sweep)


def _sweep_weights(a: argparse.Namespace) -> list[tuple[float, float, float, float]]:
    if a.grid is not None:
        return parse_grid(a.grid)
    n = parse_int("--samples", a.samples, minimum=1)
    if n > MAX_WEIGHT_VECTORS:
        raise InputError("--samples", "", f"an integer in [1, {MAX_WEIGHT_VECTORS}]",
                         describe(a.samples))
    return sample_weights(n, seed=parse_int("--sample-seed", a.sample_seed, minimum=0))


def _sweep_spec(a: argparse.Namespace) -> tuple[SweepSpec, int, Path]:
    """Check every sweep argument and build the study; (spec, workers, out)."""
    weights = _sweep_weights(a)
    budgets = parse_budgets(a)
    workers = parse_workers(a.workers)
    if len(weights) * budgets[0] > MAX_WEIGHT_VECTORS:
        raise InputError("--seeds", "", f"at most {MAX_WEIGHT_VECTORS} tasks (weight vectors "
                         "× seeds)", f"{len(weights)} × {budgets[0]}")
    out = _checked_out(a.out)
    return weight_study(a, tuple(weights), budgets), workers, out


class _SweepBar:
    """The sweep's progress bar on stderr, with the best task so far (None: quiet)."""

    def __init__(self, total: int, rows: list[SweepRow], quiet: bool) -> None:
        self.best = best_row(rows)
        self.bar = None if quiet else tqdm(total=total, initial=len(rows), unit="task",
                                           desc="sweep", file=sys.stderr, dynamic_ncols=True)
        if self.bar is not None and self.best is not None:
            self.bar.set_postfix_str(f"best {format_row(self.best)}")

    def __call__(self, p: TaskProgress) -> None:
        row = SweepRow.from_record(p.key, p.value)
        self.best = best_row([row] if self.best is None else [self.best, row])
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(f"best {format_row(self.best)}")  # type: ignore[arg-type]

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run_sweep(a: argparse.Namespace) -> int:
    spec, workers, out = _sweep_spec(a)
    # Connect before touching --out, so a dead scheduler leaves nothing behind.
    with scheduler_client(a.scheduler) as client:
        store = open_store(spec, out)
        bar = _SweepBar(len(spec.keys()), stored_rows(spec, store), a.quiet)
        try:
            rows = run_sweep(spec, store, workers=workers, scheduler=client, callback=bar)
        finally:
            bar.close()
    write_sweep_csv(rows, out / CSV_NAME)
    written = write_report(spec, rows, out, csv_name=CSV_NAME)
    if not a.quiet:
        top = summarize(rows)[0]
        err = "-" if top.mean_error_m is None else f"{top.mean_error_m:.3f} m"
        print(f"{len(rows)} tasks ({len(spec.weights)} weight vector(s) x {len(spec.seeds)} "
              f"seed(s)); best w = {','.join(f'{v:g}' for v in top.weights)}: success "
              f"{top.success_rate:.1%}, mean error {err}")
        print(f"wrote {CSV_NAME}, {SWEEP_REPORT_NAME} and {len(written) - 1} more files to "
              f"{out}/")
    return 0


# --- the command ------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    """The ``run-study`` parser (its errors are :class:`InputError`)."""
    p = make_parser(PROG, "Validation studies of patrol plans: RF simulation of RSS logs "
                    "(simulate), the seed paper's reproduction (paper), studies of the "
                    "objective's weights (sweep, tune) and of the closed investigation loop "
                    "(investigate).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True,
                           parser_class=type(p))
    _add_simulate(sub)
    _add_paper(sub)
    _add_sweep(sub)
    add_investigate(sub)
    add_tune(sub)
    return p


_PAIR = re.compile(r"^-[0-9.][0-9.eE+-]*,\s*[-+]?[0-9.][0-9.eE+-]*$")


def _join_negative_pairs(argv: Sequence[str]) -> list[str]:
    """``--emitter -3,4`` as ``--emitter=-3,4``: argparse takes ``-3,4`` for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] == "--emitter" and i + 1 < len(argv) and _PAIR.match(argv[i + 1]):
            out.append(f"--emitter={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


def _main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(_join_negative_pairs(argv))
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        return run(args)
    except InputError as exc:
        flag = LOCATED.get(exc.source)
        if flag is None:
            raise
        raise InputError(flag, exc.field, exc.expected, exc.found) from None


main = cli_errors(PROG, flags=FLAGS)(_main)
main.__doc__ = "Entry point of ``run-study``."


if __name__ == "__main__":
    sys.exit(main())
