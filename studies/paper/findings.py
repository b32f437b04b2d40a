"""Which of the seed paper's findings hold, each judged from the study's numbers by a rule.

Every claim is judged on each (planner, estimator) variant.

Notes
-----
A comparison holds when the stated order is strict; "matches" allows
:data:`SUCCESS_TOLERANCE_PTS` points of success or :data:`ERROR_TOLERANCE_M` on the error
range; the periphery and corner findings need a one-sided Fisher exact test at
p < :data:`ALPHA` (outer half = the half of the emitters nearest the map's edge; corner =
within :data:`CORNER_RADIUS_M` of a convex corner of the outline); "tightest" is the
smallest interquartile range of the errors.  A claim the numbers cannot decide (no
success in a configuration, a fit that is not estimable) is judged None.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from geometry import Map

from .spec import PAPER_NUMBERS, VARIANTS, TrialRow
from .stats import LogitFit, Summary, select

__all__ = ["ALPHA", "CORNER_RADIUS_M", "ERROR_TOLERANCE_M", "SUCCESS_TOLERANCE_PTS",
           "Finding", "findings", "periphery_split"]

#: Significance level of every test in the report.
ALPHA = 0.05
#: A success rate "matches" the paper's within this many percentage points.
SUCCESS_TOLERANCE_PTS = 5.0
#: A range of mean errors "matches" when it lies in the paper's widened by this much.
ERROR_TOLERANCE_M = 0.25
#: Distance (m) from a convex map corner within which an emitter counts as in a corner.
CORNER_RADIUS_M = 4.0

# One judged claim: (claim, holds, evidence).
_Claim = tuple[str, "bool | None", str]


@dataclass(frozen=True)
class Finding:
    """One of the paper's claims judged on one variant: ``holds`` is None when the
    numbers cannot decide it (the evidence says why)."""

    claim: str
    variant: tuple[str, str]
    holds: bool | None
    evidence: str


def mean_or_none(values: Sequence[float | None]) -> float | None:
    """The mean of ``values``, or None when any is None (or there are none)."""
    vals = [v for v in values if v is not None]
    return statistics.fmean(vals) if len(vals) == len(values) and vals else None


def fmt(v: float | None, unit: str = "", nd: int = 2) -> str:
    """``v`` with ``nd`` decimals and ``unit``; an em dash for None or NaN."""
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{nd}f}{unit}"


def _convex_corners(world: Map) -> np.ndarray:
    ring = np.asarray(world.boundary.exterior.coords)[:-1, :2]
    prev, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
    cross = (ring[:, 0] - prev[:, 0]) * (nxt[:, 1] - ring[:, 1]) - \
        (ring[:, 1] - prev[:, 1]) * (nxt[:, 0] - ring[:, 0])
    # The exterior ring is counter-clockwise (geometry.Map): a left turn is a convex corner.
    return ring[cross > 0]


def periphery_split(world: Map, xs: Sequence[float], ys: Sequence[float]
                    ) -> tuple[np.ndarray, np.ndarray, float]:
    """Per point: in the outer half (distance to the map's edge at most the median of the
    points' distances), within :data:`CORNER_RADIUS_M` of a convex corner; and the median
    distance.

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> world = map_from_polygons([[0, 0], [20, 0], [20, 20], [0, 20]])
    >>> outer, corner, median = periphery_split(world, [1.0, 10.0], [1.0, 10.0])
    >>> outer.tolist(), corner.tolist(), median
    ([True, False], [True, False], 5.5)
    """
    pts = shapely.points(np.asarray(xs, float), np.asarray(ys, float))
    d = shapely.distance(world.free.boundary, pts)
    med = float(np.median(d)) if len(d) else math.nan
    corners = _convex_corners(world)
    near = np.zeros(len(d), dtype=bool)
    for cx, cy in corners:
        near |= np.hypot(np.asarray(xs) - cx, np.asarray(ys) - cy) <= CORNER_RADIUS_M
    return d <= med, near, med


def _failures_concentrated(fail: np.ndarray, where: np.ndarray
                           ) -> tuple[tuple[int, int, int, int], float, bool | None]:
    """Failures inside ``where`` against outside it: the four counts (failures and trials
    inside, failures and trials outside), the one-sided Fisher p-value, and the verdict
    "failures are more frequent inside, at p < ALPHA" (None when not testable)."""
    counts = (int(fail[where].sum()), int(where.sum()), int(fail[~where].sum()),
              int((~where).sum()))
    f_in, n_in, f_out, n_out = counts
    p = _fisher_greater(f_in, n_in, f_out, n_out)
    if math.isnan(p) or fail.sum() == 0:
        return counts, p, None
    return counts, p, bool(f_in / n_in > f_out / n_out and p < ALPHA)


def _fisher_greater(fail_a: int, n_a: int, fail_b: int, n_b: int) -> float:
    # scipy.stats takes about a second to import; only the periphery and corner
    # findings need it.
    from scipy.stats import fisher_exact  # noqa: PLC0415

    if n_a == 0 or n_b == 0:
        return math.nan
    return float(fisher_exact([[fail_a, n_a - fail_a], [fail_b, n_b - fail_b]],
                              alternative="greater")[1])


def _lowest(values: Mapping[str, float | None], target: str) -> bool | None:
    if any(v is None for v in values.values()):
        return None
    others = [v for k, v in values.items() if k != target]
    return bool(values[target] < min(others))


def _mode_claims(sums: Mapping[str, list[Summary]]) -> list[_Claim]:
    """Directional against omni, and each mode's numbers against the paper's."""
    succ = {m: mean_or_none([s.success_pct for s in sums[m]]) for m in sums}
    err = {m: mean_or_none([s.mean_error_m for s in sums[m]]) for m in sums}
    out: list[_Claim] = [
        ("Directional sensing succeeds more often than omni",
         None if succ["omni"] is None or succ["directional"] is None
         else succ["directional"] > succ["omni"],
         f"average success {fmt(succ['directional'], ' %', 1)} directional, "
         f"{fmt(succ['omni'], ' %', 1)} omni"),
        ("Directional sensing localizes more accurately than omni",
         None if err["omni"] is None or err["directional"] is None
         else err["directional"] < err["omni"],
         f"average mean error {fmt(err['directional'], ' m')} directional, "
         f"{fmt(err['omni'], ' m')} omni"),
    ]
    p_num = PAPER_NUMBERS
    for mode in ("omni", "directional"):
        paper = p_num["success_pct"][mode]
        ok = None if succ[mode] is None else abs(succ[mode] - paper) <= SUCCESS_TOLERANCE_PTS
        out.append((f"{mode.capitalize()} success matches the paper's {paper:g} % "
                    f"(±{SUCCESS_TOLERANCE_PTS:g} points)", ok,
                    f"ours {fmt(succ[mode], ' %', 2)}"))
        lo, hi = p_num["mean_error_range_m"][mode]
        claim = (f"{mode.capitalize()} mean errors match the paper's {lo:.2f}–{hi:.2f} m "
                 f"(±{ERROR_TOLERANCE_M:g} m)")
        means = [s.mean_error_m for s in sums[mode]]
        if any(m is None for m in means) or not means:
            out.append((claim, None, "a configuration has no success"))
        else:
            ok = (min(means) >= lo - ERROR_TOLERANCE_M
                  and max(means) <= hi + ERROR_TOLERANCE_M)
            out.append((claim, ok, f"ours {min(means):.2f}–{max(means):.2f} m"))
    return out


def _periphery_claims(rows: Sequence[TrialRow], planner: str, estimator: str,
                      world: Map) -> list[_Claim]:
    """Omni failures on the periphery and in corners: pooled omni trials of the variant."""
    omni = select(rows, sensing="omni", planner=planner, estimator=estimator)
    if not omni:
        return []
    outer, corner, med = periphery_split(world, [r.x for r in omni], [r.y for r in omni])
    fail = np.array([not r.success for r in omni])
    (fo, no_, fi, ni), p_outer, outer_holds = _failures_concentrated(fail, outer)
    (fc, nc, fr, nr), p_corner, corner_holds = _failures_concentrated(fail, corner)
    return [
        ("Omni failures sit on the map's periphery", outer_holds,
         f"failure rate {fo}/{no_} within {med:.1f} m of the edge (outer half) vs "
         f"{fi}/{ni} further in; one-sided Fisher p = {fmt(p_outer, '', 3)}"),
        ("Omni failures sit in the map's corners", corner_holds,
         f"failure rate {fc}/{nc} within {CORNER_RADIUS_M:g} m of a convex corner vs "
         f"{fr}/{nr} elsewhere; one-sided Fisher p = {fmt(p_corner, '', 3)}"),
    ]


def _shape_claims(sums: Mapping[str, list[Summary]]) -> list[_Claim]:
    """Triangles against the other configurations: errors per mode, omni success."""
    out: list[_Claim] = []
    tri = "tri,tri,tri,tri"
    for mode in ("omni", "directional"):
        means = {s.shapes: s.mean_error_m for s in sums[mode]}
        iqrs = {s.shapes: s.iqr_m for s in sums[mode]}
        low_m, low_i = _lowest(means, tri), _lowest(iqrs, tri)
        holds = None if low_m is None or low_i is None else (low_m and low_i)
        rank = ", ".join(f"{k} {fmt(v, ' m')}" for k, v in
                         sorted(means.items(), key=lambda kv: (kv[1] is None, kv[1] or 0)))
        lowest_other = min((v for k, v in iqrs.items() if k != tri and v is not None),
                           default=None)
        out.append((f"Triangular routes give the lowest and tightest errors ({mode})", holds,
                    f"mean error {rank}; IQR tri {fmt(iqrs.get(tri), ' m')}, lowest other "
                    f"{fmt(lowest_other, ' m')}"))
    rates = {s.shapes: s.success_pct for s in sums["omni"]}
    out.append(("Triangular routes give the lowest omni success", _lowest(rates, tri),
                ", ".join(f"{k} {v:.0f} %" for k, v in rates.items())))
    return out


def _logit_claims(omni: LogitFit | None, directional: LogitFit | None) -> list[_Claim]:
    """The logistic regressions against the paper's: omni effects, directional none."""
    out: list[_Claim] = []
    claim = "Omni: power raises and frequency lowers success, both p < 0.05"
    f = omni
    if f is None or not f.estimable:
        out.append((claim, None, f"logistic fit not estimable: {f.reason if f else 'no data'}"))
    else:
        ok = (f.coef["pt_dbm"] > 0 and f.p["pt_dbm"] < ALPHA and f.coef["f_ghz"] < 0
              and f.p["f_ghz"] < ALPHA)
        out.append((claim, ok,
                    f"power {f.coef['pt_dbm']:+.4f} (p = {f.p['pt_dbm']:.3g}), frequency "
                    f"{f.coef['f_ghz']:+.4f} (p = {f.p['f_ghz']:.3g}); paper +0.1207, −1.2744"))
    claim = "Directional: neither power nor frequency is significant"
    f = directional
    if f is None or not f.estimable:
        out.append((claim, None, f"logistic fit not estimable: {f.reason if f else 'no data'}"))
    else:
        ok = f.p["pt_dbm"] >= ALPHA and f.p["f_ghz"] >= ALPHA
        out.append((claim, ok,
                    f"power p = {f.p['pt_dbm']:.3g}, frequency p = {f.p['f_ghz']:.3g}"))
    return out


def findings(rows: Sequence[TrialRow], summaries: Sequence[Summary],
             fits: Sequence[LogitFit], world: Map) -> list[Finding]:
    """The paper's findings (``docs/protocol.md``) judged on each variant of
    :data:`studies.paper.spec.VARIANTS`, by the rules of the module notes."""
    fit_by = {(f.sensing, f.planner, f.estimator): f for f in fits}
    out: list[Finding] = []
    for planner, estimator, _ in VARIANTS:
        var = (planner, estimator)
        sums = {m: [s for s in summaries if s.sensing == m and s.planner == planner
                    and s.estimator == estimator] for m in ("omni", "directional")}
        claims = [*_mode_claims(sums), *_periphery_claims(rows, planner, estimator, world),
                  *_shape_claims(sums),
                  *_logit_claims(fit_by.get(("omni",) + var),
                                 fit_by.get(("directional",) + var))]
        out += [Finding(claim, var, holds, evidence) for claim, holds, evidence in claims]
    return out
