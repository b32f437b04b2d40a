"""Tests of localize.directional_edge: the Friis + sinc² fit of the main lobe along an edge."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import fit_peaks, paper_lines, robust_lines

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


def test_crossing_beyond_the_end_gives_the_half_plane_beyond_the_boresight() -> None:
    """Boresight at 45°, crossing 0.5 m beyond the end (10, 0): the half-plane beyond the
    boresight line through the end, normal across the boresight towards +x."""
    psi = math.radians(45.0)
    emitter = (10.5 + 8.0 * math.cos(psi), 8.0 * math.sin(psi))
    log, runs = edge_log((0, 0), (10, 0), emitter, offset=psi)
    (fit,) = fit_peaks(log, runs)
    assert fit.line is None and fit.reason == "peak outside the run"
    hp = fit.halfplane
    assert hp is not None
    assert np.allclose(hp.normal, (math.sin(psi), -math.cos(psi)), atol=1e-9)
    end = hp.normal[0] * 10.0
    margin = max(0.0, 2.0 * fit.peak_se - (fit.peak - 5.0)) * math.sin(psi)
    assert abs(hp.offset - (end - margin)) <= 1e-6
    assert hp.slack(emitter) == 0.0 and hp.slack((5.0, 5.0)) > 0.0
