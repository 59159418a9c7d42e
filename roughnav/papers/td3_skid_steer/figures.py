"""td3_skid_steer's figures: the Figs. 6-8 analogues (Q statistics), the Husky against the
ideal differential drive, the Figs. 9-11 analogues (test trajectories), the pause near the
goal, and the environment sweep's figure with this paper's sweep plotter (``roughnav sweep
td3_skid_steer``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from roughnav.papers.td3_skid_steer.evaluate import world_layout
from roughnav.plotting import draw_layout, mean_band, save_figure, use_style

STEPS = "training step (environment steps)"
"""The x label of every training curve."""
Q_LABELS = ("average Q (discounted return)", "maximum Q (discounted return)",
            "critic loss (mean squared TD error)")  # fmt: skip
"""The y labels of the Figs. 6-8 analogues."""
OUTCOME_COLOURS = {"success": "tab:green", "collision": "tab:red", "timeout": "0.5"}
"""The colour of a test trajectory by its outcome."""


def legend_with_band(ax: plt.Axes, table: pd.DataFrame, **kwargs: object) -> None:
    """The legend of :func:`~roughnav.plotting.mean_band` curves: each line (the mean over
    seeds) and, where a band is drawn (more than one seed), what the band is."""
    handles, _ = ax.get_legend_handles_labels()
    if "seed" in table and table["seed"].nunique() > 1:
        handles.append(Patch(color="0.5", alpha=0.2, label="shaded: min-max over seeds"))
    ax.legend(handles=handles, **kwargs)


def trajectory_handles() -> list[plt.Artist]:
    """The legend of :func:`plot_trajectories`: a path per outcome, the start, the goal, the
    collision point, the obstacles and the walls."""
    paths = [Line2D([], [], color=c, lw=1.3, label=f"path: {o.replace('timeout', 'time-out')}")
             for o, c in OUTCOME_COLOURS.items()]  # fmt: skip
    return [
        *paths,
        Line2D([], [], ls="", marker="o", color="0.3", ms=4, label="start (path's colour)"),
        Line2D([], [], ls="", marker="*", color="k", ms=9, label="goal"),
        Line2D([], [], ls="", marker="x", color="tab:red", ms=7, mew=2, label="collision"),
        Patch(color="tab:orange", alpha=0.8, label="obstacle"),
        Line2D([], [], color="0.3", lw=2, label="wall"),
    ]


def plot_q_stats(binned: pd.DataFrame, variants: list[str]) -> plt.Figure:
    """Figs. 6-8 analogue: average Q, maximum Q and critic loss against steps, one row per
    training environment (mean and min-max band over seeds)."""
    fig, axes = plt.subplots(len(variants), 3, figsize=(14, 3.2 * len(variants)), squeeze=False)
    for row, variant in zip(axes, variants, strict=True):
        part = binned[binned["variant"] == variant]
        columns = ("q_avg", "q_max", "loss")
        labels = Q_LABELS
        for ax, col, label in zip(row, columns, labels, strict=True):
            mean_band(ax, part, "timestep", col, label=f"{variant}: mean over seeds")
            ax.set(xlabel=STEPS, ylabel=label, title=f"{variant}: {label.split(' (')[0]}")
        legend_with_band(row[0], part, fontsize=8)
    return fig


def plot_robot_comparison(curves: pd.DataFrame, binned_q: pd.DataFrame) -> plt.Figure:
    """Husky (skid-steer physics) against the ideal differential drive, trained alike in B:
    success rate, episode return and average Q of the training episodes."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    labels = {"husky_B": "Husky (PyBullet contact, skid-steer)",
              "diffdrive_B": "ideal differential drive (eq. 1)"}  # fmt: skip
    for variant, label in labels.items():
        part = curves[curves["variant"] == variant]
        if part.empty:
            continue
        mean_band(axes[0], part, "timestep", "success", label=label)
        mean_band(axes[1], part, "timestep", "return", label=label)
        mean_band(axes[2], binned_q[binned_q["variant"] == variant], "timestep", "q_avg",
                  label=label)  # fmt: skip
    axes[0].set(ylabel="success rate of training episodes (fraction)", ylim=(0, 1))
    axes[1].set(ylabel="episode return (eq. 11 reward, summed)")
    axes[2].set(ylabel="average Q (discounted return)")
    for ax in axes:
        ax.set_xlabel(STEPS)
    legend_with_band(axes[0], curves, fontsize=8)
    return fig


def plot_trajectories(runs: dict[str, pd.DataFrame]) -> plt.Figure:
    """Figs. 9-11 analogue: test trajectories top-down in A, B and C (green: reached, red:
    collision, grey: time-out); circles start, stars goals, crosses where a collision ended
    the episode; one legend for the figure."""
    colours = OUTCOME_COLOURS
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 5.4))
    for ax, (world, table) in zip(np.atleast_1d(axes), runs.items(), strict=True):
        layout = world_layout(world)
        draw_layout(ax, layout)
        for outcome, points, goal in zip(table["outcome"], table.attrs["trajectories"],
                                         table.attrs["goals"], strict=True):  # fmt: skip
            xy = np.asarray(points)
            ax.plot(xy[:, 0], xy[:, 1], color=colours[outcome], lw=1.3)
            ax.plot(*xy[0], "o", color=colours[outcome], ms=4)
            ax.plot(*goal, "*", color="k", ms=9)
            if outcome == "collision":
                ax.plot(*xy[-1], "x", color="tab:red", ms=7, mew=2)
        counts = table["outcome"].value_counts().to_dict()
        tally = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        size = f"{layout.size_x:g} x {layout.size_y:g} m"
        ax.set_title(f"environment {world} ({size}): {tally}", fontsize=9)
    fig.legend(handles=trajectory_handles(), loc="upper center", ncol=4, fontsize=8,
               bbox_to_anchor=(0.5, 0.02))  # fmt: skip
    return fig


def plot_near_goal(per_episode: pd.DataFrame) -> plt.Figure:
    """The pause-near-goal behaviour: distribution of the time spent within 1 m of the goal
    before arriving, against the time a straight drive at v_max needs there."""
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    ok = per_episode[per_episode["outcome"] == "success"]
    for world, g in ok.groupby("world"):
        ax.hist(g["near_goal_s"], bins=30, alpha=0.5, label=f"environment {world} (n={len(g)})")
    ax.axvline(0.5, color="k", ls="--", lw=1, label="straight drive at 1 m/s (0.5 s)")
    ax.set(xlabel="time within 1 m of the goal before arriving (s)",
           ylabel="successful test episodes (count)")  # fmt: skip
    ax.legend(fontsize=8)
    return fig


def plot_env_sweep(merged: pd.DataFrame) -> plt.Figure:
    """Figs. 6-8 side by side from the environment sweep: average Q, maximum Q and critic
    loss of the Husky trained in each environment (mean and min-max band over seeds)."""
    curves = merged[merged["timestep"].notna()] if "timestep" in merged else merged.iloc[:0]
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for world, g in curves.groupby("world", sort=True):
        for ax, metric in zip(axes, ("q_avg", "q_max", "loss"), strict=True):
            part = g[g["metric"] == metric].rename(columns={"value": metric})
            mean_band(ax, part, "timestep", metric, label=f"trained in {world}: mean over seeds")
    for ax, label in zip(axes, Q_LABELS, strict=True):
        ax.set(xlabel=STEPS, ylabel=label, title=f"environment sweep: {label.split(' (')[0]}")
    legend_with_band(axes[0], curves, fontsize=8)
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep td3_skid_steer``)."""
    if "world" not in merged.columns or "timestep" not in merged.columns:
        return []
    use_style()
    fig = plot_env_sweep(merged)
    path = save_figure(fig, out_dir, "fig6_7_8_env_sweep")
    plt.close(fig)
    return [path]
