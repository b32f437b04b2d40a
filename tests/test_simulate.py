"""Tests of studies.sim.simulate and the ``run-study simulate`` command: the RSS log
contract, its physics, its random options and its command line."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from geometry.errors import InputError
from geometry.planfile import PlanFile, load_plan
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.cli import main as run_study
from studies.sim.rf import received_power_dbm
from studies.sim.simulate import (
    LOG_COLUMNS,
    TRUTH_COLUMNS,
    Emitter,
    SimOptions,
    simulate_log,
    write_log,
)

WEIGHTS = (1.0, 1.0, 1.0, 1.0)
HEADER = "robot,t,x,y,yaw,antenna,offset,rss_dbm"
EXACT = 1e-9

# Shapes of the plans below: (sides, edge length, turn in degrees).
OMNI_SHAPES = [("tri", 3, 8.0, 120), ("sq", 4, 6.0, 90), ("hex", 6, 4.0, 60)]


def _plan_file(tmp_path_factory, name: str, antenna: str, patrols: list[Patrol]) -> PlanFile:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source=name)
    s = Sensing.default(antenna)
    plan = Plan.from_patrols(world, s, WEIGHTS, metrics(patrols, world, s, WEIGHTS), patrols,
                             seed=1)
    path = write_plan(plan, tmp_path_factory.mktemp(name) / "plan.yaml")
    return load_plan(path)


@pytest.fixture(scope="module")
def omni(tmp_path_factory) -> PlanFile:
    return _plan_file(tmp_path_factory, "omni", "omni",
                      [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0),
                       Patrol("hex", (10, 22), 0.5, 4.0)])


@pytest.fixture(scope="module")
def directional(tmp_path_factory) -> PlanFile:
    return _plan_file(tmp_path_factory, "dir", "directional",
                      [Patrol("tri", (10, 12), 0.4, 8.0), Patrol("sq", (28, 15), 0.1, 6.0)])


@pytest.fixture(scope="module")
def twins(tmp_path_factory) -> PlanFile:
    """Two robots on the same triangle: same poses at the same times."""
    return _plan_file(tmp_path_factory, "twins", "omni",
                      [Patrol("tri", (10, 10), 0.0, 6.0), Patrol("tri", (10, 10), 0.0, 6.0)])


EMITTER = Emitter(9.0, 11.0)  # inside the omni triangle: its robot hears most readings
NOISE_FREE = SimOptions(noise_sigma_db=0.0)


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def noise_free_power(plan: PlanFile, log: dict, emitter: Emitter, *, truth: bool = False
                     ) -> np.ndarray:
    x, y, yaw = (log[k] for k in (("x_true", "y_true", "yaw_true") if truth else ("x", "y", "yaw")))
    gain = plan.sensing.gain_dbi if plan.sensing.antenna == "directional" else 0.0
    return np.asarray(received_power_dbm(np.stack([x, y], -1), [emitter.x, emitter.y],
                                         pt_dbm=emitter.pt_dbm, freq_hz=emitter.freq_hz,
                                         boresight=yaw + log["offset"], gain_dbi=gain))


def lap_rows(n: int, edge: float, turn_deg: int, *, edge_step: float = 0.1,
             turn_step_deg: int = 5) -> int:
    """Poses of one loop: n edges of ceil(s/step)+1 samples and n turns of turn/step+1."""
    return (n * (math.ceil(round(edge / edge_step, 9)) + 1)
            + n * (math.ceil(turn_deg / turn_step_deg) + 1))


# --------------------------------------------------------------------------- layout


@pytest.mark.parametrize("laps", [1, 3])
def test_columns_and_row_counts_omni(omni, laps, tmp_path) -> None:
    log = simulate_log(omni, EMITTER, SimOptions(laps=laps), rng=0)
    assert tuple(log) == LOG_COLUMNS + TRUTH_COLUMNS
    n = len(log["robot"])
    assert all(len(v) == n for v in log.values())
    for rid, (_, sides, edge, turn) in zip(omni.robot_ids, OMNI_SHAPES):
        assert int((log["robot"] == rid).sum()) == laps * lap_rows(sides, edge, turn)
    assert set(log["antenna"]) == {"omni"}
    assert np.all(log["offset"] == 0.0)
    # Rows ordered by robot, in plan order.
    first = [int(np.flatnonzero(log["robot"] == rid)[0]) for rid in omni.robot_ids]
    assert first == sorted(first) and first[0] == 0
    path = write_log(log, tmp_path / "log.csv")
    header, rows = read_csv(path)
    assert ",".join(header) == HEADER
    assert path.read_text(encoding="utf-8").splitlines()[0] == HEADER
    assert len(rows) == n
    assert all(len(r) == 8 for r in rows)


@pytest.mark.parametrize("edge_step,turn_step_deg", [(0.25, 1), (0.05, 7)])
def test_row_counts_follow_the_reading_steps(directional, edge_step, turn_step_deg) -> None:
    opts = SimOptions(edge_step_m=edge_step, turn_step_rad=math.radians(turn_step_deg))
    log = simulate_log(directional, EMITTER, opts, rng=0)
    for rid, (sides, edge, turn) in zip(directional.robot_ids, [(3, 8.0, 120), (4, 6.0, 90)]):
        want = 2 * lap_rows(sides, edge, turn, edge_step=edge_step, turn_step_deg=turn_step_deg)
        assert int((log["robot"] == rid).sum()) == want
    t = log["t"][log["robot"] == directional.robot_ids[0]][0::2]
    assert np.all(np.diff(t) > 0)


def test_row_counts_directional(directional) -> None:
    log = simulate_log(directional, EMITTER, SimOptions(laps=2), rng=0)
    for rid, (sides, edge, turn) in zip(directional.robot_ids, [(3, 8.0, 120), (4, 6.0, 90)]):
        mine = log["robot"] == rid
        assert int(mine.sum()) == 2 * 2 * lap_rows(sides, edge, turn)  # laps × antennas
        # One row per (pose, antenna): a0 then a1 at every pose.
        ant = log["antenna"][mine]
        assert list(ant[:4]) == ["a0", "a1", "a0", "a1"]
        off = log["offset"][mine]
        psi = math.radians(30 if sides == 3 else 45)
        np.testing.assert_allclose(off[:2], [psi, -psi], rtol=0, atol=1e-7)
        t = log["t"][mine]
        assert np.array_equal(t[0::2], t[1::2])
        assert np.array_equal(log["x"][mine][0::2], log["x"][mine][1::2])


def test_times(omni) -> None:
    opts = SimOptions(laps=3)
    log = simulate_log(omni, EMITTER, opts, rng=0)
    settle = 0.1 / opts.speed_mps
    for rid, (_, sides, edge, turn) in zip(omni.robot_ids, OMNI_SHAPES):
        t = log["t"][log["robot"] == rid]
        assert t[0] == 0.0
        dt = np.diff(t)
        assert np.all(dt > 0)  # strictly increasing (one antenna)
        m = math.ceil(round(edge / 0.1, 9))
        edge_dt = edge / m / opts.speed_mps
        turn_dt = math.radians(5.0) / opts.turn_rate_rps
        np.testing.assert_allclose(dt[:m], edge_dt, rtol=0, atol=EXACT)
        assert dt[m] == pytest.approx(settle, abs=EXACT)  # end of edge 0 = start of the turn
        np.testing.assert_allclose(dt[m + 1:m + 1 + turn // 5], turn_dt, rtol=0, atol=1e-6)
        # A lap: n edges, n turns, and a settle between consecutive segments.
        lap = sides * edge / opts.speed_mps + sides * math.radians(turn) / opts.turn_rate_rps
        assert t[-1] == pytest.approx(3 * lap + (3 * 2 * sides - 1) * settle, abs=1e-6)


# --------------------------------------------------------------------------- physics


@pytest.mark.parametrize("which", ["omni", "directional"])
def test_noise_free_readings_are_friis(which, omni, directional, tmp_path) -> None:
    plan = omni if which == "omni" else directional
    log = simulate_log(plan, EMITTER, NOISE_FREE, rng=3)
    # From the file, at the logged pose.
    path = write_log(log, tmp_path / "log.csv")
    _, rows = read_csv(path)
    parsed = {k: np.array([float(r[i]) for r in rows]) for i, k in enumerate(LOG_COLUMNS)
              if k in ("t", "x", "y", "yaw", "offset")}
    rss = np.array([float(r[7]) if r[7] else np.nan for r in rows])
    power = noise_free_power(plan, parsed, EMITTER)
    heard = ~np.isnan(rss)
    assert heard.sum() > 50 and (~heard).sum() > 50
    np.testing.assert_allclose(rss[heard], power[heard], rtol=0, atol=EXACT)
    with np.errstate(invalid="ignore"):
        assert np.array_equal(~heard, ~(power >= -30.0))  # empty exactly below sensitivity
    np.testing.assert_allclose(parsed["x"], log["x"], rtol=0, atol=0)  # exact round trip


def test_noise_and_threshold(omni) -> None:
    opts = SimOptions(laps=4)  # σ = 0.5 dB, sensitivity −30 dBm
    log = simulate_log(omni, EMITTER, opts, rng=11)
    power = noise_free_power(omni, log, EMITTER)
    rss = log["rss_dbm"]
    heard = ~np.isnan(rss)
    # 6σ from the threshold the outcome is certain (p < 1e-9 per reading).
    assert not heard[power < -30.0 - 3.0].any()
    assert heard[power > -30.0 + 3.0].all()
    clear = power > -30.0 + 3.0
    residual = rss[clear] - power[clear]
    assert residual.size > 800
    assert residual.std() == pytest.approx(0.5, rel=0.1)
    assert abs(residual.mean()) < 0.06


def test_sensitivity_option(omni) -> None:
    low = simulate_log(omni, EMITTER, SimOptions(noise_sigma_db=0.0, sensitivity_dbm=-45.0), rng=0)
    base = simulate_log(omni, EMITTER, NOISE_FREE, rng=0)
    power = noise_free_power(omni, low, EMITTER)
    assert np.array_equal(~np.isnan(low["rss_dbm"]), power >= -45.0)
    assert (~np.isnan(low["rss_dbm"])).sum() > (~np.isnan(base["rss_dbm"])).sum()


# --------------------------------------------------------------------------- determinism

ALL_ON = SimOptions(shadowing_db=3.0, shadowing_corr_m=4.0, dropout=0.2, pose_noise_m=0.1,
                    heading_noise_rad=0.02, laps=2)


def test_same_seed_same_bytes(omni, directional, tmp_path) -> None:
    for plan in (omni, directional):
        a = write_log(simulate_log(plan, EMITTER, ALL_ON, rng=42), tmp_path / "a.csv")
        b = write_log(simulate_log(plan, EMITTER, ALL_ON, rng=42), tmp_path / "b.csv")
        c = write_log(simulate_log(plan, EMITTER, ALL_ON, rng=43), tmp_path / "c.csv")
        assert a.read_bytes() == b.read_bytes()
        assert a.read_bytes() != c.read_bytes()
        g1 = simulate_log(plan, EMITTER, ALL_ON, rng=np.random.default_rng(5))
        g2 = simulate_log(plan, EMITTER, ALL_ON, rng=np.random.default_rng(5))
        for k in LOG_COLUMNS:
            assert np.array_equal(g1[k], g2[k], equal_nan=k == "rss_dbm"), k


def test_options_do_not_disturb_each_others_draws(omni) -> None:
    """Pose noise only changes the logged pose: the physics (and its noise) is the same."""
    plain = simulate_log(omni, EMITTER, SimOptions(laps=2), rng=9)
    posed = simulate_log(omni, EMITTER, SimOptions(laps=2, pose_noise_m=0.3,
                                                   heading_noise_rad=0.1), rng=9)
    assert np.array_equal(plain["rss_dbm"], posed["rss_dbm"], equal_nan=True)
    assert np.array_equal(plain["x"], posed["x_true"])
    assert not np.array_equal(plain["x"], posed["x"])


# --------------------------------------------------------------------------- random options


def test_pose_noise_std(omni) -> None:
    sd_xy, sd_yaw = 0.2, 0.05
    log = simulate_log(omni, EMITTER, SimOptions(laps=3, pose_noise_m=sd_xy,
                                                 heading_noise_rad=sd_yaw), rng=4)
    dx = log["x"] - log["x_true"]
    dy = log["y"] - log["y_true"]
    dyaw = (log["yaw"] - log["yaw_true"] + math.pi) % (2 * math.pi) - math.pi
    assert dx.size > 2500
    for d, sd in ((dx, sd_xy), (dy, sd_xy), (dyaw, sd_yaw)):
        assert d.std() == pytest.approx(sd, rel=0.1)
        assert abs(d.mean()) < 0.1 * sd
    assert np.all((log["yaw"] >= -math.pi) & (log["yaw"] < math.pi))


def test_shadowing_in_log(directional) -> None:
    opts = SimOptions(noise_sigma_db=0.0, sensitivity_dbm=-300.0, shadowing_db=4.0,
                      shadowing_corr_m=5.0, laps=2)
    log = simulate_log(directional, EMITTER, opts, rng=6)
    power = noise_free_power(directional, log, EMITTER)
    heard = ~np.isnan(log["rss_dbm"])
    assert np.array_equal(heard, np.isfinite(power))  # only the nulls are missing
    s = np.where(heard, log["rss_dbm"] - power, np.nan)
    assert np.nanstd(s) > 0.5
    robot0 = log["robot"] == directional.robot_ids[0]
    s0 = s[robot0].reshape(2, -1, 2)  # (lap, pose, antenna)
    both = ~np.isnan(s0).any(axis=(0, 2))
    # The same environment on both laps and for both antennas of a pose ...
    np.testing.assert_allclose(s0[0, both], s0[1, both], rtol=0, atol=EXACT)
    np.testing.assert_allclose(s0[0, both, 0], s0[0, both, 1], rtol=0, atol=EXACT)
    # ... and smooth along the route: 0.1 m apart is much less than the 5 m correlation length.
    lap = s0[0, :, 0]
    ok = ~np.isnan(lap[1:]) & ~np.isnan(lap[:-1])
    assert np.corrcoef(lap[1:][ok], lap[:-1][ok])[0, 1] > 0.9


def test_dropout_in_log(twins) -> None:
    emitter = Emitter(10.0, 10.0)  # at the centroid: every reading is heard when it is on
    opts = SimOptions(noise_sigma_db=0.0, dropout=0.3, laps=40)
    log = simulate_log(twins, emitter, opts, rng=8)
    assert np.all(noise_free_power(twins, log, emitter) > -30.0)
    lost = np.isnan(log["rss_dbm"])
    assert lost.mean() == pytest.approx(0.3, abs=0.08)
    a, b = (lost[log["robot"] == rid] for rid in twins.robot_ids)
    assert np.array_equal(a, b)  # one emitter: both robots miss it at the same times
    runs = int(np.count_nonzero(np.diff(a.astype(np.int8)) == 1))
    assert a.sum() / max(runs, 1) > 4  # silent for seconds, not single readings
    assert not np.isnan(simulate_log(twins, emitter, SimOptions(noise_sigma_db=0.0), rng=8)
                        ["rss_dbm"]).any()


@pytest.mark.parametrize("kwargs,field", [
    (dict(noise_sigma_db=-0.1), "noise_sigma_db"),
    (dict(dropout=1.0), "dropout"),
    (dict(dropout=-0.1), "dropout"),
    (dict(laps=0), "laps"),
    (dict(laps=1.5), "laps"),
    (dict(shadowing_corr_m=0.0), "shadowing_corr_m"),
    (dict(speed_mps=0.0), "speed_mps"),
    (dict(edge_step_m=0.0), "edge_step_m"),
    (dict(turn_step_rad=-0.1), "turn_step_rad"),
    (dict(turn_step_rad=float("inf")), "turn_step_rad"),
    (dict(sensitivity_dbm=float("nan")), "sensitivity_dbm"),
])
def test_bad_options(kwargs, field) -> None:
    with pytest.raises(InputError) as info:
        SimOptions(**kwargs)
    assert info.value.field == field and "\n" not in str(info.value)


def test_bad_emitter_and_rng(omni) -> None:
    with pytest.raises(InputError, match="freq_hz"):
        Emitter(0.0, 0.0, freq_hz=0.0)
    with pytest.raises(InputError, match="x"):
        Emitter(float("inf"), 0.0)
    with pytest.raises(InputError, match="rng"):
        simulate_log(omni, EMITTER, rng="seven")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- command line


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "studies.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=60)


@pytest.mark.slow
def test_cli_end_to_end(omni, tmp_path) -> None:
    out = tmp_path / "logs" / "log.csv"
    r = _cli("simulate", "--plan", omni.source, "--emitter", "9,11", "--pt", "23",
             "--freq", "2.4e9", "--sigma", "0.7", "--sensitivity", "-40", "--shadowing", "2",
             "--shadowing-corr", "3", "--dropout", "0.1", "--pose-noise", "0.05",
             "--heading-noise", "0.01", "--laps", "2", "--edge-step", "0.2",
             "--turn-step-deg", "2.5", "--seed", "17", "--out", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    want = SimOptions(noise_sigma_db=0.7, sensitivity_dbm=-40.0, shadowing_db=2.0,
                      shadowing_corr_m=3.0, dropout=0.1, pose_noise_m=0.05,
                      heading_noise_rad=0.01, laps=2, edge_step_m=0.2,
                      turn_step_rad=math.radians(2.5))
    ref = write_log(simulate_log(omni, Emitter(9.0, 11.0, 23.0, 2.4e9), want, rng=17),
                    tmp_path / "ref.csv")
    assert out.read_bytes() == ref.read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("args,needle", [
    (["--emitter", "1"], "--emitter"),
    (["--plan", "missing.yaml"], "missing.yaml"),
])
def test_cli_bad_input_subprocess(omni, tmp_path, args, needle) -> None:
    base = {"--plan": omni.source, "--emitter": "9,11", "--out": "log.csv"}
    base.update(dict(zip(args[0::2], args[1::2])))
    argv = ["simulate"] + [x for kv in base.items() for x in kv]
    r = _cli(*argv, cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "expected" in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "log.csv").exists()


@pytest.mark.parametrize("extra,needle", [
    (["--emitter", "a,b"], "--emitter"),
    (["--emitter", "1,2,3"], "--emitter"),
    (["--sigma", "-1"], "--sigma"),
    (["--dropout", "1"], "--dropout"),
    (["--dropout", "-0.2"], "--dropout"),
    (["--laps", "0"], "--laps"),
    (["--laps", "two"], "--laps"),
    (["--seed", "1.5"], "--seed"),
    (["--seed", "-3"], "--seed"),
    (["--freq", "0"], "--freq"),
    (["--shadowing", "nan"], "--shadowing"),
    (["--shadowing-corr", "0"], "--shadowing-corr"),
    (["--pose-noise", "-1"], "--pose-noise"),
    (["--heading-noise", "x"], "--heading-noise"),
    (["--sensitivity", "loud"], "--sensitivity"),
    (["--edge-step", "0"], "--edge-step"),
    (["--turn-step-deg", "-5"], "--turn-step-deg"),
    (["--turn-step-deg", "inf"], "--turn-step-deg"),
    (["--bogus", "1"], "arguments"),
    (["--plan", "EMPTY"], "empty.yaml"),
])
def test_cli_bad_input(omni, tmp_path, capsys, extra, needle) -> None:
    (tmp_path / "empty.yaml").write_text("", encoding="utf-8")
    base = {"--plan": omni.source, "--emitter": "9,11", "--out": str(tmp_path / "log.csv")}
    if extra[0] in base:
        base[extra[0]] = str(tmp_path / "empty.yaml") if extra[1] == "EMPTY" else extra[1]
        extra = []
    argv = ["simulate"] + [x for kv in base.items() for x in kv] + extra
    assert run_study(argv) == 2
    err = capsys.readouterr()
    lines = err.err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err.err
    assert lines[0].startswith("run-study: error: ")
    assert err.out == ""
    assert not (tmp_path / "log.csv").exists()


def test_cli_usage_errors(capsys, tmp_path) -> None:
    assert run_study([]) == 2  # no subcommand
    assert run_study(["nosuch"]) == 2  # no such subcommand
    assert run_study(["simulate", "--emitter", "1,2"]) == 2  # --plan, --out missing
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(e.startswith("run-study: error: arguments") for e in err)
    assert run_study(["simulate", "--plan", "p.yaml", "--emitter", "1,2",
                      "--out", str(tmp_path)]) == 2  # --out is a folder
    assert "--out" in capsys.readouterr().err


def test_cli_negative_emitter(omni, tmp_path, capsys) -> None:
    out = tmp_path / "log.csv"
    assert run_study(["simulate", "--plan", omni.source, "--emitter", "-3.5,4", "--out",
                      str(out), "--quiet"]) == 0
    assert capsys.readouterr().out == ""
    ref = write_log(simulate_log(omni, Emitter(-3.5, 4.0), SimOptions(), rng=0),
                    tmp_path / "ref.csv")
    assert out.read_bytes() == ref.read_bytes()
