"""Schedules of phases: the partition, plan_schedule, plan.yaml version 2 and its readers."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import InputError, Sensing, map_from_polygons
from geometry.planfile import load_plan
from planner.design import DEFAULT_WEIGHTS, DesignOptions
from planner.partition import voronoi_cells
from planner.schedule import (
    ScheduleOptions,
    dump_schedule,
    order_phases,
    plan_schedule,
    schedule_tau,
)

TINY = DesignOptions(seed=3, maxiter=3, popsize=8, refine="none")
OMNI = Sensing.default("omni")


@pytest.fixture(scope="module")
def hall():
    """A 40 m x 12 m hall with one pillar: too long for one placement of two robots."""
    return map_from_polygons([[0, 0], [40, 0], [40, 12], [0, 12]],
                             [[[19, 5], [21, 5], [21, 7], [19, 7]]], source="hall")


@pytest.fixture(scope="module", params=["voronoi", "residual"])
def two_phases(request, hall):
    return plan_schedule(hall, ["tri", "sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                         schedule=ScheduleOptions(phases=2, method=request.param, laps=2))


@settings(max_examples=8, deadline=None)
@given(n=st.integers(1, 6), seed=st.integers(0, 50))
def test_voronoi_cells_partition_the_free_space(hall, n, seed):
    part = voronoi_cells(hall, n, seed=seed, samples=800)
    assert len(part.cells) == n
    total = sum(c.area for c in part.cells)
    assert total == pytest.approx(hall.area, rel=1e-9)
    union = shapely.union_all(list(part.cells))
    assert union.symmetric_difference(hall.free).area < 1e-6 * hall.area
    for cell in part.cells:
        assert hall.free.buffer(1e-9).covers(cell)


def test_voronoi_cells_are_deterministic(hall):
    a, b = voronoi_cells(hall, 4, seed=2), voronoi_cells(hall, 4, seed=2)
    assert np.allclose(a.centres, b.centres, atol=0.0)


@pytest.mark.parametrize("kwargs, field", [
    ({"phases": 0}, "phases"), ({"phases": 1.5}, "phases"), ({"target_tau": 0.0}, "target_tau"),
    ({"target_tau": 1.5}, "target_tau"), ({"max_phases": 0}, "max_phases"),
    ({"laps": 0}, "laps"), ({"speed": 0.0}, "speed"), ({"method": "grid"}, "method"),
])
def test_schedule_options_refuse_bad_values(kwargs, field):
    with pytest.raises(InputError) as info:
        ScheduleOptions(**kwargs)
    assert info.value.source == "ScheduleOptions" and info.value.field == field


def test_two_phases_and_their_transits(two_phases):
    s = two_phases
    assert len(s.phases) == 2 and len(s.transits) == 2
    for plan in s.phases:
        assert [r.id for r in plan.robots] == ["robot0", "robot1"]
        assert [r.patrol.shape for r in plan.robots] == ["tri", "sq"]
        assert plan.world.area == pytest.approx(s.world.area, abs=1e-9)
    for t in s.transits:
        k = int(t.robot[-1])
        assert np.allclose(t.waypoints[0], s.phases[t.from_phase].robots[k].waypoints[0],
                           atol=1e-12)
        assert np.allclose(t.waypoints[-1], s.phases[t.to_phase].robots[k].waypoints[0],
                           atol=1e-12)
    taus = [p.metrics.tau for p in s.phases]
    assert max(taus) - 1e-9 <= s.tau <= min(1.0, sum(taus)) + 1e-9
    assert s.tau == pytest.approx(schedule_tau(s.phases), abs=1e-12)
    assert s.duration_s > 0


def test_same_seed_gives_a_byte_identical_plan_yaml(hall, two_phases):
    again = plan_schedule(hall, ["tri", "sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                          schedule=ScheduleOptions(phases=2, method=two_phases.method, laps=2))
    assert dump_schedule(again) == dump_schedule(two_phases)


def test_version_2_reads_back_with_every_phase_and_transit(two_phases, tmp_path):
    path = tmp_path / "plan.yaml"
    path.write_text(dump_schedule(two_phases))
    read = load_plan(path)
    assert read.version == 2 and len(read.phases) == 2 and len(read.transits) == 2
    for phase, plan in zip(read.phases, two_phases.phases):
        for patrol, robot in zip(phase.patrols, plan.robots):
            assert np.allclose(patrol.waypoints, robot.waypoints, atol=1e-5)
    # The top-level robots are those of phase 0, for readers that know one placement.
    assert read.patrols == read.phases[0].patrols
    for t, back in zip(two_phases.transits, read.transits):
        assert (t.robot, t.from_phase, t.to_phase) == (back.robot, back.from_phase, back.to_phase)
        assert np.allclose(t.waypoints, back.waypoints, atol=1e-5)


def test_version_2_reader_names_a_bad_phase(two_phases, tmp_path):
    import yaml

    data = yaml.safe_load(dump_schedule(two_phases))
    data["phases"][1]["robots"][0]["id"] = "robot9"
    path = tmp_path / "plan.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(InputError) as info:
        load_plan(path)
    assert info.value.field == "phases[1].robots"


def test_auto_stops_at_the_target(hall):
    s = plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                      schedule=ScheduleOptions(method="residual", target_tau=0.01, max_phases=3))
    assert len(s.phases) == 1 and s.reached and s.tau >= 0.01 and s.notes == ()


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 40), st.floats(0.01, 0.99), st.floats(0.05, 0.99),
       st.integers(3, 200))
def test_auto_count_is_the_coverage_model_s_fewest(n, tau, target, most):
    from planner.schedule import _next_count

    m = _next_count(n, tau, ScheduleOptions(phases=None, target_tau=target, max_phases=most))
    assert min(n + 1, most) <= m <= most

    def model(k):
        return 1.0 - (1.0 - tau) ** (k / n)

    if n + 1 < m < most:
        # The model's fewest: m phases reach the target, m - 1 do not.
        assert model(m) >= target - 1e-9 and model(m - 1) < target + 1e-9


def test_auto_splits_the_worst_cells_and_keeps_the_others(hall, monkeypatch):
    import planner.schedule as schedule_module

    # One more phase each step, so that the third count is reached by splitting one cell.
    monkeypatch.setattr(schedule_module, "_next_count",
                        lambda n, tau, s: min(n + 1, s.max_phases))
    opts = ScheduleOptions(method="voronoi", target_tau=1.0, max_phases=3)
    runs = [plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY, schedule=opts)
            for _ in range(2)]
    tried = runs[0].search["tried"]
    assert [t["phases"] for t in tried] == [1, 2, 3] and tried[2].get("split") == 1
    assert "split" not in tried[1]
    two = plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                        schedule=ScheduleOptions(phases=2, method="voronoi"))
    # The cell that was not split keeps the placement of the 2-phase schedule.
    routes = {tuple(np.round(p.robots[0].waypoints, 9).ravel()) for p in runs[0].phases}
    kept = [tuple(np.round(p.robots[0].waypoints, 9).ravel()) in routes for p in two.phases]
    assert sum(kept) == 1 and len(runs[0].phases) == 3
    # Same seed, same schedule.
    assert dump_schedule(runs[0]) == dump_schedule(runs[1])


def test_auto_short_of_the_target_keeps_the_best_with_a_note(hall):
    s = plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                      schedule=ScheduleOptions(method="voronoi", target_tau=1.0, max_phases=2))
    assert not s.reached and s.tau < 1.0
    assert "below the target" in s.notes[0]


def test_a_voronoi_phase_that_breaks_the_rules_is_planned_again(hall, monkeypatch):
    import dataclasses

    import planner.schedule as schedule_module

    real = schedule_module._design_phase
    calls: list[int] = []

    def first_one_infeasible(job):
        plan = real(job)
        calls.append(job.options.seed)
        if len(calls) == 1:
            return dataclasses.replace(plan, metrics=dataclasses.replace(plan.metrics, eta=100.0))
        return plan

    monkeypatch.setattr(schedule_module, "_design_phase", first_one_infeasible)
    s = plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                      schedule=ScheduleOptions(phases=2, method="voronoi"))
    # Two cells, then the broken one again on the whole map with a seed of its own.
    assert len(calls) == 3 and len(set(calls)) == 3
    assert len(s.phases) == 2 and all(p.metrics.eta == 0.0 for p in s.phases)


def test_order_phases_takes_the_shortest_path(two_phases):
    p0, p1 = two_phases.phases
    assert order_phases([p0, p1, p0]) in ([0, 2, 1], [1, 0, 2], [2, 0, 1], [1, 2, 0])


def test_a_swarm_that_fits_nowhere_is_refused():
    tiny = map_from_polygons([[0, 0], [1.2, 0], [1.2, 1.2], [0, 1.2]], source="tiny")
    with pytest.raises(InputError) as info:
        plan_schedule(tiny, ["hex"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                      schedule=ScheduleOptions(phases=2))
    assert info.value.field == "shapes"


@pytest.mark.slow
def test_voronoi_cells_on_a_dask_cluster_give_the_local_schedule(hall):
    distributed = pytest.importorskip("distributed")
    opts = ScheduleOptions(phases=2, method="voronoi")
    local = plan_schedule(hall, ["tri", "sq"], OMNI, DEFAULT_WEIGHTS, options=TINY, schedule=opts)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster:
        with distributed.Client(cluster) as client:
            remote = plan_schedule(hall, ["tri", "sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                                   schedule=opts, scheduler=client)
    assert dump_schedule(remote) == dump_schedule(local)


@pytest.mark.slow
def test_an_unreachable_dask_scheduler_is_named():
    hall = map_from_polygons([[0, 0], [40, 0], [40, 12], [0, 12]], source="hall")
    with pytest.raises(InputError) as info:
        plan_schedule(hall, ["sq"], OMNI, DEFAULT_WEIGHTS, options=TINY,
                      schedule=ScheduleOptions(phases=2, method="voronoi"),
                      scheduler="tcp://127.0.0.1:1")
    assert info.value.field == "address" and "127.0.0.1:1" in str(info.value)


def test_a_version_2_plan_is_simulated_phase_by_phase(two_phases, tmp_path, capsys):
    import json
    import math

    from localize.cli import main as localize_main
    from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log

    path = tmp_path / "plan.yaml"
    path.write_text(dump_schedule(two_phases))
    plan = load_plan(path)
    centre = np.mean([p.centroid for p in plan.phases[1].patrols], axis=0)
    log = simulate_log(plan, Emitter(*centre), SimOptions(laps=2), rng=0)
    for k, rid in enumerate(plan.robot_ids):
        rows = log["robot"] == rid
        assert np.all(np.diff(log["t"][rows]) > 0)
        xy = np.stack([log["x_true"][rows], log["y_true"][rows]], axis=-1)
        # Every vertex of its route in each phase, and every corner of its transit.
        (move,) = [t for t in plan.transits if t.robot == rid]
        for point in [*plan.phases[0].patrols[k].waypoints, *plan.phases[1].patrols[k].waypoints,
                      *move.waypoints]:
            assert np.min(np.hypot(*(xy - point).T)) < 1e-9
        # Phase 0 first (two laps), then the transit, then phase 1: the drive ends where
        # phase 1's route starts, facing its first edge.
        assert np.allclose(xy[0], plan.phases[0].patrols[k].waypoints[0], atol=1e-12)
        assert np.allclose(xy[-1], plan.phases[1].patrols[k].waypoints[0], atol=1e-12)
        assert log["yaw_true"][rows][-1] == pytest.approx(
            plan.phases[1].patrols[k].headings[0], abs=1e-9)
    # The whole mission's log goes through the localizer with its plan.
    write_log(log, tmp_path / "log.csv")
    assert localize_main([str(tmp_path / "log.csv"), "--plan", str(path), "--no-region",
                          "--json"]) == 0
    got = json.loads(capsys.readouterr().out.splitlines()[-1])
    # An emitter amid phase 1's routes: the transits' lines do not spoil its fix.
    assert got["success"] and math.hypot(got["x"] - centre[0], got["y"] - centre[1]) < 0.5
