"""The simulator's RSS log: every robot of a plan driven around its patrol and heard.

The log has the format real robots write.

Notes
-----
One call of :func:`simulate_log` drives each robot of a :class:`geometry.planfile.PlanFile`
``laps`` times around its patrol (clockwise from vertex 0,
:func:`studies.sim.traversal.traverse`: by default a reading every 0.1 m along each edge,
ends included, and every 5° while turning in place at a vertex; ``edge_step_m`` and
``turn_step_rad`` change the steps) and returns one row per (pose, antenna).  For a
schedule (plan.yaml version 2) each robot drives its whole mission instead: its laps of
phase 0, its transit to phase 1 (:func:`studies.sim.traversal.traverse_path`), its laps of
phase 1, and so on, on one clock.
:func:`write_log` writes the rows as the contract CSV of ``docs/contracts.md``,
``robot,t,x,y,yaw,antenna,offset,rss_dbm``.

Model of one reading (the true pose drives the physics; the log may carry a noisy pose)::

    Pr = received_power_dbm(true pose, emitter, boresight = true yaw + offset)
                                              # or a propagation model's power (ray tracing)
       + shadowing(true x, y)                 # correlated log-normal, optional
       + N(0, noise_sigma_db²)                # receiver noise, one draw per row
    missing when Pr < sensitivity_dbm, at an antenna null (-inf) or while the emitter is off.

Timing
    All robots start at ``t = 0`` s.  Between consecutive readings the time grows by the
    distance driven over ``speed_mps`` (metres per second) plus the angle turned over
    ``turn_rate_rps`` (radians per second).  Where a pose repeats (the end of an edge is the
    start of the turn that follows, the end of a turn the start of the next edge, the end of
    a lap the start of the next) the robot reads again after one edge-sample period,
    ``edge_step_m / speed_mps`` (0.2 s by default), so ``t`` is strictly increasing per
    robot.

Shadowing
    A zero-mean Gaussian field in dB with an exponential correlation
    ``ρ(r) = exp(−r / shadowing_corr_m)`` (the Gudmundson model), standard deviation
    ``shadowing_db``, built as a sum of :data:`~studies.sim.channel.SHADOWING_FEATURES`
    cosines with random wave vectors (:class:`~studies.sim.channel.ShadowingField`).  One
    field per call: the same for every robot and lap, since it is the environment.

Dropouts (a transient emitter)
    The emitter switches between on and off as a two-state continuous-time Markov chain:
    off-runs last :data:`~studies.sim.channel.DROPOUT_MEAN_OFF_S` (2 s) on average, on-runs
    ``2 s · (1 − p)/p``, so it is off a fraction ``p = dropout`` of the time, and the chain
    starts in its stationary state at ``t = 0``.  There is one chain per call, shared by all
    robots (it is the emitter that is silent, so every robot misses it at the same time);
    a reading taken while it is off is missing.  Over several laps a robot hears it on some
    passes of an edge and not on others.

Pose noise
    The logged ``x`` and ``y`` each get independent ``N(0, pose_noise_m²)`` noise and the
    logged ``yaw`` ``N(0, heading_noise_rad²)`` (wrapped to [−π, π)), one draw per pose
    (shared by that pose's antennas); the physics uses the true pose.

Randomness
    ``rng`` (an int seed or a ``numpy.random.Generator``) seeds five independent streams:
    receiver noise, shadowing, dropouts, pose noise and heading noise.  So the same seed
    gives the same log, and switching one option on does not change the draws of the others
    (common random numbers across studies).  A Generator passed in is advanced by four
    integer draws that seed the streams.  No global random state is touched.

Antenna ids: ``omni`` for an omnidirectional receiver; ``a0``, ``a1``, … for directional
antennas, in the order of the plan's ``antenna_offsets_deg`` (``a0`` is +ψ, left of the
heading; ``a1`` is −ψ).
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple, Protocol

import numpy as np

from geometry import Patrol
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe
from geometry.planfile import PlanFile

from .channel import ShadowingField, emitter_off
from .checks import finite_number
from .rf import received_power_dbm, wavelength, wrap_angle
from .traversal import DEFAULT_EDGE_STEP, DEFAULT_TURN_STEP, antenna_ids, traverse, traverse_path

__all__ = ["LOG_COLUMNS", "TRUTH_COLUMNS", "Emitter", "Propagation", "SimOptions", "simulate_log",
           "write_log"]

#: The contract columns of an RSS log, in file order.
LOG_COLUMNS = ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss_dbm")
#: Extra columns :func:`simulate_log` returns (not written): the true pose of each row.
TRUTH_COLUMNS = ("x_true", "y_true", "yaw_true")

_N_STREAMS = 5  # noise, shadowing, dropout, pose, heading


@dataclass(frozen=True)
class Emitter:
    """The emitter to be localized: an isotropic (0 dBi) source.

    Attributes
    ----------
    x, y
        Position in the map frame, metres.
    pt_dbm
        Transmit power, dBm.
    freq_hz
        Carrier frequency, Hz, > 0.

    Examples
    --------
    >>> Emitter(3.0, 4.0)
    Emitter(x=3.0, y=4.0, pt_dbm=25.0, freq_hz=1400000000.0)
    >>> Emitter(3.0, 4.0, freq_hz=0.0)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: Emitter: freq_hz: expected a finite number > 0, found 0.0
    """

    x: float
    y: float
    pt_dbm: float = 25.0
    freq_hz: float = 1.4e9

    def __post_init__(self) -> None:
        for name in ("x", "y", "pt_dbm"):
            object.__setattr__(self, name, finite_number("Emitter", name, getattr(self, name)))
        object.__setattr__(self, "freq_hz", finite_number("Emitter", "freq_hz", self.freq_hz,
                                                          low=0.0, strict=True))
        wavelength(self.freq_hz)


@dataclass(frozen=True)
class SimOptions:
    """How the simulator reads; every option but the receiver noise is off by default.

    Attributes
    ----------
    noise_sigma_db
        Receiver noise standard deviation, dB, >= 0.
    sensitivity_dbm
        Receiver sensitivity: a (noisy) reading below it is missing.
    shadowing_db
        Standard deviation of the correlated log-normal shadowing, dB, >= 0 (0: none).
    shadowing_corr_m
        Correlation length of the shadowing, metres, > 0: ``ρ(r) = exp(−r/ℓ)``.
    dropout
        Fraction of the time the emitter is silent, in [0, 1): an on/off Markov chain with
        a mean off-run of :data:`~studies.sim.channel.DROPOUT_MEAN_OFF_S` seconds.
    pose_noise_m
        Standard deviation of the logged x and y (each), metres, >= 0.
    heading_noise_rad
        Standard deviation of the logged yaw, radians, >= 0.
    laps
        Loops of the patrol per robot, integer >= 1.
    speed_mps
        Driving speed along edges, m/s, > 0.
    turn_rate_rps
        Turn rate in place, rad/s, > 0.
    edge_step_m
        Spacing of readings along an edge, metres, > 0 (the protocol's 0.1 m by default).
    turn_step_rad
        Angle between readings while turning in place, radians, > 0 (the protocol's 5° by
        default).  A real receiver's logging rate sets both; the paper estimator's turn
        lines are only as fine as this step.

    Examples
    --------
    >>> options = SimOptions(shadowing_db=2.0, laps=3)
    >>> options.noise_sigma_db, options.sensitivity_dbm, options.laps
    (0.5, -30.0, 3)
    >>> SimOptions(dropout=1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: SimOptions: dropout: expected a finite number >= 0 and < 1, ...
    """

    noise_sigma_db: float = 0.5
    sensitivity_dbm: float = -30.0
    shadowing_db: float = 0.0
    shadowing_corr_m: float = 5.0
    dropout: float = 0.0
    pose_noise_m: float = 0.0
    heading_noise_rad: float = 0.0
    laps: int = 1
    speed_mps: float = 0.5
    turn_rate_rps: float = math.radians(30.0)
    edge_step_m: float = DEFAULT_EDGE_STEP
    turn_step_rad: float = DEFAULT_TURN_STEP

    def __post_init__(self) -> None:
        o = "SimOptions"
        checks = {
            "noise_sigma_db": dict(low=0.0),
            "sensitivity_dbm": {},
            "shadowing_db": dict(low=0.0),
            "shadowing_corr_m": dict(low=0.0, strict=True),
            "dropout": dict(low=0.0, high=1.0),
            "pose_noise_m": dict(low=0.0),
            "heading_noise_rad": dict(low=0.0),
            "speed_mps": dict(low=0.0, strict=True),
            "turn_rate_rps": dict(low=0.0, strict=True),
            "edge_step_m": dict(low=0.0, strict=True),
            "turn_step_rad": dict(low=0.0, strict=True),
        }
        for name, kw in checks.items():
            object.__setattr__(self, name, finite_number(o, name, getattr(self, name), **kw))
        laps = self.laps
        if isinstance(laps, bool) or not isinstance(laps, (int, np.integer)) or laps < 1:
            raise InputError(o, "laps", "an integer >= 1", describe(laps))
        object.__setattr__(self, "laps", int(laps))


# --------------------------------------------------------------------------- random streams


def _streams(rng: np.random.Generator | int) -> list[np.random.Generator]:
    if isinstance(rng, np.random.Generator):
        seq = np.random.SeedSequence(rng.integers(0, 2**63, size=4, dtype=np.uint64).tolist())
    elif isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and int(rng) >= 0:
        seq = np.random.SeedSequence(int(rng))
    else:
        raise InputError("simulate_log", "rng", "a numpy Generator or an integer seed >= 0",
                         describe(rng))
    return [np.random.default_rng(s) for s in seq.spawn(_N_STREAMS)]


# --------------------------------------------------------------------------- the log


class _Path(NamedTuple):
    """One robot's true poses over all its laps, their times and the shadowing there."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    t: np.ndarray
    shadow: np.ndarray


def _timestamps(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, options: SimOptions) -> np.ndarray:
    step = np.hypot(np.diff(x), np.diff(y)) / options.speed_mps
    step = step + np.abs(np.asarray(wrap_angle(np.diff(yaw)))) / options.turn_rate_rps
    settle = options.edge_step_m / options.speed_mps
    step = np.where(step <= 1e-12, settle, step)
    return np.concatenate([[0.0], np.cumsum(step)])


def _drive(patrol: Patrol, options: SimOptions, field: ShadowingField | None) -> _Path:
    """The true path of ``laps`` loops of ``patrol``."""
    poses = traverse(patrol, edge_step=options.edge_step_m, turn_step=options.turn_step_rad)
    x = np.tile(poses.x, options.laps)
    y = np.tile(poses.y, options.laps)
    yaw = np.tile(poses.yaw, options.laps)
    t = _timestamps(x, y, yaw, options)
    # Every lap drives the same true positions: evaluate the field once per lap.
    shadow = (np.tile(field(poses.xy), options.laps) if field is not None
              else np.zeros_like(x))
    return _Path(x, y, yaw, t, shadow)


class Propagation(Protocol):
    """A propagation model other than Friis: the noise-free power of each log row."""

    def received_power_dbm(self, rx_xy: np.ndarray, emitter: Emitter, *,
                           boresight: np.ndarray, gain_dbi: float) -> np.ndarray:
        """Power (dBm) at rows ``rx_xy`` (m, 2) with antennas along ``boresight`` (m,)."""


def _model_power(paths: list[_Path], offsets: list[np.ndarray], emitter: Emitter, gain: float,
                 propagation: Propagation) -> list[np.ndarray]:
    """Every robot's (poses, antennas) noise-free power from one call of the model."""
    xy = [np.repeat(np.stack([p.x, p.y], axis=-1), off.size, axis=0)
          for p, off in zip(paths, offsets)]
    bore = [(p.yaw[:, None] + off[None, :]).reshape(-1) for p, off in zip(paths, offsets)]
    power = np.asarray(propagation.received_power_dbm(
        np.concatenate(xy), emitter, boresight=np.concatenate(bore), gain_dbi=gain), dtype=float)
    ends = np.cumsum([len(b) for b in bore])[:-1]
    return [part.reshape(p.x.size, off.size)
            for part, p, off in zip(np.split(power, ends), paths, offsets)]


def _drive_mission(plan: PlanFile, k: int, options: SimOptions,
                   field: ShadowingField | None) -> _Path:
    """Robot ``k``'s true path through a schedule (plan.yaml version 2): ``laps`` loops of
    its route in each phase, and between phases its transit, turning in place from the
    heading it ends a lap with to the transit's first leg and from the last leg to the next
    route's first edge."""
    rid = plan.robot_ids[k]
    steps = dict(edge_step=options.edge_step_m, turn_step=options.turn_step_rad)
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    for i, phase in enumerate(plan.phases):
        patrol = phase.patrols[k]
        poses = traverse(patrol, **steps)
        parts.append((np.tile(poses.x, options.laps), np.tile(poses.y, options.laps),
                      np.tile(poses.yaw, options.laps)))
        if i + 1 == len(plan.phases):
            break
        moves = [t for t in plan.transits if t.robot == rid and t.from_phase == i]
        if not moves:
            raise InputError(plan.source, "transits", f"a transit of {rid} from phase {i}",
                             "none")
        drive = traverse_path(moves[0].waypoints, float(patrol.headings[0]),
                              float(plan.phases[i + 1].patrols[k].headings[0]), **steps)
        parts.append((drive.x, drive.y, drive.yaw))
    x, y, yaw = (np.concatenate([p[j] for p in parts]) for j in range(3))
    t = _timestamps(x, y, yaw, options)
    shadow = field(np.stack([x, y], axis=-1)) if field is not None else np.zeros_like(x)
    return _Path(x, y, yaw, t, shadow)


def _readings(path: _Path, off: np.ndarray, silent: np.ndarray, emitter: Emitter, gain: float,
              options: SimOptions, noise_rng: np.random.Generator,
              power: np.ndarray | None = None) -> np.ndarray:
    """(poses, antennas) readings in dBm along ``path``, NaN where missing; ``power`` is
    the noise-free power when a propagation model gave it, else Friis is used."""
    x, y, yaw = path.x, path.y, path.yaw
    n_pose, n_ant = x.size, off.size
    if power is None:
        xy = np.stack([x, y], axis=-1)
        power = received_power_dbm(xy[:, None, :], np.array([emitter.x, emitter.y]),
                                   pt_dbm=emitter.pt_dbm, freq_hz=emitter.freq_hz,
                                   boresight=yaw[:, None] + off[None, :], gain_dbi=gain)
    power = np.broadcast_to(np.asarray(power, dtype=float), (n_pose, n_ant)).copy()
    power += path.shadow[:, None]
    if options.noise_sigma_db > 0:
        power += noise_rng.normal(0.0, options.noise_sigma_db, size=power.shape)
    with np.errstate(invalid="ignore"):
        lost = ~np.isfinite(power) | (power < options.sensitivity_dbm) | silent[:, None]
    return np.where(lost, np.nan, power)


def _logged_pose(path: _Path, options: SimOptions, pose_rng: np.random.Generator,
                 head_rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pose the log carries: the true one, with pose and heading noise when asked."""
    x, y, yaw = path.x, path.y, path.yaw
    n_pose = x.size
    lx, ly, lyaw = x, y, yaw
    if options.pose_noise_m > 0:
        d = pose_rng.normal(0.0, options.pose_noise_m, size=(n_pose, 2))
        lx, ly = x + d[:, 0], y + d[:, 1]
    if options.heading_noise_rad > 0:
        lyaw = np.asarray(wrap_angle(yaw + head_rng.normal(0.0, options.heading_noise_rad,
                                                           size=n_pose)))
    return lx, ly, lyaw


def _append_rows(cols: dict[str, list[np.ndarray]], rid: str, ids: list[str], off: np.ndarray,
                 path: _Path, rss: np.ndarray,
                 logged: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    """One robot's rows (pose-major, then antenna) appended to the log's columns."""
    n_pose, n_ant = path.x.size, off.size
    lx, ly, lyaw = logged
    rep = lambda a: np.repeat(a, n_ant)  # noqa: E731 - pose column to row column
    cols["robot"].append(np.full(n_pose * n_ant, rid, dtype=object))
    cols["t"].append(rep(path.t))
    cols["x"].append(rep(lx))
    cols["y"].append(rep(ly))
    cols["yaw"].append(rep(lyaw))
    cols["antenna"].append(np.tile(np.array(ids, dtype=object), n_pose))
    cols["offset"].append(np.tile(off, n_pose))
    cols["rss_dbm"].append(rss.reshape(-1))
    cols["x_true"].append(rep(path.x))
    cols["y_true"].append(rep(path.y))
    cols["yaw_true"].append(rep(path.yaw))


def simulate_log(plan: PlanFile, emitter: Emitter, options: SimOptions = SimOptions(), *,
                 rng: np.random.Generator | int,
                 propagation: Propagation | None = None) -> dict[str, np.ndarray]:
    """Simulate the RSS log of every robot of ``plan`` for one emitter.

    Parameters
    ----------
    plan
        The plan, from :func:`geometry.planfile.load_plan`; its ``sensing`` gives the antenna
        kind and gain, its ``antenna_offsets`` the boresight offsets.
    emitter
        The emitter.
    options
        Noise, sensitivity, shadowing, dropouts, pose noise, laps, speeds.
    rng
        Integer seed or ``numpy.random.Generator``; see the module notes.
    propagation
        The model of the noise-free power, called once for all rows of the log (e.g. a
        :class:`studies.sim.raytrace.RayTracer`); None (default) is Friis.  Shadowing,
        noise, sensitivity and dropouts apply on top of either, with the same draws.

    Returns
    -------
    dict of str to ndarray
        Equal-length columns :data:`LOG_COLUMNS` (``robot`` and ``antenna`` as str arrays,
        ``rss_dbm`` NaN where nothing was received) followed by :data:`TRUTH_COLUMNS`, the
        true pose.  Rows ordered by robot (plan order), then time, then antenna: one row
        per (pose, antenna), ``laps · len(traverse(patrol)) · n_antennas`` rows per robot.

    Notes
    -----
    The model of a reading, the timing and the random streams are those of the module
    notes (:mod:`studies.sim.simulate`).

    Examples
    --------
    One omni robot on a 2 m triangle, an emitter 1 m from its centre:

    >>> from geometry import Patrol, Sensing, map_from_polygons
    >>> from geometry.planfile import PlanFile
    >>> world = map_from_polygons([[0, 0], [10, 0], [10, 10], [0, 10]])
    >>> plan = PlanFile(world, Sensing.default("omni"), ("r0",),
    ...                 (Patrol("tri", (5.0, 5.0), 0.0, 2.0),), ((0.0,),), "example")
    >>> log = simulate_log(plan, Emitter(5.0, 6.0), rng=0)
    >>> len(log["rss_dbm"]), list(log)[:4]
    (138, ['robot', 't', 'x', 'y'])
    >>> bool(np.all(np.diff(log["t"]) > 0))
    True
    """
    if not isinstance(options, SimOptions):
        raise InputError("simulate_log", "options", "a SimOptions", describe(options))
    if not isinstance(emitter, Emitter):
        raise InputError("simulate_log", "emitter", "an Emitter", describe(emitter))
    noise_rng, shadow_rng, drop_rng, pose_rng, head_rng = _streams(rng)
    omni = plan.sensing.antenna == "omni"
    gain = 0.0 if omni else float(plan.sensing.gain_dbi)
    field = (ShadowingField(options.shadowing_db, options.shadowing_corr_m, shadow_rng)
             if options.shadowing_db > 0 else None)
    paths = ([_drive_mission(plan, k, options, field) for k in range(len(plan.robot_ids))]
             if len(plan.phases) > 1 else
             [_drive(patrol, options, field) for patrol in plan.patrols])
    # The emitter's on/off chain is one process on the common clock.
    off_all = emitter_off(np.concatenate([p.t for p in paths]), options.dropout, drop_rng)

    offs = [np.asarray(offsets, dtype=float) for offsets in plan.antenna_offsets]
    powers: list[np.ndarray | None] = (
        [None] * len(paths) if propagation is None
        else _model_power(paths, offs, emitter, gain, propagation))

    cols: dict[str, list[np.ndarray]] = {k: [] for k in (*LOG_COLUMNS, *TRUTH_COLUMNS)}
    start = 0
    for rid, off, path, power in zip(plan.robot_ids, offs, paths, powers):
        silent = off_all[start:start + path.x.size]
        start += path.x.size
        rss = _readings(path, off, silent, emitter, gain, options, noise_rng, power)
        logged = _logged_pose(path, options, pose_rng, head_rng)
        _append_rows(cols, rid, antenna_ids(omni, off.size), off, path, rss, logged)
    out = {k: np.concatenate(v) for k, v in cols.items()}
    out["robot"] = out["robot"].astype(str)
    out["antenna"] = out["antenna"].astype(str)
    return out


def _num(v: float) -> str:
    """Shortest text that reads back as the same float; ``-0.0`` written as ``0.0``."""
    return repr(float(v) + 0.0)


def write_log(rows: Mapping[str, np.ndarray], path: str | os.PathLike[str]) -> Path:
    """Write a log as the contract CSV, atomically.

    Parameters
    ----------
    rows
        Columns as returned by :func:`simulate_log` (at least :data:`LOG_COLUMNS`; others
        are ignored).  NaN in ``rss_dbm`` is written as an empty field.
    path
        The CSV file; its folder is created if needed.

    Returns
    -------
    Path
        ``path``.  Floats are written in their shortest round-trip form, so a log reads
        back exactly and equal inputs give equal bytes.
    """
    missing = [c for c in LOG_COLUMNS if c not in rows]
    if missing:
        raise InputError("write_log", f"rows[{missing[0]!r}]", "a log column", "no such column")
    n = len(rows["robot"])
    for c in LOG_COLUMNS:
        if len(rows[c]) != n:
            raise InputError("write_log", f"rows[{c!r}]", f"{n} values", f"{len(rows[c])} values")
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(LOG_COLUMNS)
    robot, antenna = rows["robot"], rows["antenna"]
    t, x, y, yaw, off, rss = (np.asarray(rows[c], dtype=float)
                              for c in ("t", "x", "y", "yaw", "offset", "rss_dbm"))
    for i in range(n):
        writer.writerow((str(robot[i]), _num(t[i]), _num(x[i]), _num(y[i]), _num(yaw[i]),
                         str(antenna[i]), _num(off[i]),
                         "" if math.isnan(rss[i]) else _num(rss[i])))
    return atomic_write_text(path, buf.getvalue())
