"""``results.csv`` and ``investigate.md`` of an investigation study.

Every figure of the report is a share or a median over the trials of ``results.csv``:

- fixes: share of all trials whose estimate is a success;
- fixed within 2 m: share of ALL trials with a success within 2 m of the emitter;
- median error: over the fixes;
- median region area: over the trials with a region (m², and as a share of the free map);
- region holds: share of the trials with a region whose region covers the emitter;
- ellipse holds: share of the fixes whose 95 % ellipse holds the emitter;
- planning time: median and 90th percentile (linear interpolation) of ``plan_seconds``
  over the investigated trials.

A trial the planner could not investigate counts as no second estimate (no fix, no
region), and its fused estimate is its first.
"""

from __future__ import annotations

import csv
import io
import math
import shlex
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from geometry.atomic import atomic_write_text

from ..sim import SimOptions
from .spec import (CSV_COLUMNS, FIGURE_NAME, HARD, NEAR_M, PASSES, REPORT_NAME,
                   RESULTS_NAME, InvestigateStudy, conditions_name)

__all__ = ["PassSummary", "TARGETS", "planning_seconds", "report_text", "reproduce_command",
           "results_csv_text", "summarize", "summary_rows", "write_report", "write_results_csv"]

Trial = tuple[int, Mapping[str, Any]]

#: The issue's must-show targets after one pass, hard conditions: (antenna) -> (least
#: share of emitters fixed within 2 m, %, by the fused estimate; most median fused error, m).
TARGETS = {"omni": (90.0, 0.5), "directional": (97.0, 0.2)}

#: The flags of the simulator's options, with their defaults (``run-study simulate``).
_CONDITION_FLAGS = (("shadowing_db", "--shadowing"), ("dropout", "--dropout"),
                    ("pose_noise_m", "--pose-noise"), ("heading_noise_rad", "--heading-noise"),
                    ("sensitivity_dbm", "--sensitivity"))


def _cell(name: str, v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, int):
        return str(v)
    if name == "freq_hz":
        return f"{v:.0f}"
    if name == "plan_seconds":
        return f"{v:.3f}"
    return f"{v:.6f}"


def _row(j: int, r: Mapping[str, Any]) -> dict[str, Any]:
    em = r["emitter"]
    out: dict[str, Any] = {"trial": j, "emitter_x": em["x"], "emitter_y": em["y"],
                           "pt_dbm": em["pt_dbm"], "freq_hz": em["freq_hz"],
                           "investigated": bool(r["investigated"])}
    for p in PASSES:
        o = r[p] or {}
        for c in ("success", "x", "y", "error_m", "region_area_m2", "region_holds",
                  "ellipse_holds", "lines_used"):
            out[f"{p}_{c}"] = o.get(c)
    out["plan_f"] = r.get("plan_f")
    out["plan_seconds"] = r.get("plan_seconds")
    return out


def results_csv_text(trials: Sequence[Trial]) -> str:
    """The text of ``results.csv``: one row per trial, :data:`CSV_COLUMNS`."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for j, r in trials:
        row = _row(j, r)
        w.writerow([_cell(c, row[c]) for c in CSV_COLUMNS])
    return buf.getvalue()


def write_results_csv(trials: Sequence[Trial], path: str | Path) -> Path:
    """Write ``results.csv`` (atomically)."""
    return atomic_write_text(path, results_csv_text(trials))


@dataclass(frozen=True)
class PassSummary:
    """The report's figures of one pass (first, second, fused) over ``n`` trials."""

    n: int
    fixes: int
    near: int
    median_error_m: float | None
    median_region_m2: float | None
    regions: int
    region_holds: int
    ellipse_holds: int


def _median(values: Sequence[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def summarize(trials: Sequence[Trial], which: str) -> PassSummary:
    """The figures of pass ``which`` (one of :data:`PASSES`) over all ``trials``."""
    outs = [r[which] for _, r in trials]
    fixes = [o for o in outs if o is not None and o["success"]]
    errs = [float(o["error_m"]) for o in fixes]
    regions = [o for o in outs if o is not None and o["region_area_m2"] is not None]
    return PassSummary(
        n=len(outs), fixes=len(fixes), near=sum(e <= NEAR_M for e in errs),
        median_error_m=_median(errs),
        median_region_m2=_median([float(o["region_area_m2"]) for o in regions]),
        regions=len(regions), region_holds=sum(bool(o["region_holds"]) for o in regions),
        ellipse_holds=sum(bool(o["ellipse_holds"]) for o in fixes))


def _share(k: int, n: int) -> str:
    return f"{100.0 * k / n:.0f} % ({k}/{n})" if n else "-"


def _metres(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f} m"


def _area(v: float | None, free_area: float) -> str:
    return "-" if v is None else f"{v:.3g} m² ({100.0 * v / free_area:.2g} % of the map)"


def summary_rows(trials: Sequence[Trial], free_area: float) -> list[tuple[str, list[str]]]:
    """The before → after table: (figure, [first, second, fused]) rows, as text."""
    s = [summarize(trials, p) for p in PASSES]
    return [
        ("fixes", [_share(x.fixes, x.n) for x in s]),
        (f"fixed within {NEAR_M:g} m (share of all logs)", [_share(x.near, x.n) for x in s]),
        ("median error of the fixes", [_metres(x.median_error_m) for x in s]),
        ("median region area", [_area(x.median_region_m2, free_area) for x in s]),
        ("region holds the truth", [_share(x.region_holds, x.regions) for x in s]),
        ("ellipse holds the truth (fixes)", [_share(x.ellipse_holds, x.fixes) for x in s]),
    ]


def planning_seconds(trials: Sequence[Trial]) -> list[float]:
    """The investigated trials' design wall times, seconds."""
    return [float(r["plan_seconds"]) for _, r in trials if r.get("plan_seconds") is not None]


def reproduce_command(study: InvestigateStudy, out: str | Path) -> str:
    """The ``run-study investigate`` command line that gives the study's results."""
    args = ["run-study", "investigate", "--plan", study.plan_name or study.plan.source]
    if study.map_name is not None:
        args += ["--map", study.map_name]
    args += ["--trials", str(study.trials), "--seed", str(study.seed)]
    cond = study.conditions
    base = SimOptions()
    if conditions_name(cond) == "hard":
        args.append("--hard")
    else:
        for name, flag in _CONDITION_FLAGS:
            if getattr(cond, name) != getattr(base, name):
                args += [flag, repr(float(getattr(cond, name)))]
    if study.maxiter is not None:
        args += ["--maxiter", str(study.maxiter)]
    if study.popsize is not None:
        args += ["--popsize", str(study.popsize)]
    args += ["--refine", study.refine, "--out", str(out)]
    return shlex.join(args)


def _condition_words(cond: SimOptions) -> str:
    name = conditions_name(cond)
    if name == "protocol":
        return ("protocol (σ = 0.5 dB receiver noise, −30 dBm sensitivity, no shadowing, "
                "dropouts or pose noise)")
    return (f"{name}: shadowing {cond.shadowing_db:g} dB over {cond.shadowing_corr_m:g} m, "
            f"{100 * cond.dropout:g} % dropouts, {100 * cond.pose_noise_m:g} cm and "
            f"{math.degrees(cond.heading_noise_rad):g}° pose noise, "
            f"{cond.sensitivity_dbm:g} dBm sensitivity")


def _target_lines(study: InvestigateStudy, trials: Sequence[Trial]) -> list[str]:
    if study.conditions != SimOptions(**HARD):
        return []
    share, median = TARGETS[study.plan.sensing.antenna]
    f = summarize(trials, "fused")
    got_share = 100.0 * f.near / f.n if f.n else float("nan")
    got_median = f.median_error_m
    return ["", f"Targets of issue 14 ({study.plan.sensing.antenna}, hard conditions, after "
            "one pass):", "",
            f"- fused fixes within {NEAR_M:g} m ≥ {share:g} %: "
            f"{'met' if got_share >= share else 'MISSED'} ({got_share:.0f} %)",
            f"- median fused error ≤ {median:g} m: "
            f"{'met' if got_median is not None and got_median <= median else 'MISSED'} "
            f"({_metres(got_median)})"]


def report_text(study: InvestigateStudy, trials: Sequence[Trial], out: str | Path) -> str:
    """The text of ``investigate.md``."""
    secs = planning_seconds(trials)
    investigated = sum(bool(r["investigated"]) for _, r in trials)
    lines = [
        "# Investigation study: patrol, localize, re-plan around the estimate, patrol again",
        "",
        f"Starting plan `{study.plan_name or study.plan.source}`: {len(study.shapes)} robots "
        f"({', '.join(study.shapes)}), {study.plan.sensing.antenna} antenna.  "
        f"{len(trials)} emitters uniform in the free map "
        f"({study.world.area:.0f} m²); conditions {_condition_words(study.conditions)}.  "
        f"{investigated} of {len(trials)} trials investigated.",
        "",
        "| figure | first pass (before) | second pass alone | fused (after) |",
        "|---|---|---|---|",
    ]
    for name, cells in summary_rows(trials, study.world.area):
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    if secs:
        lines += ["", f"Investigation planning time: median {statistics.median(secs):.2f} s, "
                  f"90th percentile {float(np.percentile(secs, 90)):.2f} s "
                  f"({len(secs)} designs, wall time, one process each)."]
    lines += _target_lines(study, trials)
    lines += ["", f"Per trial: `{RESULTS_NAME}`; a few loops: `{FIGURE_NAME}`.  To reproduce:",
              "", "```", reproduce_command(study, out), "```", ""]
    return "\n".join(lines)


def write_report(study: InvestigateStudy, trials: Sequence[Trial], out: str | Path) -> Path:
    """Write ``investigate.md`` into ``out`` (atomically)."""
    return atomic_write_text(Path(out) / REPORT_NAME,
                             report_text(study, trials, out))
