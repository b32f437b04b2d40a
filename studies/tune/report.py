"""``tune.md``, ``trials.csv`` and the best plan: what a tune study found, for people.

Written into ``--out``:

- ``trials.csv``: every trial of the study (finished, failed, running), by trial number;
- ``tune.md``: the setup, the objective, the best weights, the top trials, the weights'
  importances, the figures, the best plan and the commands that reproduce them;
- ``history.png``, ``importances.png``, ``slices.png`` (:mod:`studies.tune.figure`);
- ``best/plan.yaml`` and ``best/routes.png``: the best trial's best seed, written from the
  plan text its task stored (no planning again).

Importances are Optuna's PED-ANOVA (:class:`optuna.importance.PedAnovaImportanceEvaluator`,
named explicitly: fANOVA, the default before Optuna 5, needs scikit-learn), over the
finished trials' values.  Every file is written atomically.
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import optuna
from optuna.study import Study

from geometry.atomic import atomic_write_text

from ..sweep import CRITERION, SweepRow, row_rank
from ..sweep.report import write_best
from ..sweep.results import csv_float
from .figure import draw_history, draw_importances, draw_slices
from .spec import (BEST_DIR, CSV_COLUMNS, CSV_NAME, FIGURE_NAMES, PARAMS, REPORT_NAME, TuneRow,
                   TuneSpec)

__all__ = ["EVALUATOR", "importances", "trials_csv_text", "write_report", "write_trials_csv"]

#: How tune.md names the importance evaluator.
EVALUATOR = "PED-ANOVA"
#: Top trials listed in tune.md.
TOP_ROWS = 10
#: Finished trials below which no importance is computed.
MIN_IMPORTANCE_TRIALS = 4


def trials_csv_text(rows: Sequence[TuneRow]) -> str:
    """trials.csv: one line per trial, by number; empty fields where a trial has none."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in sorted(rows, key=lambda r: r.number):
        w = r.weights or (None,) * 4
        writer.writerow([r.number, r.state, *(csv_float(v) for v in w),
                         *(csv_float(v) for v in (r.value, r.success_rate, r.mean_error_m, r.tau)),
                         "" if r.infeasible is None else r.infeasible, csv_float(r.f),
                         "" if r.plan_seconds is None else f"{r.plan_seconds:.3f}", r.note])
    return buf.getvalue()


def write_trials_csv(rows: Sequence[TuneRow], path: str | Path) -> Path:
    """Write :func:`trials_csv_text` atomically."""
    return atomic_write_text(path, trials_csv_text(rows))


def importances(study: Study) -> dict[str, float] | None:
    """PED-ANOVA importance of each weight over the finished trials (None: too few)."""
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < MIN_IMPORTANCE_TRIALS:
        return None
    evaluator = optuna.importance.PedAnovaImportanceEvaluator()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # experimental-feature notices
            got = optuna.importance.get_param_importances(study, evaluator=evaluator,
                                                          params=list(PARAMS))
    except (ValueError, RuntimeError, ZeroDivisionError):
        return None  # e.g. every finished trial has the same value: nothing to tell apart
    values = {n: float(got.get(n, 0.0)) for n in PARAMS}
    return values if all(math.isfinite(v) for v in values.values()) else None


def _w(weights: Sequence[float] | None) -> str:
    return "–" if weights is None else ", ".join(csv_float(v) for v in weights)


def _err(v: float | None) -> str:
    return "–" if v is None else f"{v:.3f}"


def _setup_lines(spec: TuneSpec, rows: Sequence[TuneRow], storage: str) -> list[str]:
    p = spec.problem
    done = [r for r in rows if r.done]
    failed = [r for r in rows if r.state == "FAIL"]
    return [
        "# Weight tuning",
        "",
        f"Map: {p.world.source or 'map'} ({p.world.area:.1f} m² free); shapes "
        f"{','.join(p.shapes)}; antenna {p.sensing.antenna} (S_R = {p.sensing.range_m:.2f} m); "
        f"clearance {p.clearance:g} m.",
        f"Sampler: {'multivariate TPE' if spec.sampler == 'tpe' else 'CMA-ES'} (Optuna "
        f"{optuna.__version__}), seed {spec.seed}, over w1..w4 in [0, 10]. {len(done)} "
        f"finished trials ({len(failed)} failed or given up, listed in "
        f"[{CSV_NAME}]({CSV_NAME})). Each trial: the sweep's task for seed(s) "
        f"{', '.join(map(str, p.seeds))}: DE (maxiter {p.maxiter}, popsize {p.popsize})"
        + (" + casadi" if p.refine == "casadi" else ", no refinement")
        + f", then {p.trials} simulated emitters localized with the robust estimator.",
        f"Storage: `{storage}` (study `tune`).",
        "",
        "## Objective",
        "",
        CRITERION,
        "",
        "A trial's value is that order as one number to minimize (`summary_score`): the "
        "count of plans breaking the clearance, plus half the miss rate, plus terms for "
        "error and tau each smaller than one step of the term before.",
        "",
    ]


def _ranking_lines(done: Sequence[TuneRow], imp: dict[str, float] | None) -> list[str]:
    best = done[0]
    lines = [
        "## Best weights",
        "",
        f"**w = ({_w(best.weights)})** (trial {best.number}): success "
        f"{best.success_rate:.1%}, mean error {_err(best.mean_error_m)} m, tau "
        f"{best.tau:.3f}" + (f", {best.infeasible} plan(s) breaking the clearance"
                             if best.infeasible else "") + ".",
        "",
        f"## Top {min(TOP_ROWS, len(done))} of {len(done)} trials",
        "",
        "| rank | trial | w1 | w2 | w3 | w4 | success | mean error (m) | tau | eta > 0 | value |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, r in enumerate(done[:TOP_ROWS], start=1):
        lines.append(f"| {k} | {r.number} | " + " | ".join(f"{v:.3f}" for v in r.weights or ())
                     + f" | {r.success_rate:.1%} | {_err(r.mean_error_m)} | {r.tau:.3f} | "
                     f"{r.infeasible} | {r.value:.6f} |")
    lines += ["", "## Weight importances", ""]
    if imp is None:
        lines.append(f"Too few finished trials (under {MIN_IMPORTANCE_TRIALS}) to rank them.")
    else:
        lines += [f"{EVALUATOR} (Optuna's `PedAnovaImportanceEvaluator`): how much each "
                  "weight decides whether a trial is among the better ones.", "",
                  "| weight | importance |", "|---|---|"]
        lines += [f"| {n} | {imp[n]:.3f} |" for n in PARAMS]
    lines += ["", "![optimisation history](history.png)", "",
              "![weight importances](importances.png)", "", "![slices](slices.png)", ""]
    return lines


def _best_task(spec: TuneSpec, study: Study, number: int) -> SweepRow:
    trial = study.get_trials(deepcopy=False)[number]  # numbers are 0, 1, ... in order
    sweep = spec.task_spec(tuple(trial.params[n] for n in PARAMS))  # type: ignore[arg-type]
    rows = [SweepRow.from_record(k, v) for k, v in zip(sweep.keys(),
                                                        trial.user_attrs["result"]["tasks"])]
    return min(rows, key=row_rank)


def _reproduce_lines(spec: TuneSpec, best: TuneRow, task: SweepRow, command: str,
                     map_arg: str | None) -> list[str]:
    p = spec.problem
    grid = ",".join(f"{n}={csv_float(v)}" for n, v in zip(PARAMS, best.weights or ()))
    sweep = (f"run-study sweep{'' if map_arg is None else f' --map {map_arg}'} --shapes "
             f"{','.join(p.shapes)} --antenna {p.sensing.antenna} --grid \"{grid}\" --seeds "
             f"{len(p.seeds)} --trials {p.trials} --maxiter {p.maxiter} --popsize "
             f"{p.popsize} --refine {p.refine} --out tuned-check")
    return [
        "## The best plan",
        "",
        f"Weights ({_w(task.weights)}), seed {task.seed}: f = {task.f:.4f}, tau = "
        f"{task.tau:.3f}, eta = {task.eta:.3g}; success {task.successes}/{task.trials}, mean "
        f"error {_err(task.mean_error_m)} m. Plan file: "
        f"[{BEST_DIR}/plan.yaml]({BEST_DIR}/plan.yaml).",
        "",
        f"![routes of the best plan]({BEST_DIR}/routes.png)",
        "",
        "## How to reproduce",
        "",
        "The study (a rerun with the same storage resumes it; another process with the same "
        "`--storage` joins it):",
        "",
        f"    {command}",
        "",
        "The best weights alone, the same task (plans and trials equal to the last digit):",
        "",
        f"    {sweep}",
        "",
    ]


def write_report(spec: TuneSpec, study: Study, rows: Sequence[TuneRow], out: str | Path, *,
                 command: str, storage: str, map_arg: str | None = None) -> list[Path]:
    """Write trials.csv, tune.md, the three figures and best/ into ``out``.

    Parameters
    ----------
    spec, study
        The tune study and its Optuna study.
    rows
        Its trials (:func:`studies.tune.run.study_rows`), at least one finished.
    out
        The output folder.
    command
        The command line that runs the study (shown under "How to reproduce").
    storage
        The storage URL, as tune.md names it.
    map_arg
        The ``--map`` given (None: the paper's map).

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out)
    done = sorted((r for r in rows if r.done), key=lambda r: (r.value, r.number))
    if not done:
        raise ValueError("a tune report needs at least one finished trial")
    imp = importances(study)
    written = [write_trials_csv(rows, out / CSV_NAME),
               draw_history(rows, out / FIGURE_NAMES[0]),
               draw_importances(imp, out / FIGURE_NAMES[1], evaluator=EVALUATOR),
               draw_slices(rows, out / FIGURE_NAMES[2])]
    task = _best_task(spec, study, done[0].number)
    written += list(write_best(task, out / BEST_DIR))
    lines = [*_setup_lines(spec, rows, storage), *_ranking_lines(done, imp),
             *_reproduce_lines(spec, done[0], task, command, map_arg)]
    written.append(atomic_write_text(out / REPORT_NAME, "\n".join(lines)))
    return written
