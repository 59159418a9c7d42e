"""The tables and analyses of dqn_object_search.

Training cost and curves (Figs. 12/13/15/16 data), Table 3 per seed and beside the paper, the
DDQN gain with its CI, the geometric detector against the pixel detector, and the tables of
the discount-factor sweep (Figs. 14/17).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from roughnav.envs.object_search import CAMERA_MOUNT
from roughnav.evaluation import Estimate, difference_estimate, interval_estimate
from roughnav.papers.dqn_object_search.config import AGENTS
from roughnav.papers.dqn_object_search.train import make_env
from roughnav.sim.sensors import ColourDetector, GeometricDetector

PAPER_TRAINING_HOURS = 15.0
"""Sec. 4: training 150,000 steps "took around 15 h" (one agent; i7-9750H + GTX 1650)."""

PAPER_TABLE3 = {"dqn": (150.0, 11.22, 163.0), "ddqn": (158.0, 10.88, 171.0)}
"""Table 3: mean, sample std and max goals over five tests of 100 episodes."""


# -- training -----------------------------------------------------------------------------------


def training_cost(records: list[dict[str, Any]], total_steps: int) -> pd.DataFrame:
    """Per run: wall time, steps/s and device; then the mean per agent beside the paper's
    ~15 h for 150,000 steps (scaled to this run's steps)."""
    rows = [
        {
            "agent": r["variant"],
            "seed": r["seed"],
            "steps": total_steps,
            "wall_s": r["wall_seconds"],
            "steps_per_s": total_steps / r["wall_seconds"],
            "device": r["summary"]["device"],
            "episodes": r["summary"]["episodes"],
        }
        for r in records
    ]
    table = pd.DataFrame(rows)
    paper_s = PAPER_TRAINING_HOURS * 3600.0 * total_steps / 150_000
    table["paper_wall_s (15 h / 150k steps, scaled)"] = paper_s
    return table


def training_curves(episodes: pd.DataFrame, window: int = 100) -> pd.DataFrame:
    """Per (variant, seed): the running mean over ``window`` episodes of the return and of the
    TD error, against the step at each episode's end — the paper's "average cumulative reward
    (TD error) over 100" of Figs. 12, 13, 15, 16."""
    frames = []
    for (_variant, _seed), g in episodes.groupby(["variant", "seed"], sort=False):
        g = g.sort_values("timestep")
        frames.append(
            g.assign(
                avg_return=g["return"].rolling(window, min_periods=1).mean(),
                avg_td_error=g["td_error"].rolling(window, min_periods=1).mean(),
                avg_goals=g["goals"].rolling(window, min_periods=1).mean(),
            )[["variant", "seed", "timestep", "avg_return", "avg_td_error", "avg_goals"]]
        )
    return pd.concat(frames, ignore_index=True)


def bin_curves(curves: pd.DataFrame, total_steps: int, bins: int = 40) -> pd.DataFrame:
    """The running means of :func:`training_curves` averaged into ``bins`` equal step bins
    (labelled by their right edge), so that seeds line up for a mean and band."""
    edges = np.linspace(0, total_steps, bins + 1)[1:]
    label = edges[np.searchsorted(edges, curves["timestep"]).clip(0, bins - 1)]
    return (
        curves.assign(timestep=label)
        .groupby(["variant", "seed", "timestep"], as_index=False)
        .mean()
    )


# -- Table 3 ------------------------------------------------------------------------------------


def table3(per_run: pd.DataFrame) -> pd.DataFrame:
    """Per (agent, seed): mean, sample std and max goals over the test runs (Table 3)."""
    g = per_run.groupby(["variant", "seed"], sort=False)["goals"]
    out = g.agg(mean="mean", std=lambda x: x.std(ddof=1), max="max").reset_index()
    cols = per_run.groupby(["variant", "seed"], sort=False)[["collisions", "episodes"]].sum()
    out["collision_rate"] = (cols["collisions"] / cols["episodes"]).to_numpy()
    return out


def table3_summary(per_seed: pd.DataFrame) -> pd.DataFrame:
    """Table 3 beside ours: per agent, each statistic's IQM over seeds with its 95 % CI."""
    rows = []
    for agent in AGENTS:
        g = per_seed[per_seed["variant"] == agent]
        for i, stat in enumerate(("mean", "std", "max")):
            est = interval_estimate(g[stat].to_numpy(), metric="iqm")
            rows.append(
                {
                    "agent": agent.upper(),
                    "statistic": stat,
                    "paper": PAPER_TABLE3[agent][i],
                    "ours (IQM over seeds)": est.value,
                    "95% CI": f"[{est.low:.3g}, {est.high:.3g}]",
                    "seeds": est.n_runs,
                }
            )
    return pd.DataFrame(rows)


def ddqn_gain(per_seed: pd.DataFrame) -> dict[str, float]:
    """DDQN minus DQN mean goals, absolute and relative to DQN, with 95 % bootstrap CIs
    (seeds resampled within each agent)."""
    dqn = per_seed.loc[per_seed["variant"] == "dqn", "mean"].to_numpy()
    ddqn = per_seed.loc[per_seed["variant"] == "ddqn", "mean"].to_numpy()
    diff = difference_estimate(ddqn, dqn)
    nan = float("nan")
    rel = (
        difference_estimate(ddqn, dqn, relative=True)
        if np.all(dqn > 0)  # relative to zero goals is undefined
        else Estimate(nan, nan, nan, diff.n_runs)
    )
    return {
        "diff": diff.value,
        "diff_low": diff.low,
        "diff_high": diff.high,
        "relative": rel.value,
        "relative_low": rel.low,
        "relative_high": rel.high,
        "seeds": min(len(dqn), len(ddqn)),
    }


# -- the two detectors --------------------------------------------------------------------------


def detector_agreement(views: int, seed: int) -> pd.DataFrame:
    """Random robot poses in the search arena, each seen by both detectors.

    One row per view: the true distance and bearing of the can from the robot, whether each
    detector reports it, their confidences, and each one's position error (m) against the
    can's true position.
    """
    env = make_env(0.0).unwrapped
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    geometric = GeometricDetector(mount=CAMERA_MOUNT)
    pixel = ColourDetector(mount=CAMERA_MOUNT)
    rows = []
    while len(rows) < views:
        tx, ty = env.target
        # stand 0.6-4 m from the can, facing it within +-60 degrees, so most views can see it
        r, a = rng.uniform(0.6, 4.0), rng.uniform(-math.pi, math.pi)
        x, y = tx + r * math.cos(a), ty + r * math.sin(a)
        if not env.arena.is_free(x, y, env.robot.radius + 0.05):
            continue
        yaw = math.atan2(ty - y, tx - x) + rng.uniform(-math.pi / 3, math.pi / 3)
        env.robot.reset(x, y, yaw)
        row: dict[str, Any] = {"distance": r, "bearing": math.atan2(
            math.sin(math.atan2(ty - y, tx - x) - yaw), math.cos(math.atan2(ty - y, tx - x) - yaw)
        )}  # fmt: skip
        for name, det in (("geometric", geometric), ("pixel", pixel)):
            d = det.detect(env.robot, env.target_id)
            row[f"{name}_seen"] = d.position is not None
            row[f"{name}_confidence"] = d.confidence
            if d.position is None:
                row[f"{name}_error_m"] = math.nan
            else:
                c, s = math.cos(yaw), math.sin(yaw)
                wx = x + c * d.position[0] - s * d.position[1]
                wy = y + s * d.position[0] + c * d.position[1]
                row[f"{name}_error_m"] = math.hypot(wx - tx, wy - ty)
        rows.append(row)
        if len(rows) % 25 == 0:  # move the can now and then, for varied backgrounds
            env.place((x, y, yaw), env.arena.sample_free(rng, 0.3))
    env.close()
    return pd.DataFrame(rows)


def agreement_summary(views: pd.DataFrame) -> pd.DataFrame:
    """Detection rates, agreement and position errors of the two detectors."""
    both = views["geometric_seen"] & views["pixel_seen"]
    assumed = (views["geometric_confidence"] >= 0.7) == (views["pixel_confidence"] >= 0.7)
    rows = [
        ("views", len(views)),
        ("geometric detection rate", views["geometric_seen"].mean()),
        ("pixel detection rate", views["pixel_seen"].mean()),
        ("seen by both or neither", (views["geometric_seen"] == views["pixel_seen"]).mean()),
        ("same side of the 0.70 threshold", assumed.mean()),
        ("pixel position error, median (m)", views.loc[both, "pixel_error_m"].median()),
        ("pixel position error, 90th pct (m)", views.loc[both, "pixel_error_m"].quantile(0.9)),
        (
            "confidence difference, median |geo - pixel|",
            (views.loc[both, "geometric_confidence"] - views.loc[both, "pixel_confidence"])
            .abs()
            .median(),
        ),
    ]
    return pd.DataFrame(rows, columns=["quantity", "value"])


# -- the discount-factor sweep (Figs. 14, 17) ---------------------------------------------------


def sweep_rows(per_seed: pd.DataFrame, binned: pd.DataFrame) -> list[dict[str, Any]]:
    """What a sweep point reports (``metrics.json`` ``sweep_metrics``): per agent and seed the
    test goals and the final average training return, and the binned training curve."""
    rows: list[dict[str, Any]] = []
    for r in per_seed.to_dict("records"):
        base = {"agent": r["variant"], "seed": int(r["seed"])}
        rows.append({"metric": "test_goals_mean", "value": float(r["mean"]), **base})
    for (agent, seed), g in binned.groupby(["variant", "seed"], sort=False):
        base = {"agent": agent, "seed": int(seed)}
        g = g.sort_values("timestep")
        rows.append({"metric": "final_avg_return", "value": float(g["avg_return"].iloc[-1]),
                     **base})  # fmt: skip
        rows.extend(
            {"metric": "avg_return", "value": float(v), "timestep": int(t), **base}
            for t, v in zip(g["timestep"], g["avg_return"], strict=True)
        )
    return rows


def gamma_table(merged: pd.DataFrame) -> pd.DataFrame:
    """Per agent and gamma: final average training return and test goals, IQM over seeds with
    the 95 % CI's ends (``<metric>_low``, ``<metric>_high``)."""
    rows = []
    scalar = merged[merged["metric"].isin(["final_avg_return", "test_goals_mean"])]
    for (agent, gamma), g in scalar.groupby(["agent", "gamma"], sort=True):
        row: dict[str, Any] = {"agent": agent, "gamma": gamma}
        for metric in ("final_avg_return", "test_goals_mean"):
            est = interval_estimate(g.loc[g["metric"] == metric, "value"].to_numpy())
            row[metric] = est.value
            row[f"{metric}_low"], row[f"{metric}_high"] = est.low, est.high
            row["seeds"] = est.n_runs
        rows.append(row)
    return pd.DataFrame(rows)


def best_gamma(table: pd.DataFrame) -> dict[str, tuple[float, bool]]:
    """Per agent: the gamma with the highest final average training return (the paper's
    criterion in Figs. 14 and 17), and whether it is clearly best — its CI's lower end above
    every other gamma's upper end."""
    out = {}
    for agent, g in table.groupby("agent", sort=False):
        best = g["final_avg_return"].idxmax()
        others = g["final_avg_return_high"].drop(best)
        clear = bool(g.loc[best, "final_avg_return_low"] > others.max()) if len(others) else False
        out[agent] = (float(g.loc[best, "gamma"]), clear)
    return out
