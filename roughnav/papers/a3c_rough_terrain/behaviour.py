"""How a3c_rough_terrain's trained policies act, beside what they reach: how decided the
network's action distribution is over its test steps, and its success when each action is
drawn from that distribution instead of taking the likeliest (the paper's choice)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from roughnav.evaluation import seed_groups, two_level_bootstrap
from roughnav.papers.a3c_rough_terrain.evaluate import TURN_TOLERANCE
from roughnav.papers.a3c_rough_terrain.train import VARIANT


def policy_name(policy: str) -> str:
    """How the tables name a policy."""
    return {VARIANT: "A3C (ours)", "heuristic": "straight to goal", "random": "random"}[policy]


UNIFORM_ENTROPY = float(np.log(4))
"""The entropy (nats) of a uniform choice among the four primitives: 1.386."""


def decisiveness_table(test: pd.DataFrame) -> pd.DataFrame:
    """Per trained seed, over its test steps (every cell): the mean entropy of the network's
    action distribution and the mean probability of its likeliest action, beside its greedy
    success. A policy near :data:`UNIFORM_ENTROPY` and 0.25 has learned almost nothing: its
    greedy action is the argmax of nearly equal logits."""
    agent = test[test["policy"] == VARIANT]
    rows = []
    for seed, g in agent.groupby("seed", sort=True):
        w = g["steps"]
        rows.append(
            {
                "seed": int(seed),
                "entropy (nats)": float((g["policy_entropy"] * w).sum() / w.sum()),
                "likeliest action p": float((g["likeliest_p"] * w).sum() / w.sum()),
                "greedy success": float((g["outcome"] == "success").mean()),
                "episodes": len(g),
            }
        )
    return pd.DataFrame(rows)


def decisiveness_sentence(table: pd.DataFrame) -> str:
    """What :func:`decisiveness_table` shows, against a uniform choice."""
    if table.empty:
        return "No trained agent's test episodes."
    per = ", ".join(
        f"seed {int(r['seed'])} {r['entropy (nats)']:.3f} nats and {r['likeliest action p']:.2f}"
        for _, r in table.iterrows()
    )
    return (
        f"The trained policies' action distributions over their test steps (entropy; mean "
        f"probability of the likeliest action): {per}. A uniform choice among the four "
        f"primitives is {UNIFORM_ENTROPY:.3f} nats and 0.25."
    )


def greedy_vs_sampled(test: pd.DataFrame, sampled: pd.DataFrame) -> pd.DataFrame:
    """Per trained seed and over the seeds (two-level bootstrap), the success on the cell of
    ``sampled`` (:func:`evaluate.sampled_episodes`) taking the likeliest action (``test``'s
    episodes there) and drawing it from the network's distribution."""
    cond = str(sampled["condition"].iloc[0])
    greedy = test[(test["policy"] == VARIANT) & (test["condition"] == cond)]
    rows = []
    for label, part in (("likeliest action (the paper's)", greedy), ("drawn", sampled)):
        won = part.assign(success=(part["outcome"] == "success").astype(float))
        per = won.groupby("seed")["success"].mean()
        est = two_level_bootstrap(seed_groups(won, "success"))
        rows.append(
            {
                "action": label,
                "condition": cond,
                **{f"seed {int(k)}": float(v) for k, v in per.items()},
                "success": est.value,
                "ci_low": est.low,
                "ci_high": est.high,
                "n": est.n,
            }
        )
    return pd.DataFrame(rows)


def sampled_sentence(table: pd.DataFrame) -> str:
    """What :func:`greedy_vs_sampled` shows."""
    greedy, drawn = table.iloc[0], table.iloc[1]
    return (
        f"On {greedy['condition']}, taking the likeliest action the agents reach "
        f"{greedy['success']:.3f} [{greedy['ci_low']:.3f}, {greedy['ci_high']:.3f}] of the test "
        f"goals; drawing each action from the network's distribution, on the same terrains, "
        f"{drawn['success']:.3f} [{drawn['ci_low']:.3f}, {drawn['ci_high']:.3f}] ({drawn['n']}; "
        "two-level bootstrap). Table I and the verdicts keep the paper's choice, the likeliest "
        "action."
    )


def seeds_clause(test: pd.DataFrame) -> str:
    """``; per seed ...``: the trained seeds' success on 100 m², 90 %, and how the worst
    seed's test episodes end most often, where there are several seeds ("" otherwise)."""
    agent = test[test["policy"] == VARIANT]
    if agent["seed"].nunique() < 2:
        return ""
    cell = agent[agent["condition"] == "100_90"]
    per_seed = cell.groupby("seed")["outcome"].apply(lambda o: float((o == "success").mean()))
    worst = int(per_seed.idxmin())
    ends = agent[agent["seed"] == worst]["outcome"].value_counts(normalize=True)
    common = str(ends.index[0])
    rates = ", ".join(f"{v:.2f}" for v in per_seed)
    return (
        f"; the seeds land far apart (on 100 m², 90 %: {rates}), seed {worst}'s test episodes "
        f"ending most often in '{common}' ({ends.iloc[0]:.0%} of them)"
    )


def turn_table(test: pd.DataFrame) -> pd.DataFrame:
    """Per policy (and seed, for the agent): the turns in place chosen with the goal off the
    heading, toward it and away from it, the share toward it, and the share of steps driven
    backward, over every test episode (columns ``turns_toward``, ``turns_away``,
    ``reverse_steps`` and ``steps`` of the test table)."""
    rows = []
    for (policy, seed), part in test.groupby(["policy", "seed"], sort=False):
        toward, away = int(part["turns_toward"].sum()), int(part["turns_away"].sum())
        rows.append(
            {
                "policy": policy_name(policy),
                "seed": seed,
                "turns toward the goal": toward,
                "turns away": away,
                "share toward": toward / (toward + away) if toward + away else float("nan"),
                "share of steps in reverse": float(part["reverse_steps"].sum())
                / max(int(part["steps"].sum()), 1),
            }
        )
    return pd.DataFrame(rows)


def turn_sentence(turns: pd.DataFrame) -> str:
    """What :func:`turn_table` shows: each policy's share of turns toward the goal."""
    parts, reversing = [], []
    for policy, part in turns.groupby("policy", sort=False):
        toward = part["turns toward the goal"].sum()
        total = toward + part["turns away"].sum()
        share = f"{toward / total:.2f}" if total else "no turns"
        seeds = reverse = ""
        if len(part) > 1:
            seeds = " (per seed " + ", ".join(f"{v:.2f}" for v in part["share toward"]) + ")"
            reverse = " (per seed " + ", ".join(
                f"{v:.2f}" for v in part["share of steps in reverse"]
            ) + ")"  # fmt: skip
        parts.append(f"{policy} {share}{seeds}")
        steps = part["share of steps in reverse"]
        reversing.append(f"{policy} {steps.mean():.2f}{reverse}")
    return (
        f"Of the turns in place chosen with the goal more than {TURN_TOLERANCE:g} rad off the "
        "heading, the share toward the goal: " + "; ".join(parts) + ". 1.00 is every such "
        "turn toward the goal (the heuristic's, by construction); about 0.5 is either way "
        "as often (random, or spinning in place); well below 0.5 is turning away from it, "
        "or steering the rear at a goal behind while driving backward to it, which is what "
        "the share of steps in reverse tells apart: " + "; ".join(reversing) + "."
    )
