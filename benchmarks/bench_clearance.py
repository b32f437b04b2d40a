"""Issue 13, exact clearance: route distances of plans, and η's cost by route rule.

``distances PLAN...`` prints, per plan.yaml, each route's distance to the walls and the
distance between every two robots' routes (shapely, on the rings).  ``times`` scores the
same populations (paper map, tri, tri, sq, hex, one core) with the three route rules,
interleaved so that the machine's load falls on all alike, and prints the median time per
candidate: uniform draws over the box, and populations that keep the exact rule (as a
converging search sees them).

    python benchmarks/bench_clearance.py distances plan-out/plan.yaml
    python benchmarks/bench_clearance.py times [--populations 10] [--seed 0]
    python benchmarks/bench_clearance.py paper omni_tri_tri_sq_hex [...]

``paper SCENARIO...`` plans each scenario as ``run-study paper`` does (its budgets, its
rule) and says whether the plans are byte-identical to the committed
``studies/results/paper/plans``.
"""

from __future__ import annotations

import argparse
import itertools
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

from geometry import Sensing, load_map  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from objectives import PatrolObjective, route_distances, route_penalty  # noqa: E402
from objectives.fast import FastEvaluator  # noqa: E402

RULES = {"buffer, no separation (the rule before; run-study paper)": {"clearance_rule": "buffer"},
         "exact, no separation (--allow-crossing)": {},
         "exact, separation 1 m (the default)": {"separation": 1.0}}


def distances(paths: list[str]) -> None:
    for path in paths:
        plan = load_plan(path)
        d = route_distances(list(plan.patrols), plan.world.free)
        print(f"{path}: min wall {d.min_wall:.4f} m (per robot "
              f"{', '.join(f'{w:.4f}' for w in d.wall)}), all inside {bool(d.inside.all())}, "
              f"min between robots {d.min_between:.4f} m")
        for i, j in itertools.combinations(range(len(d.wall)), 2):
            print(f"  robot{i}-robot{j}: {d.between[i, j]:.4f} m")


def times(populations: int, seed: int) -> None:
    world = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    evs = {name: FastEvaluator(PatrolObjective(world, ("tri", "tri", "sq", "hex"),
                                               Sensing.default("omni"), (2, 1, 1, 0.25), 0.5,
                                               **kw)) for name, kw in RULES.items()}
    obj = next(iter(evs.values())).objective
    b = np.array(obj.bounds)
    rng = np.random.default_rng(seed)
    uniform = [rng.uniform(b[:, 0], b[:, 1], (64, obj.dimension)).T for _ in range(populations)]
    kept: list[np.ndarray] = []
    while len(kept) < 64 * populations:
        x = rng.uniform(b[:, 0], b[:, 1])
        x[3::4] = rng.uniform(1.0, 3.0, len(obj.shapes))
        if route_penalty(obj.decode(x), world.free, 0.5) == 0.0:
            kept.append(x)
    feasible = [np.array(kept[k:k + 64]).T for k in range(0, len(kept), 64)]
    print("| population | route rule | median per candidate |\n|---|---|---|")
    for label, pops in (("uniform", uniform), ("feasible", feasible)):
        t: dict[str, list[float]] = {k: [] for k in evs}
        for _ in range(3):
            for x in pops:
                for name, ev in evs.items():
                    t0 = time.perf_counter()
                    ev(x)
                    t[name].append((time.perf_counter() - t0) / x.shape[1] * 1e3)
        for name in evs:
            print(f"| {label} | {name} | {statistics.median(t[name]):.3f} ms |")


def paper(names: list[str]) -> None:
    # studies may import everything; only this subcommand needs them
    from studies.paper.spec import PaperStudy, planner_folder  # noqa: PLC0415
    from studies.paper.tasks import plan_task  # noqa: PLC0415

    study = PaperStudy()
    for name in names:
        out = plan_task(study, ["plan", name])
        for planner, rec in out["plans"].items():
            ref = (ROOT / "studies" / "results" / "paper" / "plans" / name
                   / planner_folder(planner) / "plan.yaml")
            same = rec["yaml"] == ref.read_text()
            print(f"{name} {planner}: {'identical' if same else 'DIFFERENT'} "
                  f"({out['seconds']:.0f} s)", flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="what", required=True)
    d = sub.add_parser("distances")
    d.add_argument("plans", nargs="+")
    t = sub.add_parser("times")
    t.add_argument("--populations", type=int, default=10)
    t.add_argument("--seed", type=int, default=0)
    s = sub.add_parser("paper")
    s.add_argument("scenarios", nargs="+")
    a = p.parse_args()
    if a.what == "distances":
        distances(a.plans)
    elif a.what == "paper":
        paper(a.scenarios)
    else:
        times(a.populations, a.seed)


if __name__ == "__main__":
    main()
