"""Dump the robust localization's outcomes on a fixed set of logs, and compare two dumps:
the agreement check of a change that must not alter what the localizer computes.

Rows: bench_partial's four (placement A, omni and directional, protocol and hard
conditions, its emitters and seeds, localized with the map alone) and bench_localize_time's
two plans (its emitters and seeds, localized with the plan).  Per log: success, reason, the
fix, the posterior point and radius, the region's area and whether it holds the truth, and
the wall and process time.  Run it in each tree (``PYTHONPATH`` set to that tree), then
compare; every field but the times must be equal.

    python benchmarks/dump_outcomes.py dump 30 outcomes.json
    python benchmarks/dump_outcomes.py compare before.json after.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from shapely.geometry import Point

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_localize import sim_options  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from localize import RobustSolver, RssLog, localize  # noqa: E402
from studies.sim import SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters  # noqa: E402

ROWS = ("omni_p", "dir_p", "omni_h", "dir_h", "omni_full", "directional_full")
TIMES = ("t", "cpu")


def _logs(row: str, n: int) -> tuple[list[RssLog], list, dict]:
    ant, cond = row.split("_")
    if cond == "full":
        plan = load_plan(ROOT / "benchmarks" / "plans" / f"{ant}_tri_tri_sq_hex.yaml")
        ems = draw_protocol_emitters(plan.world, n, np.random.default_rng(0))
        logs = [RssLog.from_columns(simulate_log(plan, em, SimOptions(),
                                                 rng=np.random.default_rng(j)))
                for j, em in enumerate(ems)]
        return logs, ems, {"plan": plan}
    k = 0 if ant == "omni" else 1
    plan = load_plan(ROOT / "benchmarks" / "plans" /
                     f"partial_{'omni' if ant == 'omni' else 'directional'}_a.yaml")
    h = float(cond == "h")
    opts = sim_options(argparse.Namespace(
        shadowing=1.5 * h, dropout=0.2 * h, pose_noise=0.05 * h, heading_noise=0.017453 * h,
        sensitivity=-85.0 if h else -30.0))
    ems = draw_protocol_emitters(plan.world, n, np.random.default_rng([0, k]))
    logs = [RssLog.from_columns(simulate_log(plan, em, opts, rng=np.random.default_rng([0, k, j])),
                                source="trial") for j, em in enumerate(ems)]
    return logs, ems, {"world": plan.world}


def dump(n: int, out: Path) -> None:
    solver = RobustSolver()
    res = {}
    for row in ROWS:
        logs, ems, kw = _logs(row, n)
        rows = []
        for j, (log, em) in enumerate(zip(logs, ems)):
            t0, c0 = time.perf_counter(), time.process_time()
            est = localize(log, solver=solver, **kw).estimate
            t, cpu = time.perf_counter() - t0, time.process_time() - c0
            reg = est.region
            rows.append(dict(j=j, t=t, cpu=cpu, success=bool(est.success), x=est.x, y=est.y,
                             reason=est.reason, post=est.posterior, area=est.region_area_m2,
                             holds=None if reg is None else bool(reg.covers(Point(em.x, em.y)))))
            print(row, j, f"{t:.2f} s", file=sys.stderr, flush=True)
        res[row] = rows
    out.write_text(json.dumps(res))


def compare(a_path: Path, b_path: Path) -> bool:
    a, b = json.loads(a_path.read_text()), json.loads(b_path.read_text())
    same_all = True
    for row in a:
        ra, rb = a[row], b.get(row, [])
        strip = [({k: v for k, v in x.items() if k not in TIMES},
                  {k: v for k, v in y.items() if k not in TIMES}) for x, y in zip(ra, rb)]
        differ = [x["j"] for x, y in strip if x != y]
        same_all &= not differ and len(ra) == len(rb)
        print(f"{row}: {len(strip)} logs, {len(differ)} differ {differ[:10]}; median process "
              f"time {1e3 * np.median([x['cpu'] for x in ra if 'cpu' in x] or [np.nan]):.0f} → "
              f"{1e3 * np.median([y['cpu'] for y in rb if 'cpu' in y] or [np.nan]):.0f} ms")
    return same_all


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("n", type=int)
    d.add_argument("out", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = ap.parse_args()
    if args.cmd == "dump":
        dump(args.n, args.out)
    else:
        sys.exit(0 if compare(args.a, args.b) else 1)


if __name__ == "__main__":
    main()
