"""Local refinement with casadi + IPOPT: never worse, improves what is clearly improvable,
keeps clearance, deterministic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry import InputError, Patrol, Sensing, map_from_polygons
from objectives import PatrolObjective, route_penalty
from planner.refine import RefineResult, refine_casadi

OMNI = Sensing.default("omni")
DIRECTIONAL = Sensing.default("directional")
ROOM = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]],
                         [[[13, 8], [17, 8], [17, 12], [13, 12]]])
BIG = map_from_polygons([[-20, -20], [20, -20], [20, 20], [-20, 20]])
FAST = {"n_points": 300, "max_iter": 15}


def _random_x0(objective: PatrolObjective, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = np.array(objective.bounds).T
    return rng.uniform(lo, hi)


def _check_never_worse(objective: PatrolObjective, x0: np.ndarray, res: RefineResult) -> None:
    assert res.fun_start == pytest.approx(objective(x0), abs=1e-9)
    assert res.fun <= res.fun_start + 1e-12
    assert res.fun == pytest.approx(objective(res.x), abs=1e-9)
    assert res.improved == (res.fun < res.fun_start)
    if not res.improved:
        assert np.array_equal(res.x, x0)
    assert res.nit >= 0
    lo, hi = np.array(objective.bounds).T
    if res.improved:  # a refined vector comes back inside the search box, rotation folded
        assert np.all(res.x >= lo - 1e-12) and np.all(res.x <= hi + 1e-12)
    assert isinstance(res.status, str) and res.status
    assert math.isfinite(res.fun_surrogate_start) and math.isfinite(res.fun_surrogate_end)


ROOM_OBJECTIVE = PatrolObjective(ROOM, ("tri", "sq"), OMNI, (1.0, 1.0, 1.0, 1.0))
# A reasonable hand-built design: a triangle left of the pillar, a square right of it.
ROOM_DECENT = ROOM_OBJECTIVE.encode([Patrol("tri", (6.0, 10.0), 0.3, 7.0),
                                     Patrol("sq", (23.0, 10.0), 0.2, 9.0)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_never_worse_from_random_starts(seed):
    x0 = _random_x0(ROOM_OBJECTIVE, seed)
    res = refine_casadi(ROOM_OBJECTIVE, x0, seed=seed, **FAST)
    _check_never_worse(ROOM_OBJECTIVE, x0, res)


def test_never_worse_from_a_decent_start():
    assert ROOM_OBJECTIVE.metrics(ROOM_DECENT).eta == pytest.approx(0.0, abs=1e-12)
    res = refine_casadi(ROOM_OBJECTIVE, ROOM_DECENT, **FAST)
    _check_never_worse(ROOM_OBJECTIVE, ROOM_DECENT, res)


def test_never_worse_directional():
    objective = PatrolObjective(ROOM, ("tri", "sq"), DIRECTIONAL, (1.0, 1.0, 1.0, 1.0))
    x0 = objective.encode([Patrol("tri", (6.0, 10.0), 0.3, 8.0),
                           Patrol("sq", (23.0, 10.0), 0.2, 8.0)])
    res = refine_casadi(objective, x0, n_points=200, max_iter=5)
    _check_never_worse(objective, x0, res)


def test_surrogate_tracks_the_exact_objective_at_the_start():
    # No iterations: the start comes back, and the smooth f̃ at it is close to the exact f
    # (no η here, the start is feasible).
    res = refine_casadi(ROOM_OBJECTIVE, ROOM_DECENT, n_points=1500, max_iter=0)
    _check_never_worse(ROOM_OBJECTIVE, ROOM_DECENT, res)
    assert res.fun_surrogate_start == pytest.approx(res.fun_start, abs=0.03)


@pytest.mark.parametrize("sensing", [OMNI, DIRECTIONAL], ids=["omni", "directional"])
@pytest.mark.parametrize("weights", [(1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0)],
                         ids=["alpha", "gamma"])
def test_sharp_surrogate_matches_the_exact_metric(sensing, weights):
    # With steep sigmoids the soft memberships are nearly 0/1, and α̃ (γ̃) is a quasi-Monte
    # Carlo estimate of the exact α (γ) on 1500 Sobol points.
    objective = PatrolObjective(ROOM, ("tri", "sq"), sensing, weights)
    assert objective.metrics(ROOM_DECENT).eta == pytest.approx(0.0, abs=1e-12)
    res = refine_casadi(objective, ROOM_DECENT, n_points=1500, sharpness=200.0, max_iter=0)
    assert res.fun_surrogate_start == pytest.approx(res.fun_start, abs=0.01)


def test_undersized_square_grows():
    objective = PatrolObjective(BIG, ("sq",), OMNI, (1.0, 0.0, 0.0, 0.0))
    x0 = objective.encode([Patrol("sq", (0.0, 0.0), 0.3, 6.0)])
    res = refine_casadi(objective, x0, n_points=400, max_iter=30)
    _check_never_worse(objective, x0, res)
    assert res.improved
    assert res.x[3] > 6.0 + 2.0                     # the edge grew by more than 2 m
    assert res.fun < res.fun_start - 0.05           # α = s²/1600 gained at least 0.05
    assert res.fun_surrogate_end < res.fun_surrogate_start - 0.05


def test_refined_routes_keep_clearance():
    # A square grows towards the walls of a 16 m room; the clearance stops it.
    room = map_from_polygons([[0, 0], [16, 0], [16, 16], [0, 16]])
    clearance = 1.0
    objective = PatrolObjective(room, ("sq",), OMNI, (1.0, 0.0, 0.0, 0.0), clearance=clearance)
    x0 = objective.encode([Patrol("sq", (8.0, 8.0), 0.1, 6.0)])
    assert route_penalty(objective.decode(x0), room.free, clearance) == pytest.approx(0.0, abs=0)
    res = refine_casadi(objective, x0, n_points=300, max_iter=30)
    _check_never_worse(objective, x0, res)
    assert res.improved
    assert route_penalty(objective.decode(res.x), room.free, clearance) == pytest.approx(0.0, abs=0)
    # With 1 m clearance in a 16 m room no square edge exceeds 14 m (axis-aligned is widest).
    assert res.x[3] <= 14.0 + 1e-6


def test_refined_routes_keep_clearance_around_an_obstacle():
    x0 = ROOM_DECENT
    clearance = ROOM_OBJECTIVE.clearance
    assert route_penalty(ROOM_OBJECTIVE.decode(x0), ROOM.free, clearance) == pytest.approx(0.0,
                                                                                         abs=0)
    res = refine_casadi(ROOM_OBJECTIVE, x0, n_points=300, max_iter=25)
    _check_never_worse(ROOM_OBJECTIVE, x0, res)
    assert route_penalty(ROOM_OBJECTIVE.decode(res.x), ROOM.free, clearance) == pytest.approx(
        0.0, abs=0)


def test_deterministic_and_silent(capfd):
    x0 = _random_x0(ROOM_OBJECTIVE, 7)
    a = refine_casadi(ROOM_OBJECTIVE, x0, seed=3, **FAST)
    b = refine_casadi(ROOM_OBJECTIVE, x0, seed=3, **FAST)
    assert np.array_equal(a.x, b.x)
    assert a.fun == pytest.approx(b.fun, abs=0)
    assert a.fun_surrogate_start == pytest.approx(b.fun_surrogate_start, abs=0)
    assert a.fun_surrogate_end == pytest.approx(b.fun_surrogate_end, abs=0)
    assert (a.nit, a.status, a.improved, a.success, a.message) == \
        (b.nit, b.status, b.improved, b.success, b.message)
    out, err = capfd.readouterr()
    assert out == ""
    assert err == ""


@pytest.mark.parametrize("n_points", [0, -5])
def test_bad_n_points_is_an_input_error(n_points):
    with pytest.raises(InputError, match="n_points"):
        refine_casadi(ROOM_OBJECTIVE, ROOM_DECENT, n_points=n_points)


@pytest.mark.parametrize("kwargs", [{"n_points": 2.5}, {"max_iter": -1}, {"sharpness": 0.0},
                                    {"sharpness": math.nan}, {"clearance": -0.1},
                                    {"seed": -1}])
def test_bad_options_are_input_errors(kwargs):
    with pytest.raises(InputError, match=next(iter(kwargs))):
        refine_casadi(ROOM_OBJECTIVE, ROOM_DECENT, **kwargs)


def test_bad_x0_is_an_input_error():
    with pytest.raises(InputError, match="x0"):
        refine_casadi(ROOM_OBJECTIVE, ROOM_DECENT[:-1])
