"""Time to read a one-hour ROS 2 bag of a 4-robot patrol (SQLite3 and MCAP) against the
CSV of the same readings, and the latency of a ``--follow`` update.

The patrol is the plan's (``benchmarks/plans/``), driven at 0.5 m/s by the simulator for
``--minutes`` of log time: odometry at 20 Hz (a pose every 0.025 m), a reading per antenna
at 10 Hz (every other pose).  The bag holds every pose on ``/ROBOT/odom`` and the readings
on ``/ROBOT/rss*`` (:func:`studies.sim.bags.write_streams`); the CSV holds the readings with
their poses.  Prints the best and the median of ``--repeat`` reads of each, and the check
that the bag reads back as the CSV does.  With ``--follow-every S`` it also times the
updates of :func:`localize.follow.follow` over the CSV (``--no-region`` and with region).

    python benchmarks/bench_read_bag.py [PLAN.yaml] [--minutes 60] [--repeat 3]
                                        [--follow-every 60] [--skip-bags]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from bench_read_log import repeat_times  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from localize import localize, read_log  # noqa: E402
from localize.bags import BagOptions, read_bag  # noqa: E402
from localize.follow import follow, replay  # noqa: E402
from localize.topics import parse_rss_topic  # noqa: E402
from studies.sim.bags import rss_topic_flags, write_streams  # noqa: E402
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log  # noqa: E402
from studies.sim.traversal import antenna_ids  # noqa: E402

DEFAULT = ROOT / "benchmarks" / "plans" / "omni_tri_tri_sq_hex.yaml"


def _patrol(plan, minutes: float) -> tuple[dict, dict, dict]:
    """Poses at 20 Hz, readings at 10 Hz per antenna, and the CSV rows of the readings."""
    one = simulate_log(plan, Emitter(10.0, 2.0), SimOptions(edge_step_m=0.025,
                                                            turn_step_rad=math.radians(1.5)),
                       rng=0)
    lap_s = min(one["t"][one["robot"] == r].max() for r in plan.robot_ids)
    laps = max(1, math.ceil(minutes * 60.0 / lap_s))
    rows = simulate_log(plan, Emitter(10.0, 2.0), SimOptions(
        edge_step_m=0.025, turn_step_rad=math.radians(1.5), laps=laps), rng=0)
    end = minutes * 60.0
    poses, readings, keep = {}, {}, np.zeros(len(rows["t"]), dtype=bool)
    for r in plan.robot_ids:
        mine = (rows["robot"] == r) & (rows["t"] <= end)
        first = rows["antenna"] == rows["antenna"][mine][0]
        at_pose = np.flatnonzero(mine & first)
        poses[r] = tuple(rows[c][at_pose] for c in ("t", "x", "y", "yaw"))
        n_ant = int(mine.sum()) // at_pose.size
        pose_rank = np.cumsum(mine & first) - 1
        reading = mine & (pose_rank % 2 == 0)  # every other pose: 10 Hz
        keep |= reading
        for a in dict.fromkeys(rows["antenna"][mine].tolist()):
            sel = reading & (rows["antenna"] == a)
            readings[(r, a)] = (rows["t"][sel], rows["rss_dbm"][sel])
        assert n_ant >= 1
    csv_rows = {k: v[keep] for k, v in rows.items()}
    return poses, readings, csv_rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan", nargs="?", default=DEFAULT)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--follow-every", type=float, default=0.0,
                    help="also time --follow updates this many log seconds apart (0: no)")
    ap.add_argument("--skip-bags", action="store_true", help="time the CSV (and follow) only")
    args = ap.parse_args()
    plan = load_plan(args.plan)
    omni = plan.sensing.antenna == "omni"
    offsets = {r: dict(zip(antenna_ids(omni, len(o)), o))
               for r, o in zip(plan.robot_ids, plan.antenna_offsets)}
    options = BagOptions(rss_topics=tuple(parse_rss_topic(f) for f in rss_topic_flags(offsets)))
    print(f"machine: {machine()}")
    poses, readings, csv_rows = _patrol(plan, args.minutes)
    n_pose = sum(p[0].size for p in poses.values())
    n_read = sum(r[0].size for r in readings.values())
    print(f"plan {Path(args.plan).name}: {len(plan.robot_ids)} robots, {args.minutes:g} min, "
          f"{n_pose} odometry messages, {n_read} readings")
    print("| input | size | write s | read s (best) | read s (median) | rows |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "patrol.csv"
        t0 = time.perf_counter()
        write_log(csv_rows, csv)
        w = time.perf_counter() - t0
        ref = read_log(csv)
        ts = repeat_times(args.repeat, lambda: read_log(csv))
        print(f"| CSV | {csv.stat().st_size / 1e6:.1f} MB | {w:.1f} | {min(ts):.2f} | "
              f"{statistics.median(ts):.2f} | {len(ref)} |")
        for storage in () if args.skip_bags else ("sqlite3", "mcap"):
            bag = Path(tmp) / f"patrol_{storage}"
            t0 = time.perf_counter()
            write_streams(bag, storage=storage, poses=poses, readings=readings)
            w = time.perf_counter() - t0
            size = sum(f.stat().st_size for f in bag.iterdir())
            got = read_bag(bag, options).log
            ts = repeat_times(args.repeat, lambda: read_bag(bag, options))
            dx = float(np.max(np.hypot(got.x - ref.x, got.y - ref.y)))
            print(f"| {storage} bag | {size / 1e6:.1f} MB | {w:.1f} | {min(ts):.2f} | "
                  f"{statistics.median(ts):.2f} | {len(got)} (max pose difference "
                  f"{dx:.1e} m) |")
        if args.follow_every > 0:
            for region in (False, True):
                stamps = []
                t_last = [time.perf_counter()]

                def run(log, region=region):
                    return localize(log, plan=plan, region=region)

                for _ in follow(replay(ref), run, every_s=args.follow_every):
                    now = time.perf_counter()
                    stamps.append(now - t_last[0])
                    t_last[0] = now
                print(f"follow every {args.follow_every:g} s, region {region}: "
                      f"{len(stamps)} updates, latency median {statistics.median(stamps):.2f} s, "
                      f"max {max(stamps):.2f} s (last, all rows: {stamps[-1]:.2f} s)")


if __name__ == "__main__":
    main()
