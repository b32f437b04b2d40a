"""Tests of studies.sim.lines: raw RSS-maximum lines, the batch simulator, independence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry import Sensing, map_from_polygons
from geometry.planfile import PlanFile
from geometry.sensing import (
    DEFAULT_THETA_MIN,
    REFERENCE_FREQ_HZ,
    REFERENCE_PT_DBM,
    antenna_offsets,
    sensing_range,
)
from geometry.shapes import Patrol
from localize import BearingLine, RssLog, Run, paper_lines
from studies.sim import Emitter, SimOptions, simulate_log
from studies.sim.lines import count_independent, raw_max_lines, simulate_lines_batch
from studies.sim.rf import observe, received_power_dbm
from studies.sim.traversal import Poses, traverse

REF = dict(pt_dbm=REFERENCE_PT_DBM, freq_hz=REFERENCE_FREQ_HZ)
GAIN = 8.0


def angdiff(a: float, b: float) -> float:
    """Signed difference a − b wrapped to [−π, π)."""
    return (a - b + math.pi) % (2 * math.pi) - math.pi


def element(poses: Poses, line: BearingLine) -> int:
    """The edge (or, for a turn, vertex) index of a line's segment."""
    return int(poses.element[poses.bounds[line.group]])


def antenna_index(line: BearingLine) -> int:
    """The antenna's position in the offsets, from its log id (omni, a0, a1, ...)."""
    return 0 if line.antenna == "omni" else int(line.antenna[1:])


def line_distance(line: BearingLine, p: np.ndarray) -> float:
    u = np.array([math.cos(line.direction), math.sin(line.direction)])
    v = np.asarray(p, dtype=float) - np.array(line.point)
    return abs(u[0] * v[1] - u[1] * v[0])


def readings_for(poses: Poses, emitter, offsets, gain_dbi, sensitivity=-30.0):
    bore = poses.yaw[:, None] + np.asarray(offsets)[None, :]
    p = received_power_dbm(poses.xy[:, None, :], np.asarray(emitter, dtype=float),
                           boresight=bore, gain_dbi=gain_dbi, **REF)
    return observe(p, sensitivity_dbm=sensitivity)


def lines_for(patrol, emitter, antenna):
    offsets = antenna_offsets(patrol.shape, antenna)
    poses = traverse(patrol)
    gain = GAIN if antenna == "directional" else 0.0
    return raw_max_lines(poses, readings_for(poses, emitter, offsets, gain), offsets,
                         omni=antenna == "omni")


# ---------------------------------------------------------------- raw_max_lines, omni

def test_omni_triangle_emitter_near_centroid_gives_three_perpendicular_lines():
    p = Patrol("tri", (0.0, 0.0), 0.0, 6.0)
    emitter = np.array([0.1, 0.05])
    lines = lines_for(p, emitter, "omni")
    assert len(lines) == 3
    poses = traverse(p)
    assert sorted(element(poses, line) for line in lines) == [0, 1, 2]
    w, h = p.waypoints, p.headings
    for line in lines:
        k = element(poses, line)
        assert line.group == poses.segment_of("edge", k)
        assert line.kind == "edge" and line.antenna == "omni" and antenna_index(line) == 0
        a, b = w[k], w[(k + 1) % 3]
        u = (b - a) / np.linalg.norm(b - a)
        foot = a + np.dot(emitter - a, u) * u
        # The maximum is the sample closest to the foot point: within half a step (0.05 m).
        assert line_distance(line, foot) <= 0.06
        assert line_distance(line, emitter) <= 0.06
        assert math.cos(line.direction - h[k]) == pytest.approx(0.0, abs=1e-9)
        assert angdiff(line.direction, h[k] + math.pi / 2) == pytest.approx(0.0, abs=1e-9)


def test_omni_emitter_beyond_range_gives_no_lines():
    p = Patrol("tri", (0.0, 0.0), 0.0, 6.0)
    far = np.array([0.0, sensing_range() + 10.0])
    assert lines_for(p, far, "omni") == []


def test_omni_emitter_beyond_edge_end_gives_no_line_from_that_edge():
    p = Patrol("tri", (0.0, 0.0), 0.0, 6.0)
    w = p.waypoints
    a, b = w[0], w[1]
    u = (b - a) / np.linalg.norm(b - a)
    normal = np.array([u[1], -u[0]])  # right of the heading: the inside of a clockwise loop
    inside_foot = a + 0.5 * (b - a) + 1.0 * normal
    beyond_end = b + 1.0 * u + 0.5 * normal
    poses = traverse(p)
    got = lambda e: {element(poses, l) for l in lines_for(p, e, "omni")}  # noqa: E731
    assert 0 in got(inside_foot)  # control: the same side, foot inside the edge
    assert 0 not in got(beyond_end)
    on_extension = b + 2.0 * u
    assert 0 not in got(on_extension)


# ---------------------------------------------------------------- raw_max_lines, synthetic readings

def _poses_tri_unit():
    return traverse(Patrol("tri", (0.0, 0.0), 0.0, 1.0))  # segments of 11 and 25 poses


def test_raw_lines_ties_missing_and_ends():
    poses = _poses_tri_unit()
    b = poses.bounds
    r = np.full((len(poses), 1), np.nan)
    # Edge 0: tie between samples 3 and 7 -> the first (3).
    r[b[0]:b[1], 0] = -20.0
    r[b[0] + 3, 0] = r[b[0] + 7, 0] = -10.0
    # Edge 1: max at its first sample -> no line, even though the rest is valid.
    r[b[2]:b[3], 0] = np.linspace(-10.0, -20.0, b[3] - b[2])
    # Edge 2: only two valid readings; the valid maximum is interior (sample 5) -> a line,
    # although sample 5 is the last *valid* one.
    r[b[4] + 2, 0] = -25.0
    r[b[4] + 5, 0] = -15.0
    lines = raw_max_lines(poses, r, (0.0,), omni=True)
    assert [element(poses, l) for l in lines] == [0, 2]
    np.testing.assert_allclose(lines[0].point, poses.xy[b[0] + 3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(lines[1].point, poses.xy[b[4] + 5], rtol=0, atol=1e-12)
    # Max at the last sample of edge 0 -> no line.
    r[b[1] - 1, 0] = 0.0
    assert [element(poses, l) for l in raw_max_lines(poses, r, (0.0,), omni=True)] == [2]
    # Nothing valid -> nothing.
    assert raw_max_lines(poses, np.full((len(poses), 1), np.nan), (0.0,), omni=True) == []


def test_raw_lines_omni_ignores_turns_directional_uses_them():
    poses = _poses_tri_unit()
    b = poses.bounds
    r = np.full((len(poses), 2), np.nan)
    r[b[1]:b[2], :] = -20.0
    r[b[1] + 4, 0] = -5.0   # turn at vertex 1, antenna 0: interior maximum
    r[b[1] + 9, 1] = -5.0   # antenna 1
    assert raw_max_lines(poses, r[:, :1], (0.0,), omni=True) == []
    offsets = (0.5, -0.5)
    lines = raw_max_lines(poses, r, offsets, omni=False)
    assert ([(l.kind, element(poses, l), antenna_index(l)) for l in lines]
            == [("turn", 1, 0), ("turn", 1, 1)])
    assert [l.antenna for l in lines] == ["a0", "a1"]
    for line, j in zip(lines, (4, 9)):
        np.testing.assert_allclose(line.point, poses.xy[b[1] + j], rtol=0, atol=1e-12)
        expected = poses.yaw[b[1] + j] + offsets[antenna_index(line)]
        assert angdiff(line.direction, expected) == pytest.approx(0.0, abs=1e-12)


def test_raw_lines_checks_shapes():
    poses = _poses_tri_unit()
    with pytest.raises(ValueError):
        raw_max_lines(poses, np.zeros((len(poses), 2)), (0.0,), omni=False)
    with pytest.raises(ValueError):
        raw_max_lines(poses, np.zeros((len(poses), 2)), (0.1, -0.1), omni=True)


# ---------------------------------------------------------------- raw_max_lines, directional

@pytest.mark.parametrize("r", [5.0, 12.0, 20.0])
def test_directional_square_emitter_on_inward_boresight(r):
    p = Patrol("sq", (0.0, 0.0), 0.0, 10.0)
    offsets = antenna_offsets("sq", "directional")
    inward = 1  # −ψ: right of the heading, the inside of a clockwise loop
    assert offsets[inward] < 0
    w, h = p.waypoints, p.headings
    mid = 0.5 * (w[0] + w[1])
    bore = h[0] + offsets[inward]
    emitter = mid + r * np.array([math.cos(bore), math.sin(bore)])
    poses = traverse(p)
    lines = [l for l in lines_for(p, emitter, "directional")
             if (l.kind, element(poses, l), antenna_index(l)) == ("edge", 0, inward)]
    assert len(lines) == 1
    line = lines[0]
    assert angdiff(line.direction, h[0] + offsets[inward]) == pytest.approx(0.0, abs=1e-9)
    # Tolerance: near boresight Gr ≈ g0 − a·θ², a = (10/ln10)(πG)²/3 ≈ 569 dB/rad², and a
    # step Δx along the edge turns the line of sight by θ ≈ Δx·sinψ/r, while the distance term
    # rises by (20/ln10)·cosψ/r dB per metre.  The maximum moves ahead by
    # Δx* = (20/ln10)·cosψ·r / (2a·sin²ψ) ≈ 0.0108·r, plus up to half a step (0.05 m) of
    # sampling, and the emitter lies (Δx)·sinψ off the line: 0.074 m at r = 5, 0.19 m at 20.
    g = 10.0 ** (GAIN / 10.0)
    a = 10.0 / math.log(10.0) * (math.pi * g) ** 2 / 3.0
    psi = abs(offsets[inward])
    shift = 20.0 / math.log(10.0) * math.cos(psi) * r / (2.0 * a * math.sin(psi) ** 2)
    bound = (shift + 0.05) * math.sin(psi)
    assert line_distance(line, emitter) <= bound + 0.01
    assert bound + 0.01 <= 0.3


def test_directional_turn_line_passes_through_vertex():
    p = Patrol("sq", (0.0, 0.0), 0.0, 10.0)
    w = p.waypoints
    # Mid-turn at vertex 1 the heading is −45°; the inward antenna (−45°) then looks due
    # south.
    emitter = w[1] + np.array([0.0, -8.0])
    poses = traverse(p)
    lines = [l for l in lines_for(p, emitter, "directional")
             if (l.kind, element(poses, l), antenna_index(l)) == ("turn", 1, 1)]
    assert len(lines) == 1
    np.testing.assert_allclose(lines[0].point, w[1], rtol=0, atol=1e-12)
    assert angdiff(lines[0].direction, -math.pi / 2) == pytest.approx(0.0, abs=1e-9)
    assert line_distance(lines[0], emitter) <= 1e-9


def test_directional_far_emitter_gives_no_lines():
    p = Patrol("hex", (0.0, 0.0), 0.0, 4.0)
    far = np.array([sensing_range(gain_dbi=GAIN) + 10.0, 0.0])
    assert lines_for(p, far, "directional") == []


# ---------------------------------------------------------------- batch

CASES = [
    (Patrol("tri", (2.0, -1.0), 0.4, 6.0), "omni"),
    (Patrol("hex", (0.0, 0.0), 0.0, 8.0), "omni"),
    (Patrol("sq", (1.0, 1.0), 0.3, 7.0), "directional"),
    (Patrol("hex", (-2.0, 3.0), 0.7, 10.0), "directional"),
]


def _batch(patrol, emitters, antenna, **kw):
    offsets = antenna_offsets(patrol.shape, antenna)
    gain = GAIN if antenna == "directional" else 0.0
    return simulate_lines_batch(patrol, emitters, offsets=offsets, gain_dbi=gain, **REF, **kw)


@pytest.mark.parametrize("patrol,antenna", CASES)
def test_batch_matches_raw_lines(patrol, antenna):
    rng = np.random.default_rng(42)
    reach = sensing_range(gain_dbi=GAIN if antenna == "directional" else 0.0)
    emitters = np.array(patrol.centroid) + rng.uniform(-reach, reach, (20, 2)) * 0.8
    directions, points = _batch(patrol, emitters, antenna)
    offsets = antenna_offsets(patrol.shape, antenna)
    n_ant = len(offsets)
    poses = traverse(patrol)
    assert directions.shape == (20, poses.n_segments * n_ant)
    assert points.shape == (20, poses.n_segments * n_ant, 2)
    total = 0
    for e in range(20):
        lines = lines_for(patrol, emitters[e], antenna)
        total += len(lines)
        want_dir = np.full(directions.shape[1], np.nan)
        want_pts = np.full((directions.shape[1], 2), np.nan)
        for line in lines:
            assert poses.segment_of(line.kind, element(poses, line)) == line.group
            col = line.group * n_ant + antenna_index(line)
            want_dir[col] = line.direction
            want_pts[col] = line.point
        np.testing.assert_array_equal(np.isnan(directions[e]), np.isnan(want_dir))
        np.testing.assert_allclose(directions[e], want_dir, rtol=0, atol=1e-12, equal_nan=True)
        np.testing.assert_allclose(points[e], want_pts, rtol=0, atol=1e-12, equal_nan=True)
    assert total >= 20  # the comparison is not vacuous


def test_batch_chunking_does_not_change_result():
    patrol, antenna = CASES[3]
    emitters = np.random.default_rng(1).uniform(-20, 20, (50, 2))
    d1, p1 = _batch(patrol, emitters, antenna)
    d2, p2 = _batch(patrol, emitters, antenna, chunk_size=7)
    np.testing.assert_array_equal(d1, d2)
    np.testing.assert_array_equal(p1, p2)


def test_batch_omni_has_no_turn_lines():
    patrol, antenna = CASES[0]
    emitters = np.random.default_rng(2).uniform(-6, 6, (200, 2)) + np.array(patrol.centroid)
    d, _ = _batch(patrol, emitters, antenna)
    assert np.all(np.isnan(d[:, 1::2]))
    assert np.isfinite(d[:, 0::2]).sum() > 100


@pytest.mark.slow  # its timing: benchmarks/bench_speed_checks.py
def test_batch_hexagon_3000_emitters():
    patrol = Patrol("hex", (0.0, 0.0), 0.0, 12.0)
    emitters = np.random.default_rng(3).uniform(-30, 30, (3000, 2))
    d, _ = _batch(patrol, emitters, "directional")
    assert d.shape == (3000, 24)


# ---------------------------------------------------------------- count_independent

def test_count_independent_cases():
    deg = np.radians
    nan = np.nan
    d = np.array([
        [0.0, deg(10), nan],            # 10° apart: no
        [0.0, deg(20), nan],            # 20°: yes
        [deg(5), deg(175), nan],        # 170° = 10° modulo 180°: no
        [0.0, math.pi, nan],            # the same line: no
        [nan, deg(-80), deg(85)],       # 165° = 15° modulo 180°... exactly at θmin: yes
        [nan, nan, nan],                # no lines
        [deg(30), nan, nan],            # one line
        [deg(-89), deg(89), deg(40)],   # 2° apart, but 40° is independent of both: yes
    ])
    got = count_independent(d, deg(15.0) - 1e-12)
    np.testing.assert_array_equal(got, [False, True, False, False, True, False, False, True])
    assert count_independent(d, DEFAULT_THETA_MIN).shape == (8,)


def test_count_independent_keeps_leading_shape_and_checks_theta():
    d = np.zeros((2, 3, 4))
    d[1, 2, 1] = 1.0
    got = count_independent(d, 0.2)
    assert got.shape == (2, 3)
    assert got.sum() == 1 and got[1, 2]
    with pytest.raises(ValueError):
        count_independent(d, 0.0)
    with pytest.raises(ValueError):
        count_independent(d, 2.0)


# ---------------------------------------------------------------- the same lines as localize's

def _runs_of_traversal(rid: str, patrol: Patrol, offsets, omni: bool) -> list[Run]:
    """The runs of a one-lap log of one robot, cut from the known traversal; group =
    segment, as raw_max_lines numbers its lines."""
    poses = traverse(patrol)
    w, h, na, bounds = patrol.waypoints, patrol.headings, len(offsets), poses.bounds
    nan2 = (math.nan, math.nan)
    runs = []
    for s in range(poses.n_segments):
        kind, el = str(poses.kind[bounds[s]]), int(poses.element[bounds[s]])
        edge = kind == "edge"
        for a in range(na):
            rows = np.arange(bounds[s], bounds[s + 1]) * na + a
            runs.append(Run(rid, kind, "omni" if omni else f"a{a}", offsets[a], rows, s,
                            tuple(w[el]) if edge else nan2,
                            tuple(w[(el + 1) % len(w)]) if edge else nan2,
                            float(h[el]) if edge else math.nan,
                            nan2 if edge else tuple(w[el])))
    return runs


@pytest.mark.parametrize("antenna,emitter", [("omni", (10.3, 10.9)), ("directional", (9.2, 12.4)),
                                             ("directional", (14.0, 7.5))])
def test_raw_lines_are_localize_paper_lines_on_a_noise_free_log(antenna, emitter):
    patrol = Patrol("sq", (10.0, 10.0), 0.3, 6.0)
    offsets = tuple(antenna_offsets("sq", antenna))
    omni = antenna == "omni"
    plan = PlanFile(map_from_polygons([[0, 0], [30, 0], [30, 30], [0, 30]]),
                    Sensing.default(antenna), ("r0",), (patrol,), (offsets,), "lines")
    log = simulate_log(plan, Emitter(*emitter), SimOptions(noise_sigma_db=0.0), rng=0)
    poses = traverse(patrol)
    ours = raw_max_lines(poses, log["rss_dbm"].reshape(len(poses), len(offsets)), offsets,
                         omni=omni, robot="r0")
    theirs = paper_lines(RssLog.from_columns(log), _runs_of_traversal("r0", patrol, offsets,
                                                                      omni))
    assert len(ours) >= 2
    assert [(l.robot, l.group, l.kind, l.antenna) for l in ours] == \
        [(l.robot, l.group, l.kind, l.antenna) for l in theirs]
    for a, b in zip(ours, theirs):
        np.testing.assert_allclose(a.point, b.point, rtol=0, atol=0)
        assert a.direction == pytest.approx(b.direction, rel=0, abs=0)
        assert a.weight == b.weight == pytest.approx(1.0, abs=0)
