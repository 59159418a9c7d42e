"""hindsight_goal_conditioned's figures: the self-supervised labels, the model's accuracy per
horizon, Table I, the Fig. 4 analogue (drives over the class map), the Fig. 5 analogue
(scored candidate sequences) and the Fig. 6 analogue (a waypoint run)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from roughnav.papers.hindsight_goal_conditioned.config import CLASSES

CLASS_COLOURS = ("#7fbf5f", "#e8c547", "#d9603b", "#303030")
"""Smooth, medium, rough, obstacle (or collision)."""
CLASS_MAP = ListedColormap(CLASS_COLOURS)
CONTROLLER_COLOURS = {"hindsight": "tab:blue", "final_goal": "tab:purple", "goal_only": "tab:red"}
SPEED = 1.0
"""m/s the candidate sequences are drawn at (the buggy's cruise at throttle 0.5)."""
WHEELBASE = 0.52
"""m: :class:`~roughnav.sim.robots.CarLike`'s default."""


def _class_legend(ax: plt.Axes, last: str = "obstacle", loc: str = "upper right") -> None:
    names = (*CLASSES[:3], last)
    ax.legend(
        handles=[Patch(color=c, label=n) for c, n in zip(CLASS_COLOURS, names, strict=True)],
        loc=loc,
        fontsize=8,
        framealpha=0.85,
    )


def _map(
    ax: plt.Axes, class_map: np.ndarray, extent: tuple[float, ...], alpha: float = 1.0
) -> None:
    ax.imshow(
        class_map,
        origin="lower",
        extent=extent,
        cmap=CLASS_MAP,
        vmin=-0.5,
        vmax=3.5,
        alpha=alpha,
        interpolation="nearest",
    )
    ax.set(xlabel="x (m)", ylabel="y (m)")


def plot_labels(
    class_map: np.ndarray,
    extent: tuple[float, ...],
    path: np.ndarray,
    labels: np.ndarray,
    calibration: pd.DataFrame,
    thresholds: tuple[float, float],
) -> plt.Figure:
    """The generator's classes, the classes the IMU measured along a random drive over the
    same ground, and the RMS acceleration by true class with the thresholds."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    _map(axes[0], class_map, extent)
    axes[0].set_title("generator's ground truth")
    _class_legend(axes[0])
    _map(axes[1], class_map, extent, alpha=0.25)
    axes[1].scatter(path[:, 0], path[:, 1], c=[CLASS_COLOURS[k] for k in labels], s=9)
    axes[1].set_title("measured by the IMU along a random drive")
    _class_legend(axes[1], "collision")
    ok = calibration[~calibration["bumped"]]
    bins = np.linspace(0.0, float(np.quantile(ok["rms"], 0.99)) + 0.5, 40)
    for k, name in enumerate(CLASSES[:3]):
        vals = ok.loc[ok["true_class"] == k, "rms"]
        axes[2].hist(
            vals,
            bins=bins,
            alpha=0.55,
            color=CLASS_COLOURS[k],
            density=True,
            label=f"true {name} ({len(vals)} steps)",
        )
    for t in thresholds:
        axes[2].axvline(t, color="k", ls="--", lw=1)
    axes[2].plot([], [], "k--", lw=1, label="thresholds")
    axes[2].set(
        xlabel="RMS acceleration over 20 samples at 60 Hz (m/s²)",
        ylabel="density",
        title="measured roughness by true class",
    )
    axes[2].legend(fontsize=8)
    fig.suptitle("Self-supervised labels: terrain classes from the simulated IMU (Sec. III-C)")
    fig.tight_layout()
    return fig


def plot_accuracy(table: pd.DataFrame, paper: Mapping[str, float]) -> plt.Figure:
    """Held-out accuracy against the horizon, mean and min-max over seeds, the floor of the
    most common class, and the paper's two reported points (real data)."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(table["horizon"], table["accuracy"], "o-", label="ours (mean over seeds)")
    ax.fill_between(
        table["horizon"],
        table["min over seeds"],
        table["max over seeds"],
        alpha=0.2,
        label="min-max over seeds",
    )
    ax.plot(table["horizon"], table["majority floor"], "k:", label="always the most common class")
    ax.plot([1, 16], [paper["h1"], paper["h16"]], "s", color="tab:red", label="paper (real data)")
    ax.set(
        xlabel="horizon step",
        ylabel="accuracy of the most likely class",
        ylim=(0, 1),
        title="Terrain model: prediction accuracy against horizon",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_table1(table: pd.DataFrame) -> plt.Figure:
    """Table I as bars: ours (with 95 % CIs) beside the paper's, per policy and class."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = np.arange(len(CLASSES))
    for ax, policy in zip(axes, ("on_policy", "random"), strict=True):
        part = table[table["policy"] == policy].set_index("class").reindex(list(CLASSES))
        err = np.vstack([part["ours"] - part["ci_low"], part["ci_high"] - part["ours"]])
        ax.bar(x - 0.2, part["paper"], 0.4, color="0.7", label="paper")
        ax.bar(x + 0.2, part["ours"], 0.4, yerr=err, capsize=3, color=CLASS_COLOURS, label="ours")
        ax.set_xticks(x, list(CLASSES))
        ax.set(title=policy.replace("_", "-"), ylabel="share of steps")
        ax.legend()
    fig.suptitle("Table I analogue: terrain traversed on-policy and random (95 % CIs)")
    fig.tight_layout()
    return fig


def plot_drives(paths: Mapping[str, np.ndarray], extent: tuple[float, ...]) -> plt.Figure:
    """Fig. 4 analogue: the first test drive of the stage-1 planner and of random steering
    over the class map, each step coloured by the class the IMU measured."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 5))
    for ax, name in zip(axes, ("on_policy", "random"), strict=True):
        _map(ax, paths["drive_class_map"], extent, alpha=0.35)
        path, labels = paths[f"{name}_path"], paths[f"{name}_labels"]
        ax.plot(path[:, 0], path[:, 1], "-", color="0.3", lw=0.8)
        ax.scatter(path[:, 0], path[:, 1], c=[CLASS_COLOURS[k] for k in labels], s=14, zorder=3)
        ax.plot(*path[0], "k^", ms=9, label="start")
        ax.set_title(f"{name.replace('_', '-')}: {len(path)} steps")
        ax.legend(loc="lower left", fontsize=8)
    _class_legend(axes[1], "collision")
    fig.suptitle("Fig. 4 analogue: a test drive, measured classes (background: generator's)")
    fig.tight_layout()
    return fig


def rollout(pose: tuple[float, float, float], sequence: np.ndarray, dt: float) -> np.ndarray:
    """Where a steering sequence takes the buggy by the kinematic bicycle at :data:`SPEED`:
    ``(H + 1, 2)`` points from ``pose`` (x, y, yaw)."""
    x, y, yaw = pose
    out = [(x, y)]
    for a in sequence:
        yaw += SPEED * dt * math.tan(0.5 * float(np.clip(a, -1, 1))) / WHEELBASE
        x, y = x + SPEED * dt * math.cos(yaw), y + SPEED * dt * math.sin(yaw)
        out.append((x, y))
    return np.array(out)


def plot_candidates(
    class_map: np.ndarray,
    extent: tuple[float, ...],
    pose: tuple[float, float, float],
    sequences: np.ndarray,
    scores: np.ndarray,
    goal: tuple[float, float] | None,
    dt: float,
    title: str,
) -> plt.Figure:
    """Fig. 5 analogue: the K candidate sequences of one planning step, drawn where the
    kinematic bicycle would take them, coloured by the planner's score (green high, red low;
    the best bold)."""
    fig, ax = plt.subplots(figsize=(6.5, 6))
    _map(ax, class_map, extent, alpha=0.45)
    order = np.argsort(scores)
    norm = (scores - scores.min()) / max(float(np.ptp(scores)), 1e-9)
    cmap = plt.get_cmap("RdYlGn")
    for i in order:
        line = rollout(pose, sequences[i], dt)
        ax.plot(line[:, 0], line[:, 1], color=cmap(norm[i]), lw=0.8, alpha=0.8)
    best = rollout(pose, sequences[order[-1]], dt)
    ax.plot(best[:, 0], best[:, 1], color="darkgreen", lw=3, label="best sequence")
    worst = rollout(pose, sequences[order[0]], dt)
    ax.plot(worst[:, 0], worst[:, 1], color="darkred", lw=3, label="worst sequence")
    if goal is not None:
        ax.plot(*goal, "y*", ms=18, mec="k", label="waypoint")
    ax.plot(pose[0], pose[1], "k^", ms=9, label="vehicle")
    span = SPEED * dt * sequences.shape[1] + 1.0
    ax.set(
        xlim=(pose[0] - span, pose[0] + span), ylim=(pose[1] - span, pose[1] + span), title=title
    )
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_waypoints(
    paths: Mapping[str, np.ndarray], extent: tuple[float, ...], rows: pd.DataFrame
) -> plt.Figure:
    """Fig. 6 analogue: one run through the successive waypoints by each controller, over the
    class map."""
    fig, ax = plt.subplots(figsize=(7.5, 7))
    _map(ax, paths["waypoint_class_map"], extent, alpha=0.5)
    wps = paths["waypoints"]
    for name, colour in CONTROLLER_COLOURS.items():
        key = f"{name}_waypoint_path"
        if key in paths and len(paths[key]):
            row = rows[rows["controller"] == name].iloc[0]
            path = paths[key]
            ax.plot(
                path[:, 0],
                path[:, 1],
                color=colour,
                lw=1.8,
                label=f"{name}: {int(row['reached'])} of {int(row['waypoints'])} reached",
            )
    ax.plot(wps[:, 0], wps[:, 1], "y*", ms=16, mec="k", ls="none", label="waypoints")
    for k, (x, y) in enumerate(wps, 1):
        ax.annotate(str(k), (x, y), xytext=(5, 5), textcoords="offset points", fontsize=9)
    ax.set_title("Fig. 6 analogue: one run through successive waypoints")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_fits(log: pd.DataFrame) -> plt.Figure:
    """Training loss of every fit (stage: terrain, hindsight, final_goal), per seed."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for (stage, seed), part in log.groupby(["stage", "seed"]):
        smooth = part["loss"].rolling(max(1, len(part) // 50), min_periods=1).mean()
        ax.plot(part["step"], smooth, lw=1, label=f"{stage} seed {seed}")
    ax.set(
        xlabel="gradient step",
        ylabel="loss (running mean)",
        yscale="log",
        title="Model fits: training loss",
    )
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
