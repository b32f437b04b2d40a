"""The tune study's figures: its history, the weights' importances, and slices.

- ``history.png``: success rate (top) and mean error (bottom) of each finished trial in
  the order of trial numbers, with the best trial so far as a step line;
- ``importances.png``: each weight's importance for reaching the better trials (bars);
- ``slices.png``: success rate (top) and mean error (bottom) of each trial against each of
  w1..w4, coloured by trial number, the best trial marked.

Success rate and error rather than the trial value: the value (see
:func:`studies.sweep.summary_score`) only encodes their order.  Figures use a bare
:class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot state) and are written
atomically.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from geometry.atomic import atomic_write_bytes

from .spec import PARAMS, TuneRow

__all__ = ["draw_history", "draw_importances", "draw_slices"]


def _save(fig: Figure, path: str | Path, dpi: int) -> Path:
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())


def _series(rows: Sequence[TuneRow]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    number = np.array([r.number for r in rows], dtype=float)
    success = np.array([r.success_rate for r in rows], dtype=float)
    error = np.array([math.nan if r.mean_error_m is None else r.mean_error_m for r in rows],
                     dtype=float)
    return number, success, error


def draw_history(rows: Sequence[TuneRow], path: str | Path, *, dpi: int = 120) -> Path:
    """Success and error per finished trial, and the best so far, as a PNG."""
    done = sorted((r for r in rows if r.done), key=lambda r: r.number)
    number, success, error = _series(done)
    best_s, best_e = [], []
    best: TuneRow | None = None
    for r in done:
        if best is None or (r.value, r.number) < (best.value, best.number):
            best = r
        best_s.append(best.success_rate)
        best_e.append(math.nan if best.mean_error_m is None else best.mean_error_m)
    fig = Figure(figsize=(8.0, 5.5), dpi=dpi)
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for ax, y, b, label, colour in ((top, success, best_s, "success rate", "C0"),
                                    (bottom, error, best_e, "mean error (m)", "C3")):
        ax.scatter(number, y, s=14, alpha=0.5, color=colour, edgecolors="none",
                   label="trial")
        if done:
            ax.step(number, b, where="post", color="k", linewidth=1.4, label="best so far")
        ax.set_ylabel(label)
        ax.grid(True, linewidth=0.3, alpha=0.5)
    top.set_ylim(-0.03, 1.03)
    top.legend(loc="lower right", fontsize=8)
    bottom.set_xlabel("trial number")
    fig.suptitle(f"Optimisation history: {len(done)} finished trials", fontsize=10)
    return _save(fig, path, dpi)


def draw_importances(importances: Mapping[str, float] | None, path: str | Path, *,
                     evaluator: str, dpi: int = 120) -> Path:
    """Each weight's importance as horizontal bars (a note instead when there is none)."""
    fig = Figure(figsize=(6.0, 3.2), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    if importances:
        names = [n for n in PARAMS if n in importances][::-1]
        ax.barh(names, [importances[n] for n in names], color="C2")
        ax.set_xlabel("importance (sums to 1)")
        ax.set_xlim(0.0, 1.0)
        ax.grid(True, axis="x", linewidth=0.3, alpha=0.5)
    else:
        ax.text(0.5, 0.5, "too few finished trials to rank the weights", ha="center",
                va="center", transform=ax.transAxes, color="0.4")
        ax.set_axis_off()
    ax.set_title(f"Weight importances ({evaluator})", fontsize=10)
    return _save(fig, path, dpi)


def draw_slices(rows: Sequence[TuneRow], path: str | Path, *, dpi: int = 120) -> Path:
    """Success and error of each finished trial against each weight (2 x 4 panels)."""
    done = [r for r in rows if r.done]
    number, success, error = _series(done)
    w = np.array([r.weights for r in done], dtype=float).reshape(-1, 4)
    best = min(done, key=lambda r: (r.value, r.number), default=None)
    fig = Figure(figsize=(13.0, 6.0), dpi=dpi, layout="constrained")  # room for the colorbar
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 4, sharey="row", squeeze=False)
    art = None
    for k, name in enumerate(PARAMS):
        for row, (y, label) in enumerate(((success, "success rate"),
                                          (error, "mean error (m)"))):
            ax = axes[row][k]
            ok = np.isfinite(y)
            art = ax.scatter(w[ok, k], y[ok], c=number[ok], cmap="viridis", s=16,
                             edgecolors="none", vmin=0, vmax=max(1.0, number.max(initial=1)))
            if best is not None:
                by = best.success_rate if row == 0 else best.mean_error_m
                if by is not None and best.weights is not None:
                    ax.scatter([best.weights[k]], [by], marker="*", s=140, color="C3",
                               edgecolors="k", linewidths=0.5, zorder=3)
            ax.grid(True, linewidth=0.3, alpha=0.5)
            ax.set_xlim(-0.3, 10.3)
            if k == 0:
                ax.set_ylabel(label)
            if row == 1:
                ax.set_xlabel(name)
    axes[0][0].set_ylim(-0.03, 1.03)
    if art is not None:
        fig.colorbar(art, ax=axes, label="trial number", shrink=0.8)
    fig.suptitle("Each finished trial against each weight (star: the best trial)",
                 fontsize=10)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())
