"""The results of line extraction: :class:`BearingLine`, the line the solver uses,
:class:`HalfPlane`, the side of a run's end a rising profile puts the emitter on, and
:class:`PeakFit`, one group's robust fit with its diagnostics."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["BearingLine", "HalfPlane", "PeakFit"]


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
        Where the line comes from: robot id, run group, ``"edge"``, ``"turn"`` or
        ``"range"``, antenna id.
    sigma_rad
        Standard error of the direction, radians: 0.0 for lines whose direction is known
        exactly (edges), > 0 for turn lines (their σ_perp grows with the distance from the
        anchor), NaN for the paper estimator.  The solver re-weights angular lines with
        it.
    mirror
        For a **range line** (``kind == "range"``, see :func:`localize.robust_lines`): the
        anchor of the same line on the other side of the edge, since an omni profile tells
        how far the emitter is from the edge but not on which side; None for bearing lines.
    weak
        True for a **weak line** (:mod:`localize.weak_lines`): the paper's raw-maximum
        line of a group the robust fit rejected.  The solver may use it to place the
        estimate, but it never counts towards a fix.

    Examples
    --------
    >>> from localize import BearingLine
    >>> ln = BearingLine((1.0, 2.0), 0.0, 1.0 / 0.3**2, 0.3, "r0", 0, "turn", "a0", 0.01)
    >>> round(ln.sigma_at(40.0), 3)
    0.5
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
    weak: bool = False

    def sigma_at(self, distance: float) -> float:
        """Perpendicular standard deviation at ``distance`` metres from the anchor: the
        anchor's ``sigma_m`` combined with ``distance·sigma_rad`` (NaN parts count as 0)."""
        s0 = 0.0 if math.isnan(self.sigma_m) else self.sigma_m
        sr = 0.0 if math.isnan(self.sigma_rad) else self.sigma_rad
        return math.hypot(s0, distance * sr)


@dataclass(frozen=True)
class HalfPlane:
    """A half-plane the emitter lies in, up to ``sigma_m``: ``normal·p >= offset``.

    An edge whose profile rises to one end of the run (the fit puts the peak beyond that
    end) says that the emitter's foot lies beyond the end
    (:func:`localize.fitting.accept`); :class:`localize.RobustSolver` enters it as a soft
    linear inequality, the hinge ``max(0, offset − normal·p)/sigma_m``.

    Attributes
    ----------
    normal
        Unit normal ``(nx, ny)``, pointing into the half-plane (towards the rising end of
        the run for an omni edge; across the boresight, towards that end, for a
        directional edge).
    offset
        ``normal·p`` of the boundary, metres: the run's end less the fit's margin.
    sigma_m
        Scale of the soft inequality, metres (> 0).
    robot, group, kind, antenna
        The run group it comes from, as for :class:`BearingLine`.

    Examples
    --------
    >>> from localize.lines import HalfPlane
    >>> hp = HalfPlane((1.0, 0.0), 10.0, 0.5, "r0", 0, "edge", "omni")
    >>> hp.slack((9.0, 3.0)), hp.slack((12.0, 0.0))
    (1.0, 0.0)
    """

    normal: tuple[float, float]
    offset: float
    sigma_m: float
    robot: str
    group: int
    kind: str
    antenna: str

    def slack(self, p: tuple[float, float]) -> float:
        """How far (m) the point ``p`` lies outside the half-plane (0 inside)."""
        inner = self.normal[0] * float(p[0]) + self.normal[1] * float(p[1])
        return max(0.0, float(self.offset) - inner)


@dataclass(frozen=True)
class PeakFit:
    """Diagnostics of one group's robust peak fit (:func:`localize.fit_peaks`).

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
    halfplane
        For a fit rejected because its peak lies beyond an end of the run (a profile
        rising to that end), the half-plane beyond that end; else None.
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
    halfplane: HalfPlane | None = None
