"""``run-study tune``: tasks per minute with one and with two processes, and tuned weights
against the best of a sweep.

``rate``: runs ``run-study tune`` with ``--budget N`` on a fresh SQLite storage in one
process, then again on another fresh storage in two processes started together (the second
joins the first's study), and prints the finished tasks per minute of each: over the
commands' wall time, and over the trials' own span (without start-up and report).

    python benchmarks/bench_tune.py rate --budget 12 [--processes 1 2] -- \\
        --shapes tri,tri,tri,tri --maxiter 15 --popsize 12 --trials 20

``compare``: for each pair of output folders (a ``run-study sweep`` and a ``run-study
tune`` of the same problem and budgets), the best weight vector of each by the sweep's own
ranking (``studies.sweep.summary_rank``: plans breaking the clearance, success, error, tau),
and whether the tuned one ranks at least as well; a Markdown table on stdout.

    python benchmarks/bench_tune.py compare SWEEP_DIR TUNE_DIR [SWEEP_DIR TUNE_DIR ...]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studies.sweep import SweepRow, summarize, summary_rank  # noqa: E402


def _rate(budget: int, processes: int, extra: list[str]) -> tuple[float, float]:
    """Finished tasks per minute of ``processes`` processes sharing a study: over the
    commands' wall time (start-up and report included), and over the trials' own span
    (first trial started to last trial finished, from the storage)."""
    folder = Path(tempfile.mkdtemp(prefix="bench-tune-"))
    cmd = [sys.executable, "-m", "studies.cli", "tune", "--budget", str(budget), "--quiet",
           "--out", str(folder / "out"), *extra]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    (folder / "out").mkdir()
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd, cwd=ROOT, env=env) for _ in range(processes)]
    codes = [p.wait() for p in procs]
    seconds = time.perf_counter() - t0
    if any(codes):
        raise SystemExit(f"run-study tune failed: exit {codes}")
    trials = [t for t in _study(folder / "out").get_trials(deepcopy=False)
              if t.state.name == "COMPLETE"]
    span = (max(t.datetime_complete for t in trials)
            - min(t.datetime_start for t in trials)).total_seconds()
    shutil.rmtree(folder)
    return 60.0 * budget / seconds, 60.0 * len(trials) / span


def _sweep_rows(folder: Path) -> list[SweepRow]:
    lines = (folder / "tasks.jsonl").read_text().splitlines()[1:]
    records = [json.loads(line) for line in lines]
    return [SweepRow.from_record(r["key"], r["value"]) for r in records]


def _study(folder: Path):
    """The tune study in ``folder``'s default storage."""
    # optuna loads only for this benchmark's use of it
    import optuna  # noqa: PLC0415

    from studies.tune.study import open_storage  # noqa: PLC0415 - after sys.path is set

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.load_study(study_name="tune",
                             storage=open_storage(f"sqlite:///{folder / 'tune.db'}"))


def _tune_rows(folder: Path) -> list[SweepRow]:
    study = _study(folder)
    rows = []
    for t in study.get_trials(deepcopy=False):
        if t.state.name != "COMPLETE":
            continue
        w = [round(t.params[n], 6) for n in ("w1", "w2", "w3", "w4")]
        for seed, value in enumerate(t.user_attrs["result"]["tasks"]):
            rows.append(SweepRow.from_record(["sweep", *w, seed], value))
    return rows


def _cell(s) -> str:
    err = "–" if s.mean_error_m is None else f"{s.mean_error_m:.3f}"
    w = ", ".join(f"{v:.2f}" for v in s.weights)
    return f"({w}) | {s.success_rate:.0%} | {err} | {s.tau:.3f}"


def _compare(folders: list[str]) -> None:
    if len(folders) % 2:
        raise SystemExit("compare takes pairs: SWEEP_DIR TUNE_DIR ...")
    print("| shapes | sweep tasks | best swept w | success | error (m) | tau | tune tasks "
          "| best tuned w | success | error (m) | tau | tuned ≥ swept |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for sweep_dir, tune_dir in zip(folders[::2], folders[1::2]):
        header = json.loads((Path(sweep_dir) / "tasks.jsonl").read_text().splitlines()[0])
        swept = _sweep_rows(Path(sweep_dir))
        tuned = _tune_rows(Path(tune_dir))
        a, b = summarize(swept)[0], summarize(tuned)[0]
        at_least = summary_rank(b)[:4] <= summary_rank(a)[:4]
        print(f"| {','.join(header['shapes'])} | {len(swept)} | {_cell(a)} | {len(tuned)} | "
              f"{_cell(b)} | {'yes' if at_least else 'no'} |")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    r = sub.add_parser("rate")
    r.add_argument("--budget", type=int, default=12)
    r.add_argument("--processes", type=int, nargs="+", default=[1, 2])
    r.add_argument("extra", nargs=argparse.REMAINDER)
    c = sub.add_parser("compare")
    c.add_argument("folders", nargs="+")
    a = p.parse_args()
    if a.what == "compare":
        _compare(a.folders)
        return
    extra = a.extra[1:] if a.extra[:1] == ["--"] else a.extra
    for n in a.processes:
        wall, span = _rate(a.budget, n, extra)
        print(f"{n} process(es), budget {a.budget}: {wall:.2f} tasks/min over the commands' "
              f"wall time, {span:.2f} over the trials' span", flush=True)


if __name__ == "__main__":
    main()
