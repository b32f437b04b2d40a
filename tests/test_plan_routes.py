"""``plan-routes`` end to end: outputs, determinism across workers, bad input."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from _plan_bytes import without_search_seconds

ROOT = Path(__file__).resolve().parents[1]
FAST = ["--maxiter", "3", "--popsize", "16", "--quiet"]


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "planner.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.slow
@pytest.mark.parametrize("refine", ["none", "casadi"])
def test_plan_yaml_is_byte_identical_whatever_workers(tmp_path, refine):
    outs, seconds = [], []
    for workers in ("1", "2"):
        out = tmp_path / f"w{workers}"
        proc = run([*FAST, "--refine", refine, "--seed", "7", "--workers", workers,
                    "--out", str(out)], tmp_path)
        assert proc.returncode == 0, proc.stderr
        text, timing = without_search_seconds((out / "plan.yaml").read_bytes())
        outs.append(text)
        seconds.append(timing)
    # Byte for byte, but for search.seconds, the one field wall time sets (contracts.md).
    assert outs[0] == outs[1]
    assert all(s > 0.0 for s in seconds)
    plan = yaml.safe_load((tmp_path / "w1" / "plan.yaml").read_text())
    assert plan["version"] == 1 and plan["seed"] == 7
    assert plan["search"]["method"] == ("de" if refine == "none" else "de+casadi")
    assert [r["shape"] for r in plan["robots"]] == ["tri", "tri", "sq", "hex"]
    assert set(plan["objective"]) >= {"weights", "f", "alpha", "beta", "gamma", "delta", "eta",
                                      "tau"}



@pytest.mark.slow
def test_default_run_writes_every_file(tmp_path):
    out = tmp_path / "out"
    proc = run(["--maxiter", "2", "--popsize", "16", "--refine", "none", "--out", str(out)],
               tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "swarm: f=" in proc.stdout
    for name in ("plan.yaml", "routes.png", "waypoints.csv", "routes.geojson"):
        assert (out / name).is_file(), name
    # The shipped paper map has a geo_origin, so the GPS exports are there too.
    assert sorted(p.name for p in (out / "nav2").iterdir()) == [f"robot{k}.yaml" for k in range(4)]
    assert len(list((out / "qgc").glob("*.plan"))) == 4
    assert not list(out.rglob("*.part"))


@pytest.mark.parametrize(
    "args, name",
    [(["--shapes", "tri,pent"], "--shapes"), (["--shapes", ""], "--shapes"),
     (["--shapes", "tri,,sq"], "--shapes"), (["--weights", "1,2,3"], "--weights"),
     (["--weights", "1,-2,3,4"], "--weights"), (["--weights", "1,x,3,4"], "--weights"),
     (["--weights", "1,2,3,11"], "--weights"), (["--seed", "1.5"], "--seed"),
     (["--seed", "abc"], "--seed"), (["--maxiter", "0"], "--maxiter"),
     (["--maxiter", "-3"], "--maxiter"), (["--sensing-range", "0"], "--sensing-range"),
     (["--sensing-range", "-2"], "--sensing-range"), (["--workers", "0"], "--workers"),
     (["--clearance", "nan"], "--clearance"), (["--antenna", "laser"], "arguments"),
     (["--map", "missing.yaml"], "missing.yaml")],
)
def test_bad_arguments_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, monkeypatch,
                                                             args, name):
    from planner.cli import main

    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    assert main([*args, "--out", str(out), "--quiet"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert name in lines[0] and "expected" in lines[0]
    assert lines[0].startswith("plan-routes: error: ")
    assert captured.out == ""
    assert not out.exists()


@pytest.mark.slow
def test_shapes_that_cannot_fit_the_map(tmp_path):
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text("boundary: [[0, 0], [1.2, 0], [1.2, 1.2], [0, 1.2]]\n")
    out = tmp_path / "out"
    proc = run(["--map", str(tiny), "--shapes", "hex", "--out", str(out)], tmp_path)
    assert proc.returncode == 2
    assert "--shapes" in proc.stderr and "hex" in proc.stderr and len(proc.stderr.splitlines()) == 1
    # check_fits names its keyword; plan-routes shows the flag.
    assert proc.stderr.startswith("plan-routes: error: --shapes: expected ")
    assert not out.exists()


def test_paper_map_is_shipped_inside_the_package():
    from geometry.maps import PAPER_MAP

    assert PAPER_MAP.read_bytes() == (ROOT / "examples" / "maps" / "paper.yaml").read_bytes()


def test_infeasible_plan_is_written_with_a_warning(tmp_path, capsys, monkeypatch):
    import dataclasses

    import planner.cli as cli

    real = cli.design

    def infeasible(*args, **kwargs):
        # The search's own result, with its routes declared too close to a wall.
        res = real(*args, **kwargs)
        m = dataclasses.replace(res.plan.metrics, eta=100.25)
        return dataclasses.replace(res, plan=dataclasses.replace(res.plan, metrics=m))

    monkeypatch.setattr(cli, "design", infeasible)
    out = tmp_path / "out"
    status = cli.main(["--shapes", "tri", "--maxiter", "1", "--popsize", "8", "--refine", "none",
                       "--out", str(out), "--quiet"])
    captured = capsys.readouterr()
    assert status == 0
    assert yaml.safe_load((out / "plan.yaml").read_text())["objective"]["eta"] == pytest.approx(
        100.25, abs=1e-9)
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "warning" in lines[0] and "eta = 100.250" in lines[0]


def test_feasible_plan_has_no_warning(tmp_path, capsys):
    from planner.cli import main

    out = tmp_path / "out"
    assert main(["--shapes", "sq", "--maxiter", "5", "--popsize", "16", "--refine", "none",
                 "--out", str(out), "--quiet"]) == 0
    assert yaml.safe_load((out / "plan.yaml").read_text())["objective"]["eta"] == 0
    assert capsys.readouterr().err == ""


def _spawned_workers(pid: int) -> int:
    """How many multiprocessing workers process ``pid`` has started (Linux /proc)."""
    try:
        children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except OSError:
        return 0
    count = 0
    for child in children:
        try:
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
        except OSError:
            continue
        count += b"spawn_main" in cmdline
    return count


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize("after", [1.0, 4.0], ids=["workers-starting", "searching"])
def test_ctrl_c_with_workers_is_one_line_and_exit_130(tmp_path, after):
    # As a terminal's Ctrl-C: SIGINT to the whole process group, while the two workers are
    # still importing the toolkit, or later while they score generations.
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "planner.cli", "--workers", "2", "--quiet",
                             "--out", str(out)], cwd=tmp_path, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while _spawned_workers(proc.pid) < 2 and proc.poll() is None:
            assert time.monotonic() < deadline, "the workers never started"
            time.sleep(0.05)
        time.sleep(after)
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert proc.returncode == 130, stderr
    assert stderr == "plan-routes: interrupted\n"
    assert "Traceback" not in stderr and stdout == ""
    assert not out.exists()
