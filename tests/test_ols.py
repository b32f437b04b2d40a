"""Tests of localize.ols: the paper's least squares and its success rule."""

from __future__ import annotations

import math

import numpy as np

from localize import paper_estimate, paper_solve

from _lines import BOX, EXACT, line, lines_through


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
