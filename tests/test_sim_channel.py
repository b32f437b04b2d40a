"""Tests of studies.sim.channel: the shadowing field and the transient emitter's chain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from studies.sim.channel import ShadowingField, emitter_off

EXACT = 1e-9


@pytest.mark.slow
def test_shadowing_field_statistics() -> None:
    sigma, corr = 3.0, 5.0
    field = ShadowingField(sigma, corr, np.random.default_rng(1))
    g = np.random.default_rng(2)
    p = g.uniform(0.0, 1000.0, (20000, 2))
    v = field(p)
    assert v.std() == pytest.approx(sigma, rel=0.1)
    assert abs(v.mean()) < 0.1 * sigma
    base, vb = p[:5000], v[:5000]
    rho = []
    for r in (1.0, 5.0, 15.0, 40.0):
        a = g.uniform(0.0, 2 * math.pi, base.shape[0])
        q = base + r * np.stack([np.cos(a), np.sin(a)], axis=-1)
        rho.append(float(np.corrcoef(vb, field(q))[0, 1]))
        assert rho[-1] == pytest.approx(math.exp(-r / corr), abs=0.1), (r, rho)
    assert rho[0] > rho[1] > rho[2] > rho[3] - 0.05  # decays with distance ...
    assert abs(rho[3]) < 0.05  # ... to nothing far beyond the correlation length
    # Deterministic for a seed, and one field evaluates the same everywhere it is asked.
    again = ShadowingField(sigma, corr, np.random.default_rng(1))
    np.testing.assert_allclose(again(p[:100]), v[:100], rtol=0, atol=EXACT)


def test_dropout_process() -> None:
    t = np.arange(0.0, 20000.0, 0.1)
    off = emitter_off(t, 0.3, np.random.default_rng(0))
    assert off.mean() == pytest.approx(0.3, abs=0.03)
    starts = int(np.count_nonzero(np.diff(off.astype(np.int8)) == 1))
    assert off.sum() * 0.1 / starts == pytest.approx(2.0, rel=0.15)  # mean off-run, seconds
    assert not emitter_off(t, 0.0, np.random.default_rng(0)).any()
    # Any order and shape of times: the same chain.
    rev = emitter_off(t[::-1].reshape(-1, 2), 0.3, np.random.default_rng(0))
    assert np.array_equal(rev.reshape(-1)[::-1], off)
