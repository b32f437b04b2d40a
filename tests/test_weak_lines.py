"""Tests of localize.weak_lines: the paper's lines for rejected groups, as a fallback."""

from __future__ import annotations

import dataclasses

import numpy as np

from localize import RobustSolver, RssLog, paper_lines, robust_lines
from localize.peaks import robust_evidence

from _profiles import EXACT, edge_log, two_edge_log


def join_logs(*parts):
    """One log of robot r0 from (log, runs) parts, each run a group of its own."""
    cols = {c: np.concatenate([getattr(lg, c) for lg, _ in parts])
            for c in ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss")}
    cols["t"] = np.arange(cols["rss"].size) * 0.2
    log = RssLog("joined", cols["robot"], cols["t"], cols["x"], cols["y"], cols["yaw"],
                 cols["antenna"], cols["offset"], cols["rss"])
    runs, start = [], 0
    for k, (lg, rs) in enumerate(parts):
        runs += [dataclasses.replace(r, rows=r.rows + start, group=k) for r in rs]
        start += lg.rss.size
    return log, runs


def test_weak_lines_fill_in_for_rejected_groups() -> None:
    rng = np.random.default_rng(13)
    for _ in range(20):
        log, runs = edge_log((0, 0), (10, 0), (12.0, 3.0), noise=0.5, rng=rng)
        paper = paper_lines(log, runs)
        weak = robust_lines(log, runs, weak=True)
        assert len(weak) == len(paper)  # exactly where the paper's rule gives a line
        for w, p in zip(weak, paper):
            assert w.point == p.point and w.direction == p.direction
            assert abs(w.sigma_m - 8.0) <= EXACT and abs(w.weight - 1 / 64) <= EXACT
    # A fitted line is not duplicated.
    log, runs = edge_log((0, 0), (10, 0), (4.23, 6.0))
    assert robust_lines(log, runs, weak=True) == robust_lines(log, runs)


def test_weak_lines_are_a_fallback_unless_always() -> None:
    """With two independent fitted lines, weak (raw-maximum) lines are left out; with
    weak="always" they are added for every rejected group, as before."""
    log, runs = two_edge_log((4.0, 3.0))
    fitted = robust_lines(log, runs)
    assert len(fitted) == 2
    assert robust_lines(log, runs, weak=True) == fitted
    # A lone flat profile: no fitted line, so the fallback adds the raw-maximum line.
    added = 0
    for seed in range(10):
        far_log, far_runs = edge_log((0, 0), (10, 0), (12.0, 3.0), noise=0.5,
                                     rng=np.random.default_rng(seed))
        assert robust_lines(far_log, far_runs) == []
        weak = robust_lines(far_log, far_runs, weak=True)
        assert weak == robust_lines(far_log, far_runs, weak="always")
        assert all(ln.sigma_m == 8.0 for ln in weak)
        added += len(weak)
    assert added >= 3


def test_a_log_whose_only_lines_are_weak_gives_no_fix() -> None:
    """Two perpendicular edges, the emitter far off both (flat, rising profiles): only
    weak lines and half-planes place the estimate, which is reported without a fix."""
    for seed in range(4):
        rng = np.random.default_rng(seed)
        emitter = (30.0, 25.0)
        log, runs = join_logs(
            edge_log((0, 0), (10, 0), emitter, noise=0.5, rng=rng, sensitivity=-90.0),
            edge_log((10, 0), (10, 10), emitter, noise=0.5, rng=rng, sensitivity=-90.0))
        lines, halfplanes = robust_evidence(log, runs, weak=True, ranges=True)
        assert len(lines) == 2 and all(ln.weak for ln in lines)
        est = RobustSolver().solve(lines, None, halfplanes)
        assert not est.success and "0 significant bearing line(s)" in est.reason
        assert "2 weak line(s)" in est.reason
        assert est.x is not None and est.covariance is not None


def test_robust_evidence_is_deterministic() -> None:
    log, runs = edge_log((0, 0), (10, 0), (13.0, 2.0), noise=0.5,
                         rng=np.random.default_rng(3))
    first = robust_evidence(log, runs, weak=True, ranges=True)
    assert first == robust_evidence(log, runs, weak=True, ranges=True)
    assert first[0] == robust_lines(log, runs, weak=True, ranges=True)
    assert len(first[1]) == 1
