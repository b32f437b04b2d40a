"""Tests of localize.groups: the laps of one element and antenna form one group."""

from __future__ import annotations

import numpy as np

from localize import fit_peaks

from _profiles import edge_log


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
