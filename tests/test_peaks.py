"""Tests of localize.peaks: the paper's raw-maximum lines and the model-fitted robust lines,
on profiles simulated with studies.rf along straight runs and turns in place.

Logs and runs are the real :class:`localize.logs.RssLog` and :class:`localize.segments.Run`,
built directly from known traversals, so these tests do not depend on the segmenter.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from localize.logs import RssLog
from geometry.errors import InputError
from localize.peaks import BearingLine, PeakOptions, fit_peaks, paper_lines, robust_lines
from localize.segments import Run as SegRun
from studies.sim.rf import observe, received_power_dbm

GAIN_DBI = 8.0
G = 10.0 ** (GAIN_DBI / 10.0)
EDGE_TOL_M = 0.15  # the brief's noise-free tolerance on the peak position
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


def along(line: BearingLine) -> float:
    """Position of an edge line's anchor along the x axis (the test edges lie on y = 0)."""
    assert abs(line.point[1]) < 1e-9
    return line.point[0]


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)


# --------------------------------------------------------------------------- noise-free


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


# --------------------------------------------------------------------------- noise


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


@pytest.mark.parametrize("emitter", [(12.0, 3.0), (10.5, 4.0), (13.0, 6.0), (-2.0, 3.0)])
def test_monotone_profile_gives_no_robust_line(emitter) -> None:
    log, runs = edge_log((0, 0), (10, 0), emitter)
    assert robust_lines(log, runs) == []
    assert paper_lines(log, runs) == []  # noise-free, the maximum is the end reading
    rng = np.random.default_rng(11)
    for _ in range(20):
        log, runs = edge_log((0, 0), (10, 0), emitter, noise=0.5, rng=rng)
        assert robust_lines(log, runs) == []


def test_weak_lines_fill_in_for_rejected_groups() -> None:
    rng = np.random.default_rng(13)
    for _ in range(20):
        log, runs = edge_log((0, 0), (10, 0), (12.0, 3.0), noise=0.5, rng=rng)
        paper = paper_lines(log, runs)
        weak = robust_lines(log, runs, weak=True)
        assert len(weak) == len(paper)  # exactly where the paper's rule gives a line
        for w, p in zip(weak, paper):
            assert w.point == p.point and w.direction == p.direction
            assert abs(w.sigma_m - 8.0) <= EXACT and abs(w.weight - 1 / 64) <= EXACT
    # A fitted line is not duplicated.
    log, runs = edge_log((0, 0), (10, 0), (4.23, 6.0))
    assert robust_lines(log, runs, weak=True) == robust_lines(log, runs)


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


def test_laps_are_merged_and_tighten_the_fit() -> None:
    rng = np.random.default_rng(12)
    se1, se3 = [], []
    for _ in range(10):
        for laps, out in ((1, se1), (3, se3)):
            log, runs = edge_log((0, 0), (10, 0), (4.4, 5.0), noise=0.5, rng=rng, laps=laps)
            fits = fit_peaks(log, runs)
            assert len(fits) == 1 and fits[0].line is not None  # one line per group
            out.append(fits[0].peak_se)
            assert fits[0].n_readings == laps * 101
    ratio = float(np.median(se3) / np.median(se1))
    assert 0.45 <= ratio <= 0.7  # about 1/√3 = 0.577


# --------------------------------------------------------------------------- paper rules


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


def test_few_readings_omni_no_line_turn_censored_midpoint() -> None:
    # Omni: only readings within about ±0.25 m of the foot clear a high sensitivity; too
    # few to fit, and no fallback for edges (see the module notes).
    foot, d = 6.03, 3.0
    edge = float(received_power_dbm([foot + 0.25, 0.0], [foot, d], pt_dbm=25.0, freq_hz=1.4e9))
    log, runs = edge_log((0, 0), (10, 0), (foot, d), sensitivity=edge)
    (fit,) = fit_peaks(log, runs)
    assert 1 <= fit.n_readings < 8 and fit.line is None
    assert fit.reason.startswith("too few readings")
    # Turn at the sensing limit: one reading clears the sensitivity; the line goes along it
    # with twice the uniform-law error of one 5° step.
    bearing = math.radians(-45.0)
    emitter = (22.0 * math.cos(bearing), 22.0 * math.sin(bearing))
    log, runs = turn_log((0.0, 0.0), 0.0, math.radians(90.0), emitter)
    (fit,) = fit_peaks(log, runs)
    assert fit.n_readings == 1 and fit.reason.startswith("ok: midpoint")
    assert angle_diff(fit.line.direction, bearing) <= 1e-9
    assert abs(fit.peak_se - 2.0 * math.radians(5.0) / math.sqrt(12.0)) <= 1e-9


@pytest.mark.parametrize("field,value", [("noise_db", 0.0), ("noise_db", math.inf),
                                         ("gain_dbi", -1.0), ("lobe_window", 1.2),
                                         ("lobe_window", 0.0)])
def test_bad_parameters_raise(field, value) -> None:
    with pytest.raises(InputError) as info:
        PeakOptions(**{field: value})
    assert info.value.field == field
    log, runs = edge_log((0, 0), (10, 0), (5.0, 3.0))
    with pytest.raises(InputError, match="weak"):
        robust_lines(log, runs, weak="sometimes")
    with pytest.raises(InputError, match="PeakOptions"):
        fit_peaks(log, runs, {"noise_db": 0.5})


# --------------------------------------------------------------------------- shadowing


def _shadowed_peak_z(shadowing_prior: float, n_fields: int = 120) -> np.ndarray:
    """(peak − foot)/peak_se of omni edge fits under fields of 1.5 dB, 5 m shadowing."""
    from studies.sim.channel import ShadowingField

    log, runs = edge_log((0, 0), (12, 0), (6.0, 4.0))
    xy = np.stack([log.x, log.y], axis=-1)
    opts = PeakOptions(shadowing_db=shadowing_prior, shadowing_corr_m=5.0)
    z = []
    for k in range(n_fields):
        field = ShadowingField(1.5, 5.0, np.random.default_rng([11, k]))
        white = np.random.default_rng([12, k]).normal(0.0, 0.5, log.rss.size)
        noisy = dataclasses.replace(log, rss=log.rss + field(xy) + white)
        (fit,) = fit_peaks(noisy, runs, opts)
        if fit.line is not None:
            z.append((along(fit.line) - 6.0) / fit.peak_se)
    return np.asarray(z)


def test_shadowing_prior_makes_peak_errors_match_their_standard_errors() -> None:
    # A smooth field tilts the profile and moves the peak while the residuals stay
    # white: the residual-based standard error is several times too small.  With the
    # field's covariance in the fit, the standardized errors have about unit spread.
    plain = _shadowed_peak_z(0.0)
    aware = _shadowed_peak_z(1.5)
    assert plain.size >= 100 and aware.size >= 100
    assert float(np.std(plain)) > 2.0
    assert 0.75 <= float(np.std(aware)) <= 1.3


def test_shadowing_prior_widens_edge_fits_only() -> None:
    log, runs = edge_log((0, 0), (10, 0), (4.0, 3.0), noise=0.5,
                         rng=np.random.default_rng(4))
    (a,) = fit_peaks(log, runs)
    (b,) = fit_peaks(log, runs, PeakOptions(shadowing_db=1.0))
    assert a.peak == b.peak  # the estimate itself is unchanged
    assert b.peak_se > a.peak_se
    # A turn reads at one position: the field is a common offset, absorbed by the level.
    tlog, truns = turn_log((0, 0), 1.0, math.radians(120), (5.0, 2.0), noise=0.5,
                           rng=np.random.default_rng(5))
    (ta,) = fit_peaks(tlog, truns)
    (tb,) = fit_peaks(tlog, truns, PeakOptions(shadowing_db=1.0))
    assert ta.peak_se == tb.peak_se


@pytest.mark.parametrize("field,value", [("shadowing_db", -0.1), ("shadowing_db", math.nan),
                                         ("shadowing_corr_m", 0.0), ("shadowing_db", True),
                                         ("level_drop_db", 0.0), ("level_drop_db", "10")])
def test_bad_shadowing_and_level_options(field, value) -> None:
    with pytest.raises(InputError) as info:
        PeakOptions(**{field: value})
    assert info.value.field == field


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


@pytest.mark.parametrize("field,value", [
    ("noise_db", True), ("gain_dbi", True), ("level_drop_db", True), ("z_min", math.nan),
    ("min_lr", math.nan), ("sigma_floor_m", -1.0), ("min_readings", 2.5),
    ("min_readings", 0), ("turn_range_m", -5.0), ("sidelobe_margin_db", math.nan),
    ("loss", "bogus"), ("sidelobe_check", "yes"), ("noise_db", math.inf)])
def test_every_peak_option_is_checked(field, value) -> None:
    with pytest.raises(InputError) as info:
        PeakOptions(**{field: value})
    assert info.value.field == field and "\n" not in str(info.value)


def test_numpy_scalars_are_accepted_as_numbers() -> None:
    opts = PeakOptions(noise_db=np.float32(0.5), level_drop_db=np.int64(12),
                       min_readings=np.int64(6), shadowing_db=np.float64(1.0))
    assert type(opts.noise_db) is float and opts.noise_db == pytest.approx(0.5, abs=1e-7)
    assert opts.level_drop_db == 12.0 and opts.min_readings == 6


def test_level_rejected_groups_do_not_return_as_weak_lines() -> None:
    log, runs = _two_robot_log(20.0)
    # One direction only: the weak fallback is active, yet the sidelobe group stays out.
    weak = robust_lines(log, runs, weak=True)
    assert [ln.robot for ln in weak] == ["r0"]
    assert len(robust_lines(log, runs, PeakOptions(level_drop_db=math.inf), weak=True)) == 2
