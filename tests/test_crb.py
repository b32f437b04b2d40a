"""The Cramér–Rao bound of the free-space model (studies.crb)."""

from __future__ import annotations

import numpy as np
import pytest

from geometry import InputError, Patrol, Sensing, map_from_polygons
from geometry.planfile import PlanFile
from localize import RssLog
from studies.crb import LOG_SLOPE_DB, crb_position, fisher_information, reach_m, within_reach
from studies.sim import Emitter, SimOptions, received_power_dbm, simulate_log


def _fd_fisher(rx: np.ndarray, bore: np.ndarray, e: np.ndarray, sigma: float, gain: float,
               h: float = 1e-5) -> np.ndarray:
    """Fisher information from a central-difference Jacobian of the simulator's own
    Friis model (the level L enters additively, so its column is 1)."""
    def mean(x: float, y: float) -> np.ndarray:
        kw = dict(boresight=bore, gain_dbi=gain) if gain > 0 else {}
        return np.asarray(received_power_dbm(rx, np.array([x, y]), pt_dbm=20.0,
                                             freq_hz=1.4e9, **kw))
    jx = (mean(e[0] + h, e[1]) - mean(e[0] - h, e[1])) / (2 * h)
    jy = (mean(e[0], e[1] + h) - mean(e[0], e[1] - h)) / (2 * h)
    jac = np.stack([jx, jy, np.ones_like(jx)], axis=1)
    return jac.T @ jac / sigma ** 2


@pytest.mark.parametrize("gain", [0.0, 8.0])
def test_fisher_matches_finite_differences(gain: float) -> None:
    rng = np.random.default_rng(3)
    rx = rng.uniform(-6.0, 6.0, size=(40, 2))
    bore = rng.uniform(-np.pi, np.pi, size=40)
    e = np.array([1.3, -0.7])
    # Keep the receivers off the directional pattern's nulls, where the slope blows up.
    theta = np.arctan2(e[1] - rx[:, 1], e[0] - rx[:, 0]) - bore
    g = 10 ** (gain / 10)
    u = np.abs(g * ((theta + np.pi) % (2 * np.pi) - np.pi))
    keep = np.abs(u - np.rint(u)) > 0.05 if gain > 0 else np.ones(40, dtype=bool)
    ours = fisher_information(rx[keep], bore[keep], e, 0.5, gain_dbi=gain)
    ref = _fd_fisher(rx[keep], bore[keep], e, 0.5, gain)
    np.testing.assert_allclose(ours, ref, rtol=1e-5, atol=1e-6)


def test_symmetric_circle_closed_form() -> None:
    """n omni receivers evenly on a circle of radius R: the level decouples and the bound
    is σ²·2R²/(n·k²)·I."""
    n, radius, sigma = 12, 4.0, 0.7
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    cols = {"x": radius * np.cos(a) + 2.0, "y": radius * np.sin(a) - 1.0, "yaw": np.zeros(n),
            "offset": np.zeros(n), "rss_dbm": np.full(n, -45.0)}
    crb = crb_position(cols, (2.0, -1.0), sigma)
    expect = sigma ** 2 * 2 * radius ** 2 / (n * LOG_SLOPE_DB ** 2)
    np.testing.assert_allclose(crb, expect * np.eye(2), rtol=1e-10, atol=1e-14)
    assert reach_m(crb) == pytest.approx(np.sqrt(2 * expect), rel=1e-10)


def test_unknown_level_costs_information() -> None:
    """Receivers on one side: profiling out L gives a larger bound than L known."""
    s = np.linspace(-5.0, 5.0, 30)
    rx = np.stack([s, np.zeros_like(s)], axis=1)
    e = np.array([0.5, 3.0])
    fisher = fisher_information(rx, np.zeros(30), e, 0.5)
    known = np.linalg.inv(fisher[:2, :2])
    cols = {"x": rx[:, 0], "y": rx[:, 1], "yaw": np.zeros(30), "offset": np.zeros(30),
            "rss_dbm": np.full(30, -40.0)}
    unknown = crb_position(cols, e, 0.5)
    assert np.trace(unknown) > np.trace(known) * (1 + 1e-3)
    # A straight line of receivers cannot tell the emitter from its mirror image, but the
    # bound is local: it stays finite.
    assert np.isfinite(reach_m(unknown))


def test_missing_readings_and_degenerate_logs() -> None:
    cols = {"x": np.array([0.0, 1.0, 2.0, 3.0]), "y": np.zeros(4), "yaw": np.zeros(4),
            "offset": np.zeros(4), "rss_dbm": np.array([-40.0, np.nan, -41.0, np.nan])}
    assert np.all(np.isinf(crb_position(cols, (1.0, 2.0), 0.5)))
    assert not within_reach(crb_position(cols, (1.0, 2.0), 0.5))
    with pytest.raises(InputError):
        crb_position(cols, (1.0, 2.0), 0.0)
    with pytest.raises(InputError):
        crb_position({"x": [0.0]}, (1.0, 2.0), 0.5)


def test_rsslog_and_columns_agree_and_grow_with_noise() -> None:
    world = map_from_polygons([[0, 0], [20, 0], [20, 20], [0, 20]])
    plan = PlanFile(world, Sensing.default("directional"), ("r0",),
                    (Patrol("sq", (10.0, 10.0), 0.0, 6.0),), ((np.pi / 4, -np.pi / 4),), "t")
    cols = simulate_log(plan, Emitter(12.0, 11.0), SimOptions(), rng=0)
    log = RssLog.from_columns(cols)
    a = crb_position(cols, (12.0, 11.0), 0.5, gain_dbi=8.0)
    b = crb_position(log, (12.0, 11.0), 0.5, gain_dbi=8.0)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=0.0)
    # The bound scales with σ².
    c = crb_position(log, (12.0, 11.0), 1.0, gain_dbi=8.0)
    np.testing.assert_allclose(c, 4.0 * b, rtol=1e-9, atol=0.0)
    assert within_reach(b)
