"""The paper's Figs. 4 to 6 (:func:`plot_fig4`, :func:`plot_fig5`, :func:`plot_fig6`), the
figures of this paper's sweeps, and the plotter ``roughnav sweep ddpg_mapless`` calls
(:func:`sweep_figures`). The notebook draws Fig. 3 in its cell.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib import patches
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from roughnav.papers.ddpg_mapless.analysis import (
    DEVIATION_KEYS,
    budget_table,
    deviations_table,
    paper_success,
)
from roughnav.papers.ddpg_mapless.config import EVAL_WORLDS, TEST_FLOOR_VARIANT, VARIANTS
from roughnav.plotting import draw_layout, draw_targets, save_figure, use_style
from roughnav.sim.arenas import Layout

OBSTACLE = patches.Patch(color="tab:orange", alpha=0.8, label="obstacle")
"""The legend entry of the obstacles :func:`roughnav.plotting.draw_layout` draws."""
PROBE_STYLE = {"none": ("0.4", ":"), "static": ("tab:orange", "-"), "moving": ("tab:green", "--")}
"""Colour and line style of each Fig. 6 probe run."""


def _legend_below(ax: Axes, extra: list[Any], ncol: int = 2) -> None:
    """The axes' labelled artists and ``extra`` handles as a legend under the axes."""
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=[*handles, *extra], fontsize=7, ncol=ncol, loc="upper center",
              bbox_to_anchor=(0.5, -0.14))  # fmt: skip


def plot_fig4(runs: Mapping[str, tuple[Layout, pd.DataFrame]], agent: str) -> Figure:
    """Fig. 4: per evaluation world its layout and the agent's path to each target (the
    tables of :func:`~.analysis.fig4_runs`), each target a star in its path's colour."""
    fig, axes = plt.subplots(1, len(runs), figsize=(4.4 * len(runs), 5.2))
    for ax, (world, (layout, run)) in zip(np.atleast_1d(axes), runs.items(), strict=True):
        draw_layout(ax, layout)
        for k, (points, row) in enumerate(
            zip(run.attrs["trajectories"], run.to_dict("records"), strict=True), 1
        ):
            xy = np.asarray(points)
            (line,) = ax.plot(xy[:, 0], xy[:, 1], lw=1.2, label=f"target {k}: {row['outcome']}")
            ax.plot(row["goal_x"], row["goal_y"], marker="*", ms=11, color=line.get_color(),
                    mec="k", mew=0.5)  # fmt: skip
        star = Line2D([], [], marker="*", ms=10, color="0.6", mec="k", ls="", label="target")
        ax.set_title(f"world {world}")
        _legend_below(ax, [star, OBSTACLE])
    fig.suptitle(f"Fig. 4 analogue: {len(run)} targets per world ({agent})")
    fig.tight_layout()
    return fig


def plot_fig5(fig5: Mapping[str, Any]) -> Figure:
    """Fig. 5: the numbered targets of :func:`~.analysis.fig5_sequence`, driven by RRT* +
    pure pursuit (left) and by the DDPG agent (right), one colour per target's path."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.8))
    runs = {
        "rrt": [(r["trajectory"], "reached" if r["reached"] else "failed") for r in fig5["rrt"]],
        "ddpg": list(zip(fig5["ddpg"].attrs["trajectories"], fig5["ddpg"]["outcome"],
                         strict=True)),
    }  # fmt: skip
    titles = {"rrt": "Fig. 5a analogue: RRT* + pure pursuit",
              "ddpg": "Fig. 5b analogue: DDPG agent"}  # fmt: skip
    disc = patches.Patch(color="tab:green", alpha=0.35, label="target (numbered in order)")
    for ax, (name, paths) in zip(axes, runs.items(), strict=True):
        draw_layout(ax, fig5["layout"])
        draw_targets(ax, fig5["targets"])
        for k, (points, outcome) in enumerate(paths, 1):
            xy = np.asarray(points)
            ax.plot(xy[:, 0], xy[:, 1], lw=1.3, label=f"to target {k}: {outcome}")
        ax.set_title(titles[name])
        _legend_below(ax, [disc, OBSTACLE], ncol=3)
    fig.tight_layout()
    return fig


def _probe_lines(ax: Axes, traces: pd.DataFrame, column: str) -> None:
    for name, (color, ls) in PROBE_STYLE.items():
        part = traces[traces["probe"] == name]
        label = "no cube" if name == "none" else f"{name} cube"
        ax.plot(part["t_s"], part[column], color=color, ls=ls, label=label)


def plot_fig6(traces: pd.DataFrame, reactions: pd.DataFrame, seed: int, pose: int) -> Figure:
    """Fig. 6: top, one probe's commands over time (``seed``, start ``pose``; the robot's own
    v and omega) with the angular velocity's reaction to each cube; bottom, every probe's
    paired reactions (:func:`~.evaluate.probe_reactions`): reaction times of omega, and time
    slowed down, static (x) against moving (y), one colour per seed."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    one = traces[(traces["seed"] == seed) & (traces["pose"] == pose)]
    r = reactions[(reactions["seed"] == seed) & (reactions["pose"] == pose)].iloc[0]
    _probe_lines(axes[0, 0], one, "omega")
    _probe_lines(axes[0, 1], one, "v")
    for name in ("static", "moving"):
        t, censored = r[f"reaction_{name}_s"], r[f"{name}_censored"]
        what = f"no reaction before {t:.1f} s" if censored else f"reaction at {t:.1f} s"
        style = "-." if censored else "-"
        label = f"{name} cube: {what}"
        axes[0, 0].axvline(t, color=PROBE_STYLE[name][0], lw=0.8, ls=style, label=label)
    where = f"(seed {seed}, pose {pose})"
    axes[0, 0].set(xlabel="time (s)", ylabel="ω (rad/s)")
    axes[0, 0].set_title(f"Fig. 6a analogue: angular velocity {where}")
    axes[0, 1].set(xlabel="time (s)", ylabel="v (m/s)")
    axes[0, 1].set_title(f"Fig. 6b analogue: linear velocity {where}")
    for ax in axes[0]:
        ax.legend(fontsize=7)
    censored = reactions["static_censored"] | reactions["moving_censored"]
    _paired(axes[1, 0], reactions, ("reaction_static_s", "reaction_moving_s"), censored,
            "a run with no reaction (censored)")  # fmt: skip
    axes[1, 0].set(xlabel="ω reaction to the static cube (s)",
                   ylabel="ω reaction to the moving cube (s)")  # fmt: skip
    axes[1, 0].set_title("every probe: below the line, the moving cube is reacted to earlier")
    collided = reactions["outcome_moving"] == "collision"
    _paired(axes[1, 1], reactions, ("slow_static_s", "slow_moving_s"), collided,
            "the moving-cube run collides")  # fmt: skip
    axes[1, 1].set(xlabel="time slowed down, static cube (s)",
                   ylabel="time slowed down, moving cube (s)")  # fmt: skip
    axes[1, 1].set_title("every probe: above the line, slowed down longer for the moving cube")
    fig.tight_layout()
    return fig


def _paired(
    ax: Axes, table: pd.DataFrame, xy: tuple[str, str], flag: pd.Series, flagged: str
) -> None:
    """``table[y]`` against ``table[x]`` (``xy``), one colour per seed, the rows of ``flag``
    as crosses (``flagged`` says what they are), with the line y = x."""
    x, y = xy
    seeds = sorted(table["seed"].unique())
    for i, s in enumerate(seeds):
        for mark, rows in (("o", ~flag), ("X", flag)):
            part = table[(table["seed"] == s) & rows]
            ax.scatter(part[x], part[y], marker=mark, color=f"C{i}", s=36, alpha=0.8)
    top = float(np.nanmax(table[[x, y]].to_numpy())) if len(table) else 1.0
    ax.plot([0, top * 1.05], [0, top * 1.05], color="0.5", ls="--", lw=1)
    handles = [Line2D([], [], marker="o", ls="", color=f"C{i}", label=f"seed {s}")
               for i, s in enumerate(seeds)]  # fmt: skip
    handles += [Line2D([], [], marker="X", ls="", color="0.4", label=flagged),
                Line2D([], [], color="0.5", ls="--", label="same for both cubes")]  # fmt: skip
    ax.legend(handles=handles, fontsize=7)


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
                first = world == next(w for w in worlds if w in paper)
                ax.hlines(paper[world], j - 0.45, j + 0.45, color="0.3", ls="--", lw=1,
                          label="paper" if first else None)  # fmt: skip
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
