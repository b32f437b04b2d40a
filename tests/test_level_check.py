"""Tests of localize.level_check: edge fits far below the log's strongest level are rejected."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from localize import PeakOptions, RssLog, fit_peaks, robust_lines

from _profiles import edge_log


def _two_robot_log(drop_db: float, offset: float | None = math.radians(60.0)):
    """The same edge profile (directional, or omni with ``offset=None``) heard by robot r0
    and, ``drop_db`` weaker, by r1."""
    log, runs = edge_log((0, 0), (10, 0), (4.0, 5.0), offset=offset, noise=0.3,
                         rng=np.random.default_rng(8))
    n = log.rss.size
    cols = {k: np.concatenate([getattr(log, k), getattr(log, k)])
            for k in ("t", "x", "y", "yaw", "antenna", "offset")}
    robot = np.concatenate([log.robot, np.full(n, "r1")])
    rss = np.concatenate([log.rss, log.rss - drop_db])
    both = RssLog("test", robot, cols["t"], cols["x"], cols["y"], cols["yaw"], cols["antenna"],
                  cols["offset"], rss)
    (run,) = runs
    other = dataclasses.replace(run, robot="r1", rows=run.rows + n)
    return both, [run, other]


def test_level_check_rejects_a_profile_far_below_the_strongest() -> None:
    # Every directional edge fit of one log sees the same emitter with the same antenna,
    # so one whose level is more than level_drop_db below the strongest is a sidelobe
    # taken for the main lobe.
    log, runs = _two_robot_log(20.0)
    strong, weak = fit_peaks(log, runs)
    assert strong.line is not None and weak.line is None
    assert "sidelobe" in weak.reason
    assert weak.params[0] == pytest.approx(strong.params[0] - 20.0, abs=1e-6)
    kept = fit_peaks(log, runs, PeakOptions(level_drop_db=math.inf))
    assert all(f.line is not None for f in kept)
    log, runs = _two_robot_log(5.0)  # within the allowed drop: both kept
    assert all(f.line is not None for f in fit_peaks(log, runs))


def test_level_check_on_omni_fits() -> None:
    # Omni fits are compared among themselves: a level 20 dB low means a fitted distance
    # ten times too short.
    log, runs = _two_robot_log(20.0, offset=None)
    strong, weak = fit_peaks(log, runs)
    assert strong.line is not None and weak.line is None
    assert "omni edge fit" in weak.reason and "shadowing bump" in weak.reason
    log, runs = _two_robot_log(5.0, offset=None)
    assert all(f.line is not None for f in fit_peaks(log, runs))


def test_level_rejected_groups_do_not_return_as_weak_lines() -> None:
    log, runs = _two_robot_log(20.0)
    # One direction only: the weak fallback is active, yet the sidelobe group stays out.
    weak = robust_lines(log, runs, weak=True)
    assert [ln.robot for ln in weak] == ["r0"]
    assert len(robust_lines(log, runs, PeakOptions(level_drop_db=math.inf), weak=True)) == 2
