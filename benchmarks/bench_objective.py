"""Objective evaluation time per candidate: 4 robots (tri, tri, sq, hex) on the paper map.

Scores populations of 64 random candidates (uniform in the planner's box bounds, seeded)
through ``PatrolObjective`` with scipy's vectorised contract, on one core, and prints the
median time per candidate over several populations, omni and directional.

    python benchmarks/bench_objective.py [--populations 5] [--size 64] [--seed 0]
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

from bench_geometry import machine  # noqa: E402
from geometry import Sensing, load_map  # noqa: E402
from objectives import PatrolObjective  # noqa: E402

TARGET_MS = {"omni": 0.25, "directional": 1.5}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--populations", type=int, default=5)
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    print(f"machine: {machine()}")
    print("| sensing | populations x size | median per candidate | target (issue 3) |")
    print("|---|---|---|---|")
    for mode in ("omni", "directional"):
        obj = PatrolObjective(world, ("tri", "tri", "sq", "hex"), Sensing.default(mode),
                              (1.0, 1.0, 1.0, 1.0))
        b = np.array(obj.bounds)
        rng = np.random.default_rng(args.seed)
        per = []
        for _ in range(args.populations):
            x = rng.uniform(b[:, 0], b[:, 1], (args.size, obj.dimension)).T
            t0 = time.perf_counter()
            obj(x)
            per.append((time.perf_counter() - t0) / args.size)
        print(f"| {mode} | {args.populations} x {args.size} | "
              f"{1e3 * statistics.median(per):.2f} ms | <= {TARGET_MS[mode]} ms |")


if __name__ == "__main__":
    main()
