"""Differential-evolution search: determinism, stopping rules, design with and without refinement."""

from __future__ import annotations

import numpy as np
import pytest

from geometry import InputError, Sensing, map_from_polygons
from objectives import PatrolObjective
from planner.design import DesignOptions, design, fits_map
from planner.search import search_de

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
                                          ({"workers": 0}, "workers")])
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
