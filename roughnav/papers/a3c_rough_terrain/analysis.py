"""a3c_rough_terrain's analysis: training curves (Figs. 5-6), the Table I analogue with its
baselines, the failure breakdown, the throughput table, the claims' estimates and verdicts,
the deviations and the likely causes of what is not reproduced.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from roughnav.evaluation import Estimate, seed_groups, two_level_bootstrap, two_level_difference
from roughnav.papers.a3c_rough_terrain.behaviour import policy_name, seeds_clause
from roughnav.papers.a3c_rough_terrain.config import (
    TEST_SIZES_M2,
    TEST_TRAVERSABILITIES,
    A3cRoughTerrainConfig,
    condition_name,
)
from roughnav.papers.a3c_rough_terrain.evaluate import OUTCOMES
from roughnav.papers.a3c_rough_terrain.train import POLICY_FILE, VARIANT
from roughnav.paths import MANIFEST, RESULTS_DIR
from roughnav.results import defaults_of, points_apart
from roughnav.verdicts import Claim, Row, assess_all

STANDING_DEVIATIONS = (
    "PyBullet heightfields and a Jaguar-sized 4x4 skid-steer under contact, not Gazebo's "
    "Jaguar model (deviation 1)",
    "the elevation map read from the height array, not built by OctoMap and grid_map (deviation 2)",
    "a new generated terrain every training episode, not a pool of 2,000 (deviation 3)",
    "start and goal 3-8 m apart at both terrain sizes (unstated in the paper, deviation 3)",
)
BUDGET_FIELDS = (
    "workers",
    "total_steps",
    "depth_size",
    "elevation_cells",
    "lstm_size",
    "train_conv",
    "t_max",
    "learning_rate",
    "physics_hz",
    "eval_episodes",
)
READING_FIELDS = ("bearing_encoding", "orientation_skip")
"""The config fields of how the network reads the orientation (deviation 6)."""
LEARNER_FIELDS = ("entropy_coef",)
"""The learner's config fields a profile may set apart from the paper's by a validation rule
(deviation 9)."""


def deviations(config: A3cRoughTerrainConfig, paper: A3cRoughTerrainConfig) -> list[str]:
    """The deviations every measurement of ``config``'s agents carries: the standing ones and
    each budget, orientation-reading or learner field that differs from the paper profile's,
    with both values."""
    out = list(STANDING_DEVIATIONS)
    groups = (
        (BUDGET_FIELDS, "this profile's budget vs the paper profile's (deviation 5)"),
        (READING_FIELDS, "the network's reading of the orientation vs the paper's (deviation 6)"),
        (LEARNER_FIELDS, "the learner's entropy weight vs the paper's (deviation 9)"),
    )
    for fields, title in groups:
        differ = [
            f"{name} {_text(getattr(config, name))} vs {_text(getattr(paper, name))}"
            for name in fields
            if getattr(config, name) != getattr(paper, name)
        ]
        if differ:
            out.append(f"{title}: {', '.join(differ)}")
    return out


def _shown(value: Any) -> str:
    """A setting as a sentence names it: a bool in lower case (true, false), else as is."""
    return str(value).lower() if isinstance(value, bool) else str(value)


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if isinstance(value, tuple):
        return f"{len(value)}" if value and isinstance(value[0], int) else str(value)
    return f"{value:,}" if isinstance(value, int) else f"{value:g}"


# --- training --------------------------------------------------------------------------------


def training_curves(episodes: pd.DataFrame, window: int, points: int = 60) -> pd.DataFrame:
    """Per seed, the return, the steps and the success of its training episodes (in the
    order they ended, all workers together) averaged over the last ``window`` episodes, read
    at ``points`` episode counts common to every seed (up to the fewest episodes a seed has);
    columns ``seed``, ``episode``, ``return``, ``steps``, ``success``; no rows when no
    training episode ended (a run shorter than its first episode)."""
    columns = ["seed", "episode", "return", "steps", "success"]
    if episodes.empty:
        return pd.DataFrame(columns=columns)
    ordered = episodes.sort_values("timestep")
    fewest = int(ordered.groupby("seed").size().min())
    at = np.unique(np.linspace(min(window, fewest) - 1, fewest - 1, points).astype(int))
    frames = []
    for seed, part in ordered.groupby("seed"):
        part = part.reset_index(drop=True)
        roll = pd.DataFrame(
            {
                "return": part["return"].rolling(window, min_periods=1).mean(),
                "steps": part["length"].rolling(window, min_periods=1).mean(),
                "success": (part["outcome"] == "success").rolling(window, min_periods=1).mean(),
            }
        )
        frames.append(roll.iloc[at].assign(seed=seed, episode=at + 1))
    return pd.concat(frames, ignore_index=True)[columns]


def training_summary(
    episodes: pd.DataFrame, records: Sequence[Mapping[str, Any]], last: int
) -> pd.DataFrame:
    """Per seed: episodes, env steps, wall time, steps/s, and the return, steps and success of
    the ``last`` training episodes."""
    rows = []
    for r in records:
        part = episodes[episodes["seed"] == r["seed"]].sort_values("timestep").tail(last)
        s = r["summary"]
        rows.append(
            {
                "seed": r["seed"],
                "workers": s["workers"],
                "episodes": s["episodes"],
                "env_steps": s["steps"],
                "wall_s": r["wall_seconds"],
                "steps_per_s": s["steps"] / r["wall_seconds"],
                f"return (last {last})": part["return"].mean(),
                f"steps (last {last})": part["length"].mean(),
                f"success (last {last})": (part["outcome"] == "success").mean(),
            }
        )
    return pd.DataFrame(rows)


# --- testing ---------------------------------------------------------------------------------


def groups(
    test: pd.DataFrame, policy: str, condition: str, column: str = "success"
) -> list[np.ndarray]:
    """One array of episode values per seed of ``policy`` in ``condition`` (``success``: 1.0
    for a reached goal)."""
    part = test[(test["policy"] == policy) & (test["condition"] == condition)]
    values = part.assign(success=(part["outcome"] == "success").astype(float))
    return [g[column].to_numpy(float) for _, g in values.groupby("seed")]


def table1(test: pd.DataFrame, reported: Mapping[str, Any]) -> pd.DataFrame:
    """Table I analogue: one row per policy and terrain size, one column per traversability:
    the success rate with its 95 % CI (two-level bootstrap over seeds and test episodes), and
    the paper's row beside ours."""
    rows = []
    for size in TEST_SIZES_M2:
        paper = reported["table1"][str(size)]
        rows.append(
            {
                "policy": "paper (Table I)",
                "size_m2": size,
                **{f"{round(t * 100)} %": f"{paper[str(t)]:.3f}" for t in TEST_TRAVERSABILITIES},
                "n": "100 terrains per cell",
            }
        )
        for policy in (VARIANT, "heuristic", "random"):
            cells, n = {}, ""
            for t in TEST_TRAVERSABILITIES:
                g = groups(test, policy, condition_name(size, t))
                if not g:
                    continue
                est = two_level_bootstrap(g)
                cells[f"{round(t * 100)} %"] = f"{est.value:.3f} [{est.low:.3f}, {est.high:.3f}]"
                n = est.n
            if cells:
                rows.append({"policy": policy_name(policy), "size_m2": size, **cells, "n": n})
    return pd.DataFrame(rows)


def outcome_shares(test: pd.DataFrame) -> pd.DataFrame:
    """Per policy and cell: the share of test episodes ending in each of :data:`OUTCOMES`, the
    mean steps, over every seed's episodes."""
    rows = []
    for (policy, condition), part in test.groupby(["policy", "condition"], sort=False):
        counts = part["outcome"].value_counts()
        rows.append(
            {
                "policy": policy_name(policy),
                "condition": condition,
                **{o: counts.get(o, 0) / len(part) for o in OUTCOMES},
                "episodes": len(part),
                "mean_steps": part["steps"].mean(),
            }
        )
    return pd.DataFrame(rows)


def claim_estimates(test: pd.DataFrame) -> dict[str, Estimate | str]:
    """Every claim's metric (the ``metric`` of its rule) from the test episodes."""
    out: dict[str, Estimate | str] = {}
    for size in TEST_SIZES_M2:
        for t in TEST_TRAVERSABILITIES:
            cond = condition_name(size, t)
            g = groups(test, VARIANT, cond)
            out[f"success_{cond}"] = two_level_bootstrap(g) if g else f"no test episodes in {cond}"
    a90, a80 = groups(test, VARIANT, "100_90"), groups(test, VARIANT, "100_80")
    out["trend_100_90_minus_80"] = two_level_difference(a90, a80)
    if a90 and np.mean([g.mean() for g in a90]) > 0:
        # a resample whose seeds all miss on 100 m² makes the ratio infinite: its CI's upper
        # end is then undefined (n/a), and numpy's percentile need not warn about it
        with np.errstate(invalid="ignore", divide="ignore"):
            out["size_400_over_100_90"] = two_level_difference(
                groups(test, VARIANT, "400_90"), a90, relative=True
            )
    else:
        out["size_400_over_100_90"] = "the agent reaches no goal on 100 m², 90 %: no ratio"
    out["gain_over_heuristic_100_90"] = two_level_difference(
        a90, groups(test, "heuristic", "100_90")
    )
    agent = test[test["policy"] == VARIANT]
    out["action_time_s"] = two_level_bootstrap(
        [g["action_time_s"].to_numpy(float) for _, g in agent.groupby("seed")]
    )
    failed = agent[agent["outcome"] != "success"]
    stuck = [(g["outcome"] == "stuck").to_numpy(float) for _, g in failed.groupby("seed")]
    learned = out["success_100_90"]
    if isinstance(learned, Estimate) and learned.value < STUCK_CLAIM_MIN_SUCCESS:
        out["stuck_share_of_failures"] = (
            f"the agent reaches {learned.value:.0%} of its goals on 100 m², 90 %, under the "
            f"{STUCK_CLAIM_MIN_SUCCESS:.0%} at which its failures say anything about the "
            "paper's failure mode (the rule's measure)"
        )
    else:
        out["stuck_share_of_failures"] = (
            two_level_bootstrap(stuck) if stuck else "no failed test episode"
        )
    return out


STUCK_CLAIM_MIN_SUCCESS = 0.5
"""The stuck claim is judged only for an agent reaching at least this share of its goals on
100 m², 90 % (papers/a3c_rough_terrain.yaml): an untrained policy fails in its own ways."""


def judge_claims(
    claims: Mapping[str, Claim], measured: Mapping[str, Estimate | str], used: Sequence[str]
) -> list[Row]:
    """Every claim judged by its rule on ``measured[rule.metric]``; a text there is why it is
    not tested. The workbook's own bar (learning_beats_heuristic) carries no deviations: it
    compares two policies on the same terrains."""
    return assess_all(claims, measured, used, exempt=("learning_beats_heuristic",))


def likely_causes(
    rows: Sequence[Row],
    summary: pd.DataFrame,
    shares: pd.DataFrame,
    test: pd.DataFrame,
    config: A3cRoughTerrainConfig,
    paper: A3cRoughTerrainConfig,
    budget_sweep: pd.DataFrame | None = None,
    budget_apart: Mapping[str, tuple[Any, Any]] | None = None,
) -> dict[str, str]:
    """The likely cause of every claim not reproduced, assembled from the measurements: how
    far training got (its last episodes' success against the heuristic's test success), the
    budget against the paper's, what the largest point of the budget sweep (its
    :func:`sweep_table`, where it was run) reached, with the settings it ran on where they
    are not ``config``'s (``budget_apart``: ``{field: (the sweep's value, config's)}``), and
    how the agent's test episodes end."""
    episodes = int(summary["episodes"].mean()) if len(summary) else 0
    trained = float(summary.filter(like="success (last").mean(axis=None)) if len(summary) else 0.0

    def rate(policy: str) -> float:
        part = test[(test["policy"] == policy) & (test["condition"] == "100_90")]
        return float((part["outcome"] == "success").mean()) if len(part) else float("nan")

    bar, agent = rate("heuristic"), rate(VARIANT)
    ours = shares[shares["policy"] == policy_name(VARIANT)]
    worst = ours.set_index("condition")[list(OUTCOMES[1:])].mean().idxmax() if len(ours) else ""
    progress = (
        "the agent learned less than the straight-to-goal heuristic knows"
        if agent < bar
        else "the agent learned, but not to the paper's level"
    )
    budget = (
        f"{progress}: it reaches {agent:.0%} of the 100 m², 90 % test goals (greedy) against "
        f"the heuristic's {bar:.0%}, and its last training episodes, drawn from the stochastic "
        f"policy, {trained:.0%} of theirs; this profile trains {config.total_steps:,} env "
        f"steps ({episodes:,} episodes per seed on average) against the paper's ~22,000 "
        f"episodes (the paper profile's "
        f"{paper.total_steps:,} steps), with a {config.lstm_size}-unit LSTM on "
        f"{config.depth_size} px depth and {config.elevation_cells}-cell maps"
    )
    budget += seeds_clause(test)
    a3c = budget_sweep[budget_sweep["policy"] == VARIANT] if budget_sweep is not None else None
    top = (
        a3c.loc[pd.to_numeric(a3c["total_steps"]).idxmax()]
        if a3c is not None and len(a3c)
        else None
    )
    if top is not None and int(top["total_steps"]) > config.total_steps:
        setup = ""
        if budget_apart:
            ran = ", ".join(f"{k} {_shown(v)}" for k, (v, _) in budget_apart.items())
            setup = f" with another setup ({ran}), not this notebook's"
        budget += (
            f"; trained on {int(top['total_steps']):,} steps (the budget sweep){setup}, an "
            f"agent reaches {top['success_100_90']:.0%} there"
        )
    causes = {}
    for row in rows:
        if row.verdict.verdict != "not reproduced":
            continue
        cid = row.claim.id
        if cid == "traversability_trend":
            causes[cid] = f"{budget}; its success is near zero at every traversability"
        elif cid == "stuck_is_the_failure_mode":
            causes[cid] = f"our agent's commonest failure is '{worst}', not getting stuck"
        else:
            causes[cid] = f"{budget}; the commonest end of our agent's test episodes is '{worst}'"
    return causes


SEEN = {
    "success": "section 5 (Table I analogue) and the failure breakdown of section 6",
    "traversability": "section 5 (Table I analogue)",
    "robust": "section 5 (Table I analogue)",
    "action": "section 7 (timing and throughput)",
    "stuck": "section 6 (failure breakdown)",
    "convergence": "section 4 (Figs. 5-6 analogues)",
    "learning": "section 5 (Table I analogue, baseline rows)",
}
"""Where the notebook shows a claim's evidence, by the first word of the claim's id."""


# --- throughput ------------------------------------------------------------------------------


def time_split(records: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    """Per training run and worker: the share of its time spent stepping the env, choosing
    actions and learning, and its env steps per second of its own time."""
    rows = []
    for r in records:
        s = r["summary"]
        for rank, sec in enumerate(s["seconds_per_worker"]):
            total = sec["env_s"] + sec["act_s"] + sec["learn_s"]
            rows.append(
                {
                    "seed": r["seed"],
                    "worker": rank,
                    "env share": sec["env_s"] / total,
                    "acting share": sec["act_s"] / total,
                    "learner share": sec["learn_s"] / total,
                    "busy_s": total,
                }
            )
    return pd.DataFrame(rows)


def sweep_rows(test: pd.DataFrame) -> list[dict[str, Any]]:
    """What a sweep point contributes (``metrics.json``'s ``sweep_metrics``): per policy,
    seed and Table I cell, the success rate of its test episodes."""
    rows = []
    success = test.assign(success=(test["outcome"] == "success").astype(float))
    for (policy, seed, condition), part in success.groupby(["policy", "seed", "condition"]):
        rows.append({"metric": f"success_{condition}", "value": float(part["success"].mean()),
                     "policy": policy, "seed": int(seed)})  # fmt: skip
    return rows


def sweep_table(merged: pd.DataFrame, grid: str) -> pd.DataFrame:
    """A sweep's merged rows as a table: per grid value and policy, the mean over seeds of
    each cell's success rate, and the seeds it averages."""
    mean = merged.pivot_table(index=[grid, "policy"], columns="metric", values="value",
                              aggfunc="mean")  # fmt: skip
    seeds = merged.groupby([grid, "policy"])["seed"].nunique().rename("seeds")
    return mean.join(seeds).reset_index()


def learner_sentence(table: pd.DataFrame, cell: str = "success_100_90") -> str:
    """What the learner sweep's table shows, in one sentence: the agent's ``cell`` success with
    the whole network trained and with the conv branches fixed."""
    a3c = table[table["policy"] == VARIANT]
    trained = a3c["train_conv"].astype(str).str.lower() == "true"  # a bool, or its CSV text
    parts = [
        f"{label}: {row[cell]:.3f} (mean of {int(row['seeds'])} seeds)"
        for label, rows in (
            ("the whole network trained", a3c[trained]),
            ("the conv branches fixed", a3c[~trained]),
        )
        for _, row in rows.iterrows()
    ]
    return f"The agent's success on {cell.removeprefix('success_')}, " + "; ".join(parts) + "."


def budget_difference(folder: Path, condition: str = "100_90") -> Estimate | None:
    """The agent's success in ``condition`` at the budget sweep's largest finished point minus
    at its smallest (the sweep in ``folder``; each point's ``test_episodes.csv``), with a
    two-level bootstrap CI over seeds and test episodes; None before two points have
    finished."""
    points = []
    for point in json.loads((folder / MANIFEST).read_text())["points"]:
        episodes = folder / point["name"] / "test_episodes.csv"
        if episodes.is_file():
            steps = int(point["parameters"]["total_steps"])
            points.append((steps, groups(pd.read_csv(episodes), VARIANT, condition)))
    points = sorted((p for p in points if p[1]), key=lambda p: p[0])
    if len(points) < 2:
        return None
    return two_level_difference(points[-1][1], points[0][1])


def budget_sentence(
    table: pd.DataFrame, cell: str = "success_100_90", difference: Estimate | None = None
) -> str:
    """What the budget sweep's table shows, in one sentence: the agent's ``cell`` success at
    each training budget (means over the seeds), the heuristic's beside it, and how much the
    largest budget changed it against the smallest, with the CI of ``difference`` (from
    :func:`budget_difference`) where given."""
    steps = pd.to_numeric(table["total_steps"])
    a3c = table[table["policy"] == VARIANT].assign(total_steps=steps).sort_values("total_steps")
    parts = [
        f"{row[cell]:.3f} at {int(row['total_steps']):,} steps (mean of {int(row['seeds'])} seeds)"
        for _, row in a3c.iterrows()
    ]
    heuristic = table.loc[table["policy"] == "heuristic", cell]
    text = f"The agent's success on {cell.removeprefix('success_')}: " + ", ".join(parts)
    if len(heuristic):
        text += f"; the straight-to-goal heuristic's {float(heuristic.iloc[0]):.3f}"
    if len(a3c) >= 2:
        first, last = a3c.iloc[0], a3c.iloc[-1]
        change = float(last[cell] - first[cell])
        times = last["total_steps"] / first["total_steps"]
        text += f". {times:g} times the budget " + (
            f"raised it by {change:.3f}" if change > 0 else f"did not raise it ({change:+.3f})"
        )
        if difference is not None:
            apart = difference.low > 0 or difference.high < 0
            text += (
                f", {difference.value:+.3f} [{difference.low:+.3f}, {difference.high:+.3f}] "
                f"(95 % CI, two-level bootstrap over seeds and episodes: {difference.n}), "
                + ("a CI that excludes no change" if apart else "a CI that includes no change")
            )
    return text + "."


def own_point_sentence(
    folder: Path,
    table: pd.DataFrame,
    grid: str,
    value: Any,
    test: pd.DataFrame,
    policy_hashes: Mapping[int, str],
    condition: str = "100_90",
    config: A3cRoughTerrainConfig | None = None,
) -> str:
    """What the point of the sweep in ``folder`` at ``grid`` = ``value`` (the notebook's own
    setting; ``table`` is the sweep's :func:`sweep_table`) is to this run: the same agents
    (every seed's ``policy.pt`` hash equals ``policy_hashes``, this run's per seed), another
    training of the same configuration, or, where the point ran on other settings than
    ``config`` (the notebook's), a training of another configuration, named; in the last two
    its success in ``condition`` is set beside this run's (``test``). "" where the sweep has
    no finished point there."""
    wanted = str(value).lower()
    points = json.loads((folder / MANIFEST).read_text())["points"]
    name = next((p["name"] for p in points if str(p["parameters"].get(grid)).lower() == wanted),
                None)  # fmt: skip
    if name is None or not (folder / name / "agents" / VARIANT).is_dir():
        return ""
    theirs = {}
    for record in sorted((folder / name / "agents" / VARIANT).glob("seed*/train.json")):
        data = json.loads(record.read_text())
        theirs[int(data["seed"])] = data["artifacts"][POLICY_FILE]
    rows = table[(table["policy"] == VARIANT) & (table[grid].astype(str).str.lower() == wanted)]
    if rows.empty:
        return ""
    there = float(rows.iloc[0][f"success_{condition}"])
    label = f"`{grid}` = {_shown(value)}"
    if theirs == dict(policy_hashes):
        return f"The sweep's {label} point is this notebook's own run, the same agents."
    here = float(np.mean([g.mean() for g in groups(test, VARIANT, condition)]))
    apart = {}
    if config is not None:
        apart = points_apart(folder, config.to_dict(), (grid,), defaults=defaults_of(config))
    if name in apart:
        other = ", ".join(f"{k} {_shown(v)}" for k, (v, _) in apart[name].items())
        ours = ", ".join(_shown(o) for _, (_, o) in apart[name].items())
        return (
            f"The sweep's {label} point is not this notebook's configuration: it ran with "
            f"{other} (here {ours}). Its success on {condition} was {there:.3f} there against "
            f"{here:.3f} here."
        )
    seeds = "the same seeds" if set(theirs) == set(policy_hashes) else f"seeds {sorted(theirs)}"
    return (
        f"The sweep's {label} point is this notebook's configuration trained at another time "
        f"(other agents, {seeds}): success on {condition} {there:.3f} there against "
        f"{here:.3f} here. Asynchronous workers do not repeat a training exactly, so two "
        f"trainings of one configuration differ by the learner's run-to-run spread."
    )


ENTROPY_VALIDATION = RESULTS_DIR / "a3c_rough_terrain" / "validation" / "entropy"
"""The validation runs that judged an entropy weight of 0.001 for quick (beside the profiles'
folders, which a run of the notebook replaces): ``validate.py`` trains them and applies
:func:`decide_entropy` to their ``validation_episodes.csv``, writing ``result.json``."""

ENTROPY_RULE = {"candidate": 0.001, "current": 0.01, "gain_at_least": 0.10, "seeds_higher": 2}
"""The rule for giving quick an entropy weight of 0.001 in place of the paper's 0.01, written
in ``validate.py`` before its runs: the greedy success on validation terrains, the mean over
the validation seeds, is at least ``gain_at_least`` above the current weight's, and higher
on at least ``seeds_higher`` of the seeds."""

ORIENTATION_VALIDATION = RESULTS_DIR / "a3c_rough_terrain" / "validation" / "orientation"
"""The validation runs that judged how quick's network reads the orientation (the goal
bearing as its sine and cosine, and the orientation straight into the LSTM as well):
``validate.py`` trains them, takes the current reading's agents from the entropy validation
(:data:`ENTROPY_VALIDATION`'s 0.01 weight, quick's settings on the same seeds) and applies
:func:`decide_setting` with :data:`ORIENTATION_RULE`, writing ``result.json``."""

ORIENTATION_RULE = {
    "candidate": "sincos+skip",
    "current": "angle",
    "gain_at_least": 0.10,
    "seeds_higher": 2,
}
"""The rule for quick to read the orientation as ``bearing_encoding = "sincos"`` with
``orientation_skip = True`` ("sincos+skip") in place of the paper's angles through the
orientation layer alone ("angle"), written in its ``validate.py`` before its runs: the same
test as :data:`ENTROPY_RULE`."""


GAE_VALIDATION = RESULTS_DIR / "a3c_rough_terrain" / "validation" / "gae"
"""The validation runs that judged generalised advantage estimation (lambda 0.95) for quick
against eq. 2's advantage (lambda 1.0, the orientation validation's agents)."""

GAE_RULE = {"candidate": 0.95, "current": 1.0, "gain_at_least": 0.10, "seeds_higher": 2}
"""The rule for quick's policy step to use lambda = 0.95 in place of 1.0, written in its
``validate.py`` before its runs: the same test as :data:`ENTROPY_RULE`."""


def decide_setting(episodes: pd.DataFrame, column: str, rule: dict[str, Any]) -> dict[str, Any]:
    """``rule`` (``candidate`` and ``current`` values of ``column``, ``gain_at_least``,
    ``seeds_higher``) applied to validation episodes (columns ``column``, ``seed``,
    ``outcome``; the same seeds under both values): the per-seed and mean greedy success,
    the gain, the seeds the candidate is higher on, a two-level bootstrap CI of the
    difference (reported, not used by the rule) and the decision (``adopt`` and
    ``<column>_for_quick``).

    Raises:
        ValueError: when the two values were trained on different seeds.
    """
    new, old = rule["candidate"], rule["current"]
    success = episodes.assign(success=(episodes["outcome"] == "success").astype(float))
    per_seed = success.groupby([column, "seed"])["success"].mean().unstack("seed")
    if per_seed.isna().any().any() or not {new, old} <= set(per_seed.index):
        raise ValueError(f"episodes: both {column} values need the same seeds")
    gain = float(per_seed.loc[new].mean() - per_seed.loc[old].mean())
    wins = int((per_seed.loc[new] > per_seed.loc[old]).sum())
    by_value = {v: seed_groups(success[success[column] == v], "success") for v in (new, old)}
    ci = two_level_difference(by_value[new], by_value[old])
    # a gain of exactly the bar passes whatever the rounding of the two means (1e-9 is far
    # below a rate's step, one episode in a few hundred)
    adopt = gain >= rule["gain_at_least"] - 1e-9 and wins >= rule["seeds_higher"]
    return {
        "success_per_seed": {
            str(v): {str(s): float(x) for s, x in per_seed.loc[v].items()} for v in (old, new)
        },
        "mean_success": {str(v): float(per_seed.loc[v].mean()) for v in (old, new)},
        "gain": gain,
        "seeds_higher": wins,
        "difference_ci": {
            "value": ci.value,
            "low": ci.low,
            "high": ci.high,
            "n": ci.n,
            "method": ci.method,
        },
        "rule": f"adopt {new} if gain >= {rule['gain_at_least']} and higher on >= "
        f"{rule['seeds_higher']} of {per_seed.shape[1]} seeds",
        "adopt": bool(adopt),
        f"{column}_for_quick": new if adopt else old,
    }


def decide_entropy(episodes: pd.DataFrame) -> dict[str, Any]:
    """:data:`ENTROPY_RULE` applied to validation episodes (column ``entropy_coef``): see
    :func:`decide_setting`."""
    try:
        return decide_setting(episodes, "entropy_coef", ENTROPY_RULE)
    except ValueError:
        raise ValueError("episodes: both entropy weights need the same seeds") from None


def validation_sentence(
    folder: Path, rule: dict[str, Any], subject: str, labels: tuple[str, str]
) -> str:
    """What a validation by ``rule`` decided, from ``result.json`` in ``folder`` ("" where it
    is absent): ``subject`` names what was judged, ``labels`` the candidate and the current
    setting as the sentence calls them."""
    path = folder / "result.json"
    if not path.is_file():
        return ""
    d = json.loads(path.read_text())
    new, old = str(rule["candidate"]), str(rule["current"])
    ci = d["difference_ci"]
    seeds = len(d["success_per_seed"][old])
    verdict = "so quick adopts it" if d["adopt"] else f"so quick keeps {labels[1]}"
    if ci["low"] <= 0 <= ci["high"]:
        verdict += " (the CI includes zero: the rule decides, not the CI)"
    return (
        f"{subject}, judged on validation seeds by a rule written before the runs "
        f"({d['rule']}): greedy success on validation terrains (100 m² at 90 and 80 %) "
        f"{d['mean_success'][new]:.3f} with {labels[0]} against {d['mean_success'][old]:.3f} "
        f"with {labels[1]}, a difference of {ci['value']:+.3f} [{ci['low']:+.3f}, "
        f"{ci['high']:+.3f}] (95 % CI, two-level bootstrap: {ci['n']}), higher on "
        f"{d['seeds_higher']} of {seeds} seeds, {verdict}."
    )


def entropy_validation_sentence(folder: Path = ENTROPY_VALIDATION) -> str:
    """What the entropy-weight validation decided (:func:`validation_sentence`)."""
    new, old = ENTROPY_RULE["candidate"], ENTROPY_RULE["current"]
    return validation_sentence(folder, ENTROPY_RULE, "The entropy weight",
                               (f"zeta = {new}", f"the paper's {old}"))  # fmt: skip


def orientation_validation_sentence(folder: Path = ORIENTATION_VALIDATION) -> str:
    """What the validation of the network's orientation reading decided
    (:func:`validation_sentence`)."""
    return validation_sentence(
        folder,
        ORIENTATION_RULE,
        "How the network reads the orientation",
        ("the bearing as its sine and cosine, also fed straight into the LSTM",
         "the paper's angles through the orientation layer alone"),
    )  # fmt: skip


def gae_validation_sentence(folder: Path = GAE_VALIDATION) -> str:
    """What the validation of generalised advantage estimation decided
    (:func:`validation_sentence`)."""
    new, old = GAE_RULE["candidate"], GAE_RULE["current"]
    labels = (f"GAE at lambda = {new}", f"eq. 2's advantage (lambda = {old})")
    return validation_sentence(folder, GAE_RULE, "The policy step's advantage estimate", labels)
