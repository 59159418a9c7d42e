"""The one-field sweeps of dqn_object_search (the reward scale and the readings, beside the
discount factor) and which saved runs and sweep points count as this setup's: tables, their
sentences, and the checks that leave out runs made under another setup."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from roughnav.evaluation import interval_estimate, seed_groups, two_level_difference
from roughnav.papers.dqn_object_search.config import NOT_SETUP, DqnObjectSearchConfig
from roughnav.paths import MANIFEST, RESULTS_DIR
from roughnav.results import points_apart

PER_SEED_TABLE = "table3_per_seed"
"""The name of the per-seed Table 3 rows the notebook saves (``<name>.csv``: ``variant``,
``seed``, ``collision_rate`` among them): where a sweep point's collisions are read from."""


def point_collisions(folder: Path, field: str) -> pd.DataFrame:
    """Collisions per test episode of every agent and seed of each finished point of the
    one-field sweep in ``folder``: columns ``field``, ``agent``, ``seed``,
    ``collision_rate``, read from each point's :data:`PER_SEED_TABLE` (a point without it,
    unfinished or made before it was saved, gives no rows)."""
    frames = []
    for point in json.loads((folder / MANIFEST).read_text())["points"]:
        table = folder / point["name"] / f"{PER_SEED_TABLE}.csv"
        if not table.is_file():
            continue
        rows = pd.read_csv(table)[["variant", "seed", "collision_rate"]]
        frames.append(rows.rename(columns={"variant": "agent"}).assign(
            **{field: point["parameters"][field]}))  # fmt: skip
    if not frames:
        return pd.DataFrame(columns=[field, "agent", "seed", "collision_rate"])
    return pd.concat(frames, ignore_index=True)[[field, "agent", "seed", "collision_rate"]]


def sweep_table(
    merged: pd.DataFrame, field: str, collisions: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Per agent and value of the swept ``field`` of a merged sweep: final average training
    return and test goals, IQM over seeds with the 95 % CI's ends (``<metric>_low``,
    ``<metric>_high``) and the number of seeds; with ``collisions`` (from
    :func:`point_collisions`) the same for ``collision_rate``, collisions per test episode."""
    rows = []
    scalar = merged[merged["metric"].isin(["final_avg_return", "test_goals_mean"])]
    for (agent, value), g in scalar.groupby(["agent", field], sort=True):
        row: dict[str, Any] = {"agent": agent, field: value}
        for metric in ("final_avg_return", "test_goals_mean"):
            est = interval_estimate(g.loc[g["metric"] == metric, "value"].to_numpy())
            row[metric] = est.value
            row[f"{metric}_low"], row[f"{metric}_high"] = est.low, est.high
            row["seeds"] = est.n_runs
        if collisions is not None:
            mine = collisions[(collisions["agent"] == agent) & (collisions[field] == value)]
            row["collision_rate"] = row["collision_rate_low"] = row["collision_rate_high"] = float(
                "nan"
            )
            if len(mine):
                est = interval_estimate(mine["collision_rate"].to_numpy(dtype=float))
                row["collision_rate"] = est.value
                row["collision_rate_low"], row["collision_rate_high"] = est.low, est.high
        rows.append(row)
    return pd.DataFrame(rows)


FIELD_SWEEPS = {
    "learner": "reward_scale",
    "readings": "step_limit",
    "readings_spawn": "target_spawn",
    "readings_reward": "reward_constants",
}
"""The one-field sweeps of notebooks/dqn_object_search.sweeps.yaml and the field each one
varies, the others kept at the config's values."""


def field_sweep_sentence(table: pd.DataFrame, field: str, adopted: Any) -> str:
    """Which value of ``field`` gave DDQN the most test cans, beside the adopted one, from a
    :func:`sweep_table` (IQM over seeds, 95 % CI)."""
    part = table[table["agent"] == "ddqn"].set_index(field)
    if part.empty:
        return f"No DDQN point in the {field} sweep."

    def cell(v: Any) -> str:
        r = part.loc[v]
        text = (f"{r['test_goals_mean']:.1f} [{r['test_goals_mean_low']:.1f}, "
                f"{r['test_goals_mean_high']:.1f}]")  # fmt: skip
        if "collision_rate" in part.columns and not pd.isna(r["collision_rate"]):
            text += (f" with {r['collision_rate']:.2f} [{r['collision_rate_low']:.2f}, "
                     f"{r['collision_rate_high']:.2f}] collisions per episode")  # fmt: skip
        return text

    best = part["test_goals_mean"].idxmax()
    text = f"DDQN's test cans per 100 episodes by `{field}`: " + "; ".join(
        f"`{v}` {cell(v)}" for v in part.index
    )
    text += f" (IQM over {int(part['seeds'].max())} seeds, 95 % bootstrap CI over seeds)."
    if adopted in part.index and best != adopted:
        text += f" The most is at `{best}`, not at the adopted `{adopted}`"
        a = part.loc[adopted]
        inside = (
            a["test_goals_mean_low"]
            <= part.loc[best, "test_goals_mean"]
            <= a["test_goals_mean_high"]
        )
        text += ", a difference inside the adopted value's CI." if inside else "."
    elif adopted in part.index:
        text += f" The adopted `{adopted}` gives the most."
    return text


RAN_BEFORE = {"dueling": False}
"""Setup fields added after runs had been saved, with the value every run made before the
field existed ran with: a record without the field reads as that value. (Not every new field
qualifies: ``reward_scale`` defaults to 0.01, but the runs before it used 1.)"""


def setup_mismatch(values: Mapping[str, Any]) -> list[str]:
    """The setup fields of the ``paper`` profile that a saved run's config ``values`` lacks
    (outside :data:`RAN_BEFORE`) or sets otherwise: a run made before a field existed, or
    under another reading, is not a measurement of this setup."""
    paper = DqnObjectSearchConfig().for_profile("paper").to_dict()
    values = {**RAN_BEFORE, **values}
    return [
        name
        for name in paper
        if name not in NOT_SETUP and (name not in values or values[name] != paper[name])
    ]


def current_points(
    merged: pd.DataFrame | None, folder: Path, field: str, reference: Mapping[str, Any]
) -> tuple[pd.DataFrame | None, str]:
    """The rows of a merged one-field sweep (in ``folder``) whose points were made under the
    setup of ``reference`` (the config the notebook runs), the swept ``field`` and the
    fields of :data:`NOT_SETUP` aside; and a sentence naming the points left out (with the
    fields they differ in), "" where none is. None where no point is current."""
    if merged is None:
        return None, ""
    names = {p["name"]: p for p in json.loads((folder / MANIFEST).read_text())["points"]}
    apart = points_apart(folder, reference, (field,), NOT_SETUP, defaults=RAN_BEFORE)
    stale = {names[name]["parameters"][field]: sorted(diff) for name, diff in apart.items()}
    if not stale:
        return merged, ""
    kept = merged[~merged[field].isin(list(stale))]
    fields = sorted({n for d in stale.values() for n in d})
    text = (
        f"Left out of the `{folder.name}` sweep: the points {', '.join(f'`{v}`' for v in stale)}, "
        f"made under another setup (they lack or differ in {', '.join(f'`{n}`' for n in fields)}); "
        f"run the sweep again (`roughnav sweep dqn_object_search --name {folder.name}`)."
    )
    return (kept if len(kept) else None), text


REWARD_VALIDATION = RESULTS_DIR / "dqn_object_search" / "validation" / "reward_constants"
"""The validation runs that judged the ROBOTIS stage-4 reward constants (beside the profiles'
folders, which a run of the notebook replaces): its ``decision.json`` comes from its
``decide.py``."""


REWARD_RULE = {"collisions_below": 0.2, "goals_at_least": 100.0}
"""The rule for adopting ROBOTIS stage 4's reward constants over the paper's, written in
``notebooks/dqn_object_search.sweeps.yaml`` (readings_reward) before its validation runs:
DDQN on the validation seeds under stage 4 has fewer collisions per test episode than
``collisions_below``, at least ``goals_at_least`` cans per 100 episodes, and fewer collisions
than under the paper's constants on the same seeds (means over the seeds)."""


def decide_reward_constants(result: Mapping[str, Mapping[str, float]]) -> dict[str, Any]:
    """:data:`REWARD_RULE` applied to the validation runs' ``result`` (keys
    ``<constants>/<seed>``, ``paper`` and ``robotis4`` for every seed, each with
    ``collisions_per_episode`` and ``goals_per_100``): the means, each test's outcome and
    ``adopt_robotis4``, what ``decision.json`` records. A ValueError when either set of
    constants has no run, or the two were not run on the same seeds."""

    def runs(constants: str) -> dict[str, Mapping[str, float]]:
        return {k.split("/", 1)[1]: v for k, v in result.items() if k.split("/")[0] == constants}

    paper, stage4 = runs("paper"), runs("robotis4")
    if not paper or set(paper) != set(stage4):
        raise ValueError(
            f"reward validation: paper seeds {sorted(paper)} and robotis4 seeds "
            f"{sorted(stage4)} must be the same and not empty"
        )

    def mean(group: dict[str, Mapping[str, float]], key: str) -> float:
        return sum(float(v[key]) for v in group.values()) / len(group)

    c4, c0 = mean(stage4, "collisions_per_episode"), mean(paper, "collisions_per_episode")
    g4 = mean(stage4, "goals_per_100")
    tests = {
        f"collisions_below_{REWARD_RULE['collisions_below']:g}": c4
        < REWARD_RULE["collisions_below"],
        f"goals_at_least_{REWARD_RULE['goals_at_least']:g}": g4 >= REWARD_RULE["goals_at_least"],
        "fewer_collisions_than_paper": c4 < c0,
    }
    return {
        "robotis4_collisions_per_episode": round(c4, 4),
        "paper_collisions_per_episode": round(c0, 4),
        "robotis4_goals_per_100": round(g4, 2),
        "paper_goals_per_100": round(mean(paper, "goals_per_100"), 2),
        "tests": tests,
        "adopt_robotis4": all(tests.values()),
    }


def reward_validation_sentence(folder: Path = REWARD_VALIDATION) -> str:
    """What the validation runs for the reward constants decided, from ``decision.json`` in
    ``folder``; "" where it is absent."""
    path = folder / "decision.json"
    if not path.is_file():
        return ""
    d = json.loads(path.read_text())
    failed = [name.replace("_", " ") for name, ok in d["tests"].items() if not ok]
    verdict = (
        "so the config adopts them"
        if d["adopt_robotis4"]
        else f"so the config keeps the paper's (the rule's test failed: {', '.join(failed)})"
    )
    return (
        "The reward constants, judged on validation seeds by the rule in the sweep file: DDQN "
        f"under ROBOTIS stage 4 reached {d['robotis4_goals_per_100']:.1f} cans per 100 "
        f"episodes with {d['robotis4_collisions_per_episode']:.3f} collisions per episode, "
        f"under the paper's {d['paper_goals_per_100']:.1f} with "
        f"{d['paper_collisions_per_episode']:.3f} ({d['n']}), {verdict}."
    )


DUELING_VALIDATION = RESULTS_DIR / "dqn_object_search" / "validation" / "dueling"
"""The validation runs that judged SB2's dueling head for quick: ``episodes.csv`` (every test
episode of both arms) from its ``validate.py``, ``decision.json`` from :func:`decide_dueling`."""

DUELING_RULE = {"collisions_fewer_by": 0.03, "seeds_fewer": 2, "goals_drop_at_most": 10.0}
"""The rule for quick to use SB2's dueling head (``dueling = True``) in place of a plain MLP,
written here and in the validation's ``validate.py`` (session 21) before its runs: DDQN with the
head, trained at the quick budget on validation seeds 100-102, has (a) a mean of collisions per
test episode at least ``collisions_fewer_by`` below the plain MLP's on the same seeds, (b)
fewer collisions on at least ``seeds_fewer`` of the three seeds, and (c) a mean of cans per 100
episodes at most ``goals_drop_at_most`` below the plain MLP's; means over the seeds of each
seed's 5 test runs x 100 episodes on evaluation seeds 7000 + 10 x seed, which no notebook run
uses. The difference's CI is reported beside the rule, not used by it."""


def decide_dueling(episodes: pd.DataFrame) -> dict[str, Any]:
    """:data:`DUELING_RULE` applied to the validation's test episodes (columns ``dueling``,
    ``seed``, ``goals``, ``collision``; the same seeds under both): per-seed and mean
    collisions per episode and cans per 100 episodes, the seeds with fewer collisions, the
    two-level bootstrap CI of the collisions' difference (dueling - plain) and ``adopt``.

    Raises:
        ValueError: when the two arms were not run on the same seeds, or one has no episode.
    """
    table = episodes.assign(collision=episodes["collision"].astype(float))
    arms = {flag: table[table["dueling"] == flag] for flag in (True, False)}
    seeds = {flag: sorted(arm["seed"].unique()) for flag, arm in arms.items()}
    if not seeds[True] or seeds[True] != seeds[False]:
        raise ValueError(
            f"dueling validation: seeds {seeds[True]} with the head and {seeds[False]} without "
            "must be the same and not empty"
        )
    per_seed = {
        flag: arm.groupby("seed").agg(collisions=("collision", "mean"), goals=("goals", "mean"))
        for flag, arm in arms.items()
    }
    new, old = per_seed[True], per_seed[False]
    fewer_by = float(old["collisions"].mean() - new["collisions"].mean())
    fewer_on = int((new["collisions"] < old["collisions"]).sum())
    goals_drop = float(100.0 * (old["goals"].mean() - new["goals"].mean()))
    ci = two_level_difference(
        seed_groups(arms[True], "collision"), seed_groups(arms[False], "collision")
    )
    rule = DUELING_RULE
    tests = {
        "collisions_fewer_by": fewer_by >= rule["collisions_fewer_by"] - 1e-9,
        "seeds_fewer": fewer_on >= rule["seeds_fewer"],
        "goals_drop_at_most": goals_drop <= rule["goals_drop_at_most"] + 1e-9,
    }

    def seeds_of(frame: pd.DataFrame, column: str, scale: float = 1.0) -> dict[str, float]:
        return {str(k): round(scale * float(v), 4) for k, v in frame[column].items()}

    return {
        "collisions_per_episode": {
            "dueling": seeds_of(new, "collisions"),
            "plain": seeds_of(old, "collisions"),
        },
        "goals_per_100": {
            "dueling": seeds_of(new, "goals", 100.0),
            "plain": seeds_of(old, "goals", 100.0),
        },
        "mean_collisions": {
            "dueling": round(float(new["collisions"].mean()), 4),
            "plain": round(float(old["collisions"].mean()), 4),
        },
        "mean_goals_per_100": {
            "dueling": round(100.0 * float(new["goals"].mean()), 2),
            "plain": round(100.0 * float(old["goals"].mean()), 2),
        },
        "collisions_fewer_by": round(fewer_by, 4),
        "seeds_fewer": fewer_on,
        "goals_drop": round(goals_drop, 2),
        "difference_ci": {
            "value": ci.value,
            "low": ci.low,
            "high": ci.high,
            "n": ci.n,
            "method": ci.method,
        },
        "tests": tests,
        "adopt": all(tests.values()),
        "n": f"{len(seeds[True])} validation seeds x {len(arms[True]) // len(seeds[True])} "
        "test episodes an arm",
    }


def dueling_validation_sentence(folder: Path = DUELING_VALIDATION) -> str:
    """What the validation runs for the dueling head decided, from ``decision.json`` in
    ``folder``; "" where it is absent."""
    path = folder / "decision.json"
    if not path.is_file():
        return ""
    d = json.loads(path.read_text())
    ci = d["difference_ci"]
    rule = DUELING_RULE
    names = {
        "collisions_fewer_by": f"at least {rule['collisions_fewer_by']:g} fewer collisions",
        "seeds_fewer": f"fewer collisions on at least {rule['seeds_fewer']} seeds",
        "goals_drop_at_most": f"at most {rule['goals_drop_at_most']:g} fewer cans",
    }
    failed = [names[name] for name, ok in d["tests"].items() if not ok]
    verdict = (
        "so quick adopts the head"
        if d["adopt"]
        else f"so quick keeps a plain MLP (the rule asked for {'; '.join(failed)})"
    )
    zero = (
        " (the CI includes zero: the rule decides, not the CI)"
        if ci["low"] <= 0 <= ci["high"]
        else ""
    )
    return (
        "SB2's dueling head, judged on validation seeds by the rule written before the runs: "
        f"DDQN with it had {d['mean_collisions']['dueling']:.3f} collisions per episode and "
        f"{d['mean_goals_per_100']['dueling']:.1f} cans per 100 episodes, without it "
        f"{d['mean_collisions']['plain']:.3f} and {d['mean_goals_per_100']['plain']:.1f} "
        f"(fewer collisions on {d['seeds_fewer']} of the seeds; with minus without "
        f"{ci['value']:+.3f} [{ci['low']:+.3f}, {ci['high']:+.3f}], {ci['method']}, "
        f"{ci['n']}{zero}), {verdict}."
    )
