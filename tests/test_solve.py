"""End to end through localize.solve: simulated logs (studies.sim.simulate, with the runs cut from
the known traversal rather than by the segmenter) to both estimates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from geometry.planfile import PlanFile
from localize import RssLog, Run, paper_lines, robust_lines
from localize.solve import RobustSolver, paper_estimate
from studies.sim.simulate import Emitter, SimOptions, simulate_log
from studies.sim.traversal import traverse

from _lines import dist


def _plan(antenna: str, patrols: list[Patrol]) -> PlanFile:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source="e2e")
    psi = {"tri": math.pi / 6, "sq": math.pi / 4, "hex": math.pi / 3}
    offsets = tuple((0.0,) if antenna == "omni" else (psi[p.shape], -psi[p.shape])
                    for p in patrols)
    return PlanFile(world, Sensing.default(antenna), tuple(f"r{i}" for i in range(len(patrols))),
                    tuple(patrols), offsets, "e2e")


def _runs_from_traversal(plan: PlanFile, laps: int) -> list[Run]:
    """The runs of a simulated log, cut from the known traversal (rows: robot, then time,
    then antenna)."""
    runs, base = [], 0
    omni = plan.sensing.antenna == "omni"
    for rid, patrol, offsets in zip(plan.robot_ids, plan.patrols, plan.antenna_offsets):
        poses = traverse(patrol)
        n, na, bounds = len(poses), len(offsets), poses.bounds
        w, h = patrol.waypoints, patrol.headings
        nan2 = (math.nan, math.nan)
        for lap in range(laps):
            for s in range(poses.n_segments):
                kind, el = str(poses.kind[bounds[s]]), int(poses.element[bounds[s]])
                for a in range(na):
                    rows = base + (lap * n + np.arange(bounds[s], bounds[s + 1])) * na + a
                    edge = kind == "edge"
                    runs.append(Run(rid, kind, "omni" if omni else f"a{a}", offsets[a], rows,
                                     s * na + a, tuple(w[el]) if edge else nan2,
                                     tuple(w[(el + 1) % len(w)]) if edge else nan2,
                                     float(h[el]) if edge else math.nan,
                                     nan2 if edge else tuple(w[el])))
        base += laps * n * na
    return runs


@pytest.mark.parametrize("antenna", ["omni", "directional"])
def test_end_to_end_simulated_logs(antenna: str) -> None:
    plan = _plan(antenna, [Patrol("sq", (10, 10), 0.3, 6.0), Patrol("tri", (16, 14), 0.1, 7.0)])
    emitter = Emitter(12.3, 12.1)
    solver = RobustSolver()
    runs = _runs_from_traversal(plan, 1)
    err_paper, err_robust = [], []
    for seed in range(8):
        d = simulate_log(plan, emitter, SimOptions(), rng=seed)
        log = RssLog.from_columns(d)
        paper = paper_estimate(paper_lines(log, runs), plan.world)
        robust = solver.solve(robust_lines(log, runs), plan.world)
        assert paper.success and robust.success
        err_paper.append(dist(paper, (emitter.x, emitter.y)))
        err_robust.append(dist(robust, (emitter.x, emitter.y)))
    print(f"{antenna}: mean error paper {np.mean(err_paper):.3f} m, "
          f"robust {np.mean(err_robust):.3f} m")
    assert float(np.mean(err_robust)) <= 0.2
    assert float(np.mean(err_robust)) < float(np.mean(err_paper))
