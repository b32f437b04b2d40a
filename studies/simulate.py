"""The validation simulator's RSS log: drive every robot of a plan around its patrol and
record what its receiver hears, in the log format real robots write.

One call of :func:`simulate_log` drives each robot of a :class:`geometry.planfile.PlanFile`
``laps`` times around its patrol (clockwise from vertex 0, :func:`studies.traversal.traverse`:
by default a reading every 0.1 m along each edge, ends included, and every 5° while turning in
place at a vertex; ``edge_step_m`` and ``turn_step_rad`` change the steps) and returns one row per (pose, antenna).  :func:`write_log` writes the rows as the
DESIGN.md contract CSV ``robot,t,x,y,yaw,antenna,offset,rss_dbm``.

Model of one reading (the true pose drives the physics; the log may carry a noisy pose)::

    Pr = received_power_dbm(true pose, emitter, boresight = true yaw + offset)
       + shadowing(true x, y)                 # correlated log-normal, optional
       + N(0, noise_sigma_db²)                # receiver noise, one draw per row
    missing when Pr < sensitivity_dbm, at an antenna null (-inf) or while the emitter is off.

Timing
    All robots start at ``t = 0`` s.  Between consecutive readings the time grows by the
    distance driven over ``speed_mps`` plus the angle turned over ``turn_rate_rps``.  Where a
    pose repeats (the end of an edge is the start of the turn that follows, the end of a turn
    the start of the next edge, the end of a lap the start of the next) the robot reads again
    after one edge-sample period, ``edge_step_m / speed_mps`` (0.2 s by default), so ``t`` is
    strictly increasing per robot.

Shadowing
    A zero-mean Gaussian field in dB with an exponential correlation
    ``ρ(r) = exp(−r / shadowing_corr_m)`` (the Gudmundson model), standard deviation
    ``shadowing_db``, built as a sum of :data:`SHADOWING_FEATURES` cosines with random
    wave vectors (random Fourier features, :class:`ShadowingField`).  One field per call:
    the same for every robot and lap, since it is the environment.

Dropouts (a transient emitter)
    The emitter switches between on and off as a two-state continuous-time Markov chain:
    off-runs last :data:`DROPOUT_MEAN_OFF_S` (2 s) on average, on-runs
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

import numpy as np

from geometry.errors import InputError, describe
from geometry.planfile import PlanFile
from geometry.atomic import atomic_write_text

from .rf import received_power_dbm, wavelength, wrap_angle
from .traversal import DEFAULT_EDGE_STEP, DEFAULT_TURN_STEP, traverse

__all__ = [
    "LOG_COLUMNS",
    "TRUTH_COLUMNS",
    "DROPOUT_MEAN_OFF_S",
    "SHADOWING_FEATURES",
    "Emitter",
    "SimOptions",
    "ShadowingField",
    "emitter_off",
    "simulate_log",
    "write_log",
]

#: The contract columns of an RSS log, in file order.
LOG_COLUMNS = ("robot", "t", "x", "y", "yaw", "antenna", "offset", "rss_dbm")
#: Extra columns :func:`simulate_log` returns (not written): the true pose of each row.
TRUTH_COLUMNS = ("x_true", "y_true", "yaw_true")

#: Mean length of the emitter's silent runs, seconds.
DROPOUT_MEAN_OFF_S = 2.0
#: Number of cosines in the shadowing field.
SHADOWING_FEATURES = 1024

_N_STREAMS = 5  # noise, shadowing, dropout, pose, heading
_CHUNK = 4096  # positions per block when evaluating the shadowing field


def _finite(owner: str, name: str, value: float, *, low: float | None = None,
            strict: bool = False, high: float | None = None, high_strict: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(owner, name, "a finite number", describe(value)) from None
    words = "a finite number"
    if low is not None:
        words += f" {'>' if strict else '>='} {low:g}"
    if high is not None:
        words += f" and {'<' if high_strict else '<='} {high:g}"
    bad = not math.isfinite(v)
    if low is not None and not bad:
        bad = v <= low if strict else v < low
    if high is not None and not bad:
        bad = v >= high if high_strict else v > high
    if bad or isinstance(value, bool):
        raise InputError(owner, name, words, describe(value))
    return v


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
    """

    x: float
    y: float
    pt_dbm: float = 25.0
    freq_hz: float = 1.4e9

    def __post_init__(self) -> None:
        for name in ("x", "y", "pt_dbm"):
            object.__setattr__(self, name, _finite("emitter", name, getattr(self, name)))
        object.__setattr__(self, "freq_hz",
                           _finite("emitter", "freq_hz", self.freq_hz, low=0.0, strict=True))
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
        a mean off-run of :data:`DROPOUT_MEAN_OFF_S` seconds.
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
        o = "options"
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
            object.__setattr__(self, name, _finite(o, name, getattr(self, name), **kw))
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
        raise InputError("rng", "", "a numpy Generator or an integer seed >= 0", describe(rng))
    return [np.random.default_rng(s) for s in seq.spawn(_N_STREAMS)]


# --------------------------------------------------------------------------- shadowing


class ShadowingField:
    """A stationary Gaussian-like random field in dB with exponential correlation.

    ``f(p) = σ·√(2/M)·Σ_j cos(k_j·p + φ_j)`` with ``φ_j`` uniform in [0, 2π) and wave
    vectors ``k_j`` drawn from the spectral density of ``exp(−r/ℓ)`` in the plane, a
    bivariate Cauchy law: ``k = z/(ℓ·|g|)``, ``z ~ N(0, I₂)``, ``g ~ N(0, 1)``.  Then
    ``E f = 0``, ``Var f = σ²`` at every point and ``corr(f(p), f(p + r)) → exp(−|r|/ℓ)``
    as M grows (error about 1/√M).  Since each cosine averages ``1/2`` when squared, the
    spatial standard deviation of one field over a region much larger than ℓ is σ too.
    Evaluating it costs ``O(M)`` per position, with no grid and no matrix factorisation.

    Parameters
    ----------
    sigma_db
        Standard deviation, dB, >= 0.
    corr_m
        Correlation length ℓ, metres, > 0.
    rng
        Generator (or seed) of the wave vectors and phases.
    n_features
        M, the number of cosines.
    """

    def __init__(self, sigma_db: float, corr_m: float, rng: np.random.Generator | int,
                 n_features: int = SHADOWING_FEATURES) -> None:
        self.sigma_db = _finite("shadowing", "sigma_db", sigma_db, low=0.0)
        self.corr_m = _finite("shadowing", "corr_m", corr_m, low=0.0, strict=True)
        if int(n_features) < 1:
            raise InputError("shadowing", "n_features", "an integer >= 1", describe(n_features))
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        m = int(n_features)
        z = gen.standard_normal((m, 2))
        g = np.abs(gen.standard_normal(m))
        g = np.maximum(g, np.finfo(float).tiny)
        self.wavevectors = z / (self.corr_m * g[:, None])
        self.phases = gen.uniform(0.0, 2.0 * np.pi, m)
        self._amp = self.sigma_db * math.sqrt(2.0 / m)

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """Field values (dB) at positions ``xy`` of shape ``(..., 2)``."""
        p = np.asarray(xy, dtype=float)
        flat = p.reshape(-1, 2)
        out = np.empty(flat.shape[0])
        for c0 in range(0, flat.shape[0], _CHUNK):
            arg = flat[c0:c0 + _CHUNK] @ self.wavevectors.T + self.phases
            out[c0:c0 + _CHUNK] = self._amp * np.cos(arg).sum(axis=1)
        return out.reshape(p.shape[:-1])


# --------------------------------------------------------------------------- dropouts


def emitter_off(times: np.ndarray, dropout: float, rng: np.random.Generator,
                mean_off_s: float = DROPOUT_MEAN_OFF_S) -> np.ndarray:
    """Whether a transient emitter is silent at each time.

    A two-state continuous-time Markov chain started in its stationary state at ``t = 0``:
    exponential off-runs of mean ``mean_off_s`` and on-runs of mean
    ``mean_off_s·(1 − dropout)/dropout``, so it is off a fraction ``dropout`` of the time.

    Parameters
    ----------
    times
        Times (s), >= 0, any shape and order.
    dropout
        Fraction of the time off, in [0, 1); 0 draws nothing and returns all False.
    rng
        Generator of the chain.
    mean_off_s
        Mean off-run, seconds, > 0.

    Returns
    -------
    ndarray of bool
        True where the emitter is off, same shape as ``times``.
    """
    t = np.asarray(times, dtype=float)
    p = _finite("dropout", "dropout", dropout, low=0.0, high=1.0)
    if p == 0.0 or t.size == 0:
        return np.zeros(t.shape, dtype=bool)
    mean_off = _finite("dropout", "mean_off_s", mean_off_s, low=0.0, strict=True)
    mean_on = mean_off * (1.0 - p) / p
    t_end = float(t.max())
    off0 = bool(rng.random() < p)
    # Alternating run lengths, first run in the initial state; with exponential runs the
    # first one needs no length-biasing (memoryless), so this is the stationary chain.
    means = np.array([mean_off, mean_on]) if off0 else np.array([mean_on, mean_off])
    ends: list[np.ndarray] = []
    reached = 0.0
    batch = max(16, 2 * int(t_end / (mean_on + mean_off)) + 16)
    while reached <= t_end:
        runs = rng.exponential(1.0, size=2 * batch) * np.tile(means, batch)
        block = reached + np.cumsum(runs)
        ends.append(block)
        reached = float(block[-1])
    boundary = np.concatenate(ends)
    run = np.searchsorted(boundary, t, side="right")  # index of the run holding each time
    return (run % 2 == 0) == off0


# --------------------------------------------------------------------------- the log


def _timestamps(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, options: SimOptions) -> np.ndarray:
    step = np.hypot(np.diff(x), np.diff(y)) / options.speed_mps
    step = step + np.abs(np.asarray(wrap_angle(np.diff(yaw)))) / options.turn_rate_rps
    settle = options.edge_step_m / options.speed_mps
    step = np.where(step <= 1e-12, settle, step)
    return np.concatenate([[0.0], np.cumsum(step)])


def _antenna_ids(omni: bool, n: int) -> list[str]:
    return ["omni"] if omni else [f"a{i}" for i in range(n)]


def simulate_log(plan: PlanFile, emitter: Emitter, options: SimOptions = SimOptions(), *,
                 rng: np.random.Generator | int) -> dict[str, np.ndarray]:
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

    Returns
    -------
    dict of str to ndarray
        Equal-length columns :data:`LOG_COLUMNS` (``robot`` and ``antenna`` as str arrays,
        ``rss_dbm`` NaN where nothing was received) followed by :data:`TRUTH_COLUMNS`, the
        true pose.  Rows ordered by robot (plan order), then time, then antenna: one row
        per (pose, antenna), ``laps · len(traverse(patrol)) · n_antennas`` rows per robot.
    """
    if not isinstance(options, SimOptions):
        raise InputError("options", "", "a SimOptions", describe(options))
    if not isinstance(emitter, Emitter):
        raise InputError("emitter", "", "an Emitter", describe(emitter))
    noise_rng, shadow_rng, drop_rng, pose_rng, head_rng = _streams(rng)
    omni = plan.sensing.antenna == "omni"
    gain = 0.0 if omni else float(plan.sensing.gain_dbi)
    field = (ShadowingField(options.shadowing_db, options.shadowing_corr_m, shadow_rng)
             if options.shadowing_db > 0 else None)

    per_robot = []
    for rid, patrol, offsets in zip(plan.robot_ids, plan.patrols, plan.antenna_offsets):
        poses = traverse(patrol, edge_step=options.edge_step_m, turn_step=options.turn_step_rad)
        x = np.tile(poses.x, options.laps)
        y = np.tile(poses.y, options.laps)
        yaw = np.tile(poses.yaw, options.laps)
        t = _timestamps(x, y, yaw, options)
        # Every lap drives the same true positions: evaluate the field once per lap.
        shadow = (np.tile(field(poses.xy), options.laps) if field is not None
                  else np.zeros_like(x))
        per_robot.append((rid, np.asarray(offsets, dtype=float), x, y, yaw, t, shadow))

    # The emitter's on/off chain is one process on the common clock.
    all_t = np.concatenate([r[5] for r in per_robot])
    off_all = emitter_off(all_t, options.dropout, drop_rng)

    cols: dict[str, list[np.ndarray]] = {k: [] for k in (*LOG_COLUMNS, *TRUTH_COLUMNS)}
    start = 0
    for rid, off, x, y, yaw, t, shadow in per_robot:
        n_pose, n_ant = x.size, off.size
        silent = off_all[start:start + n_pose]
        start += n_pose
        xy = np.stack([x, y], axis=-1)
        power = received_power_dbm(xy[:, None, :], np.array([emitter.x, emitter.y]),
                                   pt_dbm=emitter.pt_dbm, freq_hz=emitter.freq_hz,
                                   boresight=yaw[:, None] + off[None, :], gain_dbi=gain)
        power = np.broadcast_to(np.asarray(power, dtype=float), (n_pose, n_ant)).copy()
        power += shadow[:, None]
        if options.noise_sigma_db > 0:
            power += noise_rng.normal(0.0, options.noise_sigma_db, size=power.shape)
        with np.errstate(invalid="ignore"):
            lost = ~np.isfinite(power) | (power < options.sensitivity_dbm) | silent[:, None]
        rss = np.where(lost, np.nan, power)

        lx, ly, lyaw = x, y, yaw
        if options.pose_noise_m > 0:
            d = pose_rng.normal(0.0, options.pose_noise_m, size=(n_pose, 2))
            lx, ly = x + d[:, 0], y + d[:, 1]
        if options.heading_noise_rad > 0:
            lyaw = np.asarray(wrap_angle(yaw + head_rng.normal(0.0, options.heading_noise_rad,
                                                               size=n_pose)))

        rep = lambda a: np.repeat(a, n_ant)  # noqa: E731 - pose column to row column
        cols["robot"].append(np.full(n_pose * n_ant, rid, dtype=object))
        cols["t"].append(rep(t))
        cols["x"].append(rep(lx))
        cols["y"].append(rep(ly))
        cols["yaw"].append(rep(lyaw))
        cols["antenna"].append(np.tile(np.array(_antenna_ids(omni, n_ant), dtype=object), n_pose))
        cols["offset"].append(np.tile(off, n_pose))
        cols["rss_dbm"].append(rss.reshape(-1))
        cols["x_true"].append(rep(x))
        cols["y_true"].append(rep(y))
        cols["yaw_true"].append(rep(yaw))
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
        raise InputError("rows", missing[0], "a log column", "no such column")
    n = len(rows["robot"])
    for c in LOG_COLUMNS:
        if len(rows[c]) != n:
            raise InputError("rows", c, f"{n} values", f"{len(rows[c])} values")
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
