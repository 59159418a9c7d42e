"""The figures of dqn_object_search: training curves (Figs. 12/13/15/16 analogues), one search
(Fig. 10), the two detectors, and the discount-factor sweep (Figs. 14/17) with its plotter for
``roughnav sweep dqn_object_search``."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from roughnav.evaluation import interval_estimate
from roughnav.papers.dqn_object_search.config import AGENTS
from roughnav.plotting import draw_layout, mean_band, save_figure, use_style
from roughnav.sim.arenas import Layout


def plot_training(binned: pd.DataFrame) -> Figure:
    """Figs. 12/15 and 13/16 analogues: average reward, average TD error and cans reached per
    training episode against steps, DQN beside DDQN (mean and min-max band over seeds)."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for agent, label in (("dqn", "DQN"), ("ddqn", "Double DQN")):
        part = binned[binned["variant"] == agent]
        mean_band(axes[0], part, "timestep", "avg_return", label=label)
        mean_band(axes[1], part, "timestep", "avg_td_error", label=label)
        mean_band(axes[2], part, "timestep", "avg_goals", label=label)
    axes[0].set(ylabel="average cumulative reward", title="Figs. 12 / 15 analogue: reward")
    axes[1].set(ylabel="average |TD error|", title="Figs. 13 / 16 analogue: TD error")
    axes[2].set(ylabel="cans reached per episode", title="training episodes: cans reached")
    for ax in axes:
        ax.set_xlabel("training step")
    axes[0].legend()
    return fig


def plot_search(trace: pd.DataFrame, layout: Layout, dt: float, agent: str = "ddqn") -> Figure:
    """Fig. 10 analogue: the path of one search coloured by phase (exploring, driving to the
    assumed goal), the detection point, the assumed goal and the can; beside it the detector's
    confidence over time with the 0.70 and 0.85 thresholds."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.1, 1]})
    draw_layout(ax, layout)
    assumed = trace["goal_x"].notna()
    ax.plot(trace["x"], trace["y"], color="0.6", lw=1, zorder=1)
    ax.scatter(trace["x"][~assumed], trace["y"][~assumed], s=9, color="tab:blue", label="exploring")
    ax.scatter(trace["x"][assumed], trace["y"][assumed], s=9, color="tab:orange",
               label="to the assumed goal")  # fmt: skip
    first = trace.index[trace["goal_x"].notna()]  # the first step with an assumed goal
    if len(first):
        row = trace.loc[first[0]]
        ax.plot(row["x"], row["y"], marker="D", color="tab:red", ms=7, ls="", label="detection")
        ax.plot(row["goal_x"], row["goal_y"], marker="x", color="tab:red", ms=9, ls="",
                label="assumed goal")  # fmt: skip
    ax.plot(trace["target_x"].iloc[0], trace["target_y"].iloc[0], marker="o", color="darkred",
            ms=8, ls="", label="can")  # fmt: skip
    ax.plot(trace["x"].iloc[0], trace["y"].iloc[0], marker="s", color="k", ms=6, ls="",
            label="start")  # fmt: skip
    ax.legend(fontsize=7, loc="lower left")
    outcome = "reached" if (trace["event"] == "reached").any() else "not reached"
    ax.set_title(
        f"Fig. 10 analogue: one {agent.upper()} search ({outcome}, {len(trace) - 1} steps)"
    )
    ax2.plot(trace["t"] * dt, trace["confidence"], color="tab:purple")
    for level, text, style in ((0.70, "assume a goal", "--"), (0.85, "confirm it", ":")):
        ax2.axhline(level, color="0.5", ls=style, lw=1)
        ax2.text(0, level + 0.01, text, fontsize=7, color="0.4")
    ax2.set(xlabel="time (s)", ylabel="detector confidence", ylim=(0, 1.02),
            title="detector confidence along the search")  # fmt: skip
    return fig


def plot_agreement(views: pd.DataFrame) -> Figure:
    """Detection rate by distance and confidence against distance, for both detectors."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
    bins = np.linspace(0.5, 4.0, 8)
    mid = 0.5 * (bins[1:] + bins[:-1])
    idx = np.digitize(views["distance"], bins) - 1
    for name in ("geometric", "pixel"):
        rate = [views[f"{name}_seen"][idx == i].mean() for i in range(len(mid))]
        axes[0].plot(mid, rate, marker="o", label=name)
        seen = views[views[f"{name}_seen"]]
        axes[1].scatter(seen["distance"], seen[f"{name}_confidence"], s=8, label=name, alpha=0.7)
    axes[0].set(xlabel="distance to the can (m)", ylabel="detection rate", ylim=(0, 1.05),
                title="detection rate by distance")  # fmt: skip
    axes[1].axhline(0.70, color="0.5", ls="--", lw=1)
    axes[1].set(xlabel="distance to the can (m)", ylabel="confidence", title="confidence")
    axes[0].legend()
    return fig


def plot_gamma_sweep(merged: pd.DataFrame) -> Figure:
    """Figs. 14 / 17 analogue: average cumulative reward against steps for each gamma, one
    panel per agent (mean and min-max band over seeds), and the test goals against gamma."""
    curves = merged[merged["metric"] == "avg_return"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
    for ax, agent, number in zip(axes[:2], AGENTS, ("14", "17"), strict=True):
        part = curves[curves["agent"] == agent]
        for gamma, g in part.groupby("gamma", sort=True):
            mean_band(ax, g, "timestep", "value", label=f"γ = {gamma}")
        ax.set(xlabel="training step", ylabel="average cumulative reward",
               title=f"Fig. {number} analogue: {agent.upper()}")  # fmt: skip
        ax.legend(fontsize=8)
    goals = merged[merged["metric"] == "test_goals_mean"]
    for agent, g in goals.groupby("agent", sort=False):
        xs, ys, lo, hi = [], [], [], []
        for gamma, gg in g.groupby("gamma", sort=True):
            est = interval_estimate(gg["value"].to_numpy())
            xs.append(gamma)
            ys.append(est.value)
            lo.append(est.value - est.low)
            hi.append(est.high - est.value)
        axes[2].errorbar(xs, ys, yerr=[lo, hi], marker="o", capsize=3, label=agent.upper())
    axes[2].set(xlabel="discount factor γ", ylabel="goals per test run (IQM, 95 % CI)",
                title="test goals by discount factor")  # fmt: skip
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep dqn_object_search``)."""
    if "gamma" not in merged.columns:
        return []
    use_style()
    fig = plot_gamma_sweep(merged)
    path = save_figure(fig, out_dir, "fig14_17_gamma_sweep")
    plt.close(fig)
    return [path]
