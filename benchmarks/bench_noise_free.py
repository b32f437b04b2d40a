"""Noise-free accuracy of both estimators at emitters inside each robot's explicit region.

Two robots on a 40 m x 30 m map (the set-up of tests/test_localize_cli.py), 25 emitters drawn
uniformly inside each E_r (seed 0), noise-free logs (sigma 0), one lap.  Prints, per antenna,
robot and estimator, how many are found within 0.15 m, the median and the largest error
(inf = no successful fix).  Then, for the paper estimator, how far its lines pass from the
true emitter, per line kind (edge, turn), and the paper fix from its edge lines alone and
from its turn lines alone.

    python benchmarks/bench_noise_free.py                      # the protocol's 0.1 m and 5°
    python benchmarks/bench_noise_free.py --turn-step-deg 0.5  # finer turn readings
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np
import shapely

from geometry import Patrol, Sensing, coverage, map_from_polygons
from geometry.planfile import load_plan
from localize import RssLog, line_rows, localize, paper_estimate
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.sim.simulate import Emitter, SimOptions, simulate_log

WEIGHTS = (1, 1, 1, 1)
SCENARIOS = [
    ("omni", [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0)]),
    ("directional", [Patrol("tri", (10, 12), 0.4, 8.0), Patrol("sq", (28, 15), 0.1, 6.0)]),
]
PER_REGION = 25
WITHIN_M = 0.15


def _points_in(region, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    x0, y0, x1, y1 = region.bounds
    pts: list[np.ndarray] = []
    while len(pts) < n:
        p = rng.uniform([x0, y0], [x1, y1])
        if region.contains(shapely.Point(*p)):
            pts.append(p)
    return pts


def _error(estimate, p: np.ndarray) -> float:
    return math.hypot(estimate.x - p[0], estimate.y - p[1]) if estimate.success else math.inf


def _summary(errs: list[float]) -> str:
    e = np.asarray(errs)
    return (f"within {WITHIN_M} m: {int((e <= WITHIN_M).sum())}/{e.size}  "
            f"median {np.median(e):.3f}  max {e.max():.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edge-step", type=float, default=0.1, help="m between edge readings")
    ap.add_argument("--turn-step-deg", type=float, default=5.0, help="degrees between turn readings")
    a = ap.parse_args()
    options = SimOptions(noise_sigma_db=0.0, edge_step_m=a.edge_step,
                         turn_step_rad=math.radians(a.turn_step_deg))
    print(f"edge step {a.edge_step} m, turn step {a.turn_step_deg} deg")
    for antenna, patrols in SCENARIOS:
        world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]])
        sensing = Sensing.default(antenna)
        plan = Plan.from_patrols(world, sensing, WEIGHTS,
                                 metrics(patrols, world, sensing, WEIGHTS), patrols, seed=1)
        pf = load_plan(write_plan(plan, Path(tempfile.mkdtemp()) / "plan.yaml"))
        cov = coverage(list(pf.patrols), pf.sensing)
        rng = np.random.default_rng(0)
        by_kind: dict[str, list[float]] = {"edge": [], "turn": []}
        alone: dict[str, list[float]] = {"edge": [], "turn": []}
        for k, region in enumerate(cov.explicit):
            pts = _points_in(region.intersection(world.free), rng, PER_REGION)
            for est in ("paper", "robust"):
                errs = []
                for p in pts:
                    log = RssLog.from_columns(simulate_log(pf, Emitter(*p), options, rng=1))
                    located = localize(log, plan=pf, estimator=est)
                    errs.append(_error(located.estimate, p))
                    if est == "paper" and antenna == "directional":
                        for kind in alone:
                            mine = [ln for ln in located.lines if ln.kind == kind]
                            a, b = line_rows(mine)  # |a·p − b|: distance from p
                            by_kind[kind].extend(np.abs(a @ p - b).tolist())
                            alone[kind].append(_error(paper_estimate(mine, pf.world), p))
                print(f"{antenna:11s} robot {k} {est:6s}  {_summary(errs)}")
        for kind in by_kind if antenna == "directional" else ():
            m = np.asarray(by_kind[kind])
            print(f"{antenna:11s} paper {kind} lines: {m.size}, pass the emitter at median "
                  f"{np.median(m):.3f} m, 90th percentile {np.quantile(m, 0.9):.3f} m; "
                  f"fix from {kind} lines alone: {_summary(alone[kind])}")


if __name__ == "__main__":
    main()
