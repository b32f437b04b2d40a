"""Tests of localize.directional_edge: the Friis + sinc² fit of the main lobe along an edge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import paper_lines, robust_lines

from _profiles import EDGE_TOL_M, along, angle_diff, edge_log


@pytest.mark.parametrize("psi_deg,rho", [(60.0, 6.0), (45.0, 4.0), (-30.0, 3.0)])
def test_directional_edge_noise_free_both_at_the_boresight_crossing(psi_deg, rho) -> None:
    psi, crossing = math.radians(psi_deg), 4.23
    emitter = (crossing + rho * math.cos(psi), rho * math.sin(psi))
    log, runs = edge_log((0, 0), (10, 0), emitter, offset=psi)
    (paper,) = paper_lines(log, runs)
    (robust,) = robust_lines(log, runs)
    for line in (paper, robust):
        assert abs(along(line) - crossing) <= EDGE_TOL_M
        assert angle_diff(line.direction, psi) <= 1e-12
    # The full Friis + sinc² model removes the raw maximum's pull towards the foot.
    assert abs(along(robust) - crossing) <= 1e-6


def test_directional_edge_noise_robust_beats_raw_maximum() -> None:
    rng = np.random.default_rng(7)
    psi, crossing, rho = math.radians(45.0), 5.03, 12.0
    emitter = (crossing + rho * math.cos(psi), rho * math.sin(psi))
    raw, fit = [], []
    for _ in range(40):
        log, runs = edge_log((0, 0), (10, 0), emitter, offset=psi, noise=0.5, rng=rng)
        raw.append(abs(along(paper_lines(log, runs)[0]) - crossing))
        fit.append(abs(along(robust_lines(log, runs)[0]) - crossing))
    assert float(np.mean(fit)) <= float(np.mean(raw)) / 3.0
    assert float(np.mean(fit)) <= 0.05
