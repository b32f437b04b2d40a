"""What an exact fast evaluator for directional sensing has to reproduce (issue 15).

Three measurements on directional candidates of tri, tri, sq, hex on the paper map (six
uniform in the box bounds, six with small patrols inside M, as ``tests/_fast_cases.py``
draws them), each against the GEOS reference of ``objectives.metrics``:

``discs``
    The reference polygonises the inscribed-angle discs of turn-turn pairs as 256-gons
    (``geometry.observations.independence._DISC_QUAD_SEGS = 64``).  The largest change of
    α, β, τ and f when they are 1024-gons instead: how far exact circles would be from the
    reference.
``hard``
    The reference keeps a turn-turn region whole, or drops it, when it lies wholly inside
    or outside the exact discs, and intersects it with the polygonised discs otherwise.
    The largest change when every turn-turn pair that needs the angle test takes the
    polygonised discs: whether a fast evaluator may skip the exact-disc classification.
``counts``
    Per candidate: the merged sources (fixed lines, turns), the overlapping pairs by kind,
    the turn-turn pairs that need the angle test, the vertices of the polygonised discs on
    the boundaries of their regions, and the chords of the turn sectors.

``time``
    CPU seconds per candidate (the first six) of the GEOS reference's metrics and of
    ``objectives.fast.directional_areas``, with the latter's split: GEOS noding of the
    curves, and the point tests; and the curves and pieces.

``agree``
    The largest difference, as a share of the map's area, between
    ``objectives.fast.directional_areas`` and the reference (|T ∩ M|, |∪E ∩ M|, |∪E|,
    |E_r|) on the shared directional geometries (``tests/geometries.py``) and the first
    three uniform and three feasible candidates.

``tt``
    How much turn-turn pairs add: per candidate, the area of T (and of ∪E_r) that only
    turn-turn pair regions hold, |T \\ T0| with T0 the union of the fixed-fixed and
    turn-fixed pair regions, as a share of |T|; and the share of the turn-turn regions'
    own area that T0 already covers.  If it is small, a fast evaluator need bring in the
    256-gon chords only where T0 leaves a gap.

    python benchmarks/probe_directional.py [discs|hard|counts|time|agree|tt ...]
"""

from __future__ import annotations

import importlib
import sys
import time
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from _fast_cases import feasible_candidates, objective_for, random_candidates  # noqa: E402

from geometry import Sensing  # noqa: E402
from geometry.observations import observations  # noqa: E402

# The modules are patched by attribute (importlib: the package re-exports their names).
independence = importlib.import_module("geometry.observations.independence")
regions = importlib.import_module("geometry.observations.regions")
KEYS = ("alpha", "beta", "tau", "f")


def _candidates() -> tuple[object, np.ndarray]:
    obj = objective_for(sensing=Sensing.default("directional"))
    x = np.concatenate([random_candidates(obj, 6, seed=1), feasible_candidates(obj, 6, seed=2)],
                       axis=1)
    return obj, x


def _metrics(obj: object, x: np.ndarray) -> np.ndarray:
    return np.array([[obj.metrics(x[:, k]).as_dict()[key] for key in KEYS]
                     for k in range(x.shape[1])])


def _always_hard(region: np.ndarray, v1: np.ndarray, v2: np.ndarray,
                 theta: float) -> np.ndarray:
    """The reference's angle test with every non-empty region intersected with the discs."""
    c1, c2, radius = independence._chord_circles(v1, v2, theta)
    region = region.copy()
    hard = ~shapely.is_empty(region)
    if not hard.any():
        return region
    x0, y0, x1, y1 = shapely.bounds(region[hard]).T
    discs = []
    for c in (c1, c2):
        disc = shapely.buffer(shapely.points(c[hard]), radius[hard],
                              quad_segs=independence._DISC_QUAD_SEGS)
        discs.append(independence.areal(np.asarray(
            [shapely.clip_by_rect(g, *b) for g, b in zip(disc, zip(x0, y0, x1, y1))],
            dtype=object)))
    ring = independence.areal(np.asarray(shapely.symmetric_difference(
        discs[0], discs[1], grid_size=independence.GRID), dtype=object))
    region[hard] = independence.intersection(region[hard], ring)
    return region


def _report(label: str, a: np.ndarray, b: np.ndarray) -> None:
    d = np.abs(a - b).max(axis=0)
    print(f"| {label} | " + " | ".join(f"{v:.2e}" for v in d) + " |")


def discs() -> None:
    obj, x = _candidates()
    base = _metrics(obj, x)
    independence._DISC_QUAD_SEGS = 256
    try:
        fine = _metrics(obj, x)
    finally:
        independence._DISC_QUAD_SEGS = 64
    print("| change (12 candidates, largest) | " + " | ".join(KEYS) + " |")
    print("|---|" + "---|" * len(KEYS))
    _report("256-gon discs -> 1024-gon discs", base, fine)


def hard() -> None:
    obj, x = _candidates()
    base = _metrics(obj, x)
    original = independence._apply_angle_test
    independence._apply_angle_test = _always_hard
    try:
        forced = _metrics(obj, x)
    finally:
        independence._apply_angle_test = original
    print("| change (12 candidates, largest) | " + " | ".join(KEYS) + " |")
    print("|---|" + "---|" * len(KEYS))
    _report("every cut turn-turn pair by the polygonised discs", base, forced)


def counts() -> None:
    obj, x = _candidates()
    sensing = obj.sensing
    theta = sensing.theta_min
    print("| candidate | fixed / turn sources | pairs ff / tf / tt | tt cut | disc vertices on "
          "tt regions | sector chords |")
    print("|---|---|---|---|---|---|")
    for k in range(x.shape[1]):
        obs = observations(obj.decode(x[:, k]), sensing)
        src = regions._sources(obs)
        tree = shapely.STRtree(src.polygons)
        i, j = tree.query(src.polygons, predicate="intersects")
        keep = i < j
        i, j = i[keep], j[keep]
        ti, tj = src.is_turn[i], src.is_turn[j]
        tt = ti & tj & (np.hypot(*(src.apex[i] - src.apex[j]).T) > 1e-9)
        si = src.sweeps[i[tt]][:, :, None, :]
        sj = src.sweeps[j[tt]][:, None, :, :]
        gap = independence._interval_distance(si[..., 0] - sj[..., 0] - sj[..., 1],
                                              si[..., 1] + sj[..., 1], 0.0)
        gap = np.where(np.isnan(si[..., 1] + sj[..., 1]), np.inf, gap)
        cut = gap.reshape(int(tt.sum()), -1).min(axis=1) < theta - independence.ANGLE_TIE_RAD
        a, b = i[tt][cut], j[tt][cut]
        region = independence.intersection(src.polygons[a], src.polygons[b])
        done = _always_hard(region, src.apex[a], src.apex[b], theta)
        c1, c2, radius = independence._chord_circles(src.apex[a], src.apex[b], theta)
        on = 0
        for g, p1, p2, r in zip(done, c1, c2, radius):
            xy = shapely.get_coordinates(g)
            d = np.minimum(np.abs(np.hypot(*(xy - p1).T) - r), np.abs(np.hypot(*(xy - p2).T) - r))
            on += int(np.sum(d < 1e-4 * r))
        chords = int(sum(len(shapely.get_coordinates(p)) - 2 for p in obs.polygons[obs.is_turn]))
        print(f"| {k} | {int((~src.is_turn).sum())} / {int(src.is_turn.sum())} | "
              f"{int((~ti & ~tj).sum())} / {int((ti ^ tj).sum())} / {int(tt.sum())} | "
              f"{int(cut.sum())} | {on} | {chords} |", flush=True)


def timing() -> None:
    obj, x = _candidates()
    x = np.concatenate([x[:, :3], x[:, 6:9]], axis=1)
    da = importlib.import_module("objectives.fast.directional_areas")
    original = shapely.union_all
    spent = {"noding": 0.0}

    def timed_union(*args: object, **kwargs: object) -> object:
        t0 = time.process_time()
        out = original(*args, **kwargs)
        spent["noding"] += time.process_time() - t0
        return out

    print("| candidate | reference s | Green s | of which noding s | curves | pieces |")
    print("|---|---|---|---|---|---|")
    for k in range(x.shape[1]):
        patrols = obj.decode(x[:, k])
        t0 = time.process_time()
        obj.metrics(x[:, k])
        t_ref = time.process_time() - t0
        spent["noding"] = 0.0
        da.shapely.union_all = timed_union
        try:
            t0 = time.process_time()
            da.directional_areas(patrols, obj.sensing, obj.world.free)
            t_green = time.process_time() - t0
        finally:
            da.shapely.union_all = original
        pts = da.DirectionalPoints(patrols, obj.sensing)
        curves = (da._observation_curves(pts) + da._wedge_curves(pts, 1.05 * obj.sensing.range_m)
                  + da._disc_curves(pts))
        seg = np.concatenate(curves)
        noded = original(shapely.linestrings(seg), grid_size=independence.GRID)
        pieces = len(shapely.get_coordinates(noded)) - len(shapely.get_parts(noded))
        print(f"| {k} | {t_ref:.3f} | {t_green:.2f} | {spent['noding']:.2f} | {len(seg)} | "
              f"{pieces} |", flush=True)


def agree() -> None:
    from geometries import SWARMS  # noqa: PLC0415 - the tests' shared geometries, here only

    da = importlib.import_module("objectives.fast.directional_areas")
    obj, x = _candidates()
    free, area = obj.world.free, obj.world.area
    cases = [(name, patrols) for name, (patrols, s) in SWARMS.items()
             if s.antenna == "directional"]
    cases += [(f"candidate {k}", obj.decode(x[:, k])) for k in (0, 1, 2, 6, 7, 8)]
    print("| swarm | T ∩ M | ∪E ∩ M | ∪E | E_r (largest) |")
    print("|---|---|---|---|---|")
    for name, patrols in cases:
        cov = regions.coverage(patrols, obj.sensing)
        union = shapely.union_all(list(cov.explicit))
        ref = [shapely.intersection(cov.joint, free).area,
               shapely.intersection(union, free).area, union.area,
               np.array([g.area for g in cov.explicit])]
        got = da.directional_areas(patrols, obj.sensing, free)
        err = [np.max(np.abs(np.asarray(got[k]) - r)) / area
               for k, r in zip(("T_M", "U_M", "U", "E"), ref)]
        print(f"| {name} | " + " | ".join(f"{e:.1e}" for e in err) + " |", flush=True)


def turn_turn_share() -> None:
    obj, x = _candidates()
    sensing = obj.sensing
    print("| candidate | |T \\ T0| / |T| | |∪E \\ ∪E0| / |∪E| | |TT ∩ T0| / |TT| |")
    print("|---|---|---|---|")
    for k in range(x.shape[1]):
        obs = observations(obj.decode(x[:, k]), sensing)
        src = regions._sources(obs)
        tree = shapely.STRtree(src.polygons)
        i, j = tree.query(src.polygons, predicate="intersects")
        keep = i < j
        i, j = i[keep], j[keep]
        reg = independence.source_pair_regions(src.polygons, src.is_turn, src.direction,
                                               src.apex, src.sweeps, i, j, sensing.theta_min,
                                               sensing.range_m)
        tt = src.is_turn[i] & src.is_turn[j]
        same = src.robot[i] == src.robot[j]
        union = regions.union
        t_all, t0, t_tt = union(reg), union(reg[~tt]), union(reg[tt])
        e_all, e0 = union(reg[same]), union(reg[same & ~tt])
        share = (t_all.area - t0.area) / t_all.area
        e_share = (e_all.area - e0.area) / e_all.area if e_all.area else 0.0
        covered = shapely.intersection(t_tt, t0, grid_size=independence.GRID).area / t_tt.area
        print(f"| {k} | {share:.2e} | {e_share:.2e} | {covered:.4f} |", flush=True)


def main() -> None:
    todo = sys.argv[1:] or ["discs", "hard", "counts", "time", "agree", "tt"]
    for name in todo:
        {"discs": discs, "hard": hard, "counts": counts, "time": timing,
         "agree": agree, "tt": turn_turn_share}[name]()
        print()


if __name__ == "__main__":
    main()
