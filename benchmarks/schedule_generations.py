"""τ_schedule of one voronoi partition at generation checkpoints of its phase designs.

Usage: python benchmarks/schedule_generations.py [--map M] [--phases N] [--maxiter G]
       [--popsize P] [--checkpoints 30,60,90,120,150] [--workers W]

Designs one phase per centroidal Voronoi cell (as ``plan-routes --phases N`` does: the
cell grown by half the sensing range, a feasible start population, seed = cell index, no
refinement) and records each design's best candidate at every checkpoint generation; prints
the union's τ_schedule at each checkpoint (phases whose candidate breaks the route rules
left out), the CPU seconds of each design, and each cell's best f at the checkpoints.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import time

import numpy as np
import shapely

from geometry import Sensing
from geometry.maps import load_map
from geometry.observations import coverage
from objectives import PatrolObjective
from planner import schedule as S
from planner.design import DesignOptions, design, separation_for
from planner.partition import voronoi_cells
from planner.transit import TransitSpace

SHAPES = ("tri", "tri", "sq", "hex")
WEIGHTS = (2.0, 1.0, 1.0, 0.25)


def _design_cell(args: tuple) -> tuple[int, dict | None]:
    k, cell, a = args
    world = load_map(a.map)
    sens = Sensing.default("omni")
    reach = S.drivable(world, TransitSpace.build(world, 0.5))
    sep = separation_for(0.5, None)
    opts = DesignOptions(maxiter=a.maxiter, popsize=a.popsize, refine="none", init="feasible",
                         seed=k)
    job = S._job(world, shapely.buffer(cell, 0.5 * sens.range_m), SHAPES, sens, WEIGHTS, 0.5,
                 sep, opts, reach)
    if job is None:
        return k, None
    marks = set(a.checkpoints)
    snaps: dict[int, tuple[np.ndarray, float]] = {}

    def keep(p) -> None:
        if p.nit in marks:
            snaps[p.nit] = (np.array(p.x), p.best_f)

    t = time.process_time()
    design(job.region, job.shapes, sens, job.weights, clearance=0.5, separation=sep,
           options=job.options, callback=keep)
    cpu = time.process_time() - t
    obj = PatrolObjective(job.region, job.shapes, sens, job.weights, 0.5, sep, "exact")
    out = {g: (shapely.to_wkb(coverage(obj.decode(x), sens).joint), f, obj.metrics(x).eta)
           for g, (x, f) in snaps.items()}
    return k, {"snaps": out, "cpu": cpu}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--map", default="examples/maps/cluttered_site.yaml")
    p.add_argument("--phases", type=int, default=14)
    p.add_argument("--maxiter", type=int, default=150)
    p.add_argument("--popsize", type=int, default=32)
    p.add_argument("--checkpoints", default="30,60,90,120,150")
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args()
    a.checkpoints = [int(c) for c in a.checkpoints.split(",")]
    world = load_map(a.map)
    cells = voronoi_cells(world, a.phases, seed=0).cells
    with cf.ProcessPoolExecutor(a.workers) as ex:
        res = dict(ex.map(_design_cell, [(k, c, a) for k, c in enumerate(cells)]))
    done = {k: v for k, v in res.items() if v is not None}
    print("| generation | " + " | ".join(map(str, a.checkpoints)) + " |")
    taus = []
    for g in a.checkpoints:
        joints = [shapely.from_wkb(v["snaps"][g][0]) for v in done.values()
                  if g in v["snaps"] and v["snaps"][g][2] == 0.0]
        taus.append(shapely.intersection(shapely.union_all(joints), world.free).area
                    / world.free.area)
    print(f"| τ_schedule of the {len(done)} phases | "
          + " | ".join(f"{t:.3f}" for t in taus) + " |")
    cpu = [v["cpu"] for v in done.values()]
    print(f"CPU s per design: {np.round(cpu, 1).tolist()} (total {sum(cpu):.0f})")
    for k, v in sorted(done.items()):
        print(k, "best f:", [round(v["snaps"][g][1], 4) for g in a.checkpoints
                             if g in v["snaps"]])


if __name__ == "__main__":
    main()
