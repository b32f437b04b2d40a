"""Write the hand-placed partial-coverage plans of ``benchmarks/plans/partial_*.yaml``.

Four robots (tri, tri, sq, hex) on the paper map, placed by hand (no search) so that the
swarm's noise-free triangulated area T covers about 40 % of the free map (τ in 0.35–0.45)
and whole parts of the map lie far from every route.  The placements are the constants
below; the script computes their metrics with :func:`objectives.metrics`, checks that
every route stays inside the map with the default clearance (η = 0) and τ is in range, and
writes each plan with the planner's own writer (:func:`planner.plan.write_plan`, what
``plan-routes`` uses), so :func:`geometry.planfile.load_plan` reads them.

    python benchmarks/make_partial_plans.py [--out benchmarks/plans] [--check]

``--check`` writes nothing: it compares the committed files with what would be written
(exit 1 on a difference).  Prints one line per plan: name, τ, α, η.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from geometry import Patrol, Sensing, load_map  # noqa: E402
from geometry.maps import PAPER_MAP  # noqa: E402
from objectives import metrics  # noqa: E402
from planner import DEFAULT_WEIGHTS  # noqa: E402
from planner.plan import Plan, dump_plan, write_plan  # noqa: E402

#: τ must fall in this range for a placement to be written.
TAU_RANGE = (0.35, 0.45)

#: name -> (antenna, where, [(shape, cx, cy, rotation_deg, edge_length_m), ...]).
#: Rotation 0 puts vertex 0 of a triangle straight below its centroid (apex down), of a
#: square at its top-left corner and of a hexagon to the east; 180° turns a triangle apex up
#: and 30° stands a hexagon on a flat side.
PLACEMENTS: dict[str, tuple[str, str, list[tuple[str, float, float, float, float]]]] = {
    "partial_omni_a": ("omni", "east: the west wing (x < 3) and the north band are far "
                               "from every route", [
        ("tri", 25.0, -6.8, 0.0, 7.5),      # the south-east bay
        ("tri", 30.0, 3.0, 180.0, 7.5),     # the east side
        ("sq", 13.0, 3.0, 0.0, 9.0),        # the middle
        ("hex", 25.0, 17.5, 30.0, 4.0),     # the north tower
    ]),
    "partial_omni_b": ("omni", "west: the south-east bay, the east side and the north tower "
                               "are far from every route", [
        ("sq", -3.0, 2.0, 0.0, 8.0),        # the west wing
        ("tri", 9.0, 1.0, 0.0, 7.5),        # the middle, south
        ("hex", 12.0, 9.0, 30.0, 4.0),      # the middle, north
        ("tri", 20.0, 5.0, 180.0, 7.5),     # the middle, east
    ]),
    "partial_directional_a": ("directional", "north tower: all four robots in the tower; "
                                             "the west wing and the south are uncovered", [
        ("tri", 23.0, 19.3, 180.0, 3.0),
        ("tri", 27.0, 16.5, 0.0, 3.0),
        ("sq", 27.0, 20.0, 0.0, 2.5),
        ("hex", 23.2, 16.5, 30.0, 1.6),
    ]),
    "partial_directional_b": ("directional", "west wing: all four robots against the west "
                                             "wall; the east half is uncovered", [
        ("tri", -7.0, 5.0, 180.0, 3.0),
        ("tri", -7.0, 0.5, 0.0, 3.0),
        ("sq", -3.5, 5.0, 0.0, 2.5),
        ("hex", -3.5, 0.5, 30.0, 1.6),
    ]),
}


def build(name: str) -> Plan:
    """The plan of one placement of :data:`PLACEMENTS`, with its exact metrics."""
    antenna, where, spec = PLACEMENTS[name]
    world = load_map(PAPER_MAP)
    sensing = Sensing.default(antenna)  # type: ignore[arg-type]
    patrols = [Patrol(shape, (cx, cy), math.radians(rot), edge)
               for shape, cx, cy, rot, edge in spec]
    m = metrics(patrols, world, sensing, DEFAULT_WEIGHTS)
    if m.eta != 0.0:
        raise SystemExit(f"{name}: a route leaves the map with the default clearance "
                         f"(eta = {m.eta:.3f})")
    if not TAU_RANGE[0] <= m.tau <= TAU_RANGE[1]:
        raise SystemExit(f"{name}: tau = {m.tau:.3f} outside {TAU_RANGE}")
    search = {"method": "hand-placed", "script": "benchmarks/make_partial_plans.py",
              "placement": where}
    return Plan.from_patrols(world, sensing, DEFAULT_WEIGHTS, m, patrols, seed=None,
                             search=search)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "plans"))
    ap.add_argument("--check", action="store_true",
                    help="compare the files in --out with what would be written")
    args = ap.parse_args()
    out = Path(args.out)
    differ = []
    for name in PLACEMENTS:
        plan = build(name)
        path = out / f"{name}.yaml"
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != dump_plan(plan):
                differ.append(str(path))
        else:
            write_plan(plan, path)
        m = plan.metrics
        print(f"{name}: tau={m.tau:.3f} alpha={m.alpha:.3f} eta={m.eta:g}")
    if differ:
        print("differ: " + ", ".join(differ), file=sys.stderr)
        raise SystemExit(1)


if __name__ == "__main__":
    main()
