"""``report.md`` of the paper study: tables, the paper's numbers beside ours, the logistic
regression, and which of the paper's findings hold, each decided from the numbers.

Everything here is a function of the trial rows (:class:`studies.paper.TrialRow`), the
stored plan records and the study settings; the only prose written unconditionally is the
description of the protocol and of the rules by which a finding is judged.
"""

from __future__ import annotations

import math
import statistics
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from geometry.atomic import atomic_write_text
from geometry.maps import Map

if TYPE_CHECKING:  # pragma: no cover
    from .paper import PaperStudy, TrialRow

__all__ = ["PAPER_NUMBERS", "VARIANTS", "Timing", "Summary", "LogitFit", "Finding",
           "summarize", "fit_logit", "findings", "render_report", "write_report",
           "periphery_split"]

#: The seed paper's numbers (PROTOCOL.md, "The paper's numbers").
PAPER_NUMBERS: dict[str, Any] = {
    "success_pct": {"omni": 80.25, "directional": 98.75},
    "mean_error_range_m": {"omni": (1.67, 1.90), "directional": (1.01, 1.30)},
    "logit_omni": {"pt_dbm": 0.1207, "f_ghz": -1.2744},
}

#: (planner, estimator) variants, in the report's order, with their names.
VARIANTS: tuple[tuple[str, str, str], ...] = (
    ("de", "paper", "DE · paper estimator (the paper's method)"),
    ("de", "robust", "DE · robust estimator"),
    ("de+casadi", "paper", "DE+casadi · paper estimator"),
    ("de+casadi", "robust", "DE+casadi · robust estimator (ours)"),
)

#: Significance level of every test in the report.
ALPHA = 0.05
#: A success rate "matches" the paper's within this many percentage points.
SUCCESS_TOLERANCE_PTS = 5.0
#: A range of mean errors "matches" when it lies in the paper's widened by this much.
ERROR_TOLERANCE_M = 0.25
#: Distance (m) from a convex map corner within which an emitter counts as in a corner.
CORNER_RADIUS_M = 4.0


@dataclass(frozen=True)
class Timing:
    """Run times for the report (never in results.csv)."""

    plan_seconds: Mapping[str, float]
    trial_seconds: float
    wall_seconds: float
    workers: int
    tasks_run: int
    tasks_resumed: int


@dataclass(frozen=True)
class Summary:
    """One scenario and variant: success and error statistics.

    ``under_2m_pct`` is the share of *all* trials with a fix closer than 2 m (failures
    count against it), as PROTOCOL.md asks; the error statistics are over successes."""

    scenario: str
    sensing: str
    shapes: str
    planner: str
    estimator: str
    trials: int
    successes: int
    success_pct: float
    mean_error_m: float | None
    median_error_m: float | None
    iqr_m: float | None
    under_2m_pct: float


def _select(rows: Sequence["TrialRow"], **match: Any) -> list["TrialRow"]:
    return [r for r in rows if all(getattr(r, k) == v for k, v in match.items())]


def summarize(rows: Sequence["TrialRow"]) -> list[Summary]:
    """A :class:`Summary` per (scenario, planner, estimator), in the rows' order."""
    groups: dict[tuple[str, str, str], list["TrialRow"]] = {}
    for r in rows:
        groups.setdefault((r.scenario, r.planner, r.estimator), []).append(r)
    out = []
    for (scenario, planner, estimator), g in groups.items():
        errs = [float(r.error_m) for r in g if r.success and r.error_m is not None]
        n = len(g)
        q1, q3 = (np.percentile(errs, [25, 75]) if errs else (math.nan, math.nan))
        out.append(Summary(
            scenario, g[0].sensing, g[0].shapes, planner, estimator, n, len(errs),
            100.0 * len(errs) / n, statistics.fmean(errs) if errs else None,
            statistics.median(errs) if errs else None,
            float(q3 - q1) if errs else None,
            100.0 * sum(e < 2.0 for e in errs) / n))
    return out


# --------------------------------------------------------------------------- logistic fit


@dataclass(frozen=True)
class LogitFit:
    """Logistic regression of success on const + power (dBm) + frequency (GHz).

    ``reason`` says why the fit is not estimable (then the dicts are empty)."""

    sensing: str
    planner: str
    estimator: str
    n: int
    successes: int
    coef: Mapping[str, float]
    se: Mapping[str, float]
    p: Mapping[str, float]
    reason: str | None = None

    @property
    def estimable(self) -> bool:
        return self.reason is None


TERMS = ("const", "pt_dbm", "f_ghz")


def fit_logit(rows: Sequence["TrialRow"], sensing: str, planner: str,
              estimator: str) -> LogitFit:
    """Fit ``success ~ const + pt_dbm + f_ghz`` (statsmodels ``Logit``) on one sensing
    mode's trials (all configurations pooled) of one variant.

    Never raises for a degenerate sample: all successes (or failures), perfect separation,
    a singular information matrix or a fit that does not converge give a
    :class:`LogitFit` with ``reason`` set.
    """
    import statsmodels.api as sm  # noqa: PLC0415 - heavy, only for the report
    from statsmodels.tools import sm_exceptions as sme  # noqa: PLC0415

    sel = _select(rows, sensing=sensing, planner=planner, estimator=estimator)
    n = len(sel)
    y = np.array([float(r.success) for r in sel])
    k = int(y.sum())

    def nope(reason: str) -> LogitFit:
        return LogitFit(sensing, planner, estimator, n, k, {}, {}, {}, reason)

    if n < len(TERMS) + 1:
        return nope(f"only {n} trials")
    if k in (0, n):
        return nope(f"all {n} trials {'succeeded' if k == n else 'failed'}")
    x = np.column_stack([np.ones(n), [r.pt_dbm for r in sel],
                         [r.f_hz / 1e9 for r in sel]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            res = sm.Logit(y, x).fit(disp=0, maxiter=200)
        except (sme.PerfectSeparationError, sme.PerfectSeparationWarning):
            return nope("perfect separation: power and frequency predict success exactly")
        except sme.ConvergenceWarning:
            return nope("the maximum-likelihood fit did not converge (too few failures, "
                        "or (quasi-)separation)")
        except (np.linalg.LinAlgError, sme.HessianInversionWarning):
            return nope("singular information matrix")
        except (RuntimeWarning, Warning) as exc:
            return nope(f"numerical trouble in the fit ({type(exc).__name__})")
    params, bse, pvalues = (np.asarray(v, dtype=float) for v in (res.params, res.bse,
                                                                  res.pvalues))
    if not (np.all(np.isfinite(params)) and np.all(np.isfinite(bse))
            and np.all(np.isfinite(pvalues))):
        return nope("standard errors are not finite (singular information matrix)")
    return LogitFit(sensing, planner, estimator, n, k, dict(zip(TERMS, params.tolist())),
                    dict(zip(TERMS, bse.tolist())), dict(zip(TERMS, pvalues.tolist())))


# --------------------------------------------------------------------------- findings


@dataclass(frozen=True)
class Finding:
    """One of the paper's claims judged on one variant: ``holds`` is None when the
    numbers cannot decide it (the evidence says why)."""

    claim: str
    variant: tuple[str, str]
    holds: bool | None
    evidence: str


def _mean(values: Sequence[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return statistics.fmean(vals) if len(vals) == len(values) and vals else None


def _fmt(v: float | None, unit: str = "", nd: int = 2) -> str:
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
    distance."""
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


def findings(rows: Sequence["TrialRow"], summaries: Sequence[Summary],
             fits: Sequence[LogitFit], world: Map) -> list[Finding]:
    """The paper's findings (PROTOCOL.md) judged on each variant of :data:`VARIANTS`."""
    fit_by = {(f.sensing, f.planner, f.estimator): f for f in fits}
    out: list[Finding] = []
    p_num = PAPER_NUMBERS
    for planner, estimator, _ in VARIANTS:
        var = (planner, estimator)
        sums = {m: [s for s in summaries if s.sensing == m and s.planner == planner
                    and s.estimator == estimator] for m in ("omni", "directional")}
        succ = {m: _mean([s.success_pct for s in sums[m]]) for m in sums}
        err = {m: _mean([s.mean_error_m for s in sums[m]]) for m in sums}

        def add(claim: str, holds: bool | None, evidence: str) -> None:
            out.append(Finding(claim, var, holds, evidence))

        add("Directional sensing succeeds more often than omni",
            None if succ["omni"] is None or succ["directional"] is None
            else succ["directional"] > succ["omni"],
            f"average success {_fmt(succ['directional'], ' %', 1)} directional, "
            f"{_fmt(succ['omni'], ' %', 1)} omni")
        add("Directional sensing localizes more accurately than omni",
            None if err["omni"] is None or err["directional"] is None
            else err["directional"] < err["omni"],
            f"average mean error {_fmt(err['directional'], ' m')} directional, "
            f"{_fmt(err['omni'], ' m')} omni")
        for mode in ("omni", "directional"):
            paper = p_num["success_pct"][mode]
            ok = None if succ[mode] is None else abs(succ[mode] - paper) <= SUCCESS_TOLERANCE_PTS
            add(f"{mode.capitalize()} success matches the paper's {paper:g} % (±{SUCCESS_TOLERANCE_PTS:g} "
                "points)", ok, f"ours {_fmt(succ[mode], ' %', 2)}")
            lo, hi = p_num["mean_error_range_m"][mode]
            means = [s.mean_error_m for s in sums[mode]]
            if any(m is None for m in means) or not means:
                add(f"{mode.capitalize()} mean errors match the paper's {lo:.2f}–{hi:.2f} m "
                    f"(±{ERROR_TOLERANCE_M:g} m)", None, "a configuration has no success")
            else:
                ok = (min(means) >= lo - ERROR_TOLERANCE_M
                      and max(means) <= hi + ERROR_TOLERANCE_M)
                add(f"{mode.capitalize()} mean errors match the paper's {lo:.2f}–{hi:.2f} m "
                    f"(±{ERROR_TOLERANCE_M:g} m)", ok,
                    f"ours {min(means):.2f}–{max(means):.2f} m")

        # Omni failures on the periphery and in corners: pooled omni trials of the variant.
        omni = _select(rows, sensing="omni", planner=planner, estimator=estimator)
        if omni:
            outer, corner, med = periphery_split(world, [r.x for r in omni],
                                                 [r.y for r in omni])
            fail = np.array([not r.success for r in omni])
            (fo, no_, fi, ni), p, verdict = _failures_concentrated(fail, outer)
            add("Omni failures sit on the map's periphery", verdict,
                f"failure rate {fo}/{no_} within {med:.1f} m of the edge (outer half) vs "
                f"{fi}/{ni} further in; one-sided Fisher p = {_fmt(p, '', 3)}")
            (fc, nc, fr, nr), p, verdict = _failures_concentrated(fail, corner)
            add("Omni failures sit in the map's corners", verdict,
                f"failure rate {fc}/{nc} within {CORNER_RADIUS_M:g} m of a convex corner vs "
                f"{fr}/{nr} elsewhere; one-sided Fisher p = {_fmt(p, '', 3)}")

        for mode in ("omni", "directional"):
            means = {s.shapes: s.mean_error_m for s in sums[mode]}
            iqrs = {s.shapes: s.iqr_m for s in sums[mode]}
            tri = "tri,tri,tri,tri"
            low_m, low_i = _lowest(means, tri), _lowest(iqrs, tri)
            holds = None if low_m is None or low_i is None else (low_m and low_i)
            rank = ", ".join(f"{k} {_fmt(v, ' m')}" for k, v in
                             sorted(means.items(), key=lambda kv: (kv[1] is None, kv[1] or 0)))
            add(f"Triangular routes give the lowest and tightest errors ({mode})", holds,
                f"mean error {rank}; IQR tri {_fmt(iqrs.get(tri), ' m')}, lowest other "
                f"{_fmt(min((v for k, v in iqrs.items() if k != tri and v is not None), default=None), ' m')}")
        rates = {s.shapes: s.success_pct for s in sums["omni"]}
        add("Triangular routes give the lowest omni success",
            _lowest(rates, "tri,tri,tri,tri"),
            ", ".join(f"{k} {v:.0f} %" for k, v in rates.items()))

        f = fit_by.get(("omni",) + var)
        if f is None or not f.estimable:
            add("Omni: power raises and frequency lowers success, both p < 0.05", None,
                f"logistic fit not estimable: {f.reason if f else 'no data'}")
        else:
            ok = (f.coef["pt_dbm"] > 0 and f.p["pt_dbm"] < ALPHA and f.coef["f_ghz"] < 0
                  and f.p["f_ghz"] < ALPHA)
            add("Omni: power raises and frequency lowers success, both p < 0.05", ok,
                f"power {f.coef['pt_dbm']:+.4f} (p = {f.p['pt_dbm']:.3g}), frequency "
                f"{f.coef['f_ghz']:+.4f} (p = {f.p['f_ghz']:.3g}); paper +0.1207, −1.2744")
        f = fit_by.get(("directional",) + var)
        if f is None or not f.estimable:
            add("Directional: neither power nor frequency is significant", None,
                f"logistic fit not estimable: {f.reason if f else 'no data'}")
        else:
            ok = f.p["pt_dbm"] >= ALPHA and f.p["f_ghz"] >= ALPHA
            add("Directional: neither power nor frequency is significant", ok,
                f"power p = {f.p['pt_dbm']:.3g}, frequency p = {f.p['f_ghz']:.3g}")
    return out


# --------------------------------------------------------------------------- rendering


def _verdict(h: bool | None) -> str:
    return {True: "**holds**", False: "**does not hold**", None: "cannot tell"}[h]


def _table(header: Sequence[str], body: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return lines


def _pvalue(p: float) -> str:
    return "< 0.001" if p < 1e-3 else f"{p:.3f}"


def render_report(study: "PaperStudy", rows: Sequence["TrialRow"],
                  plan_info: Mapping[str, Mapping[str, Any]], timing: Timing,
                  world: Map) -> str:
    """The markdown text of ``report.md``."""
    from .paper import (FIGURE_NAMES, PLANNERS, RESULTS_NAME, SCENARIOS,  # noqa: PLC0415
                        planner_folder)
    from planner.plan import package_version  # noqa: PLC0415

    summaries = summarize(rows)
    fits = [fit_logit(rows, mode, planner, estimator) for mode in ("omni", "directional")
            for planner, estimator, _ in VARIANTS]
    found = findings(rows, summaries, fits, world)
    b = study.budgets
    n = study.trials
    sim = study.simulation()
    cmd = f"run-study paper --trials {n} --seed {study.seed}"
    defaults = type(b)()
    for name, value in b.as_dict().items():
        if value != getattr(defaults, name):
            cmd += f" --{name.replace('_', '-')} {value}"
    from .paper import DEFAULT_WEIGHTS  # noqa: PLC0415

    for config, w in study.weights.items():
        if tuple(w) != DEFAULT_WEIGHTS[config]:
            cmd += f" --weights {config}={','.join(f'{v:g}' for v in w)}"

    L: list[str] = []
    L += ["# Paper reproduction: Morris, Pelham and Hunt, *Spatially Intelligent Patrol "
          "Routes for Concealed Emitter Localization by Robot Swarms*", "",
          f"Written by `{cmd}` (emitter-patrol {package_version()}, PROTOCOL.md revision "
          f"{study.header()['protocol']}). Every number below comes from "
          f"[`{RESULTS_NAME}`]({RESULTS_NAME}) and the plans in `plans/`; the verdicts are "
          "computed from them by the rules stated with them.", ""]

    L += ["## Protocol in brief", "",
          f"- **Map**: the building outline of the authors' public prototype code, "
          f"{world.area:.0f} m², no obstacles (`examples/maps/paper.yaml`).",
          "- **Swarm**: 4 robots; configurations tri,tri,tri,tri, sq,sq,sq,sq, hex,hex,hex,hex "
          "and tri,tri,sq,hex; sensing omni, or two 8 dBi directional antennas at ±ψ: "
          "8 scenarios, one plan per scenario and planner.",
          f"- **Trials**: {n} per scenario. Emitter position uniform in the map, "
          "Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz; receiver noise σ = "
          f"{sim.noise_sigma_db:g} dB, sensitivity {sim.sensitivity_dbm:g} dBm; one traversal "
          "of each patrol, a reading every 0.1 m along edges and every 5° while turning.",
          f"- **Paired trials**: the {n} emitters are drawn once from the study seed and "
          "are the same in all 8 scenarios, for both planners and both estimators; both "
          "estimators localize the very same simulated log of a trial (the log's noise is "
          "seeded by seed, scenario, planner and trial).",
          "- **Planners**: `de` is differential evolution alone; `de+casadi` refines the same "
          "DE result with casadi/IPOPT (kept only if the exact objective improves). Both come "
          "from one DE run.",
          "- **Estimators**: `paper` is the raw maximum per edge (and per turn, directional), "
          "no line when the maximum is the first or last reading, ordinary least squares; "
          "`robust` is the project's default (model-fitted peaks, weighted lines, Huber WLS "
          "through cvxpy kept inside the map).",
          "- **Success**: at least two lines, and their least-squares point inside the map. "
          "Errors (distance from estimate to truth) are over successes; the share under "
          "2 m is over all trials, so a failure counts against it.", ""]

    L += ["## Setup: seeds, weights, budgets, run time", ""]
    L += _table(["setting", "value"], [
        ["study seed (DE, refinement point set, emitters, log noise)", str(study.seed)],
        ["trials per scenario", str(n)],
        ["DE generations, omni / directional (stop after 150 stalled)",
         f"{b.maxiter_omni} / {b.maxiter_directional}"],
        ["DE population", str(b.popsize)],
        ["casadi refinement: Sobol points, IPOPT iterations",
         f"{b.refine_points}, {b.refine_maxiter}"],
        ["robot clearance from walls", "0.5 m"],
    ])
    L += ["", "Weights w1..w4 of `f = −w1·α + w2·β − w3·γ − w4·δ + η`, per shape "
          "configuration. The paper tuned them by hand per configuration (\"within 1.0 to "
          "5.0\") and did not publish them; the defaults here are plan-routes' 2, 1, 1, 0.25.",
          ""]
    L += _table(["configuration", "w1", "w2", "w3", "w4"],
                [[c, *(f"{v:g}" for v in w)] for c, w in study.weights.items()])
    total_plan = sum(timing.plan_seconds.values())
    L += ["", f"Run time: planning took {total_plan:.0f} s of task time "
          f"({', '.join(f'{k} {v:.0f} s' for k, v in timing.plan_seconds.items())}); the "
          f"{len(rows) // 2} trial tasks (each one log localized by both estimators) took "
          f"{timing.trial_seconds:.0f} s of task time. This invocation ran "
          f"{timing.tasks_run} tasks and found {timing.tasks_resumed} already stored, with "
          f"{timing.workers} worker process(es), in {timing.wall_seconds:.0f} s wall time "
          "(figures and report excluded).", ""]

    L += ["## Plans", "",
          "Exact metrics of each plan (`plans/<scenario>/<de|de_casadi>/plan.yaml`). "
          "η > 0 means a route comes closer than the clearance to a wall or leaves the map.",
          ""]
    body = []
    infeasible = []
    for s in SCENARIOS:
        info = plan_info[s.name]
        for planner in PLANNERS:
            m = info["plans"][planner]["metrics"]
            if m["eta"] > 0:
                infeasible.append(f"{s.name} ({planner}, η = {m['eta']:.1f})")
            body.append([s.name, planner, f"{m['f']:.4f}", f"{m['alpha']:.3f}",
                         f"{m['tau']:.3f}", f"{m['eta']:.3g}",
                         str(info["generations"]) if planner == "de" else info["refine_status"],
                         f"[plan.yaml](plans/{s.name}/{planner_folder(planner)}/plan.yaml)"])
    L += _table(["scenario", "planner", "f", "α", "τ", "η", "DE generations / IPOPT status",
                 "file"], body)

    L += ["", "## Results per scenario and variant", "",
          f"{n} trials per row. Errors over successful fixes.", ""]
    L += _table(["scenario", "planner", "estimator", "success", "mean error", "median error",
                 "error < 2 m"],
                [[s.scenario, s.planner, s.estimator, f"{s.success_pct:.0f} %",
                  _fmt(s.mean_error_m, " m"), _fmt(s.median_error_m, " m"),
                  f"{s.under_2m_pct:.0f} %"] for s in summaries])

    L += ["", "## The paper's numbers beside ours", "",
          "Success averaged over the 4 configurations; mean error as the range over the 4 "
          "configurations.", ""]
    head = ["figure", "paper"] + [v[2] for v in VARIANTS]
    body = []
    for mode in ("omni", "directional"):
        cells = []
        for planner, estimator, _ in VARIANTS:
            ss = [s for s in summaries if s.sensing == mode and s.planner == planner
                  and s.estimator == estimator]
            cells.append(_fmt(_mean([s.success_pct for s in ss]), " %"))
        body.append([f"success rate, {mode}", f"{PAPER_NUMBERS['success_pct'][mode]:.2f} %",
                     *cells])
    for mode in ("omni", "directional"):
        cells = []
        for planner, estimator, _ in VARIANTS:
            ms = [s.mean_error_m for s in summaries if s.sensing == mode
                  and s.planner == planner and s.estimator == estimator]
            cells.append("—" if any(m is None for m in ms) or not ms
                         else f"{min(ms):.2f}–{max(ms):.2f} m")
        lo, hi = PAPER_NUMBERS["mean_error_range_m"][mode]
        body.append([f"mean error, {mode}", f"{lo:.2f}–{hi:.2f} m", *cells])
    fit_by = {(f.sensing, f.planner, f.estimator): f for f in fits}
    for mode, paper_text in (("omni", "power +0.1207, frequency −1.2744, both p < 0.05"),
                             ("directional", "neither significant")):
        cells = []
        for planner, estimator, _ in VARIANTS:
            f = fit_by[(mode, planner, estimator)]
            cells.append(f"not estimable ({f.reason})" if not f.estimable else
                         f"power {f.coef['pt_dbm']:+.4f} (p {_pvalue(f.p['pt_dbm'])}), "
                         f"frequency {f.coef['f_ghz']:+.4f} (p {_pvalue(f.p['f_ghz'])})")
        body.append([f"logistic regression, {mode}", paper_text, *cells])
    L += _table(head, body)

    L += ["", "## Logistic regression of success", "",
          "statsmodels `Logit`: success ~ const + Pt (dBm) + f (GHz), per sensing mode, the "
          f"4 configurations pooled ({4 * n} trials per fit). p-values are Wald tests.", ""]
    body = []
    for f in fits:
        label = [f.sensing, f.planner, f.estimator, f"{f.successes}/{f.n}"]
        if not f.estimable:
            body.append(label + ["—", "not estimable", f.reason or "", ""])
            continue
        for term in TERMS:
            name = {"const": "const", "pt_dbm": "power (per dBm)",
                    "f_ghz": "frequency (per GHz)"}[term]
            body.append(label + [name, f"{f.coef[term]:+.4f}", f"{f.se[term]:.4f}",
                                 _pvalue(f.p[term])])
            label = ["", "", "", ""]
    L += _table(["sensing", "planner", "estimator", "successes", "term", "coefficient",
                 "std. error", "p-value"], body)

    L += ["", "## Which of the paper's findings hold here", "",
          f"Rules: a comparison holds when the stated order is strict; \"matches\" allows "
          f"±{SUCCESS_TOLERANCE_PTS:g} points of success or ±{ERROR_TOLERANCE_M:g} m on the "
          f"error range; the periphery and corner findings need a one-sided Fisher exact test "
          f"at p < {ALPHA:g} (outer half = the half of the emitters nearest the map's edge; "
          f"corner = within {CORNER_RADIUS_M:g} m of a convex corner of the outline); "
          "\"tightest\" is the smallest interquartile range of the errors.", ""]
    claims = list(dict.fromkeys(f.claim for f in found))
    verdict = {(f.claim, f.variant): f.holds for f in found}
    short = {True: "holds", False: "does not hold", None: "cannot tell"}
    L += _table(["finding", *(v[2] for v in VARIANTS)],
                [[c, *(short[verdict[(c, (p, e))]] for p, e, _ in VARIANTS)] for c in claims])
    L += ["", "The evidence behind each verdict, per variant:", ""]
    for planner, estimator, name in VARIANTS:
        body = [[c, _verdict(f.holds), f.evidence] for c in claims for f in found
                if f.claim == c and f.variant == (planner, estimator)]
        held = sum(f.holds is True for f in found if f.variant == (planner, estimator))
        L += ["<details>", f"<summary><b>{name}</b>: {held} of {len(body)} hold</summary>", ""]
        L += _table(["finding", "verdict", "evidence"], body)
        L += ["", "</details>", ""]

    L += ["## Where our numbers differ, and why that may be", ""]
    for variant, name in ((("de", "paper"), "the paper's method (DE plans, paper estimator)"),
                          (("de+casadi", "robust"), "ours (DE+casadi plans, robust estimator)")):
        diffs = [f for f in found if f.holds is False and f.variant == variant]
        undecided = [f for f in found if f.holds is None and f.variant == variant]
        if diffs:
            L += [f"Findings that do not hold for {name}:", ""]
            L += [f"- {f.claim}: {f.evidence}." for f in diffs]
            L += [""]
        else:
            L += [f"Every decidable finding holds for {name}.", ""]
        if undecided:
            L += [f"Not decidable for {name}: "
                  + "; ".join(f"{f.claim} ({f.evidence})" for f in undecided) + ".", ""]
    L += ["What differs between the paper's set-up and this one, any of which may move the "
          "numbers:", "",
          "- **Map**: the protocol takes the building outline of the authors' public "
          "prototype code; the paper does not state its map, so it may not be the same.",
          "- **Weights**: the paper hand-tuned w1..w4 per configuration and did not publish "
          "them; here they are " + "; ".join(
              f"{c}: {','.join(f'{v:g}' for v in w)}" for c, w in study.weights.items())
          + ". Other weights give other routes, and success depends on coverage.",
          f"- **Planner budget**: {b.maxiter_directional} DE generations for directional "
          f"plans and {b.maxiter_omni} for omni (population {b.popsize}); the paper's budget "
          "is not stated."]
    if infeasible:
        L += ["- **Plans that break the clearance or leave the map** (η > 0): "
              + ", ".join(infeasible) + ". Robots on such routes read from outside the "
              "map's usable area, which a real deployment could not do."]
    L += ["- **Estimator details**: the `paper` estimator follows the paper's text (raw "
          "maximum, no line at a first or last reading, OLS); choices the text leaves "
          "open (how turns are split into readings, ties) are ours.",
          "- **Sampling**: with " + f"{4 * n}" + " trials per sensing mode, a success rate "
          "near 80 % has a binomial standard error of about "
          f"{100 * math.sqrt(0.8 * 0.2 / (4 * n)):.1f} points, and one scenario's "
          f"(n = {n}) about {100 * math.sqrt(0.8 * 0.2 / n):.1f} points; small differences "
          "from the paper's numbers are within chance.",
          "- **Sampling and sensitivity**: PROTOCOL.md fixes a reading every 0.1 m along "
          "edges and every 5° while turning, and drops readings below −30 dBm; the paper uses "
          "−30 dBm for its sensing range but does not state how often its robots read.",
          "- **Noise model**: zero-mean Gaussian noise of 0.5 dB standard deviation per "
          "reading in free space, as the paper states; neither models multipath.", ""]

    L += ["## Figures", ""]
    captions = {
        "fig1_routes.png": "Fig. 1: routes of the 8 scenarios (DE+casadi plans) with the "
                           "trial emitters, marked by success of the robust estimator.",
        "fig2_error.png": "Fig. 2: error distributions per scenario and estimator, and "
                          "success rate per scenario (DE+casadi plans).",
        "fig3_power_freq.png": "Fig. 3: success against power and frequency with the "
                               "logistic fits, per sensing mode (DE+casadi plans).",
        "fig4_fail_heatmap.png": "Fig. 4: share of omni trials that fail, on a 20×20 grid "
                                 "over the map (all 4 omni configurations, DE+casadi plans).",
    }
    for name in FIGURE_NAMES:
        L += [f"![{captions[name]}]({name})", "", f"*{captions[name]}*", ""]
    return "\n".join(L)


def write_report(path: str | Path, study: "PaperStudy", rows: Sequence["TrialRow"],
                 plan_info: Mapping[str, Mapping[str, Any]], timing: Timing,
                 world: Map) -> Path:
    """Write ``report.md`` atomically (see :func:`render_report`)."""
    return atomic_write_text(path, render_report(study, rows, plan_info, timing, world))
