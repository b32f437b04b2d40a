"""Time to read a 100,000-row RSS log, and to locate a bad value in its last row.

The log is the one ``tests/test_logs.py`` builds (two robots, two antennas, one reading in
seven missing). Prints the best and the median of ``--repeat`` reads for each case, beside
the target of 1 s.

    python benchmarks/bench_read_log.py [--rows 100000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_geometry import machine  # noqa: E402
from test_logs import _big_log  # noqa: E402

from geometry.errors import InputError  # noqa: E402
from localize import read_log  # noqa: E402


def repeat_times(repeat: int, call) -> list[float]:
    """Wall seconds of ``repeat`` calls of ``call()``."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        call()
        out.append(time.perf_counter() - t0)
    return out


def _locate(path: Path) -> None:
    try:
        read_log(path)
    except InputError as exc:
        if exc.field != "row 100001, column rss_dbm":
            raise
        return
    raise AssertionError("the bad row was not found")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    text = _big_log(args.rows)
    with tempfile.TemporaryDirectory() as tmp:
        good = Path(tmp) / "log.csv"
        good.write_text(text, encoding="utf-8")
        broken = Path(tmp) / "broken.csv"
        broken.write_text(text.rstrip("\n").rsplit("\n", 1)[0] + "\nr1,1e9,0,0,0,a0,0,x\n",
                          encoding="utf-8")
        rows = [("read", repeat_times(args.repeat, lambda: read_log(good)))]
        if args.rows == 100_000:
            rows.append(("locate the bad last row", repeat_times(args.repeat, lambda: _locate(broken))))
    print(f"machine: {machine()}")
    print("| case | rows | best | median | target |")
    print("|---|---|---|---|---|")
    for name, times in rows:
        print(f"| {name} | {args.rows} | {min(times):.3f} s | {statistics.median(times):.3f} s "
              f"| < 1 s |")


if __name__ == "__main__":
    main()
