"""Receiver sensing model: the sensing range from the Friis parameters, and the per-shape
edge-length bounds and antenna offsets the paper derives (Fig. 2).

All angles in radians, powers in dBm, gains in dBi, lengths in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .errors import InputError, SensingError, ShapeError, describe

__all__ = [
    "SPEED_OF_LIGHT",
    "REFERENCE_PT_DBM",
    "REFERENCE_FREQ_HZ",
    "DEFAULT_THRESHOLD_DBM",
    "DEFAULT_DIRECTIONAL_GAIN_DBI",
    "DEFAULT_THETA_MIN",
    "SHAPE_SIDES",
    "MIN_EDGE_LENGTH",
    "Antenna",
    "Sensing",
    "sensing_range",
    "edge_length_bounds",
    "antenna_offsets",
    "shape_sides",
    "parse_shapes",
]

SPEED_OF_LIGHT = 299_792_458.0
REFERENCE_PT_DBM = 25.0
REFERENCE_FREQ_HZ = 1.4e9
DEFAULT_THRESHOLD_DBM = -30.0
DEFAULT_DIRECTIONAL_GAIN_DBI = 8.0
DEFAULT_THETA_MIN = math.radians(15.0)
#: Smallest independence angle a Sensing accepts, radians (far above the 1e-9 rad tie
#: tolerance of geometry.observations).
MIN_THETA_RAD = 1e-6
MIN_EDGE_LENGTH = 1.0

SHAPE_SIDES: dict[str, int] = {"tri": 3, "sq": 4, "hex": 6}

Antenna = Literal["omni", "directional"]

# Upper edge-length bound as a multiple of S_R (paper, Fig. 2): beyond it the explicit
# region stops growing, so longer edges only cost patrol time.
_BOUND_FACTOR: dict[tuple[str, str], float] = {
    ("omni", "tri"): math.sqrt(3.0) / 2.0,
    ("omni", "sq"): 2.0,
    ("omni", "hex"): 2.0 / math.sqrt(3.0),
    ("directional", "tri"): math.sqrt(3.0) / 2.0,
    ("directional", "sq"): 1.0 / math.sqrt(2.0),
    ("directional", "hex"): 0.5,
}


def parse_shapes(shapes: str) -> tuple[str, ...]:
    """A comma-separated list of patrol shape names, one per robot (``tri,tri,sq,hex``).

    The commands' ``--shapes`` option is read by this function, so its errors name the
    keyword ``parse_shapes`` / ``shapes``, which the commands map to their flag.

    Raises
    ------
    InputError
        Empty items, or a name other than tri, sq, hex (the expectation names the item).

    Examples
    --------
    >>> parse_shapes("tri, tri,sq,hex")
    ('tri', 'tri', 'sq', 'hex')
    >>> parse_shapes("sq,oct")
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: parse_shapes: shapes: expected item 2 to be one of tri, sq, hex, found 'oct'
    """
    parts = [p.strip() for p in shapes.split(",")]
    if not shapes.strip() or any(not p for p in parts):
        raise InputError("parse_shapes", "shapes", "a comma-separated list of tri, sq, hex",
                         describe(shapes))
    for k, p in enumerate(parts):
        if p not in SHAPE_SIDES:
            raise InputError("parse_shapes", "shapes", f"item {k + 1} to be one of tri, sq, hex",
                             describe(p))
    return tuple(parts)


def shape_sides(shape: str, *, source: str = "shape") -> int:
    """Number of sides of a patrol shape name (``tri`` 3, ``sq`` 4, ``hex`` 6)."""
    try:
        return SHAPE_SIDES[shape]
    except (KeyError, TypeError):
        raise ShapeError(source, "", "one of tri, sq, hex", describe(shape)) from None


def _check_antenna(antenna: str) -> None:
    if antenna not in ("omni", "directional"):
        raise SensingError("antenna", "", "omni or directional", describe(antenna))


def sensing_range(
    *,
    pt_dbm: float = REFERENCE_PT_DBM,
    freq_hz: float = REFERENCE_FREQ_HZ,
    gain_dbi: float = 0.0,
    threshold_dbm: float = DEFAULT_THRESHOLD_DBM,
) -> float:
    """Distance at which the reference emitter's power at boresight falls to the threshold.

    Notes
    -----
    The Friis free-space range ``S_R = λ/(4π) · 10^((Pt + Gr_peak − threshold)/20)`` with
    ``λ = c/f``.

    Examples
    --------
    An omni receiver and an 8 dBi antenna, at the reference emitter and threshold:

    >>> round(sensing_range(), 2), round(sensing_range(gain_dbi=8.0), 2)
    (9.58, 24.07)
    """
    for name, value in (("pt_dbm", pt_dbm), ("freq_hz", freq_hz), ("gain_dbi", gain_dbi),
                        ("threshold_dbm", threshold_dbm)):
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise SensingError(name, "", "a finite number", describe(value))
    if freq_hz <= 0:
        raise SensingError("freq_hz", "", "a frequency > 0 Hz", describe(freq_hz))
    wavelength = SPEED_OF_LIGHT / freq_hz
    return wavelength / (4.0 * math.pi) * 10.0 ** ((pt_dbm + gain_dbi - threshold_dbm) / 20.0)


def edge_length_bounds(shape: str, antenna: str, range_m: float) -> tuple[float, float]:
    """(lower, upper) edge length of a patrol shape for a sensing range, from the paper's Fig. 2.

    The lower bound is 1 m; the upper bound can fall below it for a short range, in
    which case the shape cannot be used (callers decide how to report that).
    """
    shape_sides(shape)
    _check_antenna(antenna)
    if not math.isfinite(range_m) or range_m <= 0:
        raise SensingError("sensing_range", "", "a range > 0 m", describe(range_m))
    return MIN_EDGE_LENGTH, _BOUND_FACTOR[(antenna, shape)] * range_m


def antenna_offsets(shape: str, antenna: str) -> tuple[float, ...]:
    """Boresight offsets from the heading, radians: ``(0.0,)`` omni, ``(+ψ, −ψ)`` directional.

    ψ is half the interior angle of the shape (30° tri, 45° sq, 60° hex), so that at each
    vertex the inward antenna looks at the centroid.  +ψ is to the left of the heading.
    """
    n = shape_sides(shape)
    _check_antenna(antenna)
    if antenna == "omni":
        return (0.0,)
    psi = 0.5 * math.pi * (n - 2) / n
    return (psi, -psi)


@dataclass(frozen=True)
class Sensing:
    """What a receiver can observe.

    Attributes
    ----------
    antenna
        ``"omni"`` or ``"directional"`` (two antennas at ±ψ).
    range_m
        Sensing range S_R, metres.
    gain_dbi
        Peak gain of each antenna (0 for omni).
    threshold_dbm
        Received-power threshold that defines the range.
    theta_min
        Smallest angle (radians, modulo π) between two lines for them to be independent.
    """

    antenna: Antenna = "omni"
    range_m: float = 0.0
    gain_dbi: float = 0.0
    threshold_dbm: float = DEFAULT_THRESHOLD_DBM
    theta_min: float = DEFAULT_THETA_MIN

    def __post_init__(self) -> None:
        _check_antenna(self.antenna)
        if not math.isfinite(self.range_m) or self.range_m <= 0:
            raise SensingError("sensing_range", "", "a range > 0 m", describe(self.range_m))
        # Below MIN_THETA_RAD parallel lines would count as independent within the angle
        # tolerance of geometry.observations, which no independence angle means.
        if not (MIN_THETA_RAD <= self.theta_min < math.pi / 2):
            raise SensingError("theta_min", "", "an angle in [1e-6 rad, 90°)",
                               describe(self.theta_min))

    @classmethod
    def default(cls, antenna: Antenna = "omni", *, gain_dbi: float | None = None,
                threshold_dbm: float = DEFAULT_THRESHOLD_DBM,
                range_m: float | None = None, theta_min: float = DEFAULT_THETA_MIN) -> "Sensing":
        """Sensing with the range derived from the reference emitter (25 dBm, 1.4 GHz).

        Parameters
        ----------
        antenna
            ``"omni"`` or ``"directional"``.
        gain_dbi
            Peak gain of each antenna; default 0 for omni, 8 dBi for directional.
        threshold_dbm
            Received-power threshold that defines the range.
        range_m
            The sensing range S_R; default :func:`sensing_range` of the gain and threshold.
        theta_min
            Independence angle, radians (default 15°).

        Examples
        --------
        >>> omni = Sensing.default("omni")
        >>> round(omni.range_m, 2), omni.gain_dbi
        (9.58, 0.0)
        >>> directional = Sensing.default("directional")
        >>> round(directional.range_m, 2), directional.gain_dbi
        (24.07, 8.0)
        >>> round(Sensing.default("omni", range_m=5.0).range_m, 2)
        5.0
        """
        _check_antenna(antenna)
        if gain_dbi is None:
            gain_dbi = DEFAULT_DIRECTIONAL_GAIN_DBI if antenna == "directional" else 0.0
        if range_m is None:
            range_m = sensing_range(gain_dbi=gain_dbi, threshold_dbm=threshold_dbm)
        return cls(antenna, float(range_m), float(gain_dbi), float(threshold_dbm), float(theta_min))
