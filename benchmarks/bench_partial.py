"""Partial-coverage benchmark: logs alone, emitters anywhere, against the Cramér–Rao bound.

For each plan given (the hand-placed ``benchmarks/plans/partial_*.yaml``, whose T covers
about 40 % of the map; any ``plan.yaml`` works), ``--trials`` emitters are drawn as the
protocol says (position uniform in the free map, Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz,
``studies.trials.draw_protocol_emitters``) and one log of each is simulated
(``studies.sim.simulate_log``, σ = 0.5 dB, one lap; the hard conditions with the flags of
``bench_localize.py``).  Each log is localized from the log alone, with the map but no plan:
``localize(log, world=plan.world)`` (robust, with the credible region) and
``estimator="paper"``.  One markdown row per plan:

- fixes: share of logs with ``success``;
- fixed ≤ 2 m: share of ALL logs fixed within 2 m;
- mean / median error of the fixes;
- ellipse holds: share of fixes whose 95 % ellipse holds the truth;
- region holds: share of the logs with a region whose region covers the truth;
- no-fix region: median area of the region of the logs without a fix, % of the free map
  (a no-fix log without a region counts as the whole map);
- post ≤ 2 m: share of ALL logs whose posterior point (the fix, when there is one) is
  within 2 m;
- paper ≤ 2 m: the paper estimator's share of all logs fixed within 2 m;
- CRB ≤ 2 m: share of logs the Cramér–Rao bound puts within reach of 2 m
  (``studies.crb``, σ = sqrt(noise² + shadowing²), the readings of the log);
- time: median wall time of the robust ``localize`` call per log (region included).

Then the issue's targets, each met or missed with its figure.  ``--fuse-with`` gives, per
plan, a second placement on the same map: each emitter is also logged by it (independent
noise), localized from that log alone and from both logs fused
(``localize([log_a, log_b], world=...)``), and the within-2 m shares of A, B and fused are
printed.  Trial ``j`` of plan ``k`` simulates with ``np.random.default_rng([seed, k, j])``
(placement B: ``[seed, k, j, 1]``).  Progress goes to stderr.

The process's address space is capped at ``--max-memory-gb`` (default 4) so that a runaway
localization raises MemoryError instead of drawing the shared machine into the OOM killer;
such a log counts as no estimate (no fix, no region, no posterior point), and the logs it
happened to are named on stderr and counted under the table.

    python benchmarks/bench_partial.py benchmarks/plans/partial_omni_a.yaml \\
        benchmarks/plans/partial_directional_a.yaml [--trials 200] [--seed 0] \\
        [--fuse-with benchmarks/plans/partial_omni_b.yaml benchmarks/plans/partial_directional_b.yaml] \\
        [--shadowing 0] [--dropout 0] [--pose-noise 0] [--heading-noise 0] [--sensitivity -30] \\
        [--assume-shadowing 0] [--assume-shadowing-corr 5]
"""

from __future__ import annotations

import argparse
import math
import resource
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Point

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_localize import add_condition_flags, sim_options  # noqa: E402
from geometry.planfile import PlanFile, load_plan  # noqa: E402
from localize import Estimate, RobustSolver, RssLog, localize  # noqa: E402
from studies.crb import crb_position, within_reach  # noqa: E402
from studies.sim import Emitter, SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters, ellipse_holds  # noqa: E402

#: "Within 2 m", the distance a user cares about.
NEAR_M = 2.0


@dataclass(frozen=True)
class Outcome:
    """What one log gave (robust estimator unless named)."""

    success: bool
    error_m: float | None          # of the fix, when success
    ellipse_holds: bool | None     # of the fix, when success
    region_holds: bool | None      # None without a region
    region_share: float | None     # region area / free map area; None without a region
    best_error_m: float | None     # the fix, else the posterior point; None without either
    paper_near: bool
    crb_near: bool
    seconds: float
    memory_error: bool = False


def _dist(x: float | None, y: float | None, em: Emitter) -> float | None:
    return None if x is None or y is None else float(math.hypot(x - em.x, y - em.y))


def _region(est: Any, em: Emitter, free_area: float) -> tuple[bool | None, float | None]:
    """(region covers the truth, region area / map area), or Nones without a region;
    getattr-guarded so the script runs on code without regions."""
    region = getattr(est, "region", None)
    if region is None:
        return None, None
    area = getattr(est, "region_area_m2", None)
    area = float(region.area if area is None else area)
    return bool(region.covers(Point(em.x, em.y))), area / free_area


def _best_error(est: Any, em: Emitter) -> float | None:
    """Distance to the truth of the fix, or else of the posterior point."""
    if est.success:
        return _dist(est.x, est.y, em)
    post = getattr(est, "posterior", None)
    return None if not post else _dist(post.get("x"), post.get("y"), em)


def robust_outcome(log: RssLog, plan: PlanFile, em: Emitter, solver: RobustSolver,
                   knobs: dict[str, float]) -> tuple[Any, float]:
    """The robust estimate of ``log`` from the log alone, and its wall time."""
    t0 = time.perf_counter()
    try:
        est = localize(log, world=plan.world, solver=solver, **knobs).estimate
    except MemoryError:  # capped by --max-memory-gb; reported, counted as no estimate
        est = Estimate(False, None, None, 0, reason="MemoryError")
    return est, time.perf_counter() - t0


def run_one(plan: PlanFile, em: Emitter, rng: np.random.Generator, options: SimOptions,
            solver: RobustSolver, knobs: dict[str, float], sigma_crb: float
            ) -> tuple[Outcome, RssLog, Any]:
    """Simulate one log and score both estimators and the bound on it; returns the
    outcome, the log and the robust estimate."""
    cols = simulate_log(plan, em, options, rng=rng)
    log = RssLog.from_columns(cols, source="trial")
    est, seconds = robust_outcome(log, plan, em, solver, knobs)
    err = _dist(est.x, est.y, em) if est.success else None
    holds, share = _region(est, em, plan.world.area)
    paper = localize(log, world=plan.world, estimator="paper").estimate
    perr = _dist(paper.x, paper.y, em) if paper.success else None
    crb = crb_position(cols, (em.x, em.y), sigma_crb, gain_dbi=float(plan.sensing.gain_dbi))
    best = _best_error(est, em)
    out = Outcome(bool(est.success), err,
                  ellipse_holds(est, em.x, em.y) if err is not None else None,
                  holds, share, best, perr is not None and perr <= NEAR_M,
                  within_reach(crb, NEAR_M), seconds, est.reason == "MemoryError")
    return out, log, est


def _pct(num: float, den: int) -> float:
    return 100.0 * num / den if den else float("nan")


def summarize(rows: list[Outcome], free_share_none: float = 1.0) -> dict[str, float]:
    """The row's figures (percentages, metres, milliseconds) from its outcomes."""
    n = len(rows)
    fixes = [r for r in rows if r.success]
    errs = [r.error_m for r in fixes if r.error_m is not None]
    regions = [r for r in rows if r.region_holds is not None]
    nofix = [r.region_share if r.region_share is not None else free_share_none
             for r in rows if not r.success]
    return {
        "n": n, "fixes": _pct(len(fixes), n),
        "fixed_near": _pct(sum(e <= NEAR_M for e in errs), n),
        "mean": statistics.fmean(errs) if errs else float("nan"),
        "median": statistics.median(errs) if errs else float("nan"),
        "ellipse": _pct(sum(bool(r.ellipse_holds) for r in fixes), len(fixes)),
        "region": _pct(sum(bool(r.region_holds) for r in regions), len(regions)),
        "n_region": len(regions),
        "nofix_region": 100.0 * statistics.median(nofix) if nofix else float("nan"),
        "best_near": _pct(sum(r.best_error_m is not None and r.best_error_m <= NEAR_M
                              for r in rows), n),
        "paper_near": _pct(sum(r.paper_near for r in rows), n),
        "crb_near": _pct(sum(r.crb_near for r in rows), n),
        "ms": 1000.0 * statistics.median(r.seconds for r in rows) if rows else float("nan"),
        "memory_errors": sum(r.memory_error for r in rows),
    }


HEADER = ("| plan | logs | fixes | fixed ≤ 2 m | mean error | median error | ellipse holds | "
          "region holds | no-fix region (median, % map) | post ≤ 2 m | paper ≤ 2 m | CRB ≤ 2 m | "
          "time per log |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def row_text(name: str, s: dict[str, float]) -> str:
    """One markdown row of :data:`HEADER`."""
    return (f"| {name} | {s['n']} | {s['fixes']:.0f} % | {s['fixed_near']:.0f} % | "
            f"{s['mean']:.2f} m | {s['median']:.2f} m | {s['ellipse']:.0f} % | "
            f"{s['region']:.0f} % ({s['n_region']}) | {s['nofix_region']:.0f} % | "
            f"{s['best_near']:.0f} % | {s['paper_near']:.0f} % | {s['crb_near']:.0f} % | "
            f"{s['ms']:.0f} ms |")


def _check(what: str, value: float, ok: bool, unit: str = "%") -> str:
    if math.isnan(value):
        return f"- {what}: not measured (no data)"
    return f"- {what}: {'met' if ok else 'MISSED'} ({value:.2f}{' ' + unit if unit else ''})"


def targets(name: str, antenna: str, hard: bool, s: dict[str, float]) -> list[str]:
    """The issue's targets for one row, in words."""
    omni = antenna == "omni"
    out = [f"{name} ({antenna}, {'hard' if hard else 'protocol'} conditions):",
           _check("ellipse coverage 92–98 %", s["ellipse"], 92 <= s["ellipse"] <= 98),
           _check("region coverage 92–98 %", s["region"], 92 <= s["region"] <= 98),
           _check("median no-fix region ≤ 25 % of the map", s["nofix_region"],
                  s["nofix_region"] <= 25)]
    if not hard:
        lim = 1.0 if omni else 0.2
        out.append(_check(f"mean error of fixes ≤ {lim} m", s["mean"], s["mean"] <= lim, "m"))
        goal = 80 if omni else 95
        out.append(_check(f"posterior point or fix within 2 m ≥ {goal} % (CRB: "
                          f"{s['crb_near']:.0f} %)", s["best_near"], s["best_near"] >= goal))
    else:
        lim = 2.0 if omni else 0.5
        out.append(_check(f"median error of fixes ≤ {lim} m", s["median"],
                          s["median"] <= lim, "m"))
    if omni:
        ratio = (s["fixed_near"] / s["paper_near"] if s["paper_near"] > 0
                 else (math.inf if s["fixed_near"] > 0 else float("nan")))
        out.append(_check(f"fixed within 2 m ≥ 3× the paper's ({s['fixed_near']:.0f} % vs "
                          f"{s['paper_near']:.0f} %)", ratio, ratio >= 3, "×"))
    out.append(_check("time per log with the region ≤ 100 ms", s["ms"], s["ms"] <= 100, "ms"))
    return out


@dataclass
class Fusion:
    """Per placement (A, B, fused): logs fixed within 2 m, and logs whose fix or posterior
    point is within 2 m."""

    fixed: dict[str, int]
    best: dict[str, int]
    n: int = 0
    supported: bool = True

    @classmethod
    def empty(cls) -> Fusion:
        keys = ("A", "B", "fused")
        return cls(dict.fromkeys(keys, 0), dict.fromkeys(keys, 0))

    def add(self, key: str, est: Any, em: Emitter) -> None:
        err = _dist(est.x, est.y, em) if est.success else None
        self.fixed[key] += int(err is not None and err <= NEAR_M)
        best = _best_error(est, em)
        self.best[key] += int(best is not None and best <= NEAR_M)


def fuse_one(acc: Fusion, log_a: RssLog, est_a: Any, plan_a: PlanFile, plan_b: PlanFile,
             em: Emitter, rng: np.random.Generator, options: SimOptions,
             solver: RobustSolver, knobs: dict[str, float]) -> None:
    """Log ``em`` by placement B too, localize B alone and A with B fused; count them."""
    log_b = RssLog.from_columns(simulate_log(plan_b, em, options, rng=rng), source="trial-b")
    est_b, _ = robust_outcome(log_b, plan_a, em, solver, knobs)
    acc.n += 1
    acc.add("A", est_a, em)
    acc.add("B", est_b, em)
    if not acc.supported:
        return
    try:
        fused = localize([log_a, log_b], world=plan_a.world, solver=solver,  # type: ignore[arg-type]
                         **knobs).estimate
    except MemoryError:  # capped by --max-memory-gb
        print(f"MemoryError in the fused localization of emitter {em}", file=sys.stderr)
        fused = Estimate(False, None, None, 0, reason="MemoryError")
    except (AttributeError, TypeError) as exc:  # a localize without fusion (before issue 12)
        print(f"fusion not supported by this localize ({type(exc).__name__}: {exc})",
              file=sys.stderr)
        acc.supported = False
        return
    acc.add("fused", fused, em)


def fusion_lines(name_a: str, name_b: str, acc: Fusion) -> list[str]:
    """The fusion table's row and its target (fused ≥ the better placement alone)."""
    def pct(v: int) -> str:
        return f"{_pct(v, acc.n):.0f} %"
    fused_fixed = pct(acc.fixed["fused"]) if acc.supported else "n/a"
    fused_best = pct(acc.best["fused"]) if acc.supported else "n/a"
    line = (f"| {name_a} + {name_b} | {acc.n} | {pct(acc.fixed['A'])} | {pct(acc.fixed['B'])} | "
            f"{fused_fixed} | {pct(acc.best['A'])} | {pct(acc.best['B'])} | {fused_best} |")
    if not acc.supported:
        return [line, f"- {name_a} + {name_b}: fusion not measured (localize takes one log)"]
    verdict = []
    for what, d in (("fixed within 2 m", acc.fixed), ("fix or posterior within 2 m", acc.best)):
        better = max(d["A"], d["B"])
        verdict.append(f"- {name_a} + {name_b}, {what}: fused ≥ better alone: "
                       f"{'met' if d['fused'] >= better else 'MISSED'} "
                       f"({pct(d['fused'])} vs {pct(better)})")
    return [line, *verdict]


FUSION_HEADER = ("| A + B | logs | A fixed ≤ 2 m | B fixed ≤ 2 m | fused fixed ≤ 2 m | "
                 "A post ≤ 2 m | B post ≤ 2 m | fused post ≤ 2 m |\n|---|---|---|---|---|---|---|---|")


def _args() -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="+")
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fuse-with", nargs="+", default=None, metavar="PLAN_B",
                    help="one second placement per plan given, on the same map")
    add_condition_flags(ap)
    ap.add_argument("--max-memory-gb", type=float, default=4.0,
                    help="address-space cap of the process (0: none)")
    args = ap.parse_args()
    if args.fuse_with is not None and len(args.fuse_with) != len(args.plans):
        ap.error(f"--fuse-with: expected {len(args.plans)} plans, one per plan given, "
                 f"found {len(args.fuse_with)}")
    return args


def _load(text: str) -> tuple[str, PlanFile]:
    given = Path(text)
    plan = load_plan(given / "plan.yaml" if given.is_dir() else given)
    return (given.name if given.is_dir() else given.stem), plan


def main() -> None:
    args = _args()
    if args.max_memory_gb > 0:
        cap = int(args.max_memory_gb * 2 ** 30)
        resource.setrlimit(resource.RLIMIT_AS, (cap, resource.getrlimit(resource.RLIMIT_AS)[1]))
    options = sim_options(args)
    hard = any((args.shadowing, args.dropout, args.pose_noise, args.heading_noise)) or \
        args.sensitivity != -30.0
    knobs = {"shadowing_db": args.assume_shadowing, "shadowing_corr_m": args.assume_shadowing_corr}
    sigma_crb = math.hypot(options.noise_sigma_db, options.shadowing_db)
    solver = RobustSolver()
    rows: list[tuple[str, str, dict[str, float]]] = []
    fusions: list[tuple[str, str, Fusion]] = []
    t_start = time.perf_counter()
    print(HEADER)
    for k, text in enumerate(args.plans):
        name, plan = _load(text)
        name_b, plan_b = _load(args.fuse_with[k]) if args.fuse_with else ("", None)
        emitters = draw_protocol_emitters(plan.world, args.trials, np.random.default_rng([args.seed, k]))
        outcomes: list[Outcome] = []
        acc = Fusion.empty()
        for j, em in enumerate(emitters):
            out, log, est_a = run_one(plan, em, np.random.default_rng([args.seed, k, j]), options,
                               solver, knobs, sigma_crb)
            outcomes.append(out)
            if out.memory_error:
                print(f"{name}: log {j} ({em}): MemoryError in the robust localization",
                      file=sys.stderr)
            if plan_b is not None:
                fuse_one(acc, log, est_a, plan, plan_b, em,
                         np.random.default_rng([args.seed, k, j, 1]), options, solver, knobs)
            if (j + 1) % 10 == 0 or j + 1 == len(emitters):
                print(f"{name}: {j + 1}/{len(emitters)} logs, "
                      f"{time.perf_counter() - t_start:.0f} s", file=sys.stderr, flush=True)
        s = summarize(outcomes)
        rows.append((name, plan.sensing.antenna, s))
        print(row_text(name, s), flush=True)
        if plan_b is not None:
            fusions.append((name, name_b, acc))
    for name, _, s in rows:
        if s["memory_errors"]:
            print(f"\n{name}: {s['memory_errors']} log(s) hit MemoryError (cap "
                  f"{args.max_memory_gb:g} GB) and count as no estimate")
    print(f"\n{len(args.plans) * args.trials} logs in {time.perf_counter() - t_start:.0f} s "
          f"(conditions: {'hard' if hard else 'protocol'}; CRB σ = {sigma_crb:.2f} dB)")
    print("\nTargets (issue 12):")
    for name, antenna, s in rows:
        print("\n".join(targets(name, antenna, hard, s)))
    if fusions:
        print("\n" + FUSION_HEADER)
        verdicts = []
        for name_a, name_b, acc in fusions:
            line, *rest = fusion_lines(name_a, name_b, acc)
            print(line)
            verdicts += rest
        print("\n" + "\n".join(verdicts))


if __name__ == "__main__":
    main()
