"""``localize-emitter``: estimate the emitter position from one or more RSS logs.

::

    localize-emitter LOG [LOG ...] [--fuse] [--map MAP] [--plan plan.yaml]
                     [--estimator paper|robust] [--shadowing-db DB [--shadowing-corr M]]
                     [--level-drop-db DB] [--no-region] [--json] [--plot FILE]
                     [--pose-topic PATTERN] [--rss-topic PATTERN:ANTENNA:OFFSET_RAD ...]
                     [--rss-field PATH] [--robot NAME] [--pose-frame F] [--base-frame F]
                     [--sensitivity DBM] [--typestore humble|jazzy]
                     [--follow [--every S] [--idle S]] [--workers N]

A LOG is the contract CSV, or a ROS 2 bag (a rosbag2 folder, SQLite3 or MCAP storage, or
a single ``.mcap`` / ``.db3`` file) read by :func:`localize.bags.read_bag` with the topic
flags; readings a bag holds outside its pose streams' time span are dropped, and a
``note:`` line on stderr counts them.

Every argument, the map, the plan and every log are read and validated before any output,
so bad input ends as one stderr line (``localize-emitter: error: ...``, naming the file,
row and column for a log), exit status 2, and nothing written.  A valid log that yields
fewer than two lines is not an error: its result is ``success: false`` with the reason,
exit status 0.  A log with a header and no readings is bad input (exit status 2).

Output, in input order: one readable line per log, or with ``--json`` one JSON object per
log per line (the estimate object of ``docs/contracts.md``, ``docs/estimate.schema.json``).
With ``--fuse`` all the logs are one emitter (several patrols, placements, laps or robots'
separate files): one result for the lot, whose ``log`` is the list of the paths as given
(:func:`localize.localize` with a sequence of logs; robots of different files are
distinct even when their ids repeat).  The robust estimator also computes the 95 %
credible region and the posterior point of every result; ``--no-region`` skips that
(faster; ``region``, ``region_area_m2`` and ``posterior`` are then null).  ``--workers N``
localizes the logs on N processes (:func:`localize.batch.localize_batch`); the output,
still in input order, does not depend on N.
``--plot FILE`` (one log, or ``--fuse``) also writes a PNG of the map, the routes, the
lines, the estimate, its 95 % ellipse, the region and the posterior point.  One
:class:`~localize.RobustSolver` serves all logs of a process.

The map is ``--map`` when given, else the plan's map, else none (then success only needs
two lines).

``--follow LOG`` (one log) re-estimates as the log grows (:mod:`localize.follow`): every
``--every`` seconds of log time, for a bag by replaying it, for a CSV as another process
writes it (the CSV is done when it has not grown for ``--idle`` seconds).  One line, or one
JSON object with a ``follow`` member, per update; the last is the final estimate.  On
Ctrl-C the last estimate is printed again as final, then exit status 130.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, cast

from geometry import InputError, load_map
from geometry.commandline import cli_errors, make_parser, parse_int, parse_number
from geometry.errors import describe
from geometry.planfile import load_plan

from .bags import TYPESTORES, BagOptions, is_bag, read_bag
from .batch import localize_batch
from .follow import Update, follow, replay, watch_csv
from .logs import RssLog, read_log
from .pipeline import ESTIMATORS, Located, localize
from .robust_solver import RobustSolver
from .topics import TopicPattern, parse_rss_topic

__all__ = ["main", "parse_args", "summary_line"]

PROG = "localize-emitter"

#: The library keywords this command sets, and the flag that sets each.
FLAGS = {
    "localize.estimator": "--estimator",
    "localize.shadowing_db": "--shadowing-db",
    "localize.shadowing_corr_m": "--shadowing-corr",
    "localize.level_drop_db": "--level-drop-db",
    "PeakOptions.shadowing_db": "--shadowing-db",
    "PeakOptions.shadowing_corr_m": "--shadowing-corr",
    "PeakOptions.level_drop_db": "--level-drop-db",
    "BagOptions.sensitivity_dbm": "--sensitivity",
    "BagOptions.typestore": "--typestore",
    "follow.every_s": "--every",
    "localize_batch.workers": "--workers",
}


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """Parse and check the command line (not the files); raises InputError."""
    p = make_parser(PROG, "Estimate a concealed emitter's position from RSS logs.")
    p.add_argument("logs", nargs="+", metavar="LOG",
                   help="RSS log(s): the contract CSV of docs/contracts.md, or a ROS 2 bag "
                        "(a rosbag2 folder, or a .mcap or .db3 file)")
    p.add_argument("--map", default=None,
                   help="map file (native YAML, ROS map_server YAML or GeoJSON); "
                        "default: the plan's map, or none")
    p.add_argument("--plan", default=None, help="plan.yaml written by plan-routes (optional)")
    p.add_argument("--estimator", default="robust",
                   help="paper (raw maxima, least squares) or robust (default)")
    p.add_argument("--shadowing-db", default="0",
                   help="shadowing std of the environment, dB, that the robust fits allow "
                        "for (default 0: none)")
    p.add_argument("--shadowing-corr", default="5",
                   help="correlation length of that shadowing, m (default 5)")
    p.add_argument("--level-drop-db", default="10",
                   help="reject edge fits whose level lies more than this far below the "
                        "log's strongest of their antenna kind, dB; inf: no check "
                        "(default 10; raise it for receivers calibrated differently)")
    p.add_argument("--fuse", action="store_true",
                   help="all logs are one emitter: one result for the lot (its JSON 'log' "
                        "is the list of the paths)")
    p.add_argument("--no-region", action="store_true",
                   help="skip the posterior (credible region and posterior point), for speed")
    p.add_argument("--json", action="store_true",
                   help="JSON Lines, one object per result")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="write a PNG of the result (only with exactly one log, or --fuse)")
    p.add_argument("--workers", default="1",
                   help="processes localizing the logs (default 1); the output does not "
                        "depend on it")
    _add_bag_flags(p)
    a = p.parse_args(argv)
    _check_bag_flags(a)
    a.shadowing_db = parse_number("--shadowing-db", a.shadowing_db, low=0.0)
    a.shadowing_corr = parse_number("--shadowing-corr", a.shadowing_corr, low=0.0, strict=True)
    a.level_drop_db = parse_number("--level-drop-db", a.level_drop_db, low=0.0, strict=True,
                                   allow_inf=True)
    a.workers = parse_int("--workers", a.workers, minimum=1)
    if a.estimator not in ESTIMATORS:
        raise InputError("--estimator", "", "paper or robust", describe(a.estimator))
    if a.follow and (len(a.logs) != 1 or a.fuse or a.plot is not None):
        raise InputError("--follow", "", "exactly one LOG, without --fuse or --plot",
                         f"{len(a.logs)} logs" + (", --fuse" if a.fuse else "")
                         + (", --plot" if a.plot is not None else ""))
    if a.plot is not None:
        if len(a.logs) != 1 and not a.fuse:
            raise InputError("--plot", "", "exactly one LOG with --plot, or --fuse",
                             f"{len(a.logs)} logs")
        out = Path(a.plot)
        if out.is_dir():
            raise InputError("--plot", "", "a PNG file path", f"a folder at {out}")
        if not (out.parent if str(out.parent) else Path(".")).is_dir():
            raise InputError("--plot", "", "a file in an existing folder",
                             f"no folder {out.parent}")
    return a


def _add_bag_flags(p: argparse.ArgumentParser) -> None:
    """The flags that say what a bag's topics hold, and those of --follow."""
    g = p.add_argument_group("ROS 2 bags (docs/contracts.md, RSS log (ROS 2 bag))")
    g.add_argument("--pose-topic", default="/{robot}/odom", metavar="PATTERN",
                   help="pose topic pattern: Odometry, PoseStamped, PoseWithCovarianceStamped, "
                        "or /tf (default /{robot}/odom)")
    g.add_argument("--rss-topic", action="append", default=None,
                   metavar="PATTERN:ANTENNA:OFFSET_RAD",
                   help="a reading topic, its antenna id and boresight offset (radians, or "
                        "ROBOT=RAD,... per robot); once per antenna (default "
                        "/{robot}/rss:omni:0)")
    g.add_argument("--rss-field", default=None, metavar="PATH",
                   help="the reading's field in the reading messages (a.b[0]); default: "
                        "the data of a std_msgs number")
    g.add_argument("--robot", default=None, metavar="NAME",
                   help="the robot's name when no pattern holds {robot} (default: the "
                        "bag's file name)")
    g.add_argument("--pose-frame", default="map", help="tf: the map frame (default map)")
    g.add_argument("--base-frame", default="base_link",
                   help="tf: the robot's frame, may hold {robot} (default base_link)")
    g.add_argument("--sensitivity", default="-inf", metavar="DBM",
                   help="a bag reading below it is missing (default -inf: only NaN is)")
    g.add_argument("--typestore", default="humble",
                   help="message definitions for a bag that has none: humble (default) "
                        "or jazzy")
    f = p.add_argument_group("live mode")
    f.add_argument("--follow", action="store_true",
                   help="re-estimate as the log grows (one LOG); the last line is final")
    f.add_argument("--every", default="10", metavar="S",
                   help="log time between updates, seconds (default 10; 0: every growth)")
    f.add_argument("--idle", default="10", metavar="S",
                   help="a followed CSV is done after S seconds without growth (default "
                        "10; inf: until Ctrl-C)")


def _check_bag_flags(a: argparse.Namespace) -> None:
    """The bag and follow flags parsed into ``a.bag`` (a BagOptions), ``a.every``, ``a.idle``."""
    TopicPattern(a.pose_topic, source="--pose-topic")
    rss = tuple(parse_rss_topic(t) for t in (a.rss_topic or ["/{robot}/rss:omni:0"]))
    sensitivity = parse_number("--sensitivity", a.sensitivity, allow_inf=True)
    if a.typestore not in TYPESTORES:
        raise InputError("--typestore", "", "humble or jazzy", describe(a.typestore))
    a.bag = BagOptions(pose_topic=a.pose_topic, rss_topics=rss, rss_field=a.rss_field,
                       robot=a.robot, pose_frame=a.pose_frame, base_frame=a.base_frame,
                       sensitivity_dbm=sensitivity, typestore=a.typestore)
    a.every = parse_number("--every", a.every, low=0.0)
    a.idle = parse_number("--idle", a.idle, low=0.0, allow_inf=True)


def _fmt(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def summary_line(name: str, located: Located, estimator: str) -> str:
    """One readable line for one result: the estimate, its ellipse, the credible region's
    area, the posterior point and, without success, the reason.

    Examples
    --------
    >>> from localize import Estimate, Located
    >>> e = Estimate(False, None, None, 1, reason="1 line(s) used; at least 2 needed",
    ...              region_area_m2=12.34, posterior={"x": 1.0, "y": 2.0, "radius95_m": 1.25})
    >>> line = summary_line("a.csv", Located(e, [], []), "robust")
    >>> line.split("  ")[6:8]
    ['region=12.34 m2', 'posterior=(1.000, 2.000) r95=1.250 m']
    >>> line.endswith("reason: 1 line(s) used; at least 2 needed")
    True
    """
    e = located.estimate
    head = f"{name}: {'success' if e.success else 'no success'} ({estimator})"
    parts = [head, f"x={_fmt(e.x)} m", f"y={_fmt(e.y)} m", f"lines used={e.lines_used}"]
    if e.ellipse95 is not None:
        el = e.ellipse95
        parts.append(f"95% ellipse a={el['a_m']:.3f} m b={el['b_m']:.3f} m "
                     f"angle={el['angle_deg']:.1f} deg")
    else:
        parts.append("95% ellipse -")
    parts.append(f"CEP50={_fmt(e.cep50_m)} m")
    area = e.region_area_m2
    # Two decimals, or two significant digits for a region below 0.1 m² (a tight fix).
    parts.append("region=-" if area is None
                 else f"region={area:.2f} m2" if area >= 0.1 else f"region={area:.2g} m2")
    if e.posterior is None:
        parts.append("posterior=-")
    else:
        p = e.posterior
        parts.append(f"posterior=({p['x']:.3f}, {p['y']:.3f}) r95={p['radius95_m']:.3f} m")
    if not e.success:
        parts.append(f"reason: {e.reason}")
    return "  ".join(parts)


def _json_line(names: str | list[str], located: Located, estimator: str) -> str:
    """One estimate object; ``log`` is the path, or with ``--fuse`` the list of paths."""
    obj: dict[str, Any] = located.estimate.to_json_dict("")
    obj["log"] = names if isinstance(names, str) else [str(n) for n in names]
    obj["estimator"] = estimator
    return json.dumps(obj, allow_nan=False)


def _read_readings(path: str, bag: BagOptions) -> RssLog:
    """A log to localize (a CSV, or a bag read with ``bag``): valid, and holding at least
    one reading row; a bag's notes go to stderr.

    A header alone is bad input for the command (nothing to localize from), although
    :func:`~localize.read_log` reads it as a valid, empty log."""
    if is_bag(path):
        read = read_bag(path, bag)
        for note in read.notes:
            print(f"{PROG}: note: {note}", file=sys.stderr)
        if len(read.log) == 0:
            raise InputError(path, "", "at least one reading in the bag's reading topics",
                             "no readings")
        return read.log
    log = read_log(path)
    if len(log) == 0:
        raise InputError(path, "", "at least one reading row after the header",
                         "no readings (a header only)")
    return log


def _main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``localize-emitter``."""
    a = parse_args(argv)
    plan = load_plan(a.plan) if a.plan is not None else None
    world = load_map(a.map) if a.map is not None else (plan.world if plan is not None else None)
    options: dict[str, Any] = dict(
        world=world, plan=plan, estimator=a.estimator, shadowing_db=a.shadowing_db,
        shadowing_corr_m=a.shadowing_corr, level_drop_db=a.level_drop_db,
        region=not a.no_region)

    if a.follow:
        solver = RobustSolver() if a.estimator == "robust" else None
        return _follow(a, lambda data: localize(data, solver=solver, **options))
    # Validate every log before any output: a bad one means nothing written.
    logs = [_read_readings(path, a.bag) for path in a.logs]
    # One job per result: each log alone, or (--fuse) all logs as one emitter.
    names: list[str | list[str]] = [list(a.logs)] if a.fuse else list(a.logs)
    items: list[RssLog | list[RssLog]] = [logs] if a.fuse else list(logs)
    out = sys.stdout
    last: Located | None = None
    for name, last in zip(names, localize_batch(items, workers=a.workers, **options)):
        label = name if isinstance(name, str) else " + ".join(name)
        out.write((_json_line(name, last, a.estimator) if a.json
                   else summary_line(label, last, a.estimator)) + "\n")
    out.flush()
    if a.plot is not None and last is not None:
        from .figure import draw_located  # noqa: PLC0415 - matplotlib only when plotting

        draw_located(a.plot, last, logs if a.fuse else logs[0], world=world, plan=plan,
                     title=" + ".join(a.logs))
    return 0


def _update_line(name: str, u: Update, estimator: str, as_json: bool) -> str:
    """One update of --follow: the estimate line (or object) with where the log stood."""
    located = cast(Located, u.result)  # the estimate function is localize
    if as_json:
        obj = json.loads(_json_line(name, located, estimator))
        obj["follow"] = {"update": u.index, "final": u.final,
                         "log_time_s": round(u.log_time_s, 6), "readings": u.readings}
        return json.dumps(obj, allow_nan=False)
    head = f"[{'final' if u.final else 'update'} {u.index} t={u.log_time_s:.1f} s " \
           f"readings={u.readings}] "
    return head + summary_line(name, located, estimator)


def _follow(a: argparse.Namespace, run: Any) -> int:
    """--follow: print each update as it comes; on Ctrl-C, the last one again as final."""
    path = a.logs[0]
    if is_bag(path):
        snapshots = replay(_read_readings(path, a.bag))
    else:
        read_log(path)  # a missing or bad file is bad input before any output
        snapshots = watch_csv(path, idle_s=a.idle)
    last: Update | None = None
    try:
        for last in follow(snapshots, run, every_s=a.every):
            print(_update_line(path, last, a.estimator, a.json), flush=True)
    except KeyboardInterrupt:
        if last is not None and not last.final:
            final = Update(last.index + 1, True, last.log_time_s, last.readings, last.result)
            print(_update_line(path, final, a.estimator, a.json), flush=True)
        raise
    if last is None:
        raise InputError(path, "", "at least one reading row after the header",
                         "no readings (a header only)")
    return 0


main = cli_errors(PROG, flags=FLAGS)(_main)

if __name__ == "__main__":
    sys.exit(main())
