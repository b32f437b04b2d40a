"""Weight-sweep throughput: tasks per minute with 1 and 2 local workers and on a 2-worker
Dask LocalCluster.

The sweep: the paper map, 4 robots (tri, tri, sq, hex), omni; ``--samples`` weight vectors
(scrambled Halton over [0, 5]^4, default 8) × 1 seed; each task designs a plan with DE
(maxiter 50, popsize 32) + casadi and localizes ``--trials`` emitters (default 10) with the
robust estimator.  Every configuration starts from an empty store, so its time includes
starting the worker processes and their first imports; the LocalCluster is started before
the clock (an existing cluster, as ``--scheduler`` uses), its workers' imports are not.
Also checks that the three configurations give the same rows (all but plan_seconds).

    python benchmarks/bench_sweep.py [--samples 8] [--trials 10] [--maxiter 50] [--popsize 32]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from geometry import Sensing, load_map  # noqa: E402
from geometry.maps import PAPER_MAP  # noqa: E402
from studies.sweep import (SweepSpec, open_store, run_sweep, sample_weights,  # noqa: E402
                           sweep_csv_text)

SHAPES = ("tri", "tri", "sq", "hex")


def _rows_without_time(rows) -> list[str]:
    return [",".join(line.split(",")[:-1]) for line in sweep_csv_text(rows).splitlines()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--maxiter", type=int, default=50)
    ap.add_argument("--popsize", type=int, default=32)
    args = ap.parse_args()
    spec = SweepSpec(world=load_map(PAPER_MAP), shapes=SHAPES, sensing=Sensing.default("omni"),
                     weights=tuple(sample_weights(args.samples, seed=0)), seeds=(0,),
                     trials=args.trials, maxiter=args.maxiter, popsize=args.popsize)
    n = len(spec.keys())
    results = []
    outputs = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, workers in (("local, 1 worker (in process)", 1),
                               ("local, 2 worker processes", 2)):
            store = open_store(spec, Path(tmp) / f"w{workers}")
            t0 = time.perf_counter()
            rows = run_sweep(spec, store, workers=workers)
            results.append((label, time.perf_counter() - t0, rows))
        from distributed import LocalCluster  # noqa: PLC0415 - only for this row

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=50) as cluster:
            store = open_store(spec, Path(tmp) / "dask")
            t0 = time.perf_counter()
            rows = run_sweep(spec, store, scheduler=cluster.scheduler_address)
            results.append(("Dask LocalCluster, 2 workers × 1 thread", time.perf_counter() - t0,
                            rows))
    outputs = [_rows_without_time(rows) for _, _, rows in results]
    same = all(o == outputs[0] for o in outputs)

    print(f"Machine: {machine()}")
    print(f"Sweep: paper map, {','.join(SHAPES)}, omni; {len(spec.weights)} weight vectors × "
          f"1 seed = {n} tasks; DE maxiter {spec.maxiter}, popsize {spec.popsize} + casadi; "
          f"{spec.trials} trials (robust) per task")
    print()
    print("| execution | tasks | wall time (s) | tasks / min | median plan_seconds (s) |")
    print("|---|---|---|---|---|")
    for label, seconds, rows in results:
        plan = sorted(r.plan_seconds for r in rows)[len(rows) // 2]
        print(f"| {label} | {len(rows)} | {seconds:.1f} | {60 * len(rows) / seconds:.1f} | "
              f"{plan:.2f} |")
    print()
    print(f"Same rows (all columns but plan_seconds) in the three runs: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
