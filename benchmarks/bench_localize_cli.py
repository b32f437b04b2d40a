"""Batch localization through the command line: logs per minute for ``--logs`` logs.

Writes ``--logs`` simulated one-lap logs (σ = 0.5 dB, protocol emitter draws, seeded) of a
plan into a temporary folder, then times one ``localize-emitter LOG ... --plan PLAN --json``
call over all of them (the process start, imports and the solver's compilation included),
and checks it printed one JSON object per log.

    python benchmarks/bench_localize_cli.py [PLAN.yaml ...] [--logs 500] [--estimator robust]
        [--workers 1,2]

Each ``--workers`` count is one call (``localize-emitter --workers N``) over the same logs,
and every call must print the same output.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from studies.sim.simulate import SimOptions, simulate_log, write_log  # noqa: E402
from studies.trials import draw_protocol_emitters  # noqa: E402

DEFAULT = [ROOT / "benchmarks" / "plans" / f"{m}_tri_tri_sq_hex.yaml"
           for m in ("omni", "directional")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="*", default=DEFAULT)
    ap.add_argument("--logs", type=int, default=500)
    ap.add_argument("--estimator", default="robust")
    ap.add_argument("--workers", default="1", help="comma-separated process counts")
    args = ap.parse_args()
    exe = shutil.which("localize-emitter") or shutil.which(
        "localize-emitter", path=str(Path(sys.executable).parent))
    if exe is None:
        sys.exit("localize-emitter is not on PATH: pip install -e . first")
    print(f"machine: {machine()}")
    counts = [int(w) for w in args.workers.split(",")]
    print("| plan | estimator | workers | logs | wall time | logs per minute | target |")
    print("|---|---|---|---|---|---|---|")
    for path in args.plans:
        plan = load_plan(path)
        with tempfile.TemporaryDirectory() as tmp:
            emitters = draw_protocol_emitters(plan.world, args.logs, np.random.default_rng(0))
            files = []
            for j, em in enumerate(emitters):
                f = Path(tmp) / f"log{j:04d}.csv"
                write_log(simulate_log(plan, em, SimOptions(), rng=np.random.default_rng(j)), f)
                files.append(str(f))
            first = None
            for workers in counts:
                t0 = time.perf_counter()
                out = subprocess.run([exe, *files, "--plan", str(path), "--json",
                                      "--estimator", args.estimator, "--workers", str(workers)],
                                     capture_output=True, text=True, check=True)
                wall = time.perf_counter() - t0
                rows = [json.loads(line) for line in out.stdout.splitlines() if line.strip()]
                if len(rows) != len(files) or [r["log"] for r in rows] != files:
                    sys.exit(f"expected {len(files)} JSON objects in input order, "
                             f"got {len(rows)}")
                if first is not None and out.stdout != first:
                    sys.exit(f"--workers {workers} printed other results than {counts[0]}")
                first = out.stdout if first is None else first
                print(f"| {Path(path).stem} | {args.estimator} | {workers} | {len(files)} | "
                      f"{wall:.2f} s | {60.0 * len(files) / wall:.0f} | "
                      ">= 600 (with regions) |", flush=True)


if __name__ == "__main__":
    main()
