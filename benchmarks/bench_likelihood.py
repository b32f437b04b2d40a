"""In-process A/B of the posterior's log-likelihood: the session-6 code (the plain
transcription of the model in ``tests/test_readings_model_reference.py``, full arrays in
1,024-point blocks, ``np.interp``) against the library, on the same logs and points.

For each row, 3 simulated logs (bench_localize_time's plans and seeds, or bench_partial's
placement A with its seeds, protocol or hard conditions; hard rows with 1 dB of shadowing
allowed for, as the residual check would) and 1,000 points uniform over the map's box; both
versions run interleaved, best of 3, process time.  Prints a markdown row per case: point ×
bins per log, ns per point × bin of each, the speed-up and the largest relative difference.

    python benchmarks/bench_likelihood.py
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests"))

from bench_localize import sim_options  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from localize import RssLog  # noqa: E402
from localize.readings_model import (ModelOptions, bin_readings, log_likelihood,  # noqa: E402
                                     with_shadowing)
from studies.sim.simulate import SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters as draw_emitters  # noqa: E402
from test_readings_model_reference import _ref_log_likelihood  # noqa: E402

CASES = (("omni full coverage", "omni_tri_tri_sq_hex", None),
         ("directional full coverage", "directional_tri_tri_sq_hex", None),
         ("omni partial, protocol", "partial_omni_a", 0),
         ("directional partial, protocol", "partial_directional_a", 0),
         ("omni partial, hard", "partial_omni_a", 1),
         ("directional partial, hard", "partial_directional_a", 1))


def _session6(r, pts: np.ndarray) -> np.ndarray:
    """The session-6 likelihood: the transcription, in its 1,024-point blocks."""
    out = np.empty(pts.shape[0])
    for a in range(0, pts.shape[0], 1024):
        out[a:a + 1024] = _ref_log_likelihood(r, pts[a:a + 1024])
    return out


def _log(plan, plan_path: str, hard: int | None, j: int) -> RssLog:
    if hard is None:
        em = draw_emitters(plan.world, 3, np.random.default_rng(0))[j]
        return RssLog.from_columns(simulate_log(plan, em, SimOptions(),
                                                rng=np.random.default_rng(j)))
    k = 0 if "omni" in plan_path else 1
    h = float(hard)
    ns = argparse.Namespace(shadowing=1.5 * h, dropout=0.2 * h, pose_noise=0.05 * h,
                            heading_noise=0.017453 * h, sensitivity=-85.0 if hard else -30.0)
    em = draw_emitters(plan.world, 3, np.random.default_rng([0, k]))[j]
    return RssLog.from_columns(simulate_log(plan, em, sim_options(ns),
                                            rng=np.random.default_rng([0, k, j])), source="t")


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print("| logs | point × bins per log | session 6 | now | speed-up "
          "| largest relative difference |")
    print("|---|---|---|---|---|---|")
    for name, plan_path, h in CASES:
        plan = load_plan(ROOT / "benchmarks" / "plans" / f"{plan_path}.yaml")
        t_old = t_new = 0.0
        elems, worst = 0, 0.0
        for j in range(3):
            r = bin_readings(_log(plan, plan_path, h, j),
                             ModelOptions(gain_dbi=float(plan.sensing.gain_dbi) or 8.0))
            if h:
                r = with_shadowing(r, 1.0)
            x0, y0, x1, y1 = plan.world.free.bounds
            rng = np.random.default_rng(j)
            pts = np.c_[rng.uniform(x0, x1, 1000), rng.uniform(y0, y1, 1000)]
            old, new = _session6(r, pts), log_likelihood(r, pts)
            worst = max(worst, float(np.max(np.abs(old - new) / np.maximum(1.0, np.abs(old)))))
            best_old = best_new = math.inf
            for _ in range(3):
                t0 = time.process_time()
                _session6(r, pts)
                t1 = time.process_time()
                log_likelihood(r, pts)
                t2 = time.process_time()
                best_old, best_new = min(best_old, t1 - t0), min(best_new, t2 - t1)
            t_old, t_new = t_old + best_old, t_new + best_new
            elems += pts.shape[0] * len(r)
        print(f"| {name} | {elems / 3e3:.0f} k | {1e9 * t_old / elems:.0f} ns | "
              f"{1e9 * t_new / elems:.0f} ns | {t_old / t_new:.2f}× | {worst:.1e} |", flush=True)


if __name__ == "__main__":
    main()
