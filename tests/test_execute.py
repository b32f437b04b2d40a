"""The study task runner: serial, local processes, worker death, resume."""

from __future__ import annotations

import functools

import pytest

from geometry.errors import InputError
from studies.execute import connect_scheduler, run_tasks
from studies.store import ResultStore

from _study_tasks import die_once, square_noise

KEYS = [["k", n] for n in range(8)]
HEADER = {"kind": "runner-test"}


def _values(store):
    return sorted((tuple(k), v["value"]) for k, v in store.items())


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


def test_dead_worker_task_runs_again(tmp_path):
    store = ResultStore(tmp_path / "c.jsonl", HEADER)
    run_tasks(functools.partial(die_once, str(tmp_path)), KEYS, store, workers=2)
    assert (tmp_path / "died").exists()
    reference = ResultStore(tmp_path / "d.jsonl", HEADER)
    run_tasks(square_noise, KEYS, reference)
    assert _values(store) == _values(reference)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_bad_workers(tmp_path, workers):
    with pytest.raises(InputError, match="--workers"):
        run_tasks(square_noise, KEYS, ResultStore(tmp_path / "e.jsonl", HEADER),
                  workers=workers)


def test_bad_scheduler_address():
    with pytest.raises(InputError, match="--scheduler: expected a Dask scheduler address"):
        connect_scheduler("localhost")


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
