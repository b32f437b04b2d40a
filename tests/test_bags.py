"""ROS 2 bags in (localize.bags, localize-emitter BAG) and out (run-study simulate --format):
the same patrol as CSV, SQLite3 and MCAP gives the same estimate; poses interpolated, tf
chains composed, header stamps used; bad bags are one line naming the bag and the topic."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from geometry import Patrol, Sensing, map_from_polygons
from geometry.errors import InputError
from geometry.planfile import PlanFile, load_plan
from localize.bag_poses import PoseTrack, interpolate
from localize.bags import BagOptions, read_bag
from localize.cli import main
from localize.topics import parse_rss_topic
from objectives import metrics
from planner.plan import Plan, write_plan
from studies.cli import main as run_study
from studies.sim.bags import START_NS, rss_topic_flags, write_bag, write_streams
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log
from studies.sim.traversal import antenna_ids

WEIGHTS = (1.0, 1.0, 1.0, 1.0)
SAME_M = 0.01  # the estimate from a bag and from the CSV of the same patrol agree to 1 cm
CASES = {
    "omni": ("omni", [Patrol("tri", (8, 10), 0.2, 8.0), Patrol("sq", (28, 18), 0.3, 6.0)],
             Emitter(9.0, 11.0)),
    "directional": ("directional",
                    [Patrol("tri", (10, 12), 0.4, 8.0), Patrol("sq", (28, 15), 0.1, 6.0)],
                    Emitter(27.0, 17.0)),
}


def _flags(plan: PlanFile) -> list[str]:
    omni = plan.sensing.antenna == "omni"
    offsets = {r: dict(zip(antenna_ids(omni, len(o)), o))
               for r, o in zip(plan.robot_ids, plan.antenna_offsets)}
    return [x for f in rss_topic_flags(offsets) for x in ("--rss-topic", f)]


@pytest.fixture(scope="module")
def patrols(tmp_path_factory) -> dict[str, tuple[PlanFile, dict, Path]]:
    """Per antenna: the plan, one noisy simulated log (σ = 0.5 dB) and its folder."""
    out = {}
    for name, (antenna, pats, emitter) in CASES.items():
        folder = tmp_path_factory.mktemp(name)
        world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source=name)
        s = Sensing.default(antenna)
        plan = Plan.from_patrols(world, s, WEIGHTS, metrics(pats, world, s, WEIGHTS), pats,
                                 seed=1)
        pf = load_plan(write_plan(plan, folder / "plan.yaml"))
        out[name] = (pf, simulate_log(pf, emitter, SimOptions(), rng=3), folder)
    return out


def _run(capsys, argv: list[str]) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


@pytest.mark.parametrize("name", list(CASES))
def test_csv_sqlite3_mcap_give_the_same_estimate(patrols, name, capsys) -> None:
    plan, rows, folder = patrols[name]
    csv = write_log(rows, folder / "log.csv")
    sq = write_bag(rows, folder / "log_sqlite3", storage="sqlite3")
    mc = write_bag(rows, folder / "log.mcap", storage="mcap")
    status, out, err = _run(capsys, [str(csv), str(sq), str(mc), "--no-region", "--json",
                                     *_flags(plan)])
    assert status == 0 and err == ""
    got = [json.loads(line) for line in out.splitlines()]
    assert [g["log"] for g in got] == [str(csv), str(sq), str(mc)]
    assert all(g["success"] for g in got)
    for g in got[1:]:
        assert math.hypot(g["x"] - got[0]["x"], g["y"] - got[0]["y"]) <= SAME_M
    # the rows themselves: same order, poses to 1e-9, readings to float32
    ref = read_bag(sq, BagOptions(rss_topics=tuple(
        parse_rss_topic(f) for f in _flags(plan)[1::2]))).log
    assert ref.robot.tolist() == rows["robot"].tolist()
    assert ref.antenna.tolist() == rows["antenna"].tolist()
    assert np.allclose(ref.t, rows["t"], rtol=0, atol=1e-8)
    assert np.allclose(ref.x, rows["x"], rtol=0, atol=1e-12)
    assert np.allclose(ref.offset, rows["offset"], rtol=0, atol=1e-12)
    assert np.allclose(ref.rss, rows["rss_dbm"], rtol=0, atol=1e-4, equal_nan=True)


def _streams(n: int = 21, *, t0: float = 0.0, readings_from: float = 0.0) -> tuple[dict, dict]:
    t = t0 + np.arange(n) * 0.5
    poses = {"r0": (t, 0.1 * np.arange(n), np.zeros(n), np.zeros(n))}
    rt = readings_from + np.arange(n) * 0.5
    return poses, {("r0", "omni"): (rt, np.full(n, -40.0))}


def test_readings_outside_the_pose_span_are_dropped_and_counted(tmp_path, capsys) -> None:
    poses, readings = _streams(readings_from=2.0)  # the last 4 readings after the last pose
    bag = write_streams(tmp_path / "b.mcap", storage="mcap", poses=poses, readings=readings)
    got = read_bag(bag)
    assert got.dropped == {"r0": 4} and len(got.log) == 17
    assert got.start_ns == START_NS + 2 * 10**9  # t = 0 at the first reading kept
    assert np.allclose(got.log.x, 0.1 * (np.arange(17) + 4), rtol=0, atol=1e-12)
    status, _, err = _run(capsys, [str(bag), "--no-region"])
    assert status == 0
    assert err.strip() == (f"localize-emitter: note: {bag}: 4 reading(s) outside the pose "
                           "stream's time span dropped (r0: 4)")


def test_interpolation_linear_and_yaw_the_short_way(tmp_path) -> None:
    t = np.array([0.0, 1.0, 2.0])
    poses = {"r0": (t, np.array([0.0, 2.0, 2.0]), np.array([0.0, 0.0, 4.0]),
                    np.array([3.0, -3.0, -3.0]))}
    readings = {("r0", "omni"): (np.array([0.25, 0.5, 1.5]), np.array([-40.0, np.nan, -50.0]))}
    bag = write_streams(tmp_path / "b", storage="sqlite3", poses=poses, readings=readings)
    log = read_bag(bag, BagOptions(sensitivity_dbm=-45.0)).log
    assert np.allclose(log.x, [0.5, 1.0, 2.0], rtol=0, atol=1e-9)
    assert np.allclose(log.y, [0.0, 0.0, 2.0], rtol=0, atol=1e-9)
    # 3 -> -3 rad is 0.283 rad through pi, not 6 rad through 0
    mid = 3.0 + (2 * math.pi - 6.0) / 2
    assert abs(math.remainder(log.yaw[1] - mid, 2 * math.pi)) <= 1e-9
    assert np.isnan(log.rss).tolist() == [False, True, True]  # NaN, and below -45 dBm


@settings(max_examples=60, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi), st.floats(0.0, 1.0))
def test_yaw_interpolation_stays_on_the_short_arc(a, b, f) -> None:
    track = PoseTrack.from_rows([(0, 0.0, 0.0, a), (10**9, 1.0, 0.0, b)])
    _, _, yaw, inside = interpolate(track, np.array([int(f * 1e9)]))
    turn = math.remainder(b - a, 2 * math.pi)
    assert inside.all()
    assert abs(math.remainder(yaw[0] - (a + f * turn), 2 * math.pi)) <= 1e-6


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _write_raw(path: Path, messages: list[tuple[str, str, int, object]], storage="mcap"):
    """A bag of arbitrary messages: (topic, type, receive ns, message)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = _typestore()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as w:
        conns = {}
        for topic, typ, ns, msg in sorted(messages, key=lambda m: m[2]):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, typ, typestore=ts)
            w.write(conns[topic], ns, ts.serialize_cdr(msg, typ))
    return path


def _header(ts, ns: int, frame: str = "map"):
    T = ts.types
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
        sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame)


def _transform(ts, ns, parent, child, x, y, yaw):
    T = ts.types
    return T["geometry_msgs/msg/TransformStamped"](
        header=_header(ts, ns, parent), child_frame_id=child,
        transform=T["geometry_msgs/msg/Transform"](
            translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0),
            rotation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2),
                                                       w=math.cos(yaw / 2))))


def test_tf_chain_and_a_field_of_any_message_with_header_stamps(tmp_path) -> None:
    """map -> odom static (10, 0, 90°) on /tf_static, odom -> r0/base_link moving on /tf;
    readings in sensor_msgs/Temperature.temperature, header stamps 1 s before receipt."""
    ts = _typestore()
    T = ts.types
    tf = T["tf2_msgs/msg/TFMessage"]
    s0 = START_NS
    msgs = [("/tf_static", "tf2_msgs/msg/TFMessage", s0,
             tf(transforms=[_transform(ts, s0, "map", "odom", 10.0, 0.0, math.pi / 2)]))]
    for k in range(5):
        ns = s0 + k * 10**9
        msgs.append(("/tf", "tf2_msgs/msg/TFMessage", ns,
                     tf(transforms=[_transform(ts, ns, "odom", "r0/base_link", float(k), 0.0,
                                               0.0)])))
    for k in range(3):  # stamped at 1.5, 2.5, 3.5 s, received 1 s later
        ns = s0 + 1_500_000_000 + k * 10**9
        msgs.append(("/r0/temp", "sensor_msgs/msg/Temperature", ns + 10**9,
                     T["sensor_msgs/msg/Temperature"](header=_header(ts, ns),
                                                      temperature=-40.0 - k, variance=0.0)))
    bag = _write_raw(tmp_path / "tf.mcap", msgs)
    opts = BagOptions(pose_topic="/tf", rss_topics=(parse_rss_topic("/{robot}/temp"),),
                      rss_field="temperature", base_frame="{robot}/base_link")
    log = read_bag(bag, opts).log
    assert log.robots() == ("r0",)
    assert np.allclose(log.x, 10.0, rtol=0, atol=1e-9)  # odom's x axis is map's y axis
    assert np.allclose(log.y, [1.5, 2.5, 3.5], rtol=0, atol=1e-9)
    assert np.allclose(log.yaw, math.pi / 2, rtol=0, atol=1e-9)
    assert np.allclose(log.t, [0.0, 1.0, 2.0], rtol=0, atol=1e-9)  # from the first stamp: 1.5 s
    assert log.rss.tolist() == [-40.0, -41.0, -42.0]
    with pytest.raises(InputError, match="topic /tf: expected a chain of transforms from "
                                         "'earth' to 'r0/base_link'"):
        read_bag(bag, BagOptions(pose_topic="/tf", pose_frame="earth",
                                 rss_topics=opts.rss_topics, rss_field="temperature",
                                 base_frame="{robot}/base_link"))


def test_pose_stamped_and_one_robot_named_by_the_bag(tmp_path) -> None:
    ts = _typestore()
    T = ts.types
    msgs = []
    for k in range(4):
        ns = START_NS + k * 10**9
        pose = T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=float(k), y=1.0, z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
        msgs.append(("/pose", "geometry_msgs/msg/PoseStamped", ns,
                     T["geometry_msgs/msg/PoseStamped"](header=_header(ts, ns), pose=pose)))
        msgs.append(("/rssi", "std_msgs/msg/Int16", ns + 5 * 10**8,
                     T["std_msgs/msg/Int16"](data=-40 - k)))
    bag = _write_raw(tmp_path / "scout.mcap", msgs)
    opts = BagOptions(pose_topic="/pose", rss_topics=(parse_rss_topic("/rssi:omni:0"),))
    got = read_bag(bag, opts)
    assert got.log.robots() == ("scout",) and got.dropped == {"scout": 1}
    assert np.allclose(got.log.x, [0.5, 1.5, 2.5], rtol=0, atol=1e-9)
    named = read_bag(bag, BagOptions(pose_topic="/pose", rss_topics=opts.rss_topics,
                                     robot="r7"))
    assert named.log.robots() == ("r7",)


@pytest.fixture(scope="module")
def bad_bags(tmp_path_factory) -> dict[str, Path]:
    """A good one-robot bag, one whose poses start after its readings, a truncated one."""
    tmp_path = tmp_path_factory.mktemp("bad")
    poses, readings = _streams()
    good = write_streams(tmp_path / "good.mcap", storage="mcap", poses=poses,
                         readings=readings)
    late = write_streams(tmp_path / "late", storage="sqlite3",
                         poses=_streams(t0=100.0)[0], readings=readings)
    data = good.read_bytes()
    corrupt = tmp_path / "corrupt.mcap"
    corrupt.write_bytes(data[: len(data) // 2])
    return {"good": good, "late": late, "corrupt": corrupt}


@pytest.mark.parametrize("case,args,needles", [
    ("missing topic", ["good", "--rss-topic", "/{robot}/rss_a0:a0:0.5"],
     ["good.mcap: topic /r0/rss_a0: expected a reading topic (antenna a0) for robot 'r0'",
      "no such topic"]),
    ("wrong type", ["good", "--pose-topic", "/{robot}/rss"],
     ["good.mcap: topic /r0/rss: expected poses of type nav_msgs/msg/Odometry",
      "found type std_msgs/msg/Float32"]),
    ("wrong reading type", ["good", "--rss-topic", "/{robot}/odom"],
     ["good.mcap: topic /r0/odom: expected readings of type std_msgs/msg/Float32",
      "found type nav_msgs/msg/Odometry"]),
    ("no pose before the first reading", ["late"],
     ["late: topic /r0/odom: expected a pose at or before the first reading of robot 'r0'",
      "poses from 1700000100.000 s"]),
    ("corrupt file", ["corrupt"], ["corrupt.mcap: expected a readable rosbag2 bag",
                                   "corrupt"]),
    ("pattern matching no robot", ["good", "--pose-topic", "/fleet/{robot}/odom",
                                   "--rss-topic", "/fleet/{robot}/rss"],
     ["good.mcap: topic /fleet/{robot}/odom, /fleet/{robot}/rss: expected topics matching",
      "no robot; the bag's topics: /r0/odom, /r0/rss"]),
    ("not a number field", ["good", "--rss-field", "level"],
     ["good.mcap: topic /r0/rss: expected a numeric field 'level'"]),
    ("offset of an unnamed robot", ["good", "--rss-topic", "/{robot}/rss:omni:r1=0"],
     ["--rss-topic: OFFSET_RAD: expected an offset for robot 'r0'"]),
])
def test_bad_bags_are_one_line_naming_bag_and_topic(bad_bags, capsys, case, args,
                                                    needles) -> None:
    bags = bad_bags
    argv = [str(bags[args[0]]), *args[1:], "--no-region"]
    status, out, err = _run(capsys, argv)
    assert status == 2 and out == "", case
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("localize-emitter: error: "), err
    for needle in needles:
        assert needle in lines[0], (case, lines[0])


@pytest.mark.parametrize("argv,needle", [
    (["--rss-topic", "/a:b:c:d"], "--rss-topic"),
    (["--pose-topic", "/{robot}/{x}"], "--pose-topic"),
    (["--typestore", "noetic"], "--typestore"),
    (["--sensitivity", "loud"], "--sensitivity"),
    (["--every", "-1"], "--every"),
    (["--follow", "--fuse"], "--follow"),
])
def test_bad_flags(tmp_path, capsys, argv, needle) -> None:
    status, _, err = _run(capsys, [str(tmp_path / "x.csv"), *argv])
    assert status == 2 and err.count("\n") == 1 and needle in err, err


def test_follow_a_bag_updates_then_the_batch_result(patrols, capsys) -> None:
    plan, rows, folder = patrols["omni"]
    bag = write_bag(rows, folder / "follow.mcap", storage="mcap")
    status, out, _ = _run(capsys, [str(bag), "--json", "--no-region"])
    batch = json.loads(out)
    status, out, err = _run(capsys, [str(bag), "--follow", "--every", "20", "--json",
                                     "--no-region"])
    assert status == 0 and err == ""
    ups = [json.loads(line) for line in out.splitlines()]
    assert len(ups) >= 3
    assert [u["follow"]["update"] for u in ups] == list(range(len(ups)))
    assert [u["follow"]["final"] for u in ups] == [False] * (len(ups) - 1) + [True]
    times = [u["follow"]["log_time_s"] for u in ups]
    assert times == sorted(times) and ups[-1]["follow"]["readings"] == len(rows["t"])
    last = {k: v for k, v in ups[-1].items() if k != "follow"}
    assert last == batch


def test_follow_a_csv_being_written(patrols, tmp_path, capsys) -> None:
    """A thread writes the log in chunks of about 20 s of log time, time-ordered, while
    the command follows it; the last update equals the batch estimate of the whole file."""
    import threading
    import time

    plan, rows, _ = patrols["omni"]
    full = write_log(rows, tmp_path / "full.csv")
    lines = full.read_text(encoding="utf-8").splitlines(keepends=True)
    header, body = lines[0], lines[1:]
    body.sort(key=lambda ln: float(ln.split(",")[1]))  # as robots would log live
    live = tmp_path / "live.csv"
    live.write_text(header, encoding="utf-8")
    t_of = np.array([float(ln.split(",")[1]) for ln in body])
    cuts = np.searchsorted(t_of, np.arange(20.0, t_of.max() + 20.0, 20.0))

    def writer() -> None:
        start = 0
        with open(live, "a", encoding="utf-8") as fh:
            for end in cuts.tolist():
                time.sleep(0.3)
                chunk = "".join(body[start:end])
                if chunk:  # end a chunk mid-line: the follower must wait for the rest
                    fh.write(chunk[:-5])
                    fh.flush()
                    time.sleep(0.05)
                    fh.write(chunk[-5:])
                    fh.flush()
                start = end

    thread = threading.Thread(target=writer)
    thread.start()
    try:
        status, out, err = _run(capsys, [str(live), "--follow", "--every", "15", "--idle",
                                         "1.5", "--json", "--no-region"])
    finally:
        thread.join()
    assert status == 0 and err == ""
    ups = [json.loads(line) for line in out.splitlines()]
    assert len(ups) >= 3 and ups[-1]["follow"]["final"]
    times = [u["follow"]["log_time_s"] for u in ups]
    assert times == sorted(times)
    _, batch_out, _ = _run(capsys, [str(live), "--json", "--no-region"])
    batch = json.loads(batch_out)
    assert {k: v for k, v in ups[-1].items() if k not in ("follow", "log")} == {
        k: v for k, v in batch.items() if k != "log"}


def test_follow_ctrl_c_prints_the_last_estimate_as_final_and_130(patrols, tmp_path, capsys,
                                                                 monkeypatch) -> None:
    import localize.cli as cli

    plan, rows, folder = patrols["omni"]
    csv = write_log(rows, tmp_path / "log.csv")
    real = cli.follow

    def interrupted(*args, **kwargs):
        for k, update in enumerate(real(*args, **kwargs)):
            yield update
            if k == 1:
                raise KeyboardInterrupt

    monkeypatch.setattr(cli, "follow", interrupted)
    status, out, err = _run(capsys, [str(csv), "--follow", "--every", "20", "--no-region"])
    assert status == 130 and err.strip() == "localize-emitter: interrupted"
    lines = out.splitlines()
    assert len(lines) == 3
    assert lines[1].startswith("[update 1 ") and lines[2].startswith("[final 2 ")
    assert lines[2].split("] ", 1)[1] == lines[1].split("] ", 1)[1]


def test_simulate_formats_and_atomic_replacement(patrols, tmp_path, capsys) -> None:
    plan, rows, folder = patrols["directional"]
    for fmt, out, runs in (("sqlite3", tmp_path / "run", 2), ("mcap", tmp_path / "run.mcap", 1)):
        for _ in range(runs):  # a second run replaces the first bag
            argv = ["simulate", "--plan", str(folder / "plan.yaml"), "--emitter", "27,17",
                    "--format", fmt, "--out", str(out), "--seed", "3"]
            assert run_study(argv) == 0
        said = capsys.readouterr().out.splitlines()
        assert said[-1].startswith(f"read it with: localize-emitter {out} --pose-topic")
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
        log = read_bag(out, BagOptions(rss_topics=tuple(
            parse_rss_topic(f) for f in _flags(plan)[1::2]))).log
        assert np.allclose(log.rss, rows["rss_dbm"], rtol=0, atol=1e-4, equal_nan=True)
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["metadata.yaml",
                                                                    "run.db3"]
    assert run_study(["simulate", "--plan", str(folder / "plan.yaml"), "--emitter", "1,1",
                      "--format", "mcap", "--out", str(tmp_path / "x.db3")]) == 2
    assert run_study(["simulate", "--plan", str(folder / "plan.yaml"), "--emitter", "1,1",
                      "--format", "rosbag", "--out", str(tmp_path / "y")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("run-study: error: --out: expected a mcap bag")
    assert err[1].startswith("run-study: error: --format: expected csv, sqlite3 or mcap")
