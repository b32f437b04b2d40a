"""Refinement of converged DE results on the four omni protocol scenarios.

Two steps, so that the refinement can be measured again without rerunning DE:

    python benchmarks/bench_refine.py converge --seeds 5 --cache /tmp/de_converged.npz
    python benchmarks/bench_refine.py refine --cache /tmp/de_converged.npz [--method exact]

``converge`` runs DE to its stall rule (plan-routes' defaults: popsize 64, 2000 generations
at most, 150 stalled generations) for each scenario (tri×4, sq×4, hex×4, tri,tri,sq,hex on
the paper map, omni, default weights 2,1,1,0.25, clearance 0.5 m, separation 1 m, exact
clearance rule: the objective ``planner.design`` builds) and seed, and stores the best x, its
f and DE's last population.  ``refine`` refines each stored result and prints, per scenario,
how often the exact f went down and by how much (median and range of Δf = f_refined − f_DE),
plus the raw rows to --csv.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine, write_rows_csv  # noqa: E402
from geometry import Sensing, load_map  # noqa: E402
from objectives import PatrolObjective  # noqa: E402
from planner.design import DEFAULT_WEIGHTS, separation_for  # noqa: E402
from planner.search import search_de  # noqa: E402

CONFIGS = (("tri", "tri", "tri", "tri"), ("sq", "sq", "sq", "sq"),
           ("hex", "hex", "hex", "hex"), ("tri", "tri", "sq", "hex"))


def objective_for(shapes: tuple[str, ...]) -> PatrolObjective:
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    return PatrolObjective(world, shapes, Sensing.default("omni"), DEFAULT_WEIGHTS, 0.5,
                           separation_for(0.5, None), "exact")


def converge(args: argparse.Namespace) -> None:
    store: dict[str, np.ndarray] = {}
    print(f"machine: {machine()}")
    for c in (int(k) for k in args.configs.split(",")):
        shapes = CONFIGS[c]
        obj = objective_for(shapes)
        for seed in range(args.seeds):
            t0 = time.process_time()
            found = search_de(obj, seed=seed, maxiter=2000, popsize=64)
            cpu = time.process_time() - t0
            key = f"{c}_{seed}"
            store[f"x_{key}"] = found.x
            store[f"fun_{key}"] = np.array(found.fun)
            store[f"pop_{key}"] = found.population
            store[f"popf_{key}"] = found.population_energies
            store[f"nit_{key}"] = np.array(found.nit)
            store[f"cpu_{key}"] = np.array(cpu)
            print(f"{','.join(shapes)} seed {seed}: f={found.fun:.6f} nit={found.nit} "
                  f"cpu={cpu:.1f}s {found.message}", flush=True)
            np.savez(args.cache, **store)


def refine(args: argparse.Namespace) -> None:
    from planner.refine import refine_exact  # noqa: PLC0415 - the code under test

    data: dict[str, np.ndarray] = {}
    for path in args.cache.split(","):
        data.update(dict(np.load(path)))
    rows = []
    print(f"machine: {machine()}")
    for c, shapes in enumerate(CONFIGS):
        obj = objective_for(shapes)
        for seed in range(args.seeds):
            key = f"{c}_{seed}"
            if f"x_{key}" not in data:
                continue
            x = data[f"x_{key}"]
            t0 = time.process_time()
            r = refine_exact(obj, x, population=data[f"pop_{key}"],
                             population_energies=data[f"popf_{key}"],
                             elites=args.elites, max_iter=args.max_iter,
                             rounds=args.rounds, radius=args.radius,
                             polish_fev=args.polish_fev)
            cpu = time.process_time() - t0
            eta = obj.metrics(r.x).eta
            rows.append({"shapes": ",".join(shapes), "seed": seed, "f_de": r.fun_start,
                         "f_refined": r.fun, "delta_f": r.fun - r.fun_start,
                         "improved": r.improved, "eta": eta, "cpu_s": cpu,
                         "message": r.message})
            print(f"{','.join(shapes)} seed {seed}: {r.fun_start:.6f} -> {r.fun:.6f} "
                  f"(Δ {r.fun - r.fun_start:.2e}, η {eta:g}, {cpu:.1f} s) {r.message}",
                  flush=True)
    if args.csv:
        write_rows_csv(args.csv, rows)
    print("| scenario | lowered | median Δf | Δf range (min..max) | median CPU s |")
    print("|---|---|---|---|---|")
    for shapes in CONFIGS:
        sel = [r for r in rows if r["shapes"] == ",".join(shapes)]
        if not sel:
            continue
        d = [r["delta_f"] for r in sel]
        print(f"| omni {','.join(shapes)} | {sum(r['improved'] for r in sel)}/{len(sel)} | "
              f"{statistics.median(d):.2e} | {min(d):.2e}..{max(d):.2e} | "
              f"{statistics.median(r['cpu_s'] for r in sel):.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=("converge", "refine"))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--cache", default="de_converged.npz",
                    help="the store (refine: several, comma-separated)")
    ap.add_argument("--configs", default="0,1,2,3",
                    help="converge: which scenarios, by index into CONFIGS, in this order")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--elites", type=int, default=4)
    ap.add_argument("--max-iter", type=int, default=50)
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--radius", type=float, default=2.0)
    ap.add_argument("--polish-fev", type=int, default=3000)
    args = ap.parse_args()
    (converge if args.step == "converge" else refine)(args)


if __name__ == "__main__":
    main()
