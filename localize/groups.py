"""Run groups: the runs of one element and antenna over all laps, their readings
concatenated, as the line estimators see them.

A *run* (:class:`localize.Run`) is one patrol element driven once: an edge, or a
turn in place at a vertex, for one antenna.  Runs of later laps over the same element and
antenna share a ``group`` id; both line estimators work per group.  With one lap a group
is one run, which is the paper's setting.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .angles import circular_mean
from .logs import RssLog
from .options import PeakOptions
from .segments import Run

__all__ = ["RunGroup", "is_omni", "run_groups"]


def is_omni(antenna: str) -> bool:
    """Whether an antenna id names the omnidirectional antenna."""
    return str(antenna) == "omni"


class RunGroup:
    """The runs of one (robot, kind, antenna, group), their rows concatenated.

    After :meth:`finish`, the arrays ``rows, pos, length, run_id, x, y, yaw, offset_rows,
    rss, valid`` hold one entry per reading, run by run in time order: its log row, its
    position in its run (missing readings included), its run's length and index, the
    logged pose, antenna offset and reading, and whether a reading was received.
    """

    def __init__(self, key: tuple[str, str, str, int]) -> None:
        self.robot, self.kind, self.antenna, self.group = key
        self.runs: list[Run] = []
        self._jitter: float | None = None

    def finish(self, log: RssLog) -> "RunGroup":
        """Gather the group's readings from ``log``; returns the group."""
        rows, pos, length, run_id = [], [], [], []
        for k, run in enumerate(self.runs):
            r = np.asarray(run.rows, dtype=np.intp).reshape(-1)
            rows.append(r)
            pos.append(np.arange(r.size))
            length.append(np.full(r.size, r.size))
            run_id.append(np.full(r.size, k))
        self.rows = np.concatenate(rows) if rows else np.empty(0, dtype=np.intp)
        self.pos = np.concatenate(pos) if pos else np.empty(0, dtype=np.intp)
        self.length = np.concatenate(length) if length else np.empty(0, dtype=np.intp)
        self.run_id = np.concatenate(run_id) if run_id else np.empty(0, dtype=np.intp)
        self.x = np.asarray(log.x, dtype=float)[self.rows]
        self.y = np.asarray(log.y, dtype=float)[self.rows]
        self.yaw = np.asarray(log.yaw, dtype=float)[self.rows]
        self.offset_rows = np.asarray(log.offset, dtype=float)[self.rows]
        self.rss = np.asarray(log.rss, dtype=float)[self.rows]
        self.valid = np.isfinite(self.rss)
        return self

    @property
    def omni(self) -> bool:
        return is_omni(self.antenna)

    def pose_jitter(self) -> float:
        """Scatter (m) of the logged positions about the run's own path: perpendicular to
        the heading on an edge, about the mean position in a turn in place; pooled over
        the group's runs.  0 for a log with exact poses.  Computed once per group."""
        if self._jitter is None:
            self._jitter = self._pose_jitter()
        return self._jitter

    def _pose_jitter(self) -> float:
        ss, dof = 0.0, 0
        if self.kind == "edge":
            h = self.heading()
            nrm = np.array([-math.sin(h), math.cos(h)])
        for k in range(len(self.runs)):
            m = self.run_id == k
            if int(m.sum()) < 3:
                continue
            xy = np.stack([self.x[m], self.y[m]], axis=-1)
            dev = xy - xy.mean(axis=0)
            if self.kind == "edge":
                ss += float(np.sum((dev @ nrm) ** 2))
                dof += int(m.sum()) - 2  # the offset and (near-zero) slope of the path
            else:
                ss += 0.5 * float(np.sum(dev * dev))
                dof += int(m.sum()) - 1
        return math.sqrt(ss / dof) if dof > 0 else 0.0

    def floor(self, st: PeakOptions) -> float:
        """The group's line floor: ``hypot(sigma_floor_m, pose jitter)``.

        Notes
        -----
        ``sigma_floor_m`` (1 cm by default) stands for model errors; the pose jitter is
        the scatter of the logged positions about the run's own path, which the RSS fit
        cannot see.  A log with exact poses keeps a 1 cm floor; one with 5 cm pose noise
        gets about 5 cm.
        """
        return math.hypot(st.sigma_floor_m, self.pose_jitter())

    def offset(self) -> float:
        """The antenna's boresight offset from the heading, radians."""
        vals = [float(getattr(r, "offset", math.nan)) for r in self.runs]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            return float(vals[0])
        return float(np.median(self.offset_rows)) if self.offset_rows.size else 0.0

    def run_heading(self, k: int) -> float:
        """The heading of run ``k``: its fitted heading, else the mean logged yaw."""
        run = self.runs[k]
        h = getattr(run, "heading", None)
        if h is not None and math.isfinite(float(h)):
            return float(h)
        m = self.run_id == k
        return circular_mean(self.yaw[m]) if m.any() else 0.0

    def heading(self) -> float:
        """The mean heading of the group's runs."""
        hs = np.array([self.run_heading(k) for k in range(len(self.runs))])
        return circular_mean(hs)

    def run_apex(self, k: int) -> tuple[float, float]:
        """The apex of run ``k``: its fitted apex, else the mean logged position."""
        run = self.runs[k]
        a = getattr(run, "apex", None)
        if a is not None:
            ax, ay = (float(v) for v in a)
            if math.isfinite(ax) and math.isfinite(ay):
                return ax, ay
        m = self.run_id == k
        return float(np.mean(self.x[m])), float(np.mean(self.y[m]))

    def apex(self) -> tuple[float, float]:
        """The mean apex of the group's runs."""
        pts = np.array([self.run_apex(k) for k in range(len(self.runs))])
        return float(pts[:, 0].mean()), float(pts[:, 1].mean())


def run_groups(log: RssLog, runs: Iterable[Run]) -> list[RunGroup]:
    """The groups of ``runs`` (by robot, kind, antenna and group id), in order of first
    appearance, each finished on ``log``."""
    groups: dict[tuple[str, str, str, int], RunGroup] = {}
    for run in runs:
        key = (str(run.robot), str(run.kind), str(run.antenna), int(run.group))
        if key not in groups:
            groups[key] = RunGroup(key)
        groups[key].runs.append(run)
    return [g.finish(log) for g in groups.values() if g.runs]
