"""``run-study tune``: the objective as one number, the seeded sampler, the budget, resume,
stale trials, two processes on one SQLite storage, a tiny study end to end, bad input.

Most tests drive :func:`studies.tune.run_tune` with a task that does not plan
(``_study_tasks.LoggedTuneTask`` in ``tests/``: it logs each start and end), so that the loop's
guarantees are checked in well under a second a test; one test runs the real command.
"""

from __future__ import annotations

import csv
import importlib.util
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from optuna.trial import TrialState

from geometry import Sensing, map_from_polygons
from geometry.errors import InputError
from geometry.planfile import load_plan
from studies.cli import main
from studies.sweep import SweepSpec, WeightSummary, summary_rank, summary_score
from studies.tune import (PARAMS, TuneSpec, open_storage, open_tune_study, run_tune,
                          storage_url)
from _study_tasks import LoggedTuneTask

ROOT = Path(__file__).resolve().parents[1]
SQUARE = [[0, 0], [20, 0], [20, 20], [0, 20]]


def _spec(sampler="tpe", seed=0):
    problem = SweepSpec(map_from_polygons(SQUARE), ("sq", "tri"), Sensing.default("omni"),
                        weights=((1, 1, 1, 1),), seeds=(0,), trials=2, maxiter=2, popsize=8)
    return TuneSpec(problem, sampler, seed)


def _study(tmp_path, spec=None, name="tune.db"):
    spec = spec or _spec()
    return open_tune_study(spec, open_storage(f"sqlite:///{tmp_path / name}")), spec


def _log(path):
    """(word, weights text, pid) per line of a LoggedTuneTask log."""
    if not Path(path).exists():
        return []
    return [tuple(line.split()) for line in Path(path).read_text().splitlines()]


def _complete(study):
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))


def _key(trial):
    return ",".join(f"{trial.params[n]:.6f}" for n in PARAMS)


# --------------------------------------------------------------------------- the objective


_summaries = st.builds(
    lambda infeasible, hits, err, tau: WeightSummary(
        (1.0, 1.0, 1.0, 1.0), 2, infeasible, hits / 40, None if hits == 0 else err, tau, 0.0),
    st.integers(0, 2), st.integers(0, 40),
    st.integers(0, 3000).map(lambda k: k / 100),  # errors 1 cm apart, up to 30 m
    st.floats(0.0, 1.0))


@settings(max_examples=200, deadline=None)
@given(st.lists(_summaries, min_size=2, max_size=8))
# Taus 1e-12 apart once ranked apart but scored equal: both now compare tau to 1e-6.
@example([WeightSummary((1.0, 1.0, 1.0, 1.0), 2, 0, 0.0, None, 0.0, 0.0),
          WeightSummary((1.0, 1.0, 1.0, 1.0), 2, 0, 0.0, None, 1e-12, 0.0)])
def test_summary_score_orders_as_the_sweep_ranks(summaries):
    by_rank = sorted(summaries, key=summary_rank)
    by_score = sorted(summaries, key=lambda s: summary_score(s, 40))
    assert [summary_rank(s) for s in by_score] == [summary_rank(s) for s in by_rank]


def test_summary_score_rejects_a_bad_trial_count():
    s = WeightSummary((1.0, 1.0, 1.0, 1.0), 1, 0, 0.5, 1.0, 0.5, 0.0)
    with pytest.raises(ValueError):
        summary_score(s, 0)


# --------------------------------------------------------------------------- the loop


@pytest.mark.slow
def test_same_seed_one_process_same_trials(tmp_path):
    """Past TPE's random start too (11 trials, 10 random): the model's draw repeats."""
    params = []
    for k, (seed, budget) in enumerate(((0, 11), (0, 11), (1, 2))):
        study, spec = _study(tmp_path, _spec(seed=seed), name=f"s{k}.db")
        run_tune(spec, study, budget=budget, task=LoggedTuneTask(tmp_path / f"log{k}"))
        params.append([t.params for t in study.get_trials(deepcopy=False)])
    assert params[0] == params[1] and len(params[0]) == 11
    assert params[2] != params[0][:2]


def test_budget_counts_finished_trials_and_a_rerun_resumes(tmp_path):
    log = tmp_path / "log"
    study, spec = _study(tmp_path)
    first = run_tune(spec, study, budget=3, task=LoggedTuneTask(log))
    assert (first.ran, first.resumed) == (3, 0)
    before = {t.number: t.params for t in _complete(study)}
    study, spec = _study(tmp_path)  # a new process would open it again
    again = run_tune(spec, study, budget=5, task=LoggedTuneTask(log))
    assert (again.ran, again.resumed) == (2, 3)
    after = {t.number: t.params for t in _complete(study)}
    assert len(after) == 5 and all(after[n] == p for n, p in before.items())
    ends = [w for word, w, _ in _log(log) if word == "end"]
    assert len(ends) == len(set(ends)) == 5
    assert run_tune(spec, study, budget=5, task=LoggedTuneTask(log)).ran == 0


def test_values_follow_the_sweep_ranking(tmp_path):
    study, spec = _study(tmp_path)
    run = run_tune(spec, study, budget=4, task=LoggedTuneTask(tmp_path / "log"))
    best = run.finished
    assert [r.value for r in best] == sorted(r.value for r in best)
    top = best[0]
    assert top.success_rate is not None and 0.0 <= top.success_rate <= 1.0
    assert math.isclose(top.value, study.best_value, rel_tol=0.0, abs_tol=1e-12)


def test_stale_trial_of_a_dead_process_runs_again(tmp_path):
    study, spec = _study(tmp_path)
    dead = study.ask({n: optuna.distributions.FloatDistribution(0, 10) for n in PARAMS})
    dead.set_user_attr("owner", f"{os.uname().nodename}/{2**22 + 7}/no-such-process")
    weights = _key(dead)
    log = tmp_path / "log"
    run_tune(spec, study, budget=2, task=LoggedTuneTask(log))
    trials = study.get_trials(deepcopy=False)
    assert trials[0].state == TrialState.FAIL and trials[0].user_attrs["note"] == "stale"
    retried = [t for t in _complete(study) if t.user_attrs.get("retry_of") == 0]
    assert len(retried) == 1 and _key(retried[0]) == weights
    assert len(_complete(study)) == 2


class _InterruptSecond(LoggedTuneTask):
    def __call__(self, weights):
        if len(_log(self.log)) >= 2:
            raise KeyboardInterrupt
        return super().__call__(weights)


def test_interrupted_trial_is_queued_again(tmp_path):
    study, spec = _study(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        run_tune(spec, study, budget=3, task=_InterruptSecond(tmp_path / "log"))
    cut = study.get_trials(deepcopy=False)[1]
    assert cut.state == TrialState.FAIL and cut.user_attrs["note"] == "interrupted"
    run_tune(spec, study, budget=3, task=LoggedTuneTask(tmp_path / "log2"))
    retried = [t for t in _complete(study) if t.user_attrs.get("retry_of") == 1]
    assert len(retried) == 1 and _key(retried[0]) == _key(cut)
    assert len(_complete(study)) == 3


def test_a_live_process_trial_is_not_stale(tmp_path):
    study, spec = _study(tmp_path)
    live = study.ask({n: optuna.distributions.FloatDistribution(0, 10) for n in PARAMS})
    from studies.tune.study import fail_stale, process_owner  # noqa: PLC0415 - test only

    live.set_user_attr("owner", process_owner())
    assert fail_stale(study) == []
    assert study.get_trials(deepcopy=False)[0].state == TrialState.RUNNING


def test_another_study_in_the_storage_is_refused(tmp_path):
    _study(tmp_path)
    with pytest.raises(InputError, match="seed"):
        _study(tmp_path, _spec(seed=1))
    foreign = optuna.create_study(storage=f"sqlite:///{tmp_path / 'other.db'}",
                                  study_name="tune")
    foreign.set_user_attr("made_by", "someone else")
    with pytest.raises(InputError, match="without its header"):
        _study(tmp_path, name="other.db")


def test_storage_url_defaults_to_sqlite_in_out(tmp_path):
    assert storage_url(None, tmp_path) == f"sqlite:///{tmp_path.resolve() / 'tune.db'}"
    assert storage_url("sqlite:///x.db", tmp_path) == "sqlite:///x.db"


@pytest.mark.skipif(importlib.util.find_spec("cmaes") is None,
                    reason="Optuna's CMA-ES needs the cmaes package")
def test_cmaes_sampler_runs_and_repeats(tmp_path):
    params = []
    for k in range(2):
        study, spec = _study(tmp_path, _spec(sampler="cmaes"), name=f"c{k}.db")
        run_tune(spec, study, budget=10, task=LoggedTuneTask(tmp_path / f"log{k}"))
        params.append([t.params for t in study.get_trials(deepcopy=False)])
    assert params[0] == params[1] and len(params[0]) == 10


# --------------------------------------------------------------------------- processes


_DRIVER = """
import sys
from geometry import Sensing, map_from_polygons
from studies.sweep import SweepSpec
from studies.tune import TuneSpec, open_storage, open_tune_study, run_tune
from _study_tasks import LoggedTuneTask
url, log, budget, seconds = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
problem = SweepSpec(map_from_polygons([[0, 0], [20, 0], [20, 20], [0, 20]]), ("sq", "tri"),
                    Sensing.default("omni"), weights=((1, 1, 1, 1),), seeds=(0,), trials=2,
                    maxiter=2, popsize=8)
spec = TuneSpec(problem, "tpe", 0)
run_tune(spec, open_tune_study(spec, open_storage(url)), budget=budget,
         task=LoggedTuneTask(log, seconds))
"""


def _driver(url, log, budget, seconds):
    # The driver imports the project and the tests' helpers, as pytest's own path does.
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(ROOT / "tests")])}
    return subprocess.Popen([sys.executable, "-c", _DRIVER, url, str(log), str(budget),
                             str(seconds)], cwd=ROOT, env=env, stderr=subprocess.PIPE)


def _wait_for(condition, timeout=60.0):
    t0 = time.monotonic()
    while not condition():
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.05)


@pytest.mark.slow
def test_killed_run_resumes_without_repeating_a_finished_task(tmp_path):
    url, log = f"sqlite:///{tmp_path / 'tune.db'}", tmp_path / "log"
    first = _driver(url, log, 4, 0.4)
    _wait_for(lambda: [w for w, *_ in _log(log)].count("end") >= 2
              and _log(log)[-1][0] == "start")
    first.send_signal(signal.SIGKILL)
    first.wait(timeout=30)
    cut = _log(log)[-1][1]  # the task running when the process was killed
    second = _driver(url, log, 4, 0.0)
    assert second.wait(timeout=120) == 0, second.stderr.read().decode()
    study, _ = _study(tmp_path)
    done = _complete(study)
    ends = [w for word, w, _ in _log(log) if word == "end"]
    assert len(done) == 4 and len(ends) == len(set(ends)) == 4
    assert sorted(_key(t) for t in done) == sorted(ends)
    stale = [t for t in study.get_trials(deepcopy=False) if t.state == TrialState.FAIL]
    assert [(_key(t), t.user_attrs["note"]) for t in stale] == [(cut, "stale")]


@pytest.mark.slow
def test_two_processes_share_one_sqlite_study_no_task_twice(tmp_path):
    url, log = f"sqlite:///{tmp_path / 'tune.db'}", tmp_path / "log"
    procs = [_driver(url, log, 6, 0.4) for _ in range(2)]
    for p in procs:
        assert p.wait(timeout=120) == 0, p.stderr.read().decode()
    study, _ = _study(tmp_path)
    done = _complete(study)
    ends = [(w, pid) for word, w, pid in _log(log) if word == "end"]
    assert len(done) == 6 and len(ends) == len({w for w, _ in ends}) == 6
    assert sorted(_key(t) for t in done) == sorted(w for w, _ in ends)
    assert len({pid for _, pid in ends}) == 2, "both processes ran tasks"
    starts = [w for word, w, _ in _log(log) if word == "start"]
    assert len(starts) == 6, "no task started and given up"


@pytest.mark.slow
def test_local_processes_run_the_trials(tmp_path):
    study, spec = _study(tmp_path)
    run = run_tune(spec, study, budget=4, n_jobs=2, task=LoggedTuneTask(tmp_path / "log", 0.2))
    assert run.ran == 4 and len(_complete(study)) == 4
    assert len({pid for _, _, pid in _log(tmp_path / "log")}) == 2


@pytest.mark.slow
def test_dask_cluster_runs_the_trials(tmp_path):
    distributed = pytest.importorskip("distributed")
    study, spec = _study(tmp_path)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None, silence_logs=50) as cluster, \
            distributed.Client(cluster, set_as_default=False) as client:
        run = run_tune(spec, study, budget=4, n_jobs=2, scheduler=client,
                       task=LoggedTuneTask(tmp_path / "log", 0.1))
    assert run.ran == 4 and len(_complete(study)) == 4
    ends = [w for word, w, _ in _log(tmp_path / "log") if word == "end"]
    assert len(ends) == len(set(ends)) == 4


# --------------------------------------------------------------------------- the command


@pytest.fixture(scope="module")
def square_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("map") / "square.yaml"
    path.write_text("boundary: [[0, 0], [20, 0], [20, 20], [0, 20]]\n")
    return path


def _tune(square_map, out, *extra):
    # DE alone: the casadi refinement is the sweep's task's, tested with the sweep
    return ["tune", "--map", str(square_map), "--shapes", "sq,tri", "--maxiter", "2",
            "--popsize", "8", "--trials", "2", "--refine", "none", "--quiet", "--out",
            str(out), *extra]


@pytest.mark.slow
def test_tiny_study_end_to_end(square_map, tmp_path):
    out = tmp_path / "out"
    assert main(_tune(square_map, out, "--budget", "2")) == 0
    for name in ("tune.md", "trials.csv", "history.png", "importances.png", "slices.png",
                 "best/plan.yaml", "best/routes.png", "tune.db"):
        assert (out / name).is_file(), name
    with open(out / "trials.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["state"] for r in rows] == ["COMPLETE", "COMPLETE"]
    best = min(rows, key=lambda r: float(r["value"]))
    text = (out / "tune.md").read_text()
    assert f"w = ({', '.join(best[n] for n in PARAMS)})" in text
    assert "run-study sweep" in text and "--budget 2" in text and "--refine none" in text
    assert load_plan(out / "best" / "plan.yaml").robot_ids
    # the sweep line of tune.md gives the best trial's numbers to the last digit
    line = next(ln for ln in text.splitlines() if "run-study sweep" in ln)
    argv = shlex.split(line)[1:]
    argv[argv.index("--out") + 1] = str(tmp_path / "check")
    assert main([*argv, "--quiet"]) == 0
    with open(tmp_path / "check" / "sweep.csv", newline="") as fh:
        (swept,) = list(csv.DictReader(fh))
    for name in ("success_rate", "mean_error_m", "tau", "f"):
        assert swept[name] == best[name], name


@pytest.mark.parametrize("extra,flag", [
    (["--budget", "0"], "--budget"),
    (["--budget", "2", "--sampler", "random"], "--sampler"),
    (["--budget", "2", "--n-jobs", "0"], "--n-jobs"),
    (["--budget", "2", "--storage", "sqlite:////no/such/folder/t.db"], "--storage"),
    (["--budget", "2", "--storage", "nosuchdb://x"], "--storage"),
    (["--budget", "2", "--scheduler", "localhost:8786"], "--scheduler"),
])
def test_bad_input_one_line_exit_2(square_map, tmp_path, capsys, extra, flag):
    out = tmp_path / "never"
    assert main(_tune(square_map, out, *extra)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"error: {flag}:" in err, err
    assert not out.exists()


def test_cmaes_without_its_package_is_one_line(square_map, tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "cmaes" else real(name, *a))
    assert main(_tune(square_map, tmp_path / "never", "--budget", "2", "--sampler",
                      "cmaes")) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--sampler" in err and "cmaes" in err


def test_out_of_another_study_is_refused(square_map, tmp_path, capsys):
    out = tmp_path / "out"
    spec = _spec(seed=5)
    out.mkdir()
    open_tune_study(spec, open_storage(storage_url(None, out)))
    assert main(_tune(square_map, out, "--budget", "2")) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error: --out:" in err, err


@pytest.mark.slow
def test_unreachable_scheduler_is_one_line(square_map, tmp_path, capsys):
    out = tmp_path / "never"
    t0 = time.monotonic()
    assert main(_tune(square_map, out, "--budget", "2", "--scheduler",
                      "tcp://127.0.0.1:9")) == 2
    assert time.monotonic() - t0 < 30.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error: --scheduler:" in err and not out.exists()
