"""Issue 16: the ray-traced validation model (Sionna RT) measured.

Needs the ``[raytrace]`` extra and a system libLLVM >= 17 (run it with that environment's
python).  Three measurements:

    python benchmarks/bench_raytrace.py los [--receivers 1000]
        line of sight alone (depth 0, equal heights) against Friis on the paper map:
        largest |dB| difference, omni and 8 dBi directional at random headings;
    python benchmarks/bench_raytrace.py log PLAN [--depths 1,2,3] [--emitter X,Y]
        one log of a plan: distinct receivers, seconds per solve (the first call of a
        depth compiles its kernels; the second is the steady cost), rows heard, and the
        ray-traced minus Friis power of the noise-free readings;
    python benchmarks/bench_raytrace.py localize PLAN... [--trials 20] [--depth 2]
            [--variants 'NAME=knob:value;knob:value,...'] [--cache DIR]
        the paper and robust estimators on Friis and on ray-traced logs of the same
        emitters (the protocol's draws) with the same noise: fixes, share of all logs
        within 2 m, mean and median error, 95 % ellipse and credible-region coverage; each
        --variants entry reruns the robust estimator with those localize() keywords on the
        same logs (kept in --cache, so a rerun only localizes).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from geometry import load_map  # noqa: E402
from geometry.maps import PAPER_MAP  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
import shapely  # noqa: E402

from localize import ESTIMATORS, RobustSolver, RssLog, localize  # noqa: E402
from studies.sim import Emitter, SimOptions, simulate_log  # noqa: E402
from studies.sim.raytrace import RayTraceOptions, RayTracer  # noqa: E402
from studies.sim.rf import received_power_dbm  # noqa: E402
from studies.trials import TrialOutcome, draw_protocol_emitters, ellipse_holds  # noqa: E402


def _los(args: argparse.Namespace) -> None:
    world = load_map(PAPER_MAP)
    rng = np.random.default_rng(0)
    emitters = draw_protocol_emitters(world, 1, rng)
    em = Emitter(emitters[0].x, emitters[0].y)
    # Receivers where emitters may be: uniform in the free map.
    xy = np.array([[e.x, e.y] for e in draw_protocol_emitters(world, args.receivers, rng)])
    bore = rng.uniform(-math.pi, math.pi, len(xy))
    tracer = RayTracer(world, freq_hz=em.freq_hz,
                       options=RayTraceOptions(max_depth=0, emitter_height_m=0.3,
                                               antenna_height_m=0.3))
    t = time.perf_counter()
    arr = tracer.arrivals((em.x, em.y), xy)
    print(f"{len(xy)} receivers, emitter at ({em.x:.2f}, {em.y:.2f}), depth 0: "
          f"{time.perf_counter() - t:.2f} s (first solve, with compilation)")
    for gain in (0.0, 8.0):
        got = arr.power_dbm(bore, pt_dbm=em.pt_dbm, gain_dbi=gain)
        want = received_power_dbm(xy, (em.x, em.y), pt_dbm=em.pt_dbm, freq_hz=em.freq_hz,
                                  boresight=bore, gain_dbi=gain)
        ok = arr.los & (want > em.pt_dbm - 100)
        diff = np.abs(got[ok] - want[ok])
        print(f"gain {gain:g} dBi: {ok.sum()} receivers with a line of sight; |RT - Friis| "
              f"max {diff.max():.2e} dB, median {np.median(diff):.2e} dB")


def _log(args: argparse.Namespace) -> None:
    plan = load_plan(args.plan)
    ex, ey = (float(v) for v in args.emitter.split(","))
    em = Emitter(ex, ey)
    options = SimOptions(noise_sigma_db=0.0, sensitivity_dbm=-200.0)
    friis = simulate_log(plan, em, options, rng=0)
    xy = np.c_[friis["x_true"], friis["y_true"]]
    print(f"plan {args.plan}: {len(plan.robot_ids)} robots, {len(xy)} rows, "
          f"{len(np.unique(xy, axis=0))} distinct positions; emitter ({ex:g}, {ey:g})")
    print("| depth | first solve (s) | steady solve (s) | mean paths | RT - Friis: mean (dB) "
          "| sd (dB) | rows heard at -30 dBm RT / Friis |")
    print("|---|---|---|---|---|---|---|")
    for depth in (int(d) for d in args.depths.split(",")):
        t = time.perf_counter()
        tracer = RayTracer(plan.world, freq_hz=em.freq_hz,
                           options=RayTraceOptions(max_depth=depth))
        build = time.perf_counter() - t
        times, logs = [], None
        for _ in range(2):
            t = time.perf_counter()
            logs = simulate_log(plan, em, options, rng=0, propagation=tracer)
            times.append(time.perf_counter() - t)
        uniq = np.unique(xy, axis=0)
        paths = tracer.arrivals((em.x, em.y), uniq).count.mean()
        rt, fr = logs["rss_dbm"], friis["rss_dbm"]
        ok = np.isfinite(rt) & np.isfinite(fr)
        d = rt[ok] - fr[ok]
        print(f"| {depth} | {times[0]:.1f} (+{build:.1f} scene) | {times[1]:.1f} | {paths:.1f} "
              f"| {d.mean():+.2f} | {d.std():.2f} | {(rt >= -30).sum()} / {(fr >= -30).sum()} |",
              flush=True)


def _row(name: str, outcomes: list) -> str:
    n = len(outcomes)
    errs = [o.error_m for o in outcomes if o.success]
    lt2 = sum(e < 2 for e in errs) / n
    mean = statistics.fmean(errs) if errs else float("nan")
    med = statistics.median(errs) if errs else float("nan")
    ell = [bool(o.ellipse_holds) for o in outcomes if o.success]
    reg = [o.region_holds for o in outcomes if o.region_holds is not None]
    ell_s = f"{100 * sum(ell) / len(ell):.0f} %" if ell else "-"
    reg_s = f"{100 * sum(reg) / len(reg):.0f} % ({len(reg)})" if reg else "-"
    return (f"| {name} | {len(errs)}/{n} | {100 * lt2:.0f} % | {mean:.2f} | {med:.2f} | "
            f"{ell_s} | {reg_s} |")


def _cached_log(cache: Path, plan, em: Emitter, seed: list[int], tracer) -> dict:
    """The trial's log (the protocol's options, noise seeded by ``seed``), ray-traced when
    ``tracer`` is given; kept in ``cache`` so estimator variants reuse it."""
    name = cache / (f"{'rt' if tracer is not None else 'friis'}-" + "-".join(map(str, seed))
                    + ".npz")
    if name.exists():
        with np.load(name, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    cols = simulate_log(plan, em, SimOptions(), rng=np.random.default_rng(seed),
                        propagation=tracer)
    cache.mkdir(parents=True, exist_ok=True)
    np.savez(name, **{k: np.asarray(v) for k, v in cols.items()})
    return cols


def _fixes(plan, em: Emitter, cols: dict, solver, variant: dict) -> dict:
    log = RssLog.from_columns(cols, source="trial")
    out = {}
    for est in ESTIMATORS:
        e = localize(log, plan=plan, estimator=est, solver=solver, **variant).estimate
        err = (float(np.hypot(e.x - em.x, e.y - em.y))
               if e.success and e.x is not None else None)
        region = (None if e.region is None
                  else bool(e.region.covers(shapely.Point(em.x, em.y))))
        out[est] = TrialOutcome(est, bool(e.success), e.x, e.y, err,
                                ellipse_holds(e, em.x, em.y) if err is not None else None,
                                int(e.lines_used), region)
    return out


def _variants(text: str) -> dict[str, dict]:
    """``name=key:value;key:value,...``: robust-estimator keyword sets to compare."""
    out: dict[str, dict] = {"default": {}}
    for item in filter(None, text.split(",")):
        name, _, kv = item.partition("=")
        out[name] = {k: float(v) for k, v in (p.split(":") for p in kv.split(";") if p)}
    return out


def _localize(args: argparse.Namespace) -> None:
    solver = RobustSolver()
    variants = _variants(args.variants)
    print("| plan, propagation, estimator (robust knobs) | fixes | within 2 m (of all logs) "
          "| mean error (m) | median error (m) | 95 % ellipse holds | region holds (logs with "
          "one) |")
    print("|---|---|---|---|---|---|---|")
    t0 = time.perf_counter()
    for k, path in enumerate(args.plans):
        plan = load_plan(path)
        name = Path(path).parent.name if Path(path).name == "plan.yaml" else Path(path).stem
        cache = Path(args.cache) / name / f"depth{args.depth}"
        emitters = draw_protocol_emitters(plan.world, args.trials,
                                          np.random.default_rng([args.seed, k]))
        tracer = None
        res: dict[tuple[str, str, str], list] = {}
        rt_seconds = []
        for j, em in enumerate(emitters):
            for prop in args.propagation.split(","):
                if prop == "raytrace" and tracer is None:
                    tracer = RayTracer(plan.world, freq_hz=em.freq_hz,
                                       options=RayTraceOptions(max_depth=args.depth))
                t = time.perf_counter()
                cols = _cached_log(cache, plan, em, [args.seed, k, j],
                                   tracer if prop == "raytrace" else None)
                if prop == "raytrace":
                    rt_seconds.append(time.perf_counter() - t)
                for vname, variant in variants.items():
                    for est, fix in _fixes(plan, em, cols, solver, variant).items():
                        if est == "paper" and vname != "default":
                            continue
                        res.setdefault((prop, est, vname), []).append(fix)
        for (prop, est, vname), outcomes in sorted(res.items()):
            label = f"{name}, {prop}, {est}" + ("" if est == "paper" else f" ({vname})")
            print(_row(label, outcomes), flush=True)
        if rt_seconds:
            print(f"<!-- {name}: ray-traced log median {statistics.median(rt_seconds):.1f} s "
                  f"(cached logs count as ~0) -->", flush=True)
    print(f"\n{time.perf_counter() - t0:.0f} s in all")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("los")
    p.add_argument("--receivers", type=int, default=1000)
    p = sub.add_parser("log")
    p.add_argument("plan")
    p.add_argument("--depths", default="1,2,3")
    p.add_argument("--emitter", default="10,3")
    p = sub.add_parser("localize")
    p.add_argument("plans", nargs="+")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--depth", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--propagation", default="friis,raytrace")
    p.add_argument("--cache", default="/tmp/bench_raytrace_logs",
                   help="folder of the simulated logs, reused across runs")
    p.add_argument("--variants", default="",
                   help="robust knobs to compare besides the default, e.g. "
                        "'fade=shadowing_db:4;shadowing_corr_m:0.5'")
    args = ap.parse_args()
    {"los": _los, "log": _log, "localize": _localize}[args.what](args)


if __name__ == "__main__":
    main()
