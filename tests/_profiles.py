"""RSS profiles along known traversals, for the tests of the line extraction: real
:class:`localize.RssLog` and :class:`localize.Run` objects built from straight runs and
turns in place simulated with studies.sim.rf, so these tests do not depend on the segmenter."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from localize import BearingLine, RssLog
from localize import Run as SegRun
from studies.sim.rf import observe, received_power_dbm

GAIN_DBI = 8.0
G = 10.0 ** (GAIN_DBI / 10.0)
EDGE_TOL_M = 0.15  # the noise-free tolerance on the peak position
EXACT = 1e-12


def Log(robot, t, x, y, yaw, antenna, offset, rss) -> RssLog:
    """The real log class, built from columns."""
    return RssLog("test", robot, t, x, y, yaw, antenna, offset, rss)


def Run(robot: str, kind: str, antenna: str, offset: float, rows: np.ndarray, group: int,
        start=(math.nan, math.nan), end=(math.nan, math.nan), heading: float = math.nan,
        apex=(math.nan, math.nan)) -> SegRun:
    """The real run class, with the geometry the peak fits do not need left NaN."""
    return SegRun(robot, kind, antenna, offset, np.asarray(rows), group, start, end, heading, apex)


def edge_log(a, b, emitter, *, offset=None, noise=0.0, rng=None, laps=1, sensitivity=-30.0,
             pt_dbm=25.0, step=0.1):
    """One straight run A→B (readings every ``step``, ends included), ``laps`` times; omni
    when ``offset`` is None, else one directional antenna at ``offset``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n_one = int(math.ceil(np.hypot(*(b - a)) / step * (1 - 1e-9))) + 1
    xy = a + np.linspace(0.0, 1.0, n_one)[:, None] * (b - a)
    heading = math.atan2(b[1] - a[1], b[0] - a[0])
    off = 0.0 if offset is None else float(offset)
    gain = 0.0 if offset is None else GAIN_DBI
    xy = np.tile(xy, (laps, 1))
    n = xy.shape[0]
    power = received_power_dbm(xy, np.asarray(emitter, float), pt_dbm=pt_dbm, freq_hz=1.4e9,
                               boresight=np.full(n, heading + off), gain_dbi=gain)
    rss = np.asarray(observe(power, sensitivity_dbm=sensitivity, noise_sigma_db=noise,
                             rng=rng), float)
    ant = "omni" if offset is None else "a0"
    log = Log(np.full(n, "r0"), 0.2 * np.arange(n), xy[:, 0].copy(), xy[:, 1].copy(),
              np.full(n, heading), np.full(n, ant), np.full(n, off), rss)
    runs = [Run("r0", "edge", ant, off, np.arange(k * n_one, (k + 1) * n_one), 0,
                tuple(a), tuple(b), heading) for k in range(laps)]
    return log, runs


def turn_log(vertex, yaw0, turn, emitter, *, offset=0.0, noise=0.0, rng=None,
             step=math.radians(5.0)):
    """A clockwise turn in place at ``vertex`` from ``yaw0`` by ``turn`` radians."""
    m = int(math.ceil(turn / step * (1 - 1e-9))) + 1
    yaw = yaw0 - turn * np.linspace(0.0, 1.0, m)
    xy = np.tile(np.asarray(vertex, float), (m, 1))
    power = received_power_dbm(xy, np.asarray(emitter, float), pt_dbm=25.0, freq_hz=1.4e9,
                               boresight=yaw + offset, gain_dbi=GAIN_DBI)
    rss = np.asarray(observe(power, sensitivity_dbm=-30.0, noise_sigma_db=noise, rng=rng),
                     float)
    log = Log(np.full(m, "r0"), 0.2 * np.arange(m), xy[:, 0].copy(), xy[:, 1].copy(),
              (yaw + np.pi) % (2 * np.pi) - np.pi, np.full(m, "a0"), np.full(m, offset), rss)
    return log, [Run("r0", "turn", "a0", offset, np.arange(m), 0, tuple(vertex),
                     tuple(vertex), math.nan, tuple(vertex))]


def two_edge_log(emitter):
    """Two perpendicular edges of one robot: (0,0)→(10,0) then (10,0)→(10,10)."""
    la, ra = edge_log((0, 0), (10, 0), emitter)
    lb, rb = edge_log((10, 0), (10, 10), emitter)
    n = la.rss.size
    cols = {c: np.concatenate([getattr(la, c), getattr(lb, c)])
            for c in ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss")}
    cols["t"] = np.arange(cols["rss"].size) * 0.2
    log = RssLog("two", cols["robot"], cols["t"], cols["x"], cols["y"], cols["yaw"],
                 cols["antenna"], cols["offset"], cols["rss"])
    runs = [ra[0], dataclasses.replace(rb[0], rows=rb[0].rows + n, group=1)]
    return log, runs


def range_line(point, mirror, sigma=0.1) -> BearingLine:
    """A range line through ``point`` (direction 0), with its ``mirror`` anchor."""
    return BearingLine(point, 0.0, 1 / sigma**2, sigma, "r0", 0, "range", "omni", 0.0,
                       mirror=mirror)


def bearing(point, phi, sigma) -> BearingLine:
    """An exact-direction bearing line of robot r1."""
    return BearingLine(point, phi, 1 / sigma**2, sigma, "r1", 1, "edge", "omni", 0.0)


def ranges_of(lines):
    """The range lines among ``lines``."""
    return [ln for ln in lines if ln.kind == "range"]


def along(line: BearingLine) -> float:
    """Position of an edge line's anchor along the x axis (the test edges lie on y = 0)."""
    assert abs(line.point[1]) < 1e-9
    return line.point[0]


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)
