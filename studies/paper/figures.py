"""The paper study's four figures (``docs/protocol.md``, "Report") on the Agg canvas.

- ``fig1_routes.png``: the 8 scenarios' DE+casadi routes with the trial emitters, marked by
  the robust estimator's success;
- ``fig2_error.png``: error distributions per scenario and estimator, and success rates
  (DE+casadi plans);
- ``fig3_power_freq.png``: success against power and frequency, binned rates and the
  logistic fits, per sensing mode (DE+casadi plans);
- ``fig4_fail_heatmap.png``: the share of omni trials that fail, on a 20×20 grid over the
  map, per estimator (DE+casadi plans).

Each figure is a bare :class:`matplotlib.figure.Figure` (no pyplot state) saved atomically.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.patches import Polygon as MplPolygon

from geometry import Map
from geometry.atomic import atomic_write_bytes
from geometry.drawing import fill_geometry
from geometry.planfile import PlanFile

from .spec import FIGURE_NAMES, TrialRow
from .stats import LogitFit, fit_logit

__all__ = ["draw_figures", "draw_routes", "draw_errors", "draw_power_freq",
           "draw_fail_heatmap", "short_label", "HEATMAP_CELLS"]

#: Cells per side of Fig. 4's grid.
HEATMAP_CELLS = 20
#: The planner whose plans the figures show: the refined plans.
FIGURE_PLANNER = "de+casadi"
ESTIMATOR_COLOURS = {"paper": "#d08c2c", "robust": "#2a6fb0"}
FREE_COLOUR = "#f4f1e8"
DPI = 130


def short_label(scenario: str) -> str:
    """``omni_tri_tri_tri_tri`` → ``omni\\ntri×4``; mixed configurations stay listed."""
    sensing, *shapes = scenario.split("_")
    shape = f"{shapes[0]}×{len(shapes)}" if len(set(shapes)) == 1 else ",".join(shapes)
    return f"{sensing}\n{shape}"


def _save(fig: Figure, path: Path) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return atomic_write_bytes(path, buf.getvalue())


def _new(width: float, height: float, layout: str | None = None) -> Figure:
    fig = Figure(figsize=(width, height), dpi=DPI, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _outline(ax: Axes, world: Map) -> None:
    fill_geometry(ax, world.free, facecolor=FREE_COLOUR, edgecolor="none", zorder=0)
    bx, by = np.asarray(world.boundary.exterior.coords)[:, :2].T
    ax.plot(bx, by, color="#222222", linewidth=1.0, zorder=3)
    xmin, ymin, xmax, ymax = world.bounds
    pad = 1.0
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")


def _scenarios(rows: Sequence[TrialRow]) -> list[str]:
    return list(dict.fromkeys(r.scenario for r in rows))


def _pick(rows: Sequence[TrialRow], **match: Any) -> list[TrialRow]:
    return [r for r in rows if all(getattr(r, k) == v for k, v in match.items())]


def draw_routes(path: Path, rows: Sequence[TrialRow],
                plans: Mapping[str, Mapping[str, PlanFile]], world: Map, *,
                estimator: str = "robust") -> Path:
    """Fig. 1: one panel per scenario, its DE+casadi routes and the trial emitters."""
    scenarios = _scenarios(rows)
    cols = 4
    nrows = math.ceil(len(scenarios) / cols)
    fig = _new(16.0, 3.3 * nrows + 1.0)
    n = max(r.trial for r in rows) + 1
    for k, name in enumerate(scenarios):
        ax = fig.add_subplot(nrows, cols, k + 1)
        _outline(ax, world)
        plan = plans[name][FIGURE_PLANNER]
        for i, patrol in enumerate(plan.patrols):
            w = np.asarray(patrol.waypoints)
            ring = np.vstack([w, w[:1]])
            ax.plot(ring[:, 0], ring[:, 1], color=f"C{i}", linewidth=1.8, zorder=4)
        sel = _pick(rows, scenario=name, planner=FIGURE_PLANNER, estimator=estimator)
        ok = np.array([r.success for r in sel], dtype=bool)
        xy = np.array([[r.x, r.y] for r in sel]).reshape(-1, 2)
        ax.scatter(xy[ok, 0], xy[ok, 1], s=14, marker="o", facecolor="#2e9e4f",
                   edgecolor="white", linewidth=0.4, zorder=5)
        ax.scatter(xy[~ok, 0], xy[~ok, 1], s=22, marker="x", color="#c62828",
                   linewidth=1.3, zorder=6)
        sensing, *shapes = name.split("_")
        ax.set_title(f"{sensing} · {','.join(shapes)}: {100 * ok.mean():.0f} % success",
                     fontsize=10)
        ax.tick_params(labelsize=7)
        if k % cols == 0:
            ax.set_ylabel("y (m)", fontsize=8)
        if k >= (nrows - 1) * cols:
            ax.set_xlabel("x (m)", fontsize=8)
    handles = [Line2D([], [], color="C0", linewidth=1.8, label="patrol route (one colour per robot)"),
               Line2D([], [], marker="o", linestyle="", markerfacecolor="#2e9e4f",
                      markeredgecolor="white", label="emitter: localized (success)"),
               Line2D([], [], marker="x", linestyle="", color="#c62828",
                      label="emitter: no fix (failure)")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle(f"Fig. 1: DE+casadi routes of the 8 scenarios and the {n} trial emitters "
                 f"(success by the {estimator} estimator)", fontsize=12)
    fig.tight_layout(rect=(0, 0.04, 1, 0.96))
    return _save(fig, path)


def draw_errors(path: Path, rows: Sequence[TrialRow], *,
                estimators: Sequence[str] = ("paper", "robust")) -> Path:
    """Fig. 2: error box plots per scenario and estimator, and success rates."""
    scenarios = _scenarios(rows)
    fig = _new(13.0, 8.0)
    ax_e = fig.add_subplot(2, 1, 1)
    ax_s = fig.add_subplot(2, 1, 2)
    width = 0.36
    x0 = np.arange(len(scenarios), dtype=float)
    for j, est in enumerate(estimators):
        offset = (j - (len(estimators) - 1) / 2) * width
        data, rates = [], []
        for name in scenarios:
            sel = _pick(rows, scenario=name, planner=FIGURE_PLANNER, estimator=est)
            errs = [r.error_m for r in sel if r.success and r.error_m is not None]
            # A box needs a value; a scenario without success shows an empty box (nan).
            data.append(errs if errs else [math.nan])
            rates.append(100.0 * sum(r.success for r in sel) / max(1, len(sel)))
        colour = ESTIMATOR_COLOURS.get(est, f"C{j}")
        bp = ax_e.boxplot(data, positions=x0 + offset, widths=width * 0.85, patch_artist=True,
                          showfliers=True, whis=1.5,
                          flierprops={"marker": ".", "markersize": 3,
                                      "markerfacecolor": colour, "markeredgecolor": colour},
                          medianprops={"color": "black"})
        for box in bp["boxes"]:
            box.set_facecolor(colour)
            box.set_alpha(0.75)
        bars = ax_s.bar(x0 + offset, rates, width=width * 0.9, color=colour, alpha=0.85)
        for bar, rate in zip(bars, rates):
            ax_s.annotate(f"{rate:.0f}", (bar.get_x() + bar.get_width() / 2, rate),
                          xytext=(0, 2), textcoords="offset points", ha="center",
                          fontsize=7)
    ax_e.set_yscale("log")
    ax_e.set_ylabel("localization error (m, log scale)")
    ax_e.axhline(2.0, color="grey", linestyle=":", linewidth=1.0)
    ax_e.text(len(scenarios) - 0.5, 2.0, " 2 m", va="bottom", ha="right", fontsize=8,
              color="grey")
    ax_e.set_title("Error of the successful fixes (boxes: quartiles, whiskers 1.5 IQR)",
                   fontsize=10)
    # One legend for both panels (same colours), under the title, clear of the bars.
    fig.legend(handles=[Patch(facecolor=ESTIMATOR_COLOURS.get(e, f"C{j}"), alpha=0.8,
                              label=f"{e} estimator") for j, e in enumerate(estimators)],
               fontsize=9, loc="upper center", ncol=len(estimators),
               bbox_to_anchor=(0.5, 0.955), frameon=False)
    ax_s.set_ylim(0, 109)
    ax_s.set_ylabel("success (% of trials)")
    ax_s.set_title("Success rate (number above each bar: %)", fontsize=10)
    for ax in (ax_e, ax_s):
        ax.set_xticks(x0)
        ax.set_xticklabels([short_label(s) for s in scenarios], fontsize=8)
        ax.set_xlim(-0.6, len(scenarios) - 0.4)
        ax.grid(True, axis="y", linewidth=0.3, alpha=0.6)
    n = max(r.trial for r in rows) + 1
    fig.suptitle(f"Fig. 2: localization error and success per scenario (DE+casadi plans, "
                 f"{n} trials each)", fontsize=12)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return _save(fig, path)


def _logistic_curve(fit: LogitFit, var: str, grid: np.ndarray,
                    sel: Sequence[TrialRow]) -> np.ndarray:
    """P(success) along ``grid`` for ``var``, the other variable at its sample mean."""
    pt = np.full_like(grid, np.mean([r.pt_dbm for r in sel]))
    fg = np.full_like(grid, np.mean([r.f_hz / 1e9 for r in sel]))
    if var == "pt_dbm":
        pt = grid
    else:
        fg = grid
    z = fit.coef["const"] + fit.coef["pt_dbm"] * pt + fit.coef["f_ghz"] * fg
    return 1.0 / (1.0 + np.exp(-z))


def draw_power_freq(path: Path, rows: Sequence[TrialRow], *,
                    estimators: Sequence[str] = ("paper", "robust")) -> Path:
    """Fig. 3: success against power and frequency per sensing mode, with logistic fits."""
    modes = list(dict.fromkeys(r.sensing for r in rows))
    fig = _new(12.0, 4.2 * len(modes) + 0.6)
    spec = {"pt_dbm": ("transmit power Pt (dBm)", np.linspace(20, 30, 6), 1.0),
            "f_ghz": ("frequency f (GHz)", np.linspace(0.4, 2.4, 6), 1e-9)}
    for i, mode in enumerate(modes):
        for k, (var, (label, edges, scale)) in enumerate(spec.items()):
            ax = fig.add_subplot(len(modes), 2, 2 * i + k + 1)
            for j, est in enumerate(estimators):
                sel = _pick(rows, sensing=mode, planner=FIGURE_PLANNER, estimator=est)
                colour = ESTIMATOR_COLOURS.get(est, f"C{j}")
                v = np.array([r.pt_dbm if var == "pt_dbm" else r.f_hz * scale for r in sel])
                s = np.array([r.success for r in sel], dtype=float)
                centres, rates, counts = [], [], []
                for lo, hi in zip(edges[:-1], edges[1:]):
                    m = (v >= lo) & ((v < hi) | (hi == edges[-1]))
                    if m.any():
                        centres.append(0.5 * (lo + hi))
                        rates.append(100.0 * s[m].mean())
                        counts.append(int(m.sum()))
                # Distinct markers, and a small sideways shift, so equal rates stay visible.
                shift = (j - (len(estimators) - 1) / 2) * 0.04 * (edges[1] - edges[0])
                ax.plot(np.asarray(centres) + shift, rates, marker="os^D"[j % 4], linestyle="",
                        color=colour, markersize=6, markeredgecolor="black",
                        markeredgewidth=0.5, label=f"{est}: success per bin")
                fit = fit_logit(rows, mode, FIGURE_PLANNER, est)
                grid = np.linspace(edges[0], edges[-1], 100)
                if fit.estimable:
                    p = fit.p[var]
                    # Dashed and solid: the two fits coincide when both estimators
                    # succeed on the same trials.
                    ax.plot(grid, 100.0 * _logistic_curve(fit, var, grid, sel), color=colour,
                            linewidth=1.8, linestyle=("--", "-", ":", "-.")[j % 4],
                            zorder=3 - 0.1 * j,
                            label=f"{est}: logistic fit, β = {fit.coef[var]:+.3f}, "
                            f"p = {p:.2g}")
                else:
                    ax.plot([], [], color=colour, label=f"{est}: fit not estimable")
            ax.set_xlabel(label)
            ax.set_ylabel("success (% of trials)")
            ax.set_xlim(edges[0], edges[-1])
            ax.set_xticks(edges)
            ax.set_ylim(-3, 105)
            ax.grid(True, linewidth=0.3, alpha=0.6)
            ax.set_title(f"{mode}: success against "
                         f"{'power (2 dBm bins)' if var == 'pt_dbm' else 'frequency (0.4 GHz bins)'}",
                         fontsize=10)
            ax.legend(fontsize=7, loc="lower left")
    fig.suptitle("Fig. 3: success against emitter power and frequency (DE+casadi plans, "
                 "configurations pooled; fits: other variable at its mean)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return _save(fig, path)


def _cell_grid(world: Map, cells: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    xmin, ymin, xmax, ymax = world.bounds
    xe = np.linspace(xmin, xmax, cells + 1)
    ye = np.linspace(ymin, ymax, cells + 1)
    boxes = [shapely.box(xe[i], ye[j], xe[i + 1], ye[j + 1]) for j in range(cells)
             for i in range(cells)]
    inside = shapely.intersects(world.free, np.array(boxes)) & \
        (shapely.area(shapely.intersection(world.free, np.array(boxes))) > 1e-9)
    return xe, ye, inside.reshape(cells, cells)


def draw_fail_heatmap(path: Path, rows: Sequence[TrialRow], world: Map, *,
                      estimators: Sequence[str] = ("paper", "robust"),
                      cells: int = HEATMAP_CELLS) -> Path:
    """Fig. 4: share of omni trials that fail per cell of a ``cells``×``cells`` grid over the
    map's bounding box, all omni configurations pooled; blank outside the map, grey where
    no emitter fell."""
    xe, ye, inside = _cell_grid(world, cells)
    fig = _new(6.3 * len(estimators) + 1.2, 5.6, layout="constrained")
    # Reds without its near-white end, so a share of 0 still reads as "inside the map".
    cmap = ListedColormap(colormaps["Reds"](np.linspace(0.08, 1.0, 256)))
    mesh = None
    for j, est in enumerate(estimators):
        ax = fig.add_subplot(1, len(estimators), j + 1)
        sel = _pick(rows, sensing="omni", planner=FIGURE_PLANNER, estimator=est)
        total = np.zeros((cells, cells))
        fails = np.zeros((cells, cells))
        for r in sel:
            i = min(cells - 1, max(0, int(np.searchsorted(xe, r.x, side="right") - 1)))
            k = min(cells - 1, max(0, int(np.searchsorted(ye, r.y, side="right") - 1)))
            total[k, i] += 1
            fails[k, i] += not r.success
        share = np.full((cells, cells), np.nan)
        has = total > 0
        share[has] = fails[has] / total[has]
        empty = inside & ~has
        fill_geometry(ax, world.free, facecolor="white", edgecolor="none", zorder=0)
        ax.pcolormesh(xe, ye, np.where(empty, 1.0, np.nan), cmap=ListedColormap(["#d9d9d9"]),
                      vmin=0, vmax=1, zorder=1)
        mesh = ax.pcolormesh(xe, ye, np.where(inside & has, share, np.nan), cmap=cmap,
                             vmin=0.0, vmax=1.0, edgecolors="white", linewidth=0.3, zorder=2)
        # Cells cut by the outline are drawn only inside it.
        outline = MplPolygon(np.asarray(world.boundary.exterior.coords)[:, :2],
                             closed=True, transform=ax.transData, facecolor="none")
        for artist in ax.collections:
            artist.set_clip_path(outline)
        bx, by = np.asarray(world.boundary.exterior.coords)[:, :2].T
        ax.plot(bx, by, color="#222222", linewidth=1.2, zorder=3)
        ax.set_aspect("equal")
        ax.set_xlim(xe[0] - 1, xe[-1] + 1)
        ax.set_ylim(ye[0] - 1, ye[-1] + 1)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        n_fail = int(sum(not r.success for r in sel))
        ax.set_title(f"{est} estimator: {n_fail} of {len(sel)} omni trials fail",
                     fontsize=10)
        ax.legend(handles=[Patch(facecolor="#d9d9d9", label="no emitter in cell")],
                  loc="lower left", fontsize=7)
    if mesh is not None:
        cbar = fig.colorbar(mesh, ax=fig.axes, fraction=0.03, pad=0.02)
        cbar.set_label("failure share of the cell's trials")
    cw = (xe[1] - xe[0])
    ch = (ye[1] - ye[0])
    fig.suptitle(f"Fig. 4: omni localization failures on a {cells}×{cells} grid "
                 f"({cw:.1f} m × {ch:.1f} m cells; 4 configurations pooled, DE+casadi plans)",
                 fontsize=11)
    return _save(fig, path)


def draw_figures(out: str | Path, rows: Sequence[TrialRow],
                 plans: Mapping[str, Mapping[str, PlanFile]], world: Map) -> list[Path]:
    """Write the four figures into ``out``; returns their paths in the protocol's order
    (:data:`studies.paper.spec.FIGURE_NAMES`)."""
    out = Path(out)
    routes, errors, power_freq, heatmap = (out / name for name in FIGURE_NAMES)
    return [draw_routes(routes, rows, plans, world),
            draw_errors(errors, rows),
            draw_power_freq(power_freq, rows),
            draw_fail_heatmap(heatmap, rows, world)]
