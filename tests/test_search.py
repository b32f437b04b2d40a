"""Differential-evolution search: determinism, stopping rules, design with and without refinement."""

from __future__ import annotations

import numpy as np
import pytest

from geometry import InputError, Sensing, map_from_polygons
from objectives import PatrolObjective
from planner.design import DesignOptions, design, fits_map
from objectives.metrics import route_penalty
from planner.search import feasible_population, search_de

WORLD = map_from_polygons([[0, 0], [30, 0], [30, 20], [0, 20]], [[[14, 8], [16, 8], [16, 12], [14, 12]]])
OMNI = Sensing.default("omni")


def objective(shapes=("tri", "sq")) -> PatrolObjective:
    return PatrolObjective(WORLD, shapes, OMNI, (1.0, 1.0, 1.0, 1.0))


def test_same_seed_same_result_and_other_seed_differs():
    a = search_de(objective(), seed=3, maxiter=4, popsize=16)
    b = search_de(objective(), seed=3, maxiter=4, popsize=16)
    c = search_de(objective(), seed=4, maxiter=4, popsize=16)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.fun == b.fun
    assert not np.array_equal(a.x, c.x)
    assert a.nfev == 16 * 5  # initial population plus 4 generations


@pytest.mark.slow
def test_parallel_workers_give_the_same_search():
    a = search_de(objective(), seed=5, maxiter=3, popsize=16, workers=1)
    b = search_de(objective(), seed=5, maxiter=3, popsize=16, workers=2)
    np.testing.assert_array_equal(a.x, b.x)


def test_best_value_never_gets_worse_and_callback_can_stop():
    seen = []

    def cb(p):
        seen.append(p.best_f)
        return p.nit >= 3

    r = search_de(objective(), seed=1, maxiter=50, popsize=16, callback=cb)
    assert len(seen) == 3 and r.nit <= 3
    assert all(b <= a + 1e-12 for a, b in zip(seen, seen[1:]))
    assert not r.success and "caller" in r.message


def test_stagnation_stops_early():
    r = search_de(objective(("sq",)), seed=2, maxiter=400, popsize=8, stall_generations=3,
                  stall_tol=10.0)
    assert r.nit <= 4 and "no improvement" in r.message


@pytest.mark.parametrize("kwargs, name", [({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
                                          ({"maxiter": 0}, "maxiter"),
                                          ({"popsize": 2}, "popsize"),
                                          ({"workers": 0}, "workers"),
                                          ({"init": "random"}, "init")])
def test_bad_search_knobs(kwargs, name):
    with pytest.raises(InputError, match=name):
        search_de(objective(), **kwargs)


def test_design_returns_plan_with_exact_metrics():
    res = design(WORLD, ("tri", "sq"), OMNI, (1, 1, 1, 1),
                 options=DesignOptions(seed=1, maxiter=3, popsize=16, refine="none"))
    obj = objective()
    assert res.plan.metrics.f == pytest.approx(obj(obj.encode([r.patrol for r in res.plan.robots])),
                                               abs=1e-9)
    assert res.plan.search["method"] == "de" and res.refine_status == "not run"


def test_fits_map():
    ok, need = fits_map("hex", WORLD, OMNI, 0.5)
    assert ok and need == pytest.approx(1.5, abs=1e-12)
    tiny = map_from_polygons([[0, 0], [1.2, 0], [1.2, 1.2], [0, 1.2]])
    assert not fits_map("hex", tiny, OMNI, 0.5)[0]


@pytest.mark.parametrize("shapes", [("tri", "tri"), ("hex", "sq", "tri")])
def test_feasible_population_routes_lie_in_the_map(shapes):
    """Every member's routes, grown by the clearance, lie in the free map (η = 0), within
    the box bounds; the same generator seed gives the same population."""
    obj = PatrolObjective(WORLD, shapes, Sensing.default("directional"), (1, 1, 1, 1))
    pop = feasible_population(obj, 40, np.random.default_rng(3))
    bounds = np.asarray(obj.bounds)
    assert pop.shape == (40, obj.dimension)
    assert np.all(pop >= bounds[:, 0]) and np.all(pop <= bounds[:, 1])
    assert all(route_penalty(obj.decode(x), WORLD.free, obj.clearance) == 0.0 for x in pop)
    again = feasible_population(obj, 40, np.random.default_rng(3))
    assert np.array_equal(pop, again)
    # The box start it replaces has routes outside the map for some members.
    box = bounds[:, 0] + np.random.default_rng(3).random((40, obj.dimension)) * np.ptp(bounds, 1)
    assert any(route_penalty(obj.decode(x), WORLD.free, obj.clearance) > 0 for x in box)


def test_feasible_start_search_is_deterministic_and_recorded():
    d = Sensing.default("directional")
    opts = DesignOptions(seed=2, maxiter=1, popsize=8, refine="none")
    a = design(WORLD, ("sq",), d, (1, 1, 1, 1), options=opts)
    b = design(WORLD, ("sq",), d, (1, 1, 1, 1), options=opts)
    assert np.array_equal(a.search.x, b.search.x)
    assert a.plan.search["init"] == "feasible" and a.plan.metrics.eta == 0.0
    o = design(WORLD, ("sq",), OMNI, (1, 1, 1, 1), options=opts)
    assert o.plan.search["init"] == "latinhypercube"


def test_reason_says_what_happened():
    # plan.yaml keeps scipy's words (message); the reason says them for people.
    ran = search_de(objective(("sq",)), seed=2, maxiter=3, popsize=8)
    assert ran.message == "Maximum number of iterations has been exceeded."
    assert ran.reason == "DE ran its 3 generations"
    stalled = search_de(objective(("sq",)), seed=2, maxiter=400, popsize=8,
                        stall_generations=3, stall_tol=10.0)
    assert stalled.reason == "stopped early, best value stalled for 3 generations"
    stopped = search_de(objective(("sq",)), seed=2, maxiter=50, popsize=8,
                        callback=lambda p: True)
    assert stopped.reason == "stopped by the caller"


def test_bad_search_knobs_name_search_de_and_the_keyword():
    with pytest.raises(InputError) as info:
        search_de(objective(), popsize=2)
    assert (info.value.source, info.value.field) == ("search_de", "popsize")
    assert str(info.value) == "search_de: popsize: expected an integer >= 5, found 2"
