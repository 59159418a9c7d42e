"""Tables and the claims' estimates of hindsight_goal_conditioned, from the runs' artifacts."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from roughnav.evaluation import Estimate, seed_groups, two_level_bootstrap, two_level_difference
from roughnav.experiment import RunSpec
from roughnav.papers.hindsight_goal_conditioned.config import CLASSES, HindsightConfig
from roughnav.sim.terrain import TerrainClass
from roughnav.verdicts import Row

SEEN = {
    "smooth": "section 4",
    "medium": "section 4",
    "rough": "section 4",
    "collision": "section 4",
    "random": "section 4",
    "accuracy": "section 3",
    "waypoints": "section 6",
    "keeps": "section 6",
    "hindsight": "section 7",
    "plans": "section 4",
    "underwater": "",
}
"""Where the notebook shows each claim's evidence, by the first word of the claim id."""


def load_csv(specs: Sequence[RunSpec], artifact: str) -> pd.DataFrame:
    """One artifact CSV of every run, with a ``seed`` column, in seed order."""
    parts = [pd.read_csv(s.artifact(artifact)).assign(seed=s.seed) for s in specs]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


# -- labels ------------------------------------------------------------------------------------


def thresholds_from(calibration: pd.DataFrame) -> tuple[float, float]:
    """The middles between the median RMS of smooth and medium, and of medium and rough
    steps of a calibration drive (by the generator's class under the vehicle, bumps left out)."""
    ok = calibration[~calibration["bumped"]]
    med = ok.groupby("true_class")["rms"].median()
    return (
        float(0.5 * (med[TerrainClass.SMOOTH] + med[TerrainClass.MEDIUM])),
        float(0.5 * (med[TerrainClass.MEDIUM] + med[TerrainClass.ROUGH])),
    )


def confusion(steps: pd.DataFrame) -> pd.DataFrame:
    """Rows: the generator's class under the vehicle; columns: the measured label; each row
    the shares of its steps (a row sums to 1), with the row's step count."""
    names = {int(c): c.name.lower() for c in TerrainClass}
    table = pd.crosstab(
        steps["true_class"].map(names), steps["label"].map(names), normalize="index"
    )
    table = table.reindex(
        index=[n for n in names.values() if n in table.index],
        columns=list(names.values()),
        fill_value=0.0,
    )
    table["steps"] = steps["true_class"].map(names).value_counts().reindex(table.index)
    table.index.name, table.columns.name = "true class", "measured"
    return table


def label_agreement(steps: pd.DataFrame) -> float:
    """Share of non-obstacle steps whose measured label is the generator's class."""
    ok = steps[steps["true_class"] < TerrainClass.OBSTACLE]
    return float((ok["label"] == ok["true_class"]).mean())


# -- Table I -----------------------------------------------------------------------------------


def table1(drives: pd.DataFrame, reported: Mapping[str, Any]) -> pd.DataFrame:
    """Table I: per policy and class, our share (mean of per-seed means) with its two-level
    95 % CI beside the paper's."""
    rows = []
    for policy, paper_key in (("on_policy", "on_policy"), ("random", "random")):
        part = drives[drives["policy"] == policy]
        for c in CLASSES:
            est = two_level_bootstrap(seed_groups(part, c))
            rows.append(
                {
                    "policy": policy,
                    "class": c,
                    "paper": reported["table1"][paper_key][c],
                    "ours": est.value,
                    "ci_low": est.low,
                    "ci_high": est.high,
                    "n": est.n,
                }
            )
    return pd.DataFrame(rows)


def accuracy_table(accuracy: pd.DataFrame) -> pd.DataFrame:
    """Held-out accuracy per horizon step: mean, min and max over seeds, and the floor of
    always guessing the most common class."""
    g = accuracy.groupby("horizon")
    return pd.DataFrame(
        {
            "accuracy": g["accuracy"].mean(),
            "min over seeds": g["accuracy"].min(),
            "max over seeds": g["accuracy"].max(),
            "majority floor": g["majority_floor"].mean(),
            "windows per seed": g["windows"].mean(),
        }
    ).reset_index()


def waypoint_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per controller: waypoints reached of 8 (mean with its CI), terrain shares along the
    runs, and how runs ended."""
    rows = []
    for name, part in runs.groupby("controller", sort=False):
        est = two_level_bootstrap(
            seed_groups(part.assign(share=part["reached"] / part["waypoints"]), "share")
        )
        row = {
            "controller": name,
            "reached (share)": est.value,
            "ci_low": est.low,
            "ci_high": est.high,
            "reached of 8 (mean)": float(part["reached"].mean()),
            "n": est.n,
        }
        row.update({f"{c} share": float(part[c].mean()) for c in CLASSES})
        row["ended in collision"] = float((part["ended_by"] == "collision").mean())
        row["ended in a stall"] = float((part["ended_by"] == "stall").mean())
        rows.append(row)
    return pd.DataFrame(rows)


# -- claims ------------------------------------------------------------------------------------


def claim_estimates(
    drives: pd.DataFrame, runs: pd.DataFrame, accuracy: pd.DataFrame
) -> dict[str, Estimate | str]:
    """Every claim's metric (the ``metric`` of its rule) from the test stage's tables."""
    on, rnd = drives[drives["policy"] == "on_policy"], drives[drives["policy"] == "random"]
    out: dict[str, Estimate | str] = {}
    for c in CLASSES:
        out[f"{c}_on_policy"] = two_level_bootstrap(seed_groups(on, c))
    out["random_smooth"] = two_level_bootstrap(seed_groups(rnd, "smooth"))
    out["smooth_gain"] = two_level_difference(seed_groups(on, "smooth"), seed_groups(rnd, "smooth"))
    out["collision_reduction"] = two_level_difference(
        seed_groups(on, "collision"), seed_groups(rnd, "collision")
    )
    out["plan_time_s"] = two_level_bootstrap(seed_groups(on.assign(s=on["plan_ms"] / 1e3), "s"))
    h1 = accuracy[accuracy["horizon"] == 1]
    hmax = accuracy[accuracy["horizon"] == accuracy["horizon"].max()]
    out["accuracy_h1"] = two_level_bootstrap(seed_groups(h1, "accuracy"))
    drop = hmax.set_index("seed")["accuracy"] - h1.set_index("seed")["accuracy"]
    out["accuracy_drop"] = two_level_bootstrap([[v] for v in drop.to_numpy()])
    share = runs.assign(share=runs["reached"] / runs["waypoints"])
    by = {name: part for name, part in share.groupby("controller")}
    out["waypoints_reached"] = two_level_bootstrap(seed_groups(by["hindsight"], "share"))
    out["goal_smooth_gain"] = two_level_difference(
        seed_groups(by["hindsight"], "smooth"), seed_groups(by["goal_only"], "smooth")
    )
    out["hindsight_gain"] = two_level_difference(
        seed_groups(by["hindsight"], "share"), seed_groups(by["final_goal"], "share")
    )
    return out


def deviations(config: HindsightConfig, paper: HindsightConfig) -> list[str]:
    """The deviations from the paper every measurement of ``config`` carries."""
    out = [
        "PyBullet simulation of a 1:5 buggy on generated classed ground, where the paper's "
        "simulator is not described",
        "grey camera images ray-marched over the terrain, the class seen as its albedo",
        "roughness thresholds of our own (calibrated on validation terrains)",
        "waypoint distances a fifth of the paper's, to fit a 20 m terrain",
        "random steering held for about 1.3 s (kept with probability 0.75 each step), for the "
        "data, the random row and the planner's candidates",
        "a goal head that predicts the recorded actions, the distance measured from them",
    ]
    if config.goal_data == "both":
        out.append("the goal model fitted on the random drives as well as the planner's")
    small = [
        f"{name} {getattr(config, name)} (paper profile {getattr(paper, name)})"
        for name in ("horizon", "lstm_size", "k", "random_steps", "policy_steps", "fit_steps")
        if getattr(config, name) != getattr(paper, name)
    ]
    if small:
        out.append("a smaller budget: " + ", ".join(small))
    return out


def episode_ends(drives: pd.DataFrame) -> pd.DataFrame:
    """How the episodes of the test drives ended, per policy: ``bumps`` and ``stalls`` (the
    two obstacle-labelled ends), ``edge_ends``, ``flips``, and the ``steps`` driven. A drive's
    ``collision`` share times its ``steps`` counts its obstacle-labelled steps, one per bump
    or stall, since either ends its episode."""
    ends = drives.groupby("policy")[["stalls", "edge_ends", "flips", "steps"]].sum()
    obstacle = (drives["collision"] * drives["steps"]).groupby(drives["policy"]).sum().round()
    ends.insert(0, "bumps", (obstacle - ends["stalls"]).astype(int))
    return ends.astype(int)


def episode_ends_sentence(ends: pd.DataFrame) -> str:
    """The computed sentence under Table I: each policy's episode ends over all its drives."""
    return (
        "Episode ends over all drives: "
        + "; ".join(
            f"{name}: {r.bumps} bumps, {r.stalls} stalls, {r.edge_ends} at the edge, "
            f"{r.flips} flips in {r.steps} steps"
            for name, r in ends.iterrows()
        )
        + "."
    )


def likely_causes(
    rows: Sequence[Row], table: pd.DataFrame, agreement: float, drives: pd.DataFrame
) -> dict[str, str]:
    """The likely cause of each claim not reproduced or inconclusive, from the measurements."""
    out = {}
    on = table[table["policy"] == "on_policy"].set_index("class")["ours"]
    ends = episode_ends(drives)
    steps, collisions = ends["steps"], ends["bumps"] + ends["stalls"]
    for r in rows:
        if r.verdict.verdict not in ("not reproduced", "inconclusive"):
            continue
        cid = r.claim.id
        if cid.startswith("collision"):
            out[cid] = (
                "collisions (bumps and stalls) are rare events here: "
                f"{int(collisions.get('on_policy', 0))} in "
                f"{int(steps.get('on_policy', 0))} on-policy steps and "
                f"{int(collisions.get('random', 0))} in {int(steps.get('random', 0))} random ones, "
                "too few to pin a share of a fraction of a percent"
            )
        elif cid.endswith("_on_policy") or cid in ("smooth_gain", "random_smooth"):
            out[cid] = (
                f"the measured labels agree with the generator's class on {agreement:.0%} of "
                "the steps (section 1), so part of every share is label noise; and the "
                f"stage-1 planner, fitted on the profile's random_steps of driving, spends "
                f"{on.get('smooth', float('nan')):.0%} of its steps smooth and "
                f"{on.get('rough', float('nan')):.0%} rough: its model tells the classes of "
                "the ground ahead apart only partly (section 3)"
            )
        elif cid.startswith("accuracy"):
            out[cid] = (
                "single-window labels are noisy (section 1), which caps the accuracy any "
                "model can reach at every horizon, and the held-out drives are few"
            )
        elif cid == "plans_in_real_time":
            out[cid] = "the planner's forward pass on this machine's CPU (section 4)"
        else:
            out[cid] = (
                "the goal model was fitted on a small dataset (the profile's random_steps and "
                "policy_steps); its held-out ranking of the recorded sequence, with the goal "
                "and with the goal mirrored (section 5), says how much of the goal it learned"
            )
    return out


def sweep_rows(drives: pd.DataFrame, runs: pd.DataFrame) -> list[dict[str, Any]]:
    """Per-seed rows for sweeps: the on-policy smooth share and the waypoints reached."""
    rows = []
    for seed, part in drives[drives["policy"] == "on_policy"].groupby("seed"):
        wp = runs[(runs["seed"] == seed) & (runs["controller"] == "hindsight")]
        rows.append(
            {
                "metric": "smooth_share_on_policy",
                "value": float(part["smooth"].mean()),
                "seed": int(seed),
            }
        )
        rows.append(
            {
                "metric": "waypoints_reached",
                "value": float((wp["reached"] / wp["waypoints"]).mean()),
                "seed": int(seed),
            }
        )
    return rows
