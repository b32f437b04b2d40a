"""Reading a ROS 2 bag (rosbag2 folder, SQLite3 or MCAP storage, or a single ``.mcap`` /
``.db3`` file) into the :class:`~localize.logs.RssLog` the CSV reader returns, so the rest
of the chain does not know where a log came from (``docs/contracts.md``, "RSS log (ROS 2
bag)").

Messages are decoded by ``rosbags`` with the definitions the bag carries, else those of the
ROS 2 humble (or jazzy) typestore.  Poses come from ``nav_msgs/msg/Odometry``,
``geometry_msgs/msg/PoseStamped``, ``PoseWithCovarianceStamped``, or ``tf2_msgs/msg/TFMessage``
(``/tf`` and ``/tf_static``, the chain from ``pose_frame`` to ``base_frame``); readings from
``std_msgs`` numbers or from a numeric field of any message (``rss_field``).  Each reading
gets the pose interpolated at its stamp (:mod:`localize.bag_poses`).
"""

from __future__ import annotations

import math
import os
import sqlite3
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from geometry import InputError
from geometry.errors import describe

from .bag_poses import POSE_TYPES, TF_TYPE, PoseTrack, TfStore, interpolate, message_stamp
from .logs import RssLog
from .topics import RssTopic, TopicPattern

__all__ = ["BagLog", "BagOptions", "NUMBER_TYPES", "TYPESTORES", "is_bag", "read_bag"]

#: Reading types read without ``rss_field`` (their ``data`` field).
NUMBER_TYPES = tuple(f"std_msgs/msg/{n}" for n in (
    "Float32", "Float64", "Int8", "Int16", "Int32", "Int64", "UInt8", "UInt16", "UInt32",
    "UInt64"))
#: Typestores for bags that carry no message definitions.
TYPESTORES = ("humble", "jazzy")
_BAG_FILES = (".mcap", ".db3")


@dataclass(frozen=True)
class BagOptions:
    """Which topics of a bag hold what (``localize-emitter`` flags of the same names).

    Attributes
    ----------
    pose_topic
        Pattern of the pose topics (``/{robot}/odom``), or the tf topic (``/tf``).
    rss_topics
        One :class:`~localize.topics.RssTopic` per antenna.
    rss_field
        Dotted path of the reading in the reading messages (``signal.dbm``, ``values[0]``);
        None: the ``data`` of a :data:`NUMBER_TYPES` message.
    robot
        The robot's name when no pattern holds ``{robot}``; None: the bag's file name.
    pose_frame, base_frame
        The tf chain from ``pose_frame`` to ``base_frame`` (``base_frame`` may hold
        ``{robot}``); only for a tf pose topic.
    sensitivity_dbm
        A reading below it is missing (as NaN is); ``-inf``: only NaN is missing.
    typestore
        ``humble`` or ``jazzy``: the definitions of a bag that carries none.
    """

    pose_topic: str = "/{robot}/odom"
    rss_topics: tuple[RssTopic, ...] = (RssTopic(TopicPattern("/{robot}/rss", "--rss-topic")),)
    rss_field: str | None = None
    robot: str | None = None
    pose_frame: str = "map"
    base_frame: str = "base_link"
    sensitivity_dbm: float = -math.inf
    typestore: str = "humble"

    def __post_init__(self) -> None:
        if not self.rss_topics:
            raise InputError("BagOptions", "rss_topics", "at least one reading topic", "none")
        if self.typestore not in TYPESTORES:
            raise InputError("BagOptions", "typestore", "humble or jazzy",
                             describe(self.typestore))
        if math.isnan(self.sensitivity_dbm) or self.sensitivity_dbm == math.inf:
            raise InputError("BagOptions", "sensitivity_dbm", "a number of dBm or -inf",
                             describe(self.sensitivity_dbm))


@dataclass(frozen=True, eq=False)
class BagLog:
    """A bag read into a log.

    Attributes
    ----------
    log
        The readings with their interpolated poses, by robot, then time, then antenna (the
        order of ``rss_topics``); ``t`` in seconds from the earliest reading kept.
    dropped
        Per robot, the readings outside its pose stream's time span (left out of ``log``).
    start_ns
        The stamp of ``t = 0``, nanoseconds.
    """

    log: RssLog
    dropped: dict[str, int] = field(default_factory=dict)
    start_ns: int = 0

    @property
    def notes(self) -> list[str]:
        """One line for the command's summary when readings were dropped."""
        total = sum(self.dropped.values())
        if not total:
            return []
        per = ", ".join(f"{r}: {n}" for r, n in self.dropped.items() if n)
        return [f"{self.log.source}: {total} reading(s) outside the pose stream's time span "
                f"dropped ({per})"]


def is_bag(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` names a bag (a folder, or a ``.mcap`` / ``.db3`` file) rather than
    a CSV log."""
    p = Path(path)
    return p.is_dir() or p.suffix.lower() in _BAG_FILES


def _open(path: Path, options: BagOptions) -> Any:
    """An open rosbags AnyReader, or an InputError naming the bag."""
    # Function-level import: rosbags costs its import time only when a bag is read.
    from rosbags.highlevel import AnyReader, AnyReaderError  # noqa: PLC0415
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    src = str(path)
    if not path.exists():
        raise InputError(src, "", "an existing bag (a rosbag2 folder, or a .mcap or .db3 "
                         "file)", "no such file or folder")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise InputError(src, "", "a rosbag2 folder (with metadata.yaml)",
                         "a folder without metadata.yaml")
    store = get_typestore(Stores.ROS2_HUMBLE if options.typestore == "humble"
                          else Stores.ROS2_JAZZY)
    reader = AnyReader([path], default_typestore=store)
    try:
        reader.open()
    except (AnyReaderError, sqlite3.Error, struct.error, OSError, ValueError, KeyError,
            IndexError, EOFError) as exc:
        raise InputError(src, "", "a readable rosbag2 bag", "a corrupt or unreadable file ("
                         + describe(" ".join(str(exc).split()), 120) + ")") from None
    except Exception as exc:  # the storage plugins raise their own types on bad bytes
        if type(exc).__module__.split(".")[0] not in ("rosbags", "apsw"):
            raise
        raise InputError(src, "", "a readable rosbag2 bag", "a corrupt or unreadable file ("
                         + describe(" ".join(str(exc).split()), 120) + ")") from None
    return reader


def _robots(src: str, topics: dict[str, str], options: BagOptions,
            patterns: Sequence[TopicPattern]) -> list[str]:
    """The robots of the bag: the names ``{robot}`` takes in its topics, in bag order."""
    if not any(p.per_robot for p in patterns):
        return [options.robot if options.robot is not None else _bag_name(src)]
    found: list[str] = []
    for topic in topics:
        for p in patterns:
            name = p.match(topic) if p.per_robot else None
            if name and name not in found:
                found.append(name)
    if not found:
        shown = ", ".join(p.text for p in patterns if p.per_robot)
        raise InputError(src, f"topic {shown}", "topics matching the pattern (one per robot)",
                         f"no robot; the bag's topics: {_listing(topics)}")
    return found


def _bag_name(src: str) -> str:
    p = Path(src.rstrip("/"))
    return p.stem if p.suffix.lower() in _BAG_FILES else p.name


def _listing(topics: dict[str, str]) -> str:
    return describe(", ".join(topics) or "none", 160).strip("'\"")


def _topic(src: str, topics: dict[str, str], topic: str, what: str, robot: str) -> str:
    """``topic`` as the bag spells it (leading ``/`` optional), or a missing-topic error."""
    want = topic if topic.startswith("/") else "/" + topic
    for name in topics:
        if (name if name.startswith("/") else "/" + name) == want:
            return name
    whose = f" for robot {robot!r}" if robot else ""
    raise InputError(src, f"topic {topic}", f"{what}{whose}",
                     f"no such topic; the bag's topics: {_listing(topics)}")


def _field_value(msg: Any, path: str) -> Any:
    """The value at a dotted path with optional ``[i]`` indices (``a.b[2].c``)."""
    value = msg
    for part in path.split("."):
        name, _, rest = part.partition("[")
        if name:
            value = getattr(value, name)
        while rest:
            idx, _, rest = rest.partition("]")
            value = value[int(idx)]
            rest = rest.lstrip("[")
    return value


def _number(src: str, topic: str, msgtype: str, options: BagOptions) -> Any:
    """How to get the reading out of one message of ``topic``."""
    if options.rss_field is None:
        if msgtype not in NUMBER_TYPES:
            raise InputError(src, f"topic {topic}", "readings of type std_msgs/msg/Float32, "
                             "Float64 or an integer type (or --rss-field PATH of a numeric "
                             "field)", f"type {msgtype}")
        return lambda msg: msg.data
    path = options.rss_field
    return lambda msg: _field(src, topic, msgtype, msg, path)


def _field(src: str, topic: str, msgtype: str, msg: Any, path: str) -> float:
    try:
        raw = _field_value(msg, path)
    except (AttributeError, IndexError, ValueError, TypeError):
        raw = None
    if isinstance(raw, (bool, np.bool_)) or not isinstance(raw, (int, float, np.number)):
        raise InputError(src, f"topic {topic}", f"a numeric field {path!r} (--rss-field) in "
                         f"its messages", f"type {msgtype} without it"
                         if raw is None else f"{describe(raw)} there")
    return float(raw)


def _check_pose_type(src: str, topic: str, msgtype: str) -> None:
    if msgtype != TF_TYPE and msgtype not in POSE_TYPES:
        raise InputError(src, f"topic {topic}", "poses of type nav_msgs/msg/Odometry, "
                         "geometry_msgs/msg/PoseStamped, PoseWithCovarianceStamped or "
                         "tf2_msgs/msg/TFMessage", f"type {msgtype}")


def _corrupt(src: str, topic: str, exc: BaseException) -> InputError:
    return InputError(src, f"topic {topic}" if topic else "", "a readable message stream",
                      f"a corrupt file ({describe(' '.join(str(exc).split()), 80)})")


def _read_all(reader: Any, src: str, handlers: dict[str, Any]) -> None:
    """One pass over the bag: each message of a topic in ``handlers`` decoded and handed
    to its handler with its receive stamp; a message that does not decode, or a storage
    that breaks off, is an InputError naming the topic."""
    from rosbags.highlevel import AnyReaderError  # noqa: PLC0415 - see _open

    conns = [c for c in reader.connections if c.topic in handlers]
    topic = ""
    try:
        for conn, ns, raw in reader.messages(connections=conns):
            topic = conn.topic
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except (AnyReaderError, struct.error, ValueError, IndexError) as exc:
                raise InputError(src, f"topic {topic}", f"messages of type {conn.msgtype}",
                                 f"one that does not decode ({describe(str(exc), 80)})"
                                 ) from None
            handlers[topic](msg, int(ns))
    except (sqlite3.Error, struct.error, OSError, EOFError) as exc:
        raise _corrupt(src, topic, exc) from None
    except Exception as exc:  # the storage plugins raise their own types on bad bytes
        if isinstance(exc, InputError) or type(exc).__module__.split(".")[0] not in (
                "rosbags", "apsw"):
            raise
        raise _corrupt(src, topic, exc) from None


@dataclass
class _Robot:
    """What is read for one robot: its pose topic and rows, its reading topics and rows."""

    name: str
    pose_topic: str
    rss_topics: list[str]
    poses: list[tuple[int, float, float, float]] = field(default_factory=list)
    readings: list[list[tuple[int, float]]] = field(default_factory=list)


def _handlers(src: str, topics: dict[str, str], robots: list[_Robot], options: BagOptions,
              tf: TfStore) -> dict[str, Any]:
    """A handler per topic to read, appending to the robots' rows (or to ``tf``)."""
    out: dict[str, Any] = {}
    shared: dict[str, list[tuple[int, float, float, float]]] = {}
    for rb in robots:
        msgtype = topics[rb.pose_topic]
        if msgtype == TF_TYPE:
            out[rb.pose_topic] = lambda m, ns: tf.add(m, ns, False)
            static = next((t for t, ty in topics.items()
                           if t.lstrip("/") == "tf_static" and ty == TF_TYPE), None)
            if static is not None:
                out[static] = lambda m, ns: tf.add(m, ns, True)
        elif rb.pose_topic in shared:  # robots named by their readings share the poses
            rb.poses = shared[rb.pose_topic]
        else:
            get, rows = POSE_TYPES[msgtype], rb.poses
            shared[rb.pose_topic] = rows
            out[rb.pose_topic] = lambda m, ns, get=get, rows=rows: rows.append(
                (message_stamp(m, ns), *get(m)))
        for topic in rb.rss_topics:
            value, rows = _number(src, topic, topics[topic], options), []
            rb.readings.append(rows)
            out[topic] = lambda m, ns, value=value, rows=rows: rows.append(
                (message_stamp(m, ns), float(value(m))))
    return out


def read_bag(path: str | os.PathLike[str], options: BagOptions = BagOptions()) -> BagLog:
    """Read a bag's poses and readings into a log.

    Parameters
    ----------
    path
        A rosbag2 folder (SQLite3 or MCAP storage), or a single ``.mcap`` or ``.db3`` file.
    options
        The topics, the reading field, the frames; :class:`BagOptions`.

    Returns
    -------
    BagLog
        The log (its ``source`` the path as given), the readings dropped outside each
        robot's pose span, and the stamp of ``t = 0``.

    Raises
    ------
    InputError
        One line naming the bag, the topic and what was expected: a missing, corrupt or
        unreadable bag, a pattern that matches no robot, a missing topic, a topic of the
        wrong type, a reading field that is not a number, no tf chain between the frames,
        a robot with readings but no pose within their time span.

    Notes
    -----
    A message's stamp is its header's when it has a header with a non-zero stamp, else the
    time the bag received it.  Each reading's pose is the pose stream interpolated at its
    stamp (x and y linearly, yaw the shorter way round); a reading before the first pose
    or after the last is dropped and counted.  NaN, ±inf, or a value below
    ``sensitivity_dbm`` is a missing reading (NaN in the log).
    """
    src = str(path)
    patterns = [TopicPattern(options.pose_topic), *(r.pattern for r in options.rss_topics)]
    reader = _open(Path(path), options)
    tf = TfStore()
    try:
        topics = {c.topic: c.msgtype for c in reader.connections}
        robots = [_plan_robot(src, topics, name, options, patterns)
                  for name in _robots(src, topics, options, patterns)]
        _read_all(reader, src, _handlers(src, topics, robots, options, tf))
    finally:
        reader.close()
    columns: dict[str, list[np.ndarray]] = {k: [] for k in (
        "robot", "ns", "x", "y", "yaw", "antenna", "offset", "rss")}
    dropped: dict[str, int] = {}
    for rb in robots:
        track = (tf.track(src, rb.pose_topic, options.pose_frame,
                          options.base_frame.replace("{robot}", rb.name))
                 if topics[rb.pose_topic] == TF_TYPE else PoseTrack.from_rows(rb.poses))
        dropped[rb.name] = _robot_rows(src, rb, track, options, columns)
    ns = np.concatenate(columns["ns"]) if columns["ns"] else np.zeros(0, np.int64)
    start = int(ns.min()) if ns.size else 0
    cols: dict[str, Any] = {k: (np.concatenate(v) if v else np.zeros(0))
                            for k, v in columns.items() if k != "ns"}
    cols["t"] = (ns - start) / 1e9
    return BagLog(RssLog(source=src, **cols), dropped, start)


def _plan_robot(src: str, topics: dict[str, str], robot: str, options: BagOptions,
                patterns: list[TopicPattern]) -> _Robot:
    """The robot's topics, each checked to be in the bag with a usable type."""
    name = robot if any(p.per_robot for p in patterns) else ""
    pose = _topic(src, topics, patterns[0].topic_for(robot),
                  "a pose topic (Odometry, PoseStamped, PoseWithCovarianceStamped or /tf)",
                  name)
    _check_pose_type(src, pose, topics[pose])
    rss = []
    for r in options.rss_topics:
        topic = _topic(src, topics, r.pattern.topic_for(robot),
                       f"a reading topic (antenna {r.antenna})", name)
        _number(src, topic, topics[topic], options)
        r.offset_for(robot)
        rss.append(topic)
    return _Robot(robot, pose, rss)


def _robot_rows(src: str, rb: _Robot, track: PoseTrack, options: BagOptions,
                columns: dict[str, list[np.ndarray]]) -> int:
    """One robot's rows appended to ``columns``; returns how many readings were dropped."""
    arrays = [np.array(rows, dtype=float).reshape(-1, 2) for rows in rb.readings]
    s = np.concatenate([np.array([r[0] for r in rows], dtype=np.int64) for rows in rb.readings])
    v = np.concatenate([a[:, 1] for a in arrays])
    k = np.concatenate([np.full(a.shape[0], j) for j, a in enumerate(arrays)])
    with np.errstate(invalid="ignore"):
        v[~np.isfinite(v) | (v < options.sensitivity_dbm)] = np.nan
    order = np.lexsort((k, s))
    s, v, k = s[order], v[order], k[order]
    if s.size == 0:
        return 0
    x, y, yaw, inside = interpolate(track, s)
    if not inside.any():
        raise InputError(src, f"topic {rb.pose_topic}", f"a pose at or before the first "
                         f"reading of robot {rb.name!r} and one after it",
                         track.describe_span(s))
    ants = np.array([r.antenna for r in options.rss_topics], dtype=str)
    offs = np.array([r.offset_for(rb.name) for r in options.rss_topics], dtype=float)
    columns["robot"].append(np.full(int(inside.sum()), rb.name, dtype=object))
    columns["ns"].append(s[inside])
    columns["x"].append(x[inside])
    columns["y"].append(y[inside])
    columns["yaw"].append(yaw[inside])
    columns["antenna"].append(ants[k[inside]])
    columns["offset"].append(offs[k[inside]])
    columns["rss"].append(v[inside])
    return int((~inside).sum())
