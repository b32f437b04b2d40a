"""The observation polygons against physics: the noise-free simulator at the reference emitter.

For points drawn uniformly in a box holding every observation of a route, "in E_r" must
agree with "the simulator gives >= 2 independent lines" for >= 99 % of the points (omni)
and >= 95 % (directional).  Edge lengths past the paper's bound are included: there the
polygons say the region keeps growing, and the simulator must agree.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from geometry import Patrol, Sensing
from geometry.observations import coverage
from geometry.sensing import REFERENCE_FREQ_HZ, REFERENCE_PT_DBM, antenna_offsets
from studies.sim.lines import count_independent, simulate_lines_batch

from geometries import at_bound

N_POINTS = 3000
TARGET = {"omni": 0.99, "directional": 0.95}
CASES = [(mode, shape, f) for mode in ("omni", "directional") for shape in ("tri", "sq", "hex")
         for f in (0.6, 1.0)] + [("omni", "tri", 2.0), ("omni", "hex", 1.3)]


def agreement(patrol: Patrol, sensing: Sensing, seed: int) -> tuple[float, float]:
    cov = coverage([patrol], sensing)
    box = shapely.union_all(cov.observations.polygons).bounds
    pts = np.random.default_rng(seed).uniform(box[:2], box[2:], (N_POINTS, 2))
    directions, _ = simulate_lines_batch(
        patrol, pts, pt_dbm=REFERENCE_PT_DBM, freq_hz=REFERENCE_FREQ_HZ,
        offsets=antenna_offsets(patrol.shape, sensing.antenna), gain_dbi=sensing.gain_dbi,
        sensitivity_dbm=sensing.threshold_dbm)
    simulated = count_independent(directions, sensing.theta_min)
    predicted = shapely.contains_xy(cov.explicit[0], pts[:, 0], pts[:, 1])
    return float(np.mean(simulated == predicted)), float(np.mean(predicted))


@pytest.mark.parametrize("case", range(len(CASES)))
def test_explicit_region_agrees_with_simulator(case):
    mode, shape, factor = CASES[case]
    sensing = Sensing.default(mode)
    patrol = Patrol(shape, (1.0, -2.0), 0.37, at_bound(shape, sensing, factor))
    agree, share = agreement(patrol, sensing, seed=case)
    # A region that is nearly all or nearly none of the box would agree trivially.
    assert 0.02 < share < 0.6
    assert agree >= TARGET[mode], f"{mode} {shape} x{factor}: {agree:.4f}"


def test_agreement_fails_for_a_wrong_region():
    # The check must be able to fail: a region built with half the range disagrees.
    sensing = Sensing.default("omni")
    patrol = Patrol("tri", (0.0, 0.0), 0.0, at_bound("tri", sensing))
    wrong = Sensing("omni", sensing.range_m / 2)
    cov = coverage([patrol], wrong)
    box = shapely.union_all(coverage([patrol], sensing).observations.polygons).bounds
    pts = np.random.default_rng(1).uniform(box[:2], box[2:], (N_POINTS, 2))
    d, _ = simulate_lines_batch(patrol, pts, pt_dbm=REFERENCE_PT_DBM, freq_hz=REFERENCE_FREQ_HZ,
                                offsets=(0.0,), gain_dbi=0.0)
    agree = np.mean(count_independent(d, sensing.theta_min)
                    == shapely.contains_xy(cov.explicit[0], pts[:, 0], pts[:, 1]))
    assert agree < 0.95
