"""refine_exact: IPOPT on the exact omni f, never worse, deterministic, improving what is
clearly improvable, and the same plan whatever design's workers."""

from __future__ import annotations

import numpy as np
import pytest

from geometry import InputError, Patrol, Sensing, map_from_polygons
from geometry.sensing import edge_length_bounds
from objectives import PatrolObjective
from planner.design import DesignOptions, design
from planner.plan import dump_plan
from planner.refine import refine_exact
from planner.refine.exact import distinct_elites

OMNI = Sensing.default("omni")
ROOM = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]],
                         [[[13, 8], [17, 8], [17, 12], [13, 12]]])
ROOM_OBJECTIVE = PatrolObjective(ROOM, ("tri", "sq"), OMNI, (1.0, 1.0, 1.0, 1.0),
                                 separation=1.0)
# A feasible but poor design: both patrols far smaller than they may be.
SMALL = ROOM_OBJECTIVE.encode([Patrol("tri", (6.0, 10.0), 0.3, 3.0),
                               Patrol("sq", (23.0, 10.0), 0.2, 3.0)])
FAST = {"max_iter": 8, "rounds": 1, "polish_fev": 150}


def test_improves_an_undersized_design_and_keeps_it_feasible():
    assert ROOM_OBJECTIVE.metrics(SMALL).eta == pytest.approx(0.0, abs=1e-12)
    res = refine_exact(ROOM_OBJECTIVE, SMALL, **FAST)
    assert res.improved
    assert res.fun < res.fun_start - 0.05          # a real gain, not rounding
    m = ROOM_OBJECTIVE.metrics(res.x)
    assert m.f == pytest.approx(res.fun, abs=1e-9)
    assert m.eta == pytest.approx(0.0, abs=0.0)     # feasible: clearance and separation
    lo, hi = np.array(ROOM_OBJECTIVE.bounds).T
    assert np.all(res.x >= lo - 1e-12) and np.all(res.x <= hi + 1e-12)


def test_a_start_it_cannot_improve_comes_back_unchanged():
    # One square of the longest allowed edge, far from every wall: f does not change
    # with its position or rotation, and its edge cannot grow.
    big = map_from_polygons([[-60, -60], [60, -60], [60, 60], [-60, 60]])
    objective = PatrolObjective(big, ("sq",), OMNI, (2.0, 1.0, 1.0, 0.25))
    hi = edge_length_bounds("sq", "omni", OMNI.range_m)[1]
    x0 = np.array([0.0, 0.0, 0.3, hi])
    res = refine_exact(objective, x0, **FAST)
    assert not res.improved
    assert np.array_equal(res.x, x0)
    assert res.fun == res.fun_start == pytest.approx(objective(x0), abs=0.0)


def test_deterministic_with_a_population_and_silent(capfd):
    rng = np.random.default_rng(5)
    pop = np.array([SMALL + rng.normal(0.0, 0.3, SMALL.shape) for _ in range(6)])
    runs = [refine_exact(ROOM_OBJECTIVE, SMALL, population=pop, elites=2, **FAST)
            for _ in range(2)]
    assert np.array_equal(runs[0].x, runs[1].x)
    assert runs[0].fun == runs[1].fun and runs[0].nfev == runs[1].nfev
    assert runs[0].fun <= runs[0].fun_start
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_distinct_elites_skip_near_copies_and_infeasible_members():
    lo, hi = np.array(ROOM_OBJECTIVE.bounds).T
    far = ROOM_OBJECTIVE.encode([Patrol("tri", (6.0, 5.0), 0.1, 3.0),
                                 Patrol("sq", (24.0, 14.0), 0.4, 3.0)])
    outside = far.copy()
    outside[0] = 0.2                                  # the triangle leaves the map
    pop = np.array([SMALL + 1e-6, outside, far])
    chosen = distinct_elites(ROOM_OBJECTIVE, SMALL, pop, None, 3)
    assert len(chosen) == 2
    assert np.array_equal(chosen[0], SMALL) and np.array_equal(chosen[1], far)
    assert len(distinct_elites(ROOM_OBJECTIVE, SMALL, None, None, 3)) == 1


@pytest.mark.parametrize("kwargs", [{"elites": 0}, {"max_iter": -1}, {"rounds": 0},
                                    {"radius": 0.0}, {"time_limit": -1.0}, {"step": 0.5},
                                    {"polish_fev": -1}])
def test_bad_options_are_input_errors(kwargs):
    with pytest.raises(InputError, match="refine_exact"):
        refine_exact(ROOM_OBJECTIVE, SMALL, **kwargs)


def test_directional_and_bad_x0_are_input_errors():
    directional = PatrolObjective(ROOM, ("sq",), Sensing.default("directional"),
                                  (1.0, 1.0, 1.0, 1.0))
    with pytest.raises(InputError, match="omni"):
        refine_exact(directional, np.array([20.0, 10.0, 0.0, 3.0]))
    with pytest.raises(InputError, match="x0"):
        refine_exact(ROOM_OBJECTIVE, SMALL[:3])
    with pytest.raises(InputError, match="refine"):
        design(ROOM, ("sq",), Sensing.default("directional"), (1.0, 1.0, 1.0, 1.0),
               options=DesignOptions(maxiter=1, popsize=8, refine="exact"))


@pytest.mark.slow
def test_exact_refined_plan_is_byte_identical_whatever_workers():
    plans = [design(ROOM, ("tri", "sq"), OMNI, (1.0, 1.0, 1.0, 1.0),
                    options=DesignOptions(seed=1, maxiter=3, popsize=16, refine="exact",
                                          refine_maxiter=4, refine_elites=1,
                                          refine_polish=100,
                                          workers=workers))
             for workers in (1, 2)]
    assert plans[0].plan.search["method"] == "de+exact"
    assert plans[0].refine_improved                 # from 3 generations there is room
    assert plans[0].f_final < plans[0].f_search
    assert dump_plan(plans[0].plan) == dump_plan(plans[1].plan)
