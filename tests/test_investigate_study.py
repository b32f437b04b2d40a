"""``run-study investigate``: a tiny loop study end to end, its table against its CSV,
resume after a kill, same seed same trials, and bad input (one line, exit 2)."""

from __future__ import annotations

import csv
import json
import shutil
import statistics
from pathlib import Path

import pytest
import yaml

from studies.cli import main
from studies.investigate import CSV_COLUMNS, HARD, NEAR_M, PASSES, conditions_name
from studies.sim import SimOptions

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "benchmarks" / "plans" / "partial_omni_a.yaml"
# Two loops, a few DE candidates, no refinement: a loop costs about two seconds.
TINY = ["--plan", str(PLAN), "--trials", "2", "--maxiter", "2", "--popsize", "8",
        "--refine", "none", "--workers", "1", "--figure-loops", "2", "--quiet"]


def _run(out, *extra):
    return main(["investigate", *TINY, "--out", str(out), *extra])


def _rows(out):
    with open(Path(out) / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _without_time(rows):
    return [{k: v for k, v in r.items() if k != "plan_seconds"} for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """One uninterrupted study, in this process."""
    out = tmp_path_factory.mktemp("ref") / "out"
    assert _run(out) == 0
    return out


# --------------------------------------------------------------------------- end to end


@pytest.mark.slow
def test_files_and_columns(reference):
    rows = _rows(reference)
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    assert [r["trial"] for r in rows] == ["0", "1"]
    for r in rows:
        assert r["investigated"] == "True"
        assert float(r["plan_seconds"]) > 0.0
        for p in PASSES:
            assert r[f"{p}_success"] in ("True", "False")
            # An error exactly when there is a fix.
            assert (r[f"{p}_error_m"] != "") == (r[f"{p}_success"] == "True")
    assert (reference / "loops.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (reference / "tasks.jsonl").read_text().splitlines()
    assert json.loads(lines[0])["kind"] == "investigate" and len(lines) == 3
    md = (reference / "investigate.md").read_text()
    assert "| figure | first pass (before) | second pass alone | fused (after) |" in md
    assert f"run-study investigate --plan {PLAN} --trials 2 --seed 0" in md


def _table(md):
    """The before → after table of investigate.md: figure -> [first, second, fused]."""
    out = {}
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 4 and cells[0] not in ("figure", "---"):
            out[cells[0]] = cells[1:]
    return out


def _share(k, n):
    return f"{100.0 * k / n:.0f} % ({k}/{n})" if n else "-"


@pytest.mark.slow
def test_the_table_follows_the_csv(reference):
    rows = _rows(reference)
    table = _table((reference / "investigate.md").read_text())
    n = len(rows)
    for i, p in enumerate(PASSES):
        fixes = [r for r in rows if r[f"{p}_success"] == "True"]
        errs = [float(r[f"{p}_error_m"]) for r in fixes]
        regions = [r for r in rows if r[f"{p}_region_area_m2"] != ""]
        assert table["fixes"][i] == _share(len(fixes), n)
        assert table["fixed within 2 m (share of all logs)"][i] == \
            _share(sum(e <= NEAR_M for e in errs), n)
        median = table["median error of the fixes"][i]
        if errs:
            assert float(median.removesuffix(" m")) == pytest.approx(
                statistics.median(errs), abs=0.005 + 1e-9)
        else:
            assert median == "-"
        assert table["region holds the truth"][i] == \
            _share(sum(r[f"{p}_region_holds"] == "True" for r in regions), len(regions))
        assert table["ellipse holds the truth (fixes)"][i] == \
            _share(sum(r[f"{p}_ellipse_holds"] == "True" for r in fixes), len(fixes))
        area = float(table["median region area"][i].split(" m²")[0])
        assert area == pytest.approx(
            statistics.median(float(r[f"{p}_region_area_m2"]) for r in regions), rel=0.006)
    md = (reference / "investigate.md").read_text()
    secs = statistics.median(float(r["plan_seconds"]) for r in rows)
    got = float(md.split("planning time: median ")[1].split(" s")[0])
    assert got == pytest.approx(secs, abs=0.006)


@pytest.mark.slow
def test_a_killed_study_resumes_without_repeating_a_trial(reference, tmp_path):
    """A store with trial 0 and half a line of trial 1 (a kill mid-write): the rerun keeps
    trial 0 as stored and computes trial 1 again, giving the uninterrupted results -- so
    trial 1's result also depends on its key alone (same seed, another process state)."""
    out = tmp_path / "out"
    out.mkdir()
    lines = (reference / "tasks.jsonl").read_text().splitlines(keepends=True)
    assert json.loads(lines[1])["key"] == ["investigate", 0]
    (out / "tasks.jsonl").write_text(lines[0] + lines[1] + lines[2][: len(lines[2]) // 2])
    assert _run(out) == 0
    again = (out / "tasks.jsonl").read_text().splitlines()
    assert len(again) == 3 and again[1] == lines[1].rstrip("\n")
    ref, got = _rows(reference), _rows(out)
    assert got[0] == ref[0]  # trial 0 was not run again: even its wall time is the stored one
    assert _without_time(got) == _without_time(ref)


@pytest.mark.slow
def test_same_seed_same_trial_whatever_the_trial_count(reference, tmp_path):
    """Trial 0 of a one-trial study is trial 0 of the two-trial one, to the last digit;
    another seed draws another emitter."""
    args = list(TINY)
    args[args.index("--trials") + 1] = "1"
    assert main(["investigate", *args, "--out", str(tmp_path / "one")]) == 0
    assert _without_time(_rows(tmp_path / "one")) == _without_time(_rows(reference))[:1]


def test_conditions_words():
    assert conditions_name(SimOptions()) == "protocol"
    assert conditions_name(SimOptions(**HARD)) == "hard"
    assert HARD["heading_noise_rad"] == pytest.approx(0.017453292519943295, abs=1e-15)


# --------------------------------------------------------------------------- bad input


@pytest.fixture(scope="module")
def schedule_plan(tmp_path_factory):
    """A version 2 plan (two phases of the same placement)."""
    d = yaml.safe_load(PLAN.read_text())
    v2 = {"version": 2, "map": d["map"], "sensing": d["sensing"],
          "phases": [{"index": k, "robots": d["robots"]} for k in range(2)], "transits": []}
    path = tmp_path_factory.mktemp("v2") / "schedule.yaml"
    path.write_text(yaml.safe_dump(v2))
    return path


@pytest.mark.parametrize("change, flag", [
    (("--trials", "0"), "--trials"),
    (("--trials", "many"), "--trials"),
    (("--seed", "-1"), "--seed"),
    (("--maxiter", "0"), "--maxiter"),
    (("--popsize", "3"), "--popsize"),
    (("--dropout", "1.5"), "--dropout"),
    (("--workers", "0"), "--workers"),
    (("--figure-loops", "-1"), "--figure-loops"),
    (("--refine", "ipopt"), "--refine"),
    (("--plan", "no/such/plan.yaml"), "no/such/plan.yaml"),
    (("--map", "no/such/map.yaml"), "no/such/map.yaml"),
])
def test_bad_input_is_one_line_exit_2(change, flag, tmp_path, capsys):
    args = list(TINY)
    if change[0] in args:
        args[args.index(change[0]) + 1] = change[1]
    else:
        args += list(change)
    assert main(["investigate", *args, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("run-study: error: ") and flag in err
    assert not (tmp_path / "out").exists()


def test_a_schedule_plan_is_refused(schedule_plan, tmp_path, capsys):
    args = list(TINY)
    args[args.index("--plan") + 1] = str(schedule_plan)
    assert main(["investigate", *args, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--plan" in err and "version 1" in err


def test_out_is_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("x")
    assert _run(tmp_path / "f") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err


@pytest.mark.slow
def test_a_store_of_other_arguments_is_refused(reference, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(reference, out)
    before = (out / "tasks.jsonl").read_bytes()
    assert _run(out, "--seed", "1") == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "seed" in err
    assert (out / "tasks.jsonl").read_bytes() == before


def test_ctrl_c_is_one_line_exit_130(monkeypatch, tmp_path, capsys):
    import studies.investigate.command as command  # noqa: PLC0415 - patched here only

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(command, "run_investigate_study", interrupted)
    assert _run(tmp_path / "out") == 130
    assert capsys.readouterr().err == "run-study: interrupted\n"
