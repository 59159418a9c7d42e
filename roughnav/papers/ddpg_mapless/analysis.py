"""The paper's analyses and tables: training curves, aggregation over seeds, why targets time
out, the Fig. 4 drives, DDPG against RRT* (Fig. 5), the tables of this paper's sweeps, and
the claims' measurements (from the evaluation, Fig. 5 and the Fig. 6 probes) for the
verdict protocol (:mod:`roughnav.verdicts`): one :class:`Measurement` per rule metric of
``papers/ddpg_mapless.yaml``, the paper's own training read from the ``deviations`` sweep, the
deviations a run used, the per-seed table and the likely causes the "What we found" section
names.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch as th
from IPython.display import display

from roughnav import evaluation, verdicts
from roughnav.envs.mapless import COLLISION_RANGE, OMEGA_MAX, V_MAX
from roughnav.evaluation import Estimate, interval_estimate, seed_groups, two_level_bootstrap
from roughnav.experiment import EVAL_SEED_OFFSET, MODEL_FILE, RunSpec
from roughnav.papers.ddpg_mapless.config import (
    EVAL_WORLDS,
    PAPER,
    TEST_FLOOR_VARIANT,
    DdpgMaplessConfig,
)
from roughnav.papers.ddpg_mapless.evaluate import (
    MAX_STEPS_PER_TARGET,
    REACTION_THRESHOLD,
    Driven,
    drive,
    drive_targets,
    load_model,
    make_eval_env,
    policy_of,
    run_min_speed,
    trained_min_speed,
)
from roughnav.sim.arenas import Layout

METRICS = ("success", "collision", "timeout", "time_s", "path_m")
"""The per-seed evaluation metrics :func:`aggregate` summarises."""
RATES = ("success", "collision", "timeout")
"""The outcome rates a sweep point reports."""
DEVIATION_KEYS = ("speed_floor", "stage_b_world")
"""The grid of the ``deviations`` sweep: deviations 8 and 9 of the notebook."""


def training_curves(episodes: pd.DataFrame, window: int = 2000) -> pd.DataFrame:
    """Per (variant, seed, step bin): mean episode return and target success rate.

    Success rate is targets reached over targets attempted: an episode attempts its reached
    targets plus the one it was heading for when it ended (collision or time-out).
    """
    df = episodes.copy()
    df["bin"] = (np.ceil(df["timestep"] / window) * window).astype(int)
    grouped = df.groupby(["variant", "seed", "bin"])
    out = grouped.agg(ret=("return", "mean"), goals=("goals", "sum"), n=("goals", "size"))
    out["success_rate"] = out["goals"] / (out["goals"] + out["n"])
    return out.reset_index().rename(columns={"bin": "timestep", "ret": "return"})


def aggregate(per_seed: pd.DataFrame, by: tuple[str, ...] = ("variant", "world")) -> pd.DataFrame:
    """IQM over seeds with a 95 % stratified-bootstrap CI for every metric."""
    return evaluation.aggregate_seeds(per_seed, METRICS, by, count=("targets_per_seed", "targets"))


def stall_analysis(
    config: DdpgMaplessConfig,
    specs: Sequence[RunSpec],
    world: str = "unseen1",
    window: int = 100,
    still: float = 0.25,
    driven: Driven | None = None,
) -> pd.DataFrame:
    """Why targets time out: per agent, its time-outs on ``world`` (the evaluation's targets and
    seed; the tables come from ``driven``, :func:`~.evaluate.drive_runs`, where given), how many
    end with the robot staying put (every position of its last ``window`` steps within
    ``still`` m of where it ends: standing, turning on the spot, or circling as tightly as a
    robot with a speed floor can), and the critic's verdict at each time-out's last state: the
    median of Q(s, the actor's command) minus Q(s, the same turn at full speed). A positive gap
    means the critic itself rates staying there above driving on.
    """
    rows = []
    for spec in specs:
        model = load_model(spec.run_dir / MODEL_FILE)
        key = (spec.variant, spec.seed, world)
        if driven is not None:
            if key not in driven:
                raise KeyError(f"no driven table for {key}; drive_runs(config, specs) makes them")
            table = driven[key]
            if table.attrs.get("min_speed", 0.0) != 0.0:
                raise ValueError(f"the table of {key} was driven with a speed floor")
        else:
            table = drive(model, world, config.eval_targets, EVAL_SEED_OFFSET + spec.seed,
                          config.eval_arrive_distance,
                          robot_min_speed=run_min_speed(spec))  # fmt: skip
        outs = table["outcome"].to_numpy()
        timeouts = np.flatnonzero(outs == "timeout")
        spread = []  # farthest any of the last window's positions lies from the final one
        for k in timeouts:
            xy = np.asarray(table.attrs["trajectories"][k][-(window + 1) :])
            spread.append(float(np.hypot(*(xy - xy[-1]).T).max()))
        gaps = []
        if len(timeouts):
            obs = th.as_tensor(np.stack([table.attrs["final_obs"][k] for k in timeouts]))
            with th.no_grad():
                act = model.actor(obs)
                full = act.clone()
                full[:, 0] = 1.0
                gaps = (model.critic.q1_forward(obs, act)
                        - model.critic.q1_forward(obs, full)).squeeze(1).numpy()  # fmt: skip
        rows.append(
            {
                "variant": spec.variant,
                "seed": spec.seed,
                "world": world,
                "targets": len(table),
                "timeouts": len(timeouts),
                "staying_put": int(np.sum(np.array(spread) < still)),
                "median_q_actor_minus_full": float(np.median(gaps)) if len(gaps) else np.nan,
                "share_critic_prefers_actor": float(np.mean(np.array(gaps) > 0))
                if len(gaps)
                else np.nan,
            }
        )
    return pd.DataFrame(rows)


def fig4_runs(
    config: DdpgMaplessConfig, model_path: Path, targets: int = 5, seed: int = 7
) -> dict[str, tuple[Layout, pd.DataFrame]]:
    """Fig. 4: per evaluation world, its layout and the :func:`~.evaluate.drive_targets` table
    of the saved agent over ``targets`` targets (``seed``), on the robot it was trained with."""
    policy = policy_of(load_model(model_path))
    floor = trained_min_speed(model_path.parent)
    runs = {}
    for world in EVAL_WORLDS:
        env = make_eval_env(world, config.eval_arrive_distance, robot_min_speed=floor)
        try:
            table = drive_targets(policy, env, targets, seed, MAX_STEPS_PER_TARGET)
            runs[world] = (env.arena.layout, table)
        finally:
            env.close()
    return runs


def fig5_sequence(config: DdpgMaplessConfig, model_path: Path, seed: int = 5) -> dict[str, Any]:
    """The same numbered targets in unseen env 1, driven by DDPG (on the robot it was trained
    with) and by RRT* + pure pursuit (on the paper's robot, which may stop to turn on the spot);
    both start from the same pose."""
    # OMPL is a heavy optional dependency, needed only by this baseline
    from roughnav.agents.planners import PurePursuit, plan_and_follow_sequence

    floor = trained_min_speed(model_path.parent)
    env = make_eval_env("unseen1", config.eval_arrive_distance, robot_min_speed=floor)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    s = env.robot.state()
    targets: list[tuple[float, float]] = []
    previous = (s.x, s.y)
    while len(targets) < config.fig5_targets:  # each target at least 1.5 m from the last
        target = env.arena.sample_free(rng, 0.35)
        if np.hypot(target[0] - previous[0], target[1] - previous[1]) >= 1.5:
            targets.append(target)
            previous = target
    ddpg = drive_targets(
        policy_of(load_model(model_path)), env, len(targets), seed, 500, targets=targets
    )
    env.close()
    env = make_eval_env("unseen1", config.eval_arrive_distance)
    env.reset(seed=seed)
    rrt = plan_and_follow_sequence(
        env,
        targets,
        seed=seed,
        clearance=COLLISION_RANGE + 0.1,
        controller=PurePursuit(
            lookahead=0.2, v_max=V_MAX, omega_max=OMEGA_MAX, goal_tolerance=0.15
        ),
        time_limit=config.rrt_time_limit,
    )
    layout = env.arena.layout
    env.close()
    return {"targets": np.array(targets), "ddpg": ddpg, "rrt": rrt, "layout": layout}


def fig5_table(result: dict[str, Any], arrive_distance: float = 0.5) -> pd.DataFrame:
    """Per target: driven path length of DDPG and of RRT*, each one's detour, the ratio of the
    detours DDPG / RRT* where both reached it, and the outcomes.

    A detour is the driven length over the shortest drive that counts: the straight line from
    where that robot began the target to the edge of the ``arrive_distance`` disc around it.
    Detours, not raw lengths, are compared because the two need not start a target from the
    same place: after a collision or a time-out DDPG begins the next target elsewhere.
    """
    rows = []
    for k, (d, r) in enumerate(zip(result["ddpg"].to_dict("records"), result["rrt"],
                                   strict=True), 1):  # fmt: skip
        target = result["targets"][k - 1]
        start = r["trajectory"][0]
        rrt_straight = math.hypot(target[0] - start[0], target[1] - start[1])
        both = r["reached"] and d["outcome"] == "reached"
        ddpg_need = d["straight_m"] - arrive_distance
        rrt_need = rrt_straight - arrive_distance
        ddpg_detour = d["path_m"] / ddpg_need if ddpg_need > 0 else float("nan")
        rrt_detour = r["driven_length"] / rrt_need if rrt_need > 0 else float("nan")
        rows.append(
            {
                "target": k,
                "ddpg_outcome": d["outcome"],
                "ddpg_path_m": d["path_m"],
                "ddpg_straight_m": d["straight_m"],
                "rrt_outcome": "reached" if r["reached"] else "failed",
                "rrt_planned_m": r["planned_length"],
                "rrt_driven_m": r["driven_length"],
                "rrt_straight_m": rrt_straight,
                "ddpg_detour": ddpg_detour,
                "rrt_detour": rrt_detour,
                "ratio_ddpg_over_rrt": ddpg_detour / rrt_detour
                if both and rrt_detour > 0
                else float("nan"),
            }
        )
    return pd.DataFrame(rows)


def paper_success() -> dict[str, float]:
    """The paper's success rate per evaluation world (only unseen env 1 has one), from its
    facts file ``papers/ddpg_mapless.yaml``."""
    reported = PAPER.facts()["reported"]
    return {"unseen1": float(reported["success_unseen1"]["value"])}


# -- sweeps -------------------------------------------------------------------------------------


def sweep_rows(per_seed: pd.DataFrame) -> list[dict[str, Any]]:
    """What a sweep point reports (``metrics.json`` ``sweep_metrics``): per variant, seed and
    evaluation world the success, collision and time-out rates."""
    return [
        {
            "metric": metric,
            "value": float(r[metric]),
            "variant": r["variant"],
            "seed": int(r["seed"]),
            "world": r["world"],
        }
        for r in per_seed.to_dict("records")
        for metric in RATES
    ]


def sweep_table(
    merged: pd.DataFrame, keys: tuple[str, ...], aggregated: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Per variant, world and value of the sweep's grid ``keys``: every rate as the IQM over
    seeds with its 95 % CI's ends (``<metric>_low``, ``<metric>_high``) — the sweep's own
    aggregation (:func:`roughnav.evaluation.aggregate`, or its saved ``aggregated`` table,
    which spares the bootstrap), one row per point and world."""
    if aggregated is None:
        aggregated = evaluation.aggregate(merged[merged["metric"].isin(RATES)])
    aggregated = aggregated[aggregated["metric"].isin(RATES)]
    rows = []
    for values, g in aggregated.groupby(["variant", "world", *keys], sort=True):
        row: dict[str, Any] = dict(zip(["variant", "world", *keys], values, strict=True))
        for r in g.to_dict("records"):
            m = r["metric"]
            row.update({m: r["iqm"], f"{m}_low": r["ci_low"], f"{m}_high": r["ci_high"]})
        row["seeds"] = int(g["n_seeds"].max())
        rows.append(row)
    return pd.DataFrame(rows)


def budget_table(merged: pd.DataFrame, aggregated: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`sweep_table` of the ``budget`` sweep (grid: ``steps_stage_b``)."""
    return sweep_table(merged, ("steps_stage_b",), aggregated)


def deviations_table(merged: pd.DataFrame, aggregated: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`sweep_table` of the ``deviations`` sweep (grid: speed floor x stage-(b) world)."""
    return sweep_table(merged, DEVIATION_KEYS, aggregated)


# -- the claims' measurements (the verdict protocol) --------------------------------------------

PAPER_SETUP = {"speed_floor": "test", "stage_b_world": "b"}
"""The point of the ``deviations`` sweep trained as the paper: no speed floor in training,
stage (b) among the four corner cubes."""
PAPER_SETUP_LABELS = {
    TEST_FLOOR_VARIANT: "the paper's training in the deviations sweep, tested in the authors' "
    "test mode",
    "curriculum": "the paper's training in the deviations sweep, tested without a speed floor",
}
"""The rows of the paper's own setup: the curriculum agents of :data:`PAPER_SETUP`, in each
evaluation of that point."""
SUCCESS_METRICS = {"success_b": "b", "success_unseen1": "unseen1", "success_unseen2": "unseen2"}
"""The rule metrics that are a success rate, and their world."""


@dataclass(frozen=True)
class Measurement:
    """A rule metric measured: its ``estimate`` (None where it could not be, and then
    ``missing`` says why) and the per-seed values it rests on."""

    metric: str
    estimate: Estimate | None
    per_seed: Mapping[int, float]
    missing: str = ""


def _units(estimate: Estimate, unit: str) -> Estimate:
    """``estimate`` with its episodes named as what they are (targets, start poses)."""
    return dataclasses.replace(estimate, n=estimate.n.replace("episode", unit))


def _mean_measurement(frame: pd.DataFrame, column: str, metric: str, unit: str) -> Measurement:
    """The mean of per-seed means of ``frame[column]`` with its two-level bootstrap CI."""
    groups = seed_groups(frame, column) if len(frame) else []
    if not groups:
        return Measurement(metric, None, {}, f"no seed has a value of {column}")
    per_seed = frame.groupby("seed")[column].mean().dropna()
    return Measurement(metric, _units(two_level_bootstrap(groups), unit), per_seed.to_dict())


def _time_difference(targets: pd.DataFrame) -> Measurement:
    """Time to reach a target in unseen env 2 minus unseen env 1 (reached targets only), the
    worlds' seeds resampled as independent groups."""
    metric = "time_unseen2_minus_unseen1_s"
    two, one = (targets[targets["world"] == w] for w in ("unseen2", "unseen1"))
    a, b = (seed_groups(w, "time_s") if len(w) else [] for w in (two, one))
    if not a or not b:
        return Measurement(metric, None, {}, "no target reached in unseen env 1 or 2")
    diff = two.groupby("seed")["time_s"].mean() - one.groupby("seed")["time_s"].mean()
    est = evaluation.two_level_difference(a, b)
    return Measurement(metric, _units(est, "target"), diff.dropna().to_dict())


def measure_claims(
    targets: pd.DataFrame, fig5_lengths: pd.DataFrame, fig5_seed: int, reactions: pd.DataFrame
) -> dict[str, Measurement]:
    """Every rule metric of ``papers/ddpg_mapless.yaml``, by name, from the curriculum agents:
    the success rates over (seed, target) (:func:`target_outcomes`), the time difference
    between the unseen worlds, the mean DDPG / RRT* detour ratio over the Fig. 5 targets both
    reached (one seed's sequence: ``fig5_seed``), and the Fig. 6 probe metrics over (seed,
    start pose) (:func:`probe_reactions`). Two-level bootstrap CIs throughout."""
    out = {
        metric: _mean_measurement(targets[targets["world"] == world], "reached", metric, "target")
        for metric, world in SUCCESS_METRICS.items()
    }
    out["time_unseen2_minus_unseen1_s"] = _time_difference(targets)
    ratios = fig5_lengths[["ratio_ddpg_over_rrt"]].assign(seed=fig5_seed)
    out["path_ratio_ddpg_over_rrt"] = _mean_measurement(
        ratios, "ratio_ddpg_over_rrt", "path_ratio_ddpg_over_rrt", "target"
    )
    for metric, column in (("omega_lead_s", "omega_lead_s"),
                           ("slow_time_moving_minus_static_s", "slow_time_moving_minus_static_s"),
                           ("collision_rate_moving", "collision_moving")):  # fmt: skip
        out[metric] = _mean_measurement(reactions, column, metric, "start pose")
    return out


def paper_setup_measurements(
    merged: pd.DataFrame | None, profile: str
) -> dict[str, list[tuple[str, Measurement]]]:
    """Per success metric: (row label, measurement) of the paper's own training
    (:data:`PAPER_SETUP`) in each of its evaluations (:data:`PAPER_SETUP_LABELS`), read from
    the merged ``deviations`` sweep. The merged sweep keeps one success rate per seed, not the
    targets' outcomes, so these CIs are a bootstrap over seeds only, and say so."""
    out: dict[str, list[tuple[str, Measurement]]] = {}
    for metric, world in SUCCESS_METRICS.items():
        out[metric] = []
        for variant, label in PAPER_SETUP_LABELS.items():
            missing = (f"the deviations sweep has not been run at profile {profile!r} "
                       f"(roughnav sweep ddpg_mapless --name deviations)")  # fmt: skip
            values = pd.Series(dtype=float)
            if merged is not None:
                part = merged[(merged["variant"] == variant) & (merged["world"] == world)
                              & (merged["metric"] == "success")]  # fmt: skip
                for key, value in PAPER_SETUP.items():
                    part = part[part[key] == value]
                values = part.set_index("seed")["value"].astype(float).sort_index()
                missing = "the deviations sweep has no complete point speed_floor=test, " \
                    f"stage_b_world=b with {variant!r} in world {world}"  # fmt: skip
            if values.empty:
                out[metric].append((label, Measurement(metric, None, {}, missing)))
                continue
            est = interval_estimate(values.to_numpy(), metric="mean")
            est = dataclasses.replace(
                est, method=f"{est.method}; seeds only: the merged sweep keeps one success "
                "rate per seed, not its targets' outcomes",
            )  # fmt: skip
            out[metric].append((label, Measurement(metric, est, values.to_dict())))
    return out


def run_deviations(config: DdpgMaplessConfig) -> tuple[str, ...]:
    """The deviations from the paper's setup that this run's training uses (deviations 8 and
    9 of the notebook), where its config differs from the ``paper`` profile's."""
    paper = DdpgMaplessConfig.for_profile("paper")
    out = []
    if config.speed_floor != paper.speed_floor:
        out.append(
            f"a {config.test_min_speed:.2f} m/s speed floor in training and in every "
            "evaluation, where the authors floor only their test loop (deviation 8)"
        )
    if config.stage_b_world != paper.stage_b_world:
        out.append(
            f"stage (b) fine-tuned in {config.stage_b_world} (random five-obstacle layouts), "
            "not among the four corner cubes (deviation 9)"
        )
    return tuple(out)


def verdict_rows(
    claims: Mapping[str, verdicts.Claim],
    measured: Mapping[str, Measurement],
    deviations: Sequence[str],
    paper_setup: Mapping[str, Sequence[tuple[str, Measurement]]] | None = None,
) -> list[verdicts.Row]:
    """Every claim judged by its rule on its metric's measurement, with this run's
    ``deviations``, in the yaml's order; after a claim, its rows of the paper's own setup
    (``paper_setup``, :func:`paper_setup_measurements`), judged without them.

    Raises:
        KeyError: a testable claim whose metric has no measurement.
    """
    rows = []
    for claim in claims.values():
        if not claim.rule.testable:
            rows.append(verdicts.assess(claim, None, deviations))
            continue
        if claim.rule.metric not in measured:
            raise KeyError(f"no measurement of {claim.rule.metric} for claim {claim.id}")
        m = measured[claim.rule.metric]
        rows.append(verdicts.assess(claim, m.estimate, deviations, missing=m.missing or None))
        for label, p in (paper_setup or {}).get(claim.rule.metric, ()):
            rows.append(verdicts.assess(claim, p.estimate, (), label=label,
                                        missing=p.missing or None))  # fmt: skip
    return rows


def per_seed_table(
    claims: Mapping[str, verdicts.Claim],
    measured: Mapping[str, Measurement],
    paper_setup: Mapping[str, Sequence[tuple[str, Measurement]]] | None = None,
) -> pd.DataFrame:
    """The per-seed values every verdict rests on: one row per row of :func:`verdict_rows`
    (claim id, ``setup``, metric), one column ``seed <k>`` per seed (NaN where a seed has
    none)."""
    rows = []
    for claim in claims.values():
        metric = claim.rule.metric
        found = [("ours", measured[metric])] if metric in measured else []
        found += list((paper_setup or {}).get(metric, ()))
        for label, m in found:
            row: dict[str, Any] = {"id": claim.id, "setup": label, "metric": metric}
            row.update({f"seed {k}": v for k, v in sorted(m.per_seed.items())})
            rows.append(row)
    table = pd.DataFrame(rows)
    seeds = sorted((c for c in table.columns if c.startswith("seed ")),
                   key=lambda c: int(c.split()[1]))  # fmt: skip
    return table[["id", "setup", "metric", *seeds]]


# -- "What we found" ------------------------------------------------------------------------------

SEE = {
    "learns_training_world": "section 3 (the evaluation table) and section 9's per-seed table",
    "success_unseen1": "section 3 (the evaluation table) and section 9's per-seed table",
    "success_unseen2": "section 3 (the evaluation table) and section 9's per-seed table",
    "slower_unseen2": "section 3 (the time_s column of the evaluation table)",
    "loops_vs_rrt": "section 4 (Fig. 5 and its path-length table)",
    "fig6_turns_earlier": "section 5 (Fig. 6 and its per-probe table)",
    "fig6_slows_longer": "section 5 (Fig. 6 and its per-probe table)",
    "avoids_moving_cube": "section 5 (Fig. 6 and its per-probe table)",
}
"""Where each claim's numbers show, for its paragraph of "What we found"."""
SEE_PAPER_SETUP = "section 7 (the deviations sweep, its table and figure)"
_BLIND = ("the policy sees one scan and its previous velocity, no history, so a moving cube "
          "and a static one at the same place look the same to it")  # fmt: skip


def _misses(collision: float, timeout: float, where: str) -> str:
    """Which kind of miss dominates, in words, from the two rates."""
    head = (
        f"in {where} {collision:.0%} of the targets end in a collision and {timeout:.0%} time out"
    )
    if collision >= timeout:
        return f"{head}: most misses are collisions"
    return f"{head}: most misses are time-outs (section 7 counts those that stay put)"


def likely_causes(
    targets: pd.DataFrame, fig5_lengths: pd.DataFrame, reactions: pd.DataFrame
) -> dict[str, str]:
    """The most likely cause of each claim's verdict where it is not reproduced, by claim id,
    assembled from the numbers (means over seeds of the curriculum agents)."""
    rates = targets.groupby(["world", "seed"])[["reached", "collision", "timeout", "time_s"]]
    rates = rates.mean().groupby("world").mean()
    out = {
        cid: _misses(rates.loc[w, "collision"], rates.loc[w, "timeout"], f"world {w}")
        for cid, w in (("learns_training_world", "b"), ("success_unseen1", "unseen1"),
                       ("success_unseen2", "unseen2")) if w in rates.index
    }  # fmt: skip
    if {"unseen1", "unseen2"} <= set(rates.index):
        t1, t2 = rates.loc["unseen1", "time_s"], rates.loc["unseen2", "time_s"]
        out["slower_unseen2"] = (
            f"reached targets take {t2:.1f} s in unseen env 2 and {t1:.1f} s in unseen env 1; "
            f"only reached targets are timed, and {1 - rates.loc['unseen2', 'reached']:.0%} of "
            "unseen env 2's targets are not reached, so its hardest targets leave the average"
        )
    both = fig5_lengths.dropna(subset=["ratio_ddpg_over_rrt"])
    if len(both):
        d, r = both["ddpg_detour"].mean(), both["rrt_detour"].mean()
        out["loops_vs_rrt"] = (
            f"over the {len(both)} targets both reached, DDPG's mean detour is {d:.2f} and "
            f"RRT*'s {r:.2f} (1.00 is the straight line): DDPG's paths are longer, by less "
            "than a circle or U-turn adds; one seed's sequence of few targets"
        )
    if len(reactions):
        n, never = (
            len(reactions),
            int(reactions[["static_censored", "moving_censored"]].sum().sum()),
        )
        rs, rm = reactions["reaction_static_s"].mean(), reactions["reaction_moving_s"].mean()
        ss, sm = reactions["slow_static_s"].mean(), reactions["slow_moving_s"].mean()
        k = int(reactions["collision_moving"].sum())
        ks = int((reactions["outcome_static"] == "collision").sum())
        out["fig6_turns_earlier"] = (
            f"{_BLIND}: the angular velocity departs from the obstacle-free run's after "
            f"{rs:.1f} s with the static cube and {rm:.1f} s with the moving one (means over "
            f"{n} probes; {never} of the {2 * n} runs never departed)"
        )
        out["fig6_slows_longer"] = (
            f"{_BLIND}: the linear command stays more than {REACTION_THRESHOLD} below the "
            f"obstacle-free run's for {ss:.1f} s with the static cube and {sm:.1f} s with the "
            f"moving one (means over {n} probes)"
        )
        out["avoids_moving_cube"] = (
            f"{k} of {n} moving-cube runs end in a collision ({ks} of {n} with the static "
            "cube): a policy that sees one scan at a time steers away from where the cube is, "
            "not from where it is going"
        )
    return out


def paper_setup_causes(merged: pd.DataFrame | None) -> dict[tuple[str, str], str]:
    """The likely cause of each paper's-setup row (by claim metric and row label) where it is
    not reproduced: how the paper's training misses, from the ``deviations`` sweep."""
    if merged is None:
        return {}
    part = merged
    for key, value in PAPER_SETUP.items():
        part = part[part[key] == value]
    rates = part.groupby(["variant", "world", "metric"])["value"].mean()
    out = {}
    for metric, world in SUCCESS_METRICS.items():
        for variant, label in PAPER_SETUP_LABELS.items():
            c, t = (rates.get((variant, world, m), float("nan")) for m in ("collision", "timeout"))
            if math.isnan(c) or math.isnan(t):
                continue
            why = (
                "trained without a speed floor, the agent stops in front of obstacles"
                if t > c
                else "floored only at test, it drives on where it learnt to stop"
            )
            out[(metric, label)] = (
                f"with the paper's training {_misses(c, t, f'world {world}')}; {why}: the two "
                "training deviations (8 and 9) are what our main row needs"
            )
    return out


def found_paragraphs(
    rows: Sequence[verdicts.Row],
    causes: Mapping[str, str],
    setup_causes: Mapping[tuple[str, str], str] | None = None,
) -> list[str]:
    """One paragraph of "What we found" per row of :func:`verdict_rows`
    (:func:`roughnav.verdicts.found_paragraph`), with its likely cause where it is not
    reproduced (``causes`` by claim id, :func:`likely_causes`; ``setup_causes`` for the
    paper's-setup rows, :func:`paper_setup_causes`) and where its numbers show."""
    out = []
    for row in rows:
        cid, setup = row.claim.id, bool(row.label)
        cause = None
        if row.verdict.verdict == verdicts.NOT_REPRODUCED:
            key = (row.claim.rule.metric, row.label)
            cause = (setup_causes or {}).get(key) if setup else causes.get(cid)
            cause = cause or "not computed: the numbers that would say why are missing here"
        see = SEE_PAPER_SETUP if setup else SEE.get(cid)
        out.append(verdicts.found_paragraph(row, cause=cause, see=see))
    return out


def show_table(table: pd.DataFrame, precision: int = 3) -> None:
    """Display ``table`` in full (every row, column and character), floats to ``precision``
    decimals (the verdict table has its own: :func:`roughnav.verdicts.show`)."""
    with pd.option_context("display.max_colwidth", None, "display.max_rows", None,
                           "display.max_columns", None, "display.width", None,
                           "display.precision", precision):  # fmt: skip
        display(table)
