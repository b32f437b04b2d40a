"""A small, fast version of benchmarks/bench_localize.py: robust against paper estimator.

Two of the protocol plans (mixed tri,tri,sq,hex; omni and directional), 40 seeded trials each
drawn as docs/protocol.md says, one lap, σ = 0.5 dB.  Checks the ratios asked of it: the robust
estimator's mean error at most 1/3 (omni) or 1/2 (directional) of the paper's, with a
success rate no more than 2 points lower.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from geometry.planfile import load_plan
from localize import RobustSolver, RssLog, localize
from studies.sim.simulate import SimOptions, simulate_log
from studies.trials import draw_protocol_emitters

ROOT = Path(__file__).resolve().parents[1]

TRIALS = 40


@pytest.mark.slow
@pytest.mark.parametrize("mode, ratio", [("omni", 1 / 3), ("directional", 1 / 2)])
def test_robust_beats_paper_on_protocol_trials(mode, ratio):
    plan = load_plan(ROOT / "benchmarks" / "plans" / f"{mode}_tri_tri_sq_hex.yaml")
    emitters = draw_protocol_emitters(plan.world, TRIALS, np.random.default_rng([7, 1]))
    solver = RobustSolver()
    errors = {"paper": [], "robust": []}
    for j, em in enumerate(emitters):
        log = RssLog.from_columns(simulate_log(plan, em, SimOptions(),
                                               rng=np.random.default_rng([7, 1, j])))
        for name in errors:
            e = localize(log, plan=plan, estimator=name, solver=solver).estimate
            errors[name].append(np.hypot(e.x - em.x, e.y - em.y) if e.success else np.nan)
    paper, robust = (np.array(errors[k]) for k in ("paper", "robust"))
    ok_p, ok_r = ~np.isnan(paper), ~np.isnan(robust)
    assert ok_r.mean() >= ok_p.mean() - 0.02
    assert np.mean(robust[ok_r]) <= ratio * np.mean(paper[ok_p])
