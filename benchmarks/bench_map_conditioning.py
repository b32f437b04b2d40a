"""Map conditioning: outline vertices and the fast evaluator's time per candidate, raw vs conditioned.

For the paper map, Nav2's depot SLAM map (tests/data/maps) and the synthetic cluttered
site (examples/maps/cluttered_site.yaml), prints the free area, the obstacles, the
outline's vertices and the omni time per candidate (4 robots tri, tri, sq, hex;
``bench_fast.bench``: seeded uniform populations, one core), raw and after
``geometry.maps.condition.condition_map`` (specks below ``--speck-size`` boxed), and
the ratio to the paper map.

    python benchmarks/bench_map_conditioning.py [--populations 6] [--size 64] [--speck-size 1.0]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_fast import bench  # noqa: E402  (sets one thread per library first)
from bench_geometry import machine  # noqa: E402
from geometry import load_map  # noqa: E402
from geometry.maps.condition import condition_map  # noqa: E402

MAPS = {"paper": ROOT / "examples" / "maps" / "paper.yaml",
        "depot": ROOT / "tests" / "data" / "maps" / "depot.yaml",
        "cluttered site": ROOT / "examples" / "maps" / "cluttered_site.yaml"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--populations", type=int, default=6)
    parser.add_argument("--size", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--speck-size", type=float, default=1.0)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    print("| map | outline | free (m2) | obstacles | vertices | conditioning (s) | "
          "per candidate | x paper |")
    print("|---|---|---|---|---|---|---|---|")
    paper_ms = None
    for name, path in MAPS.items():
        raw = load_map(path)
        t0 = time.perf_counter()
        cond, report = condition_map(raw, speck_size=args.speck_size)
        took = time.perf_counter() - t0
        rows = [("raw", raw, report.vertices_before, "-")]
        if raw.resolution is not None:
            rows.append(("conditioned", cond, report.vertices_after, f"{took:.2f}"))
        for label, world, vertices, secs in rows:
            r = bench("omni", args.populations, args.size, args.seed, world=world)
            assert r is not None  # omni is always supported
            ms = r["median_ms"]
            paper_ms = ms if paper_ms is None else paper_ms
            print(f"| {name} | {label} | {world.area:.1f} | {len(world.obstacles)} | {vertices} | "
                  f"{secs} | {ms:.2f} ms | {ms / paper_ms:.1f} |")


if __name__ == "__main__":
    main()
