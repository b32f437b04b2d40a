"""``report.md`` of the paper study, written from its numbers.

The report holds tables, the paper's numbers beside ours, the logistic regression, and
which of the paper's findings hold, each decided from the numbers.  Everything here is a
function of the trial rows (:class:`studies.paper.spec.TrialRow`), the stored plan records
and the study settings; the only prose written unconditionally is the description of the
protocol and of the rules by which a finding is judged (:mod:`studies.paper.findings`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from geometry import Map
from geometry.atomic import atomic_write_text
from planner.design import DEFAULT_WEIGHTS
from planner.plan import package_version

from .findings import (ALPHA, CORNER_RADIUS_M, ERROR_TOLERANCE_M, SUCCESS_TOLERANCE_PTS, Finding,
                       findings, fmt, mean_or_none)
from .spec import (FIGURE_NAMES, PAPER_NUMBERS, PLANNERS, RESULTS_NAME, SCENARIOS, VARIANTS,
                   PaperStudy, TrialRow, planner_folder)
from .stats import TERMS, LogitFit, Summary, fit_logit, summarize

__all__ = ["Timing", "render_report", "write_report"]


@dataclass(frozen=True)
class Timing:
    """Run times for the report (never in results.csv)."""

    plan_seconds: Mapping[str, float]
    trial_seconds: float
    wall_seconds: float
    workers: int
    tasks_run: int
    tasks_resumed: int


# --------------------------------------------------------------------------- helpers


def _verdict(h: bool | None) -> str:
    return {True: "**holds**", False: "**does not hold**", None: "cannot tell"}[h]


def _table(header: Sequence[str], body: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return lines


def _pvalue(p: float) -> str:
    return "< 0.001" if p < 1e-3 else f"{p:.3f}"


def _command(study: PaperStudy) -> str:
    """The ``run-study paper`` command line that gives this study (defaults left out)."""
    b = study.budgets
    cmd = f"run-study paper --trials {study.trials} --seed {study.seed}"
    defaults = type(b)()
    for name, value in b.as_dict().items():
        if value != getattr(defaults, name):
            cmd += f" --{name.replace('_', '-')} {value}"
    for config, w in study.weights.items():
        if tuple(w) != DEFAULT_WEIGHTS:
            cmd += f" --weights {config}={','.join(f'{v:g}' for v in w)}"
    return cmd


# --------------------------------------------------------------------------- sections


def _title(study: PaperStudy) -> list[str]:
    """The title, and the command and version that wrote the report."""
    cmd = _command(study)
    L: list[str] = []
    L += ["# Paper reproduction: Morris, Pelham and Hunt, *Spatially Intelligent Patrol "
          "Routes for Concealed Emitter Localization by Robot Swarms*", "",
          f"Written by `{cmd}` (emitter-patrol {package_version()}, protocol "
          f"revision {study.header()['protocol']}, docs/protocol.md). Every number below "
          f"comes from [`{RESULTS_NAME}`]({RESULTS_NAME}) and the plans in `plans/`; the verdicts are "
          "computed from them by the rules stated with them.", ""]
    return L


def _protocol(study: PaperStudy, world: Map) -> list[str]:
    """The protocol in brief: map, swarm, trials, pairing, planners, estimators, success."""
    n = study.trials
    sim = study.simulation()
    L: list[str] = []
    L += ["## Protocol in brief", "",
          f"- **Map**: the building outline of the authors' public prototype code, "
          f"{world.area:.0f} m², no obstacles (`examples/maps/paper.yaml`).",
          "- **Swarm**: 4 robots; configurations tri,tri,tri,tri, sq,sq,sq,sq, hex,hex,hex,hex "
          "and tri,tri,sq,hex; sensing omni, or two 8 dBi directional antennas at ±ψ: "
          "8 scenarios, one plan per scenario and planner.",
          f"- **Trials**: {n} per scenario. Emitter position uniform in the map, "
          "Pt ~ U[20, 30] dBm, f ~ U[0.4, 2.4] GHz; receiver noise σ = "
          f"{sim.noise_sigma_db:g} dB, sensitivity {sim.sensitivity_dbm:g} dBm; one traversal "
          "of each patrol, a reading every 0.1 m along edges and every 5° while turning."
          + ("" if study.raytrace is None else
             f" **Ray-traced logs** (Sionna RT, docs/model.md): walls, floor, depth "
             f"{study.raytrace.max_depth}, {study.raytrace.samples_per_src} rays, emitter "
             f"{study.raytrace.emitter_height_m:g} m and antennas "
             f"{study.raytrace.antenna_height_m:g} m above the floor."),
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
    return L


def _setup(study: PaperStudy, rows: Sequence[TrialRow], timing: Timing) -> list[str]:
    """Seeds, budgets, weights and run times."""
    b = study.budgets
    n = study.trials
    L: list[str] = []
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
    return L


def _plans(plan_info: Mapping[str, Mapping[str, Any]]) -> tuple[list[str], list[str]]:
    """The plans' metrics table, and the plans that break the clearance (η > 0)."""
    L: list[str] = []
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
    return L, infeasible


def _results(study: PaperStudy, summaries: Sequence[Summary]) -> list[str]:
    """Success and errors per scenario and variant."""
    n = study.trials
    L: list[str] = []
    L += ["", "## Results per scenario and variant", "",
          f"{n} trials per row. Errors over successful fixes.", ""]
    L += _table(["scenario", "planner", "estimator", "success", "mean error", "median error",
                 "error < 2 m"],
                [[s.scenario, s.planner, s.estimator, f"{s.success_pct:.0f} %",
                  fmt(s.mean_error_m, " m"), fmt(s.median_error_m, " m"),
                  f"{s.under_2m_pct:.0f} %"] for s in summaries])
    return L


def _beside_paper(summaries: Sequence[Summary], fits: Sequence[LogitFit]) -> list[str]:
    """The paper's numbers beside ours, per variant."""
    L: list[str] = []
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
            cells.append(fmt(mean_or_none([s.success_pct for s in ss]), " %"))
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
    return L


def _logit(study: PaperStudy, fits: Sequence[LogitFit]) -> list[str]:
    """The logistic regressions, term by term."""
    n = study.trials
    L: list[str] = []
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
    return L


def _verdicts(found: Sequence[Finding]) -> list[str]:
    """Which findings hold per variant, and the evidence behind each verdict."""
    L: list[str] = []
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
    return L


def _differences(study: PaperStudy, found: Sequence[Finding],
                 infeasible: Sequence[str]) -> list[str]:
    """The findings that do not hold for two variants, and what differs from the paper."""
    b = study.budgets
    n = study.trials
    L: list[str] = []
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
          "- **Sampling and sensitivity**: the protocol fixes a reading every 0.1 m along "
          "edges and every 5° while turning, and drops readings below −30 dBm; the paper uses "
          "−30 dBm for its sensing range but does not state how often its robots read.",
          "- **Noise model**: zero-mean Gaussian noise of 0.5 dB standard deviation per "
          "reading in free space, as the paper states; neither models multipath.", ""]
    return L


def _figures() -> list[str]:
    """The four figures with their captions."""
    L: list[str] = []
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
    return L

# --------------------------------------------------------------------------- the report


def render_report(study: PaperStudy, rows: Sequence[TrialRow],
                  plan_info: Mapping[str, Mapping[str, Any]], timing: Timing,
                  world: Map) -> str:
    """The markdown text of ``report.md``.

    Parameters
    ----------
    study
        The study's settings.
    rows
        Its trial rows (:func:`studies.paper.results.trial_rows`).
    plan_info
        The stored plan task of each scenario (metrics, generations, refinement status).
    timing
        Run times.
    world
        The paper's map.
    """
    summaries = summarize(rows)
    fits = [fit_logit(rows, mode, planner, estimator) for mode in ("omni", "directional")
            for planner, estimator, _ in VARIANTS]
    found = findings(rows, summaries, fits, world)
    plans, infeasible = _plans(plan_info)
    L = [*_title(study), *_protocol(study, world), *_setup(study, rows, timing), *plans,
         *_results(study, summaries), *_beside_paper(summaries, fits), *_logit(study, fits),
         *_verdicts(found), *_differences(study, found, infeasible), *_figures()]
    return "\n".join(L)


def write_report(path: str | Path, study: PaperStudy, rows: Sequence[TrialRow],
                 plan_info: Mapping[str, Mapping[str, Any]], timing: Timing,
                 world: Map) -> Path:
    """Write ``report.md`` atomically (see :func:`render_report`)."""
    return atomic_write_text(path, render_report(study, rows, plan_info, timing, world))
