"""Tests of the two-lobe rule of the directional fits (localize.directional_edge,
localize.directional_turn): under multipath an edge or a turn also sweeps over a wall's
image of the emitter, a second main lobe; the emitter's lobe is the stronger in level,
and the image's lobe is not taken for it."""

from __future__ import annotations

import math

import numpy as np

from localize import fit_peaks
from studies.sim.rf import received_power_dbm

from _profiles import EDGE_TOL_M, GAIN_DBI, Log, along, angle_diff, edge_log, turn_log

PSI = math.radians(60.0)


def _with_image(log, emitter, image, drop_db):
    """``log`` re-read with a second source, ``image``, ``drop_db`` weaker than the 25 dBm
    emitter (the powers add), cut at the −30 dBm sensitivity."""
    xy = np.stack([log.x, log.y], axis=-1)
    bs = log.yaw + log.offset

    def power(src, pt):
        return received_power_dbm(xy, np.asarray(src, float), pt_dbm=pt, freq_hz=1.4e9,
                                  boresight=bs, gain_dbi=GAIN_DBI)

    lin = 10.0 ** (power(emitter, 25.0) / 10.0) + 10.0 ** (power(image, 25.0 - drop_db) / 10.0)
    rss = 10.0 * np.log10(lin)
    rss = np.where(rss >= -30.0, rss, np.nan)
    return Log(log.robot, log.t, log.x, log.y, log.yaw, log.antenna, log.offset, rss)


def _at(crossing, rho):
    return (crossing + rho * math.cos(PSI), rho * math.sin(PSI))


def test_edge_a_reflections_lobe_beside_the_emitters_leaves_the_emitters_line() -> None:
    """The emitter's lobe crosses the edge at 4 m, its image's (8 dB weaker, further) at
    12 m: before the rule the image's lobe, far above the sinc² sidelobe envelope, got the
    group refused as a sidelobe; now the emitter's line stands."""
    emitter, image = _at(4.0, 5.0), _at(12.0, 7.0)
    log, runs = edge_log((0, 0), (16, 0), emitter, offset=PSI)
    (fit,) = fit_peaks(_with_image(log, emitter, image, 8.0), runs)
    assert fit.reason == "ok"
    assert abs(along(fit.line) - 4.0) <= EDGE_TOL_M
    assert angle_diff(fit.line.direction, PSI) <= 1e-12


def test_edge_the_weaker_of_two_main_lobes_is_refused() -> None:
    """The strongest readings come from a lobe of level 3 dB below the other's (a closer
    image of a weaker source): the fitted lobe is the weaker of two main lobes, so the
    group gives no line rather than the wrong one."""
    strong, weak = _at(4.0, 9.0), _at(12.0, 3.0)
    log, runs = edge_log((0, 0), (16, 0), strong, offset=PSI)
    (fit,) = fit_peaks(_with_image(log, strong, weak, 3.0), runs)
    assert fit.line is None
    assert "two main lobes" in fit.reason
    # The fitted lobe is the weaker one, crossing at x = 12 m (``peak`` is measured from
    # the run's mean pose, x = 8 m), 3 dB below the other in level.
    assert abs(fit.peak - 4.0) <= EDGE_TOL_M
    assert abs(fit.params[2] - 3.0) <= EDGE_TOL_M
    assert "3.0 dB stronger" in fit.reason


def test_edge_without_a_second_lobe_is_unchanged() -> None:
    """One source: no reading above the envelope, the rule does not run."""
    emitter = _at(4.0, 5.0)
    log, runs = edge_log((0, 0), (16, 0), emitter, offset=PSI)
    (fit,) = fit_peaks(log, runs)
    assert fit.reason == "ok" and abs(along(fit.line) - 4.0) <= 1e-6


def test_turn_a_reflections_lobe_leaves_the_emitters_bearing() -> None:
    """A full turn at the origin hears the emitter at 30° (6 m) and its image, 3 dB weaker,
    at 200° (7 m): the bearing is the emitter's (before the rule the image's lobe got
    the turn refused as a sidelobe)."""
    emitter = (6.0 * math.cos(math.radians(30.0)), 6.0 * math.sin(math.radians(30.0)))
    image = (7.0 * math.cos(math.radians(200.0)), 7.0 * math.sin(math.radians(200.0)))
    log, runs = turn_log((0.0, 0.0), math.pi, 2.0 * math.pi - 0.01, emitter)
    (fit,) = fit_peaks(_with_image(log, emitter, image, 3.0), runs)
    assert fit.line is not None, fit.reason
    assert angle_diff(fit.line.direction, math.radians(30.0)) <= math.radians(1.0)
