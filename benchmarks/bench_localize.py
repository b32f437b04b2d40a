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
        [--from-plan K]   # only the plans from the K-th on, with their logs of the full list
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

from geometry.planfile import load_plan  # noqa: E402
from localize import RobustSolver  # noqa: E402
from studies.sim.simulate import SimOptions  # noqa: E402
from studies.trials import draw_protocol_emitters as draw_emitters  # noqa: E402
from studies.trials import run_trial  # noqa: E402


def add_condition_flags(ap: argparse.ArgumentParser) -> None:
    """The simulated conditions and what the robust fits assume, as flags (shared with
    bench_partial.py)."""
    ap.add_argument("--shadowing", type=float, default=0.0)
    ap.add_argument("--dropout", type=float, default=0.0)
    ap.add_argument("--pose-noise", type=float, default=0.0)
    ap.add_argument("--heading-noise", type=float, default=0.0)
    ap.add_argument("--sensitivity", type=float, default=-30.0)
    ap.add_argument("--assume-shadowing", type=float, default=0.0,
                    help="shadowing (dB) the robust estimator expects (its shadowing_db)")
    ap.add_argument("--assume-shadowing-corr", type=float, default=5.0,
                    help="correlation length (m) the robust estimator expects")


def sim_options(args: argparse.Namespace) -> SimOptions:
    """The simulator's options from :func:`add_condition_flags`' flags."""
    return SimOptions(shadowing_db=args.shadowing, dropout=args.dropout,
                      pose_noise_m=args.pose_noise, heading_noise_rad=args.heading_noise,
                      sensitivity_dbm=args.sensitivity)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="+")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--from-plan", type=int, default=0, metavar="K",
                    help="run the plans from the K-th on (0-based), with the logs they have "
                         "in the full list: a long run split over processes")
    add_condition_flags(ap)
    args = ap.parse_args()
    options = sim_options(args)
    solver = RobustSolver()
    print("| scenario | estimator | success | mean error | median error | error < 2 m | "
          "95 % ellipse holds truth | region holds truth |")
    print("|---|---|---|---|---|---|---|---|")
    summary = []
    t_start = time.perf_counter()
    for k, folder in enumerate(args.plans):
        if k < args.from_plan:
            continue
        given = Path(folder)
        plan = load_plan(given / "plan.yaml" if given.is_dir() else given)
        rng = np.random.default_rng([args.seed, k])
        emitters = draw_emitters(plan.world, args.trials, rng)
        res = {"paper": [], "robust": []}
        for j, em in enumerate(emitters):
            fixes = run_trial(plan, em, np.random.default_rng([args.seed, k, j]),
                              options=options, solver=solver,
                              shadowing_db=args.assume_shadowing,
                              shadowing_corr_m=args.assume_shadowing_corr)
            for est_name, fix in fixes.items():
                res[est_name].append(fix)
        name = given.name if given.is_dir() else given.stem
        for est_name in ("paper", "robust"):
            rows = res[est_name]
            errs = [r.error_m for r in rows if r.success]
            succ = 100.0 * len(errs) / len(rows)
            mean = statistics.fmean(errs) if errs else float("nan")
            med = statistics.median(errs) if errs else float("nan")
            lt2 = 100.0 * sum(e < 2 for e in errs) / len(rows)
            held = sum(bool(r.ellipse_holds) for r in rows if r.success)
            cover = (f"{100.0 * held / len(errs):.0f} %"
                     if est_name == "robust" and errs else "")
            regions = [r.region_holds for r in rows if r.region_holds is not None]
            region = (f"{100.0 * sum(regions) / len(regions):.0f} % ({len(regions)})"
                      if est_name == "robust" and regions else "")
            print(f"| {name} | {est_name} | {succ:.0f} % | {mean:.2f} m | {med:.2f} m | "
                  f"{lt2:.0f} % | {cover} | {region} |", flush=True)
            summary.append((name, est_name, succ, mean))
    ran = max(len(args.plans) - args.from_plan, 0) * args.trials
    print(f"\n{ran} trials in {time.perf_counter() - t_start:.0f} s")
    print("\n| scenario | robust/paper mean error | success robust − paper (points) |")
    print("|---|---|---|")
    for name in dict.fromkeys(s[0] for s in summary):
        p = next(s for s in summary if s[0] == name and s[1] == "paper")
        r = next(s for s in summary if s[0] == name and s[1] == "robust")
        print(f"| {name} | {r[3] / p[3]:.2f} | {r[2] - p[2]:+.0f} |")


if __name__ == "__main__":
    main()
