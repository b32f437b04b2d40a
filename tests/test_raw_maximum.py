"""Tests of localize.raw_maximum: the paper's raw-maximum lines, its end and tie rules."""

from __future__ import annotations

import dataclasses

import numpy as np

from localize import RssLog, paper_lines, robust_lines

from _profiles import Run, along, edge_log


def test_paper_no_line_when_the_maximum_is_an_end_reading() -> None:
    log, runs = edge_log((0, 0), (10, 0), (5.0, 3.0))
    rss = np.full(log.rss.size, -20.0)
    rss[0] = -10.0
    assert paper_lines(dataclasses.replace(log, rss=rss), runs) == []
    rss[0], rss[-1] = -20.0, -10.0
    assert paper_lines(dataclasses.replace(log, rss=rss), runs) == []
    # Missing readings still count for the run's extent: a maximum before a gap at the
    # end is interior.
    rss[-1], rss[-3:] = -20.0, np.nan
    rss[-4] = -10.0
    (line,) = paper_lines(dataclasses.replace(log, rss=rss), runs)
    assert abs(along(line) - log.x[-4]) <= 1e-12
    assert paper_lines(dataclasses.replace(log, rss=np.full(rss.size, np.nan)), runs) == []


def test_paper_no_line_when_an_end_reading_ties_the_maximum() -> None:
    # The emitter's foot lies past the end B: the noise-free profile rises to B.  A repeat
    # of the pose at B (the robot reads again before it turns) given to the edge makes B's
    # own reading interior by position; its equal repeat is still the last reading.
    log, runs = edge_log((0, 0), (10, 0), (11.0, 3.0))
    assert paper_lines(log, runs) == []
    rep = np.r_[np.arange(log.rss.size), log.rss.size - 1]
    twin = RssLog("test", *(getattr(log, k)[rep] for k in
                            ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss")))
    twin = dataclasses.replace(twin, t=0.2 * np.arange(rep.size))
    (run,) = runs
    longer = dataclasses.replace(run, rows=np.arange(rep.size))
    assert twin.rss[-1] == twin.rss[-2]
    assert paper_lines(twin, [longer]) == []
    # A plateau of whole-dBm readings that reaches the start gives no line either.
    rss = np.full(log.rss.size, -20.0)
    rss[:3] = -10.0
    assert paper_lines(dataclasses.replace(log, rss=rss), runs) == []
    rss[0] = -11.0  # the plateau no longer reaches the start: a line at its first reading
    (line,) = paper_lines(dataclasses.replace(log, rss=rss), runs)
    assert abs(along(line) - log.x[1]) <= 1e-12


def test_paper_laps_use_the_union_of_readings() -> None:
    log, runs = edge_log((0, 0), (10, 0), (5.0, 3.0), laps=2)
    rss = np.full(log.rss.size, -20.0)
    rss[101 + 30] = -10.0  # lap 2, reading 30
    (line,) = paper_lines(dataclasses.replace(log, rss=rss), runs)
    assert abs(along(line) - 3.0) <= 1e-9


def test_paper_omni_turns_give_no_line_and_heading_from_run() -> None:
    log, runs = edge_log((0, 0), (10, 0), (5.0, 3.0))
    turn = Run("r0", "turn", "omni", 0.0, np.arange(10), 7, apex=(0.0, 0.0))
    lines = paper_lines(log, [*runs, turn])
    assert len(lines) == 1
    assert robust_lines(log, [*runs, turn])[0].group == 0
