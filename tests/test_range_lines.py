"""Tests of localize.range_lines: the distance of an emitter from an edge, from the profile's
width, and its side from the log's levels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import fit_peaks, robust_lines

from _profiles import edge_log, ranges_of, two_edge_log

EXACT = 1e-9


@pytest.mark.parametrize("foot,dist", [(4.2, 3.0), (6.0, 7.5), (2.5, 1.2)])
def test_noise_free_range_line_is_the_emitter_distance(foot: float, dist: float) -> None:
    log, runs = edge_log((0, 0), (10, 0), (foot, dist))
    lines = robust_lines(log, runs, ranges=True)
    (bearing,) = [ln for ln in lines if ln.kind == "edge"]
    (rng_line,) = ranges_of(lines)
    # Parallel to the edge, at the emitter's distance, with its mirror across the edge
    # (one edge alone cannot tell the side).
    assert abs(math.sin(rng_line.direction)) <= 1e-9
    anchors = sorted([rng_line.point, rng_line.mirror], key=lambda p: p[1])
    assert abs(anchors[0][1] + dist) <= 0.02 and abs(anchors[1][1] - dist) <= 0.02
    for p in anchors:
        assert abs(p[0] - bearing.point[0]) <= EXACT
    assert rng_line.sigma_m > 0 and abs(rng_line.weight - 1 / rng_line.sigma_m**2) <= EXACT
    # Off by default, so robust_lines' own contract is unchanged.
    assert ranges_of(robust_lines(log, runs)) == []


def test_range_standard_error_is_honest_under_noise() -> None:
    """Over noisy draws, the fitted distance scatters as its standard error says."""
    rng = np.random.default_rng(5)
    z = []
    for _ in range(150):
        log, runs = edge_log((0, 0), (10, 0), (5.5, 4.0), noise=0.5, rng=rng)
        (fit,) = fit_peaks(log, runs)
        assert fit.line is not None and len(fit.params_se) == 3
        z.append((fit.params[2] - 4.0) / fit.params_se[2])
    z = np.asarray(z)
    assert abs(float(np.mean(z))) <= 0.35
    assert 0.75 <= float(np.std(z)) <= 1.3


@pytest.mark.parametrize("emitter", [(4.0, 3.0), (4.0, -3.0), (13.0, 6.0), (7.0, 6.0)])
def test_rss_levels_fix_the_side(emitter) -> None:
    """Readings away from an edge tell which side the emitter is on: the range lines
    come out of robust_lines with their side fixed at the emitter."""
    log, runs = two_edge_log(emitter)
    ranges = ranges_of(robust_lines(log, runs, ranges=True))
    assert ranges
    for ln in ranges:
        assert ln.mirror is None
        d = np.array([math.cos(ln.direction), math.sin(ln.direction)])
        r = np.asarray(emitter) - np.asarray(ln.point)
        assert abs(r[0] * d[1] - r[1] * d[0]) <= 0.05  # the emitter lies on it
