"""The paper's analyses and tables: training curves, aggregation over seeds, why targets time
out, DDPG against RRT* (Fig. 5), the reaction to a static and a moving cube (Fig. 6), and the
tables of this paper's sweeps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch as th

from roughnav import evaluation
from roughnav.envs.mapless import ARENA_SIZE, COLLISION_RANGE, MOVING_SPEED, OMEGA_MAX, V_MAX
from roughnav.experiment import EVAL_SEED_OFFSET, MODEL_FILE, RunSpec
from roughnav.papers.ddpg_mapless.config import PAPER, DdpgMaplessConfig
from roughnav.papers.ddpg_mapless.evaluate import (
    Driven,
    drive,
    drive_targets,
    load_model,
    make_eval_env,
    policy_of,
    run_min_speed,
    trained_min_speed,
)
from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle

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


def probe_layouts() -> dict[str, Layout]:
    """Fig. 6 probes: nothing, a static cube, and a cube crossing at 0.2 m/s, each ahead of a
    robot driving from (-1.5, 0) to (1.5, 0)."""
    cube = Obstacle.box(0.3, 0.0, (0.4, 0.4, 0.4))
    crossing = MovingObstacle(
        Obstacle.box(0.3, -0.9, (0.4, 0.4, 0.4)),
        waypoints=((0.3, -0.9), (0.3, 1.5)),
        speed=MOVING_SPEED,
        mode="pingpong",
    )
    return {
        "none": Layout(ARENA_SIZE, ARENA_SIZE),
        "static": Layout(ARENA_SIZE, ARENA_SIZE, obstacles=(cube,)),
        "moving": Layout(ARENA_SIZE, ARENA_SIZE, moving=(crossing,)),
    }


def fig6_probe(config: DdpgMaplessConfig, model_path: Path, steps: int = 80) -> pd.DataFrame:
    """Commanded v and omega over time in each probe, same start, goal and policy."""
    policy = policy_of(load_model(model_path))
    floor = trained_min_speed(model_path.parent)
    rows = []
    for name, layout in probe_layouts().items():
        env = make_eval_env("a", config.eval_arrive_distance, layout=layout,
                            robot_min_speed=floor)  # fmt: skip
        env.reset(seed=0)
        env.robot.reset(-1.5, 0.0, 0.0)
        obs = env.set_goal((1.5, 0.0))
        policy.reset()
        for t in range(steps):
            action = policy.act(obs)
            obs, _, terminated, _, info = env.step(action)
            s = env.robot.state()
            rows.append(
                {
                    "probe": name,
                    "t_s": (t + 1) * env.world.control_dt,
                    "a_v": float(action[0]),
                    "a_omega": float(action[1]),
                    "v": s.v,  # the commands the robot drives, after its action mapping
                    "omega": s.omega,
                    "x": s.x,
                    "y": s.y,
                    "collision": info["collision"],
                    "reached": info["is_success"],
                }
            )
            if terminated or info["is_success"] or math.hypot(s.x - 1.5, s.y) < 0.2:
                break
        env.close()
    return pd.DataFrame(rows)


def reaction_times(probe: pd.DataFrame, threshold: float = 0.1) -> dict[str, float]:
    """First time each obstacle probe's action departs from the obstacle-free run's action by
    more than ``threshold`` (normalised units) in either component; inf if it never does."""
    base = probe[probe["probe"] == "none"].set_index("t_s")[["a_v", "a_omega"]]
    out = {}
    for name in ("static", "moving"):
        run = probe[probe["probe"] == name].set_index("t_s")[["a_v", "a_omega"]]
        common = run.index.intersection(base.index)
        diff = (run.loc[common] - base.loc[common]).abs().max(axis=1)
        hits = diff[diff > threshold]
        out[name] = float(hits.index[0]) if len(hits) else float(np.inf)
    return out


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
