"""The study task runner: serial, local processes, worker death, resume."""

from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from geometry.errors import InputError
from studies.runner.execute import connect_scheduler, run_tasks
from studies.runner.store import ResultStore

from _study_tasks import die_once, square_noise

KEYS = [["k", n] for n in range(8)]
HEADER = {"kind": "runner-test"}


def _values(store):
    return sorted((tuple(k), v["value"]) for k, v in store.items())


@pytest.mark.slow
def test_serial_and_pool_agree_and_resume_skips_done(tmp_path):
    serial = ResultStore(tmp_path / "a.jsonl", HEADER)
    seen = []
    out = run_tasks(square_noise, KEYS, serial, callback=lambda p: seen.append(p.done))
    assert seen == list(range(1, 9)) and len(out) == 8

    pooled = ResultStore(tmp_path / "b.jsonl", HEADER)
    # A run "killed" after three tasks: only those are stored.
    run_tasks(square_noise, KEYS[:3], pooled, workers=2)
    assert len(pooled) == 3
    calls = []
    run_tasks(square_noise, KEYS, pooled, workers=2, callback=lambda p: calls.append(p))
    assert len(calls) == 5 and calls[-1].done == 8 and calls[-1].resumed == 3
    assert _values(ResultStore(tmp_path / "b.jsonl", HEADER)) == _values(serial)


@pytest.mark.slow
def test_dead_worker_task_runs_again(tmp_path):
    store = ResultStore(tmp_path / "c.jsonl", HEADER)
    run_tasks(functools.partial(die_once, str(tmp_path)), KEYS, store, workers=2)
    assert (tmp_path / "died").exists()
    reference = ResultStore(tmp_path / "d.jsonl", HEADER)
    run_tasks(square_noise, KEYS, reference)
    assert _values(store) == _values(reference)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_bad_workers(tmp_path, workers):
    with pytest.raises(InputError, match="run_tasks: workers"):
        run_tasks(square_noise, KEYS, ResultStore(tmp_path / "e.jsonl", HEADER),
                  workers=workers)


def test_bad_scheduler_address():
    with pytest.raises(InputError, match="connect_scheduler: address: expected a Dask scheduler "
                       "address"):
        connect_scheduler("localhost")


@pytest.mark.slow
def test_dask_local_cluster_survives_a_dead_worker(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster:
        store = ResultStore(tmp_path / "f.jsonl", HEADER)
        run_tasks(functools.partial(die_once, str(tmp_path)), KEYS, store,
                  scheduler=cluster.scheduler_address)
    assert (tmp_path / "died").exists()
    reference = ResultStore(tmp_path / "g.jsonl", HEADER)
    run_tasks(square_noise, KEYS, reference)
    assert _values(store) == _values(reference)


_INTERRUPT_SCRIPT = """
import functools, sys
sys.path.insert(0, {tests!r})
from studies.runner.execute import run_tasks
from studies.runner.store import ResultStore
from _study_tasks import slow_marked
store = ResultStore({out!r}, {{"kind": "interrupt-test"}})
try:
    run_tasks(functools.partial(slow_marked, {marks!r}), [["k", n] for n in range(4)], store,
              workers=2)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(130)
"""


@pytest.mark.slow
def test_interrupt_stops_the_pool_without_waiting_for_running_tasks(tmp_path):
    # SIGINT to the parent alone (as `kill -INT` sends it; a terminal's Ctrl-C also reaches
    # the workers): before the fix the pool waited for both 120 s tasks.
    marks = tmp_path / "marks"
    marks.mkdir()
    script = _INTERRUPT_SCRIPT.format(tests=str(Path(__file__).parent),
                                      out=str(tmp_path / "s.jsonl"), marks=str(marks))
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60.0
        while len(list(marks.glob("started-*"))) < 2:
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.1)
        pids = [int(p.name.split("-")[1]) for p in marks.glob("started-*")]
        t0 = time.monotonic()
        os.kill(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=30.0)
        assert time.monotonic() - t0 < 15.0
        assert proc.returncode == 130 and "interrupted" in out
        for pid in pids:  # the workers are gone too
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                continue
            # A zombie that is not ours to reap is gone in every sense that matters here.
            with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
                assert fh.read().split()[2] == "Z"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
