"""Bearing lines from the RSS profiles of patrol runs: the paper's raw maximum
(:func:`paper_lines`) and the model-fitted peaks (:func:`robust_lines`).

Each estimator works per run group (all laps of one edge or turn and antenna,
:mod:`localize.groups`).  The robust lines come from one model fit per group:
:mod:`localize.omni_edge`, :mod:`localize.directional_edge` and
:mod:`localize.directional_turn`, with the tests of :mod:`localize.fitting`, then the
:mod:`localize.level_check` across the log; optionally :mod:`localize.weak_lines` and
:mod:`localize.range_lines`.  The model and its definitions: ``docs/model.md``.
"""

from __future__ import annotations

from collections.abc import Sequence

from geometry import InputError
from geometry.errors import describe

from .directional_edge import fit_directional_edge
from .directional_turn import fit_directional_turn
from .fitting import PRIOR_DOF
from .groups import is_omni, run_groups
from .level_check import LEVEL_MARK, level_check
from .lines import BearingLine, HalfPlane, PeakFit
from .logs import RssLog
from .omni_edge import fit_omni_edge
from .options import LOSSES, PeakOptions
from .range_lines import OmniLevels, range_line
from .raw_maximum import paper_lines
from .segments import Run
from .weak_lines import WEAK_SIGMA_M, WEAK_SIGMA_RAD, spread, weaken

__all__ = [
    "WEAK_SIGMA_M",
    "WEAK_SIGMA_RAD",
    "BearingLine",
    "HalfPlane",
    "PeakFit",
    "PeakOptions",
    "LOSSES",
    "PRIOR_DOF",
    "paper_lines",
    "robust_evidence",
    "robust_lines",
    "fit_peaks",
]

def fit_peaks(log: RssLog, runs: Sequence[Run], options: PeakOptions = PeakOptions()
              ) -> list[PeakFit]:
    """Robust peak fits of every group, accepted or not (diagnostics of
    :func:`robust_lines`, same parameters).

    Returns
    -------
    list of PeakFit
        One per group that has a model (omni edges, directional edges and turns; omni
        turns have none), in order of first appearance, after the log's
        :func:`localize.level_check.level_check`.

    Raises
    ------
    InputError
        ``fit_peaks: options``, when ``options`` is not a :class:`PeakOptions`.
    """
    if not isinstance(options, PeakOptions):
        raise InputError("fit_peaks", "options", "a PeakOptions", describe(options))
    st = options
    fits: list[PeakFit] = []
    for g in run_groups(log, runs):
        if g.omni:
            if g.kind != "edge":
                continue
            fits.append(fit_omni_edge(g, st))
        elif g.kind == "edge":
            fits.append(fit_directional_edge(g, st))
        elif g.kind == "turn":
            fits.append(fit_directional_turn(g, st))
    return level_check(fits, st)


def robust_lines(log: RssLog, runs: Sequence[Run], options: PeakOptions = PeakOptions(), *,
                 weak: bool | str = False, ranges: bool = False) -> list[BearingLine]:
    """Bearing lines from model-fitted RSS peaks, one per group (laps merged).

    Parameters
    ----------
    log, runs
        As for :func:`paper_lines`.
    options
        The fits' knobs (:class:`PeakOptions`).
    weak
        ``True``: when the fitted lines do not hold two directions 15° apart
        (:data:`localize.weak_lines.WEAK_FALLBACK_ANGLE`), also return a **weak line** for
        each group the fit rejected but the paper's rule would use (raw maximum not at an
        end): the paper's line with a large standard deviation (:data:`WEAK_SIGMA_M`,
        :data:`WEAK_SIGMA_RAD`), so that the solver still forms an estimate where the
        paper would.  ``"always"``: add them whatever the fitted lines.  Off by default: a
        monotone profile gives no line.  A group the level check rejected gets no weak
        line: it heard a sidelobe or a shadowing bump, and its raw maximum is no better.
    ranges
        Also return the range line of every accepted edge fit
        (:func:`localize.range_lines.range_line`).

    Returns
    -------
    list of BearingLine
        Accepted lines in order of first appearance of their group, then the weak lines,
        then the range lines.

    Raises
    ------
    InputError
        ``robust_lines: weak`` for a ``weak`` other than True, False or ``"always"``;
        ``fit_peaks: options`` for ``options`` not a :class:`PeakOptions`.

    Notes
    -----
    The models, their tests and the lines' weights are in the Notes of
    :func:`localize.omni_edge.fit_omni_edge`,
    :func:`localize.directional_edge.fit_directional_edge`,
    :func:`localize.directional_turn.fit_directional_turn` and
    :func:`localize.fitting.accept`.

    Examples
    --------
    An omni robot drives 10 m along the x axis past an emitter at (4, 3) (free-space
    loss, 20 dBm at 1 m); the fitted peak is the emitter's foot, and its range line
    passes through the emitter, its side left open:

    >>> import numpy as np
    >>> from localize import RssLog, robust_lines, segment_log
    >>> x = np.linspace(0.0, 10.0, 101)
    >>> log = RssLog.from_columns({
    ...     "robot": ["r0"] * 101, "t": 0.2 * np.arange(101), "x": x, "y": 0.0 * x,
    ...     "yaw": 0.0 * x, "antenna": ["omni"] * 101, "offset": 0.0 * x,
    ...     "rss_dbm": 20.0 - 20.0 * np.log10(np.hypot(x - 4.0, 3.0))})
    >>> bearing, rng = robust_lines(log, segment_log(log), ranges=True)
    >>> [round(v, 6) for v in bearing.point], bearing.kind
    ([4.0, 0.0], 'edge')
    >>> sorted(round(p[1], 6) for p in (rng.point, rng.mirror)), rng.kind
    ([-3.0, 3.0], 'range')
    """
    if weak not in (True, False, "always"):
        raise InputError("robust_lines", "weak", "True, False or 'always'", describe(weak))
    return _evidence(log, runs, options, weak, ranges)[0]


def robust_evidence(log: RssLog, runs: Sequence[Run], options: PeakOptions = PeakOptions(),
                    *, weak: bool | str = False, ranges: bool = False
                    ) -> tuple[list[BearingLine], list[HalfPlane]]:
    """The lines of :func:`robust_lines` (same parameters) and the half-planes of the
    edge fits whose peak lies beyond an end of the run.

    Returns
    -------
    lines : list of BearingLine
        As :func:`robust_lines` returns them.
    halfplanes : list of HalfPlane
        One per omni edge group whose profile rises to an end of its run
        (:func:`localize.fitting.edge_bound`), in order of first appearance; the
        directional edge fits' half-planes (:attr:`localize.PeakFit.halfplane`) are not
        used.

    Raises
    ------
    InputError
        ``robust_evidence: weak`` for a ``weak`` other than True, False or ``"always"``;
        ``fit_peaks: options`` for ``options`` not a :class:`PeakOptions`.

    Examples
    --------
    An omni robot drives 10 m along the x axis towards an emitter at (14, 3): the
    profile rises to the end x = 10, so the emitter lies beyond it:

    >>> import numpy as np
    >>> from localize import RssLog, segment_log
    >>> from localize.peaks import robust_evidence
    >>> x = np.linspace(0.0, 10.0, 101)
    >>> log = RssLog.from_columns({
    ...     "robot": ["r0"] * 101, "t": 0.2 * np.arange(101), "x": x, "y": 0.0 * x,
    ...     "yaw": 0.0 * x, "antenna": ["omni"] * 101, "offset": 0.0 * x,
    ...     "rss_dbm": 20.0 - 20.0 * np.log10(np.hypot(x - 14.0, 3.0))})
    >>> lines, (hp,) = robust_evidence(log, segment_log(log))
    >>> lines, [round(v, 6) + 0.0 for v in hp.normal], round(hp.offset, 6)
    ([], [1.0, 0.0], 10.0)
    """
    if weak not in (True, False, "always"):
        raise InputError("robust_evidence", "weak", "True, False or 'always'",
                         describe(weak))
    return _evidence(log, runs, options, weak, ranges)


def _evidence(log: RssLog, runs: Sequence[Run], options: PeakOptions, weak: bool | str,
              ranges: bool) -> tuple[list[BearingLine], list[HalfPlane]]:
    """The lines and half-planes of :func:`robust_evidence` (arguments checked)."""
    fits = fit_peaks(log, runs, options)
    lines = [f.line for f in fits if f.line is not None]
    if weak and (weak == "always" or not spread(lines)):
        have = {(f.robot, f.group, f.kind, f.antenna) for f in fits
                if f.line is not None or LEVEL_MARK in f.reason}
        for ln in paper_lines(log, runs):
            if (ln.robot, ln.group, ln.kind, ln.antenna) in have:
                continue
            lines.append(weaken(ln, options.sigma_floor_m))
    if ranges:
        levels = OmniLevels(log, options.noise_db)
        lines.extend(r for f in fits if (r := range_line(f, levels)) is not None)
    # Directional half-planes are left out: under hard conditions (sidelobes, shadowing,
    # −85 dBm) they cost the directional square scenario 8 points of fixes within 2 m
    # (docs/notes-localize.md, Half-planes); the fits still report them.
    return lines, [f.halfplane for f in fits
                   if f.halfplane is not None and is_omni(f.antenna)]
