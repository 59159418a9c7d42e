"""The tables and analyses of dqn_object_search.

Training cost and curves (Figs. 12/13/15/16 data), Table 3 per seed and beside the paper, the
tables of the discount-factor sweep
(Figs. 14/17), and the measurements the claims of ``papers/dqn_object_search.yaml`` are
judged on (one per rule metric, with CIs that carry the seed and the episode variance), with
the sentences and the "What we found" paragraphs the notebook assembles from them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from roughnav import verdicts
from roughnav.envs.object_search import LINEAR_SPEED
from roughnav.evaluation import (
    TWO_LEVEL,
    Estimate,
    difference_estimate,
    interval_estimate,
    seed_groups,
    two_level_bootstrap,
    two_level_difference,
)
from roughnav.papers.dqn_object_search.collisions import hit_clause
from roughnav.papers.dqn_object_search.config import AGENTS, NOT_SETUP, DqnObjectSearchConfig
from roughnav.papers.dqn_object_search.evaluate import RunData
from roughnav.papers.dqn_object_search.sweeps import sweep_table
from roughnav.verdicts import Claim, Row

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
                    "ci_method": est.method,
                }
            )
    return pd.DataFrame(rows)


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
    return sweep_table(merged, "gamma")


# -- the claims' measurements: one estimate per rule metric of papers/dqn_object_search.yaml ---

REPS = 2000
"""Bootstrap resamples of every CI made here."""


@dataclass(frozen=True)
class Measurement:
    """The estimate of one rule's metric, or why there is none (``missing``)."""

    estimate: Estimate | None
    missing: str = ""


def profile_deviations(values: Mapping[str, Any]) -> list[str]:
    """The deviations from the paper's setup of a run with config ``values``: each field the
    paper's setup has whose value differs from the ``paper`` profile's, with its source."""
    paper = DqnObjectSearchConfig().for_profile("paper").to_dict()
    source = {row["name"]: row["source"] for row in DqnObjectSearchConfig.describe()}
    return [
        f"{name} = {_number(values[name])} (paper profile: {_number(paper[name])}; {source[name]})"
        for name in paper
        if name not in NOT_SETUP and name in values and values[name] != paper[name]
    ]


def test_measurements(data: RunData) -> dict[str, Measurement]:
    """The Table 3 metrics: ``goals_per_100_<agent>`` (targets per 100 test episodes) and
    ``collision_rate_<agent>``, each a two-level bootstrap over seeds and test units, and
    ``goals_gain_ddqn_over_dqn``, (DDQN - DQN) / DQN goals, a two-level difference (and
    ``goals_diff_ddqn_minus_dqn``, DDQN - DQN in goals per 100 episodes)."""
    goals = {a: _unit_groups(data, a, "goals") for a in AGENTS}
    out = {}
    for a in AGENTS:
        out[f"goals_per_100_{a}"] = _measure(lambda a=a: two_level_bootstrap(goals[a]), data.unit)
        out[f"collision_rate_{a}"] = _measure(
            lambda a=a: two_level_bootstrap(_unit_groups(data, a, "collisions")), data.unit
        )
    for name, rel in (("goals_gain_ddqn_over_dqn", True), ("goals_diff_ddqn_minus_dqn", False)):
        out[name] = _measure(lambda r=rel: two_level_difference(
            goals["ddqn"], goals["dqn"], relative=r), data.unit)  # fmt: skip
    return out


def training_measurements(data: RunData) -> dict[str, Measurement]:
    """The metrics of the training curves (Figs. 12/13/15/16), from the training episodes:
    ``early_reward_gap_ddqn_vs_dqn`` and ``late_reward_spread_ddqn_vs_dqn`` (two-level),
    ``rise_delay_ddqn_minus_dqn`` (per-seed values only) and ``td_error_change_<agent>``
    (two-level; the last quarter against the first quarter after learning starts)."""
    groups = {(a, w): seed_groups(data.episodes(a, w), "return") for a in AGENTS
              for w in ("first", "last")}  # fmt: skip
    out = {
        "early_reward_gap_ddqn_vs_dqn": _measure(lambda: two_level_difference(
            groups["ddqn", "first"], groups["dqn", "first"], relative=True),
            note="A: DDQN, B: DQN, the episodes that end in the first quarter of training"),
        "late_reward_spread_ddqn_vs_dqn": _measure(lambda: two_level_spread_difference(
            groups["ddqn", "last"], groups["dqn", "last"]),
            note="A: DDQN, B: DQN, the episodes that end in the last quarter of training"),
    }  # fmt: skip
    rise = rise_fractions(data)
    by_agent = {a: rise.loc[rise["variant"] == a, "rise"].dropna().to_numpy() for a in AGENTS}
    out["rise_delay_ddqn_minus_dqn"] = _measure(
        lambda: _per_seed_difference(by_agent["ddqn"], by_agent["dqn"])
    )
    for a in AGENTS:
        late, early = (seed_groups(data.episodes(a, w), "td_error") for w in ("last", "learning"))
        out[f"td_error_change_{a}"] = _measure(
            lambda late=late, early=early: two_level_difference(late, early, relative=True),
            note="A: the last quarter of training, B: the first quarter after learning starts, "
            "of the same seeds (resampled as independent groups, which widens the CI)",
        )
    return out


def rise_fractions(data: RunData, window: int = 100) -> pd.DataFrame:
    """Per (variant, seed): the share of training after which the smoothed reward (the binned
    ``window``-episode running mean of the Figs. 12/15 curves) first reaches half its final
    level (its mean over the last tenth of training); NaN where that level is not positive."""
    total = int(data.parameters["total_steps"])
    binned = bin_curves(training_curves(data.training, window), total)
    rows = [
        {"variant": v, "seed": s,
         "rise": rise_fraction(g["timestep"].to_numpy(), g["avg_return"].to_numpy(), total)}
        for (v, s), g in binned.groupby(["variant", "seed"], sort=False)
    ]  # fmt: skip
    return pd.DataFrame(rows, columns=["variant", "seed", "rise"])


def rise_fraction(steps: np.ndarray, values: np.ndarray, total_steps: int) -> float:
    """The first of ``steps`` (sorted) at which ``values`` reach half their mean over the last
    tenth of ``total_steps``, as a share of ``total_steps``; NaN where that mean is not
    positive (no rise to measure) or no step lies in the last tenth."""
    late = values[steps > 0.9 * total_steps]
    final = float(late.mean()) if late.size else math.nan
    if not final > 0:
        return math.nan
    return float(steps[np.flatnonzero(values >= final / 2)[0]] / total_steps)


def two_level_spread_difference(
    a: Sequence[np.ndarray], b: Sequence[np.ndarray], reps: int = REPS, seed: int = 0
) -> Estimate:
    """(A - B) / |B|, A and B the mean over a group's seeds of the standard deviation (ddof 1)
    of each seed's episode values, with a 95 % percentile CI from a two-level bootstrap as
    :func:`~roughnav.evaluation.two_level_bootstrap` draws it (seeds with replacement, then
    episodes within each drawn seed; the two groups independently). Seeds with fewer than two
    episodes are left out.

    Raises:
        ValueError: a group without a seed of two episodes, or a B of zero spread.
    """
    xs, ys = (
        [np.asarray(g, dtype=float) for g in gs if len(g) >= 2] for gs in (a, b)
    )  # fmt: skip
    for name, gs in (("a", xs), ("b", ys)):
        if not gs:
            raise ValueError(f"{name}: no seed with two episodes or more")
    pa, pb = (float(np.mean([g.std(ddof=1) for g in gs])) for gs in (xs, ys))
    if pb == 0.0:
        raise ValueError("b: its spread is 0, so (A - B) / |B| is undefined")
    rng = np.random.default_rng(seed)
    da, db = _spread_draws(xs, reps, rng), _spread_draws(ys, reps, rng)
    with np.errstate(divide="ignore", invalid="ignore"):
        diff = (da - db) / np.abs(db)
    low, high = np.percentile(diff[np.isfinite(diff)], [2.5, 97.5])
    one = " (one seed in a group: its episodes only)" if min(len(xs), len(ys)) == 1 else ""
    method = (
        f"{TWO_LEVEL}, A and B resampled independently{one}; (A − B) / |B| of the mean over "
        f"seeds of the per-seed standard deviation ({reps} resamples, percentile 95 % CI)"
    )
    n = f"{_count_episodes(xs)} vs {_count_episodes(ys)}"
    return Estimate((pa - pb) / abs(pb), float(low), float(high), min(len(xs), len(ys)), method,
                    n)  # fmt: skip


def _spread_draws(groups: list[np.ndarray], reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` draws of the mean over seeds of the per-seed std: seeds, then episodes."""
    drawn = rng.integers(0, len(groups), size=(reps, len(groups)))
    stds = np.empty(drawn.shape)
    for s, values in enumerate(groups):
        rows, cols = np.nonzero(drawn == s)
        picks = values[rng.integers(0, values.size, size=(rows.size, values.size))]
        stds[rows, cols] = picks.std(axis=1, ddof=1)
    return stds.mean(axis=1)


def gamma_per_seed(merged: pd.DataFrame) -> pd.DataFrame:
    """Per (agent, gamma, seed) of a merged gamma sweep: ``late_reward``, the mean of the binned
    100-episode running reward over the last quarter of training, and ``test_goals``, the
    mean goals per test run (Table 3 protocol)."""
    keys = ["agent", "gamma", "seed"]
    curves = merged[merged["metric"] == "avg_return"]
    last = curves[curves["timestep"] > 0.75 * curves["timestep"].max()]
    late = last.groupby(keys)["value"].mean().rename("late_reward")
    goals = merged[merged["metric"] == "test_goals_mean"].groupby(keys)["value"].mean()
    return pd.concat([late, goals.rename("test_goals")], axis=1).reset_index()


def gamma_measurements(merged: pd.DataFrame | None, best: float = 0.99) -> dict[str, Measurement]:
    """``gamma099_margin_<agent>`` from a merged gamma sweep (:func:`gamma_margin` of each γ's
    per-seed ``late_reward``); missing where the sweep has not been run, or lacks γ = ``best``
    or any other γ."""
    metrics = [f"gamma099_margin_{a}" for a in AGENTS]
    if merged is None:
        why = "the gamma sweep has not been run at this profile and setup (roughnav sweep"
        return {m: Measurement(None, f"{why} dqn_object_search --name gamma)") for m in metrics}
    table = gamma_per_seed(merged).dropna(subset=["late_reward"])
    out = {}
    for metric, agent in zip(metrics, AGENTS, strict=True):
        part = table[table["agent"] == agent]
        groups = {float(g): p["late_reward"].to_numpy() for g, p in part.groupby("gamma")}
        if not any(math.isclose(g, best) for g in groups) or len(groups) < 2:
            out[metric] = Measurement(None, f"the sweep has no γ = {best} or no other γ")
        else:
            out[metric] = Measurement(gamma_margin(groups, best))
    return out


def gamma_margin(
    groups: Mapping[float, np.ndarray], best: float = 0.99, reps: int = REPS, seed: int = 0
) -> Estimate:
    """(m(``best``) - max of the other m(γ)) / |that max|, m(γ) the mean of γ's per-seed values,
    with a 95 % percentile CI from a bootstrap over each γ's seeds (independently; the best
    other γ chosen again in each resample). Per-seed values only: a sweep point keeps one
    number per seed."""
    rng = np.random.default_rng(seed)
    points, draws = {}, {}
    for gamma, values in groups.items():
        values = np.asarray(values, dtype=float)
        points[gamma] = values.mean()
        draws[gamma] = values[rng.integers(0, values.size, (reps, values.size))].mean(axis=1)
    key = next(g for g in groups if math.isclose(g, best))
    others = [g for g in groups if g != key]
    rival = max(points[g] for g in others)
    rivals = np.max([draws[g] for g in others], axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        diff = (draws[key] - rivals) / np.abs(rivals)
    low, high = np.percentile(diff[np.isfinite(diff)], [2.5, 97.5])
    method = (
        "per-seed values only (the merged sweep keeps one number per seed and γ, no episodes): "
        f"bootstrap over each γ's seeds, (γ {best} − best other γ) / |best other γ| of the "
        f"mean over seeds ({reps} resamples, percentile 95 % CI)"
    )
    seeds = sorted({len(v) for v in groups.values()})
    n = f"{len(groups)} γ × {'–'.join(map(str, seeds))} seed{'s' if seeds[-1] > 1 else ''}"
    return Estimate(float((points[key] - rival) / abs(rival)), float(low), float(high),
                    min(seeds), method, n)  # fmt: skip


def claims_per_seed(data: RunData) -> pd.DataFrame:
    """Per (agent, seed): every per-seed value the claims' estimates are made of: goals per
    100 test episodes, collision rate, the reward per training episode in the first and last
    quarter, its std in the last, the mean |TD error| in the first quarter after learning
    starts and in the last, its relative change, and the rise (:func:`rise_fractions`)."""
    rise = rise_fractions(data).set_index(["variant", "seed"])["rise"]
    rows = []
    for (agent, seed), _ in data.training.groupby(["variant", "seed"], sort=False):
        t = data.test[(data.test["variant"] == agent) & (data.test["seed"] == seed)]

        def part(which: str, column: str, agent: str = agent, seed: int = seed) -> pd.Series:
            episodes = data.episodes(agent, which)
            return episodes.loc[episodes["seed"] == seed, column]

        early, late = part("learning", "td_error").mean(), part("last", "td_error").mean()
        rows.append({
            "agent": agent, "seed": seed,
            "goals_per_100": 100 * (t["goals"] / t["episodes"]).mean(),
            "collision_rate": (t["collisions"] / t["episodes"]).mean(),
            "reward_first_quarter": part("first", "return").mean(),
            "reward_last_quarter": part("last", "return").mean(),
            "reward_std_last_quarter": part("last", "return").std(ddof=1),
            "td_error_early": early, "td_error_late": late, "td_error_change": late / early - 1,
            "rise_fraction": rise.get((agent, seed), math.nan),
        })  # fmt: skip
    return pd.DataFrame(rows)


def estimates_table(measured: Mapping[str, Measurement], metrics: Sequence[str]) -> pd.DataFrame:
    """``metrics`` of ``measured`` as a table: value, CI, its method and n (or why missing)."""
    rows = []
    for name in metrics:
        e, why = measured[name].estimate, measured[name].missing
        lo, hi = (e.low, e.high) if e else (math.nan, math.nan)
        method = e.method if e else f"missing: {why}"
        rows.append(
            {"metric": name, "value": e.value if e else math.nan, "ci_low": lo, "ci_high": hi,
             "ci_method": method, "n": e.n if e else ""}
        )  # fmt: skip
    return pd.DataFrame(rows)


def judge_claims(
    claims: Mapping[str, Claim],
    runs: Sequence[tuple[str, Mapping[str, Measurement], Sequence[str]]],
) -> list[Row]:
    """Every claim judged on each of ``runs`` = (label, measurements by metric, deviations),
    in claim order: the first run gives every claim a row (a ``not_tested`` rule, or a
    missing measurement, is *not tested* with its reason); a further run (e.g. the paper's
    budget, labelled) gives a row to each claim it measures."""
    rows = []
    for claim in claims.values():
        if not claim.rule.testable:
            rows.append(verdicts.assess(claim, None))
            continue
        for i, (label, measured, deviations) in enumerate(runs):
            m = measured.get(claim.rule.metric)
            if m is None and i:
                continue
            m = m or Measurement(None, "this notebook does not measure it")
            rows.append(verdicts.assess(claim, m.estimate, deviations, label=label,
                                        missing=m.missing or None))  # fmt: skip
    return rows


# -- the computed conclusions: sentences and the "What we found" paragraphs ------------------

_SEE = {
    "collision_rate": "section 3 (Table 3 per seed) and the per-seed table of section 7",
    "goals_per_100": "section 3 (Table 3 per seed) and the per-seed table of section 7",
    "goals_gain": "section 3 (DDQN − DQN) and the per-seed table of section 7",
    "gamma099_margin": "section 6 (the gamma sweep per seed and the Figs. 14/17 analogue)",
}
_TRAINING_SEE = "section 2 (the Figs. 12/13/15/16 analogue) and the per-seed table of section 7"


@dataclass(frozen=True)
class Evidence:
    """What the causes of one run's rows quote: its per-seed table (:func:`claims_per_seed`),
    its config values, where the sweep has been run :func:`gamma_per_seed`, and where the
    test episodes name what each collision hit, :func:`collisions_by_hit`."""

    per_seed: pd.DataFrame
    parameters: Mapping[str, Any]
    gamma: pd.DataFrame | None = None
    hits: pd.DataFrame | None = None
    """:func:`collisions_by_hit` of the run's test episodes, where they name what was hit."""


def found_paragraphs(rows: Sequence[Row], evidence: Mapping[str, Evidence]) -> list[str]:
    """One "What we found" paragraph per row (:func:`roughnav.verdicts.found_paragraph`),
    with the cause computed from ``evidence`` (by row label) where a claim is not reproduced
    (and where the gain is inconclusive), and the section that shows it."""
    out = []
    for row in rows:
        metric = row.claim.rule.metric
        family = next((k for k in _SEE if metric.startswith(k)), None)
        see = _SEE[family] if family else (_TRAINING_SEE if metric else None)
        cause = None
        judged = row.verdict.verdict
        if row.estimate is not None and (
            judged == verdicts.NOT_REPRODUCED
            or (judged == verdicts.INCONCLUSIVE and family == "goals_gain")
        ):
            cause = _cause(row, evidence[row.label]) + _budget_clause(row, rows)
        out.append(verdicts.found_paragraph(row, cause=cause, see=see))
    return out


def _cause(row: Row, ev: Evidence) -> str:
    """The most likely cause of ``row``'s verdict, in words assembled from ``ev``."""
    metric, p = row.claim.rule.metric, ev.parameters
    m = ev.per_seed.groupby("agent").mean(numeric_only=True)
    lo, hi = (ev.per_seed.groupby("agent").agg(f) for f in ("min", "max"))
    k = ev.per_seed.groupby("agent").size()

    def seeds(a: str, column: str, form: str) -> str:
        if k[a] == 1:
            return "one seed"
        return f"seeds {lo.at[a, column]:{form}}–{hi.at[a, column]:{form}}"

    agent = next((a for a in AGENTS if metric.endswith(f"_{a}") and "_vs_" not in metric
                  and "_over_" not in metric), "")  # fmt: skip
    name, eps = agent.upper(), f"the first {p['exploration_fraction']:.0%} of training"
    if metric.startswith("collision_rate"):
        return (
            f"{name} ends {m.at[agent, 'collision_rate']:.0%} of its test episodes in a "
            f"collision ({seeds(agent, 'collision_rate', '.0%')}){hit_clause(ev.hits, agent)}: "
            f"the robot always drives at {LINEAR_SPEED} m/s and can only turn, an episode ends "
            "at its first collision, and the paper states no rate, so its 'without collision' "
            "may describe the runs it shows (Fig. 10) rather than every test episode"
        )
    if metric.startswith("goals_per_100"):
        goals = m.at[agent, "goals_per_100"]
        return (
            f"{name} reaches {goals:.0f} cans per 100 test episodes "
            f"({seeds(agent, 'goals_per_100', '.0f')}), "
            f"{goals / row.claim.rule.value:.0%} of the paper's {row.claim.rule.value:.0f}: "
            f"{m.at[agent, 'collision_rate']:.0%} of its episodes end early in a collision, "
            "and our arena, detector and robot are stand-ins for the paper's (deviations 1–3), "
            "so absolute counts need not transfer"
        )
    if metric.startswith("goals_gain"):
        ranges = ", ".join(f"{a.upper()} {seeds(a, 'goals_per_100', '.0f')}" for a in AGENTS)
        spread = (hi["goals_per_100"] - lo["goals_per_100"]).max()
        gap = PAPER_TABLE3["ddqn"][0] - PAPER_TABLE3["dqn"][0]
        within = (
            "with one seed per agent the seed-to-seed spread is not measured"
            if k.min() == 1
            else f"the seeds of one agent differ by up to {spread:.0f} goals per 100 episodes"
        )
        return (
            f"{within} ({ranges}), against the paper's gap of {gap:.0f}; and the paper's "
            "'DQN' is Stable "
            "Baselines' DQN class, which runs Double DQN by default (deviation 5), so its two "
            "agents may not differ by the Double-DQN target alone"
        )
    if metric.startswith("gamma099_margin") and ev.gamma is not None:
        g = ev.gamma[ev.gamma["agent"] == agent].groupby("gamma").mean(numeric_only=True)
        paper_steps = DqnObjectSearchConfig().total_steps
        return (
            f"for {name}, γ = 0.99 {_standing(g, 'late_reward')} on the last-quarter reward and "
            f"{_standing(g, 'test_goals')} on the test goals; the sweep trains "
            f"{p['total_steps']:,} steps a point (the paper: {paper_steps:,}), and γ = 0.99 "
            "looks 1/(1 − γ) = 100 steps ahead, the whole time allowed for one can, which may "
            "need the longer training the sweep has not been run with"
        )
    if metric.startswith("early_reward_gap"):
        r = m["reward_first_quarter"]
        return (
            f"both agents follow the same ε schedule (from 1 to 0.02 over {eps}), so much "
            f"of the first quarter is exploration they share: its reward per episode is "
            f"{r['dqn']:.0f} for DQN and {r['ddqn']:.0f} for DDQN"
        )
    if metric.startswith("rise_delay"):
        r = m["rise_fraction"]
        return (
            f"both curves reach half their final level at {r['dqn']:.1%} (DQN) and "
            f"{r['ddqn']:.1%} (DDQN) of training, while ε anneals over {eps}: the shared "
            "exploration schedule sets the rise"
        )
    if metric.startswith("late_reward_spread"):
        s, f, last = (
            m["reward_std_last_quarter"],
            m["reward_first_quarter"],
            m["reward_last_quarter"],
        )
        return (
            f"the reward per episode in the last quarter has a standard deviation of "
            f"{s['ddqn']:.0f} for DDQN and {s['dqn']:.0f} for DQN, much of it the +500 of a "
            "detection that an episode earns or misses whatever the target; DDQN's reward per "
            f"episode goes from {f['ddqn']:.0f} in the first quarter to {last['ddqn']:.0f} in "
            f"the last (DQN: {f['dqn']:.0f} to {last['dqn']:.0f})"
        )
    if metric.startswith("td_error_change"):
        gamma = float(p["gamma"])
        return (
            f"{name}'s mean |TD error| goes from {m.at[agent, 'td_error_early']:.1f} in the "
            f"first quarter after learning starts to {m.at[agent, 'td_error_late']:.1f} in the "
            "last: the |TD error| grows with the Q values it is measured on, which grow as the "
            f"agent learns to collect +500 per detection with γ = {gamma} (a horizon of "
            f"{1 / (1 - gamma):.0f} steps); the paper does not define its 'TD error' (a loss, "
            "or smoothed), so its falling curve may measure another quantity"
        )
    return f"{row.verdict.reason}"


def _budget_clause(row: Row, rows: Sequence[Row]) -> str:
    """For a row of the notebook's own run: what the paper's budget gave for the same claim."""
    other = next((r for r in rows if r.claim.id == row.claim.id and r.label and
                  r.estimate is not None), None)  # fmt: skip
    if row.label or other is None:
        return ""
    d, est, judged = row.claim.rule.decimals + 1, other.estimate, other.verdict.verdict
    assert est is not None
    then = {
        verdicts.NOT_REPRODUCED: "not reproduced either, so the shorter training is not the cause",
        verdicts.INCONCLUSIVE: "inconclusive",
    }.get(judged, f"{judged}, so the shorter training is the likely cause")
    return f"; with {other.label}: {est.value:.{d}f} [{est.low:.{d}f}, {est.high:.{d}f}], {then}"


def _standing(table: pd.DataFrame, column: str, gamma: float = 0.99) -> str:
    """Where γ = ``gamma`` stands among the sweep's γ on ``column``, with the numbers."""
    order = table[column].sort_values(ascending=False)
    rank = list(order.index).index(next(g for g in order.index if math.isclose(g, gamma))) + 1
    word = {1: "is the highest", len(order): "is the lowest"}.get(rank, f"ranks {rank}")
    values = ", ".join(f"{v:.0f} at γ = {g:g}" for g, v in order.items())
    return f"{word} of {len(order)} ({values})"


def gamma_sentence(table: pd.DataFrame) -> str:
    """What the gamma sweep shows (:func:`gamma_per_seed`): where γ = 0.99 stands among the
    sweep's γ on the test goals and on the last-quarter reward, per agent."""
    parts = []
    for a in AGENTS:
        g = table[table["agent"] == a].groupby("gamma").mean(numeric_only=True)
        if not any(math.isclose(x, 0.99) for x in g.index):
            return "The sweep has no γ = 0.99 point."
        parts.append(
            f"for {a.upper()}, γ = 0.99 {_standing(g, 'test_goals')} on the cans per test run "
            f"and {_standing(g, 'late_reward')} on the last-quarter reward"
        )
    return f"In the sweep (means over seeds), {'; '.join(parts)}; the paper finds 0.99 the best."


def cost_sentence(cost: pd.DataFrame) -> str:
    """What the training-cost table shows, in one sentence."""
    paper = cost.filter(like="paper_wall_s").iloc[0, 0]
    return (
        f"Training took {cost['wall_s'].mean():.0f} s per agent on average "
        f"({cost['steps_per_s'].mean():.0f} steps/s, {len(cost)} runs of "
        f"{cost['steps'].iloc[0]:,} steps); the paper's 15 h for 150,000 steps, scaled to "
        f"this budget, is {paper:.0f} s."
    )


def _percent(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{x:+.1%}"


def table3_sentence(measured: Mapping[str, Measurement]) -> str:
    """What Table 3 per seed shows: goals and collisions per agent, and DDQN - DQN."""
    parts, paper = [], {a: PAPER_TABLE3[a][0] for a in AGENTS}
    for a in AGENTS:
        goals, coll = (measured[f"{k}_{a}"].estimate for k in ("goals_per_100", "collision_rate"))
        if goals is None or coll is None:
            return "No test episodes at this budget."
        parts.append(
            f"{a.upper()} reaches {goals.value:.1f} cans per 100 test episodes "
            f"[{goals.low:.1f}, {goals.high:.1f}] and ends {coll.value:.0%} of them in a "
            "collision"
        )
    g, ratio = measured["goals_gain_ddqn_over_dqn"].estimate, paper["ddqn"] / paper["dqn"] - 1
    tail = ""
    if g is not None:
        tail = f"; DDQN relative to DQN: {_percent(g.value)} [{_percent(g.low)}, "
        tail += f"{_percent(g.high)}] (the paper: {ratio:+.1%})"
    return f"{'; '.join(parts)} (the paper: {paper['dqn']:.0f} and {paper['ddqn']:.0f}){tail}."


def _unit_groups(data: RunData, agent: str, column: str) -> list[np.ndarray]:
    """``agent``'s per-seed arrays of ``column`` per test episode (goals per 100 episodes)."""
    part = data.test[data.test["variant"] == agent]
    scale = 100.0 if column == "goals" else 1.0
    return seed_groups(part.assign(value=scale * part[column] / part["episodes"]), "value")


def _measure(make: Callable[[], Estimate], unit: str = "episode", note: str = "") -> Measurement:
    """``make()`` as a measurement, its method naming the resampled ``unit`` and ``note``; a
    missing one (with the reason) where the data cannot give it (e.g. no episode in a span)."""
    try:
        with np.errstate(invalid="ignore", divide="ignore"):  # a B of 0 in a resample: NaN
            est = make()
    except ValueError as err:
        return Measurement(None, f"too few episodes at this budget ({err})")
    method, n = est.method, est.n
    if unit != "episode":
        method = method.replace("episodes within seed", f"{unit}s within seed (the run saved "
                                "no per-episode outcomes)")  # fmt: skip
        n = n.replace("episode", unit)
    return Measurement(replace(est, method=f"{method}; {note}" if note else method, n=n))


def _per_seed_difference(a: np.ndarray, b: np.ndarray) -> Estimate:
    if not (a.size and b.size):
        raise ValueError("no seed whose smoothed reward rises to a positive final level")
    est = difference_estimate(a, b)
    return replace(est, method=f"per-seed values only (one rise per seed's curve): {est.method}")


def _count_episodes(groups: Sequence[np.ndarray]) -> str:
    sizes = sorted({len(g) for g in groups})
    episodes = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}–{sizes[-1]}"
    return f"{len(groups)} seed{'s' if len(groups) > 1 else ''} × {episodes} episodes"


def _number(value: Any) -> str:
    return f"{value:,}" if isinstance(value, int) and not isinstance(value, bool) else str(value)
