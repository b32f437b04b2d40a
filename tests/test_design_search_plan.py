"""design(): the DE-only plan of a refined run, and the refinement budget knobs."""

from __future__ import annotations

from dataclasses import replace

import pytest

from geometry import Sensing, load_map
from geometry.errors import InputError
from geometry.maps import PAPER_MAP
from planner.design import DesignOptions, design
from planner.plan import dump_plan

WORLD = load_map(PAPER_MAP)
SHAPES = ("tri", "sq")
WEIGHTS = (2.0, 1.0, 1.0, 0.25)
COMMON = dict(seed=2, maxiter=4, popsize=16)


def test_search_plan_is_what_refine_none_gives():
    sensing = Sensing.default("omni")
    both = design(WORLD, SHAPES, sensing, WEIGHTS,
                  options=DesignOptions(**COMMON, refine="casadi", refine_points=200,
                                        refine_maxiter=5))
    alone = design(WORLD, SHAPES, sensing, WEIGHTS, options=DesignOptions(**COMMON,
                                                                          refine="none"))
    # The same DE run: the DE-only plan of the refined run is the refine="none" plan, byte
    # for byte, so a study needs one DE run for both planners.
    assert dump_plan(both.search_plan) == dump_plan(alone.plan)
    assert both.search_plan.search["method"] == "de"
    assert both.search_plan.search["refine_status"] == "not run"
    assert both.plan.search["method"] == "de+casadi"
    assert both.plan.search["refine_points"] == 200 and both.plan.search["refine_maxiter"] == 5
    assert abs(both.search_plan.metrics.f - both.f_search) <= 1e-12
    assert both.plan.metrics.f <= both.search_plan.metrics.f + 1e-12
    assert alone.search_plan is alone.plan


@pytest.mark.parametrize("field,value", [("refine_points", 0), ("refine_points", 1.5),
                                         ("refine_maxiter", -1), ("refine_maxiter", True)])
def test_bad_refinement_budget(field, value):
    with pytest.raises(InputError, match=field):
        DesignOptions(**{field: value})


def test_options_errors_name_the_class_and_keyword():
    with pytest.raises(InputError) as info:
        DesignOptions(refine="x")
    assert (info.value.source, info.value.field) == ("DesignOptions", "refine")
    assert str(info.value) == "DesignOptions: refine: expected none or casadi or exact, found 'x'"


def test_summary_reads_as_what_happened():
    sensing = Sensing.default("omni")
    both = design(WORLD, SHAPES, sensing, WEIGHTS,
                  options=DesignOptions(**COMMON, refine="casadi", refine_points=200,
                                        refine_maxiter=5))
    text = both.summary()
    # The solvers' own status words stay in plan.yaml, not in the summary.
    assert both.plan.search["stop"] == "Maximum number of iterations has been exceeded."
    assert "Maximum" not in text and "Exceeded" not in text
    search_line, refine_line = text.splitlines()
    assert search_line.startswith("search: DE ran its 4 generations (")
    if both.refine_improved:
        assert refine_line == (f"refinement: improved f from {both.f_search:.6f} "
                               f"to {both.f_final:.6f}")
    else:
        assert refine_line == "refinement: no better plan found, search result kept"
    alone = design(WORLD, SHAPES, sensing, WEIGHTS, options=DesignOptions(**COMMON,
                                                                          refine="none"))
    assert len(alone.summary().splitlines()) == 1



@pytest.mark.slow
def test_directional_plan_is_byte_identical_whatever_workers_and_times_its_search():
    sensing = Sensing.default("directional")
    plans = [design(WORLD, ("sq",), sensing, WEIGHTS,
                    options=DesignOptions(seed=3, maxiter=1, popsize=8, refine="none",
                                          workers=workers, record_seconds=workers == 2))
             for workers in (1, 2)]
    assert "seconds" not in plans[0].plan.search          # studies' plans stay reproducible
    record = plans[1].plan.search
    assert list(record)[5:8] == ["candidates", "seconds", "stop"]
    assert record["seconds"] == round(plans[1].search.seconds, 3) > 0.0
    untimed = replace(plans[1].plan, search={k: v for k, v in record.items() if k != "seconds"})
    assert dump_plan(plans[0].plan) == dump_plan(untimed)
