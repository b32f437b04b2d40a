"""Tests of studies.sim.traversal: the reading poses of a patrol loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.shapes import Patrol
from studies.sim.traversal import antenna_ids, traverse


def angdiff(a: float, b: float) -> float:
    """Signed difference a − b wrapped to [−π, π)."""
    return (a - b + math.pi) % (2 * math.pi) - math.pi


# ---------------------------------------------------------------- traverse

def test_sample_counts_triangle_unit_edge():
    p = Patrol("tri", (0.0, 0.0), 0.0, 1.0)
    poses = traverse(p)
    assert poses.n_segments == 6
    b = poses.bounds
    counts = np.diff(b)
    np.testing.assert_array_equal(counts, [11, 25] * 3)  # 1 m / 0.1 m + 1; 120° / 5° + 1
    assert len(poses) == 3 * 36
    for k in range(3):
        sl = slice(b[2 * k], b[2 * k + 1])
        step = np.hypot(np.diff(poses.x[sl]), np.diff(poses.y[sl]))
        np.testing.assert_allclose(step, 0.1, rtol=0, atol=1e-12)


@pytest.mark.parametrize("shape,s,edge_n,turn_n", [
    ("sq", 1.0, 11, 19),      # 90° / 5° + 1
    ("hex", 12.0, 121, 13),   # 12 m / 0.1 m + 1; 60° / 5° + 1
    ("sq", 1.05, 12, 19),     # not a multiple: ceil(10.5) + 1, spacing < 0.1
])
def test_sample_counts_other_shapes(shape, s, edge_n, turn_n):
    poses = traverse(Patrol(shape, (1.0, -2.0), 0.3, s))
    counts = np.diff(poses.bounds)
    np.testing.assert_array_equal(counts[0::2], edge_n)
    np.testing.assert_array_equal(counts[1::2], turn_n)
    edge = poses.segment == 0
    step = np.hypot(np.diff(poses.x[edge]), np.diff(poses.y[edge]))
    assert np.all(step <= 0.1 + 1e-12)
    np.testing.assert_allclose(step, s / (edge_n - 1), rtol=0, atol=1e-12)


def test_custom_steps():
    poses = traverse(Patrol("sq", (0.0, 0.0), 0.0, 2.0), edge_step=0.5, turn_step=math.radians(30))
    np.testing.assert_array_equal(np.diff(poses.bounds), [5, 4] * 4)
    with pytest.raises(ValueError):
        traverse(Patrol("sq", (0.0, 0.0), 0.0, 2.0), edge_step=0.0)


@pytest.mark.parametrize("shape", ["tri", "sq", "hex"])
def test_order_positions_and_headings(shape):
    p = Patrol(shape, (3.0, 4.0), 0.2, 5.0)
    w, h, n = p.waypoints, p.headings, p.n
    poses = traverse(p)
    b = poses.bounds
    # Starts and ends at vertex 0.
    np.testing.assert_allclose([poses.x[0], poses.y[0]], w[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose([poses.x[-1], poses.y[-1]], w[0], rtol=0, atol=1e-12)
    assert np.all(np.diff(poses.segment) >= 0)
    for k in range(n):
        e = slice(b[2 * k], b[2 * k + 1])
        t = slice(b[2 * k + 1], b[2 * k + 2])
        assert set(poses.kind[e]) == {"edge"} and set(poses.element[e]) == {k}
        assert set(poses.kind[t]) == {"turn"} and set(poses.element[t]) == {(k + 1) % n}
        np.testing.assert_allclose(poses.yaw[e], h[k], rtol=0, atol=1e-12)
        np.testing.assert_allclose(poses.xy[e][0], w[k], rtol=0, atol=1e-12)
        np.testing.assert_allclose(poses.xy[e][-1], w[(k + 1) % n], rtol=0, atol=1e-12)
        np.testing.assert_allclose(poses.xy[t], np.broadcast_to(w[(k + 1) % n], poses.xy[t].shape),
                                   rtol=0, atol=1e-12)
        assert poses.segment_of("edge", k) == 2 * k
        assert poses.segment_of("turn", (k + 1) % n) == 2 * k + 1


@pytest.mark.parametrize("shape", ["tri", "sq", "hex"])
def test_turns_are_clockwise(shape):
    p = Patrol(shape, (0.0, 0.0), 1.0, 3.0)
    h, n = p.headings, p.n
    poses = traverse(p)
    b = poses.bounds
    for k in range(n):
        yaw = np.unwrap(poses.yaw[b[2 * k + 1]:b[2 * k + 2]])
        steps = np.diff(yaw)
        assert np.all(steps < 0)  # clockwise: yaw decreasing
        assert np.all(-steps <= math.radians(5) + 1e-12)
        assert yaw[-1] - yaw[0] == pytest.approx(-2 * math.pi / n, abs=1e-12)
        assert angdiff(yaw[0], h[k]) == pytest.approx(0.0, abs=1e-12)
        assert angdiff(yaw[-1], h[(k + 1) % n]) == pytest.approx(0.0, abs=1e-12)
    assert np.all(poses.yaw >= -math.pi) and np.all(poses.yaw <= math.pi)


def test_antenna_ids_follow_the_log():
    assert antenna_ids(True, 1) == ["omni"]
    assert antenna_ids(False, 2) == ["a0", "a1"]
