"""Tests of localize.segments: edges and in-place turns recovered from the poses alone, per
antenna, grouped across laps; noise-free and with 5 cm pose noise, 1° heading noise and 20 %
of the rows deleted."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from geometry.planfile import PlanFile
from localize import Run, RssLog, read_log, segment_log
from localize.segments import EDGE, TURN
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log

END_TOL = 0.15  # m, fitted edge ends and turn apexes against the true vertices
HEADING_TOL_CLEAN = math.radians(0.01)  # noise-free: the fit is exact up to rounding
HEADING_TOL_NOISY = math.radians(6.0)  # 5 cm pose noise on edges down to 3 m
EXACT = 1e-9

PSI_DEG = {"tri": 30.0, "sq": 45.0, "hex": 60.0}  # half the interior angle
SHAPES = [("tri", 6.0), ("sq", 5.0), ("hex", 3.0)]
NOISY = dict(pose_noise_m=0.05, heading_noise_rad=math.radians(1.0))
EMITTER = Emitter(15.0, 13.0)


def plan_file(patrols: list[Patrol], antenna: str) -> PlanFile:
    """A PlanFile built in memory (what load_plan returns for these patrols): segmentation
    needs no objective, so the plan.yaml round trip of tests/test_simulate.py is skipped."""
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source="test-map")
    offsets = tuple((0.0,) if antenna == "omni" else
                    (math.radians(PSI_DEG[p.shape]), -math.radians(PSI_DEG[p.shape]))
                    for p in patrols)
    return PlanFile(world=world, sensing=Sensing.default(antenna),
                    robot_ids=tuple(f"r{k}" for k in range(len(patrols))),
                    patrols=tuple(patrols), antenna_offsets=offsets, source="plan.yaml")


def make_log(plan: PlanFile, *, laps: int, noisy: bool, seed: int = 0, missing: float = 0.2,
             **extra) -> RssLog:
    """Simulate, and with ``noisy`` delete ``missing`` of the rows at random (seeded)."""
    opts = SimOptions(laps=laps, **(NOISY if noisy else {}), **extra)
    cols = simulate_log(plan, EMITTER, opts, rng=seed)
    if noisy:
        keep = np.random.default_rng(1000 + seed).random(cols["t"].size) >= missing
        cols = {k: v[keep] for k, v in cols.items()}
    return RssLog.from_columns(cols, source="sim")


def one_antenna(runs: list[Run], robot: str) -> list[Run]:
    """One Run per (edge or turn) of a robot: those of its first antenna."""
    mine = [r for r in runs if r.robot == robot]
    return [r for r in mine if r.antenna == mine[0].antenna]


def dist(p, q) -> float:
    return float(math.hypot(p[0] - q[0], p[1] - q[1]))


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def check_robot(runs: list[Run], robot: str, patrol: Patrol, laps: int, heading_tol: float
                ) -> None:
    """Edges and turns alternate as driven, each matches its true edge or vertex, and the
    groups are one per edge and one per turn, repeated identically on every lap."""
    n = patrol.n
    w, h = patrol.waypoints, patrol.headings
    seq = one_antenna(runs, robot)
    assert [r.kind for r in seq] == [EDGE, TURN] * (n * laps)
    for j, r in enumerate(seq):
        k = (j // 2) % n  # edge k, then the turn at vertex k + 1
        if r.kind == EDGE:
            assert dist(r.start, w[k]) < END_TOL
            assert dist(r.end, w[(k + 1) % n]) < END_TOL
            assert angle_diff(r.heading, h[k]) < heading_tol
            assert all(math.isnan(v) for v in r.apex)
        else:
            assert dist(r.apex, w[(k + 1) % n]) < END_TOL
            assert math.isnan(r.heading)
    groups = [r.group for r in seq]
    lap0 = groups[:2 * n]
    assert len(set(lap0)) == 2 * n  # n edge groups and n turn groups
    assert groups == lap0 * laps  # lap L repeats lap 0, element by element
    edge_groups = {r.group for r in seq if r.kind == EDGE}
    turn_groups = {r.group for r in seq if r.kind == TURN}
    assert len(edge_groups) == n and len(turn_groups) == n
    assert not edge_groups & turn_groups


def check_rows(log: RssLog, runs: list[Run]) -> None:
    for r in runs:
        assert r.rows.size > 0
        assert np.all(log.robot[r.rows] == r.robot)
        assert np.all(log.antenna[r.rows] == r.antenna)
        assert np.all(np.diff(log.t[r.rows]) >= 0)
        assert np.all(np.abs(log.offset[r.rows] - r.offset) <= EXACT)


# --------------------------------------------------------------------------- single robots


@pytest.mark.parametrize("laps", [1, 3])
@pytest.mark.parametrize("antenna", ["omni", "directional"])
@pytest.mark.parametrize("shape,edge", SHAPES)
def test_noise_free(shape, edge, antenna, laps) -> None:
    patrol = Patrol(shape, (15.0, 12.0), 0.3, edge)
    plan = plan_file([patrol], antenna)
    log = make_log(plan, laps=laps, noisy=False)
    runs = segment_log(log)
    check_robot(runs, "r0", patrol, laps, HEADING_TOL_CLEAN)
    check_rows(log, runs)
    ants = ["omni"] if antenna == "omni" else ["a0", "a1"]
    # Every edge and turn (omni logs turn too) yields one Run per antenna, in antenna order.
    assert [r.antenna for r in runs] == ants * (2 * patrol.n * laps)
    if antenna == "directional":
        psi = math.radians(PSI_DEG[shape])
        assert {round(r.offset, 9) for r in runs} == {round(psi, 9), round(-psi, 9)}
    # Noise-free, every pose is classified: the runs cover every row of the log.
    covered = np.unique(np.concatenate([r.rows for r in runs]))
    assert covered.size == len(log)


@pytest.mark.parametrize("laps", [1, 3])
@pytest.mark.parametrize("antenna", ["omni", "directional"])
@pytest.mark.parametrize("shape,edge", SHAPES)
def test_noisy_and_missing(shape, edge, antenna, laps) -> None:
    patrol = Patrol(shape, (14.0, 13.0), 1.1, edge)
    plan = plan_file([patrol], antenna)
    for seed in (0, 1):
        log = make_log(plan, laps=laps, noisy=True, seed=seed)
        runs = segment_log(log)
        check_robot(runs, "r0", patrol, laps, HEADING_TOL_NOISY)
        check_rows(log, runs)


@pytest.mark.parametrize("shape", ["tri", "hex"])
def test_shortest_edges_noisy(shape) -> None:
    """1 m edges (the lower bound): turns outnumber edge readings; still exact counts."""
    patrol = Patrol(shape, (10.0, 10.0), 0.7, 1.0)
    plan = plan_file([patrol], "directional")
    for seed in (0, 1):
        runs = segment_log(make_log(plan, laps=3, noisy=True, seed=seed))
        check_robot(runs, "r0", patrol, 3, math.radians(6.0))


def test_harsher_noise_still_segments() -> None:
    """Margin beyond the requirement: 2° heading noise and 40 % of the rows missing."""
    patrol = Patrol("sq", (15.0, 15.0), 0.2, 4.0)
    plan = plan_file([patrol], "omni")
    opts = dict(heading_noise_rad=math.radians(2.0), pose_noise_m=0.05)
    cols = simulate_log(plan, EMITTER, SimOptions(laps=2, **opts), rng=5)
    keep = np.random.default_rng(5).random(cols["t"].size) >= 0.4
    log = RssLog.from_columns({k: v[keep] for k, v in cols.items()})
    check_robot(segment_log(log), "r0", patrol, 2, math.radians(6.0))


def test_transient_emitter_changes_nothing() -> None:
    """Segments come from the poses alone: an emitter off half the time gives the same
    runs (same rows, same groups), so each edge still has its group on every lap."""
    patrol = Patrol("sq", (15.0, 12.0), 0.4, 5.0)
    plan = plan_file([patrol], "directional")
    steady = segment_log(make_log(plan, laps=3, noisy=True, seed=3))
    transient_log = make_log(plan, laps=3, noisy=True, seed=3, dropout=0.5)
    assert np.isnan(transient_log.rss).mean() > 0.3
    transient = segment_log(transient_log)
    assert len(steady) == len(transient)
    for a, b in zip(steady, transient):
        assert (a.kind, a.antenna, a.group) == (b.kind, b.antenna, b.group)
        assert np.array_equal(a.rows, b.rows)


# --------------------------------------------------------------------------- several robots


def test_two_robots_stay_separate() -> None:
    patrols = [Patrol("tri", (10.0, 10.0), 0.2, 6.0), Patrol("hex", (28.0, 18.0), 0.5, 3.0)]
    plan = plan_file(patrols, "directional")
    for noisy in (False, True):
        log = make_log(plan, laps=2, noisy=noisy, seed=4)
        runs = segment_log(log)
        tol = HEADING_TOL_NOISY if noisy else HEADING_TOL_CLEAN
        for rid, patrol in zip(plan.robot_ids, patrols):
            check_robot(runs, rid, patrol, 2, tol)
        check_rows(log, runs)
        g0 = {r.group for r in runs if r.robot == "r0"}
        g1 = {r.group for r in runs if r.robot == "r1"}
        assert len(g0) == 6 and len(g1) == 12 and not g0 & g1
        # Robots in order of first appearance, each robot's runs contiguous.
        assert [r.robot for r in runs] == sorted(r.robot for r in runs)


def test_twin_robots_on_one_route_never_share_groups() -> None:
    """Two robots on the same triangle at the same times: equal geometry, distinct groups."""
    tri = Patrol("tri", (12.0, 12.0), 0.0, 6.0)
    plan = plan_file([tri, tri], "omni")
    runs = segment_log(make_log(plan, laps=2, noisy=True, seed=6))
    for rid in plan.robot_ids:
        check_robot(runs, rid, tri, 2, HEADING_TOL_NOISY)
    g0 = {r.group for r in runs if r.robot == "r0"}
    g1 = {r.group for r in runs if r.robot == "r1"}
    assert len(g0) == len(g1) == 6 and not g0 & g1


# --------------------------------------------------------------------------- the plan


def test_plan_snaps_but_is_not_needed() -> None:
    patrol = Patrol("hex", (15.0, 12.0), 0.9, 3.0)
    plan = plan_file([patrol], "directional")
    log = make_log(plan, laps=2, noisy=True, seed=8)
    free = segment_log(log)
    snapped = segment_log(log, plan=plan)
    assert len(free) == len(snapped)
    w, h = patrol.waypoints, patrol.headings
    for j, (a, b) in enumerate(zip(free, snapped)):
        assert (a.kind, a.antenna, a.group) == (b.kind, b.antenna, b.group)
        assert np.array_equal(a.rows, b.rows)
    for j, r in enumerate(one_antenna(snapped, "r0")):
        k = (j // 2) % 6
        if r.kind == EDGE:
            assert dist(r.start, w[k]) <= EXACT and dist(r.end, w[(k + 1) % 6]) <= EXACT
            assert angle_diff(r.heading, h[k]) <= EXACT
        else:
            assert dist(r.apex, w[(k + 1) % 6]) <= EXACT
    # A plan for other robots (or another route) changes nothing.
    other = plan_file([Patrol("hex", (30.0, 20.0), 0.0, 3.0)], "directional")
    for a, b in zip(free, segment_log(log, plan=other)):
        assert a.start == b.start and a.end == b.end and a.group == b.group


# --------------------------------------------------------------------------- from a file


def test_end_to_end_from_csv(tmp_path) -> None:
    patrol = Patrol("sq", (15.0, 12.0), 0.3, 5.0)
    plan = plan_file([patrol], "omni")
    opts = SimOptions(laps=3, **NOISY)
    cols = simulate_log(plan, EMITTER, opts, rng=9)
    keep = np.random.default_rng(9).random(cols["t"].size) >= 0.2
    path = write_log({k: v[keep] for k, v in cols.items()}, tmp_path / "log.csv")
    log = read_log(path)
    runs = segment_log(log)
    check_robot(runs, "r0", patrol, 3, HEADING_TOL_NOISY)
    check_rows(log, runs)


# --------------------------------------------------------------------------- few or no runs


def _columns(t, x, y, yaw, robot="r0"):
    n = len(t)
    return {"robot": [robot] * n, "t": t, "x": x, "y": y, "yaw": yaw, "antenna": ["omni"] * n,
            "offset": [0.0] * n, "rss_dbm": [math.nan] * n}


def test_empty_and_idle_logs_give_no_runs() -> None:
    assert segment_log(RssLog.from_columns(_columns([], [], [], []))) == []
    n = 50
    idle = _columns(np.arange(n) * 0.2, np.full(n, 3.0), np.full(n, 4.0), np.zeros(n))
    assert segment_log(RssLog.from_columns(idle)) == []
    one = _columns([0.0], [1.0], [1.0], [0.0])
    assert segment_log(RssLog.from_columns(one)) == []


def test_straight_drive_and_min_edge_length() -> None:
    s = np.linspace(0.0, 3.0, 31)
    drive = RssLog.from_columns(_columns(s / 0.5, 2.0 + s * 0.6, 1.0 + s * 0.8,
                                         np.full(s.size, math.atan2(0.8, 0.6))))
    runs = segment_log(drive)
    assert [r.kind for r in runs] == [EDGE]
    assert dist(runs[0].start, (2.0, 1.0)) < 1e-6 and dist(runs[0].end, (3.8, 3.4)) < 1e-6
    assert angle_diff(runs[0].heading, math.atan2(0.8, 0.6)) < 1e-9
    assert segment_log(drive, min_edge_length=3.5) == []
    with pytest.raises(ValueError):
        segment_log(drive, min_edge_length=-1.0)


def test_small_turns_are_dropped() -> None:
    """A 5° heading correction in place is not a turn; a 30° one is."""
    for turn_deg, kinds in ((5.0, [EDGE, EDGE]), (30.0, [EDGE, TURN, EDGE])):
        s = np.linspace(0.0, 2.0, 21)
        k = int(turn_deg // 5) + 1
        yaw_turn = -np.radians(np.linspace(0.0, turn_deg, k))
        c, d = math.cos(yaw_turn[-1]), math.sin(yaw_turn[-1])
        x = np.concatenate([s, np.full(k, 2.0), 2.0 + s * c])
        y = np.concatenate([np.zeros(21), np.zeros(k), s * d])
        yaw = np.concatenate([np.zeros(21), yaw_turn, np.full(21, yaw_turn[-1])])
        t = np.arange(x.size) * 0.2
        runs = segment_log(RssLog.from_columns(_columns(t, x, y, yaw)))
        assert [r.kind for r in runs] == kinds
