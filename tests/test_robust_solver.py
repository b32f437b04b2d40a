"""Tests of localize.robust_solver: the robust cvxpy solver, its map constraint, outlier
rejection, re-weighting, and what counts towards a fix."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest
import shapely

from localize import BearingLine, RobustSolver, line_rows, paper_solve
from localize.lines import HalfPlane

from _lines import BOX, L_SHAPE, SOLVER_TOL, dist, line, lines_through
from _profiles import bearing, range_line


def test_robust_exact_lines() -> None:
    truth = (3.3, -1.7)
    e = RobustSolver().solve(lines_through(truth, 8, np.random.default_rng(1)))
    assert e.success and e.lines_used == 8
    assert dist(e, truth) <= SOLVER_TOL


def test_robust_gross_outlier() -> None:
    truth = (3.3, -1.7)
    lines = lines_through(truth, 8, np.random.default_rng(2))
    bad = lines[0]
    nrm = np.array([-math.sin(bad.direction), math.cos(bad.direction)])
    lines[0] = line(np.asarray(bad.point) + 20.0 * nrm, bad.direction)
    ols = paper_solve(lines)
    assert math.hypot(ols[0] - truth[0], ols[1] - truth[1]) > 1.0
    e = RobustSolver().solve(lines)
    assert dist(e, truth) <= 0.2
    assert e.lines_used == 7 and dist(e, truth) <= SOLVER_TOL  # the outlier was dropped
    # Huber alone (no rejection step) bounds the outlier's pull: with lines of σ = 0.1 m
    # the estimate moves by about k·σ/(m/2) = 0.04 m.
    sharp = [line(ln.point, ln.direction, 100.0) for ln in lines]
    huber_only = RobustSolver(reject_k=math.inf).solve(sharp)
    assert huber_only.lines_used == 8
    assert dist(huber_only, truth) <= 0.2


def test_map_constraint_keeps_the_estimate_on_the_box() -> None:
    # Three lines meeting at (15, 4), outside the 10 × 8 box.
    lines = [line((15.0, 4.0), phi) for phi in (0.3, 1.2, -0.7)]
    for constraint in ("hull", "box"):
        e = RobustSolver(constraint=constraint).solve(lines, BOX)
        assert abs(e.x - 10.0) <= SOLVER_TOL
        assert 0.0 <= e.y <= 8.0
        assert e.success  # on the boundary counts as inside
    free = RobustSolver().solve(lines)
    assert abs(free.x - 15.0) <= SOLVER_TOL and abs(free.y - 4.0) <= SOLVER_TOL


def huber_objective(lines, p, k=1.5) -> float:
    a, b = line_rows(lines)
    w = np.array([ln.weight for ln in lines])
    z = np.abs(np.sqrt(w) * (a @ np.asarray(p, float) - b))
    return float(np.sum(np.where(z <= k, z * z, 2 * k * z - k * k)))


@pytest.mark.slow
def test_non_convex_map_hull_then_inside_the_map() -> None:
    # The lines meet at (5.5, 5.5): inside the hull of the L, outside the L itself.
    lines = [line((5.5, 5.5), phi) for phi in (0.1, 1.4, 2.5)]
    hull = RobustSolver(constraint="hull").solve(lines, L_SHAPE)
    assert abs(hull.x - 5.5) <= SOLVER_TOL and abs(hull.y - 5.5) <= SOLVER_TOL
    assert not hull.success and hull.reason == "estimate outside the map"
    # Default: the optimum over the L itself (searched over its triangles).
    e = RobustSolver().solve(lines, L_SHAPE)
    assert e.success and L_SHAPE.free.distance(shapely.Point(e.x, e.y)) <= SOLVER_TOL
    best = huber_objective(lines, (e.x, e.y))
    gx, gy = np.meshgrid(np.linspace(0, 10, 201), np.linspace(0, 10, 201))
    grid = [(x, y) for x, y in zip(gx.ravel(), gy.ravel())
            if L_SHAPE.free.covers(shapely.Point(x, y))]
    assert best <= min(huber_objective(lines, g) for g in grid) + 1e-6
    inside = RobustSolver().solve([line((1.0, 8.0), phi) for phi in (0.1, 1.4)], L_SHAPE)
    assert inside.success and abs(inside.x - 1.0) <= SOLVER_TOL


def test_robust_degenerate_inputs_do_not_raise() -> None:
    s = RobustSolver()
    for lines in ([], [line((1, 1), 0.2)]):
        e = s.solve(lines, BOX)
        assert not e.success and e.x is None and e.covariance is None
        assert "at least 2" in e.reason
    par = s.solve([line((1, 1), 0.2), line((2, 5), 0.2 + math.pi)], BOX)
    assert not par.success and par.reason == "lines are parallel"
    unweighted = BearingLine((2.0, 5.0), 1.2, 0.0, math.nan, "r0", 0, "edge", "omni")
    zero = s.solve([line((1, 1), 0.2), unweighted], BOX)
    assert not zero.success and zero.lines_used == 1


@pytest.mark.slow
def test_solver_reuse_matches_a_fresh_solver_and_timing() -> None:
    rng = np.random.default_rng(3)
    shared = RobustSolver()
    times, worst = [], 0.0
    for k in range(200):
        truth = rng.uniform([1, 1], [9, 7])
        lines = lines_through(truth, 20, rng, sigma=0.2, weight=25.0)
        if k % 50 == 7:  # a few gross outliers and a map now and then
            lines[3] = line(np.asarray(lines[3].point) + 15.0, lines[3].direction, 25.0)
        world = BOX if k % 2 else None
        t0 = time.perf_counter()
        a = shared.solve(lines, world)
        times.append(time.perf_counter() - t0)
        b = RobustSolver().solve(lines, world)
        worst = max(worst, abs(a.x - b.x), abs(a.y - b.y),
                    float(np.max(np.abs(a.covariance - b.covariance))))
        assert a.lines_used == b.lines_used and a.success == b.success
    assert worst <= 1e-9
    median_ms = 1e3 * float(np.median(times))
    print(f"RobustSolver, 20 lines: median {median_ms:.2f} ms per solve "
          f"(90th percentile {1e3 * float(np.quantile(times, 0.9)):.2f} ms)")
    assert median_ms < 200.0  # loose: a guard against recompiling per call


def test_more_lines_than_capacity_recompiles() -> None:
    truth = (2.0, 3.0)
    s = RobustSolver(max_lines=4)
    e = s.solve(lines_through(truth, 9, np.random.default_rng(4)))
    assert s.max_lines == 16 and e.lines_used == 9
    assert dist(e, truth) <= SOLVER_TOL


def test_angular_lines_are_reweighted_by_distance() -> None:
    """Two exact edge lines and one turn line anchored 30 m away whose direction is off by
    0.02 rad (0.6 m at the truth).  Its nominal weight (σ = 0.2 m at 10 m) overstates it;
    re-weighting with the real distance cuts its pull."""
    truth = np.array([2.0, 3.0])
    good = [line(truth, 0.2, 25.0), line(truth, 1.9, 25.0)]
    anchor = truth + 30.0 * np.array([math.cos(-0.9), math.sin(-0.9)])
    turn = BearingLine((float(anchor[0]), float(anchor[1])), -0.9 + 0.02, 25.0, 0.05, "r1", 1,
                       "turn", "a0", 0.02)
    plain = RobustSolver(reweight_passes=0).solve([*good, turn])
    reweighted = RobustSolver().solve([*good, turn])
    assert plain.lines_used == 3 and reweighted.lines_used == 3
    assert dist(reweighted, truth) < 0.5 * dist(plain, truth)


def test_range_lines_do_not_count_as_bearing_lines() -> None:
    """One bearing plus its range places the emitter.  Strictly (``range_fix=False``) the
    paper's success needs two bearing lines, so no success is claimed; by default the
    pair of one significant fit makes a fix, still counted as one bearing line used."""
    lines = [bearing((5.0, 0.0), math.pi / 2, 0.1), range_line((5.0, 4.0), None)]
    est = RobustSolver(range_fix=False).solve(lines)
    assert not est.success and est.lines_used == 1
    assert "1 significant bearing line(s)" in est.reason
    # The point is still reported; with range_fix the pair makes a fix.
    assert abs(est.x - 5.0) <= SOLVER_TOL and abs(est.y - 4.0) <= SOLVER_TOL
    both = RobustSolver().solve(lines)
    assert both.success and both.lines_used == 1
    with pytest.raises(ValueError, match="range_fix"):
        RobustSolver(range_fix="yes")


def test_nearly_parallel_bearings_give_no_fix() -> None:
    a = bearing((0.0, 0.0), 0.0, 0.1)
    b = bearing((0.0, 1.0), math.radians(3.0), 0.1)
    est = RobustSolver().solve([a, b])
    assert not est.success and "differ in direction" in est.reason
    assert RobustSolver(min_angle_deg=0.0).solve([a, dataclasses.replace(b, group=2)]).success
    with pytest.raises(ValueError, match="min_angle_deg"):
        RobustSolver(min_angle_deg=90.0)


def _hp(normal, offset, sigma=0.05):
    return HalfPlane((float(normal[0]), float(normal[1])), float(offset), sigma, "r9", 0,
                     "edge", "omni")


def test_a_half_plane_pushes_the_estimate_across_its_boundary() -> None:
    # Two loose lines (σ = 1 m) cross at (2, 1); a sharp half-plane x >= 4 moves the
    # estimate to its boundary, one it already satisfies changes nothing.
    lines = [line((2.0, 0.0), math.pi / 2), line((0.0, 1.0), 0.0)]
    free = RobustSolver().solve(lines, BOX)
    assert abs(free.x - 2.0) <= SOLVER_TOL and abs(free.y - 1.0) <= SOLVER_TOL
    pushed = RobustSolver().solve(lines, BOX, [_hp((1.0, 0.0), 4.0)])
    assert pushed.success and 3.9 <= pushed.x <= 4.0 + SOLVER_TOL
    assert abs(pushed.y - 1.0) <= 1e-3
    idle = RobustSolver().solve(lines, BOX, [_hp((1.0, 0.0), 0.5)])
    assert abs(idle.x - 2.0) <= 1e-6 and abs(idle.y - 1.0) <= 1e-6
    # Contradicting half-planes (x >= 6 and x <= 0) cannot make the problem infeasible.
    both = RobustSolver().solve(lines, BOX, [_hp((1.0, 0.0), 6.0), _hp((-1.0, 0.0), 0.0)])
    assert both.x is not None and 0.0 <= both.x <= 6.0


def test_weak_lines_alone_give_no_fix_but_an_estimate() -> None:
    truth = (3.3, -1.7)
    lines = [dataclasses.replace(ln, weak=True)
             for ln in lines_through(truth, 6, np.random.default_rng(4))]
    e = RobustSolver().solve(lines)
    assert not e.success and "0 significant bearing line(s)" in e.reason and "6 weak" in e.reason
    assert dist(e, truth) <= SOLVER_TOL and e.covariance is not None
    assert e.lines_used == 6
    # One fitted line and its range line (one run) are not two significant bearing
    # lines (strict rule); by default (range_fix) the pair makes a fix.
    fitted = line((3.3, 0.0), math.pi / 2, group=1)
    rng_line = line((0.0, -1.7), 0.0, kind="range", group=1)
    one = RobustSolver(range_fix=False).solve([fitted, rng_line] + lines[:2])
    assert not one.success and "1 significant bearing line(s)" in one.reason
    assert RobustSolver().solve([fitted, rng_line] + lines[:2]).success
    # Two fitted lines of different runs make the fix.
    two = RobustSolver().solve([fitted, line((0.0, -1.7), 0.3, group=2)] + lines[:2])
    assert two.success and two.reason == "ok"


def test_half_plane_solves_are_deterministic() -> None:
    lines = lines_through((3.3, -1.7), 6, np.random.default_rng(8), sigma=0.3)
    hps = [_hp((1.0, 0.0), 3.6, 0.1), _hp((0.0, -1.0), 1.9, 0.2)]
    reused = RobustSolver()
    first = reused.solve(lines, BOX, hps)
    reused.solve(lines[:3], None)  # something else in between
    again = reused.solve(lines, BOX, hps)
    fresh = RobustSolver().solve(lines, BOX, hps)
    for e in (again, fresh):
        assert (e.x, e.y, e.success, e.reason) == (first.x, first.y, first.success,
                                                   first.reason)
        assert np.array_equal(e.covariance, first.covariance)
