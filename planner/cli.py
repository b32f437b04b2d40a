"""``plan-routes``: design a swarm's patrols on a map and write the files robots load.

A thin layer: it parses and checks every argument before any work starts, calls
:mod:`planner.design`, prints a table, and writes the outputs.  Bad input ends as one
stderr line naming the argument and what was expected, exit status 2, nothing written.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from geometry import Sensing, load_map
from geometry.commandline import cli_errors
from geometry.errors import InputError, describe
from geometry.maps import PAPER_MAP
from geometry.sensing import parse_shapes

from .design import DEFAULT_WEIGHTS, DesignOptions, check_fits, design
from .exports import export_plan
from .figure import draw_plan
from .plan import rotation_deg, write_plan

__all__ = ["main", "parse_args"]

# α counts twice: a robot that triangulates alone does not depend on the others being
# heard; δ only breaks ties between layouts of similar coverage.


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        # argparse prints usage plus the error; the contract is one line.
        raise InputError("plan-routes", "arguments", "valid arguments (see --help)", message)


def _weights(text: str) -> tuple[float, float, float, float]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 4:
        raise InputError("--weights", "", "four numbers w1,w2,w3,w4", describe(text))
    out = []
    for k, p in enumerate(parts):
        try:
            v = float(p)
        except ValueError:
            raise InputError("--weights", f"w{k + 1}", "a number", describe(p)) from None
        if not math.isfinite(v) or v < 0 or v > 10:
            raise InputError("--weights", f"w{k + 1}", "a number in [0, 10]", describe(p))
        out.append(v)
    return (out[0], out[1], out[2], out[3])


def _number(name: str, text: str | None, *, low: float | None = None, strict: bool = True,
            high: float | None = None) -> float | None:
    if text is None:
        return None
    try:
        v = float(text)
    except ValueError:
        raise InputError(name, "", "a number", describe(text)) from None
    if not math.isfinite(v):
        raise InputError(name, "", "a finite number", describe(text))
    if low is not None and (v <= low if strict else v < low):
        raise InputError(name, "", f"a number {'>' if strict else '>='} {low:g}", describe(text))
    if high is not None and v > high:
        raise InputError(name, "", f"a number <= {high:g}", describe(text))
    return v


def _integer(name: str, text: str, *, minimum: int) -> int:
    try:
        v = int(text, 10)
    except (TypeError, ValueError):
        raise InputError(name, "", f"an integer >= {minimum}", describe(text)) from None
    if v < minimum:
        raise InputError(name, "", f"an integer >= {minimum}", describe(text))
    return v


def parse_args(argv: Sequence[str] | None = None) -> dict[str, Any]:
    """Parse and check the command line; raises InputError on any bad argument."""
    p = _Parser(prog="plan-routes", description="Design patrol routes for a robot swarm "
                "that localizes concealed radio emitters.")
    p.add_argument("--map", default=str(PAPER_MAP),
                   help="map file: native YAML, ROS map_server YAML or GeoJSON "
                        "(default: the paper's map)")
    p.add_argument("--shapes", default="tri,tri,sq,hex",
                   help="one patrol shape per robot: tri, sq or hex (default tri,tri,sq,hex)")
    p.add_argument("--antenna", default="omni", choices=("omni", "directional"))
    p.add_argument("--gain-dbi", default=None,
                   help="directional antenna peak gain (default 8 dBi; 0 for omni)")
    p.add_argument("--threshold-dbm", default="-30", help="detection threshold (default -30)")
    p.add_argument("--sensing-range", default=None,
                   help="sensing range S_R in metres (default: from Friis at 25 dBm, 1.4 GHz)")
    p.add_argument("--weights", default=",".join(f"{w:g}" for w in DEFAULT_WEIGHTS),
                   help="w1,w2,w3,w4 in [0, 10] (default 2,1,1,0.25)")
    p.add_argument("--clearance", default="0.5", help="robot clearance in metres (default 0.5)")
    p.add_argument("--seed", default="0", help="seed of the search (default 0)")
    p.add_argument("--maxiter", default=None,
                   help="most generations of differential evolution (default: by sensing)")
    p.add_argument("--popsize", default="64", help="candidates per generation (default 64)")
    p.add_argument("--workers", default="1", help="processes scoring each generation")
    p.add_argument("--refine", default="casadi", choices=("none", "casadi"),
                   help="local refinement after the global search (default casadi)")
    p.add_argument("--out", default="plan-out", help="output folder (default ./plan-out)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    a = p.parse_args(argv)

    shapes = parse_shapes(a.shapes)
    weights = _weights(a.weights)
    gain = _number("--gain-dbi", a.gain_dbi, low=0.0, strict=a.antenna == "directional")
    if a.antenna == "omni" and gain not in (None, 0.0):
        raise InputError("--gain-dbi", "", "0 (or nothing) with --antenna omni", describe(a.gain_dbi))
    threshold = _number("--threshold-dbm", a.threshold_dbm)
    range_m = _number("--sensing-range", a.sensing_range, low=0.0)
    clearance = _number("--clearance", a.clearance, low=0.0, strict=False)
    seed = _integer("--seed", a.seed, minimum=0)
    maxiter = None if a.maxiter is None else _integer("--maxiter", a.maxiter, minimum=1)
    popsize = _integer("--popsize", a.popsize, minimum=5)
    workers = _integer("--workers", a.workers, minimum=1)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")

    world = load_map(a.map)
    sensing = Sensing.default(a.antenna, gain_dbi=gain, threshold_dbm=float(threshold),
                              range_m=range_m)
    if range_m is None and not math.isfinite(sensing.range_m):
        raise InputError("--sensing-range", "", "a finite range", describe(sensing.range_m))
    check_fits(shapes, world, sensing, clearance, map_name=str(a.map))
    return {"world": world, "sensing": sensing, "shapes": shapes, "weights": weights,
            "clearance": clearance, "options": DesignOptions(seed=seed, maxiter=maxiter,
                                                             popsize=popsize, workers=workers,
                                                             refine=a.refine),
            "out": out, "quiet": a.quiet, "map_path": a.map}


def _table(plan: Any) -> str:
    m = plan.metrics
    area = plan.world.area
    lines = [f"{'robot':<8} {'shape':<5} {'centroid (m)':>17} {'rot(deg)':>8} {'edge(m)':>8} "
             f"{'E_r (m2)':>9} {'E_r in M':>8}"]
    from geometry.observations import coverage  # noqa: PLC0415 - only for the table
    cov = coverage([r.patrol for r in plan.robots], plan.sensing)
    for r, region in zip(plan.robots, cov.explicit):
        p = r.patrol
        share = region.intersection(plan.world.free).area / area
        lines.append(f"{r.id:<8} {p.shape:<5} ({p.centroid[0]:7.2f},{p.centroid[1]:7.2f}) "
                     f"{rotation_deg(p):8.2f} "
                     f"{p.edge_length:8.2f} {region.area:9.1f} {100 * share:7.1f}%")
    lines.append(f"swarm: f={m.f:.4f}  alpha={m.alpha:.3f}  beta={m.beta:.3f}  "
                 f"gamma={m.gamma:.3f}  delta={m.delta:.3f}  eta={m.eta:.3g}  tau={m.tau:.3f}")
    return "\n".join(lines)


@cli_errors("plan-routes")
def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``plan-routes``."""
    args = parse_args(argv)
    quiet = args["quiet"]
    bar = None
    if not quiet and sys.stderr.isatty():
        from tqdm import tqdm  # noqa: PLC0415 - only on a terminal
        bar = tqdm(total=None, unit="gen", desc="search", file=sys.stderr, leave=False)

    def progress(p: Any) -> None:
        if bar is not None:
            bar.total = p.maxiter
            bar.update(1)
            bar.set_postfix(best=f"{p.best_f:.4f}")

    try:
        result = design(args["world"], args["shapes"], args["sensing"], args["weights"],
                        clearance=args["clearance"], options=args["options"],
                        callback=progress)
    finally:
        if bar is not None:
            bar.close()
    plan = result.plan
    out: Path = args["out"]
    out.mkdir(parents=True, exist_ok=True)
    written = [write_plan(plan, out / "plan.yaml")]
    draw_plan(plan, out / "routes.png")
    written.append(out / "routes.png")
    report = export_plan(plan, out)
    written += list(report.files)
    if not quiet:
        print(_table(plan))
        print(result.summary())
        for note in report.notes:
            print(f"note: {note}")
        print(f"wrote {len(written)} files to {out}/")
    if plan.metrics.eta > 0:
        # Still written: the user may want to see it.  But a robot should not drive it.
        print(f"plan-routes: warning: some route comes closer than {args['clearance']:g} m to a "
              f"wall or obstacle, or leaves the map (eta = {plan.metrics.eta:.3f}); raise "
              f"--maxiter or --popsize, or loosen --clearance", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
