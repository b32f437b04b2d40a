"""``sweep.md``: what a weight sweep found, for people.

Written into ``--out`` beside ``sweep.csv``:

- ``sweep.md``: the ranking criterion, the best weight vector, a table of the top weight
  vectors (averaged over seeds), the rank correlation of each weight with success and
  error, the figure, and the best plan;
- ``sweep.png``: success rate (top row) and mean error (bottom row) against each of
  w1..w4, one point per task and a line through the mean per value (per bin for samples);
- ``best/plan.yaml`` and ``best/routes.png``: the best task's plan, written from the text
  the task stored (no planning again).

Figures use a bare :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot state)
and every file is written atomically.
"""

from __future__ import annotations

import io
import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from geometry.atomic import atomic_write_bytes, atomic_write_text
from geometry.planfile import load_plan
from objectives import Metrics
from planner.figure import draw_plan
from planner.plan import Plan, RobotPlan

from .results import CRITERION, WeightSummary, row_rank, summarize
from .spec import BEST_DIR, CSV_NAME, FIGURE_NAME, REPORT_NAME, SweepRow, SweepSpec

__all__ = ["CRITERION", "WeightSummary", "draw_sweep", "summarize", "write_best", "write_report"]

# CRITERION, WeightSummary and summarize live in .results (the ranking, without
# matplotlib); they stay importable from here.

#: Top weight vectors listed in sweep.md.
TOP_ROWS = 10
#: Distinct values of a weight up to which the figure draws a mean per value (a grid axis);
#: beyond it (samples) the values are binned.
MAX_LEVELS = 12
BINS = 8

# --------------------------------------------------------------------------- figure


def _trend(x: np.ndarray, y: np.ndarray, vectors: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean of y per distinct x when x is a grid axis, else per equal-width bin of x.

    A grid axis has few values, each shared by several weight vectors; a sampled weight
    has one value per vector, and a "mean per value" would only redraw the points.
    """
    if x.size == 0:
        return x, y
    levels = np.unique(x)
    if levels.size <= MAX_LEVELS and levels.size < vectors:
        return levels, np.array([y[x == v].mean() for v in levels])
    edges = np.linspace(x.min(), x.max(), BINS + 1)
    idx = np.clip(np.digitize(x, edges[1:-1]), 0, BINS - 1)
    keep = [k for k in range(BINS) if np.any(idx == k)]
    centres = 0.5 * (edges[:-1] + edges[1:])
    return centres[keep], np.array([y[idx == k].mean() for k in keep])


def draw_sweep(rows: Sequence[SweepRow], path: str | Path, *, dpi: int = 120) -> Path:
    """Success rate and mean error against each weight (2 x 4 panels), as a PNG."""
    w = np.array([r.weights for r in rows], dtype=float).reshape(-1, 4)
    success = np.array([r.success_rate for r in rows], dtype=float)
    error = np.array([math.nan if r.mean_error_m is None else r.mean_error_m for r in rows],
                     dtype=float)
    vectors = len({r.weights for r in rows})
    fig = Figure(figsize=(13.0, 6.0), dpi=dpi)
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 4, sharey="row", squeeze=False)
    for k in range(4):
        x = w[:, k]
        for row, (y, label, colour) in enumerate(((success, "success rate", "C0"),
                                                  (error, "mean error (m)", "C3"))):
            ax = axes[row][k]
            ok = np.isfinite(y)
            ax.scatter(x[ok], y[ok], s=14, alpha=0.45, color=colour, edgecolors="none")
            tx, ty = _trend(x[ok], y[ok], vectors)
            if tx.size > 1:
                ax.plot(tx, ty, color=colour, linewidth=1.8)
            if np.unique(x).size <= 1:
                ax.text(0.5, 0.92, "not varied", transform=ax.transAxes, ha="center",
                        fontsize=8, color="0.4")
            ax.grid(True, linewidth=0.3, alpha=0.5)
            if k == 0:
                ax.set_ylabel(label)
            if row == 1:
                ax.set_xlabel(f"w{k + 1}")
    axes[0][0].set_ylim(-0.03, 1.03)
    fig.suptitle("Each task: success rate (top) and mean error over successes (bottom); "
                 "line: mean per value or bin", fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())


# --------------------------------------------------------------------------- best plan


def write_best(row: SweepRow, folder: Path) -> tuple[Path, Path]:
    """Write a task's plan (``plan.yaml``, from the text it stored) and ``routes.png`` into
    ``folder``."""
    plan_path = atomic_write_text(folder / "plan.yaml", row.plan_yaml)
    pf = load_plan(plan_path)
    robots = tuple(RobotPlan(i, p, o) for i, p, o in
                   zip(pf.robot_ids, pf.patrols, pf.antenna_offsets))
    metrics = Metrics(alpha=row.alpha, beta=row.beta, gamma=row.gamma, delta=row.delta,
                      eta=row.eta, tau=row.tau, f=row.f)
    plan = Plan(pf.world, pf.sensing, row.weights, metrics, robots, row.seed)
    png = draw_plan(plan, folder / "routes.png")
    return plan_path, png


# --------------------------------------------------------------------------- sweep.md


def _spearman(x: np.ndarray, y: np.ndarray) -> str:
    ok = np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return "–"
    # scipy.stats takes about a second to import; only the report needs it.
    from scipy.stats import spearmanr  # noqa: PLC0415

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rho = float(spearmanr(x, y).statistic)
    return "–" if not math.isfinite(rho) else f"{rho:+.2f}"


def _w(weights: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in weights)


def _err(v: float | None) -> str:
    return "–" if v is None else f"{v:.3f}"


def _setup_lines(spec: SweepSpec, rows: Sequence[SweepRow], csv_name: str) -> list[str]:
    """The title and what the sweep ran."""
    s = spec.sensing
    seconds = np.array([r.plan_seconds for r in rows])
    return [
        "# Weight sweep",
        "",
        f"Map: {spec.world.source or 'map'} ({spec.world.area:.1f} m² free); shapes "
        f"{','.join(spec.shapes)}; antenna {s.antenna} (S_R = {s.range_m:.2f} m); "
        f"clearance {spec.clearance:g} m.",
        f"{len(spec.weights)} weight vectors × {len(spec.seeds)} seed(s) = "
        f"{len(spec.weights) * len(spec.seeds)} tasks ({len(rows)} finished). Each: DE "
        f"(maxiter {spec.maxiter}, popsize {spec.popsize})"
        + (" + casadi" if spec.refine == "casadi" else ", no refinement")
        + f", then {spec.trials} "
        "simulated emitters localized with the robust estimator (the same emitters for "
        "every weight vector of a seed).",
        f"Planning took {np.median(seconds):.2f} s per task (median; "
        f"{seconds.min():.2f}–{seconds.max():.2f} s). All rows: [{csv_name}]({csv_name}).",
        "",
    ]


def _ranking_lines(summaries: Sequence[WeightSummary]) -> list[str]:
    """The criterion, the best weight vector and the table of the top ones."""
    best = summaries[0]
    lines = [
        "## Best weights",
        "",
        CRITERION,
        "",
        f"**w = ({_w(best.weights)})**: success {best.success_rate:.1%} over "
        f"{best.seeds} seed(s), mean error {_err(best.mean_error_m)} m, tau {best.tau:.3f}"
        + (f", {best.infeasible} plan(s) breaking the clearance" if best.infeasible else "")
        + ".",
        "",
        f"## Top {min(TOP_ROWS, len(summaries))} of {len(summaries)} weight vectors",
        "",
        "| rank | w1 | w2 | w3 | w4 | seeds | success | mean error (m) | tau | mean f | eta > 0 |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for k, sm in enumerate(summaries[:TOP_ROWS], start=1):
        lines.append(f"| {k} | " + " | ".join(f"{v:g}" for v in sm.weights)
                     + f" | {sm.seeds} | {sm.success_rate:.1%} | {_err(sm.mean_error_m)} | "
                     f"{sm.tau:.3f} | {sm.f:.4f} | {sm.infeasible} |")
    return lines


def _correlation_lines(rows: Sequence[SweepRow]) -> list[str]:
    """The figure, and each weight's rank correlation with success and error."""
    w = np.array([r.weights for r in rows], dtype=float).reshape(-1, 4)
    success = np.array([r.success_rate for r in rows], dtype=float)
    error = np.array([math.nan if r.mean_error_m is None else r.mean_error_m for r in rows])
    lines = [
        "",
        "## How each weight moves success and error",
        "",
        f"![success and error against each weight]({FIGURE_NAME})",
        "",
        "Spearman rank correlation over the tasks (– where the weight or the outcome does "
        "not vary, or fewer than 3 tasks). With a grid, each weight's column also reflects "
        "the others' values it is crossed with; read it together with the figure.",
        "",
        "| weight | success rate | mean error |",
        "|---|---|---|",
    ]
    for k in range(4):
        lines.append(f"| w{k + 1} | {_spearman(w[:, k], success)} | "
                     f"{_spearman(w[:, k], error)} |")
    return lines


def _best_plan_lines(best_task: SweepRow) -> list[str]:
    """The best task's plan: its metrics, file and routes."""
    return [
        "",
        "## The best plan",
        "",
        f"Weights ({_w(best_task.weights)}), seed {best_task.seed}: f = {best_task.f:.4f}, "
        f"alpha = {best_task.alpha:.3f}, beta = {best_task.beta:.3f}, "
        f"gamma = {best_task.gamma:.3f}, delta = {best_task.delta:.3f}, "
        f"eta = {best_task.eta:.3g}, tau = {best_task.tau:.3f}; success "
        f"{best_task.successes}/{best_task.trials}, mean error {_err(best_task.mean_error_m)} m. "
        f"Plan file: [{BEST_DIR}/plan.yaml]({BEST_DIR}/plan.yaml).",
        "",
        f"![routes of the best plan]({BEST_DIR}/routes.png)",
        "",
    ]


def write_report(spec: SweepSpec, rows: Sequence[SweepRow], out: str | Path, *,
                 csv_name: str = CSV_NAME) -> list[Path]:
    """Write sweep.md, sweep.png and best/ (plan.yaml, routes.png) into ``out``.

    Parameters
    ----------
    spec
        The sweep (for its setup lines).
    rows
        Its finished tasks (at least one).
    out
        The sweep's output folder.
    csv_name
        The table's file name, linked from sweep.md.

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out)
    if not rows:
        raise ValueError("a sweep report needs at least one finished task")
    summaries = summarize(rows)
    best = summaries[0]
    best_task = min((r for r in rows if r.weights == best.weights), key=row_rank)
    written = [draw_sweep(rows, out / FIGURE_NAME)]
    written += list(write_best(best_task, out / BEST_DIR))
    lines = [*_setup_lines(spec, rows, csv_name), *_ranking_lines(summaries),
             *_correlation_lines(rows), *_best_plan_lines(best_task)]
    written.append(atomic_write_text(out / REPORT_NAME, "\n".join(lines)))
    return written
