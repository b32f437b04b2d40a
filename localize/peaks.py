"""Bearing lines from the RSS profiles of patrol runs: the paper's raw maximum, and a
model-based peak estimate that survives receiver noise and flat profiles.

A *run* (:class:`localize.segments.Run`) is one patrol element driven once: an edge, or a
turn in place at a vertex, for one antenna.  Runs of later laps over the same element and
antenna share a ``group`` id.  Both estimators here work per group (all laps of an element
and antenna together); with one lap a group is one run, which is the paper's setting.

Lines (:class:`BearingLine`) follow the paper's construction:

* omni edge: perpendicular to the edge, through the point of the edge where the RSS peaks;
* directional edge: along the boresight ``heading + offset``, through the point of the edge
  where the emitter crosses the boresight;
* directional turn: through the vertex (the run's apex), along the boresight at which the
  RSS peaks.

The paper estimator (:func:`paper_lines`)
    The strongest reading of the group (the first one, in run then time order, on ties);
    no line when the first or the last reading of a run attains the maximum, counted by
    position in the run with missing readings included (so a maximum next to a gap at the
    end of an edge still counts as interior).  Ties matter: the robot reads again at a
    vertex before it turns, and when the segmentation gives that repeated pose to the
    edge (it can, at fine turn steps), the vertex reading is no longer the last by
    position while the repeat, equal to it in a noise-free log, is; a receiver that
    reports whole dBm gives plateaus that reach the end the same way.  Over several laps
    the maximum is taken over the union of the laps' readings, the natural extension of
    "the maximum of the edge".  The line passes through the logged pose of that reading (the run's apex
    for a turn) with direction: run heading + π/2 (omni edges), logged yaw + antenna offset
    (directional).  Weight 1.0, ``sigma_m`` NaN.

The robust estimator (:func:`robust_lines`)
    Fits the free-space physical model of the profile by nonlinear least squares
    (``scipy.optimize.least_squares``, soft-L1 loss with a 3σ scale, analytic Jacobian,
    at most 100 evaluations).  ``P0`` below is a free level that absorbs the
    unknown transmit power, wavelength and peak gain.  With ``s`` the position along the
    edge (projection of the logged pose on the run heading through the mean pose) and
    ``β`` the boresight angle (logged yaw + offset, unwrapped):

    omni edge, parameters ``(P0, s0, d)``::

        RSS(s) = P0 − 10·log10((s − s0)² + d²)

      (Friis with the emitter at perpendicular distance ``d`` from the foot ``s0``),
      started from the maximum of a Gaussian-kernel smooth (bandwidth 0.5 m) and its 3 dB
      half-width (= d).

    directional edge, parameters ``(P0, s_c, ρ)``; the emitter is at
    ``E = o + s_c·u + ρ·b`` (``u`` the heading, ``b`` the boresight unit vector)::

        RSS_i = P0 − 20·log10|E − p_i| + 20·log10|sinc(G·θ_i)|,
        θ_i = angle(E − p_i) − boresight,    G = 10^(gain_dbi/10)

      i.e. the full Friis + sinc² model, which also removes the bias of the raw maximum
      towards the emitter's foot (the path-loss slope across the lobe).  Only the main
      lobe is fitted.  Its readings are found from the data: contiguous readings around the
      strongest one (no gap over 2.5 spacings) within 15 dB of it, stopping where the
      profile rises 3 dB again (past a null).  The start is the best point of a grid over
      the lobe's extent × ρ ∈ [0.1, 300] m (P0 profiled out), since ρ, which sets the lobe
      width, trades off against P0 and a local fit finds false minima.  Readings the fit
      then puts beyond ``|G·θ| ≤ lobe_window`` are dropped and the fit redone once.

    directional turn, parameters ``(P0, β_e)``; the range is constant during the turn::

        RSS_i = P0 + 20·log10|sinc(G·(β_i − β_e))|

      on the readings with ``|G·(β_i − β_e)| ≤ lobe_window`` at the current estimate (from
      the strongest reading, re-selected until stable, at most 5 rounds).

    Standard errors come from the Jacobian at the solution, ``cov = σ̂²·(JᵀJ)⁻¹``, with the
    residual variance pooled with the nominal receiver noise as a prior worth
    ``PRIOR_DOF`` readings: ``σ̂² = (Σr² + ν₀·noise_db²)/(n − p + ν₀)`` (so fits on a handful
    of readings neither claim a tiny error nor fail), then multiplied by ``(1 + ρ)/(1 − ρ)``
    for the lag-1 correlation ρ of the residuals in reading order (clipped to [0, 0.9];
    at least 8 readings): misfit that moves a stretch of the profile together, such as
    correlated shadowing, holds fewer independent readings than its count.  The same σ̂²
    scales the likelihood-ratio test below, so shadowing bumps are also less often taken
    for peaks.

    **Expected shadowing** (``PeakOptions.shadowing_db`` σ_s > 0, off by default).  A
    field smooth over the main lobe tilts it and moves the fitted peak while the residuals
    stay white, which neither σ̂² nor ρ can see.  Edge fits then add the field's
    linearised effect, ``A·K·Aᵀ`` with ``A = (JᵀJ)⁻¹Jᵀ`` and ``K_ij = σ_s²·exp(−|p_i −
    p_j|/ℓ)`` over the fitted readings' logged positions (readings repeated on later laps
    share the field, so laps do not average it away).  The part of the field common to
    all readings only moves the free level P0; a turn reads at one position, so turns are
    unchanged.  The fitted values are unchanged; their standard errors grow, and with them
    the lines' and range lines' σ, and the flat-profile and ``z_min`` tests see the larger
    errors, so a fit that only just passed them can be rejected.  On 120 simulated 12 m omni edges under a 1.5 dB,
    5 m field the standardized peak errors have a spread of 4.5 without it and 0.86 with
    it (``tests/test_peaks.py``).

    A group gives **no line** when it has too few readings for a fit: fewer than
    ``min_readings`` valid readings on an omni edge, fewer than 4 main-lobe readings on a
    directional edge.  A directional turn with fewer than 2 main-lobe readings (one, at the
    sensing limit) gets the **censored fallback**: the midpoint of the visible main-lobe
    readings with standard error ``2·(span + spacing)/√12`` (no line when one of them is
    the first or last reading of its run).  For edges this fallback was tried and dropped:
    on simulated protocol trials its omni lines erred by a median 5.7 m and its
    directional ones by 0.8 m, most of them beyond 3 claimed standard errors (at the
    sensitivity limit the few readings that clear it are scattered over the whole flat top
    of the profile, which for omni spans metres).

    Otherwise a group gives **no line** when: the fit fails or its Jacobian is singular; the
    fitted peak position (``s0``, ``s_c`` or ``β_e``) lies outside the run's extent (first to
    last reading, missing ones included), the case of a monotone profile whose peak lies
    beyond an end; the profile is flat, ``se ≥ extent/√12`` (the fit places the peak no
    better than "somewhere on the run", an emitter far from a short edge); or the peak lies
    less than ``z_min`` standard errors inside an end (default 0: inside is enough).  A
    rejected turn fit still gives the censored fallback's line when its visible stretch
    lies strictly inside the turn.  The
    default keeps near-end peaks: over simulated edges with the foot within 0.1–1 m of an
    end (and even just beyond it), the accepted lines have ``rms(error/se)`` of 0.4–1.3,
    i.e. their weights stay honest, while ``z_min = 1.645`` (a one-sided 5 % test) would
    drop up to 90 % of them.

    Edges must also pass a **likelihood-ratio test against a straight profile** (a line in
    dB, which holds flat and monotone profiles): ``LR = (RSS_straight − RSS_peak)/σ̂² ≥
    min_lr`` on the fitted readings.  The peak position is not defined under the null, so
    ``LR`` is not χ²(1); simulated on pure noise (flat profiles, 0.5 dB, 4–10 m edges) its
    95 % and 99 % quantiles are about 3 and 5–8, hence ``min_lr = 6``.  Without it 20–35 %
    of flat groups gave a spurious line, fitted to a noise bump, with a standard error far
    too small.  Real peaks score from tens to hundreds.

    Perpendicular uncertainty and weight, ``weight = 1/σ_perp²``, with the group's
    ``floor = hypot(sigma_floor_m, jitter)``: ``sigma_floor_m`` (1 cm) for model errors,
    and ``jitter`` the scatter of the logged positions about the run's own path
    (perpendicular to an edge, about the spot of a turn in place), which the RSS fit
    cannot see.  A log with exact poses keeps a 1 cm floor; one with 5 cm pose noise gets
    about 5 cm.  (A fixed 5 cm floor made the 95 % ellipses hold the truth in 98–100 % of
    the protocol's fixes, where the lines err by a median 2–4 cm; a fixed 1 cm floor
    raised the median error of the directional square scenario under the issue's hard
    conditions, 5 cm pose noise among them, from 2.68 m to 3.96 m.)

    * omni edge: the line's direction is exact (perpendicular to the edge); its offset is
      the error of ``s0``, so ``σ_perp² = se(s0)² + floor²`` everywhere on the line;
    * directional edge: the direction is exact (heading + offset); moving the crossing
      ``s_c`` by δ shifts the line by ``δ·|sin ψ|``: ``σ_perp² = (se(s_c)·|sin ψ|)² + floor²``;
    * directional turn: the anchor (the vertex) is exact up to the floor and the angle has
      standard error ``se(β_e)`` = :attr:`BearingLine.sigma_rad`; at distance ``r`` from the
      vertex ``σ_perp² = floor² + (r·se(β_e))²``.  The range is not observable from one
      turn, so the weight uses ``turn_range_m``; :class:`localize.solve.RobustSolver`
      re-weights such lines with the distance to its estimate.

    **Levels.**  Every edge fit of one log sees the same emitter, so all fits of one
    antenna kind share one level P0 (the RSS at 1 m on the boresight, parameter 0), up to
    shadowing.  A directional fit that took a sidelobe for the main lobe reports a level
    at least the first sidelobe's 13.3 dB lower; an omni fit whose fitted distance is far
    too short (a shadowing bump on the flat profile of a far emitter, taken for the peak)
    reports a level lower by 20·log10 of the ratio.  So an accepted edge fit whose P0 lies
    more than ``level_drop_db`` (10 dB) below the highest P0 among the log's accepted edge
    fits of its kind (omni, or directional) is rejected.  Measured on 50 simulated trials
    each under the issue's hard conditions (sensitivity −85 dBm, 1.5 dB shadowing), with
    "bad" a line that missed the truth by more than 5 claimed standard errors:

    ========================  ============  =============
    plan                      bad rejected  good rejected
    ========================  ============  =============
    directional sq×4          102/147       4/40
    directional hex×4         277/318       0/55
    omni tri×4                26/100        3/67
    omni hex×4                109/198       4/113
    ========================  ============  =============

    Under the protocol's conditions no good fit was rejected in any of them.  Turns are
    not checked: their level depends on the unknown range.

    **Sidelobes.**  A directional fit is rejected when a reading outside its fitted main
    lobe (``|G·θ| > 1``) is stronger than the sinc² sidelobe envelope ``1/(π·G·θ)²`` of
    that lobe plus ``sidelobe_margin_db``: the fitted lobe was itself a sidelobe (several
    lobes of similar strength heard, typically on a close pass).  On simulated protocol
    trials this removed most directional edge lines that missed the truth by more than 3
    claimed standard errors (8 % → 2 %).  Known limitation: a lone sidelobe, with the main
    lobe never heard (the boresight crosses the emitter beyond the end of the edge), looks
    like a weak main lobe; such a line is left to the robust solver's Huber loss and
    outlier rejection.

Weak lines (``robust_lines(..., weak=True)``)
    For each group the fit rejected but the paper's rule would use, the paper's line with
    a large standard deviation (omni edges 8 m, directional edges 1.3 m, turns 0.2 rad: the
    68th percentile of those lines' errors on simulated protocol trials).  They let the
    solver form an estimate wherever the paper would (its success rate).  With
    ``weak=True`` they are a **fallback**: added only when the fitted lines do not already
    hold two directions at least 15° apart (:data:`WEAK_FALLBACK_ANGLE`); ``weak="always"``
    adds them in every case.  The fallback matters where many groups are heard but few
    fit (sensitivity −85 dBm, shadowing): there dozens of raw-maximum lines, most of them
    several metres off, outvoted a handful of good fitted lines (median error of the
    directional square scenario under the issue's hard conditions, 50 trials: 6.47 m
    always, 0.34 m as a fallback), while at the protocol's −30 dBm the two agree.  On 100 protocol-like omni trials (4 hand-placed
    patrols on the paper map, real segmenter, one lap) the paper estimator succeeded in
    88 % with mean/median error 4.78/3.79 m; robust lines alone in 47 % with 0.31/0.11 m;
    robust plus weak lines (with the default :class:`localize.solve.RobustSolver`, which
    keeps the estimate inside the map) in 88 % with 2.26/0.51 m.  Directional: paper 96 %,
    0.44/0.29 m; robust 97 %, 0.06/0.02 m; robust plus weak 98 %, 0.05/0.02 m.

Range lines (``robust_lines(..., ranges=True)``)
    The edge fits also measure how far the emitter is: ``d`` (omni, its distance from the
    edge line; the width of the profile) and ``ρ`` (directional, its distance along the
    boresight from the crossing).  Each accepted edge fit then also gives a *range line*
    (``kind="range"``) through the emitter's fitted position, perpendicular to the
    bearing line, with standard deviation ``hypot(se, sigma_floor_m)`` from the same
    Jacobian.  On simulated protocol trials (σ = 0.5 dB) the omni ``d`` errs by a median
    3 % with ``rms(error/se)`` 1.1–1.3; the directional ``ρ`` by 1–3 %, its outliers
    (7–12 % beyond 3 se) almost all on fits whose bearing is off too.

    An omni edge cannot tell on which side of it the emitter is, so its range line has two
    anchors (``point`` and ``mirror``).  The side is taken from the log when its RSS levels
    decide it: free-space loss predicts every omni reading of the log up to one common
    level, and the side whose position fits them worse by :data:`SIDE_LEVEL_MARGIN` (in
    noise variances, residuals truncated at 3σ) is dropped; otherwise the solver chooses
    (:func:`localize.solve.choose_sides`) or drops the range.  Range lines are not
    bearing lines: they never count towards the paper's "two lines" of a success.

``localize`` imports only ``geometry`` from this project; the log and run objects are used
by attribute (``log.x``, ``run.rows``, …), see :mod:`localize.logs` and
:mod:`localize.segments`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from geometry.errors import InputError, describe, real_number
from geometry.observations import angular_spread
from geometry.sensing import DEFAULT_DIRECTIONAL_GAIN_DBI

__all__ = [
    "WEAK_SIGMA_M",
    "WEAK_SIGMA_RAD",
    "BearingLine",
    "PeakFit",
    "PeakOptions",
    "LOSSES",
    "PRIOR_DOF",
    "paper_lines",
    "robust_lines",
    "fit_peaks",
]

#: Pseudo-readings of the nominal noise pooled into each fit's residual variance.
PRIOR_DOF = 3.0

_DB20 = 20.0 / math.log(10.0)  # d(20·log10 x)/d(ln x)
_DB10 = 10.0 / math.log(10.0)
_TINY_SINC = 1e-6  # |sinc| floor inside the fits (−120 dB), keeps logs finite off the lobe
_X3DB = 0.4429  # sinc²(x) = 1/2
_MAX_NFEV = 100  # least_squares evaluations per fit
_CENSORED_INFLATION = 2.0  # on the uniform-law standard error of the censored midpoint


@dataclass(frozen=True)
class BearingLine:
    """A bearing line: the emitter lies on it, up to ``sigma``.

    Attributes
    ----------
    point
        ``(x0, y0)`` a point of the line (its anchor), metres, map frame.
    direction
        Direction φ of the line, radians in ``[-π, π)`` (φ and φ + π are the same line).
    weight
        ``1/σ_perp²`` (m⁻²), σ_perp the standard deviation of the line's perpendicular
        offset near the emitter; 1.0 for the paper estimator.
    sigma_m
        Perpendicular standard deviation at the anchor (foot) region, metres; NaN for the
        paper estimator.
    robot, group, kind, antenna
        Where the line comes from: robot id, run group, ``"edge"`` or ``"turn"``, antenna id.
    sigma_rad
        Standard error of the direction, radians: 0.0 for lines whose direction is known
        exactly (edges), > 0 for turn lines (their σ_perp grows with the distance from the
        anchor), NaN for the paper estimator.  An addition to the brief's fields, with a
        default, so that the solver can re-weight angular lines.
    mirror
        For a **range line** (``kind == "range"``, see :func:`robust_lines`): the anchor of
        the same line on the other side of the edge, since an omni profile tells how far
        the emitter is from the edge but not on which side; None for bearing lines.
    """

    point: tuple[float, float]
    direction: float
    weight: float
    sigma_m: float
    robot: str
    group: int
    kind: str
    antenna: str
    sigma_rad: float = math.nan
    mirror: tuple[float, float] | None = None

    def sigma_at(self, distance: float) -> float:
        """Perpendicular standard deviation at ``distance`` metres from the anchor: the
        anchor's ``sigma_m`` combined with ``distance·sigma_rad`` (NaN parts count as 0)."""
        s0 = 0.0 if math.isnan(self.sigma_m) else self.sigma_m
        sr = 0.0 if math.isnan(self.sigma_rad) else self.sigma_rad
        return math.hypot(s0, distance * sr)


@dataclass(frozen=True)
class PeakFit:
    """Diagnostics of one group's robust peak fit (:func:`fit_peaks`).

    Attributes
    ----------
    robot, group, kind, antenna
        The group.
    line
        The bearing line, or None when rejected.
    reason
        ``"ok"`` or why the group gave no line.
    n_readings
        Valid readings in the group (all laps).
    n_fit
        Readings used by the final fit (the main-lobe window for directional antennas).
    peak
        Fitted peak position: ``s0``/``s_c`` along the edge (m, from the mean pose) or the
        boresight angle ``β_e`` (rad); NaN when no fit was made.
    peak_se
        Its standard error.
    z
        Smallest distance of the peak from an end of the run, in standard errors.
    params
        All fitted parameters: ``(P0, s0, d)``, ``(P0, s_c, ρ)`` or ``(P0, β_e)``; empty when
        no fit was made.
    rms_db
        Root-mean-square residual of the fit, dB.
    params_se
        Standard errors of ``params`` (from the Jacobian, as ``peak_se``); empty when no
        covariance was formed.
    floor_m
        The group's floor on line standard deviations, metres: ``sigma_floor_m``
        combined with the scatter of the logged poses about the run's path (NaN when no
        line was made).
    """

    robot: str
    group: int
    kind: str
    antenna: str
    line: BearingLine | None
    reason: str
    n_readings: int = 0
    n_fit: int = 0
    peak: float = math.nan
    peak_se: float = math.nan
    z: float = math.nan
    params: tuple[float, ...] = ()
    rms_db: float = math.nan
    params_se: tuple[float, ...] = ()
    floor_m: float = math.nan


# --------------------------------------------------------------------------- groups


def _wrap(a: float | np.ndarray) -> Any:
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def _circ_mean(a: np.ndarray) -> float:
    return float(math.atan2(float(np.mean(np.sin(a))), float(np.mean(np.cos(a)))))


def _is_omni(antenna: str) -> bool:
    return str(antenna) == "omni"


class _Group:
    """The runs of one (robot, kind, antenna, group), their rows concatenated."""

    def __init__(self, key: tuple[str, str, str, int]) -> None:
        self.robot, self.kind, self.antenna, self.group = key
        self.runs: list[Any] = []
        self._jitter: float | None = None

    def finish(self, log: Any) -> "_Group":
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
        return _is_omni(self.antenna)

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

    def floor(self, st: "PeakOptions") -> float:
        """The group's line floor: ``hypot(sigma_floor_m, pose jitter)``."""
        return math.hypot(st.sigma_floor_m, self.pose_jitter())

    def offset(self) -> float:
        vals = [float(getattr(r, "offset", math.nan)) for r in self.runs]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            return float(vals[0])
        return float(np.median(self.offset_rows)) if self.offset_rows.size else 0.0

    def run_heading(self, k: int) -> float:
        run = self.runs[k]
        h = getattr(run, "heading", None)
        if h is not None and math.isfinite(float(h)):
            return float(h)
        m = self.run_id == k
        return _circ_mean(self.yaw[m]) if m.any() else 0.0

    def heading(self) -> float:
        hs = np.array([self.run_heading(k) for k in range(len(self.runs))])
        return _circ_mean(hs)

    def run_apex(self, k: int) -> tuple[float, float]:
        run = self.runs[k]
        a = getattr(run, "apex", None)
        if a is not None:
            ax, ay = (float(v) for v in a)
            if math.isfinite(ax) and math.isfinite(ay):
                return ax, ay
        m = self.run_id == k
        return float(np.mean(self.x[m])), float(np.mean(self.y[m]))

    def apex(self) -> tuple[float, float]:
        pts = np.array([self.run_apex(k) for k in range(len(self.runs))])
        return float(pts[:, 0].mean()), float(pts[:, 1].mean())


def _groups(log: Any, runs: Iterable[Any]) -> list[_Group]:
    groups: dict[tuple[str, str, str, int], _Group] = {}
    for run in runs:
        key = (str(run.robot), str(run.kind), str(run.antenna), int(run.group))
        if key not in groups:
            groups[key] = _Group(key)
        groups[key].runs.append(run)
    return [g.finish(log) for g in groups.values() if g.runs]


# --------------------------------------------------------------------------- paper


def paper_lines(log: Any, runs: Sequence[Any]) -> list[BearingLine]:
    """The paper's bearing lines: the raw RSS maximum of each edge (and turn, directional).

    Parameters
    ----------
    log
        An :class:`localize.logs.RssLog` (arrays ``x, y, yaw, offset, rss``; NaN = missing).
    runs
        Its runs (:class:`localize.segments.Run`), any order; runs sharing
        ``(robot, kind, antenna, group)`` (laps) are merged.

    Returns
    -------
    list of BearingLine
        One line per group whose maximum is not attained at the first or last reading of a
        run (see the module notes), in order of first appearance of the group; weight 1.0.
        Omni turns give no line.
    """
    lines: list[BearingLine] = []
    for g in _groups(log, runs):
        if g.omni and g.kind != "edge":
            continue
        if not g.valid.any():
            continue
        idx = np.flatnonzero(g.valid)
        j = int(idx[np.argmax(g.rss[idx])])  # first on ties
        top = idx[g.rss[idx] == g.rss[j]]
        if np.any((g.pos[top] == 0) | (g.pos[top] == g.length[top] - 1)):
            continue
        k = int(g.run_id[j])
        if g.omni:
            direction = g.run_heading(k) + math.pi / 2.0
            point = (float(g.x[j]), float(g.y[j]))
        else:
            direction = float(g.yaw[j] + g.offset_rows[j])
            point = g.run_apex(k) if g.kind == "turn" else (float(g.x[j]), float(g.y[j]))
        lines.append(BearingLine(point=point, direction=float(_wrap(direction)), weight=1.0,
                                 sigma_m=math.nan, robot=g.robot, group=g.group,
                                 kind=g.kind, antenna=g.antenna))
    return lines


# --------------------------------------------------------------------------- models


def _log_sinc_db(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``20·log10|sinc x|`` (floored at −120 dB) and its derivative in x."""
    s = np.abs(np.sinc(x))
    val = _DB20 * np.log(np.maximum(s, _TINY_SINC))
    small = np.abs(x) < 1e-4
    px = np.pi * x
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(small, -(np.pi**2) * x / 3.0, np.pi / np.tan(px) - 1.0 / x)
    d = np.where(s <= _TINY_SINC, 0.0, d)
    return val, _DB20 * d


def _smoothed_argmax(s: np.ndarray, y: np.ndarray, bandwidth: float) -> tuple[int, np.ndarray]:
    """Index of the maximum of a Gaussian-kernel (Nadaraya–Watson) smooth of y(s)."""
    w = np.exp(-0.5 * ((s[:, None] - s[None, :]) / bandwidth) ** 2)
    ys = (w @ y) / w.sum(axis=1)
    return int(np.argmax(ys)), ys


def _half_width(s: np.ndarray, ys: np.ndarray, i: int, drop_db: float) -> float:
    """Distance from s[i] to the nearest position where the smooth is ``drop_db`` lower
    (NaN when it never drops that far)."""
    low = ys < ys[i] - drop_db
    if not low.any():
        return math.nan
    return float(np.min(np.abs(s[low] - s[i])))


def _pooled_sigma2(resid: np.ndarray, n_params: int, noise_db: float) -> float:
    dof = resid.size - n_params
    return float((np.sum(resid**2) + PRIOR_DOF * noise_db**2) / (max(dof, 0) + PRIOR_DOF))


#: Largest lag-1 correlation of a fit's residuals taken into account.
_MAX_RHO = 0.9


def _correlation_inflation(resid: np.ndarray) -> float:
    """Variance factor ``(1 + ρ)/(1 − ρ)`` for residuals with lag-1 correlation ``ρ``
    (in reading order, clipped to [0, 0.9]): correlated misfit, such as shadowing that
    moves a stretch of the profile together, carries fewer independent readings than
    its count."""
    r = np.asarray(resid, dtype=float)
    if r.size < 8:
        return 1.0
    r = r - r.mean()
    den = float(r @ r)
    if den <= 0:
        return 1.0
    rho = min(max(float(r[:-1] @ r[1:]) / den, 0.0), _MAX_RHO)
    return (1.0 + rho) / (1.0 - rho)


def _cov(jac: np.ndarray, sigma2: float) -> np.ndarray | None:
    jtj = jac.T @ jac
    try:
        ev = np.linalg.eigvalsh(jtj)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(ev)) or ev[0] <= 1e-12 * max(ev[-1], 1e-300):
        return None
    return sigma2 * np.linalg.inv(jtj)


def _shadowing_cov(jac: np.ndarray, positions: np.ndarray, st: "PeakOptions") -> np.ndarray:
    """The parameters' covariance from a correlated shadowing field at the readings:
    ``A·K·Aᵀ`` with ``A = (JᵀJ)⁻¹Jᵀ`` (the fit's linearised map from readings to
    parameters) and ``K_ij = σ_s²·exp(−|p_i − p_j|/ℓ)``.  The part of the field common to
    all readings moves only the free level P0."""
    pos = np.asarray(positions, dtype=float)
    dist = np.hypot(pos[:, None, 0] - pos[None, :, 0], pos[:, None, 1] - pos[None, :, 1])
    k = st.shadowing_db**2 * np.exp(-dist / st.shadowing_corr_m)
    a = np.linalg.solve(jac.T @ jac, jac.T)
    return a @ k @ a.T


#: Losses of ``scipy.optimize.least_squares`` that :class:`PeakOptions` accepts.
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


@dataclass(frozen=True)
class PeakOptions:
    """Knobs of the robust peak fits (:func:`fit_peaks`, :func:`robust_lines`).

    Attributes
    ----------
    noise_db
        Nominal receiver noise standard deviation, dB, > 0: the loss scale (3σ) and the
        prior of the residual variance.
    gain_dbi
        Peak gain of the directional antennas, dBi, > 0 (the sinc² lobe width ``1/G``).
    z_min
        Required distance of the fitted peak from both ends of the run, in standard
        errors (0: strictly inside; 1.645: a one-sided 5 % test against a peak at or
        beyond an end).
    sigma_floor_m
        Added in quadrature to every line's perpendicular standard deviation, metres
        (model errors the fit does not see), together with the pose jitter of the
        group's runs (see the module notes).
    turn_range_m
        Nominal emitter distance used for the weight of turn lines, metres.
    min_readings
        Fewest valid readings for an omni edge fit (directional edges need 4 readings in
        the main lobe, turns 2, else the censored fallback).
    lobe_window
        Main-lobe half-width used by the directional fits, as ``|G·θ|``, in (0, 1) (1 is
        the null).
    loss
        ``scipy.optimize.least_squares`` loss (``"soft_l1"``, ``"huber"``, ``"linear"``, …).
    min_lr
        Smallest likelihood-ratio statistic of the peak model against a straight profile
        (edges; 0 disables the test).
    sidelobe_check, sidelobe_margin_db
        Reject a directional fit when a reading outside its main lobe exceeds the sinc²
        sidelobe envelope by more than the margin (dB).  Assumes the DESIGN.md pattern;
        switch it off for an antenna with strong back lobes.
    level_drop_db
        Largest drop (dB, > 0; ``inf`` switches the check off) of an edge fit's level P0
        below the highest among the log's edge fits of the same antenna kind (see the
        module notes, *Levels*).  The check assumes the robots' receivers agree in level
        to well within this margin; raise it, or switch it off, for a swarm whose
        receivers are calibrated differently.
    shadowing_db, shadowing_corr_m
        Expected log-normal shadowing of the environment: standard deviation (dB, >= 0;
        0, the default, assumes none) and correlation length (m, > 0) of a field
        ``ρ(r) = exp(−r/ℓ)`` over the reading positions.  A smooth field tilts a whole
        edge profile and moves its fitted peak while the residuals stay white, so the
        residual-based variance cannot see it; with ``shadowing_db > 0`` each edge fit's
        covariance adds the field's effect, ``(JᵀJ)⁻¹Jᵀ·K·J(JᵀJ)⁻¹`` with
        ``K_ij = σ_s²·exp(−|p_i − p_j|/ℓ)`` (see the module notes).

    Raises
    ------
    InputError
        A value outside the range given above (numbers must be finite and not bool, the
        other fields >= 0 unless stated; ``min_readings`` an integer >= 1; ``loss`` one of
        :data:`LOSSES`).
    """

    noise_db: float = 0.5
    gain_dbi: float = DEFAULT_DIRECTIONAL_GAIN_DBI
    z_min: float = 0.0
    sigma_floor_m: float = 0.01
    turn_range_m: float = 10.0
    min_readings: int = 8
    lobe_window: float = 0.85
    loss: str = "soft_l1"
    min_lr: float = 6.0
    sidelobe_check: bool = True
    sidelobe_margin_db: float = 3.0
    shadowing_db: float = 0.0
    shadowing_corr_m: float = 5.0
    level_drop_db: float = 10.0

    def __post_init__(self) -> None:
        # (field, lowest value, lowest excluded, infinity allowed)
        checks = (("noise_db", 0.0, True, False), ("gain_dbi", 0.0, True, False),
                  ("z_min", 0.0, False, False), ("sigma_floor_m", 0.0, False, False),
                  ("turn_range_m", 0.0, True, False), ("min_lr", 0.0, False, False),
                  ("sidelobe_margin_db", 0.0, False, False),
                  ("level_drop_db", 0.0, True, True), ("shadowing_db", 0.0, False, False),
                  ("shadowing_corr_m", 0.0, True, False))
        for name, low, strict, allow_inf in checks:
            object.__setattr__(self, name, real_number("options", name, getattr(self, name),
                                                       low=low, strict=strict,
                                                       allow_inf=allow_inf))
        object.__setattr__(self, "lobe_window",
                           real_number("options", "lobe_window", self.lobe_window, low=0.0,
                                       strict=True, high=1.0))
        mr = self.min_readings
        if isinstance(mr, (bool, np.bool_)) or not isinstance(mr, (int, np.integer)) or mr < 1:
            raise InputError("options", "min_readings", "an integer >= 1", describe(mr))
        object.__setattr__(self, "min_readings", int(mr))
        if self.loss not in LOSSES:
            raise InputError("options", "loss", "one of " + ", ".join(LOSSES),
                             describe(self.loss))
        if not isinstance(self.sidelobe_check, (bool, np.bool_)):
            raise InputError("options", "sidelobe_check", "True or False",
                             describe(self.sidelobe_check))
        object.__setattr__(self, "sidelobe_check", bool(self.sidelobe_check))

    @property
    def gain(self) -> float:
        """The directional peak gain, linear."""
        return 10.0 ** (float(self.gain_dbi) / 10.0)


def _reject(g: _Group, reason: str, **kw: Any) -> PeakFit:
    return PeakFit(g.robot, g.group, g.kind, g.antenna, None, reason, **kw)


def _interior(peak: float, se: float, lo: float, hi: float) -> float:
    """Smallest distance of ``peak`` from ``lo`` or ``hi`` in standard errors."""
    gap = min(peak - lo, hi - peak)
    if se > 0:
        return gap / se
    return math.inf if gap > 0 else -math.inf


def _spacing(g: _Group, coord: np.ndarray) -> float:
    """Median spacing of consecutive readings of a run along ``coord``."""
    steps = []
    for k in range(len(g.runs)):
        c = coord[g.run_id == k]
        if c.size > 1:
            steps.append(np.abs(np.diff(c)))
    d = np.concatenate(steps) if steps else np.empty(0)
    d = d[d > 1e-12]
    return float(np.median(d)) if d.size else 0.0


def _censored(g: _Group, coord: np.ndarray, build: Any, why: str,
              keep: np.ndarray | None = None) -> PeakFit:
    """The turn fallback for too few readings to fit: the midpoint of the visible stretch.

    Readings exist only where the profile clears the receiver sensitivity, a stretch
    centred (for a symmetric profile) on the peak.  Its midpoint is the estimate, with
    twice the standard error of a uniform law over the stretch widened by one reading
    spacing, ``2·(span + spacing)/√12`` (the factor 2 from simulation: which readings of a
    lobe top at the sensitivity clear it is random).  Like the paper's rule, no line when a
    valid reading is the first or last of its run.  ``keep`` (a mask over the valid
    readings) limits the stretch to the main lobe.
    """
    n = int(g.valid.sum())
    if n == 0:
        return _reject(g, "no readings")
    use = g.valid.copy()
    if keep is not None:
        use[np.flatnonzero(g.valid)[~keep]] = False
    at_end = use & ((g.pos == 0) | (g.pos == g.length - 1))
    if at_end.any():
        return _reject(g, f"{why}; a reading at an end of the run", n_readings=n)
    c = coord[use]
    lo, hi = float(c.min()), float(c.max())
    peak = 0.5 * (lo + hi)
    se = _CENSORED_INFLATION * (hi - lo + _spacing(g, coord)) / math.sqrt(12.0)
    if not se > 0:
        return _reject(g, f"{why}; no spacing", n_readings=n)
    line = build(peak, se)
    return PeakFit(g.robot, g.group, g.kind, g.antenna, line,
                   f"ok: midpoint of the visible stretch ({why})", n_readings=n,
                   n_fit=int(use.sum()),
                   peak=peak, peak_se=se)


def _or_censored(fit: PeakFit, g: _Group, coord: np.ndarray, build: Any,
                 keep: np.ndarray | None) -> PeakFit:
    """A rejected fit falls back on the censored midpoint when the visible stretch lies
    inside the run (a profile truncated by the sensitivity on both sides peaks inside)."""
    if fit.line is not None:
        return fit
    alt = _censored(g, coord, build, fit.reason, keep)
    return alt if alt.line is not None else fit


def _accept(g: _Group, st: PeakOptions, res: Any, build: Any, *, n: int, n_fit: int,
            lo: float, hi: float, straight: tuple[np.ndarray, np.ndarray] | None = None,
            positions: np.ndarray | None = None) -> PeakFit:
    """Standard error of the peak (parameter 1), the interior and flatness tests, and
    (with ``straight`` = the fitted readings' positions and values) the likelihood-ratio
    test against a straight profile, of a finished fit.  ``positions`` (the fitted
    readings' map positions, edges) adds the expected shadowing to the covariance."""
    p = res.x
    rms = float(np.sqrt(np.mean(res.fun**2)))
    sigma2 = _pooled_sigma2(res.fun, p.size, st.noise_db) * _correlation_inflation(res.fun)
    cov = _cov(res.jac, sigma2)
    if cov is not None and positions is not None and st.shadowing_db > 0:
        cov = cov + _shadowing_cov(res.jac, positions, st)
    common: dict[str, Any] = dict(n_readings=n, n_fit=n_fit, peak=float(p[1]),
                                  params=tuple(map(float, p)), rms_db=rms)
    if res.status < 0 or not np.all(np.isfinite(p)):
        return _reject(g, "fit failed", **common)
    # status 0 (the evaluation cap, a slow, ill-conditioned valley on few readings) is
    # kept: the tests below and the Jacobian's standard error still apply where it stopped.
    if cov is None:
        return _reject(g, "singular fit (peak not determined)", **common)
    se = float(math.sqrt(max(cov[1, 1], 0.0)))
    z = _interior(float(p[1]), se, lo, hi)
    common.update(peak_se=se, z=z,
                  params_se=tuple(float(math.sqrt(max(v, 0.0))) for v in np.diag(cov)))
    if not (lo < p[1] < hi):
        return _reject(g, "peak outside the run", **common)
    if se >= (hi - lo) / math.sqrt(12.0):
        return _reject(g, "flat profile: peak no better placed than anywhere on the run",
                       **common)
    if not z >= st.z_min:
        return _reject(g, f"peak not significantly interior (z = {z:.2f})", **common)
    if straight is not None and st.min_lr > 0:
        sx, sy = straight
        if sx.size >= 3 and np.ptp(sx) > 0:
            xc = sx - sx.mean()
            slope = float(xc @ (sy - sy.mean())) / float(xc @ xc)
            rss_line = float(np.sum((sy - sy.mean() - slope * xc) ** 2))
            lr = (rss_line - float(np.sum(res.fun**2))) / sigma2
            if not lr >= st.min_lr:
                return _reject(g, f"no significant peak (LR = {lr:.2f} against a straight "
                               "profile)", **common)
    return PeakFit(g.robot, g.group, g.kind, g.antenna, build(float(p[1]), se), "ok",
                   floor_m=g.floor(st), **common)


def _edge_builder(g: _Group, st: PeakOptions, o: np.ndarray, u: np.ndarray, direction: float,
                  sin_psi: float) -> Any:
    floor = g.floor(st)

    def build(peak: float, se: float) -> BearingLine:
        sigma = math.hypot(se * sin_psi, floor)
        foot = o + peak * u
        return BearingLine(point=(float(foot[0]), float(foot[1])),
                           direction=float(_wrap(direction)), weight=1.0 / sigma**2,
                           sigma_m=sigma, robot=g.robot, group=g.group, kind=g.kind,
                           antenna=g.antenna, sigma_rad=0.0)
    return build


def _edge_frame(g: _Group) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Heading, unit vector, origin (mean pose), positions and along-edge coordinates."""
    h = g.heading()
    u = np.array([math.cos(h), math.sin(h)])
    xy = np.stack([g.x, g.y], axis=-1)
    o = xy.mean(axis=0)
    return h, u, o, xy, (xy - o) @ u


def _fit_omni_edge(g: _Group, st: PeakOptions) -> PeakFit:
    h, u, o, xy, s_all = _edge_frame(g)
    build = _edge_builder(g, st, o, u, h + math.pi / 2.0, 1.0)
    lo, hi = float(s_all.min()), float(s_all.max())
    s, y = s_all[g.valid], g.rss[g.valid]
    n = int(s.size)
    if n < max(st.min_readings, 4):
        return _reject(g, f"too few readings ({n})", n_readings=n)
    length = max(hi - lo, 1e-3)
    i0, ys = _smoothed_argmax(s, y, bandwidth=max(0.5, 0.05 * length))
    w = _half_width(s, ys, i0, 3.0)
    bounds = ([-np.inf, lo - 2.0 * length, 0.02],
              [np.inf, hi + 2.0 * length, 10.0 * length + 100.0])
    d0 = float(np.clip(w if math.isfinite(w) else length, 0.1, bounds[1][2]))
    x0 = np.array([ys[i0] + _DB10 * math.log(d0 * d0), s[i0], d0])

    def fun(p: np.ndarray) -> np.ndarray:
        return p[0] - _DB10 * np.log((s - p[1]) ** 2 + p[2] ** 2) - y

    def jac(p: np.ndarray) -> np.ndarray:
        q = (s - p[1]) ** 2 + p[2] ** 2
        return np.stack([np.ones_like(s), 2.0 * _DB10 * (s - p[1]) / q,
                         -2.0 * _DB10 * p[2] / q], axis=-1)

    try:
        res = least_squares(fun, x0, jac=jac, bounds=bounds, loss=st.loss,
                            f_scale=3.0 * st.noise_db, x_scale="jac", max_nfev=_MAX_NFEV)
    except (ValueError, np.linalg.LinAlgError):
        return _reject(g, "fit failed", n_readings=n)
    return _accept(g, st, res, build, n=n, n_fit=n, lo=lo, hi=hi, straight=(s, y),
                   positions=xy[g.valid])


class _TooFew(Exception):
    pass


def _fit_windowed(fun_full: Any, jac_full: Any, x0: np.ndarray, window: Any, min_fit: int,
                  st: PeakOptions, bounds: tuple[Any, Any]) -> tuple[Any, np.ndarray]:
    """Fit on the main-lobe window, re-selecting the window until it is stable.

    Raises _TooFew when the window holds fewer than ``min_fit`` readings and ValueError
    when the fit fails."""
    sel = window(x0)
    res = None
    x = x0
    for _ in range(5):
        if int(sel.sum()) < min_fit:
            raise _TooFew(f"{int(sel.sum())} readings in the main lobe")
        m = sel.copy()
        res = least_squares(lambda p: fun_full(p)[m], x, jac=lambda p: jac_full(p)[m],
                            bounds=bounds, loss=st.loss, f_scale=3.0 * st.noise_db,
                            x_scale="jac", max_nfev=_MAX_NFEV)
        x = res.x
        new = window(x)
        if np.array_equal(new, sel):
            break
        sel = new
    if res is None:  # the loop above runs at least once; unreachable
        raise RuntimeError("the windowed fit never ran")
    return res, m


def _lobe_readings(s: np.ndarray, y: np.ndarray, i_peak: int, spacing: float,
                   drop_db: float = 15.0, rise_db: float = 3.0) -> np.ndarray:
    """The readings of the main lobe around reading ``i_peak``, found from the data.

    Walking away from the peak in ``s`` (both ways), a reading is kept while the readings
    are contiguous (no gap over 2.5 spacings, where readings are missing), within
    ``drop_db`` of the peak, and not rising again by ``rise_db`` over the lowest reading
    passed (beyond a null, a sidelobe).
    """
    order = np.argsort(s, kind="stable")
    pos = int(np.flatnonzero(order == i_peak)[0])
    keep = np.zeros(s.size, dtype=bool)
    keep[i_peak] = True
    top = float(y[i_peak])
    gap = 2.5 * spacing if spacing > 0 else np.inf
    for step in (-1, 1):
        j, low = pos, top
        while 0 <= j + step < order.size:
            a, b = order[j], order[j + step]
            v = float(y[b])
            if abs(float(s[b] - s[a])) > gap or v < top - drop_db or v > low + rise_db:
                break
            low = min(low, v)
            keep[b] = True
            j += step
    return keep


def _sidelobe_excess(y: np.ndarray, level: np.ndarray, x: np.ndarray, st: PeakOptions
                     ) -> str | None:
    """Why the fitted lobe cannot be the main lobe, or None.

    ``level`` is the fitted boresight level at each reading (P0 less the path loss) and
    ``x = G·θ``.  Outside the main lobe (``|x| > 1``) the sinc² pattern never exceeds its
    sidelobe envelope ``1/(π·x)²``; a reading stronger than the envelope plus
    ``sidelobe_margin_db`` means the fitted "main lobe" is a sidelobe (several lobes of
    similar strength were heard, e.g. on a close pass).
    """
    if not st.sidelobe_check:
        return None
    out = np.abs(x) > 1.0
    if not out.any():
        return None
    env = level[out] - _DB20 * np.log(np.pi * np.abs(x[out]))
    excess = float(np.max(y[out] - env))
    if excess > st.sidelobe_margin_db:
        return (f"a reading {excess:.1f} dB above the sidelobe envelope of the fitted lobe: "
                "the fitted lobe is a sidelobe")
    return None


def _fit_dir_edge(g: _Group, st: PeakOptions) -> PeakFit:
    h, u, o, xy, s_all = _edge_frame(g)
    psi = g.offset()
    sin_psi = abs(math.sin(psi))
    if sin_psi < 0.1:
        return _reject(g, "boresight along the edge: no lobe crossing")
    phi = h + psi
    b = np.array([math.cos(phi), math.sin(phi)])
    build = _edge_builder(g, st, o, u, phi, sin_psi)
    lo, hi = float(s_all.min()), float(s_all.max())
    pv_all, y_all = xy[g.valid], g.rss[g.valid]
    s_valid = s_all[g.valid]
    n = int(y_all.size)
    if n == 0:
        return _reject(g, "no readings")
    length = max(hi - lo, 1e-3)
    i_raw = int(np.argmax(y_all))
    lobe = _lobe_readings(s_valid, y_all, i_raw, _spacing(g, s_all))
    if int(lobe.sum()) < 4:
        return _reject(g, f"too few readings in the main lobe ({int(lobe.sum())})",
                       n_readings=n, n_fit=int(lobe.sum()))
    G = st.gain

    def parts(p: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        v = (o + p[1] * u + p[2] * b) - pv_all[m]
        r2 = np.maximum(np.einsum("ij,ij->i", v, v), 1e-12)
        x = G * _wrap(np.arctan2(v[:, 1], v[:, 0]) - phi)
        return v, r2, x

    def fit(m: np.ndarray, x0: np.ndarray) -> Any:
        y = y_all[m]

        def fun(p: np.ndarray) -> np.ndarray:
            _, r2, x = parts(p, m)
            val, _ = _log_sinc_db(x)
            return p[0] - _DB10 * np.log(r2) + val - y

        def jac(p: np.ndarray) -> np.ndarray:
            v, r2, x = parts(p, m)
            _, dx = _log_sinc_db(x)
            # d f / d v = −(20/ln10)·v/r² + G·f'(x)·(−v_y, v_x)/r²
            gv = (-_DB20 * v + (G * dx)[:, None] * np.stack([-v[:, 1], v[:, 0]], -1))
            gv = gv / r2[:, None]
            return np.stack([np.ones(v.shape[0]), gv @ u, gv @ b], axis=-1)

        return least_squares(fun, x0, jac=jac, bounds=bounds, loss=st.loss,
                             f_scale=3.0 * st.noise_db, x_scale="jac", max_nfev=_MAX_NFEV)

    # Start: the best (s_c, ρ) of a grid over the lobe's extent and 0.1–300 m, with P0 the
    # mean offset (ρ trades off against P0 and sets the lobe width: the fit alone finds
    # local minima).
    sl = s_valid[lobe]
    grid_s = np.linspace(float(sl.min()), float(sl.max()), 13)
    grid_r = np.geomspace(0.1, 300.0, 31)
    gs, gr = (v.reshape(-1) for v in np.meshgrid(grid_s, grid_r))
    e = o[None, :] + gs[:, None] * u[None, :] + gr[:, None] * b[None, :]
    v = e[:, None, :] - pv_all[lobe][None, :, :]
    xg = G * _wrap(np.arctan2(v[..., 1], v[..., 0]) - phi)
    model = _log_sinc_db(xg)[0] - _DB10 * np.log(np.maximum((v * v).sum(-1), 1e-12))
    off = (y_all[lobe][None, :] - model).mean(axis=1)
    cost = ((y_all[lobe][None, :] - model - off[:, None]) ** 2).sum(axis=1)
    k = int(np.argmin(cost))
    bounds = ([-np.inf, lo - 2.0 * length, 0.05], [np.inf, hi + 2.0 * length, 1000.0])
    x0 = np.array([float(off[k]), float(gs[k]), float(gr[k])])
    try:
        res = fit(lobe, x0)
        # Readings the fitted model puts beyond its main lobe are dropped, and the fit
        # redone once.
        inside = np.zeros_like(lobe)
        inside[lobe] = np.abs(parts(res.x, lobe)[2]) <= st.lobe_window
        if int(inside.sum()) >= 4 and not np.array_equal(inside, lobe):
            lobe = inside
            res = fit(lobe, res.x)
    except (ValueError, np.linalg.LinAlgError):
        return _reject(g, "fit failed", n_readings=n)
    _, r2_all, x_all = parts(res.x, np.ones(n, dtype=bool))
    side = _sidelobe_excess(y_all, float(res.x[0]) - _DB10 * np.log(r2_all), x_all, st)
    if side is not None:
        return _reject(g, side, n_readings=n, n_fit=int(lobe.sum()), peak=float(res.x[1]),
                       params=tuple(map(float, res.x)))
    return _accept(g, st, res, build, n=n, n_fit=int(lobe.sum()), lo=lo, hi=hi,
                   straight=(s_valid[lobe], y_all[lobe]), positions=pv_all[lobe])


def _fit_turn(g: _Group, st: PeakOptions) -> PeakFit:
    beta = g.yaw + g.offset_rows
    # Unwrap each run in time order, then bring each run next to the first one.
    ref = None
    for k in range(len(g.runs)):
        m = g.run_id == k
        if not m.any():
            continue
        bk = np.unwrap(beta[m])
        if ref is None:
            ref = float(np.mean(bk))
        else:
            bk = bk - 2.0 * np.pi * round((float(np.mean(bk)) - ref) / (2.0 * np.pi))
        beta[m] = bk
    apex = g.apex()
    floor = g.floor(st)

    def build(peak: float, se: float) -> BearingLine:
        sigma = math.hypot(floor, st.turn_range_m * se)
        return BearingLine(point=apex, direction=float(_wrap(peak)), weight=1.0 / sigma**2,
                           sigma_m=floor, robot=g.robot, group=g.group,
                           kind=g.kind, antenna=g.antenna, sigma_rad=se)

    lo, hi = float(beta.min()), float(beta.max())
    bv, y = beta[g.valid], g.rss[g.valid]
    n = int(y.size)
    if n < 2:
        return _censored(g, beta, build, f"{n} readings")
    G = st.gain
    i0 = int(np.argmax(y))
    b0 = float(bv[i0])

    def fun(p: np.ndarray) -> np.ndarray:
        val, _ = _log_sinc_db(G * (bv - p[1]))
        return p[0] + val - y

    def jac(p: np.ndarray) -> np.ndarray:
        _, dx = _log_sinc_db(G * (bv - p[1]))
        return np.stack([np.ones_like(bv), -G * dx], axis=-1)

    def window(p: np.ndarray) -> np.ndarray:
        return np.abs(G * (bv - p[1])) <= st.lobe_window

    x0 = np.array([float(y[i0]), b0])
    span = max(hi - lo, 1e-3)
    bounds = ([-np.inf, lo - span], [np.inf, hi + span])
    try:
        res, sel = _fit_windowed(fun, jac, x0, window, 2, st, bounds)
    except _TooFew as exc:
        keep = np.abs(G * (bv - bv[i0])) <= 1.0  # the main lobe, null to null
        return _censored(g, beta, build, str(exc), keep)
    except (ValueError, np.linalg.LinAlgError):
        return _reject(g, "fit failed", n_readings=n)
    side = _sidelobe_excess(y, np.full(n, float(res.x[0])), G * (bv - res.x[1]), st)
    if side is not None:
        return _reject(g, side, n_readings=n, n_fit=int(sel.sum()), peak=float(res.x[1]),
                       params=tuple(map(float, res.x)))
    keep = np.abs(G * (bv - bv[i0])) <= 1.0  # the main lobe, null to null
    return _or_censored(_accept(g, st, res, build, n=n, n_fit=int(sel.sum()), lo=lo, hi=hi),
                        g, beta, build, keep)


# --------------------------------------------------------------------------- robust


def fit_peaks(log: Any, runs: Sequence[Any], options: PeakOptions = PeakOptions()
              ) -> list[PeakFit]:
    """Robust peak fits of every group, accepted or not (diagnostics of
    :func:`robust_lines`, same parameters)."""
    if not isinstance(options, PeakOptions):
        raise InputError("options", "", "a PeakOptions", describe(options))
    st = options
    fits: list[PeakFit] = []
    for g in _groups(log, runs):
        if g.omni:
            if g.kind != "edge":
                continue
            fits.append(_fit_omni_edge(g, st))
        elif g.kind == "edge":
            fits.append(_fit_dir_edge(g, st))
        elif g.kind == "turn":
            fits.append(_fit_turn(g, st))
    return _level_check(fits, st)


def _level_check(fits: list[PeakFit], st: PeakOptions) -> list[PeakFit]:
    """Reject edge fits whose level P0 lies more than ``level_drop_db`` below the highest
    level of the log's accepted edge fits of the same antenna kind (omni or directional;
    see the module notes)."""
    if not math.isfinite(st.level_drop_db):
        return fits
    out = list(fits)
    for omni, why in ((False, "a sidelobe taken for the main lobe"),
                      (True, "a fitted distance far too short (a shadowing bump taken for "
                             "the peak)")):
        idx = [i for i, f in enumerate(fits) if f.line is not None and f.kind == "edge"
               and _is_omni(f.antenna) == omni and len(f.params) == 3]
        if len(idx) < 2:
            continue
        top = max(float(fits[i].params[0]) for i in idx)
        kind = "omni" if omni else "directional"
        for i in idx:
            drop = top - float(fits[i].params[0])
            if drop > st.level_drop_db:
                out[i] = replace(fits[i], line=None, reason=(
                    f"level {drop:.1f} {_LEVEL_MARK} {kind} edge fit: {why}"))
    return out


#: Marks the reason of a fit rejected by the level check.
_LEVEL_MARK = "dB below the log's strongest"


def robust_lines(log: Any, runs: Sequence[Any], options: PeakOptions = PeakOptions(), *,
                 weak: bool | str = False, ranges: bool = False) -> list[BearingLine]:
    """Bearing lines from model-fitted RSS peaks, one per group (laps merged).

    Parameters
    ----------
    log, runs
        As for :func:`paper_lines`.
    options
        The fits' knobs (:class:`PeakOptions`).
    weak
        ``True``: when the fitted lines do not hold two directions 15° apart, also return
        a **weak line** for each group the fit rejected but the paper's rule would use
        (raw maximum not at an end): the paper's line with a large standard deviation
        (:data:`WEAK_SIGMA_M`, :data:`WEAK_SIGMA_RAD`), so that the solver still forms an
        estimate where the paper would.  ``"always"``: add them whatever the fitted lines.
        Off by default (the brief: a monotone profile gives no line).

    Returns
    -------
    list of BearingLine
        Accepted lines in order of first appearance of their group.  See the module notes
        for the models, the rejection rules and the weights.
    """
    if weak not in (True, False, "always"):
        raise InputError("weak", "", "True, False or 'always'", describe(weak))
    fits = fit_peaks(log, runs, options)
    lines = [f.line for f in fits if f.line is not None]
    if weak and (weak == "always" or not _spread(lines)):
        # A group the level check rejected heard a sidelobe or a shadowing bump: its raw
        # maximum is no better.
        have = {(f.robot, f.group, f.kind, f.antenna) for f in fits
                if f.line is not None or _LEVEL_MARK in f.reason}
        for ln in paper_lines(log, runs):
            if (ln.robot, ln.group, ln.kind, ln.antenna) in have:
                continue
            lines.append(_weaken(ln, options.sigma_floor_m))
    if ranges:
        levels = _OmniLevels(log, options.noise_db)
        lines.extend(r for f in fits if (r := _range_line(f, levels)) is not None)
    return lines


#: Misfit margin (in units of the nominal noise variance) by which the RSS levels must
#: favour one side of an edge for a range line to be placed there without the solver.
SIDE_LEVEL_MARGIN = 25.0


class _OmniLevels:
    """The omni readings of a log, to tell which side of an edge an emitter is on.

    For a candidate emitter position E, free-space path loss predicts every omni reading
    up to one common level: ``RSS_i = P − 20·log10|E − p_i|``.  The misfit of E is the
    sum over all omni readings (all robots) of the truncated squared residual
    ``min(r_i², (3σ)²)/σ²`` with ``P`` the median offset; the two mirror candidates of a
    range line differ most at the readings far from the edge (the rest of the patrol,
    the other robots).
    """

    def __init__(self, log: Any, noise_db: float) -> None:
        rss = np.asarray(log.rss, dtype=float)
        omni = np.asarray(log.antenna).astype(str) == "omni"  # as _is_omni, vectorised
        m = omni & np.isfinite(rss)
        self.x = np.asarray(log.x, dtype=float)[m]
        self.y = np.asarray(log.y, dtype=float)[m]
        self.rss = rss[m]
        self.noise = max(float(noise_db), 1e-3)

    def misfit(self, e: np.ndarray) -> float:
        if self.rss.size == 0:
            return 0.0
        pred = -_DB10 * np.log(np.maximum((self.x - e[0]) ** 2 + (self.y - e[1]) ** 2, 1e-6))
        r = self.rss - pred
        r = r - float(np.median(r))
        cap = 3.0 * self.noise
        return float(np.sum(np.minimum(r * r, cap * cap))) / self.noise**2


#: Angle (rad) by which two fitted lines must differ for weak lines to be left out.
WEAK_FALLBACK_ANGLE = math.radians(15.0)


def _spread(lines: Sequence[BearingLine]) -> bool:
    """Whether two of the lines differ in direction by WEAK_FALLBACK_ANGLE (mod π)."""
    return angular_spread([ln.direction for ln in lines]) >= WEAK_FALLBACK_ANGLE


def _range_line(fit: PeakFit, levels: _OmniLevels | None = None) -> BearingLine | None:
    """The range line of an accepted edge fit, or None.  Directional: at ``ρ`` along the
    boresight.  Omni: at ``d`` from the edge, its side fixed when the log's RSS levels
    favour one side by :data:`SIDE_LEVEL_MARGIN`, else both anchors are left to
    :func:`localize.solve.choose_sides`."""
    line = fit.line
    if (line is None or fit.kind != "edge" or len(fit.params) != 3
            or len(fit.params_se) != 3):
        return None
    d, se = float(fit.params[2]), float(fit.params_se[2])
    if not (math.isfinite(d) and math.isfinite(se) and d > 0 and se > 0):
        return None
    sigma = math.hypot(se, fit.floor_m)  # accepted edge fits always carry their floor
    n = np.array([math.cos(line.direction), math.sin(line.direction)])
    foot = np.asarray(line.point, dtype=float)
    near, far = foot + d * n, foot - d * n
    mirror: tuple[float, float] | None = (float(far[0]), float(far[1]))
    if not _is_omni(fit.antenna):
        # ρ runs along the boresight, which points at the emitter: no mirror.
        mirror = None
    elif levels is not None:
        gap = levels.misfit(far) - levels.misfit(near)
        if gap <= -SIDE_LEVEL_MARGIN:
            near, far = far, near
        if abs(gap) >= SIDE_LEVEL_MARGIN:
            mirror = None
    return BearingLine(point=(float(near[0]), float(near[1])),
                       direction=float(_wrap(line.direction - math.pi / 2.0)),
                       weight=1.0 / sigma**2, sigma_m=sigma, robot=line.robot,
                       group=line.group, kind="range", antenna=line.antenna, sigma_rad=0.0,
                       mirror=mirror)


#: Perpendicular standard deviation (m) of a weak line: the paper's raw-maximum line of a
#: group the robust fit rejected, from simulated protocol trials (about the 68th
#: percentile of those lines' errors): omni edges 8 m, directional edges 1.3 m; turns
#: get an angular 0.2 rad instead.
WEAK_SIGMA_M = {"omni": 8.0, "directional": 1.3}
WEAK_SIGMA_RAD = 0.2


def _weaken(line: BearingLine, floor: float) -> BearingLine:
    if line.kind == "turn":
        sigma = math.hypot(floor, 10.0 * WEAK_SIGMA_RAD)
        return BearingLine(line.point, line.direction, 1.0 / sigma**2, floor, line.robot,
                           line.group, line.kind, line.antenna, WEAK_SIGMA_RAD)
    s = WEAK_SIGMA_M["omni" if _is_omni(line.antenna) else "directional"]
    return BearingLine(line.point, line.direction, 1.0 / s**2, s, line.robot, line.group,
                       line.kind, line.antenna, 0.0)
