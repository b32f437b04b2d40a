"""The simulator's log as a ROS 2 bag: what a robot running ROS 2 would have recorded.

:func:`write_bag` writes the rows of :func:`studies.sim.simulate.simulate_log` as a rosbag2
recording (SQLite3 or MCAP storage) with the ``rosbags`` writer, per robot ``R``:

- ``/R/odom``: ``nav_msgs/msg/Odometry`` at every reading pose, frame ``map``, child frame
  ``R/base_link``, the logged x, y and yaw (a quaternion about z);
- ``/R/rss`` (omni) or ``/R/rss_a0``, ``/R/rss_a1``, ... (one per directional antenna):
  ``std_msgs/msg/Float32``, the reading in dBm, NaN when nothing was received.

Every message is stamped (header and bag time alike) at :data:`START_NS` plus the row's
``t``.  :func:`write_streams` writes any pose and reading streams the same way (the
benchmarks use it for odometry faster than the readings).  The bag appears whole or not at
all: it is written into a hidden folder beside the target and renamed into place.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from geometry.errors import InputError, describe

from .simulate import LOG_COLUMNS

__all__ = ["BAG_FORMATS", "START_NS", "rss_topic_flags", "write_bag", "write_streams"]

#: The storage formats :func:`write_bag` writes.
BAG_FORMATS = ("sqlite3", "mcap")
#: Stamp of ``t = 0``: 2023-11-14 22:13:20 UTC, so the bag looks like a recording.
START_NS = 1_700_000_000 * 10**9

_SINGLE_FILE = {".mcap": "mcap", ".db3": "sqlite3"}


def _stamp(typestore, ns: int):
    time_cls = typestore.types["builtin_interfaces/msg/Time"]
    return time_cls(sec=ns // 10**9, nanosec=ns % 10**9)


def _odometry(typestore, ns: int, robot: str, x: float, y: float, yaw: float):
    """One Odometry message (zero covariance and twist)."""
    t = typestore.types
    header = t["std_msgs/msg/Header"](stamp=_stamp(typestore, ns), frame_id="map")
    quat = t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2.0),
                                            w=math.cos(yaw / 2.0))
    pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                       orientation=quat)
    vec = t["geometry_msgs/msg/Vector3"]
    twist = t["geometry_msgs/msg/Twist"](linear=vec(x=0.0, y=0.0, z=0.0),
                                         angular=vec(x=0.0, y=0.0, z=0.0))
    zeros = np.zeros(36)
    return t["nav_msgs/msg/Odometry"](
        header=header, child_frame_id=f"{robot}/base_link",
        pose=t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=zeros),
        twist=t["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=zeros))


def rss_topic_flags(offsets: Mapping[str, Mapping[str, float]]) -> list[str]:
    """The ``localize-emitter --rss-topic`` values that read a bag of :func:`write_bag`:
    ``offsets`` maps each robot to its antennas' offsets (antenna id to radians).

    Examples
    --------
    >>> rss_topic_flags({"r0": {"omni": 0.0}, "r1": {"omni": 0.0}})
    ['/{robot}/rss:omni:0.0']
    >>> rss_topic_flags({"r0": {"a0": 0.5, "a1": -0.5}, "r1": {"a0": 0.75, "a1": -0.75}})
    ['/{robot}/rss_a0:a0:r0=0.5,r1=0.75', '/{robot}/rss_a1:a1:r0=-0.5,r1=-0.75']
    """
    antennas: list[str] = []
    for per in offsets.values():
        antennas += [a for a in per if a not in antennas]
    out = []
    for a in antennas:
        values = {r: float(per[a]) for r, per in offsets.items() if a in per}
        same = len(set(values.values())) == 1
        spec = (repr(next(iter(values.values()))) if same
                else ",".join(f"{r}={v!r}" for r, v in values.items()))
        out.append(f"/{{robot}}/{_rss_name(a)}:{a}:{spec}")
    return out


def _rss_name(antenna: str) -> str:
    return "rss" if antenna == "omni" else f"rss_{antenna}"


def write_streams(path: str | os.PathLike[str], *, storage: str,
                  poses: Mapping[str, Sequence[np.ndarray]],
                  readings: Mapping[tuple[str, str], Sequence[np.ndarray]]) -> Path:
    """Write pose and reading streams as a rosbag2 recording, atomically.

    Parameters
    ----------
    path
        The bag folder to write, or a single ``.mcap`` / ``.db3`` file.  An existing bag
        folder (one with ``metadata.yaml``) or file there is replaced.
    storage
        ``sqlite3`` or ``mcap`` (:data:`BAG_FORMATS`).
    poses
        Robot id to ``(t, x, y, yaw)`` arrays: one Odometry message per entry on
        ``/ROBOT/odom``.
    readings
        ``(robot, antenna)`` to ``(t, rss_dbm)`` arrays (NaN: nothing received): one
        Float32 per entry on ``/ROBOT/rss`` (omni) or ``/ROBOT/rss_ANTENNA``.

    Returns
    -------
    Path
        ``path``.  Messages are written in time order, poses first at equal stamps.
    """
    # Function-level import: rosbags is needed only when a bag is written.
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    if storage not in BAG_FORMATS:
        raise InputError("write_streams", "storage", "sqlite3 or mcap", describe(storage))
    out = Path(path)
    single = _SINGLE_FILE.get(out.suffix)
    if single is not None and single != storage:
        raise InputError("write_streams", "path", f"a {storage} bag (a folder, or a "
                         f"{'.mcap' if storage == 'mcap' else '.db3'} file)", str(out))
    _check_replaceable(out)
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    float32 = typestore.types["std_msgs/msg/Float32"]
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_root = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".part", dir=out.parent))
    try:
        bag_dir = tmp_root / (out.stem if single else out.name)
        writer = Writer(bag_dir, version=9, storage_plugin=plugin)
        with writer:
            events: list[tuple[np.ndarray, int, int]] = []  # (stamps ns, stream, kind)
            streams: list[tuple[object, str, str, Sequence[np.ndarray]]] = []
            for robot, cols in poses.items():
                conn = writer.add_connection(f"/{robot}/odom", "nav_msgs/msg/Odometry",
                                             typestore=typestore)
                streams.append((conn, "odom", robot, cols))
            for (robot, antenna), cols in readings.items():
                conn = writer.add_connection(f"/{robot}/{_rss_name(antenna)}",
                                             "std_msgs/msg/Float32", typestore=typestore)
                streams.append((conn, "rss", robot, cols))
            for k, (_, kind, _, cols) in enumerate(streams):
                ns = START_NS + np.rint(np.asarray(cols[0], float) * 1e9).astype(np.int64)
                events.append((ns, k, 0 if kind == "odom" else 1))
            stamps = np.concatenate([e[0] for e in events])
            stream = np.concatenate([np.full(e[0].size, e[1]) for e in events])
            index = np.concatenate([np.arange(e[0].size) for e in events])
            kind = np.concatenate([np.full(e[0].size, e[2]) for e in events])
            for i in np.lexsort((index, stream, kind, stamps)).tolist():
                conn, what, robot, cols = streams[stream[i]]
                j, ns = int(index[i]), int(stamps[i])
                if what == "odom":
                    msg = _odometry(typestore, ns, robot, float(cols[1][j]), float(cols[2][j]),
                                    float(cols[3][j]))
                    data = typestore.serialize_cdr(msg, "nav_msgs/msg/Odometry")
                else:
                    data = typestore.serialize_cdr(float32(data=np.float32(cols[1][j])),
                                                   "std_msgs/msg/Float32")
                writer.write(conn, ns, data)
        written = bag_dir / f"{bag_dir.name}.{'mcap' if storage == 'mcap' else 'db3'}"
        _replace(written if single else bag_dir, out, tmp_root)
    finally:
        shutil.rmtree(tmp_root, ignore_errors=True)
    return out


def _check_replaceable(out: Path) -> None:
    """Refuse to replace anything but a bag (a folder with metadata.yaml, or a bag file)."""
    if out.is_dir() and not (out / "metadata.yaml").is_file():
        raise InputError("write_streams", "path", "a new path or an existing bag folder",
                         f"a folder without metadata.yaml at {out}")
    if out.exists() and not out.is_dir() and out.suffix not in _SINGLE_FILE:
        raise InputError("write_streams", "path", "a new path or an existing bag",
                         f"a file at {out}")


def _replace(new: Path, out: Path, tmp_root: Path) -> None:
    """Move ``new`` to ``out``; an old bag there goes aside first, then is deleted, so
    ``out`` holds the old bag or the whole new one, never a mixture."""
    if out.is_dir():
        aside = tmp_root / ".old"
        os.replace(out, aside)
        os.replace(new, out)
    else:
        os.replace(new, out)  # a file replaces a file atomically


def write_bag(rows: Mapping[str, np.ndarray], path: str | os.PathLike[str], *,
              storage: str = "sqlite3") -> Path:
    """Write a simulated log as a rosbag2 recording (see the module notes).

    Parameters
    ----------
    rows
        Columns as :func:`~studies.sim.simulate.simulate_log` returns them (at least
        :data:`~studies.sim.simulate.LOG_COLUMNS`): rows by robot, then time, then antenna.
    path
        The bag folder, or a single ``.mcap`` / ``.db3`` file.
    storage
        ``sqlite3`` or ``mcap``.

    Returns
    -------
    Path
        ``path``.  ``localize-emitter`` reads it with ``--pose-topic '/{robot}/odom'`` and
        the ``--rss-topic`` values of :func:`rss_topic_flags`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> rows = {"robot": np.array(["r0", "r0"]), "t": np.array([0.0, 0.2]),
    ...         "x": np.array([1.0, 1.1]), "y": np.zeros(2), "yaw": np.zeros(2),
    ...         "antenna": np.array(["omni", "omni"]), "offset": np.zeros(2),
    ...         "rss_dbm": np.array([-41.5, np.nan])}
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     bag = write_bag(rows, pathlib.Path(folder) / "run1", storage="mcap")
    ...     sorted(p.name for p in bag.iterdir())
    ['metadata.yaml', 'run1.mcap']
    """
    missing = [c for c in LOG_COLUMNS if c not in rows]
    if missing:
        raise InputError("write_bag", f"rows[{missing[0]!r}]", "a log column", "no such column")
    robot = np.asarray(rows["robot"]).astype(str)
    antenna = np.asarray(rows["antenna"]).astype(str)
    t = np.asarray(rows["t"], float)
    poses: dict[str, tuple[np.ndarray, ...]] = {}
    readings: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
    _, first = np.unique(robot, return_index=True)
    for r in robot[np.sort(first)].tolist():
        mine = robot == r
        ants, first_a = np.unique(antenna[mine], return_index=True)
        order = ants[np.argsort(first_a)].tolist()
        at_pose = mine & (antenna == order[0])  # one row per pose
        poses[r] = tuple(np.asarray(rows[c], float)[at_pose] for c in ("t", "x", "y", "yaw"))
        for a in order:
            sel = mine & (antenna == a)
            readings[(r, a)] = (t[sel], np.asarray(rows["rss_dbm"], float)[sel])
    return write_streams(path, storage=storage, poses=poses, readings=readings)
