"""Time to build E_r and T for 4 robots (tri, tri, sq, hex) on the paper map.

Each run draws one random placement (centroids uniform in the map's bounding box,
rotation uniform in [0, 2π/n), edge length uniform in [1 m, bound]) from a seeded
generator and times ``geometry.observations.coverage`` on it: the observation polygons,
every independent pair region, the unions E_r and T.  Prints a markdown table row per
sensing mode, with the machine.

    python benchmarks/bench_geometry.py [--runs-omni 200] [--runs-directional 40] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from geometry import Patrol, Sensing  # noqa: E402
from geometry.maps import load_map  # noqa: E402
from geometry.observations import coverage, observations  # noqa: E402
from geometry.sensing import SHAPE_SIDES, edge_length_bounds  # noqa: E402

SHAPES = ("tri", "tri", "sq", "hex")
PAPER_MAP = Path(__file__).resolve().parents[1] / "examples" / "maps" / "paper.yaml"


def random_swarm(rng: np.random.Generator, bounds: tuple[float, float, float, float],
                 sensing: Sensing) -> list[Patrol]:
    x0, y0, x1, y1 = bounds
    out = []
    for shape in SHAPES:
        lo, hi = edge_length_bounds(shape, sensing.antenna, sensing.range_m)
        out.append(Patrol(shape, (rng.uniform(x0, x1), rng.uniform(y0, y1)),
                          rng.uniform(0, 2 * math.pi / SHAPE_SIDES[shape]), rng.uniform(lo, hi)))
    return out


def write_rows_csv(path: str, rows: list[dict]) -> None:
    """A benchmark's rows as a CSV file, the first row's keys as the header."""
    import csv  # noqa: PLC0415 - only the benchmarks that write CSV need it

    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"numpy {np.__version__}, shapely {shapely.__version__} (GEOS {shapely.geos_version_string})")


def bench(mode: str, runs: int, seed: int) -> dict[str, float]:
    sensing = Sensing.default(mode)
    bounds = load_map(PAPER_MAP).bounds
    rng = np.random.default_rng(seed)
    total, build = [], []
    for _ in range(runs):
        swarm = random_swarm(rng, bounds, sensing)
        t0 = time.perf_counter()
        observations(swarm, sensing)
        t1 = time.perf_counter()
        coverage(swarm, sensing)
        t2 = time.perf_counter()
        build.append(t1 - t0)
        total.append(t2 - t1)
    q = statistics.quantiles(total, n=10)
    return {"median_ms": 1e3 * statistics.median(total), "p10_ms": 1e3 * q[0],
            "p90_ms": 1e3 * q[-1], "obs_ms": 1e3 * statistics.median(build), "runs": runs}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs-omni", type=int, default=200)
    parser.add_argument("--runs-directional", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print("| sensing | runs | median E_r + T | p10 | p90 | of which observation polygons (median) |")
    print("|---|---|---|---|---|---|")
    for mode, runs in (("omni", args.runs_omni), ("directional", args.runs_directional)):
        r = bench(mode, runs, args.seed)
        print(f"| {mode} | {r['runs']} | {r['median_ms']:.2f} ms | {r['p10_ms']:.2f} ms | "
              f"{r['p90_ms']:.2f} ms | {r['obs_ms']:.3f} ms |")


if __name__ == "__main__":
    main()
