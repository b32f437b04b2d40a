"""Tests of localize.solve: the paper's least squares, the robust cvxpy solver, the
uncertainty it reports, and an end-to-end run on simulated logs (studies.simulate, with
the runs cut from the known traversal rather than by the segmenter)."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
import shapely

from geometry import Patrol, Sensing, map_from_polygons
from geometry.planfile import PlanFile
from localize.logs import RssLog
from localize.peaks import BearingLine, paper_lines, robust_lines
from localize.segments import Run
from localize.solve import (
    CHI2_2_95,
    Estimate,
    RobustSolver,
    cep50,
    ellipse95,
    paper_estimate,
    paper_solve,
)
from studies.sim.simulate import Emitter, SimOptions, simulate_log
from studies.sim.traversal import traverse

EXACT = 1e-9
SOLVER_TOL = 1e-6

BOX = map_from_polygons([[0, 0], [10, 0], [10, 8], [0, 8]], source="box")
L_SHAPE = map_from_polygons([[0, 0], [10, 0], [10, 3], [3, 3], [3, 10], [0, 10]], source="L")


def line(point, phi, weight=1.0, *, sigma_rad=0.0, kind="edge") -> BearingLine:
    sigma = 1.0 / math.sqrt(weight)
    return BearingLine((float(point[0]), float(point[1])), float(phi), float(weight), sigma,
                       "r0", 0, kind, "omni", sigma_rad)


def lines_through(truth, n, rng, *, sigma=None, weight=1.0, spread=5.0):
    """n lines of random directions through ``truth`` (anchors up to ``spread`` m away
    along the line), shifted perpendicular by N(0, sigma²) when ``sigma`` is given."""
    out = []
    for phi in rng.uniform(-np.pi, np.pi, n):
        u = np.array([math.cos(phi), math.sin(phi)])
        nrm = np.array([-math.sin(phi), math.cos(phi)])
        p = np.asarray(truth, float) + rng.uniform(-spread, spread) * u
        if sigma is not None:
            p = p + rng.normal(0.0, sigma) * nrm
        out.append(line(p, phi, weight))
    return out


def dist(e: Estimate, truth) -> float:
    return math.hypot(e.x - truth[0], e.y - truth[1])


# --------------------------------------------------------------------------- paper


def test_paper_solve_exact_lines() -> None:
    truth = (3.3, -1.7)
    lines = lines_through(truth, 6, np.random.default_rng(0))
    x, y = paper_solve(lines)
    assert abs(x - truth[0]) <= EXACT and abs(y - truth[1]) <= EXACT
    # Two perpendicular lines, by hand.
    x, y = paper_solve([line((0.0, 2.0), 0.0), line((5.0, 0.0), math.pi / 2)])
    assert abs(x - 5.0) <= EXACT and abs(y - 2.0) <= EXACT


def test_paper_solve_degenerate() -> None:
    assert paper_solve([]) is None
    assert paper_solve([line((0, 0), 0.3)]) is None
    assert paper_solve([line((0, 0), 0.3), line((1, 2), 0.3)]) is None
    assert paper_solve([line((0, 0), 0.3), line((1, 2), 0.3 + math.pi),
                        line((4, 4), 0.3 - math.pi)]) is None


def test_paper_estimate_success_rule() -> None:
    inside = paper_estimate([line((0.0, 2.0), 0.0), line((5.0, 0.0), math.pi / 2)], BOX)
    assert inside.success and inside.reason == "ok" and inside.lines_used == 2
    assert inside.covariance is None  # two lines: no residual degrees of freedom
    outside = paper_estimate([line((0.0, 2.0), 0.0), line((15.0, 0.0), math.pi / 2)], BOX)
    assert not outside.success and outside.reason == "estimate outside the map"
    assert abs(outside.x - 15.0) <= EXACT
    one = paper_estimate([line((0.0, 2.0), 0.0)], BOX)
    assert not one.success and one.x is None and "at least 2" in one.reason


# --------------------------------------------------------------------------- robust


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
    from localize.solve import line_rows

    a, b = line_rows(lines)
    w = np.array([ln.weight for ln in lines])
    z = np.abs(np.sqrt(w) * (a @ np.asarray(p, float) - b))
    return float(np.sum(np.where(z <= k, z * z, 2 * k * z - k * k)))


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


# --------------------------------------------------------------------------- uncertainty


def test_ellipse_coverage() -> None:
    rng = np.random.default_rng(20261213)
    solver = RobustSolver()
    truth = np.array([2.0, 1.0])
    hits = cep_hits = 0
    for _ in range(400):
        lines = []
        for phi, sigma in zip(rng.uniform(0, np.pi, 10), rng.uniform(0.1, 1.0, 10)):
            u = np.array([math.cos(phi), math.sin(phi)])
            nrm = np.array([-math.sin(phi), math.cos(phi)])
            p = truth + rng.uniform(-8, 8) * u + rng.normal(0.0, sigma) * nrm
            lines.append(line(p, phi, 1.0 / sigma**2))
        e = solver.solve(lines)
        d = np.array([e.x, e.y]) - truth
        hits += float(d @ np.linalg.solve(e.covariance, d)) <= CHI2_2_95
        cep_hits += math.hypot(*d) <= e.cep50_m
    print(f"95 % ellipse coverage {hits / 400:.3f}, CEP50 coverage {cep_hits / 400:.3f}")
    assert 0.92 <= hits / 400 <= 0.98
    assert 0.42 <= cep_hits / 400 <= 0.62


def test_ellipse_and_cep_formulas() -> None:
    ell = ellipse95(np.diag([4.0, 1.0]))
    assert abs(ell["a_m"] - 2.0 * math.sqrt(CHI2_2_95)) <= EXACT
    assert abs(ell["b_m"] - math.sqrt(CHI2_2_95)) <= EXACT
    assert abs(ell["angle_deg"]) <= EXACT
    assert abs(ellipse95(np.diag([1.0, 4.0]))["angle_deg"] - 90.0) <= EXACT
    rot = np.array([[1.0, 1.0], [1.0, 1.0]]) / 2 * 3 + np.eye(2) * 0.5  # axes along ±45°
    assert abs(ellipse95(rot)["angle_deg"] - 45.0) <= 1e-9
    # CEP50: σ·√(2 ln 2) for a circular law; 0.6745·σ₁ as σ₂ → 0 (the median of |N(0, σ₁²)|).
    assert abs(cep50(np.eye(2) * 4.0) - 2.0 * math.sqrt(2.0 * math.log(2.0))) <= 1e-9
    assert abs(cep50(np.diag([1.0, 1e-14])) - 0.6744897501960817) <= 1e-4
    # Monte Carlo check of an eccentric case.
    rng = np.random.default_rng(5)
    cov = np.array([[2.0, 0.6], [0.6, 0.5]])
    r = cep50(cov)
    pts = rng.multivariate_normal([0, 0], cov, size=200_000)
    assert abs(float(np.mean(np.hypot(pts[:, 0], pts[:, 1]) <= r)) - 0.5) <= 0.005
    assert cep50(np.zeros((2, 2))) == 0.0


def test_covariance_is_inflated_by_the_scatter() -> None:
    """Lines that scatter 3× more than their weights claim: the reported covariance follows
    the scatter (Huber's chi-square analogue ≈ 10), so the coverage stays near 95 % (a bit
    under with 15 lines: the scale is estimated from 13 degrees of freedom); unscaled it
    would be about 30 %."""
    rng = np.random.default_rng(6)
    truth = np.array([0.0, 0.0])
    hits = 0
    for _ in range(200):
        lines = lines_through(truth, 15, rng, sigma=0.3)
        lines = [line(ln.point, ln.direction, 1.0 / 0.1**2) for ln in lines]
        e = RobustSolver().solve(lines)
        d = np.array([e.x, e.y]) - truth
        hits += float(d @ np.linalg.solve(e.covariance, d)) <= CHI2_2_95
    assert 0.85 <= hits / 200 <= 0.99


def test_to_json_dict() -> None:
    e = RobustSolver().solve([line((0.0, 2.0), 0.0), line((5.0, 0.0), math.pi / 2),
                              line((0.0, 0.0), math.pi / 4 + 0.01)], BOX)
    d = e.to_json_dict("run1.csv")
    assert list(d) == ["log", "success", "x", "y", "lines_used", "covariance",
                       "error_ellipse_95", "cep50_m", "reason"]
    assert d["log"] == "run1.csv" and d["success"] is True and d["lines_used"] == 3
    assert set(d["error_ellipse_95"]) == {"a_m", "b_m", "angle_deg"}
    assert len(d["covariance"]) == 2 and len(d["covariance"][0]) == 2
    back = json.loads(json.dumps(d))
    assert abs(back["x"] - e.x) <= EXACT and abs(back["cep50_m"] - e.cep50_m) <= EXACT
    fail = RobustSolver().solve([], BOX).to_json_dict("empty.csv")
    assert fail["success"] is False and fail["x"] is None and fail["covariance"] is None
    assert fail["error_ellipse_95"] is None and fail["cep50_m"] is None and fail["reason"]
    json.dumps(fail)


# --------------------------------------------------------------------------- end to end


def _plan(antenna: str, patrols: list[Patrol]) -> PlanFile:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source="e2e")
    psi = {"tri": math.pi / 6, "sq": math.pi / 4, "hex": math.pi / 3}
    offsets = tuple((0.0,) if antenna == "omni" else (psi[p.shape], -psi[p.shape])
                    for p in patrols)
    return PlanFile(world, Sensing.default(antenna), tuple(f"r{i}" for i in range(len(patrols))),
                    tuple(patrols), offsets, "e2e")


def _runs_from_traversal(plan: PlanFile, laps: int) -> list[Run]:
    """The runs of a simulated log, cut from the known traversal (rows: robot, then time,
    then antenna)."""
    runs, base = [], 0
    omni = plan.sensing.antenna == "omni"
    for rid, patrol, offsets in zip(plan.robot_ids, plan.patrols, plan.antenna_offsets):
        poses = traverse(patrol)
        n, na, bounds = len(poses), len(offsets), poses.bounds
        w, h = patrol.waypoints, patrol.headings
        nan2 = (math.nan, math.nan)
        for lap in range(laps):
            for s in range(poses.n_segments):
                kind, el = str(poses.kind[bounds[s]]), int(poses.element[bounds[s]])
                for a in range(na):
                    rows = base + (lap * n + np.arange(bounds[s], bounds[s + 1])) * na + a
                    edge = kind == "edge"
                    runs.append(Run(rid, kind, "omni" if omni else f"a{a}", offsets[a], rows,
                                     s * na + a, tuple(w[el]) if edge else nan2,
                                     tuple(w[(el + 1) % len(w)]) if edge else nan2,
                                     float(h[el]) if edge else math.nan,
                                     nan2 if edge else tuple(w[el])))
        base += laps * n * na
    return runs


@pytest.mark.parametrize("antenna", ["omni", "directional"])
def test_end_to_end_simulated_logs(antenna: str) -> None:
    plan = _plan(antenna, [Patrol("sq", (10, 10), 0.3, 6.0), Patrol("tri", (16, 14), 0.1, 7.0)])
    emitter = Emitter(12.3, 12.1)
    solver = RobustSolver()
    runs = _runs_from_traversal(plan, 1)
    err_paper, err_robust = [], []
    for seed in range(8):
        d = simulate_log(plan, emitter, SimOptions(), rng=seed)
        log = RssLog.from_columns(d)
        paper = paper_estimate(paper_lines(log, runs), plan.world)
        robust = solver.solve(robust_lines(log, runs), plan.world)
        assert paper.success and robust.success
        err_paper.append(dist(paper, (emitter.x, emitter.y)))
        err_robust.append(dist(robust, (emitter.x, emitter.y)))
    print(f"{antenna}: mean error paper {np.mean(err_paper):.3f} m, "
          f"robust {np.mean(err_robust):.3f} m")
    assert float(np.mean(err_robust)) <= 0.2
    assert float(np.mean(err_robust)) < float(np.mean(err_paper))
