"""Issue 16 without the ray tracer: the map's 3D keys, the PLY/XML scene, the coherent sum,
and the one-line failure of ``--propagation raytrace`` where it cannot run."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import studies.cli as cli
import studies.sim.raytrace_env as env
from geometry import load_map, map_from_polygons
from geometry.errors import MapError
from geometry.maps.structure import Walls
from geometry.planfile import load_plan
from studies.sim.multipath import coherent_power_dbm, field_pattern, phased
from studies.sim.rf import antenna_gain_dbi, received_power_dbm, wavelength
from studies.sim.scene import read_ply, scene_meshes, write_scene

ROOT = Path(__file__).resolve().parents[1]
PAPER_PLAN = ROOT / "studies/results/paper/plans/omni_tri_tri_sq_hex/de/plan.yaml"
ROOM = [(0, 0), (8, 0), (8, 5), (0, 5)]
PILLAR = [(3, 2), (4, 2), (4, 3), (3, 3)]


def _area(mesh) -> float:
    v = mesh.vertices[mesh.faces]
    return float(0.5 * np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]),
                                      axis=1).sum())


# --------------------------------------------------------------------------- map keys


def test_map_keys_are_read_and_written_back(tmp_path):
    path = tmp_path / "hall.yaml"
    path.write_text("boundary: [[0,0],[8,0],[8,5],[0,5]]\nobstacles: [[[3,2],[4,2],[4,3]]]\n"
                    "walls: {height_m: 2.5, material: brick}\nobstacle_height_m: 1.5\n")
    world = load_map(path)
    assert world.walls == Walls(height_m=2.5, thickness_m=0.2, material="brick")
    assert world.obstacle_height_m == pytest.approx(1.5, abs=0)
    d = world.to_dict()
    assert d["walls"] == {"height_m": 2.5, "thickness_m": 0.2, "material": "brick"}
    assert d["obstacle_height_m"] == pytest.approx(1.5, abs=0)


def test_a_map_without_the_keys_writes_none_of_them():
    d = map_from_polygons(ROOM).to_dict()
    assert "walls" not in d and "obstacle_height_m" not in d


def test_a_plan_carries_the_walls(tmp_path):
    data = yaml.safe_load(PAPER_PLAN.read_text())
    data["map"]["walls"] = {"height_m": 4.0}
    plan = tmp_path / "plan.yaml"
    plan.write_text(yaml.safe_dump(data))
    assert load_plan(plan).world.walls == Walls(height_m=4.0)
    assert load_plan(PAPER_PLAN).world.walls is None


@pytest.mark.parametrize("line,message", [
    ("walls: {material: cheese}", "walls.material: expected one of concrete, brick,"),
    ("walls: {thickness_m: 0}", "walls.thickness_m: expected a finite number > 0 (metres)"),
    ("obstacle_height_m: -2", "obstacle_height_m: expected a finite number > 0 (metres)"),
    ("walls: {heigth_m: 2}", "found unknown key 'heigth_m' (did you mean 'height_m'?)"),
])
def test_bad_map_keys_are_one_line_errors(tmp_path, line, message):
    path = tmp_path / "bad.yaml"
    path.write_text(f"boundary: [[0,0],[8,0],[8,5],[0,5]]\n{line}\n")
    with pytest.raises(MapError, match=None) as info:
        load_map(path)
    assert message in str(info.value) and "\n" not in str(info.value)


# --------------------------------------------------------------------------- scene


def test_scene_meshes_have_the_map_s_surfaces():
    world = map_from_polygons(ROOM, [PILLAR], walls=Walls(height_m=3.0, thickness_m=0.25),
                              obstacle_height_m=2.0)
    meshes = scene_meshes(world)
    assert _area(meshes["walls"]) == pytest.approx(26.0 * 3.0, rel=1e-12)
    assert _area(meshes["obstacles"]) == pytest.approx(4.0 * 2.0 + 1.0, rel=1e-12)
    assert _area(meshes["floor"]) == pytest.approx(8.5 * 5.5, rel=1e-12)
    assert meshes["walls"].vertices[:, 2].max() == pytest.approx(3.0, abs=0)
    assert meshes["obstacles"].vertices[:, 2].max() == pytest.approx(2.0, abs=0)


@settings(max_examples=20, deadline=None)
@given(w=st.floats(1.0, 50.0), h=st.floats(1.0, 50.0), height=st.floats(0.5, 10.0))
def test_wall_area_is_perimeter_times_height(w, h, height):
    world = map_from_polygons([(0, 0), (w, 0), (w, h), (0, h)], walls=Walls(height_m=height))
    assert _area(scene_meshes(world)["walls"]) == pytest.approx(2 * (w + h) * height, rel=1e-9)


def test_overlapping_obstacles_are_one_solid():
    world = map_from_polygons(ROOM, [PILLAR, [(3.5, 2), (5, 2), (5, 3), (3.5, 3)]])
    # The union is a 2 m x 1 m block, 2 m high (the default): sides 6 m x 2 m, top 2 m².
    assert _area(scene_meshes(world)["obstacles"]) == pytest.approx(12.0 + 2.0, rel=1e-9)


def test_scene_files_round_trip(tmp_path):
    world = map_from_polygons(ROOM, [PILLAR])
    files = write_scene(world, tmp_path, freq_hz=1.4e9)
    assert files.notes == ()
    for name, path in files.meshes.items():
        mesh = read_ply(path)
        assert np.allclose(mesh.vertices, scene_meshes(world)[name].vertices, atol=1e-6)
    root = ET.parse(files.xml).getroot()
    bsdfs = {b.get("id"): b for b in root.iter("bsdf")}
    assert set(bsdfs) == {"mat-itu_concrete"} and bsdfs["mat-itu_concrete"].get("type") == (
        "itu-radio-material")
    refs = [s.find("ref").get("id") for s in root.iter("shape")]
    files_named = [s.find("string").get("value") for s in root.iter("shape")]
    assert refs == ["mat-itu_concrete"] * 3
    assert files_named == ["meshes/floor.ply", "meshes/walls.ply", "meshes/obstacles.ply"]


def test_below_the_itu_range_the_material_is_given_by_value(tmp_path):
    files = write_scene(map_from_polygons(ROOM), tmp_path, freq_hz=433e6)
    bsdf = ET.parse(files.xml).getroot().find("bsdf")
    assert bsdf.get("type") == "radio-material" and bsdf.get("id") == "mat-concrete-values"
    values = {f.get("name"): float(f.get("value")) for f in bsdf.iter("float")}
    assert values["relative_permittivity"] == pytest.approx(5.24, abs=1e-12)
    assert values["conductivity"] == pytest.approx(0.0462 * 0.433 ** 0.7822, rel=1e-12)
    assert values["thickness"] == pytest.approx(0.2, abs=0)
    assert len(files.notes) == 1 and "extrapolated" in files.notes[0]


# --------------------------------------------------------------------------- coherent sum


@settings(max_examples=50, deadline=None)
@given(x=st.floats(-20, 20), y=st.floats(-20, 20), bore=st.floats(-math.pi, math.pi),
       gain=st.sampled_from([0.0, 3.0, 8.0]))
def test_one_line_of_sight_path_is_friis(x, y, bore, gain):
    d = max(math.hypot(x, y), 0.5)
    x, y = (x, y) if math.hypot(x, y) >= 0.5 else (0.5, 0.0)
    lam = float(wavelength(1.4e9))
    tau = d / 299_792_458.0
    amp = phased(np.array([[lam / (4 * math.pi * d)]]), np.array([[tau]]), 1.4e9,
                 np.array([[True]]))
    # The path comes from the emitter at (x, y), seen from a receiver at the origin.
    p = coherent_power_dbm(amp, np.array([[math.atan2(y, x)]]), np.array([bore]),
                           pt_dbm=25.0, gain_dbi=gain)[0]
    f = received_power_dbm((0.0, 0.0), (x, y), pt_dbm=25.0, freq_hz=1.4e9, boresight=bore,
                           gain_dbi=gain)
    if np.isfinite(f) and f > -200:
        assert p == pytest.approx(float(f), abs=1e-6)


def test_two_paths_interfere_by_their_delays():
    # Equal amplitudes: the power is (2 cos(π f Δτ))² times one path's.
    f = 1.4e9
    dtau = np.linspace(0.0, 2.0 / f, 41)
    a = np.full((41, 2), 1e-3, dtype=complex)
    tau = np.c_[np.full(41, 1e-8), 1e-8 + dtau]
    amp = phased(a, tau, f, np.ones((41, 2), dtype=bool))
    with np.errstate(divide="ignore"):
        want = -60.0 + 10 * np.log10((2 * np.cos(np.pi * f * dtau)) ** 2)
    got = coherent_power_dbm(amp, np.zeros((41, 2)), np.zeros(41), pt_dbm=0.0, gain_dbi=0.0)
    finite = np.isfinite(want) & (want > -100)
    assert np.allclose(got[finite], want[finite], atol=1e-6)


def test_the_field_pattern_squares_to_the_model_s_gain():
    theta = np.linspace(-math.pi, math.pi, 2001)
    g = antenna_gain_dbi(theta, 8.0)
    with np.errstate(divide="ignore"):
        mine = 20 * np.log10(np.abs(field_pattern(theta, 8.0)))
    ok = np.isfinite(g) & (g > -60)
    assert np.allclose(mine[ok], g[ok], atol=1e-9)
    # Signed: the first side lobe is in antiphase with the main lobe.
    assert field_pattern(1.5 / 10 ** 0.8, 8.0) < 0 < field_pattern(0.0, 8.0)


# --------------------------------------------------------------------------- clear failure


def _no_extra(monkeypatch):
    real = env.importlib.util.find_spec
    monkeypatch.setattr(env.importlib.util, "find_spec",
                        lambda name, *a: None if name in ("sionna", "mitsuba") else real(name, *a))
    env.raytrace_problem.cache_clear()


def test_raytrace_without_the_extra_is_one_line_and_exit_2(monkeypatch, capsys, tmp_path):
    _no_extra(monkeypatch)
    try:
        status = cli.main(["simulate", "--plan", str(tmp_path / "none.yaml"), "--emitter", "1,2",
                           "--propagation", "raytrace", "--out", str(tmp_path / "log.csv")])
    finally:
        env.raytrace_problem.cache_clear()
    err = capsys.readouterr().err
    assert status == 2
    assert err == ("run-study: error: --propagation: expected a usable ray tracer (Sionna RT "
                   "on a system libLLVM >= 17), found sionna-rt is not installed (the "
                   "[raytrace] extra: pip install 'emitter-patrol[raytrace]')\n")
    assert not (tmp_path / "log.csv").exists()


def test_raytrace_without_a_new_llvm_says_which_it_found(monkeypatch):
    monkeypatch.setattr(env, "find_libllvm", lambda: (None, [14, 15]))
    monkeypatch.setattr(env.importlib.util, "find_spec", lambda name, *a: object())
    env.raytrace_problem.cache_clear()
    try:
        problem = env.raytrace_problem()
    finally:
        env.raytrace_problem.cache_clear()
    assert problem.startswith("no system libLLVM >= 17 (found: 14, 15)")


def test_a_library_that_fails_is_found_out_in_a_child(tmp_path):
    fake = tmp_path / "libLLVM-19.so"
    fake.write_bytes(b"not a library")
    problem = env.probe_llvm(str(fake))
    assert problem is not None and problem.startswith(f"{fake} failed a Dr.Jit kernel")


def test_friis_needs_none_of_it(monkeypatch, tmp_path):
    monkeypatch.setattr(env, "raytrace_problem", lambda: "must not be asked")
    a = cli.build_parser().parse_args(["simulate", "--plan", "p", "--emitter", "1,2",
                                       "--out", "o.csv"])
    assert cli._raytrace_options(a, 0) is None


def test_the_paper_study_names_ray_tracing_only_when_asked():
    from studies.paper import PaperStudy
    from studies.sim.raytrace import RayTraceOptions

    assert "propagation" not in PaperStudy(trials=1).header()
    traced = PaperStudy(trials=1, raytrace=RayTraceOptions(max_depth=1)).header()
    assert traced["propagation"]["raytrace"]["max_depth"] == 1


def test_the_paper_study_fails_the_same_way_without_the_extra(monkeypatch, capsys, tmp_path):
    _no_extra(monkeypatch)
    try:
        status = cli.main(["paper", "--propagation", "raytrace", "--trials", "1",
                           "--out", str(tmp_path / "study")])
    finally:
        env.raytrace_problem.cache_clear()
    assert status == 2
    assert capsys.readouterr().err.startswith(
        "run-study: error: --propagation: expected a usable ray tracer")
    assert not (tmp_path / "study").exists()
