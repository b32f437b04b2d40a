"""Where the robust fixes' 95 % ellipses get their size: per fix, the truth's squared
Mahalanobis distance under the lines' own covariance, under the reported (agreed)
covariance and under the posterior's second moment about the fix, with the factor the
agreement scales the lines' covariance by (``need_sub``: grown or shrunk; ``grow``: the
growing-only rule of sessions 5-7), the shadowing the posterior allowed for, and the
distances behind the fix-or-not rules.  A calibrated
covariance gives distances distributed as χ²(2): 95 % below 5.99, median 1.39.

Rows: bench_partial's four (``omni_p``, ``dir_p``, ``omni_h``, ``dir_h``: placement A,
its emitters and seeds, the map alone) and the 8 protocol scenarios' plans (``full:PLAN``,
bench_localize's emitters and seeds, with the plan; ``--hard`` for its hard conditions).

    python benchmarks/probe_calibration.py dump ROW [ROW ...] --logs 40 --out probe.json
    python benchmarks/probe_calibration.py show probe.json
    python benchmarks/probe_calibration.py rules probe.json   # fix-or-not rules, offline
    python benchmarks/probe_calibration.py levels probe.json  # the posterior's 50/80/95 %
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
import sys
from pathlib import Path

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from dump_outcomes import _logs  # noqa: E402
from geometry.planfile import load_plan  # noqa: E402
from localize import RobustSolver, RssLog  # noqa: E402
from localize.agreement import agree, ellipse_scale, posterior_covariance  # noqa: E402
from localize.pipeline import _model_options, _peak_options, crossings, infer_gain_dbi  # noqa: E402
from localize.peaks import robust_evidence  # noqa: E402
from localize.posterior import posterior  # noqa: E402
from localize.segments import segment_log  # noqa: E402
from localize.uncertainty import CHI2_2_95  # noqa: E402
from studies.sim import SimOptions, simulate_log  # noqa: E402
from studies.trials import draw_protocol_emitters  # noqa: E402

HARD = SimOptions(shadowing_db=1.5, dropout=0.2, pose_noise_m=0.05,
                  heading_noise_rad=0.017453, sensitivity_dbm=-85.0)


def _full_logs(name: str, k: int, n: int, hard: bool) -> tuple[list, list, dict]:
    plan = load_plan(ROOT / "benchmarks" / "plans" / f"{name}.yaml")
    ems = draw_protocol_emitters(plan.world, n, np.random.default_rng([0, k]))
    opts = HARD if hard else SimOptions()
    logs = [RssLog.from_columns(simulate_log(plan, em, opts, rng=np.random.default_rng([0, k, j])),
                                source="trial") for j, em in enumerate(ems)]
    return logs, ems, {"plan": plan}


def _m2(d: np.ndarray, cov: np.ndarray | None) -> float | None:
    if cov is None or not np.all(np.isfinite(cov)):
        return None
    try:
        return float(d @ np.linalg.solve(np.asarray(cov, float), d))
    except np.linalg.LinAlgError:
        return None


def _need(post, centre: np.ndarray, cov: np.ndarray, sub: int = 1) -> float:
    """The factor on ``cov`` (not clamped) whose 95 % ellipse about ``centre`` holds
    95 % of the posterior's mass; ``sub`` > 1 spreads each cell's mass over sub × sub
    points of it."""
    inv = np.linalg.inv(0.5 * (cov + cov.T))
    off = (np.arange(sub) + 0.5) / sub - 0.5
    ox, oy = np.meshgrid(off, off)
    o = np.stack([ox.ravel(), oy.ravel()], -1)
    pts = (post.centers[:, None, :] + post.sizes[:, None, None] * o[None]).reshape(-1, 2)
    mass = np.repeat(post.mass / sub**2, sub * sub)
    d = pts - centre
    m2 = np.einsum("ij,jk,ik->i", d, inv, d)
    order = np.argsort(m2, kind="stable")
    k = int(np.searchsorted(np.cumsum(mass[order]), 0.95 * (1.0 - 1e-12)))
    return float(m2[order[min(k, order.size - 1)]]) / CHI2_2_95


def _mass_m2(post, centre: np.ndarray, truth: np.ndarray) -> float:
    """Posterior mass closer to ``centre`` (Euclidean) than the truth: a calibrated
    posterior makes it uniform on [0, 1]."""
    r = np.hypot(*(post.centers - centre).T)
    return float(post.mass[r < np.hypot(*(truth - centre))].sum())


def truth_level(post, truth: np.ndarray) -> float:
    """The posterior mass of the cells denser than the one holding the truth: the level
    of the smallest credible set that reaches it (uniform on [0, 1] for a calibrated
    posterior; 1 when no cell holds it)."""
    inside = np.all(np.abs(post.centers - truth) <= post.sizes[:, None] / 2 * 1.000001, axis=1)
    if not inside.any():
        return 1.0
    dens = post.mass / post.sizes ** 2
    return float(post.mass[dens > dens[inside].max()].sum())


def probe_log(log: RssLog, em, kw: dict, solver: RobustSolver, refit: bool = False) -> dict:
    plan = kw.get("plan")
    world = kw.get("world", plan.world if plan is not None else None)
    options = _peak_options(0.5, infer_gain_dbi(log, plan), 0.0, 5.0, 10.0)
    runs = segment_log(log, plan=plan)
    lines, halfplanes = robust_evidence(log, runs, options, weak=False, ranges=True)
    est = solver.solve(lines, world, halfplanes)
    seeds = crossings(lines)
    if est.x is not None:
        seeds = np.concatenate([[[est.x, est.y]], seeds])
    post = posterior([log], world, options=_model_options(options), seeds=seeds)
    if refit and post.shadowing_db > options.shadowing_db:  # fit again expecting it
        options = replace(options, shadowing_db=post.shadowing_db)
        lines, halfplanes = robust_evidence(log, runs, options, weak=False, ranges=True)
        est = solver.solve(lines, world, halfplanes)
    fin = agree(est, post)
    truth = np.array([em.x, em.y])
    row = dict(lines_success=bool(est.success), success=bool(fin.success), reason=fin.reason,
               region_holds=bool(post.region.covers(shapely.Point(*truth))),
               region_area=float(post.region_area_m2),
               truth_level=truth_level(post, np.array([em.x, em.y])))
    row.update(map_err_all=float(np.hypot(post.x - em.x, post.y - em.y)),
               compact_all=bool(post.compact))
    if est.x is None:
        return row
    fixp = np.array([est.x, est.y])
    d = truth - fixp
    cov = None if est.covariance is None else np.asarray(est.covariance, float)
    row.update(err=float(np.hypot(*d)), m2_lines=_m2(d, cov),
               m2_final=_m2(d, None if fin.covariance is None else np.asarray(fin.covariance)),
               m2_post=_m2(d, posterior_covariance(post, fixp)),
               grow=None if cov is None else float(ellipse_scale(post, fixp, cov)),
               need=None if cov is None else _need(post, fixp, cov),
               post_mass_m2=_mass_m2(post, fixp, truth),
               used=int(est.lines_used),
               need_sub=None if cov is None else _need(post, fixp, cov, sub=4),
               gap=float(post.region.distance(shapely.Point(*fixp))),
               a_lines=None if est.ellipse95 is None else float(est.ellipse95["a_m"]),
               b_lines=None if est.ellipse95 is None else float(est.ellipse95["b_m"]),
               map_err=float(np.hypot(post.x - em.x, post.y - em.y)),
               map_fix=float(np.hypot(post.x - est.x, post.y - est.y)),
               compact=bool(post.compact), radius95=float(post.radius95_m),
               shadowing=float(post.shadowing_db),
               kinds=[f"{ln.kind}:{ln.antenna}:{ln.sigma_m:.3g}" for ln in lines])
    return row


def dump(rows: list[str], n: int, out: Path, hard: bool) -> None:
    solver = RobustSolver()
    res = json.loads(out.read_text()) if out.exists() else {}
    for k, row in enumerate(rows):
        if row.startswith("full:"):
            name = row[5:]
            order = ["omni_tri_tri_tri_tri", "omni_sq_sq_sq_sq", "omni_hex_hex_hex_hex",
                     "omni_tri_tri_sq_hex", "directional_tri_tri_tri_tri",
                     "directional_sq_sq_sq_sq", "directional_hex_hex_hex_hex",
                     "directional_tri_tri_sq_hex"]
            logs, ems, kw = _full_logs(name, order.index(name), n, hard)
            key = row + (":hard" if hard else "")
        else:
            logs, ems, kw = _logs(row, n)
            key = row
        out_rows = []
        for j, (log, em) in enumerate(zip(logs, ems)):
            r = probe_log(log, em, kw, solver)
            r["j"] = j
            out_rows.append(r)
            print(key, j, r.get("err"), r.get("m2_lines"), r.get("grow"), file=sys.stderr,
                  flush=True)
        res[key] = out_rows
        out.write_text(json.dumps(res))


def show(path: Path) -> None:
    """The table of RESULTS.md (Issue 12, session 8): shares of fixes whose 95 % ellipse
    holds the truth under the lines' own covariance, grown only to the posterior, and
    scaled to it both ways."""
    res = json.loads(path.read_text())
    print("| logs | row | fixes | lines' own ellipse | grown only (sessions 5–7) | "
          "scaled to the posterior (now) | region holds (all logs) | "
          "fixes whose posterior allowed for shadowing |")
    print("|---|---|---|---|---|---|---|---|")
    for key, rows in res.items():
        fx = [r for r in rows if r["success"] and r.get("need_sub") is not None]
        if not fx:
            continue
        m2 = np.array([r["m2_lines"] for r in fx])
        need = np.array([r["need_sub"] for r in fx])
        shadowed = sum(r.get("shadowing", 0.0) > 0.0 for r in fx)
        reg = 100 * np.mean([r["region_holds"] for r in rows])
        print(f"| {len(rows)} | {key} | {len(fx)} | {100 * np.mean(m2 <= CHI2_2_95):.0f} % | "
              f"{100 * np.mean(m2 / np.maximum(need, 1.0) <= CHI2_2_95):.0f} % | "
              f"{100 * np.mean(m2 / need <= CHI2_2_95):.0f} % | {reg:.1f} % | {shadowed} |")


#: Demotion rules on top of today's, evaluated offline on a dump's fixes.
RULES = {
    "today": lambda x: True,
    "grow <= 4x": lambda x: x["need_sub"] <= 4.0,
    "grow <= 9x": lambda x: x["need_sub"] <= 9.0,
    "fix inside the region": lambda x: x["gap"] <= 1e-9,
    "gap <= semi-minor": lambda x: x["gap"] <= x["b_lines"],
    "semi-major <= 2 m": lambda x: x["a_lines"] <= 2.0,
    "semi-major <= 1 m": lambda x: x["a_lines"] <= 1.0,
}


def rules(path: Path) -> None:
    res = json.loads(path.read_text())
    print("| row | rule | fixes | fixed <= 2 m (all logs) | mean error | median error |")
    print("|---|---|---|---|---|---|")
    for key, rows in res.items():
        fx = [r for r in rows if r["success"] and r.get("need_sub") is not None]
        for name, keep in RULES.items():
            e = np.array([r["err"] for r in fx if keep(r)])
            if e.size == 0:
                continue
            print(f"| {key} | {name} | {e.size} | {100 * np.sum(e < 2) / len(rows):.0f} % | "
                  f"{e.mean():.2f} m | {np.median(e):.3f} m |")


def levels(path: Path) -> None:
    """The posterior's own calibration: the share of logs whose truth lies in the
    50 / 80 / 95 % credible sets (the cells densest first), with its binomial standard
    error at 95 %, and the same over the fixes alone."""
    res = json.loads(path.read_text())
    print("| row | logs | in 50 % set | in 80 % set | in 95 % set | fixes | fixes: 50 / 80 / 95 % |")
    print("|---|---|---|---|---|---|---|")
    for key, rows in res.items():
        lv = np.array([r["truth_level"] for r in rows if "truth_level" in r])
        if lv.size == 0:
            continue
        fx = np.array([r["truth_level"] for r in rows if r["success"] and "truth_level" in r])
        cells = [f"{100 * np.mean(lv < q):.0f} %" for q in (0.5, 0.8, 0.95)]
        se = 100 * np.sqrt(0.95 * 0.05 / lv.size)
        fcell = " / ".join(f"{100 * np.mean(fx < q):.0f}" for q in (0.5, 0.8, 0.95)) if fx.size else ""
        print(f"| {key} | {lv.size} | {cells[0]} | {cells[1]} | {cells[2]} (±{se:.1f}) | "
              f"{fx.size} | {fcell} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("rows", nargs="+")
    d.add_argument("--logs", type=int, default=40)
    d.add_argument("--out", type=Path, required=True)
    d.add_argument("--hard", action="store_true")
    for name in ("show", "rules", "levels"):
        sub.add_parser(name).add_argument("path", type=Path)
    args = ap.parse_args()
    if args.cmd == "dump":
        dump(args.rows, args.logs, args.out, args.hard)
    elif args.cmd == "rules":
        rules(args.path)
    elif args.cmd == "levels":
        levels(args.path)
    else:
        show(args.path)


if __name__ == "__main__":
    main()
