"""Schedules of phases: τ_schedule against the number of phases, and planning time, for the
voronoi and residual methods; and the evaluator's per-candidate cost against the swarm size.

Run from the repository root, e.g.::

    python benchmarks/bench_schedule.py schedule --map examples/maps/rooms_site.yaml \\
        --phases 1,2,4,6,8 --maxiter 150 --workers 2
    python benchmarks/bench_schedule.py robots --map examples/maps/paper.yaml

``schedule`` prints one markdown row per (method, phases): τ_schedule, the phases' mean τ,
whether every route is feasible (η = 0) and the wall time.  The residual method is
incremental, so one run of the largest count gives every smaller count as its prefix (the
time of a prefix is when its last phase was done).  ``robots`` times
:class:`objectives.FastEvaluator` on random candidates for 4, 8 and 16 robots (shapes
tri, tri, sq, hex repeated), in wall time or, with ``--clock cpu``, in this process's CPU
time; ``--baseline ROOT`` also times another checkout's evaluator (e.g. main's, unpacked
by ``mkdir /tmp/main && git archive main | tar -x -C /tmp/main``) in turn with this one,
in the same process, so that the ratio between them holds on a shared machine whose load
makes separate runs incomparable::

    python benchmarks/bench_schedule.py robots --map examples/maps/paper.yaml \\
        --clock cpu --repeat 10 --baseline /tmp/main

Results are in ``benchmarks/RESULTS.md`` ("Issue 13: schedules").
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time

import numpy as np

from geometry import InputError, Sensing, load_map
from geometry.maps import condition_map
from objectives import FastEvaluator, PatrolObjective
from planner import schedule as schedule_module
from planner.design import DEFAULT_WEIGHTS, DesignOptions
from planner.schedule import ScheduleOptions, plan_schedule, schedule_tau

SHAPES = ("tri", "tri", "sq", "hex")


def _row(name: str, method: str, n: int, plans: list, seconds: float) -> str:
    tau = schedule_tau(plans)
    mean = float(np.mean([p.metrics.tau for p in plans]))
    feasible = all(p.metrics.eta == 0 for p in plans)
    return (f"| {name} | {method} | {n} | {tau:.3f} | {mean:.3f} | "
            f"{'yes' if feasible else 'no'} | {seconds:.0f} |")


def bench_schedule(args: argparse.Namespace) -> None:
    # As plan-routes plans it: a raster map on its conditioned outline.
    world, _ = condition_map(load_map(args.map), speck_size=1.0)
    name = args.name or args.map.rsplit("/", 1)[-1]
    counts = [int(c) for c in args.phases.split(",")]
    options = DesignOptions(seed=args.seed, maxiter=args.maxiter, popsize=args.popsize,
                            workers=args.workers, refine="none")
    print(f"{name}: free area {world.area:.0f} m2, shapes {','.join(SHAPES)}, "
          f"maxiter {args.maxiter}, popsize {args.popsize}, workers {args.workers}")
    print("| map | method | phases | tau_schedule | mean phase tau | eta = 0 | seconds |")
    print("|---|---|---|---|---|---|---|")
    for method in args.methods.split(","):
        if method == "residual":
            stamps: list[float] = []
            design_phase = schedule_module._design_phase

            def timed(job: object) -> object:
                out = design_phase(job)
                stamps.append(time.perf_counter())
                return out

            # Residual phases are designed in this process, one after another: the time
            # of the first n phases is when the n-th design returned.
            schedule_module._design_phase = timed
            t0 = time.perf_counter()
            try:
                s = plan_schedule(world, SHAPES, Sensing.default("omni"), DEFAULT_WEIGHTS,
                                  options=options,
                                  schedule=ScheduleOptions(phases=max(counts), method=method))
            finally:
                schedule_module._design_phase = design_phase
            # Prefixes in planning order (the schedule is reordered for transits).
            planned = sorted(s.phases, key=lambda p: p.seed)
            for n in counts:
                if n <= len(planned):
                    print(_row(name, method, n, planned[:n], stamps[n - 1] - t0), flush=True)
            continue
        for n in counts:
            t0 = time.perf_counter()
            s = plan_schedule(world, SHAPES, Sensing.default("omni"), DEFAULT_WEIGHTS,
                              options=options, schedule=ScheduleOptions(phases=n, method=method))
            print(_row(name, method, n, list(s.phases), time.perf_counter() - t0), flush=True)


_TOOLKIT = ("geometry", "objectives", "planner", "localize", "studies")


def _baseline_evaluator(root: str, map_path: str, shapes: tuple[str, ...]) -> object:
    """The FastEvaluator of another checkout at ``root`` (e.g. a ``git worktree`` of main),
    loaded beside this one: its modules are imported under the same names, then this
    checkout's modules are put back, and the baseline's objects keep their own."""
    ours = {k: m for k, m in sys.modules.items() if k.split(".")[0] in _TOOLKIT}
    for k in ours:
        del sys.modules[k]
    sys.path.insert(0, root)
    try:
        geometry = importlib.import_module("geometry")
        maps = importlib.import_module("geometry.maps")
        objectives = importlib.import_module("objectives")
        world, _ = maps.condition_map(geometry.load_map(map_path), speck_size=1.0)
        objective = objectives.PatrolObjective(world, shapes, geometry.Sensing.default("omni"),
                                               DEFAULT_WEIGHTS, 0.5)
        try:
            return objectives.FastEvaluator(objective)
        except ValueError as exc:               # the baseline's own InputError
            return exc
    finally:
        sys.path.remove(root)
        for k in [k for k in sys.modules if k.split(".")[0] in _TOOLKIT]:
            del sys.modules[k]
        sys.modules.update(ours)


def _ms_per_candidate(evaluators: dict[str, object], x: np.ndarray, args: argparse.Namespace
                      ) -> dict[str, np.ndarray]:
    """Time per candidate of each evaluator in each repeat, the evaluators taking turns
    (so that a shared machine's load falls on all of them alike)."""
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    times: dict[str, list[float]] = {name: [] for name in evaluators}
    for name, fast in evaluators.items():
        fast(x[:, :16])  # warm up
    for rep in range(args.repeat):
        turn = list(evaluators.items())
        for name, fast in (turn if rep % 2 == 0 else turn[::-1]):
            t0 = clock()
            for k in range(0, x.shape[1], 16):
                fast(x[:, k:k + 16])
            times[name].append((clock() - t0) / x.shape[1] * 1e3)
    return {name: np.array(t) for name, t in times.items()}


def bench_robots(args: argparse.Namespace) -> None:
    world, _ = condition_map(load_map(args.map), speck_size=1.0)
    sensing = Sensing.default("omni")
    extra = (" baseline ms per candidate | this / baseline (median of the repeats' ratios) |"
             if args.baseline else "")
    print("| robots | shapes (repeated) | edges | ms per candidate | ms per candidate per robot |"
          + extra)
    print("|---|---|---|---|---|" + ("---|---|" if args.baseline else ""))
    for n, pattern in ((4, SHAPES), (8, SHAPES), (16, SHAPES), (16, ("tri", "tri", "sq", "tri"))):
        shapes = tuple(pattern[k % 4] for k in range(n))
        edges = sum({"tri": 3, "sq": 4, "hex": 6}[s] for s in shapes)
        objective = PatrolObjective(world, shapes, sensing, DEFAULT_WEIGHTS, 0.5)
        try:
            evaluators = {"this": FastEvaluator(objective)}
        except InputError as exc:
            print(f"| {n} | {','.join(pattern)} | {edges} | refused: {exc} | |", flush=True)
            continue
        base = _baseline_evaluator(args.baseline, args.map, shapes) if args.baseline else None
        if base is not None and not isinstance(base, Exception):
            evaluators["baseline"] = base
        lo, hi = np.array(objective.bounds).T
        rng = np.random.default_rng(0)
        x = lo[:, None] + (hi - lo)[:, None] * rng.random((len(lo), args.candidates))
        times = _ms_per_candidate(evaluators, x, args)
        ms = times["this"].min()
        row = f"| {n} | {','.join(pattern)} | {edges} | {ms:.3f} | {ms / n:.3f} |"
        if "baseline" in times:
            # Paired ratios: a repeat's load falls on both evaluators alike, whereas the
            # best times may come from different moments of the machine's load.
            ratio = float(np.median(times["this"] / times["baseline"]))
            row += f" {times['baseline'].min():.3f} | {ratio:.3f} |"
        elif args.baseline:
            row += " refused | |"
        print(row, flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    s = sub.add_parser("schedule")
    s.add_argument("--map", required=True)
    s.add_argument("--name", default=None)
    s.add_argument("--methods", default="voronoi,residual")
    s.add_argument("--phases", default="1,2,4,6,8")
    s.add_argument("--maxiter", type=int, default=150)
    s.add_argument("--popsize", type=int, default=64)
    s.add_argument("--workers", type=int, default=2)
    s.add_argument("--seed", type=int, default=0)
    r = sub.add_parser("robots")
    r.add_argument("--map", required=True)
    r.add_argument("--candidates", type=int, default=256)
    r.add_argument("--repeat", type=int, default=3)
    r.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    r.add_argument("--baseline", default=None,
                   help="another checkout's root, timed in turn with this one")
    a = p.parse_args()
    (bench_schedule if a.what == "schedule" else bench_robots)(a)


if __name__ == "__main__":
    main()
