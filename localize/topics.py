"""Topic patterns of a rosbag2 recording: ``/{robot}/odom`` names one topic per robot.

A pattern is a topic name that may hold ``{robot}`` once; ``{robot}`` stands for one name
component (text without ``/``).  :class:`TopicPattern` matches bag topics and names a
robot's topic; :func:`parse_rss_topic` reads the ``PATTERN[:ANTENNA[:OFFSET_RAD]]`` of
``localize-emitter --rss-topic``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from geometry import InputError
from geometry.errors import describe

__all__ = ["ROBOT", "RssTopic", "TopicPattern", "parse_rss_topic"]

#: The placeholder a pattern may hold once.
ROBOT = "{robot}"


@dataclass(frozen=True)
class TopicPattern:
    """A topic name, or a pattern with ``{robot}`` in it.

    Attributes
    ----------
    text
        The pattern as given (``/{robot}/odom``, ``/tf``).
    source
        What to name in an error about the pattern (a flag).

    Examples
    --------
    >>> p = TopicPattern("/{robot}/odom")
    >>> p.match("/r0/odom"), p.match("/r0/rss"), p.topic_for("r1")
    ('r0', None, '/r1/odom')
    >>> TopicPattern("/odom").match("/odom")
    ''
    """

    text: str
    source: str = "--pose-topic"

    def __post_init__(self) -> None:
        t = self.text
        if not t or any(c.isspace() for c in t):
            raise InputError(self.source, "", "a topic name (no blanks), optionally with "
                             "{robot}", describe(t))
        if t.count(ROBOT) > 1:
            raise InputError(self.source, "", "{robot} at most once", describe(t))
        rest = t.replace(ROBOT, "")
        if "{" in rest or "}" in rest:
            raise InputError(self.source, "", "no placeholder but {robot}", describe(t))

    @property
    def per_robot(self) -> bool:
        """Whether the pattern holds ``{robot}``."""
        return ROBOT in self.text

    def _regex(self) -> re.Pattern[str]:
        head, _, tail = _normal(self.text).partition(ROBOT)
        body = re.escape(head) + ("([^/]+)" + re.escape(tail) if self.per_robot else "")
        return re.compile(body + r"\Z")

    def match(self, topic: str) -> str | None:
        """The robot name ``topic`` gives for ``{robot}``; ``""`` for a pattern without it
        that equals the topic; None when it does not match.  A leading ``/`` is optional on
        either side (ROS 2 names are absolute)."""
        m = self._regex().match(_normal(topic))
        if m is None:
            return None
        return m.group(1) if self.per_robot else ""

    def topic_for(self, robot: str) -> str:
        """The topic of ``robot`` (the pattern itself when it has no ``{robot}``)."""
        return self.text.replace(ROBOT, robot)


def _normal(topic: str) -> str:
    return topic if topic.startswith("/") else "/" + topic


@dataclass(frozen=True)
class RssTopic:
    """Where one antenna's readings are: a topic pattern, the antenna id and its boresight
    offset from the heading, radians (the log's ``antenna`` and ``offset`` columns).

    ``offset`` is one number for every robot, or per robot: ``per_robot`` maps robot names
    to offsets, and ``offset`` (None: none) serves the robots not listed."""

    pattern: TopicPattern
    antenna: str = "omni"
    offset: float | None = 0.0
    per_robot: tuple[tuple[str, float], ...] = ()

    def offset_for(self, robot: str, source: str = "--rss-topic") -> float:
        """The offset of ``robot``'s antenna."""
        for name, off in self.per_robot:
            if name == robot:
                return off
        if self.offset is None:
            raise InputError(source, "OFFSET_RAD", f"an offset for robot {robot!r} "
                             f"(antenna {self.antenna})",
                             f"offsets for {', '.join(n for n, _ in self.per_robot)} only")
        return self.offset


def _radians(source: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise InputError(source, "OFFSET_RAD", "a finite number of radians", describe(text))
    return value


def parse_rss_topic(text: str, source: str = "--rss-topic") -> RssTopic:
    """``PATTERN[:ANTENNA[:OFFSET_RAD]]`` (antenna ``omni`` and offset 0 by default);
    ``OFFSET_RAD`` is a number, or ``ROBOT=RAD`` pairs separated by commas (with at most
    one bare number for the robots not named).

    Examples
    --------
    >>> r = parse_rss_topic("/{robot}/rss_a0:a0:0.7854")
    >>> r.pattern.text, r.antenna, r.offset_for("r0")
    ('/{robot}/rss_a0', 'a0', 0.7854)
    >>> parse_rss_topic("/{robot}/rss").antenna
    'omni'
    >>> r = parse_rss_topic("/{robot}/rss_a0:a0:r0=0.5,r1=0.75")
    >>> r.offset_for("r1"), r.offset
    (0.75, None)
    >>> parse_rss_topic("/r/rss:a0:left")
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: --rss-topic: OFFSET_RAD: expected a finite number of radians, found 'left'
    """
    parts = str(text).split(":")
    if len(parts) > 3:
        raise InputError(source, "", "PATTERN[:ANTENNA[:OFFSET_RAD]] (a topic has no ':')",
                         describe(text))
    pattern = TopicPattern(parts[0], source=source)
    antenna = parts[1].strip() if len(parts) > 1 else "omni"
    if not antenna:
        raise InputError(source, "ANTENNA", "a non-empty antenna id", describe(text))
    if len(parts) < 3:
        return RssTopic(pattern, antenna)
    default: float | None = None
    pairs: list[tuple[str, float]] = []
    for item in parts[2].split(","):
        name, eq, value = item.partition("=")
        if not eq:
            if default is not None:
                raise InputError(source, "OFFSET_RAD", "one offset for the robots not named",
                                 describe(parts[2]))
            default = _radians(source, item.strip())
        elif not name.strip():
            raise InputError(source, "OFFSET_RAD", "ROBOT=RAD with a robot name",
                             describe(item))
        else:
            pairs.append((name.strip(), _radians(source, value.strip())))
    return RssTopic(pattern, antenna, default, tuple(pairs))
