"""In-process time to localize one 4-robot log: robust lines alone, robust with the
credible region, and the paper estimator.

Simulates ``--logs`` one-lap logs (σ = 0.5 dB, protocol emitter draws, seeded) over a plan,
then times ``localize.localize`` on each with one reused ``RobustSolver`` (the solver is
compiled once, as a batch would do).  Prints the median and p90 per log, against the
targets: the line solve (``region=False``) <= 50 ms, with the region <= 100 ms.

    python benchmarks/bench_localize_time.py [benchmarks/plans/omni_tri_tri_sq_hex.yaml ...] [--logs 50]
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
from geometry.planfile import load_plan  # noqa: E402
from localize import RobustSolver, RssLog, localize  # noqa: E402
from studies.sim.simulate import SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters as draw_emitters  # noqa: E402

DEFAULT = [ROOT / "benchmarks" / "plans" / f"{m}_tri_tri_sq_hex.yaml"
           for m in ("omni", "directional")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="*", default=DEFAULT)
    ap.add_argument("--logs", type=int, default=50)
    args = ap.parse_args()
    print(f"machine: {machine()}")
    print("| plan | estimator | logs | median per log | p90 | target |")
    print("|---|---|---|---|---|---|")
    solver = RobustSolver()
    for path in args.plans:
        plan = load_plan(path)
        rng = np.random.default_rng(0)
        logs = [RssLog.from_columns(simulate_log(plan, em, SimOptions(), rng=np.random.default_rng(j)))
                for j, em in enumerate(draw_emitters(plan.world, args.logs, rng))]
        for label, estimator, region, target in (("robust, lines only", "robust", False, 50),
                                                 ("robust, with region", "robust", True, 100),
                                                 ("paper", "paper", False, 50)):
            times = []
            for log in logs:
                t0 = time.perf_counter()
                localize(log, plan=plan, estimator=estimator, solver=solver, region=region)
                times.append(time.perf_counter() - t0)
            q = statistics.quantiles(times, n=10)
            print(f"| {Path(path).stem} | {label} | {len(logs)} | "
                  f"{1e3 * statistics.median(times):.1f} ms | {1e3 * q[-1]:.1f} ms | "
                  f"<= {target} ms |")


if __name__ == "__main__":
    main()
