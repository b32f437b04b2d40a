"""Patrol shapes, sensing range, edge-length bounds and antenna offsets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import Patrol, Sensing, ShapeError, SensingError, antenna_offsets, edge_length_bounds
from geometry import sensing_range
from geometry.shapes import patrol_vertices

SHAPES = ("tri", "sq", "hex")


def test_sensing_range_matches_design_figures():
    assert sensing_range() == pytest.approx(9.58, abs=0.005)
    assert sensing_range(gain_dbi=8.0) == pytest.approx(24.07, abs=0.005)
    # 6 dB more budget doubles the range.
    assert sensing_range(threshold_dbm=-36.0206) == pytest.approx(2 * sensing_range(), rel=1e-4)


@pytest.mark.parametrize(
    "shape, antenna, factor",
    [("tri", "omni", math.sqrt(3) / 2), ("sq", "omni", 2.0), ("hex", "omni", 2 / math.sqrt(3)),
     ("tri", "directional", math.sqrt(3) / 2), ("sq", "directional", 1 / math.sqrt(2)),
     ("hex", "directional", 0.5)],
)
def test_edge_length_bounds(shape, antenna, factor):
    lo, hi = edge_length_bounds(shape, antenna, 10.0)
    assert lo == pytest.approx(1.0, abs=1e-12)
    assert hi == pytest.approx(10.0 * factor, rel=1e-12)


@pytest.mark.parametrize("shape, psi_deg", [("tri", 30.0), ("sq", 45.0), ("hex", 60.0)])
def test_antenna_offsets(shape, psi_deg):
    assert antenna_offsets(shape, "omni") == (0.0,)
    plus, minus = antenna_offsets(shape, "directional")
    assert math.degrees(plus) == pytest.approx(psi_deg, abs=1e-9)
    assert math.degrees(minus) == pytest.approx(-psi_deg, abs=1e-9)


@pytest.mark.parametrize("shape", SHAPES)
def test_inward_antenna_points_at_centroid(shape):
    p = Patrol(shape, (3.0, -2.0), 0.37, 4.0)
    _, right = antenna_offsets(shape, "directional")
    w, h = p.waypoints, p.headings
    to_centroid = np.arctan2(p.centroid[1] - w[:, 1], p.centroid[0] - w[:, 0])
    diff = np.angle(np.exp(1j * (h + right - to_centroid)))
    np.testing.assert_allclose(diff, 0.0, atol=1e-12)


def test_rotation_zero_puts_edge_zero_on_top_running_east():
    p = Patrol("sq", (0.0, 0.0), 0.0, 2.0)
    np.testing.assert_allclose(p.waypoints, [[-1, 1], [1, 1], [1, -1], [-1, -1]], atol=1e-12)
    np.testing.assert_allclose(p.headings[0], 0.0, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    shape=st.sampled_from(SHAPES),
    cx=st.floats(-1e4, 1e4), cy=st.floats(-1e4, 1e4),
    rot=st.floats(-20.0, 20.0), s=st.floats(1e-3, 1e3),
)
def test_waypoints_clockwise_with_equal_edges(shape, cx, cy, rot, s):
    p = Patrol(shape, (cx, cy), rot, s)
    w = p.waypoints
    edges = np.linalg.norm(np.roll(w, -1, axis=0) - w, axis=1)
    np.testing.assert_allclose(edges, s, rtol=1e-9, atol=1e-9)
    # Shoelace: negative signed area means clockwise.
    x, y = w[:, 0] - cx, w[:, 1] - cy
    signed = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert signed < 0
    np.testing.assert_allclose(w.mean(axis=0), [cx, cy], atol=1e-9 * max(1.0, abs(cx), abs(cy), s))
    # Each turn at a vertex is clockwise by the exterior angle.
    h = p.headings
    turn = np.angle(np.exp(1j * (np.roll(h, -1) - h)))
    np.testing.assert_allclose(turn, -2 * np.pi / p.n, atol=1e-9)


def test_vectorised_vertices_equal_scalar():
    rng = np.random.default_rng(3)
    c = rng.uniform(-10, 10, (5, 2))
    rot = rng.uniform(0, 2, 5)
    s = rng.uniform(1, 5, 5)
    many = patrol_vertices(6, c, rot, s)
    for k in range(5):
        np.testing.assert_allclose(many[k], Patrol("hex", tuple(c[k]), rot[k], s[k]).waypoints,
                                   atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, field",
    [({"shape": "pent"}, "shape"), ({"edge_length": 0.0}, "edge_length"),
     ({"edge_length": -1.0}, "edge_length"), ({"rotation": float("nan")}, "rotation"),
     ({"centroid": (0.0, float("inf"))}, "centroid"), ({"centroid": "ab"}, "centroid")],
)
def test_bad_patrol_parameters(kwargs, field):
    args = {"shape": "tri", "centroid": (0.0, 0.0), "rotation": 0.0, "edge_length": 1.0, **kwargs}
    with pytest.raises(ShapeError) as info:
        Patrol(**args)
    assert isinstance(info.value, ValueError)
    assert "\n" not in str(info.value)
    assert field in str(info.value)


@pytest.mark.parametrize(
    "call",
    [lambda: sensing_range(freq_hz=0.0), lambda: sensing_range(pt_dbm=float("nan")),
     lambda: Sensing("omni", -1.0), lambda: Sensing("laser", 5.0),
     lambda: edge_length_bounds("sq", "omni", 0.0), lambda: Sensing("omni", 5.0, theta_min=0.0)],
)
def test_bad_sensing_parameters(call):
    with pytest.raises(SensingError) as info:
        call()
    assert "expected" in str(info.value) and "\n" not in str(info.value)
