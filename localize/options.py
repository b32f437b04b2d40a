"""The knobs of the robust peak fits: :class:`PeakOptions`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geometry import InputError
from geometry.errors import describe, real_number
from geometry.sensing import DEFAULT_DIRECTIONAL_GAIN_DBI

__all__ = ["LOSSES", "PeakOptions"]

#: Losses of ``scipy.optimize.least_squares`` that :class:`PeakOptions` accepts.
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")

_OWNER = "PeakOptions"


@dataclass(frozen=True)
class PeakOptions:
    """Knobs of the robust peak fits (:func:`localize.fit_peaks`,
    :func:`localize.robust_lines`).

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
        group's runs (:meth:`localize.groups.RunGroup.floor`).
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
        sidelobe envelope by more than the margin (dB) and the lobe around that reading
        shows the fitted one to be its sidelobe or the weaker of two main lobes
        (``docs/notes-localize.md``, Two lobes).  The 12 dB margin lets a wall's
        reflection heard off the main lobe pass (it was 3 dB before issue 16).  Assumes
        the sinc² pattern of ``docs/model.md``; switch it off for an antenna with strong
        back lobes.
    level_drop_db
        Largest drop (dB, > 0; ``inf`` switches the check off) of an edge fit's level P0
        below the highest among the log's edge fits of the same antenna kind
        (:func:`localize.level_check.level_check`).  The check assumes the robots'
        receivers agree in level to well within this margin; raise it, or switch it off,
        for a swarm whose receivers are calibrated differently.
    shadowing_db, shadowing_corr_m
        Expected log-normal shadowing of the environment: standard deviation (dB, >= 0;
        0, the default, assumes none) and correlation length (m, > 0) of a field
        ``ρ(r) = exp(−r/ℓ)`` over the reading positions.  A smooth field tilts a whole
        edge profile and moves its fitted peak while the residuals stay white, so the
        residual-based variance cannot see it; with ``shadowing_db > 0`` each edge fit's
        covariance adds the field's effect, ``(JᵀJ)⁻¹Jᵀ·K·J(JᵀJ)⁻¹`` with
        ``K_ij = σ_s²·exp(−|p_i − p_j|/ℓ)`` (:func:`localize.fitting.shadowing_cov`).

    Raises
    ------
    InputError
        Naming ``PeakOptions`` and the keyword, for a value outside the range given above
        (numbers must be finite and not bool, the other fields >= 0 unless stated;
        ``min_readings`` an integer >= 1; ``loss`` one of :data:`LOSSES`).

    Examples
    --------
    >>> from localize import PeakOptions
    >>> PeakOptions(shadowing_db=1.5).gain_dbi
    8.0
    >>> PeakOptions(level_drop_db=0)
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: PeakOptions: level_drop_db: expected a number > 0 (inf allowed), found 0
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
    sidelobe_margin_db: float = 12.0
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
            object.__setattr__(self, name, real_number(_OWNER, name, getattr(self, name),
                                                       low=low, strict=strict,
                                                       allow_inf=allow_inf))
        object.__setattr__(self, "lobe_window",
                           real_number(_OWNER, "lobe_window", self.lobe_window, low=0.0,
                                       strict=True, high=1.0))
        mr = self.min_readings
        if isinstance(mr, (bool, np.bool_)) or not isinstance(mr, (int, np.integer)) or mr < 1:
            raise InputError(_OWNER, "min_readings", "an integer >= 1", describe(mr))
        object.__setattr__(self, "min_readings", int(mr))
        if self.loss not in LOSSES:
            raise InputError(_OWNER, "loss", "one of " + ", ".join(LOSSES),
                             describe(self.loss))
        if not isinstance(self.sidelobe_check, (bool, np.bool_)):
            raise InputError(_OWNER, "sidelobe_check", "True or False",
                             describe(self.sidelobe_check))
        object.__setattr__(self, "sidelobe_check", bool(self.sidelobe_check))

    @property
    def gain(self) -> float:
        """The directional peak gain, linear."""
        return 10.0 ** (float(self.gain_dbi) / 10.0)
