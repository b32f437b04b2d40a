"""``run-study paper``: end to end with a few trials and tiny budgets, determinism, resume
after an interrupt and after SIGKILL, and bad input through the real command."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from geometry import load_map
from geometry.maps import PAPER_MAP
from geometry.planfile import load_plan
from studies.cli import main
from studies.paper import (FIGURE_NAMES, PLANNERS, RESULT_COLUMNS, SCENARIOS, STORE_NAME,
                           Budgets, PaperStudy, TrialRow, planner_folder, run_paper_study,
                           study_emitters, trial_rows)
from studies.paper.findings import findings
from studies.paper.report import Timing, render_report
from studies.paper.stats import summarize
from studies.runner import ResultStore

ROOT = Path(__file__).resolve().parents[1]
TRIALS = 3
TINY = Budgets(maxiter_omni=3, maxiter_directional=1, popsize=5, refine_points=200,
               refine_maxiter=5)
TINY_ARGS = ["--maxiter-omni", "3", "--maxiter-directional", "1", "--popsize", "5",
             "--refine-points", "200", "--refine-maxiter", "5"]
STUDY = PaperStudy(trials=TRIALS, seed=0, budgets=TINY)
# One worker runs this module (pytest -n 2 --dist loadgroup), so that the two-minute study of
# the module fixture runs once rather than once per worker.
pytestmark = pytest.mark.xdist_group("paper_study")


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "studies.cli", "paper", *args]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture(scope="module")
def full_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("paper") / "study"
    run = run_paper_study(STUDY, out, workers=2)
    assert run.rows == len(SCENARIOS) * 2 * 2 * TRIALS and run.tasks_resumed == 0
    return out


def _read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        return list(reader.fieldnames or []), list(reader)


# --------------------------------------------------------------------------- end to end


@pytest.mark.slow
def test_files_columns_and_paired_emitters(full_run):
    out = full_run
    header, rows = _read_csv(out / "results.csv")
    assert header == list(RESULT_COLUMNS)
    assert len(rows) == len(SCENARIOS) * len(PLANNERS) * 2 * TRIALS
    keys = {(r["scenario"], r["planner"], r["estimator"], r["trial"]) for r in rows}
    assert len(keys) == len(rows)
    # Every scenario, planner and estimator saw the same emitter in trial j.
    for j in range(TRIALS):
        emitters = {(r["x"], r["y"], r["pt_dbm"], r["f_hz"]) for r in rows
                    if r["trial"] == str(j)}
        assert len(emitters) == 1, f"trial {j} saw {len(emitters)} different emitters"
    world = load_map(PAPER_MAP)
    drawn = study_emitters(world, TRIALS, STUDY.seed)
    for r in rows:
        em = drawn[int(r["trial"])]
        assert abs(float(r["x"]) - em.x) <= 1e-6 and abs(float(r["y"]) - em.y) <= 1e-6
        assert abs(float(r["pt_dbm"]) - em.pt_dbm) <= 1e-6
        assert abs(float(r["f_hz"]) - em.freq_hz) <= 1.0
        assert 20.0 <= float(r["pt_dbm"]) <= 30.0 and 0.4e9 <= float(r["f_hz"]) <= 2.4e9
        assert r["success"] in ("0", "1")
        if r["success"] == "1":
            err = np.hypot(float(r["est_x"]) - float(r["x"]), float(r["est_y"]) - float(r["y"]))
            assert abs(err - float(r["error_m"])) <= 2e-6
        else:
            assert r["error_m"] == ""
    for s in SCENARIOS:
        for planner in PLANNERS:
            plan = load_plan(out / "plans" / s.name / planner_folder(planner) / "plan.yaml")
            assert plan.sensing.antenna == s.sensing
            assert tuple(p.shape for p in plan.patrols) == s.shapes
    report = (out / "report.md").read_text()
    for section in ("## Protocol in brief", "## Setup: seeds, weights, budgets, run time",
                    "## Results per scenario and variant", "## The paper's numbers beside ours",
                    "## Logistic regression of success",
                    "## Which of the paper's findings hold here",
                    "## Where our numbers differ, and why that may be", "## Figures"):
        assert section in report
    assert "80.25 %" in report and "98.75 %" in report and "tri,tri,sq,hex | 2 | 1 | 1 | 0.25" in report
    for name in FIGURE_NAMES:
        with Image.open(out / name) as img:
            img.verify()
        with Image.open(out / name) as img:
            assert img.format == "PNG" and img.size[0] >= 800 and img.size[1] >= 400


@pytest.mark.slow
def test_same_seed_interrupted_and_resumed_gives_identical_results(full_run, tmp_path):
    """A second run of the same seed, resumed in the plan stage, interrupted in the trial
    stage and resumed again, writes the same results.csv and plans.  To keep the test cheap
    it starts from a store holding every task of the first run but those of two scenarios
    (one directional plan costs ~10 s of GEOS scoring even at these budgets): their plans
    and all their trials are computed afresh."""
    out = tmp_path / "again"
    out.mkdir()
    redo = {"directional_sq_sq_sq_sq", "omni_hex_hex_hex_hex"}
    lines = (full_run / STORE_NAME).read_text().splitlines(keepends=True)
    prefix = [lines[0]] + [ln for ln in lines[1:] if json.loads(ln)["key"][1] not in redo]
    pending = len(redo) * (1 + len(PLANNERS) * TRIALS)
    assert len(prefix) == len(lines) - pending
    (out / STORE_NAME).write_text("".join(prefix))
    new_trials = []

    def stop_after_five_new_trials(p):
        if p.stage == "trials" and p.key is not None:
            new_trials.append(p.key)
            if len(new_trials) >= 5:
                raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_paper_study(STUDY, out, workers=2, progress=stop_after_five_new_trials)
    stored = (out / STORE_NAME).read_text().splitlines()
    # Every plan and five new trials, all of the scenarios redone: in-flight trials were
    # not stored.
    assert len(stored) == len(prefix) + len(redo) + 5
    assert {tuple(k)[1] for k in new_trials} <= redo
    assert not (out / "results.csv").exists()
    # Resumed in this process (workers=1): the worker count does not change the results.
    run = run_paper_study(STUDY, out, workers=1)
    assert run.tasks_resumed == len(stored) - 1
    assert (out / "results.csv").read_bytes() == (full_run / "results.csv").read_bytes()
    for s in SCENARIOS:
        for planner in PLANNERS:
            rel = Path("plans") / s.name / planner_folder(planner) / "plan.yaml"
            assert (out / rel).read_bytes() == (full_run / rel).read_bytes()


@pytest.mark.slow
def test_sigkilled_run_resumes_to_the_same_results(full_run, tmp_path):
    out = tmp_path / "killed"
    out.mkdir()
    lines = (full_run / STORE_NAME).read_bytes().split(b"\n")
    total = 1 + len(SCENARIOS) + len(SCENARIOS) * len(PLANNERS) * TRIALS
    # A store as an earlier kill leaves it: all plans, all but nine trials (to keep the
    # test cheap), a cut-short last line.
    cut = total - 9
    (out / STORE_NAME).write_bytes(b"\n".join(lines[:cut]) + b"\n" + lines[cut][:25])
    start = (out / STORE_NAME).read_bytes().count(b"\n")
    proc = subprocess.Popen(_command("--trials", str(TRIALS), "--seed", "0", "--workers", "2",
                                     "--out", str(out), "--quiet", *TINY_ARGS),
                            env=_env(), cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / STORE_NAME).read_bytes().count(b"\n") > start + 1:
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the run ended before it could be killed"
        # The whole process group: the command and its pool's worker processes.
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    grown = (out / STORE_NAME).read_bytes().count(b"\n")
    assert start + 1 < grown < total, "the kill did not land in the middle of the trials"
    # Resumed without --quiet: the progress bars go to stderr, a summary to stdout.
    done = subprocess.run(_command("--trials", str(TRIALS), "--seed", "0", "--workers", "2",
                                   "--out", str(out), *TINY_ARGS),
                          env=_env(), cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "trials:" in done.stderr and "robust success" in done.stderr
    assert f"{len(SCENARIOS) * len(PLANNERS) * 2 * TRIALS} result rows" in done.stdout
    assert (out / "results.csv").read_bytes() == (full_run / "results.csv").read_bytes()
    assert (out / STORE_NAME).read_bytes().count(b"\n") == total  # no task lost or repeated


# --------------------------------------------------------------------------- bad input


def _one_line_error(capsys, argv: list[str]) -> str:
    status = main(["paper", *argv])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


@pytest.mark.slow
def test_zero_trials_through_the_command(tmp_path):
    out = tmp_path / "never"
    res = subprocess.run(_command("--trials", "0", "--out", str(out)), env=_env(),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and "Traceback" not in res.stderr
    assert "--trials" in res.stderr and "integer >= 1" in res.stderr
    assert not out.exists()


def test_unwritable_out(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_bytes(b"keep me\n")
    err = _one_line_error(capsys, ["--trials", "2", "--out", str(blocker / "study")])
    assert "--out" in err
    err = _one_line_error(capsys, ["--trials", "2", "--out", str(blocker)])
    assert "--out" in err and "a folder" in err
    assert blocker.read_bytes() == b"keep me\n"


@pytest.mark.slow
@pytest.mark.parametrize("argv,named", [
    (["--seed", "1"], "seed"),
    (["--trials", "4"], "trials"),
    (["--popsize", "6"], "budgets"),
    (["--weights", "sq,sq,sq,sq=1,1,1,1"], "weights"),
])
def test_out_of_another_study_is_refused_and_untouched(full_run, tmp_path, capsys, argv, named):
    other = tmp_path / "other"
    shutil.copytree(full_run, other)
    before = _snapshot(other)
    # The study's own arguments, then the one that differs (argparse keeps the last).
    err = _one_line_error(capsys, ["--trials", str(TRIALS), "--seed", "0", *TINY_ARGS,
                                   "--out", str(other), *argv])
    assert "--out" in err and STORE_NAME in err and named in err
    assert _snapshot(other) == before


def test_folder_of_another_kind_is_refused_and_untouched(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / STORE_NAME).write_text('{"kind": "sweep"}\n{"key": ["x"], "value": 1}\n')
    lost = tmp_path / "lost-store"
    lost.mkdir()
    (lost / "results.csv").write_text("precious\n")
    for folder in (sweep, lost):
        before = _snapshot(folder)
        err = _one_line_error(capsys, ["--trials", "2", *TINY_ARGS, "--out", str(folder)])
        assert "--out" in err
        assert _snapshot(folder) == before


@pytest.mark.parametrize("argv", [["--workers", "0"], ["--seed", "-1"], ["--trials", "x"],
                                  ["--weights", "tri,tri=1,1,1,1"],
                                  ["--weights", "sq,sq,sq,sq=1,1,1"],
                                  ["--maxiter-directional", "0"], ["--popsize", "4"],
                                  ["--scheduler", "localhost"]])
def test_bad_arguments(tmp_path, capsys, argv):
    out = tmp_path / "never"
    _one_line_error(capsys, [*argv, "--out", str(out)])
    assert not out.exists()


# --------------------------------------------------------------------------- the report


@pytest.mark.slow
def test_report_verdicts_follow_the_numbers(full_run):
    # Rewrite the study's rows so that directional always fails: the report must then say
    # the directional-beats-omni finding does not hold (no hard-coded verdicts).
    store = ResultStore(full_run / STORE_NAME, STUDY.header())
    rows = trial_rows(store, STUDY)
    flipped = [TrialRow(**{**r.__dict__, "success": False, "est_x": None, "est_y": None,
                           "error_m": None}) if r.sensing == "directional" else r for r in rows]
    world = load_map(PAPER_MAP)
    verdicts = {(f.claim, f.variant): f.holds for f in findings(flipped, summarize(flipped),
                                                                [], world)}
    claim = "Directional sensing succeeds more often than omni"
    assert verdicts[(claim, ("de+casadi", "robust"))] is False
    plan_info = {s.name: store.get(["plan", s.name]) for s in SCENARIOS}
    text = render_report(STUDY, flipped, plan_info, Timing({}, 0.0, 0.0, 1, 0, 0), world)
    assert "| Directional sensing succeeds more often than omni | **does not hold** |" in text
