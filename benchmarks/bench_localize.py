"""Robust against paper estimator on simulated logs over the protocol's 8 scenarios.

For each plan given (a ``plan.yaml`` made by ``plan-routes``, or its folder; the 8 protocol
plans used for RESULTS.md are in ``benchmarks/plans/``), ``--trials`` emitters
are drawn as the protocol says: position uniform in the free map, Pt ~ U[20, 30] dBm,
f ~ U[0.4, 2.4] GHz, σ = 0.5 dB, sensitivity −30 dBm, one lap.  The same log of each trial
is localized by both estimators.  Prints a markdown table per scenario and estimator:
success rate, mean and median error of the successes, share with error < 2 m, (robust)
how often the reported 95 % ellipse holds the truth, and (robust) how often the 95 %
credible region holds the truth, over the logs that have a region (empty on code without
regions); then the issue's ratios.

    python benchmarks/bench_localize.py benchmarks/plans/*.yaml [--trials 100] [--seed 0]
        [--shadowing 0] [--dropout 0] [--pose-noise 0] [--heading-noise 0] [--sensitivity -30]
        [--assume-shadowing 0] [--assume-shadowing-corr 5]   # what the robust fits expect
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

from shapely.geometry import Point  # noqa: E402

from geometry.planfile import PlanFile, load_plan  # noqa: E402
from localize import ESTIMATORS, RobustSolver, RssLog, localize  # noqa: E402
from studies.sim import Emitter, simulate_log  # noqa: E402
from studies.sim.simulate import SimOptions  # noqa: E402
from studies.trials import draw_protocol_emitters as draw_emitters  # noqa: E402
from studies.trials import ellipse_holds  # noqa: E402


def trial(plan: PlanFile, emitter: Emitter, rng: np.random.Generator, *,
              options: SimOptions, solver: RobustSolver, **knobs: float
              ) -> dict[str, tuple[bool, float | None, bool | None, bool | None]]:
    """``studies.trials.run_trial``'s steps (one simulated log, localized with the plan by
    each estimator), keeping the region: per estimator (success, error of a success,
    ellipse holds the truth, region holds the truth or None without a region)."""
    log = RssLog.from_columns(simulate_log(plan, emitter, options, rng=rng), source="trial")
    out = {}
    for name in ESTIMATORS:
        est = localize(log, plan=plan, estimator=name, solver=solver, **knobs).estimate
        err = (float(np.hypot(est.x - emitter.x, est.y - emitter.y))
               if est.success and est.x is not None and est.y is not None else None)
        region = getattr(est, "region", None)  # None on code without regions
        out[name] = (bool(est.success), err,
                     ellipse_holds(est, emitter.x, emitter.y) if err is not None else None,
                     None if region is None else bool(region.covers(Point(emitter.x,
                                                                          emitter.y))))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="+")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--shadowing", type=float, default=0.0)
    ap.add_argument("--dropout", type=float, default=0.0)
    ap.add_argument("--pose-noise", type=float, default=0.0)
    ap.add_argument("--heading-noise", type=float, default=0.0)
    ap.add_argument("--sensitivity", type=float, default=-30.0)
    ap.add_argument("--assume-shadowing", type=float, default=0.0,
                    help="shadowing (dB) the robust estimator expects (its shadowing_db)")
    ap.add_argument("--assume-shadowing-corr", type=float, default=5.0,
                    help="correlation length (m) the robust estimator expects")
    args = ap.parse_args()
    options = SimOptions(shadowing_db=args.shadowing, dropout=args.dropout,
                         pose_noise_m=args.pose_noise, heading_noise_rad=args.heading_noise,
                         sensitivity_dbm=args.sensitivity)
    solver = RobustSolver()
    print("| scenario | estimator | success | mean error | median error | error < 2 m | "
          "95 % ellipse holds truth | region holds truth |")
    print("|---|---|---|---|---|---|---|---|")
    summary = []
    t_start = time.perf_counter()
    for k, folder in enumerate(args.plans):
        given = Path(folder)
        plan = load_plan(given / "plan.yaml" if given.is_dir() else given)
        rng = np.random.default_rng([args.seed, k])
        emitters = draw_emitters(plan.world, args.trials, rng)
        res = {"paper": [], "robust": []}
        for j, em in enumerate(emitters):
            fixes = trial(plan, em, np.random.default_rng([args.seed, k, j]),
                          options=options, solver=solver,
                          shadowing_db=args.assume_shadowing,
                          shadowing_corr_m=args.assume_shadowing_corr)
            for est_name, fix in fixes.items():
                res[est_name].append(fix)
        name = given.name if given.is_dir() else given.stem
        for est_name in ("paper", "robust"):
            rows = res[est_name]
            errs = [r[1] for r in rows if r[0]]
            succ = 100.0 * len(errs) / len(rows)
            mean = statistics.fmean(errs) if errs else float("nan")
            med = statistics.median(errs) if errs else float("nan")
            lt2 = 100.0 * sum(e < 2 for e in errs) / len(rows)
            cover = (f"{100.0 * sum(bool(r[2]) for r in rows if r[0]) / len(errs):.0f} %"
                     if est_name == "robust" and errs else "")
            regions = [r[3] for r in rows if r[3] is not None]
            region = (f"{100.0 * sum(regions) / len(regions):.0f} % ({len(regions)})"
                      if est_name == "robust" and regions else "")
            print(f"| {name} | {est_name} | {succ:.0f} % | {mean:.2f} m | {med:.2f} m | "
                  f"{lt2:.0f} % | {cover} | {region} |", flush=True)
            summary.append((name, est_name, succ, mean))
    print(f"\n{len(args.plans) * args.trials} trials in {time.perf_counter() - t_start:.0f} s")
    print("\n| scenario | robust/paper mean error | success robust − paper (points) |")
    print("|---|---|---|")
    for name in dict.fromkeys(s[0] for s in summary):
        p = next(s for s in summary if s[0] == name and s[1] == "paper")
        r = next(s for s in summary if s[0] == name and s[1] == "robust")
        print(f"| {name} | {r[3] / p[3]:.2f} | {r[2] - p[2]:+.0f} |")


if __name__ == "__main__":
    main()
