"""Tests of ``localize-emitter``'s credible region and fusion (issue 12): the JSON object
against ``docs/estimate.schema.json``, the region of an emitter outside T, ``--fuse``,
``--no-region``, the readable line and the picture with the region."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import shapely
import shapely.geometry

from geometry import Patrol, Sensing, coverage, map_from_polygons
from geometry.planfile import PlanFile, load_plan
from localize import localize, read_log
from localize.cli import main
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.sim.rf import observe, received_power_dbm
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log

REPO = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((REPO / "docs" / "estimate.schema.json").read_text(encoding="utf-8"))
WEIGHTS = (1.0, 1.0, 1.0, 1.0)
AREA_RTOL = 1e-6
# Omni patrols on a 40 m x 30 m map (those of tests/test_localize_cli.py); the emitters lie
# outside T, the first 6 m from it: the paper's success cannot be had there, the region can.
PATROLS = [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0)]
OUTSIDE = {"noise-free": (Emitter(18.0, 20.0), SimOptions(noise_sigma_db=0.0)),
           "small noise": (Emitter(20.0, 16.0), SimOptions(noise_sigma_db=0.2))}
FUSE_EMITTER = (4.0, 5.0)


def _run(capsys, argv: list[str]) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


@pytest.fixture(scope="module")
def outside(tmp_path_factory) -> dict[str, Any]:
    """The omni plan, its plan.yaml, T, and one log per case of :data:`OUTSIDE`."""
    folder = tmp_path_factory.mktemp("outside")
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source="outside")
    s = Sensing.default("omni")
    plan = Plan.from_patrols(world, s, WEIGHTS, metrics(PATROLS, world, s, WEIGHTS), PATROLS,
                             seed=1)
    plan_path = Path(write_plan(plan, folder / "plan.yaml"))
    pf: PlanFile = load_plan(plan_path)
    t_region = coverage(list(pf.patrols), pf.sensing).joint
    logs = {name: Path(write_log(simulate_log(pf, em, opts, rng=1),
                                 folder / f"{name.replace(' ', '-')}.csv"))
            for name, (em, opts) in OUTSIDE.items()}
    return {"plan": pf, "plan_path": plan_path, "T": t_region, "logs": logs}


def _edge_log(path: Path, heading: float, offset: float, seed: int) -> Path:
    """One directional robot ``r0`` driving 10 m from the origin along ``heading``, its
    antenna ``offset`` off the heading, hearing the emitter at :data:`FUSE_EMITTER`: one
    bearing line (and its range line), so no fix alone."""
    n = 101
    s = np.linspace(0.0, 10.0, n)
    xy = s[:, None] * np.array([math.cos(heading), math.sin(heading)])
    power = received_power_dbm(xy, np.array(FUSE_EMITTER), pt_dbm=25.0, freq_hz=1.4e9,
                               boresight=np.full(n, heading + offset), gain_dbi=8.0)
    rss = np.asarray(observe(power, sensitivity_dbm=-30.0, noise_sigma_db=0.3,
                             rng=np.random.default_rng(seed)), float)
    rows = {"robot": np.array(["r0"] * n), "t": 0.2 * np.arange(n), "x": xy[:, 0],
            "y": xy[:, 1], "yaw": np.full(n, heading), "antenna": np.array(["a0"] * n),
            "offset": np.full(n, offset), "rss_dbm": rss}
    return write_log(rows, path)


@pytest.fixture(scope="module")
def two_patrols(tmp_path_factory) -> tuple[Path, Path]:
    """Two files of the same emitter, each with a robot ``r0``: one drives east, the
    other north."""
    folder = tmp_path_factory.mktemp("fuse")
    return (_edge_log(folder / "east.csv", 0.0, math.radians(60.0), seed=1),
            _edge_log(folder / "north.csv", math.pi / 2, -math.radians(60.0), seed=2))


# --------------------------------------------------------------------------- the schema


def _validate(value: Any, schema: dict[str, Any], where: str = "$") -> None:
    """Check ``value`` against the subset of JSON Schema that docs/estimate.schema.json
    uses (type, enum, required, properties, additionalProperties, items, minItems,
    maxItems, minimum, anyOf, local $ref); raise AssertionError naming the place.
    jsonschema is not installed in the project's environment, so the test reads the
    schema itself."""
    if "$ref" in schema:
        node: Any = SCHEMA
        for key in schema["$ref"].removeprefix("#/").split("/"):
            node = node[key]
        _validate(value, node, where)
    if "anyOf" in schema:
        errors = []
        for option in schema["anyOf"]:
            try:
                _validate(value, option, where)
                break
            except AssertionError as exc:
                errors.append(str(exc))
        else:
            raise AssertionError(f"{where}: matches no anyOf option: {errors}")
    if "enum" in schema and value not in schema["enum"]:
        raise AssertionError(f"{where}: {value!r} not in {schema['enum']}")
    if "type" in schema:
        kinds = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        checks = {"null": lambda v: v is None, "boolean": lambda v: isinstance(v, bool),
                  "string": lambda v: isinstance(v, str),
                  "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
                  "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
                  "array": lambda v: isinstance(v, list), "object": lambda v: isinstance(v, dict)}
        if not any(checks[k](value) for k in kinds):
            raise AssertionError(f"{where}: {value!r} is not {kinds}")
    if isinstance(value, (int, float)) and not isinstance(value, bool) and "minimum" in schema:
        if value < schema["minimum"]:
            raise AssertionError(f"{where}: {value} < {schema['minimum']}")
    if isinstance(value, dict):
        for key in schema.get("required", []):
            if key not in value:
                raise AssertionError(f"{where}: no key {key!r}")
        props = schema.get("properties", {})
        if schema.get("additionalProperties", True) is False:
            extra = set(value) - set(props)
            if extra:
                raise AssertionError(f"{where}: keys not in the schema: {sorted(extra)}")
        for key, sub in props.items():
            if key in value:
                _validate(value[key], sub, f"{where}.{key}")
    if isinstance(value, list):
        if len(value) < schema.get("minItems", 0) or len(value) > schema.get("maxItems", 1e9):
            raise AssertionError(f"{where}: {len(value)} items")
        if "items" in schema:
            for k, item in enumerate(value):
                _validate(item, schema["items"], f"{where}[{k}]")


def _check_estimate(obj: dict[str, Any]) -> None:
    """The schema; with jsonschema installed, its validator too; and the region's area."""
    _validate(obj, SCHEMA)
    try:
        import jsonschema  # noqa: PLC0415 - optional: not a dependency of the project
    except ImportError:
        pass
    else:
        jsonschema.validate(obj, SCHEMA)
    if obj["region"] is None:
        assert obj["region_area_m2"] is None
        return
    region = shapely.geometry.shape(obj["region"])
    assert region.is_valid and region.geom_type in ("Polygon", "MultiPolygon")
    assert region.area == pytest.approx(obj["region_area_m2"], rel=AREA_RTOL)


def test_schema_validator_can_fail():
    good = {"log": "a.csv", "success": False, "x": None, "y": None, "lines_used": 0,
            "covariance": None, "error_ellipse_95": None, "cep50_m": None, "reason": "r",
            "region": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]},
            "region_area_m2": 0.5, "posterior": None, "estimator": "robust"}
    _validate(good, SCHEMA)
    for key, bad in (("region", {"type": "Point", "coordinates": [0, 0]}),
                     ("posterior", {"x": 1.0, "y": 2.0}), ("lines_used", 1.5),
                     ("log", []), ("estimator", "magic"), ("covariance", [[1.0, 0.0]])):
        with pytest.raises(AssertionError, match=key):
            _validate({**good, key: bad}, SCHEMA)
    with pytest.raises(AssertionError, match="keys not in the schema"):
        _validate({**good, "extra": 1}, SCHEMA)
    with pytest.raises(AssertionError, match="no key 'region'"):
        _validate({k: v for k, v in good.items() if k != "region"}, SCHEMA)


# --------------------------------------------------------------------------- the region


@pytest.mark.parametrize("case", list(OUTSIDE))
def test_emitter_outside_t_lies_in_its_region(outside, capsys, case):
    em = OUTSIDE[case][0]
    truth = shapely.Point(em.x, em.y)
    assert outside["T"].distance(truth) >= 2.0  # well outside every patrol's T
    status, out, err = _run(capsys, [str(outside["logs"][case]), "--plan",
                                     str(outside["plan_path"]), "--json"])
    assert status == 0 and err == ""
    obj = json.loads(out)
    _check_estimate(obj)
    region = shapely.geometry.shape(obj["region"])
    assert region.covers(truth), (obj["region_area_m2"], obj["posterior"])
    assert obj["region_area_m2"] < 0.05 * outside["plan"].world.free.area
    assert obj["posterior"] is not None
    assert math.hypot(obj["posterior"]["x"] - em.x, obj["posterior"]["y"] - em.y) \
        <= obj["posterior"]["radius95_m"]


def test_paper_and_no_region_give_null_region(outside, capsys):
    log, plan = str(outside["logs"]["small noise"]), str(outside["plan_path"])
    for extra in (["--estimator", "paper"], ["--no-region"]):
        status, out, err = _run(capsys, [log, "--plan", plan, "--json", *extra])
        assert status == 0 and err == ""
        obj = json.loads(out)
        _check_estimate(obj)
        assert (obj["region"], obj["region_area_m2"], obj["posterior"]) == (None, None, None)
    status, out, _ = _run(capsys, [log, "--plan", plan, "--no-region"])
    assert status == 0 and "region=-" in out and "posterior=-" in out


def test_readable_line_gives_region_and_posterior(outside, capsys):
    status, out, _ = _run(capsys, [str(outside["logs"]["noise-free"]), "--plan",
                                   str(outside["plan_path"])])
    assert status == 0 and out.count("\n") == 1
    area = float(out.split("region=")[1].split()[0])
    assert 0.0 < area < 0.05 * outside["plan"].world.free.area
    x, y = (float(v) for v in out.split("posterior=(")[1].split(")")[0].split(","))
    assert math.hypot(x - 18.0, y - 20.0) <= 1.0
    assert "r95=" in out
    if "no success" in out:
        assert "reason: " in out


# --------------------------------------------------------------------------- --fuse


def test_fuse_gives_one_object_from_the_lines_of_both(two_patrols, capsys):
    east, north = (str(p) for p in two_patrols)
    status, out, err = _run(capsys, [east, north, "--json"])
    assert status == 0 and err == ""
    alone = [json.loads(line) for line in out.splitlines()]
    # Alone each file has one bearing line (with its range line a fix may be made).
    assert [o["lines_used"] for o in alone] == [1, 1]
    status, out, err = _run(capsys, ["--fuse", east, north, "--json"])
    assert status == 0 and err == ""
    assert out.count("\n") == 1
    obj = json.loads(out)
    _check_estimate(obj)
    assert obj["log"] == [east, north]
    # Both files' robot r0 count: two bearing lines (one robot would give one line).
    assert obj["success"] is True and obj["lines_used"] == 2
    assert math.hypot(obj["x"] - FUSE_EMITTER[0], obj["y"] - FUSE_EMITTER[1]) <= 0.2
    assert shapely.geometry.shape(obj["region"]).covers(shapely.Point(*FUSE_EMITTER))
    lib = localize([read_log(east), read_log(north)])
    assert {ln.robot for ln in lib.lines} == {"0/r0", "1/r0"}
    assert lib.estimate.x == pytest.approx(obj["x"], abs=1e-9)
    assert lib.estimate.y == pytest.approx(obj["y"], abs=1e-9)


def test_fuse_readable_line_names_every_file(two_patrols, capsys):
    east, north = (str(p) for p in two_patrols)
    status, out, _ = _run(capsys, [east, north, "--fuse", "--no-region"])
    assert status == 0 and out.count("\n") == 1
    assert out.startswith(f"{east} + {north}: success")


def test_fuse_with_a_bad_second_file_writes_nothing(two_patrols, capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("robot,t,x,y,yaw,antenna,offset,rss_dbm\nr0,0,1,1,9.9,omni,0,-20\n",
                   encoding="utf-8")
    png = tmp_path / "fused.png"
    status, out, err = _run(capsys, ["--fuse", str(two_patrols[0]), str(bad), "--json",
                                     "--plot", str(png)])
    assert status == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(bad) in err and "row 2" in err and "yaw" in err
    assert list(tmp_path.iterdir()) == [bad]


# --------------------------------------------------------------------------- --plot


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_plot_draws_the_region(outside, capsys, tmp_path):
    png = tmp_path / "region.png"
    status, out, err = _run(capsys, [str(outside["logs"]["small noise"]), "--plan",
                                     str(outside["plan_path"]), "--json", "--plot", str(png)])
    assert status == 0 and err == ""
    assert json.loads(out)["region"] is not None
    w, h = _png_size(png)
    assert 500 <= w <= 2000 and 400 <= h <= 1500, (w, h)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["region.png"]


def test_plot_with_fuse_draws_every_log(two_patrols, capsys, tmp_path):
    png = tmp_path / "fused.png"
    status, _, err = _run(capsys, ["--fuse", *(str(p) for p in two_patrols), "--plot",
                                   str(png)])
    assert status == 0 and err == ""
    w, h = _png_size(png)
    assert 500 <= w <= 2000 and 400 <= h <= 1500, (w, h)
    from matplotlib.figure import Figure  # noqa: PLC0415 - matplotlib only in the drawing tests

    from localize.figure import _draw_context  # noqa: PLC0415 - the private helper under test

    ax = Figure().add_subplot(1, 1, 1)
    _draw_context(ax, [read_log(p) for p in two_patrols], None, None)
    assert [ln.get_label() for ln in ax.get_lines()] == ["track 0/r0", "track 1/r0"]
