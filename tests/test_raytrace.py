"""Issue 16 with the ray tracer (Sionna RT): skipped, with the reason, where the
``[raytrace]`` extra or a system libLLVM >= 17 is missing, unless the environment sets
``EMITTER_PATROL_REQUIRE_RAYTRACE=1`` (CI does, having installed both): then a missing piece
fails the module instead of skipping it.

One small room with a pillar, a few hundred receivers, depth <= 2, 1e4 rays; the tracers are
built once per module since loading a scene and compiling its kernels takes seconds.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from geometry.planfile import PlanFile
from studies.sim import Emitter, SimOptions, simulate_log
from studies.sim.rf import received_power_dbm

from studies.sim.raytrace_env import raytrace_problem

_PROBLEM = raytrace_problem()
if _PROBLEM is not None and os.environ.get("EMITTER_PATROL_REQUIRE_RAYTRACE") == "1":
    pytest.fail(f"ray tracing is required here (EMITTER_PATROL_REQUIRE_RAYTRACE=1): {_PROBLEM}",
                pytrace=False)
pytest.importorskip("mitsuba", reason="the [raytrace] extra is not installed")

from studies.sim.raytrace import RayTraceOptions, RayTracer  # noqa: E402
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(_PROBLEM is not None, reason=f"ray tracing: {_PROBLEM}")]

WORLD = map_from_polygons([(0, 0), (12, 0), (12, 8), (0, 8)], [[(6, 3), (7, 3), (7, 4), (6, 4)]])
EMITTER = Emitter(3.0, 4.0)
RNG = np.random.default_rng(0)
RX = np.c_[RNG.uniform(0.5, 11.5, 300), RNG.uniform(0.5, 7.5, 300)]
BORE = RNG.uniform(-math.pi, math.pi, 300)


@pytest.fixture(scope="module")
def los_tracer() -> RayTracer:
    # Equal heights, so that the 3D line of sight is the planar model's.
    return RayTracer(WORLD, freq_hz=EMITTER.freq_hz,
                     options=RayTraceOptions(max_depth=0, emitter_height_m=0.3,
                                             antenna_height_m=0.3))


@pytest.fixture(scope="module")
def tracer() -> RayTracer:
    return RayTracer(WORLD, freq_hz=EMITTER.freq_hz, options=RayTraceOptions(max_depth=2))


@pytest.mark.parametrize("gain", [0.0, 8.0])
def test_line_of_sight_alone_is_friis(los_tracer, gain):
    arr = los_tracer.arrivals((EMITTER.x, EMITTER.y), RX)
    got = arr.power_dbm(BORE, pt_dbm=EMITTER.pt_dbm, gain_dbi=gain)
    want = received_power_dbm(RX, (EMITTER.x, EMITTER.y), pt_dbm=EMITTER.pt_dbm,
                              freq_hz=EMITTER.freq_hz, boresight=BORE, gain_dbi=gain)
    # Behind the pillar there is no line of sight; away from the nulls float32 angles suffice.
    seen = arr.los & (want > EMITTER.pt_dbm - 100)
    assert seen.sum() > 200
    assert np.max(np.abs(got[seen] - want[seen])) <= 0.1
    assert np.all(np.isneginf(got[arr.count == 0]))


def test_the_pillar_casts_a_shadow(los_tracer):
    arr = los_tracer.arrivals((EMITTER.x, EMITTER.y), np.array([[10.0, 3.0], [10.0, 7.0]]))
    assert arr.los.tolist() == [False, True]


def test_multipath_fades_and_repeats_for_a_seed(tracer):
    line = np.c_[np.linspace(1.0, 11.0, 201), np.full(201, 6.5)]
    arr = tracer.arrivals((EMITTER.x, EMITTER.y), line)
    p = arr.power_dbm(np.zeros(201), pt_dbm=25.0, gain_dbi=0.0)
    friis = received_power_dbm(line, (EMITTER.x, EMITTER.y), pt_dbm=25.0, freq_hz=1.4e9)
    ripple = p - friis
    assert arr.count.min() >= 2
    # Fading: many local maxima over 10 m, where free space has one.
    maxima = int(np.sum((ripple[1:-1] > ripple[:-2]) & (ripple[1:-1] > ripple[2:])))
    assert maxima >= 8 and np.std(ripple) > 1.0
    again = tracer.arrivals((EMITTER.x, EMITTER.y), line).power_dbm(
        np.zeros(201), pt_dbm=25.0, gain_dbi=0.0)
    assert np.array_equal(p, again)


def test_a_ray_traced_log_has_the_friis_log_s_rows(los_tracer):
    plan = PlanFile(WORLD, Sensing.default("directional"), ("r0",),
                    (Patrol("tri", (3.0, 6.0), 0.0, 2.0),),
                    ((math.radians(30.0), -math.radians(30.0)),), "test")
    options = SimOptions(noise_sigma_db=0.0, sensitivity_dbm=-90.0)
    friis = simulate_log(plan, EMITTER, options, rng=0)
    traced = simulate_log(plan, EMITTER, options, rng=0, propagation=los_tracer)
    assert list(traced) == list(friis)
    for column in ("robot", "t", "x", "y", "yaw", "antenna"):
        assert np.array_equal(traced[column], friis[column])
    both = ~np.isnan(friis["rss_dbm"]) & ~np.isnan(traced["rss_dbm"])
    assert both.mean() > 0.9
    assert np.max(np.abs(traced["rss_dbm"][both] - friis["rss_dbm"][both])) <= 0.1
