"""Investigation planning time: ``design_investigation`` on real first-pass estimates.

For each plan given (default: the hand-placed partial-coverage plans, whose T covers about
40 % of the map), ``--estimates`` emitters are drawn as the protocol says, one log of each
is simulated (the hard conditions of ``bench_partial.py`` with ``--hard``), localized from
the log and the map (robust, with the region), and the investigation of that estimate is
planned with the defaults of ``plan-routes --investigate`` (DE then casadi), timed in this
process.  Prints, per plan, the median and 90th percentile of the planning time, and the
expected precision the plans reach; progress on stderr.

    python benchmarks/bench_investigate.py [benchmarks/plans/partial_omni_a.yaml ...] \\
        [--estimates 20] [--seed 0] [--hard]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from geometry.errors import InputError  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from localize import RobustSolver, RssLog, localize  # noqa: E402
from planner.design import DesignOptions  # noqa: E402
from planner.investigate import design_investigation, target_from_estimate  # noqa: E402
from studies.sim import SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters  # noqa: E402

DEFAULT = [ROOT / "benchmarks" / "plans" / f"partial_{m}_a.yaml"
           for m in ("omni", "directional")]
HARD = SimOptions(shadowing_db=1.5, dropout=0.2, pose_noise_m=0.05,
                  heading_noise_rad=math.radians(1.0), sensitivity_dbm=-85.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="*", default=DEFAULT)
    ap.add_argument("--estimates", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hard", action="store_true")
    args = ap.parse_args()
    options = HARD if args.hard else SimOptions()
    solver = RobustSolver()
    print(machine())
    print(f"conditions: {'hard' if args.hard else 'protocol'}; {args.estimates} estimates "
          "per plan; DesignOptions() defaults (DE + casadi)")
    print("| plan | estimates | planned | median s | p90 s | max s | median expected precision |")
    print("|---|---|---|---|---|---|---|")
    for k, path in enumerate(args.plans):
        plan = load_plan(path)
        shapes = [p.shape for p in plan.patrols]
        emitters = draw_protocol_emitters(plan.world, args.estimates,
                                          np.random.default_rng([args.seed, k]))
        seconds, precision = [], []
        for j, em in enumerate(emitters):
            cols = simulate_log(plan, em, options, rng=np.random.default_rng([args.seed, k, j]))
            est = localize(RssLog.from_columns(cols, source="first"), world=plan.world,
                           solver=solver).estimate
            try:
                target = target_from_estimate(est.to_json_dict("first"), plan.world)
            except InputError as exc:  # no region and no fix: nothing to investigate
                print(f"{Path(path).stem} {j}: {exc}", file=sys.stderr)
                continue
            t0 = time.perf_counter()
            result = design_investigation(plan.world, shapes, plan.sensing, target,
                                          options=DesignOptions(seed=j))
            seconds.append(time.perf_counter() - t0)
            precision.append(result.plan.investigates["expected_precision"])
            print(f"{Path(path).stem} {j}: {seconds[-1]:.1f} s, expected precision "
                  f"{precision[-1]:.3f}", file=sys.stderr, flush=True)
        if not seconds:
            print(f"| {Path(path).stem} | {args.estimates} | 0 | | | | |")
            continue
        p90 = float(np.percentile(seconds, 90))
        print(f"| {Path(path).stem} | {args.estimates} | {len(seconds)} | "
              f"{statistics.median(seconds):.1f} | {p90:.1f} | {max(seconds):.1f} | "
              f"{statistics.median(precision):.3f} |")


if __name__ == "__main__":
    main()
