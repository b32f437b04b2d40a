"""planner.refine.surrogate: the smooth surrogate's structure and its values."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from geometry import InputError, Patrol, Sensing, map_from_polygons
from objectives import PatrolObjective
from planner.refine.surrogate import SmoothSurrogate, sobol_points

ROOM = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]],
                         [[[13, 8], [17, 8], [17, 12], [13, 12]]])


@pytest.mark.parametrize("antenna, groups, pairs", [("omni", 5, 10), ("directional", 12, 66)])
def test_groups_and_pairs(antenna, groups, pairs):
    # Omni tri + sq: 3 + 2 line directions, every pair of groups counted once (a square's
    # two directions are 90° apart, a triangle's 60°: all independent at θmin = 15°).
    objective = PatrolObjective(ROOM, ("tri", "sq"), Sensing.default(antenna), (1.0,) * 4)
    sur = SmoothSurrogate(objective, 200, None, 0)
    assert (sur.n_groups, sur.n_pairs) == (groups, pairs)
    assert 0 < sur.n_kept <= 200


def test_default_sharpness_follows_the_point_spacing():
    objective = PatrolObjective(ROOM, ("sq",), Sensing.default("omni"), (1.0,) * 4)
    sur = SmoothSurrogate(objective, 600, None, 0)
    assert sur.sharpness == pytest.approx(4.0 / np.sqrt(30 * 20 / 600), rel=1e-12)
    assert SmoothSurrogate(objective, 600, 7.5, 0).sharpness == pytest.approx(7.5, abs=0)


def test_sobol_points_fill_the_box_and_repeat_with_the_seed():
    pts = sobol_points((0.0, -1.0, 4.0, 1.0), 100, 3)
    assert pts.shape == (100, 2)
    assert np.all((pts[:, 0] >= 0) & (pts[:, 0] <= 4) & (pts[:, 1] >= -1) & (pts[:, 1] <= 1))
    assert np.array_equal(pts, sobol_points((0.0, -1.0, 4.0, 1.0), 100, 3))
    assert not np.array_equal(pts, sobol_points((0.0, -1.0, 4.0, 1.0), 100, 4))


def test_alpha_of_a_lone_square_with_steep_sigmoids():
    # w = (1, 0, 0, 0): f̃ = −α̃, a quasi-Monte Carlo estimate of the exact α.
    objective = PatrolObjective(ROOM, ("sq",), Sensing.default("omni"), (1.0, 0.0, 0.0, 0.0))
    x = objective.encode([Patrol("sq", (6.0, 10.0), 0.2, 6.0)])
    sur = SmoothSurrogate(objective, 1500, 200.0, 0)
    f = float(ca.Function("f", [sur.x], [sur.f])(x))
    assert f == pytest.approx(objective(x), abs=0.01)


def test_no_point_inside_the_map_is_an_input_error():
    thin = map_from_polygons([[0, 0], [100, 0], [100, 100], [99, 100], [99, 1], [0, 1]])
    objective = PatrolObjective(thin, ("tri",), Sensing.default("omni"), (1.0,) * 4)
    with pytest.raises(InputError, match="n_points"):
        SmoothSurrogate(objective, 1, None, 0)
