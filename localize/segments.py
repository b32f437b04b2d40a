"""Splitting each robot's RSS log into straight runs (edges) and in-place turns, from the
poses alone, grouped across laps (:func:`segment_log`, :class:`Run`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.special import i0e

from geometry import InputError
from geometry.errors import describe
from geometry.planfile import PlanFile

from .angles import wrap_angle
from .logs import RssLog

__all__ = [
    "EDGE",
    "TURN",
    "GROUP_DISTANCE_M",
    "GROUP_HEADING_RAD",
    "MIN_TURN_RAD",
    "NOISE_FLOOR_M",
    "NOISE_FLOOR_RAD",
    "LLR_CLIP",
    "SWITCH_PENALTY",
    "WINDOW_POSES",
    "Run",
    "segment_log",
]

EDGE = "edge"
TURN = "turn"

#: Largest distance (m) between matching ends of two passes of one edge, or between the
#: apexes of two passes of one turn; also the reach of the turn-apex end refinement and of
#: the plan snapping.
GROUP_DISTANCE_M = 0.5
#: Largest heading difference (rad) between two passes of one edge (and for plan snapping).
GROUP_HEADING_RAD = math.radians(10.0)
#: Turns with a smaller net yaw change (rad) are dropped.
MIN_TURN_RAD = math.radians(10.0)
#: Floors of the estimated pose noise (m) and heading noise (rad), for noise-free logs.
NOISE_FLOOR_M = 1e-3
NOISE_FLOOR_RAD = 1e-3
#: Largest magnitude (nats) of each step's yaw-rate evidence and of its speed evidence.
LLR_CLIP = 6.0
#: Cost (nats) of a change between translation and rotation in the Viterbi labelling.
SWITCH_PENALTY = 9.0
#: Poses in the window over which each step's yaw rate and velocity are estimated.
WINDOW_POSES = 6

_ROTATING_Z = 3.0  # a yaw rate above this many standard errors is clearly a rotation
_MAD = 1.4826  # median absolute deviation to standard deviation, Gaussian


@dataclass(frozen=True, eq=False)
class Run:
    """One antenna's readings along one straight run or one in-place turn.

    Attributes
    ----------
    robot
        Robot id.
    kind
        ``"edge"`` (a straight run) or ``"turn"`` (a rotation in place).
    antenna
        Antenna id.
    offset
        The antenna's boresight offset from the heading, radians (from the log).
    rows
        Indices into the log of this antenna's rows in the run, time order.
    group
        Runs that repeat the same edge or turn (on later laps) share this id; never shared
        between robots, nor between an edge and a turn.
    start, end
        Edges: where the run begins and ends on its fitted line, metres.  Turns: the apex.
    heading
        Edges: the fitted direction of travel, radians in [−π, π).  Turns: NaN.
    apex
        Turns: the mean position.  Edges: (NaN, NaN).
    """

    robot: str
    kind: str
    antenna: str
    offset: float
    rows: np.ndarray
    group: int
    start: tuple[float, float]
    end: tuple[float, float]
    heading: float
    apex: tuple[float, float]


@dataclass
class _Piece:
    """One run of one robot, before it is split by antenna."""

    kind: str
    p0: int  # first pose
    p1: int  # last pose (inclusive)
    start: np.ndarray
    end: np.ndarray
    heading: float
    apex: np.ndarray
    group: int = -1


# --------------------------------------------------------------------------- evidence


def _robust_scale(residuals: np.ndarray, floor: float) -> float:
    r = residuals[np.isfinite(residuals)]
    if r.size == 0:
        return floor
    return max(floor, _MAD * float(np.median(np.abs(r))))


def _interp_residuals(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Residual of each interior value against the time-interpolation of its neighbours,
    scaled to the noise of one value."""
    if t.size < 3:
        return np.empty(0)
    d1 = t[1:-1] - t[:-2]
    d2 = t[2:] - t[1:-1]
    w = d2 / (d1 + d2)  # weight of the previous value
    pred = w * v[:-2] + (1.0 - w) * v[2:]
    return (v[1:-1] - pred) / np.sqrt(1.0 + w * w + (1.0 - w) ** 2)


def _log_cosh(z: np.ndarray) -> np.ndarray:
    z = np.abs(z)
    return z + np.log1p(np.exp(-2.0 * z)) - math.log(2.0)


def _yaw_evidence(rate: np.ndarray, omega: float, se: np.ndarray) -> np.ndarray:
    """log p(rate | turning at ±ω) − log p(rate | not turning), Gaussian of scale se."""
    return -omega * omega / (2.0 * se * se) + _log_cosh(rate * omega / (se * se))


def _move_evidence(speed_hat: np.ndarray, speed: float, se: np.ndarray) -> np.ndarray:
    """log Rice(|v̂|; v, se) − log Rayleigh(|v̂|; se): moving at v against standing."""
    z = speed_hat * speed / (se * se)
    return -speed * speed / (2.0 * se * se) + np.log(i0e(z)) + z


def _window_rates(t: np.ndarray, x: np.ndarray, y: np.ndarray, yaw_u: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares yaw rate, velocity and the scale of their errors (per unit noise)
    over the :data:`WINDOW_POSES` poses centred on each step (shifted inside the log at its
    ends): (yaw rate, vx, vy, 1/sqrt(Σ(t − t̄)²))."""
    n = t.size
    m = min(WINDOW_POSES, n)
    first = np.clip(np.arange(n - 1) - (m // 2 - 1), 0, n - m)
    idx = first[:, None] + np.arange(m)[None, :]
    tw = t[idx]
    tc = tw - tw.mean(axis=1, keepdims=True)
    stt = (tc * tc).sum(axis=1)

    def slope(v: np.ndarray) -> np.ndarray:
        vw = v[idx]
        return (tc * (vw - vw.mean(axis=1, keepdims=True))).sum(axis=1) / stt

    return slope(yaw_u), slope(x), slope(y), 1.0 / np.sqrt(stt)


def _viterbi(gain: np.ndarray, penalty: float) -> np.ndarray:
    """Labels (True = rotation) maximising Σ gain over rotation steps − penalty·switches."""
    n = gain.size
    if n == 0:
        return np.zeros(0, dtype=bool)
    from_other_t = bytearray(n)  # best path into "translation" at i came from "rotation"
    from_other_r = bytearray(n)
    s_t = s_r = 0.0  # the first state is free
    for i, g in enumerate(gain.tolist()):
        stay_t, cross_t = s_t, s_r - penalty
        stay_r, cross_r = s_r, s_t - penalty
        if cross_t > stay_t:
            new_t, from_other_t[i] = cross_t, 1
        else:
            new_t = stay_t
        if cross_r > stay_r:
            new_r, from_other_r[i] = cross_r + g, 1
        else:
            new_r = stay_r + g
        s_t, s_r = new_t, new_r
    labels = np.zeros(n, dtype=bool)
    state = s_r > s_t
    for i in range(n - 1, -1, -1):
        labels[i] = state
        if (from_other_r if state else from_other_t)[i]:
            state = not state
    return labels


def _spans(labels: np.ndarray) -> list[tuple[bool, int, int]]:
    """Contiguous equal labels as (label, first step, last step)."""
    if labels.size == 0:
        return []
    cut = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], cut])
    ends = np.concatenate([cut - 1, [labels.size - 1]])
    return [(bool(labels[a]), int(a), int(b)) for a, b in zip(starts, ends)]


def _label_steps(t: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """True where the step from pose i to pose i+1 is a rotation in place.

    Notes
    -----
    **Noise scales, from the data.**  Along an edge the position is linear in time and
    the yaw constant; in a turn the position is constant and the yaw linear in time.
    So the residual of each pose against the linear interpolation (in time) of its two
    neighbours is pure noise except at the few poses where the motion changes, and a
    median-based scale of those residuals estimates the pose noise σp (x and y pooled)
    and the heading noise σh, each floored at :data:`NOISE_FLOOR_M` /
    :data:`NOISE_FLOOR_RAD`.

    **Step evidence.**  Each transition between consecutive poses (a *step*) scores
    the log-likelihood ratio "rotation in place" against "translation" from the
    least-squares yaw rate and velocity over the :data:`WINDOW_POSES` poses centred on
    it.  The pose noise is white, not accumulating, so a window sees a turn's rotation
    or an edge's travel several times above the noise where one step does not (a 5°
    step against 1° heading noise, a 0.1 m step against 5 cm pose noise); a symmetric
    window keeps the change of sign of the evidence at the change of motion.  The yaw
    rate is ``N(±ω, se²)`` in a turn and ``N(0, se²)`` on an edge; the speed is
    Rayleigh in a turn and Rician about ``v`` on an edge; ``se`` is the regression's
    standard error from σh or σp.  Each term is clipped to ±:data:`LLR_CLIP`, so no
    single window, outlier or model mismatch dominates.  The turn rate ω first comes
    from the clearly rotating windows (rate above 3 standard errors) for a yaw-only
    pass; then ω and the speed v are re-estimated from that pass's runs and a second
    pass uses both terms.  Since the rates are per second, missing readings only widen
    a window.

    **Labels.**  A two-state Viterbi pass chooses the labelling with the best total
    evidence minus :data:`SWITCH_PENALTY` per change of state, which removes isolated
    noisy steps while keeping the change points where the evidence changes sign.
    Contiguous translation steps form an edge run, contiguous rotation steps a turn
    run; the pose where one ends and the next begins belongs to both (the traversal
    reads there on the edge and again at the start of the turn).
    """
    a = np.asarray(wrap_angle(np.diff(yaw)))
    yaw_u = yaw[0] + np.concatenate([[0.0], np.cumsum(a)])
    sigma_p = _robust_scale(np.concatenate([_interp_residuals(t, x), _interp_residuals(t, y)]),
                            NOISE_FLOOR_M)
    sigma_h = _robust_scale(_interp_residuals(t, yaw_u), NOISE_FLOOR_RAD)
    rate, vx, vy, scale = _window_rates(t, x, y, yaw_u)
    se_h, se_p = sigma_h * scale, sigma_p * scale
    speed_hat = np.hypot(vx, vy)

    # Pass 1: yaw only, turn rate from the clearly rotating windows.
    rotating = np.abs(rate) > _ROTATING_Z * se_h
    omega = float(np.median(np.abs(rate[rotating]))) if rotating.sum() >= 2 else 0.0
    labels = _viterbi(np.clip(_yaw_evidence(rate, omega, se_h), -LLR_CLIP, LLR_CLIP),
                      SWITCH_PENALTY)

    # Pass 2: re-estimate the turn rate and the speed from the runs, use both terms.
    turned = spent_r = moved = spent_t = 0.0
    for rot, i0, i1 in _spans(labels):
        span_t = float(t[i1 + 1] - t[i0])
        if rot:
            turned += abs(float(a[i0:i1 + 1].sum()))
            spent_r += span_t
        else:
            net = math.hypot(float(x[i1 + 1] - x[i0]), float(y[i1 + 1] - y[i0]))
            if net > _ROTATING_Z * math.sqrt(2.0) * sigma_p:
                moved += net
                spent_t += span_t
    if spent_r > 0:
        omega = turned / spent_r
    speed = moved / spent_t if spent_t > 0 else 0.0
    gain = (np.clip(_yaw_evidence(rate, omega, se_h), -LLR_CLIP, LLR_CLIP)
            - np.clip(_move_evidence(speed_hat, speed, se_p), -LLR_CLIP, LLR_CLIP))
    return _viterbi(gain, SWITCH_PENALTY)


# --------------------------------------------------------------------------- geometry


def _fit_edge(t: np.ndarray, xy: np.ndarray, anchors: np.ndarray | None = None,
              weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Total least squares line through the positions ``xy`` (and the ``anchors``, each
    counted ``weights`` times): (center, unit direction of travel, positions of ``xy``
    along it).  The direction of travel is the sign of the position along the line
    against time."""
    pts, w = xy, np.ones(xy.shape[0])
    if anchors is not None and anchors.shape[0]:
        pts = np.concatenate([xy, anchors])
        w = np.concatenate([w, weights])
    center = (w[:, None] * pts).sum(axis=0) / w.sum()
    q = pts - center
    _, _, vt = np.linalg.svd(np.sqrt(w)[:, None] * q, full_matrices=False)
    u = vt[0]
    s = (xy - center) @ u
    tc = t - t.mean()
    if float(tc @ s) < 0.0 or (float(tc @ tc) == 0.0 and s[-1] < s[0]):
        u, s = -u, -s
    return center, u, s


def _project(point: np.ndarray, center: np.ndarray, u: np.ndarray) -> np.ndarray:
    return center + float((point - center) @ u) * u


def _pieces(t: np.ndarray, xy: np.ndarray, yaw: np.ndarray, min_edge_length: float
            ) -> list[_Piece]:
    """The kept edges and turns of one robot, in time order.

    Notes
    -----
    **Geometry.**  A turn's ``apex`` is the mean of its positions; turns of less than
    :data:`MIN_TURN_RAD` (net yaw change) are dropped.  An edge's line is a total
    least squares fit (the principal direction through the mean) of its positions,
    together with the positions of the kept turns of the same robot whose apex lies
    within :data:`GROUP_DISTANCE_M` of either end of a first fit: the robot turns in
    place at the ends of an edge, so those turns lie on its line and anchor it far
    better than the one pose at each end.  ``start`` and ``end`` are the projections
    onto the line of those turns' apexes, or, at an end with no such turn, of the
    first or last pose.  This also closes the loop for the first edge of a log, whose
    start vertex is turned at only at the end of the lap.  The ``heading`` is the
    direction of travel along the line (the sign of the fitted position against
    time).  Edges shorter than ``min_edge_length`` (start to end) are dropped.
    """
    if t.size < 2:
        return []
    labels = _label_steps(t, xy[:, 0], xy[:, 1], yaw)
    a = np.asarray(wrap_angle(np.diff(yaw)))
    nan2 = np.array([math.nan, math.nan])
    turns: list[_Piece] = []
    edges: list[tuple[int, int]] = []
    for rot, i0, i1 in _spans(labels):
        p0, p1 = i0, i1 + 1
        if rot:
            if abs(float(a[i0:i1 + 1].sum())) < MIN_TURN_RAD:
                continue
            apex = xy[p0:p1 + 1].mean(axis=0)
            turns.append(_Piece(TURN, p0, p1, apex, apex, math.nan, apex))
        else:
            edges.append((p0, p1))
    apexes = np.array([p.apex for p in turns]) if turns else np.empty((0, 2))
    sizes = np.array([p.p1 - p.p0 + 1 for p in turns], dtype=float)

    def turn_at(point: np.ndarray) -> int | None:
        """The kept turn whose apex is nearest ``point``, if within reach."""
        if not apexes.shape[0]:
            return None
        dist = np.hypot(*(apexes - point).T)
        k = int(np.argmin(dist))
        return k if dist[k] <= GROUP_DISTANCE_M else None

    kept: list[_Piece] = list(turns)
    for p0, p1 in edges:
        if p1 - p0 < 1:
            continue
        te, pe = t[p0:p1 + 1], xy[p0:p1 + 1]
        center, u, s = _fit_edge(te, pe)
        ends = [turn_at(center + s[0] * u), turn_at(center + s[-1] * u)]
        # The robot turns in place at the ends of an edge: those turns' positions lie on
        # the line too, and anchor it far better than the one pose at each end.
        used = sorted({k for k in ends if k is not None})
        if used:
            center, u, s = _fit_edge(te, pe, apexes[used], sizes[used])
        start = _project(apexes[ends[0]], center, u) if ends[0] is not None else center + s[0] * u
        end = _project(apexes[ends[1]], center, u) if ends[1] is not None else center + s[-1] * u
        if float((end - start) @ u) < min_edge_length:
            continue
        heading = float(wrap_angle(math.atan2(u[1], u[0])))
        kept.append(_Piece(EDGE, p0, p1, start, end, heading, nan2))
    kept.sort(key=lambda p: (p.p0, p.p1))
    return kept


def _snap(pieces: list[_Piece], routes: Sequence[np.ndarray]) -> None:
    """Snap edges and turns that match the plan's patrols to their edges and vertices.

    Notes
    -----
    An edge of a robot the plan names whose start and end lie within
    :data:`GROUP_DISTANCE_M` of the ends of one of the plan's edges, and whose heading is
    within :data:`GROUP_HEADING_RAD` of it, is snapped to that edge (start, end and
    heading taken from the plan), and a turn whose apex lies within
    :data:`GROUP_DISTANCE_M` of a vertex of the plan is snapped to that vertex.  Rows and
    groups are found from the log alone either way; runs that match nothing in the plan
    keep their fitted geometry.  ``routes`` holds the robot's route in every phase of a
    schedule (one route for a version 1 plan): each run snaps to the closest edge or
    vertex of any phase, that is to the phase whose route it drove.
    """
    waypoints = np.concatenate([np.asarray(w, dtype=float) for w in routes])
    ends = np.concatenate([np.roll(np.asarray(w, dtype=float), -1, axis=0) for w in routes])
    dirs = ends - waypoints
    headings = np.arctan2(dirs[:, 1], dirs[:, 0])
    for p in pieces:
        if p.kind == TURN:
            dist = np.hypot(*(waypoints - p.apex).T)
            k = int(np.argmin(dist))
            if dist[k] <= GROUP_DISTANCE_M:
                p.apex = p.start = p.end = waypoints[k].copy()
            continue
        ds = np.hypot(*(waypoints - p.start).T)
        de = np.hypot(*(ends - p.end).T)
        dh = np.abs(np.asarray(wrap_angle(headings - p.heading)))
        ok = (ds <= GROUP_DISTANCE_M) & (de <= GROUP_DISTANCE_M) & (dh <= GROUP_HEADING_RAD)
        if ok.any():
            k = int(np.argmin(np.where(ok, ds + de, np.inf)))
            p.start, p.end = waypoints[k].copy(), ends[k].copy()
            p.heading = float(wrap_angle(headings[k]))


def _group(pieces: list[_Piece], next_id: int) -> int:
    """Assign group ids to one robot's pieces (time order); returns the next free id.

    Notes
    -----
    **Groups.**  In time order, an edge joins an earlier group of the same robot whose
    mean start and mean end lie within :data:`GROUP_DISTANCE_M` and mean heading
    within :data:`GROUP_HEADING_RAD`; a turn one whose mean apex lies within
    :data:`GROUP_DISTANCE_M`; otherwise it opens a new group.  Group ids count from 0
    over the whole log (robots in order of first appearance), edges and turns alike;
    runs of different robots never share a group.
    """
    groups: list[dict] = []
    for p in pieces:
        best, best_cost = None, math.inf
        for g in groups:
            if g["kind"] != p.kind:
                continue
            m = len(g["members"])
            if p.kind == TURN:
                cost = float(np.hypot(*(g["apex"] / m - p.apex)))
                ok = cost <= GROUP_DISTANCE_M
            else:
                ds = float(np.hypot(*(g["start"] / m - p.start)))
                de = float(np.hypot(*(g["end"] / m - p.end)))
                mean_heading = math.atan2(g["dir"][1], g["dir"][0])
                dh = abs(float(wrap_angle(mean_heading - p.heading)))
                ok = ds <= GROUP_DISTANCE_M and de <= GROUP_DISTANCE_M and dh <= GROUP_HEADING_RAD
                cost = ds + de
            if ok and cost < best_cost:
                best, best_cost = g, cost
        if best is None:
            best = {"kind": p.kind, "id": next_id, "members": [], "apex": np.zeros(2),
                    "start": np.zeros(2), "end": np.zeros(2), "dir": np.zeros(2)}
            next_id += 1
            groups.append(best)
        best["members"].append(p)
        if p.kind == TURN:
            best["apex"] = best["apex"] + p.apex
        else:
            best["start"] = best["start"] + p.start
            best["end"] = best["end"] + p.end
            best["dir"] = best["dir"] + np.array([math.cos(p.heading), math.sin(p.heading)])
        p.group = best["id"]
    return next_id


# --------------------------------------------------------------------------- entry point


def _antenna_runs(log: RssLog, robot: str, rows: np.ndarray, t: np.ndarray,
                  pieces: list[_Piece]) -> list[Run]:
    """One :class:`Run` per piece and antenna of one robot (``rows`` its rows, ``t`` its
    pose times), antennas in order of first appearance; none for an antenna with no row
    in the piece."""
    runs: list[Run] = []
    t_rows = log.t[rows]
    ant_rows = log.antenna[rows]
    _, first_ant = np.unique(ant_rows, return_index=True)
    antennas = [str(ant_rows[k]) for k in np.sort(first_ant)]
    for p in pieces:
        lo = int(np.searchsorted(t_rows, t[p.p0], side="left"))
        hi = int(np.searchsorted(t_rows, t[p.p1], side="right"))
        span = rows[lo:hi]
        span_ant = ant_rows[lo:hi]
        for ant in antennas:
            mine = span[span_ant == ant]
            if mine.size == 0:
                continue
            mine = mine.copy()
            mine.setflags(write=False)
            runs.append(Run(
                robot=robot,
                kind=p.kind,
                antenna=ant,
                offset=float(log.offset[mine[0]]),
                rows=mine,
                group=p.group,
                start=(float(p.start[0]), float(p.start[1])),
                end=(float(p.end[0]), float(p.end[1])),
                heading=float(p.heading),
                apex=(float(p.apex[0]), float(p.apex[1])),
            ))
    return runs


def segment_log(log: RssLog, *, plan: PlanFile | None = None,
                min_edge_length: float = 0.5) -> list[Run]:
    """Split every robot's log into edge and turn runs, per antenna, grouped across laps.

    Parameters
    ----------
    log
        A validated log (:func:`localize.read_log`).
    plan
        Optional plan: matching edges and turns are snapped to it (Notes); never
        needed.
    min_edge_length
        Straight runs shorter than this (metres, start to end) are dropped.

    Returns
    -------
    list of Run
        Robots in order of first appearance, then runs in time order, then antennas in
        order of first appearance in the robot's rows.  Empty when nothing qualifies (for
        an empty log, or a robot that never drives ``min_edge_length`` nor turns
        :data:`MIN_TURN_RAD`).

    Raises
    ------
    InputError
        ``segment_log: min_edge_length`` when it is not a finite length >= 0.

    Notes
    -----
    A robot patrols by driving straight edges and turning in place at the vertices
    (``docs/model.md``).  This recovers that structure from the logged poses, with no
    plan needed, and groups the runs that repeat the same edge or turn on later laps, so
    that a transient emitter heard on only some laps still gets its line.  Per robot, the
    poses are the first row of each time stamp (rows with the same ``t`` are the antennas
    of one pose; :func:`localize.read_log` checked the time order).  Each step between
    consecutive poses is labelled a rotation in place or a translation from the poses'
    own noise (:func:`_label_steps`); contiguous labels form the turns and edges, whose
    geometry is fitted (:func:`_pieces`); repeated passes are grouped (:func:`_group`)
    and, with ``plan``, snapped to the planned patrol (:func:`_snap`).

    Each (run, antenna) pair gives one :class:`Run`, holding that antenna's rows of the
    run; an antenna with no row in a run (all its readings lost) gives none.

    Examples
    --------
    A robot drives 5 m east, turns in place by 90° and drives 5 m north:

    >>> import numpy as np
    >>> from localize import RssLog, segment_log
    >>> s = np.linspace(0.0, 5.0, 51)
    >>> x = np.r_[s, np.full(19, 5.0), np.full(51, 5.0)]
    >>> y = np.r_[np.zeros(51), np.zeros(19), s]
    >>> yaw = np.r_[np.zeros(51), np.linspace(0.0, np.pi / 2, 19), np.full(51, np.pi / 2)]
    >>> n = x.size
    >>> log = RssLog.from_columns({
    ...     "robot": ["r0"] * n, "t": 0.2 * np.arange(n), "x": x, "y": y, "yaw": yaw,
    ...     "antenna": ["omni"] * n, "offset": np.zeros(n), "rss_dbm": np.full(n, -40.0)})
    >>> for r in segment_log(log):  # kind, group, start and end
    ...     print(r.kind, r.group, [round(v, 3) + 0.0 for v in (*r.start, *r.end)])
    edge 0 [0.0, 0.0, 5.0, 0.0]
    turn 1 [5.0, 0.0, 5.0, 0.0]
    edge 2 [5.0, 0.0, 5.0, 5.0]
    """
    if not isinstance(log, RssLog):
        raise TypeError(f"log must be an RssLog, got {type(log).__name__}")
    if plan is not None and not isinstance(plan, PlanFile):
        raise TypeError(f"plan must be a geometry.planfile.PlanFile, got {type(plan).__name__}")
    min_len = float(min_edge_length)
    if not math.isfinite(min_len) or min_len < 0:
        raise InputError("segment_log", "min_edge_length", "a finite length >= 0",
                         describe(min_edge_length))

    runs: list[Run] = []
    next_id = 0
    for robot in log.robots():
        rows = log.rows_of(robot)
        t_rows = log.t[rows]
        first = np.concatenate([[True], np.diff(t_rows) > 0])
        pose_rows = rows[first]
        t = log.t[pose_rows]
        xy = np.stack([log.x[pose_rows], log.y[pose_rows]], axis=-1)
        yaw = log.yaw[pose_rows]
        pieces = _pieces(t, xy, yaw, min_len)
        next_id = _group(pieces, next_id)
        if plan is not None and robot in plan.robot_ids:
            k = plan.robot_ids.index(robot)
            phases = plan.phases or ()
            _snap(pieces, [ph.patrols[k].waypoints for ph in phases]
                  or [plan.patrols[k].waypoints])

        runs.extend(_antenna_runs(log, robot, rows, t, pieces))
    return runs
