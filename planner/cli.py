"""``plan-routes``: design a swarm's patrols on a map and write the files robots load.

A thin translator: it parses and checks every argument before any work starts, calls
:func:`planner.design`, prints a table and a summary, and writes the outputs
(``docs/outputs.md`` describes them).  Bad input ends as one stderr line
``plan-routes: error: ...`` naming the flag and what was expected, exit status 2, nothing
written; Ctrl-C, at any moment, ends as the one line ``plan-routes: interrupted``, exit
status 130.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from geometry import Map, Sensing, coverage, load_map
from geometry.commandline import cli_errors, make_parser, parse_int, parse_number, parse_numbers
from geometry.errors import InputError, describe
from geometry.maps import PAPER_MAP, condition_map
from geometry.sensing import parse_shapes

from .design import DEFAULT_WEIGHTS, REFINEMENTS, DesignOptions, check_fits, design
from .exports import ExportReport, export_plan
from .figure import draw_plan
from .investigate import InvestigationTarget, design_investigation, load_target
from .plan import Plan, rotation_deg, write_plan
from .schedule import DEFAULT_METHOD, METHODS, Schedule, ScheduleOptions
from .search import Progress

__all__ = ["Arguments", "PROG", "main", "parse_args"]

PROG = "plan-routes"
WEIGHT_NAMES = ("w1", "w2", "w3", "w4")
#: Each weight lies in [0, MAX_WEIGHT].
MAX_WEIGHT = 10.0

# The library's keywords, as the flags that set them.
_FLAGS = {
    "DesignOptions.refine": "--refine",
    "search_de.seed": "--seed",
    "search_de.maxiter": "--maxiter",
    "search_de.popsize": "--popsize",
    "search_de.workers": "--workers",
    "check_fits.shapes": "--shapes",
    "parse_shapes.shapes": "--shapes",
    "ScheduleOptions.phases": "--phases",
    "ScheduleOptions.target_tau": "--target-tau",
    "ScheduleOptions.max_phases": "--max-phases",
    "ScheduleOptions.laps": "--laps",
    "ScheduleOptions.speed": "--speed",
    "connect_scheduler.address": "--scheduler",
}

#: The flags that make plan-routes design a schedule of phases (plan.yaml version 2).
SCHEDULE_FLAGS = ("phases", "target_tau", "max_phases", "phase_method", "laps", "speed",
                  "scheduler")


@dataclass(frozen=True)
class Arguments:
    """The checked command line: everything :func:`main` needs to run."""

    world: Map
    sensing: Sensing
    shapes: tuple[str, ...]
    weights: tuple[float, float, float, float]
    clearance: float
    separation: float | None
    options: DesignOptions
    out: Path
    quiet: bool
    map_path: str
    schedule: ScheduleOptions | None = None
    scheduler: str | None = None
    target: InvestigationTarget | None = None


def _parser() -> argparse.ArgumentParser:
    p = make_parser(PROG, "Design patrol routes for a robot swarm that localizes concealed "
                          "radio emitters.")
    p.add_argument("--map", default=str(PAPER_MAP),
                   help="map file: native YAML, ROS map_server YAML or GeoJSON "
                        "(default: the paper's map)")
    p.add_argument("--shapes", default="tri,tri,sq,hex",
                   help="one patrol shape per robot: tri, sq or hex (default tri,tri,sq,hex)")
    p.add_argument("--antenna", default="omni", choices=("omni", "directional"))
    p.add_argument("--gain-dbi", default=None,
                   help="directional antenna peak gain (default 8 dBi; 0 for omni)")
    p.add_argument("--threshold-dbm", default="-30", help="detection threshold (default -30)")
    p.add_argument("--sensing-range", default=None,
                   help="sensing range S_R in metres (default: from Friis at 25 dBm, 1.4 GHz)")
    default_weights = ",".join(f"{w:g}" for w in DEFAULT_WEIGHTS)
    p.add_argument("--weights", default=default_weights,
                   help=f"w1,w2,w3,w4 in [0, {MAX_WEIGHT:g}] (default {default_weights})")
    p.add_argument("--clearance", default="0.5", help="robot clearance in metres (default 0.5)")
    p.add_argument("--separation", default=None,
                   help="distance between routes of different robots, metres "
                        "(default 2 x clearance)")
    p.add_argument("--allow-crossing", action="store_true",
                   help="routes of different robots may cross (the paper's rule: only the "
                        "map constrains them)")
    p.add_argument("--seed", default="0", help="seed of the search (default 0)")
    p.add_argument("--maxiter", default=None,
                   help="most generations of differential evolution (default: by sensing)")
    p.add_argument("--popsize", default="64", help="candidates per generation (default 64)")
    p.add_argument("--workers", default="1", help="processes scoring each generation")
    p.add_argument("--refine", default="casadi", choices=REFINEMENTS,
                   help="local refinement after the global search: casadi (IPOPT on a "
                        "smooth surrogate, the default), exact (IPOPT on the exact f from "
                        "DE's elites, omni only) or none")
    p.add_argument("--phases", default=None,
                   help="a schedule of N phases (placements of the whole swarm, patrolled in "
                        "turn), or auto: the fewest reaching --target-tau (plan.yaml version 2)")
    p.add_argument("--target-tau", default=None,
                   help="tau_schedule that --phases auto aims for, in (0, 1] (default 0.9)")
    p.add_argument("--max-phases", default=None,
                   help="most phases --phases auto tries (default 8); if the target is not "
                        "reached, the best schedule is written with a warning")
    p.add_argument("--phase-method", default=None, choices=METHODS,
                   help=f"how phases are chosen (default {DEFAULT_METHOD})")
    p.add_argument("--laps", default=None, help="laps per phase (default 1)")
    p.add_argument("--speed", default=None, help="driving speed in m/s (default 0.5)")
    p.add_argument("--scheduler", default=None,
                   help="Dask scheduler address for the voronoi cells (default: --workers)")
    p.add_argument("--investigate", default=None, metavar="ESTIMATE.json",
                   help="plan a second look: place the swarm so that its next fix inside this "
                        "estimate (one localize-emitter --json object) is most precise")
    p.add_argument("--out", default="plan-out", help="output folder (default ./plan-out)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    return p


def _weights(text: str) -> tuple[float, float, float, float]:
    """``--weights``: four numbers, each in [0, MAX_WEIGHT], named w1..w4 when wrong."""
    values = parse_numbers("--weights", text, 4, names=WEIGHT_NAMES)
    parts = [p.strip() for p in str(text).split(",")]
    for name, value, part in zip(WEIGHT_NAMES, values, parts):
        if not 0.0 <= value <= MAX_WEIGHT:
            raise InputError("--weights", name, f"a number in [0, {MAX_WEIGHT:g}]",
                             describe(part))
    return (values[0], values[1], values[2], values[3])


def _optional_number(flag: str, text: str | None, **bounds: float | bool) -> float | None:
    return None if text is None else parse_number(flag, text, **bounds)


def _schedule(a: argparse.Namespace) -> ScheduleOptions | None:
    """The schedule flags, checked; None when none is given (a single placement)."""
    if all(getattr(a, name) is None for name in SCHEDULE_FLAGS):
        return None
    phases = None
    if a.phases is not None and str(a.phases).strip().lower() != "auto":
        try:
            phases = parse_int("--phases", a.phases, minimum=1)
        except InputError:
            raise InputError("--phases", "", "auto or an integer >= 1",
                             describe(a.phases)) from None
    target = 0.9
    if a.target_tau is not None:
        target = parse_number("--target-tau", a.target_tau, low=0.0, strict=True)
        if target > 1.0:
            raise InputError("--target-tau", "", "a number in (0, 1]", describe(a.target_tau))
    max_phases = 8 if a.max_phases is None else parse_int("--max-phases", a.max_phases,
                                                          minimum=1)
    laps = 1 if a.laps is None else parse_int("--laps", a.laps, minimum=1)
    speed = 0.5 if a.speed is None else parse_number("--speed", a.speed, low=0.0, strict=True)
    return ScheduleOptions(phases=phases, method=a.phase_method or DEFAULT_METHOD,
                           target_tau=target, max_phases=max_phases, laps=laps, speed=speed)


def parse_args(argv: Sequence[str] | None = None) -> Arguments:
    """Parse and check the command line; raises InputError on any bad argument."""
    a = _parser().parse_args(argv)
    shapes = parse_shapes(a.shapes)
    weights = _weights(a.weights)
    gain = _optional_number("--gain-dbi", a.gain_dbi, low=0.0,
                            strict=a.antenna == "directional")
    if a.antenna == "omni" and gain not in (None, 0.0):
        raise InputError("--gain-dbi", "", "0 (or nothing) with --antenna omni",
                         describe(a.gain_dbi))
    threshold = parse_number("--threshold-dbm", a.threshold_dbm)
    range_m = _optional_number("--sensing-range", a.sensing_range, low=0.0, strict=True)
    clearance = parse_number("--clearance", a.clearance, low=0.0)
    separation = _optional_number("--separation", a.separation, low=0.0)
    if a.allow_crossing and separation is not None:
        raise InputError("--allow-crossing", "", "no --separation with it",
                         f"--separation {a.separation}")
    if a.allow_crossing:
        separation = 0.0
    seed = parse_int("--seed", a.seed, minimum=0)
    maxiter = None if a.maxiter is None else parse_int("--maxiter", a.maxiter, minimum=1)
    popsize = parse_int("--popsize", a.popsize, minimum=5)
    workers = parse_int("--workers", a.workers, minimum=1)
    schedule = _schedule(a)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")

    world = load_map(a.map)
    # A raster map is planned on its conservative outline (docs/contracts.md, Map).
    world, _ = condition_map(world, speck_size=2.0 * clearance)
    sensing = Sensing.default(a.antenna, gain_dbi=gain, threshold_dbm=threshold,
                              range_m=range_m)
    if range_m is None and not math.isfinite(sensing.range_m):
        raise InputError("--sensing-range", "", "a finite range", describe(sensing.range_m))
    check_fits(shapes, world, sensing, clearance, map_name=str(a.map))
    target = None
    if a.investigate is not None:
        if schedule is not None:
            raise InputError("--investigate", "", "a single placement (no --phases, "
                             "--target-tau, --max-phases, --phase-method, --laps, --speed "
                             "or --scheduler with it)", "schedule flags")
        if a.refine == "exact":
            raise InputError("--refine", "", "casadi or none with --investigate", "exact")
        target = load_target(a.investigate, world)
    # plan-routes records the search's wall time (search.seconds, docs/contracts.md).
    options = DesignOptions(seed=seed, maxiter=maxiter, popsize=popsize, workers=workers,
                            refine=a.refine, record_seconds=True)
    return Arguments(world=world, sensing=sensing, shapes=shapes, weights=weights,
                     clearance=clearance, separation=separation, options=options, out=out,
                     quiet=a.quiet, map_path=a.map, schedule=schedule,
                     scheduler=a.scheduler, target=target)


def _table(plan: Plan) -> str:
    """Each robot's patrol and region, then the swarm's metrics."""
    m = plan.metrics
    area = plan.world.area
    lines = [f"{'robot':<8} {'shape':<5} {'centroid (m)':>17} {'rot(deg)':>8} {'edge(m)':>8} "
             f"{'E_r (m2)':>9} {'E_r in M':>8}"]
    cov = coverage([r.patrol for r in plan.robots], plan.sensing)
    for r, region in zip(plan.robots, cov.explicit):
        p = r.patrol
        share = region.intersection(plan.world.free).area / area
        lines.append(f"{r.id:<8} {p.shape:<5} ({p.centroid[0]:7.2f},{p.centroid[1]:7.2f}) "
                     f"{rotation_deg(p):8.2f} "
                     f"{p.edge_length:8.2f} {region.area:9.1f} {100 * share:7.1f}%")
    lines.append(f"swarm: f={m.f:.4f}  alpha={m.alpha:.3f}  beta={m.beta:.3f}  "
                 f"gamma={m.gamma:.3f}  delta={m.delta:.3f}  eta={m.eta:.3g}  tau={m.tau:.3f}")
    return "\n".join(lines)


def _write_outputs(plan: Plan, out: Path) -> tuple[list[Path], ExportReport]:
    """plan.yaml, routes.png and every export, each written atomically."""
    out.mkdir(parents=True, exist_ok=True)
    written = [write_plan(plan, out / "plan.yaml")]
    draw_plan(plan, out / "routes.png")
    written.append(out / "routes.png")
    report = export_plan(plan, out)
    written += list(report.files)
    return written, report


def _schedule_table(schedule: Schedule) -> str:
    """One line per phase, then the schedule's coverage and mission time."""
    lines = [f"{'phase':<6} {'tau':>6} {'f':>9}  centre (m)"]
    for k, plan in enumerate(schedule.phases):
        c = [sum(r.patrol.centroid[i] for r in plan.robots) / len(plan.robots) for i in (0, 1)]
        lines.append(f"{k:<6} {plan.metrics.tau:6.3f} {plan.metrics.f:9.4f}  "
                     f"({c[0]:7.2f},{c[1]:7.2f})")
    lines.append(f"schedule: {schedule.method}, {len(schedule.phases)} phases, "
                 f"tau_schedule={schedule.tau:.3f} (target {schedule.target_tau:g}), "
                 f"{schedule.laps} lap(s) at {schedule.speed:g} m/s: "
                 f"{schedule.duration_s:.0f} s")
    return "\n".join(lines)


def _run_schedule(args: Arguments) -> int:
    """``plan-routes`` with schedule flags: plan.yaml version 2 and the mission exports."""
    # Schedules only: their exports and figure are not loaded for a single placement.
    from geometry.atomic import atomic_write_text  # noqa: PLC0415
    from .mission_exports import export_schedule  # noqa: PLC0415
    from .schedule import dump_schedule, plan_schedule  # noqa: PLC0415
    from .schedule_figure import draw_schedule  # noqa: PLC0415

    if args.schedule is None:
        raise RuntimeError("no schedule options")
    schedule = plan_schedule(args.world, args.shapes, args.sensing, args.weights,
                             clearance=args.clearance, separation=args.separation,
                             options=args.options, schedule=args.schedule,
                             scheduler=args.scheduler)
    args.out.mkdir(parents=True, exist_ok=True)
    written = [atomic_write_text(args.out / "plan.yaml", dump_schedule(schedule)),
               draw_schedule(schedule, args.out / "routes.png")]
    report = export_schedule(schedule, args.out)
    written += list(report.files)
    if not args.quiet:
        print(_schedule_table(schedule))
        for note in report.notes:
            print(f"note: {note}")
        print(f"wrote {len(written)} files to {args.out}/")
    for note in schedule.notes:
        print(f"{PROG}: warning: {note}", file=sys.stderr)
    if any(p.metrics.eta > 0 for p in schedule.phases):
        print(f"{PROG}: warning: some route comes closer than {args.clearance:g} m to a wall "
              f"or obstacle, or leaves the map; raise --maxiter or --popsize", file=sys.stderr)
    return 0


@cli_errors(PROG, flags=_FLAGS)
def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``plan-routes``."""
    args = parse_args(argv)
    for note in args.world.notes:
        print(f"{PROG}: note: {note}", file=sys.stderr)
    if args.schedule is not None:
        return _run_schedule(args)
    bar = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm  # noqa: PLC0415 - only on a terminal
        bar = tqdm(total=None, unit="gen", desc="search", file=sys.stderr, leave=False)

    def progress(p: Progress) -> None:
        if bar is not None:
            bar.total = p.maxiter
            bar.update(1)
            bar.set_postfix(best=f"{p.best_f:.4f}")

    try:
        if args.target is not None:
            result = design_investigation(args.world, args.shapes, args.sensing, args.target,
                                          clearance=args.clearance,
                                          separation=args.separation, options=args.options,
                                          callback=progress)
        else:
            result = design(args.world, args.shapes, args.sensing, args.weights,
                            clearance=args.clearance, separation=args.separation,
                            options=args.options, callback=progress)
    finally:
        if bar is not None:
            bar.close()
    plan = result.plan
    written, report = _write_outputs(plan, args.out)
    if not args.quiet:
        print(_table(plan))
        print(result.summary())
        if plan.investigates is not None:
            inv = plan.investigates
            print(f"investigation of {inv['source']}: expected precision "
                  f"{inv['expected_precision']:.3f}, {100 * inv['covered']:.0f} % of the "
                  f"estimate's weight where a fix within about {inv['resolution_m']:g} m is "
                  f"likely (region {args.target.region.area:.1f} m2)")
        for note in report.notes:
            print(f"note: {note}")
        print(f"wrote {len(written)} files to {args.out}/")
    if plan.metrics.eta > 0:
        # Still written: the user may want to see it.  But a robot should not drive it.
        print(f"{PROG}: warning: some route comes closer than {args.clearance:g} m to a "
              f"wall or obstacle, leaves the map, or comes closer than the separation to "
              f"another robot's route (eta = {plan.metrics.eta:.3f}); raise --maxiter or "
              f"--popsize, or loosen --clearance or --separation", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
