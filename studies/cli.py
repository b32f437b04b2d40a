"""``run-study``: the validation studies' command line.

Subcommands:

- ``simulate``: drive every robot of a ``plan.yaml`` around its patrol and write the RSS log
  (the contract CSV) one emitter would give, with optional shadowing, dropouts, pose noise
  and several laps (:mod:`studies.simulate`).

- ``paper``: the paper reproduction of ../shared/PROTOCOL.md (issue 5).
- ``sweep``: studies of the objective's weights w1–w4 (issue 6).

Every argument is checked before any work starts;
bad input ends as one stderr line naming the argument or file and what was expected, exit
status 2, nothing written.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from geometry.errors import InputError, cli_errors, describe
from geometry.planfile import load_plan

from .simulate import Emitter, SimOptions, simulate_log, write_log

__all__ = ["main", "build_parser"]

PROG = "run-study"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        # argparse prints usage plus the error; the contract is one line.
        raise InputError("arguments", "", f"valid arguments for {self.prog} (see --help)",
                         " ".join(message.split()))


def _number(name: str, text: str, *, low: float | None = None, strict: bool = False,
            high: float | None = None) -> float:
    words = "a finite number"
    if low is not None:
        words += f" {'>' if strict else '>='} {low:g}"
    if high is not None:
        words += f" and < {high:g}"
    try:
        v = float(text)
    except ValueError:
        raise InputError(name, "", words, describe(text)) from None
    bad = not math.isfinite(v)
    if not bad and low is not None:
        bad = v <= low if strict else v < low
    if not bad and high is not None:
        bad = v >= high
    if bad:
        raise InputError(name, "", words, describe(text))
    return v


def _integer(name: str, text: str, *, minimum: int) -> int:
    try:
        v = int(text.strip(), 10)
    except (AttributeError, ValueError):
        raise InputError(name, "", f"an integer >= {minimum}", describe(text)) from None
    if v < minimum:
        raise InputError(name, "", f"an integer >= {minimum}", describe(text))
    return v


def _emitter_xy(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise InputError("--emitter", "", "two numbers X,Y (metres, map frame)", describe(text))
    out = []
    for axis, p in zip("XY", parts):
        try:
            v = float(p)
        except ValueError:
            raise InputError("--emitter", axis, "a number", describe(p.strip())) from None
        if not math.isfinite(v):
            raise InputError("--emitter", axis, "a finite number", describe(p.strip()))
        out.append(v)
    return out[0], out[1]


def _add_simulate(sub: Any) -> None:
    p = sub.add_parser("simulate", help="write the RSS log of one emitter for a plan",
                       description="Drive every robot of a plan once (or --laps times) around "
                       "its patrol and write the RSS log CSV (robot,t,x,y,yaw,antenna,offset,"
                       "rss_dbm).")
    p.add_argument("--plan", required=True, help="plan.yaml written by plan-routes")
    p.add_argument("--emitter", required=True,
                   help="emitter position X,Y in metres, map frame")
    p.add_argument("--pt", default="25", help="emitter power, dBm (default 25)")
    p.add_argument("--freq", default="1.4e9", help="emitter frequency, Hz (default 1.4e9)")
    p.add_argument("--sigma", default="0.5", help="receiver noise std, dB (default 0.5)")
    p.add_argument("--sensitivity", default="-30",
                   help="receiver sensitivity, dBm (default -30)")
    p.add_argument("--shadowing", default="0",
                   help="correlated log-normal shadowing std, dB (default 0: off)")
    p.add_argument("--shadowing-corr", default="5",
                   help="shadowing correlation length, m (default 5)")
    p.add_argument("--dropout", default="0",
                   help="fraction of the time the emitter is silent, in [0, 1) (default 0)")
    p.add_argument("--pose-noise", default="0", help="logged x, y noise std, m (default 0)")
    p.add_argument("--heading-noise", default="0", help="logged yaw noise std, rad (default 0)")
    p.add_argument("--laps", default="1", help="loops of each patrol (default 1)")
    p.add_argument("--seed", default="0", help="random seed, integer >= 0 (default 0)")
    p.add_argument("--out", required=True, help="the log CSV to write")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(run=_run_simulate)


def build_parser() -> argparse.ArgumentParser:
    """The ``run-study`` parser (its ``error`` raises InputError)."""
    p = _Parser(prog=PROG, description="Validation studies of patrol plans: RF simulation "
                "of RSS logs (and, later, Monte Carlo paper reproduction and weight sweeps).")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True,
                           parser_class=_Parser)
    _add_simulate(sub)
    _add_paper(sub)
    _add_sweep(sub)
    return p


def _run_simulate(a: argparse.Namespace) -> int:
    ex, ey = _emitter_xy(a.emitter)
    pt = _number("--pt", a.pt)
    freq = _number("--freq", a.freq, low=0.0, strict=True)
    options = SimOptions(
        noise_sigma_db=_number("--sigma", a.sigma, low=0.0),
        sensitivity_dbm=_number("--sensitivity", a.sensitivity),
        shadowing_db=_number("--shadowing", a.shadowing, low=0.0),
        shadowing_corr_m=_number("--shadowing-corr", a.shadowing_corr, low=0.0, strict=True),
        dropout=_number("--dropout", a.dropout, low=0.0, high=1.0),
        pose_noise_m=_number("--pose-noise", a.pose_noise, low=0.0),
        heading_noise_rad=_number("--heading-noise", a.heading_noise, low=0.0),
        laps=_integer("--laps", a.laps, minimum=1),
    )
    seed = _integer("--seed", a.seed, minimum=0)
    out = Path(a.out)
    if out.is_dir():
        raise InputError("--out", "", "a CSV file path", f"a folder at {out}")
    plan = load_plan(a.plan)
    emitter = Emitter(ex, ey, pt_dbm=pt, freq_hz=freq)
    rows = simulate_log(plan, emitter, options, rng=seed)
    write_log(rows, out)
    if not a.quiet:
        rss = rows["rss_dbm"]
        heard = int((rss == rss).sum())
        print(f"wrote {len(rss)} readings ({heard} received) of {len(plan.robot_ids)} robots, "
              f"{options.laps} lap(s), to {out}")
    return 0


# --- paper (issue 5) -------------------------------------------------------------------

def _add_paper(sub: Any) -> None:
    """Register ``run-study paper`` (not yet built: no parser is added)."""


# --- sweep (issue 6) -------------------------------------------------------------------

def _add_sweep(sub: Any) -> None:
    """Register ``run-study sweep`` (not yet built: no parser is added)."""


# --- shared ----------------------------------------------------------------------------

_PAIR = re.compile(r"^-[0-9.][0-9.eE+-]*,\s*[-+]?[0-9.][0-9.eE+-]*$")


def _join_negative_pairs(argv: Sequence[str]) -> list[str]:
    """``--emitter -3,4`` as ``--emitter=-3,4``: argparse takes ``-3,4`` for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] == "--emitter" and i + 1 < len(argv) and _PAIR.match(argv[i + 1]):
            out.append(f"--emitter={argv[i + 1]}")
            i += 2
            continue
        out.append(argv[i])
        i += 1
    return out


def _main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(_join_negative_pairs(argv))
    run: Callable[[argparse.Namespace], int] = args.run
    return run(args)


# cli_errors prefixes each message with the function's module name; make it the command.
_main.__module__ = PROG
main = cli_errors(_main)
main.__doc__ = "Entry point of ``run-study``."


if __name__ == "__main__":
    sys.exit(main())
