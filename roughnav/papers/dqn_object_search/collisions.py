"""What dqn_object_search's collisions hit: the test episodes' ``hit`` (wall, static or
moving obstacle) tabled per agent and seed, in a sentence, and in the collision claims'
likely cause."""

from __future__ import annotations

import pandas as pd

from roughnav.papers.dqn_object_search.config import AGENTS

HIT_KINDS = ("moving", "static", "wall")
"""What a collision can hit (the env's ``info["hit"]``): one of the two moving obstacles, one
of the four static ones, or the arena's wall."""


def collisions_by_hit(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per agent and seed, from test episodes (:func:`evaluate.run_episodes` rows with
    ``variant``, ``seed`` and ``hit``): collisions per episode, in all and by what the robot
    hit, and the share of the collisions that hit a moving obstacle (NaN with none)."""
    rows = []
    for (variant, seed), g in episodes.groupby(["variant", "seed"], sort=False):
        n = len(g)
        hits = g.loc[g["collision"].astype(bool), "hit"]
        row = {"variant": variant, "seed": seed, "episodes": n, "collisions": len(hits) / n}
        row.update({kind: float((hits == kind).sum()) / n for kind in HIT_KINDS})
        row["share moving"] = float((hits == "moving").mean()) if len(hits) else float("nan")
        rows.append(row)
    return pd.DataFrame(rows)


def hit_sentence(by_hit: pd.DataFrame) -> str:
    """What the table of :func:`collisions_by_hit` says, per agent, pooled over its seeds."""
    parts = []
    for variant in AGENTS:
        g = by_hit[by_hit["variant"] == variant]
        if g.empty:
            continue
        n = int(g["episodes"].sum())
        count = {k: round((g[k] * g["episodes"]).sum()) for k in ("collisions", *HIT_KINDS)}
        if not count["collisions"]:
            parts.append(f"{variant.upper()} collided in none of its {n} test episodes")
            continue
        kinds = ", ".join(f"{count[k]} {k}" for k in HIT_KINDS)
        parts.append(
            f"{variant.upper()} collided in {count['collisions']} of its {n} test episodes "
            f"({kinds}; {count['moving'] / count['collisions']:.0%} with a moving obstacle)"
        )
    return "; ".join(parts) + "." if parts else "No test episodes."


def hit_clause(hits: pd.DataFrame | None, agent: str) -> str:
    """``, X % of them with the moving obstacles, ...`` for ``agent``'s collisions, from a
    :func:`collisions_by_hit` table ("" without one or without collisions)."""
    if hits is None or agent not in set(hits["variant"]):
        return ""
    g = hits[hits["variant"] == agent]
    count = {k: (g[k] * g["episodes"]).sum() for k in ("collisions", *HIT_KINDS)}
    if not count["collisions"]:
        return ""
    share = {k: count[k] / count["collisions"] for k in HIT_KINDS}
    return (
        f", {share['moving']:.0%} of them with the two moving cylinders, "
        f"{share['static']:.0%} with the static obstacles and {share['wall']:.0%} with the wall "
        "(section 3)"
    )
