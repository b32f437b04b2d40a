"""The ``tune`` subcommand of ``run-study``: its flags, their checks and the run.

:mod:`studies.cli` adds the subcommand with :func:`add_tune`; every argument is checked,
and the Dask scheduler and the storage reached, before any task starts, so bad input ends
as one line, exit 2.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from geometry.commandline import parse_int
from geometry.errors import InputError, describe

from ..flags import add_problem_flags, add_scheduler_flag, parse_budgets, weight_study
from ..runner import scheduler_client
from ..sweep import SweepSpec
from .report import write_report
from .run import TuneProgress, run_tune, study_rows
from .spec import CSV_NAME, MAX_BUDGET, REPORT_NAME, SAMPLERS, TuneRow, TuneSpec
from .study import make_sampler, open_storage, open_tune_study, storage_url

__all__ = ["FLAGS", "add_tune"]

#: Library keywords of this subcommand and the flags that give them.
FLAGS = {
    "run_tune.budget": "--budget", "run_tune.n_jobs": "--n-jobs",
    "TuneSpec.sampler": "--sampler", "make_sampler.kind": "--sampler",
    "TuneSpec.seed": "--seed", "open_storage.url": "--storage",
}

#: Placeholder weights of the problem (a tune study draws its own).
_ANY_WEIGHTS = ((1.0, 1.0, 1.0, 1.0),)


def add_tune(sub: Any) -> None:
    """Add ``run-study tune`` to the ``run-study`` sub-parsers ``sub``."""
    p = sub.add_parser(
        "tune", help="search the weights w1-w4 with Optuna (TPE or CMA-ES)",
        description="Search w1..w4 in [0, 10] with an Optuna sampler: each trial plans and "
        "scores one weight vector exactly as run-study sweep does (per seed: DE, casadi "
        "unless --refine none, then --trials emitters localized with the robust "
        "estimator) and is ranked by the "
        "sweep's criterion. The study lives in an Optuna storage (default: OUT/tune.db, "
        "SQLite): a rerun resumes it, and a second process given the same --storage joins "
        "it. Writes OUT/tune.md, OUT/trials.csv, three figures and OUT/best/.")
    add_problem_flags(p)
    p.add_argument("--budget", required=True,
                   help="finished trials (tasks) the study ends with, counting those of "
                        "every process sharing the storage")
    p.add_argument("--sampler", default="tpe",
                   help="tpe (multivariate TPE, default) or cmaes (CMA-ES, from the cmaes "
                        "package)")
    p.add_argument("--seed", default="0", help="the sampler's seed (default 0)")
    p.add_argument("--storage", default=None,
                   help="an Optuna storage URL, e.g. sqlite:///tune.db or postgresql://... "
                        "(default: sqlite in OUT/tune.db)")
    p.add_argument("--n-jobs", default="1",
                   help="trials run at once by this process, in as many local processes "
                        "(default 1: in this one); with --scheduler, trials in flight on the "
                        "cluster")
    add_scheduler_flag(p, "trials")
    p.add_argument("--out", default="tune-out", help="output folder (default ./tune-out)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(run=_run)


def _args(a: argparse.Namespace) -> tuple[TuneSpec, int, int, Path]:
    """Check every argument and build the study; (spec, budget, n_jobs, out)."""
    budget = parse_int("--budget", a.budget, minimum=1)
    if budget > MAX_BUDGET:
        raise InputError("--budget", "", f"an integer in [1, {MAX_BUDGET}]",
                         describe(a.budget))
    if a.sampler not in SAMPLERS:
        raise InputError("--sampler", "", " or ".join(SAMPLERS), describe(a.sampler))
    make_sampler(a.sampler, 0)  # cmaes without its package fails here, before any work
    seed = parse_int("--seed", a.seed, minimum=0)
    budgets = parse_budgets(a)
    n_jobs = parse_int("--n-jobs", a.n_jobs, minimum=1)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", "", "a folder", f"a file at {out}")
    problem: SweepSpec = weight_study(a, _ANY_WEIGHTS, budgets)
    return TuneSpec(problem, a.sampler, seed), budget, n_jobs, out


def _command(a: argparse.Namespace, spec: TuneSpec, budget: int) -> str:
    """The command line that runs this study again (flags spelled out)."""
    p = spec.problem
    parts = ["run-study", "tune"]
    if a.map is not None:
        parts += ["--map", a.map]
    parts += ["--shapes", ",".join(p.shapes), "--antenna", p.sensing.antenna,
              "--budget", str(budget), "--trials", str(p.trials), "--seeds", str(len(p.seeds)),
              "--maxiter", str(p.maxiter), "--popsize", str(p.popsize), "--refine", p.refine,
              "--sampler", spec.sampler, "--seed", str(spec.seed)]
    if a.storage is not None:
        parts += ["--storage", a.storage]
    parts += ["--out", a.out]
    return shlex.join(parts)


def _describe(row: TuneRow) -> str:
    w = ",".join(f"{v:.2f}" for v in row.weights or ())
    err = "-" if row.mean_error_m is None else f"{row.mean_error_m:.2f}m"
    return f"value={row.value:.4f} w={w} success={row.success_rate:.0%} err={err}"


class _Bar:
    """The progress bar on stderr: finished trials of the study, the best so far."""

    def __init__(self, total: int, rows: list[TuneRow], quiet: bool) -> None:
        done = [r for r in rows if r.done]
        self.bar = None if quiet else tqdm(total=total, initial=min(len(done), total),
                                           unit="trial", desc="tune", file=sys.stderr,
                                           dynamic_ncols=True)
        if self.bar is not None and done:
            best = min(done, key=lambda r: (r.value, r.number))
            self.bar.set_postfix_str(f"best {_describe(best)}")

    def __call__(self, p: TuneProgress) -> None:
        if self.bar is None:
            return
        self.bar.n = min(p.done, p.total)  # other processes finish trials too
        if p.best is not None:
            self.bar.set_postfix_str(f"best {_describe(p.best)}", refresh=False)
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _open(spec: TuneSpec, a: argparse.Namespace, out: Path) -> tuple[Any, str]:
    """The Optuna study and its storage URL; a refused storage names the flag that gave it."""
    url = storage_url(a.storage, out)
    if a.storage is None:
        out.mkdir(parents=True, exist_ok=True)
    try:
        return open_tune_study(spec, open_storage(url)), url
    except InputError as exc:
        flag = "--storage" if a.storage is not None else "--out"
        raise InputError(flag, "", exc.expected, exc.found) from None


def _run(a: argparse.Namespace) -> int:
    spec, budget, n_jobs, out = _args(a)
    # Connect before touching --out, so a dead scheduler leaves nothing behind.
    with scheduler_client(a.scheduler) as client:
        study, url = _open(spec, a, out)
        bar = _Bar(budget, study_rows(study), a.quiet)
        try:
            run = run_tune(spec, study, budget=budget, n_jobs=n_jobs, scheduler=client,
                           callback=bar)
        finally:
            bar.close()
    out.mkdir(parents=True, exist_ok=True)
    written = write_report(spec, study, run.rows, out, command=_command(a, spec, budget),
                           storage=url, map_arg=a.map)
    if not a.quiet:
        best = run.finished[0]
        print(f"{len(run.finished)} finished trials ({run.ran} run here, {run.resumed} "
              f"resumed) in {run.seconds:.0f} s; best {_describe(best)} (trial "
              f"{best.number})")
        print(f"wrote {REPORT_NAME}, {CSV_NAME} and {len(written) - 2} more files to {out}/")
    return 0
