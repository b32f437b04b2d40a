"""Tests of localize.options: every PeakOptions keyword is checked and named in its error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.errors import InputError
from localize import PeakOptions, fit_peaks, robust_lines

from _profiles import edge_log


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


@pytest.mark.parametrize("field,value", [("shadowing_db", -0.1), ("shadowing_db", math.nan),
                                         ("shadowing_corr_m", 0.0), ("shadowing_db", True),
                                         ("level_drop_db", 0.0), ("level_drop_db", "10")])
def test_bad_shadowing_and_level_options(field, value) -> None:
    with pytest.raises(InputError) as info:
        PeakOptions(**{field: value})
    assert info.value.field == field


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


def test_errors_name_the_class_and_keyword() -> None:
    with pytest.raises(InputError) as info:
        PeakOptions(level_drop_db=0.0)
    assert info.value.source == "PeakOptions" and info.value.field == "level_drop_db"
    assert str(info.value).startswith("PeakOptions: level_drop_db: expected ")
    log, runs = edge_log((0, 0), (10, 0), (5.0, 3.0))
    with pytest.raises(InputError) as info:
        robust_lines(log, runs, weak="sometimes")
    assert (info.value.source, info.value.field) == ("robust_lines", "weak")
    with pytest.raises(InputError) as info:
        fit_peaks(log, runs, {"noise_db": 0.5})
    assert (info.value.source, info.value.field) == ("fit_peaks", "options")
