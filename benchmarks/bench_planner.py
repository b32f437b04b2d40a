"""Quality against time: exact f reached by DE alone and by DE + casadi at equal budgets.

For each sensing mode, wall-clock budget and seed: DE alone runs until the budget; DE +
casadi runs DE until the budget minus the refinement reserve, then refines.  The exact f
and τ of each plan are printed as a markdown table (median over seeds, with min-max),
plus the raw rows as CSV to --csv.  4 robots (tri, tri, sq, hex) on the paper map,
weights 1,1,1,1, one worker.

    python benchmarks/bench_planner.py [--budgets 15,30,60] [--seeds 5] [--modes omni,directional]
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from geometry import Sensing, load_map  # noqa: E402
from objectives import PatrolObjective  # noqa: E402
from planner.refine import refine_casadi  # noqa: E402
from planner.search import search_de  # noqa: E402

SHAPES = ("tri", "tri", "sq", "hex")


def run_one(objective: PatrolObjective, budget: float, seed: int, refine: bool,
            reserve: float) -> dict[str, float]:
    t0 = time.perf_counter()
    found = search_de(objective, seed=seed, maxiter=100000, popsize=64,
                      stall_generations=10**9, time_limit=budget - (reserve if refine else 0.0))
    x, status = found.x, "not run"
    if refine:
        r = refine_casadi(objective, x, seed=seed)
        x, status = r.x, r.status
    elapsed = time.perf_counter() - t0
    m = objective.metrics(x)
    return {"f": m.f, "tau": m.tau, "seconds": elapsed, "generations": found.nit,
            "status": status}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budgets", default="15,30,60")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--modes", default="omni,directional")
    ap.add_argument("--reserve", type=float, default=None,
                    help="seconds kept for casadi (default: measured once per mode)")
    ap.add_argument("--csv", default=None)
    args = ap.parse_args()
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    budgets = [float(b) for b in args.budgets.split(",")]
    rows = []
    print(f"machine: {machine()}")
    for mode in args.modes.split(","):
        obj = PatrolObjective(world, SHAPES, Sensing.default(mode), (1.0, 1.0, 1.0, 1.0))
        reserve = args.reserve
        if reserve is None:
            # One refinement from a short search gives the time to keep aside.
            x = search_de(obj, seed=99, maxiter=3, popsize=64).x
            t0 = time.perf_counter()
            refine_casadi(obj, x, seed=99)
            reserve = time.perf_counter() - t0
        for budget in budgets:
            for seed in range(args.seeds):
                for refine in (False, True):
                    r = run_one(obj, budget, seed, refine, reserve)
                    rows.append({"mode": mode, "budget_s": budget, "seed": seed,
                                 "variant": "de+casadi" if refine else "de",
                                 "reserve_s": round(reserve, 2), **r})
                    print(f"  {mode} {budget:g}s seed {seed} {rows[-1]['variant']}: "
                          f"f={r['f']:.4f} tau={r['tau']:.3f} ({r['seconds']:.1f} s)",
                          file=sys.stderr, flush=True)
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    print("| sensing | budget | variant | median f (min..max) | median tau | median seconds |")
    print("|---|---|---|---|---|---|")
    for mode in args.modes.split(","):
        for budget in budgets:
            for variant in ("de", "de+casadi"):
                sel = [r for r in rows if r["mode"] == mode and r["budget_s"] == budget
                       and r["variant"] == variant]
                fs = [r["f"] for r in sel]
                print(f"| {mode} | {budget:g} s | {variant} | {statistics.median(fs):.4f} "
                      f"({min(fs):.4f}..{max(fs):.4f}) | "
                      f"{statistics.median(r['tau'] for r in sel):.3f} | "
                      f"{statistics.median(r['seconds'] for r in sel):.1f} |")


if __name__ == "__main__":
    main()
