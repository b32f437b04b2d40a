"""Fast exact evaluator: time per candidate, 4 robots (tri, tri, sq, hex) on the paper map.

Scores populations of random candidates (uniform in the objective's box bounds, seeded)
through ``objectives.fast.FastEvaluator`` on one core and prints the median time per
candidate over the populations, as a markdown table with the machine.  Uniform draws
almost never keep every route inside the map, so a second omni row scores feasible
populations (small patrols whose grown routes lie in M, as a converging search sees
them).  Directional sensing is listed only when the fast evaluator supports it.

``--robots 4,8,16`` prints instead, in one run, the CPU time per candidate of the
evaluator the search uses (:func:`planner.search.population_evaluator`: the fast one where
it computes the objective, else the GEOS reference) for each swarm size (shapes tri, tri,
sq, hex repeated), omni and directional, on uniform candidates::

    python benchmarks/bench_fast.py [--populations 20] [--size 64] [--seed 0]
    python benchmarks/bench_fast.py --robots 4,8,16 [--omni-candidates 256]
        [--directional-candidates 8]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")                     # one core

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from geometry import Map, Sensing, load_map  # noqa: E402
from objectives import PatrolObjective  # noqa: E402
from objectives.fast import FastEvaluator  # noqa: E402
from planner.search import population_evaluator  # noqa: E402

SHAPES = ("tri", "tri", "sq", "hex")
TARGET_MS = {"omni": 0.25, "directional": 1.5}


def _feasible(obj: PatrolObjective, fast: FastEvaluator, rng: np.random.Generator,
              size: int) -> np.ndarray:
    """Random candidates with edges of 1-3 m whose grown routes all lie in M (η = 0)."""
    b = np.array(obj.bounds)
    keep: list[np.ndarray] = []
    while sum(len(k) for k in keep) < size:
        x = rng.uniform(b[:, 0], b[:, 1], (512, obj.dimension))
        x[:, 3::4] = rng.uniform(1.0, 3.0, (512, len(obj.shapes)))
        keep.append(x[fast.metrics(x.T)["eta"] == 0.0])
    return np.concatenate(keep)[:size].T


def bench(mode: str, populations: int, size: int, seed: int,
          feasible: bool = False, world: Map | None = None) -> dict[str, float] | None:
    """Time per candidate on ``world`` (default: the paper map), or None if unsupported."""
    if world is None:
        world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    obj = PatrolObjective(world, SHAPES, Sensing.default(mode), (1.0, 1.0, 1.0, 1.0))
    fast = FastEvaluator(obj)
    if not fast.supports:
        return None
    b = np.array(obj.bounds)
    rng = np.random.default_rng(seed)
    if feasible:
        pops = [_feasible(obj, fast, rng, size) for _ in range(populations)]
    else:
        pops = [rng.uniform(b[:, 0], b[:, 1], (size, obj.dimension)).T for _ in range(populations)]
    fast(pops[0])                                   # warm-up (first-call allocations)
    per, share = [], []
    for x in pops:
        t0 = time.perf_counter()
        f = fast(x)
        per.append((time.perf_counter() - t0) / size)
        share.append(float(np.mean(f < 50.0)))      # η = 0 (f >= -10 when feasible)
    q = statistics.quantiles(per, n=10) if len(per) >= 2 else [per[0], per[0]]
    return {"median_ms": 1e3 * statistics.median(per), "p10_ms": 1e3 * q[0],
            "p90_ms": 1e3 * q[-1], "feasible": statistics.mean(share)}


def bench_robots(sizes: list[int], counts: dict[str, int], seed: int) -> None:
    """One markdown row per (swarm size, sensing): CPU ms per candidate, in blocks of 16
    (the search's block size), one core."""
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    print("| robots | sensing | evaluator | candidates | CPU ms per candidate | per robot |")
    print("|---|---|---|---|---|---|")
    for n in sizes:
        shapes = tuple(SHAPES[k % len(SHAPES)] for k in range(n))
        for mode in ("omni", "directional"):
            obj = PatrolObjective(world, shapes, Sensing.default(mode), (2.0, 1.0, 1.0, 0.25),
                                  0.5)
            evaluate = population_evaluator(obj)
            name = "fast" if isinstance(evaluate, FastEvaluator) else "GEOS reference"
            b = np.array(obj.bounds)
            x = np.random.default_rng(seed).uniform(b[:, 0], b[:, 1],
                                                    (counts[mode], obj.dimension)).T
            evaluate(x[:, :min(4, x.shape[1])])          # warm-up
            t0 = time.process_time()
            for k in range(0, x.shape[1], 16):
                evaluate(x[:, k:k + 16])
            ms = (time.process_time() - t0) / x.shape[1] * 1e3
            print(f"| {n} | {mode} | {name} | {x.shape[1]} | {ms:.3f} | {ms / n:.3f} |",
                  flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--populations", type=int, default=20)
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--robots", default=None, help="swarm sizes, e.g. 4,8,16")
    parser.add_argument("--omni-candidates", type=int, default=256)
    parser.add_argument("--directional-candidates", type=int, default=8)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    if args.robots:
        bench_robots([int(v) for v in args.robots.split(",")],
                     {"omni": args.omni_candidates,
                      "directional": args.directional_candidates}, args.seed)
        return
    print("| sensing | populations x size | median per candidate | p10 | p90 | feasible share | target |")
    print("|---|---|---|---|---|---|---|")
    rows = (("omni", "omni, uniform", False), ("omni", "omni, feasible", True),
            ("directional", "directional, uniform", False))
    for mode, label, feasible in rows:
        r = bench(mode, args.populations, args.size, args.seed, feasible)
        if r is None:
            print(f"| {label} | - | not supported (falls back to the reference) | | | | "
                  f"<= {TARGET_MS[mode]} ms |")
            continue
        print(f"| {label} | {args.populations} x {args.size} | {r['median_ms']:.3f} ms | "
              f"{r['p10_ms']:.3f} ms | {r['p90_ms']:.3f} ms | {r['feasible']:.2f} | "
              f"<= {TARGET_MS[mode]} ms |")

if __name__ == "__main__":
    main()
