"""Draw docs/coverage.png: four patrols on the paper map with their E_r and the joint T.

    python examples/readme_figure.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import shapely  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from geometry import Patrol, Sensing  # noqa: E402
from geometry.drawing import fill_geometry  # noqa: E402
from geometry.maps import load_map  # noqa: E402
from geometry.observations import coverage  # noqa: E402


def main() -> None:
    m = load_map(ROOT / "examples" / "maps" / "paper.yaml")
    patrols = [Patrol("tri", (-2.0, 2.0), 0.2, 7.5), Patrol("tri", (11.0, 6.0), 0.9, 7.5),
               Patrol("sq", (26.0, 0.0), 0.3, 14.0), Patrol("hex", (25.0, 17.6), 0.0, 3.9)]
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), constrained_layout=True)
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:purple"]
    for ax, mode in zip(axes, ("omni", "directional")):
        sensing = Sensing.default(mode)
        ps = patrols if mode == "omni" else [
            Patrol(p.shape, p.centroid, p.rotation, p.edge_length * f)
            for p, f in zip(patrols, (1.0, 1.0, 0.8, 1.0))]
        cov = coverage(ps, sensing)
        fill_geometry(ax, m.free, facecolor="0.93", edgecolor="none", zorder=0)
        ax.plot(*m.boundary.exterior.xy, color="black", lw=1.5)
        fill_geometry(ax, shapely.intersection(cov.joint, m.free), facecolor="0.6", edgecolor="none",
                      alpha=0.45, zorder=1)
        for p, region, c in zip(ps, cov.explicit, colours):
            fill_geometry(ax, shapely.intersection(region, m.free), facecolor=c, edgecolor="none",
                          alpha=0.45, zorder=2)
            ring = p.waypoints
            ax.plot([*ring[:, 0], ring[0, 0]], [*ring[:, 1], ring[0, 1]], color=c, lw=2, zorder=3)
            ax.plot(*ring[0], "o", color=c, ms=5, zorder=4)
        tau = shapely.intersection(cov.joint, m.free).area / m.area
        alpha = shapely.intersection(shapely.union_all(list(cov.explicit)), m.free).area / m.area
        ax.set_title(f"{mode}: S_R = {sensing.range_m:.2f} m\n"
                     f"∪E_r covers {100 * alpha:.0f} %, T covers {100 * tau:.0f} % of the map")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    fig.suptitle("Colour: each robot's explicit region E_r; grey: what the swarm triangulates "
                 "together (T); dot: vertex 0")
    out = ROOT / "docs" / "coverage.png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
