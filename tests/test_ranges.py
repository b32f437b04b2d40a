"""Range lines (the distance of an emitter from an omni edge, from the profile's width),
the choice of their side, the weak-line fallback and the independence angle of a fix."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from geometry import map_from_polygons
from localize.peaks import BearingLine, fit_peaks, robust_lines
from localize.solve import RobustSolver, choose_sides

from test_peaks import edge_log

EXACT = 1e-9


def _range(lines):
    return [ln for ln in lines if ln.kind == "range"]


@pytest.mark.parametrize("foot,dist", [(4.2, 3.0), (6.0, 7.5), (2.5, 1.2)])
def test_noise_free_range_line_is_the_emitter_distance(foot: float, dist: float) -> None:
    log, runs = edge_log((0, 0), (10, 0), (foot, dist))
    lines = robust_lines(log, runs, ranges=True)
    (bearing,) = [ln for ln in lines if ln.kind == "edge"]
    (rng_line,) = _range(lines)
    # Parallel to the edge, at the emitter's distance, with its mirror across the edge
    # (one edge alone cannot tell the side).
    assert abs(math.sin(rng_line.direction)) <= 1e-9
    anchors = sorted([rng_line.point, rng_line.mirror], key=lambda p: p[1])
    assert abs(anchors[0][1] + dist) <= 0.02 and abs(anchors[1][1] - dist) <= 0.02
    for p in anchors:
        assert abs(p[0] - bearing.point[0]) <= EXACT
    assert rng_line.sigma_m > 0 and abs(rng_line.weight - 1 / rng_line.sigma_m**2) <= EXACT
    # Off by default, so robust_lines' own contract is unchanged.
    assert _range(robust_lines(log, runs)) == []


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


def _two_edge_log(emitter):
    """Two perpendicular edges of one robot: (0,0)→(10,0) then (10,0)→(10,10)."""
    from localize.logs import RssLog

    la, ra = edge_log((0, 0), (10, 0), emitter)
    lb, rb = edge_log((10, 0), (10, 10), emitter)
    n = la.rss.size
    cols = {c: np.concatenate([getattr(la, c), getattr(lb, c)])
            for c in ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss")}
    cols["t"] = np.arange(cols["rss"].size) * 0.2
    log = RssLog("two", cols["robot"], cols["t"], cols["x"], cols["y"], cols["yaw"],
                 cols["antenna"], cols["offset"], cols["rss"])
    runs = [ra[0], dataclasses.replace(rb[0], rows=rb[0].rows + n, group=1)]
    return log, runs


@pytest.mark.parametrize("emitter", [(4.0, 3.0), (4.0, -3.0), (13.0, 6.0), (7.0, 6.0)])
def test_rss_levels_fix_the_side(emitter) -> None:
    """Readings away from an edge tell which side the emitter is on: the range lines
    come out of robust_lines with their side fixed at the emitter."""
    log, runs = _two_edge_log(emitter)
    ranges = _range(robust_lines(log, runs, ranges=True))
    assert ranges
    for ln in ranges:
        assert ln.mirror is None
        d = np.array([math.cos(ln.direction), math.sin(ln.direction)])
        r = np.asarray(emitter) - np.asarray(ln.point)
        assert abs(r[0] * d[1] - r[1] * d[0]) <= 0.05  # the emitter lies on it


def _range_line(point, mirror, sigma=0.1) -> BearingLine:
    return BearingLine(point, 0.0, 1 / sigma**2, sigma, "r0", 0, "range", "omni", 0.0,
                       mirror=mirror)


def _bearing(point, phi, sigma) -> BearingLine:
    return BearingLine(point, phi, 1 / sigma**2, sigma, "r1", 1, "edge", "omni", 0.0)


def test_choose_sides_follows_the_other_lines() -> None:
    truth = (5.0, 4.0)
    lines = [_bearing((5.0, 0.0), math.pi / 2, 0.1), _bearing((0.0, 4.3), 0.0, 2.0),
             _range_line((5.0, 4.0), (5.0, -4.0))]
    for order in (lines, [lines[0], lines[1], _range_line((5.0, -4.0), (5.0, 4.0))]):
        out = choose_sides(order)
        (chosen,) = _range(out)
        assert chosen.mirror is None and abs(chosen.point[1] - truth[1]) <= EXACT
        assert len(out) == 3


def test_choose_sides_drops_a_range_it_cannot_place() -> None:
    # Only the bearing through the foot: both sides fit it equally well.
    lines = [_bearing((5.0, 0.0), math.pi / 2, 0.1), _bearing((5.0, 1.0), math.pi / 2, 0.1),
             _range_line((5.0, 4.0), (5.0, -4.0))]
    out = choose_sides(lines)
    assert _range(out) == [] and len(out) == 2


def test_choose_sides_uses_the_map() -> None:
    world = map_from_polygons([[0, 0], [10, 0], [10, 10], [0, 10]], source="box")
    lines = [_bearing((5.0, 0.0), math.pi / 2, 0.1), _bearing((5.0, 1.0), math.pi / 2, 0.1),
             _range_line((5.0, -4.0), (5.0, 4.0))]
    (chosen,) = _range(choose_sides(lines, world))
    assert abs(chosen.point[1] - 4.0) <= EXACT


def test_range_lines_do_not_count_as_bearing_lines() -> None:
    """One bearing plus its range places the emitter, but the paper's success needs two
    lines: the robust fix does not claim success on one bearing."""
    est = RobustSolver().solve([_bearing((5.0, 0.0), math.pi / 2, 0.1),
                                _range_line((5.0, 4.0), None)])
    assert not est.success and est.lines_used == 1


def test_nearly_parallel_bearings_give_no_fix() -> None:
    a = _bearing((0.0, 0.0), 0.0, 0.1)
    b = _bearing((0.0, 1.0), math.radians(3.0), 0.1)
    est = RobustSolver().solve([a, b])
    assert not est.success and "differ in direction" in est.reason
    assert RobustSolver(min_angle_deg=0.0).solve([a, b]).success
    with pytest.raises(ValueError, match="min_angle_deg"):
        RobustSolver(min_angle_deg=90.0)


def test_weak_lines_are_a_fallback_unless_always() -> None:
    """With two independent fitted lines, weak (raw-maximum) lines are left out; with
    weak="always" they are added for every rejected group, as before."""
    log, runs = _two_edge_log((4.0, 3.0))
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
