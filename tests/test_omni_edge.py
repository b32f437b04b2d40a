"""Tests of localize.omni_edge: the omni edge fit against the raw maximum, on noise-free and
noisy profiles, monotone and flat ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localize import fit_peaks, paper_lines, robust_lines

from _profiles import EDGE_TOL_M, along, angle_diff, edge_log


@pytest.mark.parametrize("foot", [4.23, 5.0, 1.57, 8.88])
def test_omni_edge_noise_free_both_at_the_foot(foot: float) -> None:
    log, runs = edge_log((0, 0), (10, 0), (foot, 6.0))
    (paper,) = paper_lines(log, runs)
    (robust,) = robust_lines(log, runs)
    for line in (paper, robust):
        assert abs(along(line) - foot) <= EDGE_TOL_M
        assert angle_diff(line.direction, math.pi / 2) <= 1e-12
        assert (line.robot, line.group, line.kind, line.antenna) == ("r0", 0, "edge", "omni")
    assert paper.weight == 1.0 and math.isnan(paper.sigma_m)
    assert abs(along(robust) - foot) <= 1e-6  # the model is exact
    assert robust.sigma_rad == 0.0
    assert robust.weight == pytest.approx(1.0 / robust.sigma_m**2, rel=1e-12)


def test_flat_profile_noise_robust_beats_raw_maximum_threefold() -> None:
    """Emitter 6 m from the middle of a 10 m edge: the profile drops only 2.3 dB to the ends."""
    rng = np.random.default_rng(20261213)
    foot = 5.0
    raw_err, fit_err, fit_se = [], [], []
    for _ in range(200):
        log, runs = edge_log((0, 0), (10, 0), (foot, 6.0), noise=0.5, rng=rng)
        paper = paper_lines(log, runs)
        (fit,) = fit_peaks(log, runs)
        raw_err.append(abs(along(paper[0]) - foot) if paper else 5.0)
        if fit.line is not None:
            fit_err.append(along(fit.line) - foot)
            fit_se.append(fit.peak_se)
    assert len(fit_err) >= 195
    mean_raw, mean_fit = float(np.mean(raw_err)), float(np.mean(np.abs(fit_err)))
    print(f"flat omni edge, 200 trials: mean |peak error| raw {mean_raw:.3f} m, "
          f"robust {mean_fit:.3f} m")
    assert mean_fit <= mean_raw / 3.0
    # The standard error is honest: the spread of the errors matches it within 30 %.
    ratio = float(np.std(fit_err)) / float(np.median(fit_se))
    assert 0.7 <= ratio <= 1.3


@pytest.mark.parametrize("emitter", [(12.0, 3.0), (10.5, 4.0), (13.0, 6.0), (-2.0, 3.0)])
def test_monotone_profile_gives_no_robust_line(emitter) -> None:
    log, runs = edge_log((0, 0), (10, 0), emitter)
    assert robust_lines(log, runs) == []
    assert paper_lines(log, runs) == []  # noise-free, the maximum is the end reading
    rng = np.random.default_rng(11)
    for _ in range(20):
        log, runs = edge_log((0, 0), (10, 0), emitter, noise=0.5, rng=rng)
        assert robust_lines(log, runs) == []


@pytest.mark.slow
def test_pure_noise_profiles_give_few_spurious_lines() -> None:
    """Emitter 40 m from a 4 m edge: the profile is flat to 0.04 dB under 0.5 dB noise.
    Without the likelihood-ratio test about a quarter of these gave a line fitted to a
    noise bump."""
    rng = np.random.default_rng(3)
    lines = 0
    for _ in range(100):
        log, runs = edge_log((0, 0), (4, 0), (2.0, 40.0), noise=0.5, rng=rng,
                             sensitivity=-80.0)
        (fit,) = fit_peaks(log, runs)
        if fit.line is not None:
            lines += 1
        else:
            assert fit.reason.startswith(("flat profile", "peak outside", "no significant"))
    assert lines <= 5


@pytest.mark.parametrize("emitter,normal,offset", [((12.0, 2.0), (1.0, 0.0), 10.0),
                                                    ((-2.0, -2.0), (-1.0, 0.0), 0.0)])
def test_rising_profile_gives_the_half_plane_beyond_its_end(emitter, normal, offset) -> None:
    """A profile rising to one end of the run: no line, the half-plane beyond that end
    (boundary at the end: the fitted foot lies far beyond it, margin 0)."""
    log, runs = edge_log((0, 0), (10, 0), emitter)
    (fit,) = fit_peaks(log, runs)
    assert fit.line is None and fit.reason == "peak outside the run"
    hp = fit.halfplane
    assert hp is not None and (hp.robot, hp.group, hp.kind) == ("r0", 0, "edge")
    assert np.allclose(hp.normal, normal, atol=1e-9)
    assert abs(hp.offset - offset) <= 1e-6
    assert hp.slack(emitter) == 0.0 and hp.slack((5.0, 0.0)) >= 5.0 - 1e-6
    assert 0.0 < hp.sigma_m <= 0.2


def test_half_plane_margin_follows_the_fit_and_holds_the_truth() -> None:
    """With noise the boundary moves back into the run by max(0, 2·se − excess); the
    emitter lies in every half-plane, and an interior peak gives none."""
    rng = np.random.default_rng(5)
    emitter = (11.0, 4.0)
    margins = []
    for _ in range(20):
        log, runs = edge_log((0, 0), (10, 0), emitter, noise=0.5, rng=rng)
        (fit,) = fit_peaks(log, runs)
        if fit.halfplane is None:
            continue
        hp = fit.halfplane
        excess = fit.peak - 5.0  # s is measured from the mean pose, the run's middle
        margin = max(0.0, 2.0 * fit.peak_se - excess)
        assert abs(hp.offset - (10.0 - margin)) <= 1e-6
        assert hp.slack(emitter) == 0.0
        margins.append(margin)
    assert len(margins) >= 10 and max(margins) > 0.0
    log, runs = edge_log((0, 0), (10, 0), (4.0, 3.0), noise=0.5, rng=rng)
    assert fit_peaks(log, runs)[0].halfplane is None
