"""Where a schedule leaves the map untriangulated: the uncovered area by its distance to ∂M.

    python benchmarks/schedule_uncovered.py PLAN.yaml

Reads a plan.yaml (version 1 or 2) with the map it was planned on, unites T of every phase, and prints τ_schedule and the
uncovered area M \\ ∪ T_phase within 0.5, 1 and 2 m of the walls and obstacles: how much of
what is missing lies in the clearance band that routes may not enter.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import shapely

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from geometry.observations import coverage  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("plan")
    a = p.parse_args(argv)
    plan = load_plan(a.plan)
    world = plan.world
    phases = plan.phases or [plan]
    joint = shapely.union_all([coverage(list(ph.patrols), plan.sensing).joint for ph in phases])
    covered = shapely.intersection(joint, world.free)
    left = shapely.difference(world.free, covered)
    print(f"phases {len(phases)}  free {world.area:.1f} m2  tau_schedule {covered.area / world.area:.3f}"
          f"  uncovered {left.area:.1f} m2")
    edge = world.free.boundary
    for d in (0.5, 1.0, 2.0):
        band = shapely.intersection(world.free, shapely.buffer(edge, d))
        near = shapely.intersection(left, band).area
        print(f"within {d:g} m of walls and obstacles: {near:.1f} m2 uncovered "
              f"({near / left.area:.0%} of the uncovered area) of {band.area:.1f} m2 "
              f"({near / band.area:.0%} of that band)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
