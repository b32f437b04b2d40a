"""Quality against time: exact f reached by DE alone and by DE + a refinement at equal budgets.

For each sensing mode, budget and seed: DE alone runs until the budget; DE + refinement runs
DE until the budget minus the refinement reserve, then refines.  The exact f and τ of each
plan are printed as a markdown table (median over seeds, with min-max), plus the raw rows as
CSV to --csv.  4 robots (tri, tri, sq, hex) on the paper map, weights 1,1,1,1, one worker.

    python benchmarks/bench_planner.py [--budgets 15,30,60] [--seeds 5] [--modes omni,directional]

``--refine casadi`` (default) is the smooth-surrogate refinement (``refine_casadi``), whose
reserve is measured once per mode; ``--refine exact`` is IPOPT on the exact f
(``refine_exact``, omni only), given ``--reserve`` seconds (default 20 % of the budget) as
its own time limit.  ``--clock cpu`` counts the budgets in CPU seconds of this process
(DE stopped by its callback, the refinement by its time limit) instead of wall time: on a
machine shared with other work, wall budgets measure the load.  ``--runs de:60,de+exact:30``
runs only those variant:budget pairs.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine, write_rows_csv  # noqa: E402
from geometry import Sensing, load_map  # noqa: E402
from objectives import PatrolObjective  # noqa: E402
from planner.refine import refine_casadi, refine_exact  # noqa: E402
from planner.search import search_de  # noqa: E402

SHAPES = ("tri", "tri", "sq", "hex")


def run_one(objective: PatrolObjective, budget: float, seed: int, refine: str,
            reserve: float, clock: str) -> dict[str, float]:
    now = time.process_time if clock == "cpu" else time.perf_counter
    t0 = now()
    de_budget = budget - (reserve if refine != "none" else 0.0)
    if clock == "cpu":
        found = search_de(objective, seed=seed, maxiter=100000, popsize=64,
                          stall_generations=10**9,
                          callback=lambda p: time.process_time() - t0 >= de_budget)
    else:
        found = search_de(objective, seed=seed, maxiter=100000, popsize=64,
                          stall_generations=10**9, time_limit=de_budget)
    x, status = found.x, "not run"
    f_de = objective.metrics(x).f
    if refine == "casadi":
        r = refine_casadi(objective, x, seed=seed)
        x, status = r.x, r.status
    elif refine == "exact":
        left = budget - (now() - t0)
        r = refine_exact(objective, x, population=found.population,
                         population_energies=found.population_energies,
                         time_limit=max(left, 0.1) if clock == "cpu" else None)
        x, status = r.x, r.status
    elapsed = now() - t0
    m = objective.metrics(x)
    return {"f": m.f, "f_de": f_de, "tau": m.tau, "seconds": elapsed,
            "generations": found.nit, "status": status}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budgets", default="15,30,60")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--modes", default="omni,directional")
    ap.add_argument("--refine", default="casadi", choices=("casadi", "exact"))
    ap.add_argument("--clock", default="wall", choices=("wall", "cpu"))
    ap.add_argument("--runs", default=None, help="variant:budget pairs, e.g. de:60,de+exact:30")
    ap.add_argument("--reserve", type=float, default=None,
                    help="seconds kept for the refinement (default: casadi measured once "
                         "per mode, exact 20 %% of the budget)")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args()
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    refined = f"de+{args.refine}"
    if args.runs:
        pairs = [(v, float(b)) for v, b in (item.split(":") for item in args.runs.split(","))]
    else:
        pairs = [(v, float(b)) for b in args.budgets.split(",") for v in ("de", refined)]
    rows = []
    print(f"machine: {machine()}; clock: {args.clock}")
    for mode in args.modes.split(","):
        obj = PatrolObjective(world, SHAPES, Sensing.default(mode), (1.0, 1.0, 1.0, 1.0))
        reserve = args.reserve
        if reserve is None and args.refine == "casadi":
            # One refinement from a short search gives the time to keep aside.
            x = search_de(obj, seed=99, maxiter=3, popsize=64).x
            t0 = time.perf_counter()
            refine_casadi(obj, x, seed=99)
            reserve = time.perf_counter() - t0
        for variant, budget in pairs:
            keep = reserve if reserve is not None else 0.2 * budget
            for seed in range(args.seeds):
                r = run_one(obj, budget, seed, "none" if variant == "de" else args.refine,
                            keep, args.clock)
                rows.append({"mode": mode, "budget_s": budget, "seed": seed,
                             "variant": variant, "reserve_s": round(keep, 2), **r})
                print(f"  {mode} {budget:g}s seed {seed} {variant}: "
                      f"f={r['f']:.4f} (DE {r['f_de']:.4f}) tau={r['tau']:.3f} "
                      f"({r['seconds']:.1f} s, "
                      f"{r['generations']} generations)", file=sys.stderr, flush=True)
    if args.csv:
        write_rows_csv(args.csv, rows)
    print("| sensing | budget | variant | median f (min..max) | median tau | median seconds |")
    print("|---|---|---|---|---|---|")
    for mode in args.modes.split(","):
        for variant, budget in pairs:
            sel = [r for r in rows if r["mode"] == mode and r["budget_s"] == budget
                   and r["variant"] == variant]
            fs = [r["f"] for r in sel]
            print(f"| {mode} | {budget:g} s | {variant} | {statistics.median(fs):.4f} "
                  f"({min(fs):.4f}..{max(fs):.4f}) | "
                  f"{statistics.median(r['tau'] for r in sel):.3f} | "
                  f"{statistics.median(r['seconds'] for r in sel):.1f} |")


if __name__ == "__main__":
    main()
