"""Tests of localize.pipeline and the ``localize-emitter`` command: accuracy on noise-free
simulated logs, JSON Lines, the no-estimate case, bad input, and the picture."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from geometry import Patrol, Sensing, coverage, map_from_polygons
from geometry.commandline import cli_errors
from geometry.errors import InputError
from geometry.planfile import PlanFile, load_plan
from localize import Located, RobustSolver, localize, localize_batch, read_log
from localize.cli import FLAGS, PROG, main
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.sim.rf import observe, received_power_dbm
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log

WEIGHTS = (1.0, 1.0, 1.0, 1.0)
NOISE_FREE = SimOptions(noise_sigma_db=0.0)
TOL_M = 0.15  # accuracy asked of both estimators on noise-free logs
REPO = Path(__file__).resolve().parents[1]
HEADER = "robot,t,x,y,yaw,antenna,offset,rss_dbm"
FIELDS = {"log", "success", "x", "y", "lines_used", "covariance", "error_ellipse_95",
          "cep50_m", "reason", "estimator", "region", "region_area_m2", "posterior"}

# (antenna, patrols, emitter inside the explicit region of robot `k`, k).  One emitter per
# antenna: these test the pipeline and the command.  The accuracy claim over all of E_r is
# measured by benchmarks/bench_noise_free.py, and the paper estimator does NOT meet it for
# directional antennas (raw maxima are biased by the distance term; median 0.35 m there).
CASES = {
    "omni": ("omni", [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0)],
             Emitter(9.0, 11.0), 0),
    "directional": ("directional",
                    [Patrol("tri", (10, 12), 0.4, 8.0), Patrol("sq", (28, 15), 0.1, 6.0)],
                    Emitter(27.0, 17.0), 1),
}


@pytest.fixture(scope="module")
def setup(tmp_path_factory) -> dict[str, tuple[PlanFile, Path, Path, Emitter]]:
    """Per antenna: the plan, its plan.yaml, a noise-free log and the emitter."""
    out = {}
    for name, (antenna, patrols, emitter, k) in CASES.items():
        folder = tmp_path_factory.mktemp(name)
        world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source=name)
        s = Sensing.default(antenna)
        plan = Plan.from_patrols(world, s, WEIGHTS, metrics(patrols, world, s, WEIGHTS),
                                 patrols, seed=1)
        plan_path = write_plan(plan, folder / "plan.yaml")
        pf = load_plan(plan_path)
        cov = coverage(list(pf.patrols), pf.sensing)
        assert cov.explicit[k].contains(shapely.Point(emitter.x, emitter.y))
        log_path = write_log(simulate_log(pf, emitter, NOISE_FREE, rng=1), folder / "log.csv")
        out[name] = (pf, Path(plan_path), Path(log_path), emitter)
    return out


@pytest.fixture(scope="module")
def far_log(setup, tmp_path_factory) -> Path:
    """A valid log that yields no line: the emitter far outside everything."""
    pf = setup["omni"][0]
    return write_log(simulate_log(pf, Emitter(400.0, 400.0), NOISE_FREE, rng=1),
                     tmp_path_factory.mktemp("far") / "far.csv")


def _run(capsys, argv: list[str]) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


# --------------------------------------------------------------------------- pipeline


@pytest.mark.parametrize("name", ["omni", "directional"])
@pytest.mark.parametrize("estimator", ["paper", "robust"])
@pytest.mark.parametrize("with_plan", [True, False])
def test_localize_finds_the_emitter(setup, name, estimator, with_plan):
    pf, _, log_path, em = setup[name]
    r = localize(read_log(log_path), plan=pf if with_plan else None, estimator=estimator)
    assert isinstance(r, Located)
    assert r.estimate.success, r.estimate.reason
    assert math.hypot(r.estimate.x - em.x, r.estimate.y - em.y) <= TOL_M
    assert len(r.lines) >= 2 and r.runs


def test_localize_world_defaults_to_plan_and_reused_solver_is_exact(setup):
    pf, _, log_path, _ = setup["directional"]
    log = read_log(log_path)
    solver = RobustSolver()
    a = localize(log, plan=pf, solver=solver).estimate
    b = localize(log, plan=pf, solver=solver).estimate
    c = localize(log, world=pf.world, plan=pf).estimate
    assert a.x == pytest.approx(b.x, abs=1e-12) and a.y == pytest.approx(b.y, abs=1e-12)
    assert a.x == pytest.approx(c.x, abs=1e-9) and a.y == pytest.approx(c.y, abs=1e-9)


def test_localize_rejects_unknown_estimator(setup):
    with pytest.raises(InputError, match="localize: estimator"):
        localize(read_log(setup["omni"][2]), estimator="magic")


def test_localize_names_its_keywords_in_errors(setup):
    log = read_log(setup["omni"][2])
    with pytest.raises(InputError) as info:
        localize(log, level_drop_db=0.0)
    assert (info.value.source, info.value.field) == ("localize", "level_drop_db")
    with pytest.raises(InputError) as info:
        localize(log, estimator="paper", shadowing_corr_m=-1.0)  # checked for either
    assert (info.value.source, info.value.field) == ("localize", "shadowing_corr_m")


# --------------------------------------------------------------------------- command


def test_cli_translates_library_keywords_to_flags(capsys):
    for source, field, flag in (("PeakOptions", "level_drop_db", "--level-drop-db"),
                                ("localize", "shadowing_db", "--shadowing-db"),
                                ("localize", "estimator", "--estimator")):
        def fail() -> int:
            raise InputError(source, field, "a number > 0", "0")

        assert cli_errors(PROG, flags=FLAGS)(fail)() == 2
        err = capsys.readouterr().err
        assert err == f"localize-emitter: error: {flag}: expected a number > 0, found 0\n"


@pytest.mark.parametrize("name", ["omni", "directional"])
@pytest.mark.parametrize("estimator", ["paper", "robust"])
def test_cli_json_finds_emitter(setup, capsys, name, estimator):
    _, plan_path, log_path, em = setup[name]
    status, out, err = _run(capsys, [str(log_path), "--plan", str(plan_path),
                                     "--estimator", estimator, "--json"])
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert len(lines) == 1
    obj = json.loads(lines[0])
    assert FIELDS <= set(obj)
    assert obj["success"] is True and obj["estimator"] == estimator
    assert math.hypot(obj["x"] - em.x, obj["y"] - em.y) <= TOL_M
    assert obj["lines_used"] >= 2


def test_cli_shadowing_prior_widens_the_ellipse_not_the_fix(setup, capsys):
    _, plan_path, log_path, em = setup["omni"]
    fixes = []
    for extra in ([], ["--shadowing-db", "2", "--shadowing-corr", "4"]):
        status, out, err = _run(capsys, [str(log_path), "--plan", str(plan_path), "--json",
                                         *extra])
        assert status == 0 and err == ""
        fixes.append(json.loads(out))
    plain, aware = fixes
    assert aware["success"] and math.hypot(aware["x"] - em.x, aware["y"] - em.y) <= TOL_M
    assert aware["error_ellipse_95"]["a_m"] > plain["error_ellipse_95"]["a_m"]


def test_cli_level_drop_option_reaches_the_fits(capsys, tmp_path):
    # Robot r1 hears r0's directional edge profile 20 dB weaker: by default its fit is
    # rejected (one bearing line: no fix); with the check off both lines are used.
    n = 101
    xy = np.stack([np.linspace(0.0, 10.0, n), np.zeros(n)], axis=-1)
    psi = math.radians(60.0)
    power = received_power_dbm(xy, np.array([4.0, 5.0]), pt_dbm=25.0, freq_hz=1.4e9,
                               boresight=np.full(n, psi), gain_dbi=8.0)
    rss = np.asarray(observe(power, sensitivity_dbm=-30.0, noise_sigma_db=0.3,
                             rng=np.random.default_rng(8)), float)
    rows = {"robot": np.array(["r0"] * n + ["r1"] * n), "t": np.tile(0.2 * np.arange(n), 2),
            "x": np.tile(xy[:, 0], 2), "y": np.tile(xy[:, 1], 2), "yaw": np.zeros(2 * n),
            "antenna": np.array(["a0"] * (2 * n)), "offset": np.full(2 * n, psi),
            "rss_dbm": np.concatenate([rss, rss - 20.0])}
    path = write_log(rows, tmp_path / "two.csv")
    used = {}
    for value in ("10", "inf"):
        status, out, err = _run(capsys, [str(path), "--json", "--level-drop-db", value])
        assert status == 0 and err == ""
        used[value] = json.loads(out)["lines_used"]
    assert used["10"] == 1 and used["inf"] == 2


@pytest.mark.parametrize("value", ["inf", "25"])
def test_cli_level_drop_option(setup, capsys, value):
    # The protocol-like logs of these tests have no inconsistent levels: the same fix
    # whether the check is off, loose or at its default.
    _, plan_path, log_path, em = setup["directional"]
    base = [str(log_path), "--plan", str(plan_path), "--json"]
    status, out, _ = _run(capsys, base)
    assert status == 0
    default = json.loads(out)
    status, out, err = _run(capsys, [*base, "--level-drop-db", value])
    assert status == 0 and err == ""
    other = json.loads(out)
    assert other["success"] and math.hypot(other["x"] - em.x, other["y"] - em.y) <= TOL_M
    assert abs(other["x"] - default["x"]) <= 1e-9 and abs(other["y"] - default["y"]) <= 1e-9


def test_cli_json_lines_in_order(setup, far_log, capsys):
    o, d = setup["omni"][2], setup["directional"][2]
    logs = [str(d), str(far_log), str(o), str(d)]
    status, out, err = _run(capsys, [*logs, "--json"])
    assert status == 0 and err == ""
    objs = [json.loads(line) for line in out.splitlines()]
    assert [x["log"] for x in objs] == logs
    for obj in objs:
        assert FIELDS <= set(obj)
    assert [x["success"] for x in objs] == [True, False, True, True]
    cov = objs[0]["covariance"]
    assert len(cov) == 2 and all(len(row) == 2 for row in cov)
    assert cov[0][1] == pytest.approx(cov[1][0], abs=1e-12)
    ell = objs[0]["error_ellipse_95"]
    assert set(ell) == {"a_m", "b_m", "angle_deg"} and ell["a_m"] >= ell["b_m"] - 1e-12
    assert objs[0]["x"] == pytest.approx(objs[3]["x"], abs=1e-12)


@pytest.mark.slow
def test_cli_workers_give_the_one_process_output(setup, far_log, capsys):
    # Two spawned workers, each with its own solver: the same lines, in input order.
    o, d = setup["omni"][2], setup["directional"][2]
    logs = [str(d), str(far_log), str(o), str(d), str(o)]
    one = _run(capsys, [*logs, "--json", "--workers", "1"])
    two = _run(capsys, [*logs, "--json", "--workers", "2"])
    assert one[0] == two[0] == 0 and one[2] == two[2] == ""
    assert [json.loads(line)["log"] for line in two[1].splitlines()] == logs
    assert two[1] == one[1]


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_localize_batch_rejects_bad_workers(setup, workers):
    log = read_log(setup["omni"][2])
    with pytest.raises(InputError, match="localize_batch: workers: expected an integer >= 1"):
        list(localize_batch([log, log], workers=workers))


def test_localize_batch_in_process_equals_localize(setup):
    pf, _, log_path, _ = setup["omni"]
    log = read_log(log_path)
    got = list(localize_batch([log, [log, log]], plan=pf, region=False))
    want = [localize(log, plan=pf, region=False), localize([log, log], plan=pf, region=False)]
    for g, w in zip(got, want, strict=True):
        assert g.estimate.success == w.estimate.success
        assert abs(g.estimate.x - w.estimate.x) <= 1e-12
        assert abs(g.estimate.y - w.estimate.y) <= 1e-12


def test_cli_no_lines_is_not_an_error(far_log, setup, capsys):
    status, out, err = _run(capsys, [str(far_log), "--plan", str(setup["omni"][1]), "--json"])
    assert status == 0 and err == ""
    obj = json.loads(out)
    assert obj["success"] is False and obj["lines_used"] < 2
    assert obj["x"] is None and obj["covariance"] is None
    assert "line" in obj["reason"]
    status, out, _ = _run(capsys, [str(far_log)])
    assert status == 0 and "no success" in out and "reason:" in out


def test_cli_human_summary(setup, capsys):
    _, plan_path, log_path, em = setup["omni"]
    status, out, _ = _run(capsys, [str(log_path), "--plan", str(plan_path)])
    assert status == 0
    assert out.count("\n") == 1
    for word in (str(log_path), "success", "x=", "y=", "lines used=", "95% ellipse", "CEP50"):
        assert word in out
    x = float(out.split("x=")[1].split()[0])
    assert x == pytest.approx(em.x, abs=TOL_M)


def test_cli_map_option(setup, capsys, tmp_path):
    _, _, log_path, em = setup["omni"]
    m = tmp_path / "map.yaml"
    m.write_text("boundary: [[0, 0], [40, 0], [40, 30], [0, 30]]\n", encoding="utf-8")
    status, out, _ = _run(capsys, [str(log_path), "--map", str(m), "--json"])
    obj = json.loads(out)
    assert status == 0 and obj["success"] is True
    assert math.hypot(obj["x"] - em.x, obj["y"] - em.y) <= TOL_M


def test_cli_plot_writes_png(setup, capsys, tmp_path):
    _, plan_path, log_path, _ = setup["directional"]
    png = tmp_path / "fig.png"
    status, _, err = _run(capsys, [str(log_path), "--plan", str(plan_path), "--plot", str(png)])
    assert status == 0 and err == ""
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]  # no temp file left
    png2 = tmp_path / "nomap.png"
    assert main([str(log_path), "--plot", str(png2)]) == 0  # no plan: tracks
    assert png2.read_bytes()[:4] == b"\x89PNG"


# --------------------------------------------------------------------------- bad input


def _good_rows(setup) -> list[str]:
    return setup["omni"][2].read_text(encoding="utf-8").splitlines()


def _bad_log(setup, tmp_path, kind: str) -> tuple[Path, str | None, str | None]:
    """A bad log file, and the row and column its error must name (None when the whole
    file is at fault)."""
    rows = _good_rows(setup)
    path = tmp_path / f"{kind}.csv"

    def edit(row: int, column: str, value: str) -> None:
        cols = rows[0].split(",")
        fields = rows[row - 1].split(",")
        fields[cols.index(column)] = value
        rows[row - 1] = ",".join(fields)

    if kind == "empty":
        path.write_bytes(b"")
        return path, None, None
    if kind == "binary":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
        return path, None, None
    if kind == "missing_column":
        cols = rows[0].split(",")
        k = cols.index("yaw")
        rows = [",".join(f for j, f in enumerate(r.split(",")) if j != k) for r in rows]
        path.write_text("\n".join(rows) + "\n", encoding="utf-8")
        return path, None, "yaw"
    if kind == "text_number":
        edit(5, "x", "abc")
        col, row = "x", 5
    elif kind == "nan_pose":
        edit(6, "y", "nan")
        col, row = "y", 6
    elif kind == "time_backwards":
        edit(12, "t", "-5")
        col, row = "t", 12
    elif kind == "yaw_range":
        edit(7, "yaw", "7.5")
        col, row = "yaw", 7
    else:  # pragma: no cover
        raise AssertionError(kind)
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path, f"row {row}", col


BAD_LOGS = ["empty", "binary", "missing_column", "text_number", "nan_pose", "time_backwards",
            "yaw_range"]


@pytest.mark.parametrize("kind", BAD_LOGS)
def test_cli_bad_log_exit_2(setup, capsys, tmp_path, kind):
    path, row, col = _bad_log(setup, tmp_path, kind)
    png = tmp_path / "out.png"
    good = str(setup["omni"][2])
    status, out, err = _run(capsys, [good, str(path), "--json"])
    assert status == 2
    assert out == ""  # nothing written, not even the good log's line
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err
    if row is not None:
        assert row in err
    if col is not None:
        assert col in err
    status, out, err = _run(capsys, [str(path), "--plot", str(png)])
    assert status == 2 and out == "" and not png.exists()


def test_cli_header_only_log_is_bad_input(setup, capsys, tmp_path):
    path = tmp_path / "header-only.csv"
    path.write_text("robot,t,x,y,yaw,antenna,offset,rss_dbm\n", encoding="utf-8")
    status, out, err = _run(capsys, [str(setup["omni"][2]), str(path), "--json"])
    assert status == 2 and out == ""
    assert err == (f"localize-emitter: error: {path}: expected at least one reading row after "
                   "the header, found no readings (a header only)\n")


@pytest.mark.parametrize("argv, names", [
    (["{log}", "--estimator", "magic"], "--estimator"),
    (["{log}", "{log}", "--plot", "{tmp}/x.png"], "--plot"),
    (["{log}", "--plan", "{tmp}/no-such-plan.yaml"], "no-such-plan.yaml"),
    (["{log}", "--map", "{tmp}/no-such-map.yaml"], "no-such-map.yaml"),
    (["{tmp}/no-such-log.csv"], "no-such-log.csv"),
    (["{log}", "--bogus"], "--bogus"),
    ([], "arguments"),
    (["{log}", "--shadowing-db", "-1"], "--shadowing-db"),
    (["{log}", "--shadowing-db", "loud"], "--shadowing-db"),
    (["{log}", "--shadowing-corr", "0"], "--shadowing-corr"),
    (["{log}", "--shadowing-corr", "inf"], "--shadowing-corr"),
    (["{log}", "--level-drop-db", "0"], "--level-drop-db"),
    (["{log}", "--level-drop-db", "-inf"], "--level-drop-db"),
    (["{log}", "--level-drop-db", "nan"], "--level-drop-db"),
    (["{log}", "--workers", "0"], "--workers"),
    (["{log}", "--workers", "two"], "--workers"),
])
def test_cli_bad_arguments_exit_2(setup, capsys, tmp_path, argv, names):
    log = str(setup["omni"][2])
    argv = [a.format(log=log, tmp=tmp_path) for a in argv]
    status, out, err = _run(capsys, argv)
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert names in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_subprocess_module_run(setup, far_log, tmp_path):
    _, plan_path, log_path, em = setup["omni"]
    r = subprocess.run([sys.executable, "-m", "localize.cli", str(log_path), str(far_log),
                        "--plan", str(plan_path), "--json"],
                       capture_output=True, text=True, cwd=REPO, timeout=120)
    assert r.returncode == 0, r.stderr
    objs = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(objs) == 2 and objs[0]["success"] and not objs[1]["success"]
    assert math.hypot(objs[0]["x"] - em.x, objs[0]["y"] - em.y) <= TOL_M
    bad = tmp_path / "bad.csv"
    bad.write_text(HEADER + "\nr0,0,1,1,9.9,omni,0,-20\n", encoding="utf-8")
    r = subprocess.run([sys.executable, "-m", "localize.cli", str(bad)],
                       capture_output=True, text=True, cwd=REPO, timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert str(bad) in r.stderr and "row 2" in r.stderr and "yaw" in r.stderr
