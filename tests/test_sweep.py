"""``run-study sweep``: weight vectors, a tiny sweep end to end (local and Dask), resume
after a kill, a worker killed mid-study, and bad input."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest

from geometry.errors import InputError
from geometry.planfile import load_plan
from studies.cli import main
from studies.runner import task_key
from studies.sweep import CSV_COLUMNS, KEY_DECIMALS, SAMPLE_RANGE
from studies.sweep.weights import parse_grid, sample_weights

# A tiny problem: two robots on a 20 m square, a few DE generations, two emitters a task.
TINY = ["--shapes", "sq,tri", "--maxiter", "2", "--popsize", "8", "--trials", "2", "--quiet"]
GRID = "w1=1:3:2"            # two weight vectors: w1 = 1, 3 (w2..w4 at the defaults)
METRICS = ("f", "alpha", "beta", "gamma", "delta", "tau")


@pytest.fixture(scope="module")
def square_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("map") / "square.yaml"
    path.write_text("boundary: [[0, 0], [20, 0], [20, 20], [0, 20]]\n")
    return path


def _sweep(square_map, out, *extra):
    return ["sweep", "--map", str(square_map), *TINY, "--out", str(out), *extra]


def _rows(out):
    with open(Path(out) / "sweep.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _without_time(rows):
    """Every column but the wall time, as text: the files must agree to the last digit."""
    return [{k: v for k, v in r.items() if k != "plan_seconds"} for r in rows]


def _records(out):
    lines = (Path(out) / "tasks.jsonl").read_text().splitlines()
    return [json.loads(line) for line in lines[1:]]


@pytest.fixture(scope="module")
def reference(square_map, tmp_path_factory):
    """One uninterrupted local sweep, in this process."""
    out = tmp_path_factory.mktemp("ref") / "out"
    assert main(_sweep(square_map, out, "--grid", GRID, "--workers", "1")) == 0
    return out


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as c:
        yield c


# --------------------------------------------------------------------------- weight vectors


def test_grid_values_defaults_and_order():
    got = parse_grid("w1=1:3:3, w4 = 0.5")
    assert got == [(1.0, 1.0, 1.0, 0.5), (2.0, 1.0, 1.0, 0.5), (3.0, 1.0, 1.0, 0.5)]
    assert parse_grid("w2=0:1:2,w3=4") == [(2.0, 0.0, 4.0, 0.25), (2.0, 1.0, 4.0, 0.25)]
    # Rounded to fixed decimals, so the task keys are stable text.
    thirds = parse_grid("w1=0:1:4")
    assert [w[0] for w in thirds] == [0.0, 0.333333, 0.666667, 1.0]
    assert len(parse_grid("w1=0:10:3,w2=0:10:3,w3=0:10:2,w4=0:10:2")) == 36


@pytest.mark.parametrize("n", [1, 7, 50])
def test_samples_in_box_reproducible_any_n(n):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "not a power of two" warning for any n
        a = sample_weights(n, seed=3)
    assert len(a) == n and a == sample_weights(n, seed=3) and a != sample_weights(n, seed=4)
    lo, hi = SAMPLE_RANGE
    assert all(lo <= v <= hi and round(v, KEY_DECIMALS) == v for w in a for v in w)


@pytest.mark.parametrize("n", [0, -1, 2.5, True])
def test_samples_bad_n(n):
    with pytest.raises(InputError, match="sample_weights: n"):
        sample_weights(n)


# --------------------------------------------------------------------------- end to end


@pytest.mark.slow
def test_tiny_sweep_end_to_end(reference):
    rows = _rows(reference)
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    assert len(rows) == 2
    assert [(float(r["w1"]), float(r["w2"]), float(r["w3"]), float(r["w4"]), r["seed"])
            for r in rows] == [(1.0, 1.0, 1.0, 0.25, "0"), (3.0, 1.0, 1.0, 0.25, "0")]
    for r in rows:
        for m in METRICS[1:]:
            assert -1e-9 <= float(r[m]) <= 1 + 1e-9, (m, r[m])
        assert float(r["f"]) < 0.0  # any sane plan covers part of the map
        assert float(r["success_rate"]) in (0.0, 0.5, 1.0)  # two trials
        assert r["mean_error_m"] == "" or 0.0 <= float(r["mean_error_m"]) < 30.0
        assert r["mean_error_m"] != "" or float(r["success_rate"]) == 0.0
        assert 0.0 < float(r["plan_seconds"]) < 120.0
    assert len(_records(reference)) == 2
    report = (reference / "sweep.md").read_text()
    assert "## Best weights" in report and "higher success rate" in report
    assert "best/routes.png" in report and "sweep.png" in report
    for name in ("sweep.png", "best/routes.png"):
        assert (reference / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plan = load_plan(reference / "best" / "plan.yaml")
    assert [p.shape for p in plan.patrols] == ["sq", "tri"]


@pytest.mark.slow
def test_local_cluster_gives_the_same_sweep(reference, square_map, cluster, tmp_path):
    out = tmp_path / "dask"
    assert main(_sweep(square_map, out, "--grid", GRID,
                       "--scheduler", cluster.scheduler_address)) == 0
    assert _without_time(_rows(out)) == _without_time(_rows(reference))


@pytest.mark.slow
def test_killed_sweep_resumes_to_the_uninterrupted_result(reference, square_map, tmp_path):
    out = tmp_path / "killed"
    cmd = [sys.executable, "-c", "import sys; from studies.cli import main; "
           "sys.exit(main(sys.argv[1:]))", *_sweep(square_map, out, "--grid", GRID,
                                                   "--workers", "1")]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    store = out / "tasks.jsonl"
    deadline = time.monotonic() + 60
    try:
        # SIGKILL the moment the first task is stored (header + one record).
        while time.monotonic() < deadline and proc.poll() is None:
            if store.exists() and store.read_bytes().count(b"\n") >= 2:
                proc.send_signal(signal.SIGKILL)
                break
            time.sleep(0.01)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert len(_records(out)) == 1 and not (out / "sweep.csv").exists()

    assert main(_sweep(square_map, out, "--grid", GRID, "--workers", "1")) == 0
    assert _without_time(_rows(out)) == _without_time(_rows(reference))
    keys = [task_key(r["key"]) for r in _records(out)]
    assert len(keys) == 2 and len(set(keys)) == 2  # nothing repeated


@pytest.mark.slow
def test_worker_killed_mid_study_still_completes(reference, square_map, cluster, tmp_path):
    from distributed import Client

    out = tmp_path / "dead-worker"
    killed: list[int] = []
    finished = threading.Event()

    def assassin():
        store = out / "tasks.jsonl"
        with Client(cluster.scheduler_address, set_as_default=False) as client:
            while not finished.is_set() and not killed:
                if store.exists() and store.read_bytes().count(b"\n") >= 2:
                    busy = [w for w, tasks in client.processing().items() if tasks]
                    if busy:
                        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                        os.kill(pid, signal.SIGKILL)
                        killed.append(pid)
                time.sleep(0.02)

    thread = threading.Thread(target=assassin, daemon=True)
    thread.start()
    # Four weight vectors (w1 = 1, 2, 3, 4): the first stored task leaves others running.
    try:
        rc = main(_sweep(square_map, out, "--grid", "w1=1:4:4",
                         "--scheduler", cluster.scheduler_address))
    finally:
        finished.set()
        thread.join(timeout=10)
    assert rc == 0 and len(killed) == 1
    rows = _rows(out)
    assert [float(r["w1"]) for r in rows] == [1.0, 2.0, 3.0, 4.0]
    assert len({task_key(r["key"]) for r in _records(out)}) == len(_records(out)) == 4
    # The tasks the reference ran too (w1 = 1 and 3) came out the same.
    picked = [r for r in rows if r["w1"] in ("1", "3")]
    assert _without_time(picked) == _without_time(_rows(reference))


# --------------------------------------------------------------------------- bad input

BAD = [
    (["--grid", "w1"], "--grid: part 1"),
    (["--grid", "w5=1"], "--grid: part 1"),
    (["--grid", "w1=1:2"], "start:stop:count"),
    (["--grid", "w1=a:2:3"], "expected start to be a weight in [0, 10]"),
    (["--grid", "w1=1:2:0"], "count to be an integer"),
    (["--grid", "w1=1:2:2.5"], "count to be an integer"),
    (["--grid", "w1=1:2:1"], "count >= 2"),
    (["--grid", "w1=1,w1=2"], "at most once"),
    (["--grid", "w1=1;w2=2"], "--grid: part 1"),
    (["--grid", "w1=1,,w2=2"], "--grid: part 2"),
    (["--grid", ""], "--grid: expected comma-separated"),
    (["--grid", "w2=nan"], "a weight in [0, 10]"),
    (["--grid", "w1=11"], "the value to be a weight in [0, 10], found '11'"),
    (["--grid", "w2=-1"], "the value to be a weight in [0, 10], found '-1'"),
    (["--grid", "w3=0:11:3"], "stop to be a weight in [0, 10]"),
    (["--samples", "0"], "--samples: expected an integer >= 1"),
    (["--samples", "many"], "--samples"),
    (["--grid", "w1=1", "--samples", "3"], "not allowed with"),
    ([], "one of the arguments --grid --samples is required"),
    (["--grid", "w1=1", "--trials", "0"], "--trials"),
    (["--grid", "w1=1", "--seeds", "0"], "--seeds"),
    (["--grid", "w1=1", "--workers", "0"], "--workers"),
    (["--grid", "w1=1", "--shapes", "sq,oct"], "--shapes: expected item 2 to be one of tri, sq, hex"),
    (["--grid", "w1=1", "--scheduler", "localhost:8786"], "--scheduler"),
]


@pytest.mark.parametrize("extra,message", BAD, ids=[" ".join(b[0]) or "none" for b in BAD])
def test_bad_input_one_line_exit_2(square_map, tmp_path, capsys, extra, message):
    out = tmp_path / "never"
    assert main(_sweep(square_map, out, *extra)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("run-study: error: "), err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_missing_map_exit_2(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["sweep", "--map", str(tmp_path / "nope.yaml"), "--grid", "w1=1",
                 "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope.yaml" in err and not out.exists()


@pytest.mark.slow
def test_unreachable_scheduler_fails_fast(square_map, tmp_path):
    out = tmp_path / "never"
    cmd = [sys.executable, "-c", "import sys; from studies.cli import main; "
           "sys.exit(main(sys.argv[1:]))",
           *_sweep(square_map, out, "--grid", "w1=1", "--scheduler", "tcp://127.0.0.1:9")]
    t0 = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert time.monotonic() - t0 < 30.0
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "--scheduler" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr and not out.exists()


@pytest.mark.slow
def test_out_of_another_study_is_refused_untouched(reference, square_map, tmp_path, capsys):
    out = tmp_path / "other"
    shutil.copytree(reference, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    # Another trial count is another study.
    args = _sweep(square_map, out, "--grid", GRID, "--workers", "1")
    args[args.index("--trials") + 1] = "3"
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out: tasks.jsonl" in err and "trials" in err, err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
