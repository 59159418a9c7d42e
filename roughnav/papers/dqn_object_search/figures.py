"""The figures of dqn_object_search: training curves (Figs. 12/13/15/16 analogues), one search
(Fig. 10), the two detectors, and the discount-factor sweep (Figs. 14/17) with its plotter for
``roughnav sweep dqn_object_search``."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib import patches
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from roughnav.envs.object_search import MOVING_RGBA, GoalTracker
from roughnav.evaluation import interval_estimate
from roughnav.papers.dqn_object_search.config import AGENTS
from roughnav.plotting import draw_layout, mean_band, save_figure, use_style
from roughnav.sim.arenas import Layout

MOVING = MOVING_RGBA[:3]
"""The moving obstacles' colour, as the simulation draws them (blue)."""


def plot_training(binned: pd.DataFrame) -> Figure:
    """Figs. 12/15 and 13/16 analogues: average reward, average TD error and cans reached per
    training episode against steps, DQN beside DDQN (mean and min-max band over seeds)."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for agent, label in (("dqn", "DQN"), ("ddqn", "Double DQN")):
        part = binned[binned["variant"] == agent]
        for ax, column in zip(axes, ("avg_return", "avg_td_error", "avg_goals"), strict=True):
            mean_band(ax, part, "timestep", column, label=f"{label}, mean over seeds")
    axes[0].set(ylabel="average cumulative reward per episode",
                title="Figs. 12 / 15 analogue: reward")  # fmt: skip
    axes[1].set(
        ylabel="average |TD error| (reward units)", title="Figs. 13 / 16 analogue: TD error"
    )
    axes[2].set(ylabel="cans reached per episode", title="training episodes: cans reached")
    for ax in axes:
        ax.set_xlabel("training step (environment steps)")
    axes[0].legend(title="band: min–max over seeds", fontsize=8, title_fontsize=8)
    fig.tight_layout()
    return fig


def plot_search(trace: pd.DataFrame, layout: Layout, dt: float, agent: str = "ddqn") -> Figure:
    """Fig. 10 analogue: the path of one search coloured by phase (exploring, driving to the
    assumed goal), the detection point, the assumed goal and the can, the static obstacles
    and the moving ones at the start and the end of the episode with their paths; beside it
    the detector's confidence over time with the thresholds to assume and confirm a goal."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.8), gridspec_kw={"width_ratios": [1.2, 1]})
    draw_layout(ax, layout, moving_at=None)  # static obstacles and the moving ones' paths
    end = float(trace["t"].iloc[-1]) * dt
    for m in layout.moving:
        for t, fill in ((0.0, True), (end, False)):
            x, y = m.position(t)
            ax.add_patch(patches.Circle((x, y), m.obstacle.half_x, fill=fill, lw=1.5,
                                        color=MOVING, alpha=0.9))  # fmt: skip
    assumed = trace["goal_x"].notna()
    ax.plot(trace["x"], trace["y"], color="0.6", lw=1, zorder=1)
    ax.scatter(trace["x"][~assumed], trace["y"][~assumed], s=9, color="tab:olive",
               label="robot, exploring")  # fmt: skip
    ax.scatter(trace["x"][assumed], trace["y"][assumed], s=9, color="tab:green",
               label="robot, driving to the assumed goal")  # fmt: skip
    first = trace.index[assumed]  # the first step with an assumed goal
    if len(first):
        row = trace.loc[first[0]]
        ax.plot(row["x"], row["y"], marker="D", color="tab:red", ms=7, ls="", label="detection")
        ax.plot(row["goal_x"], row["goal_y"], marker="x", color="tab:red", ms=9, ls="",
                label="assumed goal")  # fmt: skip
    ax.plot(trace["target_x"].iloc[0], trace["target_y"].iloc[0], marker="o", color="darkred",
            ms=8, ls="", label="can")  # fmt: skip
    ax.plot(trace["x"].iloc[0], trace["y"].iloc[0], marker="s", color="k", ms=6, ls="",
            label="start")  # fmt: skip
    speed = layout.moving[0].speed if layout.moving else 0.0
    handles = [
        patches.Patch(color="tab:orange", alpha=0.8, label="static obstacle"),
        patches.Patch(color=MOVING, label=f"moving obstacle ({speed:g} m/s) at t = 0 s"),
        patches.Patch(fill=False, color=MOVING, label=f"moving obstacle at t = {end:.1f} s"),
        Line2D([], [], ls=":", color="tab:red", lw=1, label="moving obstacle's path"),
    ]
    ax.legend(handles=ax.get_legend_handles_labels()[0] + handles, fontsize=7,
              loc="upper left", bbox_to_anchor=(1.0, 1.0))  # fmt: skip
    outcome = "reached" if (trace["event"] == "reached").any() else "not reached"
    ax.set_title(
        f"Fig. 10 analogue: one {agent.upper()} search ({outcome}, {len(trace) - 1} steps)"
    )
    tracker = GoalTracker()
    ax2.plot(trace["t"] * dt, trace["confidence"], color="tab:purple", label="confidence")
    for level, text, style in ((tracker.assume_at, "assume a goal", "--"),
                               (tracker.confirm_above, "confirm it", ":")):  # fmt: skip
        ax2.axhline(level, color="0.5", ls=style, lw=1, label=f"{level:.2f}: {text}")
    ax2.set(xlabel="time (s)", ylabel="detector confidence (0–1)", ylim=(0, 1.02),
            title="detector confidence along the search")  # fmt: skip
    ax2.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig


def search_caption(trace: pd.DataFrame, dt: float, agent: str = "ddqn") -> str:
    """What the Fig. 10 analogue shows, in one or two sentences computed from ``trace``."""
    steps = len(trace) - 1
    reached = "reaches" if (trace["event"] == "reached").any() else "does not reach"
    assumed = trace.index[trace["goal_x"].notna()]
    if not len(assumed):
        return (
            f"The {agent.upper()} robot never assumes a goal in {steps} steps ({steps * dt:.0f} s)."
        )
    row = trace.loc[assumed[0]]
    when = "at the start" if row["t"] == 0 else f"after {row['t']:.0f} steps of search"
    return (
        f"The {agent.upper()} robot {reached} the can in {steps} steps ({steps * dt:.0f} s): it "
        f"assumes a goal {when}, at a confidence of {row['confidence']:.2f} (threshold "
        f"{GoalTracker().assume_at:.2f}), {_distance(row)} m from the can, and drives to it."
    )


def _distance(row: pd.Series) -> str:
    return f"{math.hypot(row['x'] - row['target_x'], row['y'] - row['target_y']):.1f}"


def training_caption(per_seed: pd.DataFrame, binned: pd.DataFrame) -> str:
    """What the Figs. 12/13/15/16 analogue shows: the TD error's change and the reward's peak
    and end for each agent (means over seeds), in two sentences."""
    m = per_seed.groupby("agent").mean(numeric_only=True)
    curve = binned.groupby(["variant", "timestep"])["avg_return"].mean()
    td, reward = [], []
    for agent, name in (("dqn", "DQN"), ("ddqn", "DDQN")):
        early, late = m.at[agent, "td_error_early"], m.at[agent, "td_error_late"]
        verb = "rises" if late > early else "falls"
        td.append(f"{name}'s {verb} from {early:.1f} to {late:.1f}")
        c = curve[agent]
        reward.append(
            f"{name}'s peaks at {c.max():.0f} near step {c.idxmax():,.0f} and ends at "
            f"{c.iloc[-1]:.0f}, {1 - c.iloc[-1] / c.max():.0%} below its peak"
        )
    return (
        f"Mean |TD error|, the first quarter after learning starts against the last: "
        f"{'; '.join(td)} (the paper's Figs. 13/16 show it falling). Average reward: "
        f"{'; '.join(reward)}."
    )


def agreement_caption(agreement: pd.DataFrame) -> str:
    """What the detector comparison shows, in one sentence from :func:`agreement_summary`."""
    v = dict(zip(agreement["quantity"], agreement["value"], strict=True))
    return (
        f"Over {v['views']:.0f} views the two detectors agree on whether the can is seen in "
        f"{v['seen by both or neither']:.0%} of them and on the side of the 0.70 threshold in "
        f"{v['same side of the 0.70 threshold']:.0%}; the pixel detector's position error has "
        f"a median of {v['pixel position error, median (m)']:.2f} m."
    )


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
    axes[0].set(xlabel="distance to the can (m)", ylabel="detection rate (share of views)",
                ylim=(0, 1.05), title="detection rate by distance")  # fmt: skip
    assume = GoalTracker().assume_at
    axes[1].axhline(assume, color="0.5", ls="--", lw=1, label=f"{assume:.2f}: assume a goal")
    axes[1].set(xlabel="distance to the can (m)", ylabel="confidence (0–1)",
                title="confidence of the views in which the can is seen")  # fmt: skip
    axes[0].legend(title="detector", fontsize=8)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_gamma_sweep(merged: pd.DataFrame) -> Figure:
    """Figs. 14 / 17 analogue: average cumulative reward against steps for each gamma, one
    panel per agent (mean and min-max band over seeds), and the test goals against gamma."""
    curves = merged[merged["metric"] == "avg_return"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
    for ax, agent, number in zip(axes[:2], AGENTS, ("14", "17"), strict=True):
        part = curves[curves["agent"] == agent]
        for gamma, g in part.groupby("gamma", sort=True):
            mean_band(ax, g, "timestep", "value", label=f"γ = {gamma:g}")
        ax.set(xlabel="training step (environment steps)",
               ylabel="average cumulative reward per episode",
               title=f"Fig. {number} analogue: {agent.upper()}")  # fmt: skip
        ax.legend(fontsize=8, title="band: min–max over seeds", title_fontsize=8)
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
    axes[2].set(xlabel="discount factor γ", ylabel="cans reached per test run (IQM, 95 % CI)",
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


def plot_ceilings(table: pd.DataFrame, paper: dict[str, tuple[float, float, float]]) -> Figure:
    """The oracle ceilings (issue #18): cans per 100 episodes of the perfect and the detector
    searcher under each reading, a dot with its 95 % bootstrap CI over episodes (open
    markers: a count cut by the episode cap, so a lower bound), against Table 3's means and
    best run (``paper``: agent -> mean, std, max). Readings the rule rules out are named so."""
    readings = list(dict.fromkeys(table["reading"]))
    fig, ax = plt.subplots(figsize=(10, 0.42 * len(readings) + 2.4))
    y = np.arange(len(readings))
    searchers = ((-0.15, "perfect", "#333333", "o"), (0.15, "detector", "#d08020", "s"))
    for offset, searcher, colour, marker in searchers:
        part = table[table["searcher"] == searcher].set_index("reading").reindex(readings)
        err = [part["goals_per_100"] - part["ci_low"], part["ci_high"] - part["goals_per_100"]]
        ax.errorbar(part["goals_per_100"], y + offset, xerr=err, fmt="none", ecolor=colour,
                    capsize=2, lw=1)  # fmt: skip
        cut = (part["cut_share"] > 0).to_numpy()
        ax.scatter(part["goals_per_100"][~cut], (y + offset)[~cut], color=colour, marker=marker,
                   zorder=3, label=f"{searcher} searcher (95 % CI)")  # fmt: skip
        ax.scatter(part["goals_per_100"][cut], (y + offset)[cut], facecolor="white",
                   edgecolor=colour, marker=marker, zorder=3,
                   label=f"{searcher}, some episodes cut at the cap (lower bound)")  # fmt: skip
    styles = (("dqn", "DQN mean", ":"), ("ddqn", "DDQN mean", "--"))
    for agent, label, style in styles:
        ax.axvline(paper[agent][0], color="tab:blue", ls=style, lw=1, label=f"paper: {label}")
    ax.axvline(max(v[2] for v in paper.values()), color="tab:red", lw=1.2,
               label="paper: best test run")  # fmt: skip
    out = table.groupby("reading")["ruled_out"].first()
    ax.set_xscale("log")
    ax.set_yticks(y, [f"{r}  (ruled out)" if out[r] else r for r in readings])
    ax.invert_yaxis()
    ax.set(xlabel="cans reached per 100 episodes (log scale)",
           ylabel="reading: step limit / spawn / control period",
           title="Oracle ceilings of the search (ghost robot)")  # fmt: skip
    fig.legend(*ax.get_legend_handles_labels(), fontsize=8, loc="lower center", ncol=3)
    fig.tight_layout(rect=(0.0, 0.1, 1.0, 1.0))
    return fig
