"""One figure style for the whole book, and saving figures as PNG and SVG."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from matplotlib import patches

from roughnav.results import out_path

if TYPE_CHECKING:
    import pandas as pd

    from roughnav.sim.arenas import Layout

STYLE = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.frameon": False,
    "font.size": 10,
}


def use_style() -> None:
    """Apply the book's matplotlib style."""
    mpl.rcParams.update(STYLE)


def save_figure(fig: plt.Figure, out_dir: str | Path, name: str) -> Path:
    """Save ``fig`` as ``<name>.png`` and ``<name>.svg`` under ``out_dir``; returns the PNG."""
    png = out_path(out_dir, f"{name}.png")
    fig.savefig(png)
    fig.savefig(out_path(out_dir, f"{name}.svg"))
    return png


def mean_band(
    ax: plt.Axes,
    table: pd.DataFrame,
    x: str,
    y: str,
    *,
    label: str,
    seed_col: str = "seed",
    color: str | None = None,
) -> None:
    """Mean over seeds of ``y`` against ``x`` with a min-max band across seeds."""
    stats = table.groupby(x)[y].agg(["mean", "min", "max", "count"]).reset_index()
    n = table[seed_col].nunique()
    (line,) = ax.plot(stats[x], stats["mean"], label=f"{label} (n={n})", color=color)
    if n > 1:
        ax.fill_between(stats[x], stats["min"], stats["max"], alpha=0.2, color=line.get_color())


def draw_layout(ax: plt.Axes, layout: Layout, moving_at: float | None = 0.0) -> None:
    """Draw a flat arena top-down: walls, static obstacles, moving ones at time ``moving_at``."""
    hx, hy = 0.5 * layout.size_x, 0.5 * layout.size_y
    ax.add_patch(patches.Rectangle((-hx, -hy), 2 * hx, 2 * hy, fill=False, lw=2, color="0.3"))
    obstacles = list(layout.obstacles)
    if moving_at is not None:
        obstacles += [m.obstacle.at(*m.position(moving_at)) for m in layout.moving]
    for o in obstacles:
        style = {"color": "tab:orange", "alpha": 0.8}
        if o.shape == "box":
            rect = patches.Rectangle((o.x - o.half_x, o.y - o.half_y), 2 * o.half_x, 2 * o.half_y,
                                     **style)  # fmt: skip
            rect.set_transform(
                mpl.transforms.Affine2D().rotate_around(o.x, o.y, o.yaw) + ax.transData
            )
            ax.add_patch(rect)
        else:
            ax.add_patch(patches.Circle((o.x, o.y), o.half_x, **style))
    for m in layout.moving:
        path = np.asarray(m.waypoints)
        ax.plot(path[:, 0], path[:, 1], ls=":", color="tab:red", lw=1)
    ax.set_xlim(-hx - 0.1, hx + 0.1)
    ax.set_ylim(-hy - 0.1, hy + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_targets(ax: plt.Axes, targets: np.ndarray, radius: float = 0.2) -> None:
    """Numbered targets in visiting order (the paper's Fig. 5 convention)."""
    for k, (x, y) in enumerate(np.asarray(targets), 1):
        ax.add_patch(patches.Circle((x, y), radius, color="tab:green", alpha=0.35))
        ax.annotate(str(k), (x, y), ha="center", va="center", fontsize=9, weight="bold")
