"""planner.refine.constraints: the signed distance of M and the route samples."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from objectives import PatrolObjective
from planner.refine.constraints import ClearanceConstraints, _route_samples, _signed_distance

ROOM = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]],
                         [[[13, 8], [17, 8], [17, 12], [13, 12]]])
OBJECTIVE = PatrolObjective(ROOM, ("tri", "sq"), Sensing.default("omni"), (1.0,) * 4)


@pytest.mark.parametrize("point, distance", [((5.0, 5.0), 5.0), ((15.0, 10.0), -2.0),
                                             ((-1.0, 5.0), -1.0), ((10.0, 10.0), 3.0)])
def test_signed_distance_is_positive_inside(point, distance):
    sdf = _signed_distance(ROOM)
    assert float(sdf(list(point))) == pytest.approx(distance, abs=0.05)


def test_route_samples_cover_every_edge():
    # Vertex plus ceil(s_hi / 1 m) interior points per edge, at least 5.
    q_fn, n_q = _route_samples(ca.SX.sym("x", OBJECTIVE.dimension), OBJECTIVE)
    per_edge = [max(5, int(np.ceil(OBJECTIVE.bounds[4 * r + 3][1]))) + 1 for r in range(2)]
    assert n_q == 3 * per_edge[0] + 4 * per_edge[1]
    x = OBJECTIVE.encode([Patrol("tri", (6.0, 10.0), 0.3, 7.0),
                          Patrol("sq", (23.0, 10.0), 0.2, 9.0)])
    q = np.asarray(q_fn(x))
    tri = OBJECTIVE.decode(x)[0].waypoints
    assert np.allclose(q[:, 0], tri[0], rtol=0, atol=1e-12)
    assert np.allclose(q[:, per_edge[0]], tri[1], rtol=0, atol=1e-12)


def test_bounds_add_the_margin_to_the_clearance():
    xs = ca.SX.sym("x", OBJECTIVE.dimension)
    con = ClearanceConstraints(OBJECTIVE, xs, ca.MX.sym("x", OBJECTIVE.dimension), 0.5)
    assert con.g.shape[0] == len(con.lbg)
    assert np.all(con.lbg == pytest.approx(0.52, abs=1e-12))
