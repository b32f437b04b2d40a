"""Tests of localize.directional_turn: the sinc² fit of a turn in place."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import paper_lines, robust_lines

from _profiles import angle_diff, turn_log


def test_directional_turn_noise_free() -> None:
    bearing = math.radians(-46.1)  # between two 5° readings
    emitter = (8.0 * math.cos(bearing), 8.0 * math.sin(bearing))
    log, runs = turn_log((1.0, 2.0), 0.0, math.radians(90.0),
                         (1.0 + emitter[0], 2.0 + emitter[1]))
    (paper,) = paper_lines(log, runs)
    (robust,) = robust_lines(log, runs)
    assert paper.point == (1.0, 2.0) and robust.point == (1.0, 2.0)
    assert angle_diff(paper.direction, bearing) <= math.radians(2.5) + 1e-9
    assert angle_diff(robust.direction, bearing) <= 1e-6
    assert robust.sigma_rad > 0
    assert robust.weight == pytest.approx(1.0 / (robust.sigma_m**2 + (10.0 * robust.sigma_rad)**2),
                                          rel=1e-9)


def test_turn_noise_robust_beats_raw_maximum() -> None:
    rng = np.random.default_rng(8)
    bearing = math.radians(-22.5)  # the worst case of the 5° grid
    emitter = (10.0 * math.cos(bearing), 10.0 * math.sin(bearing))
    raw, fit = [], []
    for _ in range(40):
        log, runs = turn_log((0.0, 0.0), 0.0, math.radians(90.0), emitter, noise=0.5, rng=rng)
        raw.append(angle_diff(paper_lines(log, runs)[0].direction, bearing))
        fit.append(angle_diff(robust_lines(log, runs)[0].direction, bearing))
    assert float(np.mean(fit)) <= float(np.mean(raw)) / 3.0
