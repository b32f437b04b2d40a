"""Tests of localize.weak_lines: the paper's lines for rejected groups, as a fallback."""

from __future__ import annotations

import numpy as np

from localize import paper_lines, robust_lines

from _profiles import EXACT, edge_log, two_edge_log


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
