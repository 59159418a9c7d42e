"""a3c_rough_terrain's figures: the Figs. 5-6 analogues (training curves), the Figs. 7-8
analogues (a test path over the elevation map and its height profile), the failure breakdown
and the throughput against the worker count."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.patches import Patch

from roughnav.papers.a3c_rough_terrain.evaluate import OUTCOMES
from roughnav.plotting import mean_band

OUTCOME_COLOURS = {
    "success": "tab:green",
    "stuck": "tab:orange",
    "flip": "tab:red",
    "off_terrain": "tab:purple",
    "timeout": "0.6",
}


def _band_legend(ax: plt.Axes, table: pd.DataFrame) -> None:
    handles, _ = ax.get_legend_handles_labels()
    if table["seed"].nunique() > 1:
        handles.append(Patch(color="0.5", alpha=0.2, label="shaded: min-max over seeds"))
    ax.legend(handles=handles, loc="best")


def plot_training_curves(curves: pd.DataFrame, window: int) -> plt.Figure:
    """Fig. 5 (cumulative reward per episode) and Fig. 6 (steps per episode) analogues, each
    averaged over the last ``window`` episodes, mean and min-max band over seeds; the
    training success rate beside them."""
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for ax, column, label, title in (
        (axes[0], "return", "cumulative reward per episode", "Fig. 5 analogue: cumulative reward"),
        (axes[1], "steps", "steps per episode", "Fig. 6 analogue: steps per episode"),
        (axes[2], "success", "goals reached (share of episodes)", "training success rate"),
    ):
        if curves.empty:
            ax.text(0.5, 0.5, "no training episode ended", ha="center", transform=ax.transAxes)
        else:
            mean_band(ax, curves, "episode", column, label="A3C")
        ax.set(
            xlabel="training episode (all workers)",
            ylabel=f"{label}, last {window} episodes",
            title=title,
        )
        _band_legend(ax, curves)
    fig.tight_layout()
    return fig


def plot_path(episode: Mapping[str, Any], title: str) -> plt.Figure:
    """Figs. 7-8 analogue: the top view (elevation map, the path, start S and goal E) and
    the side view (the terrain's height under the path, and the vehicle's chassis centre,
    against the distance driven)."""
    poses, heights = np.asarray(episode["poses"]), np.asarray(episode["heights"])
    x_min, x_max, y_min, y_max = episode["extent"]
    fig, (top, side) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.3]})
    im = top.imshow(heights, origin="lower", extent=(x_min, x_max, y_min, y_max), cmap="terrain")
    fig.colorbar(im, ax=top, label="terrain height (m)", shrink=0.8)
    colour = OUTCOME_COLOURS[episode["outcome"]]
    top.plot(poses[:, 0], poses[:, 1], color=colour, lw=2, label=f"path ({episode['outcome']})")
    top.plot(*poses[0, :2], "ko", ms=8)
    top.annotate("S", poses[0, :2], xytext=(6, 6), textcoords="offset points", weight="bold")
    gx, gy = episode["goal"]
    top.add_patch(plt.Circle((gx, gy), 0.5, fill=False, color="k", lw=1.5))
    top.annotate("E", (gx, gy), xytext=(6, 6), textcoords="offset points", weight="bold")
    top.set(xlabel="x (m)", ylabel="y (m)", title="top view", aspect="equal")
    top.legend(loc="lower right")
    driven = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1))]
    )
    res = float(episode["resolution"])
    cols = np.clip(np.round((poses[:, 0] - x_min) / res).astype(int), 0, heights.shape[1] - 1)
    rows = np.clip(np.round((poses[:, 1] - y_min) / res).astype(int), 0, heights.shape[0] - 1)
    ground = heights[rows, cols]
    side.fill_between(
        driven, ground.min() - 0.3, ground, color="0.8", label="terrain under the path"
    )
    side.plot(driven, poses[:, 2], color=colour, lw=2, label="vehicle (chassis centre)")
    side.set(xlabel="distance driven (m)", ylabel="height (m)", title="side view")
    side.legend(loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_outcomes(shares: pd.DataFrame) -> plt.Figure:
    """How the test episodes end, per policy and Table I cell (stacked shares)."""
    policies = list(dict.fromkeys(shares["policy"]))
    fig, axes = plt.subplots(
        1, len(policies), figsize=(5 * len(policies), 4), sharey=True, squeeze=False
    )
    for ax, policy in zip(axes[0], policies, strict=True):
        part = shares[shares["policy"] == policy].set_index("condition")
        bottom = np.zeros(len(part))
        for o in OUTCOMES:
            ax.bar(part.index, part[o], bottom=bottom, color=OUTCOME_COLOURS[o], label=o)
            bottom += part[o].to_numpy()
        ax.set(title=policy, xlabel="terrain (m², % traversable)", ylim=(0, 1))
        ax.tick_params(axis="x", rotation=45)
    axes[0, 0].set_ylabel("share of test episodes")
    axes[0, -1].legend(loc="upper right")
    fig.tight_layout()
    return fig


def plot_throughput(scaling: pd.DataFrame) -> plt.Figure:
    """Training throughput (env steps/s, all workers and per worker) against the worker count,
    one line per machine."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for machine, part in scaling.groupby("machine", sort=False):
        (line,) = ax.plot(part["workers"], part["steps_per_s"], "o-", label=f"{machine}: total")
        ax.plot(
            part["workers"],
            part["steps_per_s_per_worker"],
            "s--",
            color=line.get_color(),
            label=f"{machine}: per worker",
        )
    ax.set(xlabel="A3C workers", ylabel="environment steps per second", title="training throughput")
    ax.legend(loc="best")
    fig.tight_layout()
    return fig
