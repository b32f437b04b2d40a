"""Two speed checks that once were wall-clock assertions in the tests (they measured the
machine as much as the code): reading a 1000 × 1000 ROS map, and the simulator's batch
lines for 3000 emitters around a directional hexagon.  Target for each: < 2 s.

    python benchmarks/bench_speed_checks.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from geometry import Patrol  # noqa: E402
from geometry.maps import load_ros_map  # noqa: E402
from geometry.sensing import antenna_offsets  # noqa: E402
from mapfiles import cluttered_raster, write_ros  # noqa: E402
from studies.sim.lines import simulate_lines_batch  # noqa: E402


def _ros_seconds(folder: Path) -> float:
    path = write_ros(folder, cluttered_raster(), resolution=0.05)
    start = time.perf_counter()
    load_ros_map(path)
    return time.perf_counter() - start


def _batch_seconds() -> float:
    patrol = Patrol("hex", (0.0, 0.0), 0.0, 12.0)
    emitters = np.random.default_rng(3).uniform(-30, 30, (3000, 2))
    kw = dict(offsets=antenna_offsets("hex", "directional"), gain_dbi=8.0, pt_dbm=25.0,
              freq_hz=1.4e9)
    simulate_lines_batch(patrol, emitters[:10], **kw)  # warm-up
    start = time.perf_counter()
    simulate_lines_batch(patrol, emitters, **kw)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print("| check | best of runs | target |")
    print("|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        ros = min(_ros_seconds(Path(tmp)) for _ in range(args.repeat))
    batch = min(_batch_seconds() for _ in range(args.repeat))
    print(f"| read a 1000 x 1000 ROS map | {ros:.2f} s | < 2 s: {'met' if ros < 2 else 'MISSED'} |")
    print(f"| batch lines, 3000 emitters, directional hexagon | {batch:.2f} s | "
          f"< 2 s: {'met' if batch < 2 else 'MISSED'} |")


if __name__ == "__main__":
    main()
