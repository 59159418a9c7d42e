"""The figures of this paper's sweeps, and the plotter ``roughnav sweep ddpg_mapless`` calls
(:func:`sweep_figures`). The notebook draws the paper's own figures (Fig. 3 to 6) in its cells.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from roughnav.papers.ddpg_mapless.analysis import (
    DEVIATION_KEYS,
    budget_table,
    deviations_table,
    paper_success,
)
from roughnav.papers.ddpg_mapless.config import EVAL_WORLDS, TEST_FLOOR_VARIANT, VARIANTS
from roughnav.plotting import save_figure, use_style


def plot_deviations(table: pd.DataFrame, paper: dict[str, float] | None = None) -> Figure:
    """Success rate per evaluation world for each point of the ``deviations`` sweep, one panel
    per variant (IQM over seeds, 95 % CI bars); ``paper`` maps a world to the paper's success
    rate, drawn as a short dashed line over that world's bars."""
    points = sorted({tuple(r) for r in table[list(DEVIATION_KEYS)].to_numpy()})
    worlds = [w for w in EVAL_WORLDS if w in set(table["world"])]
    variants = [v for v in (*VARIANTS, TEST_FLOOR_VARIANT) if v in set(table["variant"])]
    fig, axes = plt.subplots(1, len(variants), figsize=(6.0 * len(variants), 3.8), sharey=True)
    width = 0.8 / len(points)
    for ax, variant in zip(list(np.atleast_1d(axes)), variants, strict=True):
        part = table[table["variant"] == variant]
        for k, point in enumerate(points):
            rows = part[(part["speed_floor"] == point[0]) & (part["stage_b_world"] == point[1])]
            rows = rows.set_index("world").reindex(worlds)
            if rows["success"].isna().all():  # e.g. no test-mode rows where the floor is always
                continue
            x = np.arange(len(worlds)) + (k - (len(points) - 1) / 2) * width
            ax.bar(x, rows["success"], width, label=f"floor {point[0]}, (b) {point[1]}",
                   color=f"C{k}",  # one colour a point in every panel, whatever it skips
                   yerr=[rows["success"] - rows["success_low"],
                         rows["success_high"] - rows["success"]], capsize=2)  # fmt: skip
        for j, world in enumerate(worlds):
            if paper and world in paper:
                ax.hlines(paper[world], j - 0.45, j + 0.45, color="0.3", ls="--", lw=1)
        ax.set_xticks(np.arange(len(worlds)), worlds)
        ax.set(title=variant, ylim=(0, 1.05), xlabel="evaluation world")
    np.atleast_1d(axes)[0].set_ylabel("targets reached (IQM, 95 % CI)")
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(
        "Deviations sweep: speed floor x stage (b) world (dashed: the paper); floor "
        "'test': trained without it, evaluated plain and (its own panel) in test mode"
    )
    fig.tight_layout()
    return fig


def plot_budget_sweep(table: pd.DataFrame, paper: dict[str, float] | None = None) -> Figure:
    """Success rate against stage-(b) training steps, one panel per evaluation world, one line
    per variant (IQM over seeds, 95 % CI bars); ``paper`` maps a world to the paper's success
    rate, drawn as a dashed line in its panel."""
    worlds = [w for w in EVAL_WORLDS if w in set(table["world"])]
    fig, axes = plt.subplots(1, len(worlds), figsize=(4.2 * len(worlds), 3.6), sharey=True)
    for ax, world in zip(list(np.atleast_1d(axes)), worlds, strict=True):
        for variant, g in table[table["world"] == world].groupby("variant", sort=False):
            g = g.sort_values("steps_stage_b")
            ax.errorbar(
                g["steps_stage_b"],
                g["success"],
                yerr=[g["success"] - g["success_low"], g["success_high"] - g["success"]],
                marker="o",
                capsize=3,
                label=variant,
            )
        if paper and world in paper:
            ax.axhline(paper[world], color="0.3", ls="--", lw=1, label="paper")
        ax.set(xlabel="steps_stage_b (scratch: a + b steps, all in b)", title=f"world {world}",
               ylim=(0, 1.05))  # fmt: skip
    np.atleast_1d(axes)[0].set_ylabel("targets reached (IQM, 95 % CI)")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle("Budget sweep: success against training length")
    fig.tight_layout()
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep ddpg_mapless``)."""
    if "variant" not in merged.columns:
        return []
    use_style()
    if "steps_stage_b" in merged.columns:
        table, name = budget_table(merged, aggregated), "budget_sweep"
        fig = plot_budget_sweep(table, paper_success())
    elif set(DEVIATION_KEYS) <= set(merged.columns):
        table, name = deviations_table(merged, aggregated), "deviations_sweep"
        fig = plot_deviations(table, paper_success())
    else:
        return []
    path = save_figure(fig, out_dir, name)
    plt.close(fig)
    return [path]
