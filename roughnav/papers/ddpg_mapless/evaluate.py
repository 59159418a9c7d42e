"""Evaluation: a trained agent drives to targets one after another, one row per target.

:func:`drive_targets` is the test episode (any :class:`~roughnav.agents.policy.Policy`);
:func:`drive` and :func:`evaluate` run it for a saved agent, :func:`drive_runs` and
:func:`evaluate_runs` for every trained run (in worker processes), and :func:`evaluate_cli`
is ``roughnav evaluate ddpg_mapless``. Every agent drives the robot it was trained with: its
speed floor comes from its run's parameters.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Self

import numpy as np
import pandas as pd
from stable_baselines3 import DDPG

from roughnav import paths
from roughnav.agents.policy import Policy, SB3Policy
from roughnav.config import ParameterError
from roughnav.envs.mapless import V_MAX, MaplessNavEnv
from roughnav.evaluation import saved_runs
from roughnav.experiment import EVAL_SEED_OFFSET, MODEL_FILE, RunSpec, load_params, parallel_map
from roughnav.papers.ddpg_mapless.config import (
    CLI_WORLDS,
    EVAL_WORLDS,
    PAPER_ID,
    VARIANTS,
    DdpgMaplessConfig,
    DdpgMaplessParams,
)

MAX_STEPS_PER_TARGET = 250
"""Steps a target has to be reached in before it times out (the training episode's length)."""


def load_model(path: Path) -> DDPG:
    """A saved agent, on the CPU (SB3's DDPG: what a LeanDDPG saves)."""
    return DDPG.load(path, device="cpu")


def policy_of(model: DDPG) -> SB3Policy:
    """The deterministic actor of an SB3 model (``predict(obs, deterministic=True)``)."""
    return SB3Policy(model)


def trained_min_speed(run_dir: Path) -> float:
    """The speed floor of the robot a run's agent was trained with (from its train.json)."""
    params = load_params(run_dir, DdpgMaplessParams)
    assert isinstance(params, DdpgMaplessParams)
    return params.min_speed


class FlooredPolicy:
    """``policy`` with its linear command raised to at least ``min_speed`` (m/s) on a robot
    whose action maps onto v in [``robot_min_speed``, 0.5] m/s.

    The authors' testing mode (ddpg_stage_1.py) does this with 0.05 m/s so that the robot
    never stands still; the angular command is left as it is.
    """

    def __init__(self, policy: Policy, min_speed: float, robot_min_speed: float = 0.0) -> None:
        self.policy = policy
        lo = robot_min_speed  # v = lo + (V_MAX - lo) (a0 + 1) / 2
        self.a_min = 2.0 * (min_speed - lo) / (V_MAX - lo) - 1.0

    def reset(self) -> None:
        self.policy.reset()

    def act(self, obs: np.ndarray) -> np.ndarray:
        action = np.array(self.policy.act(obs), dtype=np.float32, copy=True)
        action[0] = max(float(action[0]), self.a_min)
        return action

    def save(self, path: Path) -> None:
        raise TypeError("a speed floor is a test mode, not weights: save the policy it wraps")

    @classmethod
    def load(cls, path: Path) -> Self:
        raise TypeError("a speed floor is a test mode, not weights: load the policy it wraps")


def make_eval_env(
    world: str, arrive_distance: float, layout: Any = None, robot_min_speed: float = 0.0
) -> MaplessNavEnv:
    """The evaluation env: no time limit (targets time out one by one instead);
    ``robot_min_speed`` is the robot's speed floor (the agent's training one)."""
    return MaplessNavEnv(
        world=world, arrive_distance=arrive_distance, layout=layout, min_speed=robot_min_speed
    )


def drive_targets(
    policy: Policy,
    env: Any,
    n_targets: int,
    seed: int,
    max_steps_per_target: int,
    targets: list[tuple[float, float]] | None = None,
) -> pd.DataFrame:
    """Drive ``policy`` to ``n_targets`` targets in turn; one row per target.

    Each target ends as ``reached`` (time and driven path length recorded), ``collision``
    (the robot restarts from a fresh free pose: a new episode, so the policy is reset) or
    ``timeout`` (no arrival within ``max_steps_per_target`` steps; the next target is
    drawn where the robot is). With ``targets`` the targets are those points in order, else
    drawn by the env's seeded generator. ``attrs["trajectories"]`` holds each target's driven
    points and ``attrs["final_obs"]`` the observation its last step returned.
    """
    env_u = env.unwrapped
    obs, _ = env.reset(seed=seed)
    policy.reset()
    dt = env_u.world.control_dt
    rows, traj, finals = [], [], []
    for k in range(n_targets):
        if targets is not None:
            obs = env_u.set_goal(targets[k])
        goal = tuple(env_u.goal)
        start = env_u.robot.state()
        path, steps, outcome = 0.0, 0, "timeout"
        px, py = start.x, start.y
        points = [(px, py)]
        while steps < max_steps_per_target:
            obs, _, terminated, _, info = env.step(policy.act(obs))
            steps += 1
            s = env_u.robot.state()
            path += math.hypot(s.x - px, s.y - py)
            px, py = s.x, s.y
            points.append((px, py))
            if info["is_success"]:
                outcome = "reached"
                break
            if terminated:
                outcome = "collision"
                break
        rows.append(
            {
                "target": k,
                "goal_x": goal[0],
                "goal_y": goal[1],
                "start_x": start.x,
                "start_y": start.y,
                "outcome": outcome,
                "steps": steps,
                "time_s": steps * dt,
                "path_m": path,
                "straight_m": math.hypot(goal[0] - start.x, goal[1] - start.y),
            }
        )
        traj.append(points)
        finals.append(np.array(obs, dtype=np.float32))
        if outcome == "collision":
            obs, _ = env.reset()
            policy.reset()
        elif outcome == "timeout" and targets is None:
            obs = env_u.set_goal()
    table = pd.DataFrame(rows)
    table.attrs["trajectories"] = traj
    table.attrs["final_obs"] = finals
    return table


def target_metrics(targets: pd.DataFrame) -> dict[str, float]:
    """Rates of the three outcomes, and mean time and path length over reached targets."""
    reached = targets[targets["outcome"] == "reached"]
    return {
        "success": float((targets["outcome"] == "reached").mean()),
        "collision": float((targets["outcome"] == "collision").mean()),
        "timeout": float((targets["outcome"] == "timeout").mean()),
        "time_s": float(reached["time_s"].mean()) if len(reached) else float("nan"),
        "path_m": float(reached["path_m"].mean()) if len(reached) else float("nan"),
        "targets": len(targets),
    }


def drive(
    model: str | Path | DDPG,
    world: str,
    n_targets: int,
    seed: int,
    arrive_distance: float = 0.5,
    max_steps_per_target: int = MAX_STEPS_PER_TARGET,
    min_speed: float = 0.0,
    robot_min_speed: float = 0.0,
) -> pd.DataFrame:
    """The :func:`drive_targets` table of an agent (a saved agent's path, or the model loaded)
    on ``world`` over ``n_targets`` fresh targets (``seed``); ``min_speed`` > 0 drives it in
    the authors' test mode (:class:`FlooredPolicy`); ``robot_min_speed`` is the robot's own
    speed floor (give the one the agent was trained with)."""
    env = make_eval_env(world, arrive_distance, robot_min_speed=robot_min_speed)
    try:
        saved = isinstance(model, str | os.PathLike)
        policy: Policy = policy_of(load_model(model) if saved else model)  # type: ignore[arg-type]
        if min_speed > robot_min_speed:
            policy = FlooredPolicy(policy, min_speed, robot_min_speed)
        table = drive_targets(policy, env, n_targets, seed, max_steps_per_target)
        table.attrs["min_speed"] = min_speed if min_speed > robot_min_speed else 0.0
        table.attrs["robot_min_speed"] = robot_min_speed
        return table
    finally:
        env.close()


def evaluate(
    model_path: Path,
    world: str,
    n_targets: int,
    seed: int,
    arrive_distance: float = 0.5,
    max_steps_per_target: int = MAX_STEPS_PER_TARGET,
    min_speed: float = 0.0,
    robot_min_speed: float = 0.0,
) -> dict[str, float]:
    """Metrics of a saved agent on ``world`` over ``n_targets`` fresh targets (``seed``);
    ``min_speed`` and ``robot_min_speed`` as in :func:`drive`."""
    table = drive(
        model_path, world, n_targets, seed, arrive_distance, max_steps_per_target, min_speed,
        robot_min_speed,
    )  # fmt: skip
    return target_metrics(table)


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate ddpg_mapless``: every saved seed of ``agent`` (default curriculum),
    each on the robot it was trained with (its speed floor, from its train.json)."""
    variant = agent or "curriculum"
    runs = saved_runs(PAPER_ID, profile, variant, VARIANTS, env, CLI_WORLDS,
                      results_dir=paths.RESULTS_DIR)  # fmt: skip
    per_seed = {}
    for run in runs:
        try:
            floor = trained_min_speed(run)
        except (FileNotFoundError, ValueError) as exc:  # no train.json, or an older record
            raise ParameterError("profile", str(exc)) from exc
        per_seed[run.name] = evaluate(run / MODEL_FILE, env, episodes, seed,
                                      robot_min_speed=floor)  # fmt: skip
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "targets_per_seed": episodes, "seed": seed, "per_seed": per_seed}  # fmt: skip


Driven = dict[tuple[str, int, str], pd.DataFrame]
"""Driven tables of :func:`drive_runs`, keyed by (variant, seed, world)."""


def run_min_speed(spec: RunSpec) -> float:
    """The speed floor a run's agent is trained with, from its typed parameters."""
    params = spec.params
    if not isinstance(params, DdpgMaplessParams):
        raise TypeError(f"{spec.key}: needs DdpgMaplessParams, got {type(params).__name__}")
    return params.min_speed


def drive_runs(
    config: DdpgMaplessConfig,
    specs: Sequence[RunSpec],
    worlds: tuple[str, ...] = EVAL_WORLDS,
    min_speed: float = 0.0,
) -> Driven:
    """Per (variant, seed, world): the :func:`drive` table over ``config.eval_targets``
    targets. Evaluation seeds are disjoint from training seeds (``EVAL_SEED_OFFSET`` +
    training seed), so every start and target is fresh. Each agent drives the robot it was
    trained with (its spec's speed floor); ``min_speed`` as in :func:`evaluate`. The tables
    are driven in worker processes (:func:`roughnav.experiment.parallel_map`), each one as it
    would be here.
    """
    keys, tasks = [], []
    for spec in specs:
        for world in worlds:
            keys.append((spec.variant, spec.seed, world))
            tasks.append((spec.run_dir / MODEL_FILE, world, config.eval_targets,
                          EVAL_SEED_OFFSET + spec.seed, config.eval_arrive_distance, min_speed,
                          run_min_speed(spec)))  # fmt: skip
    return dict(zip(keys, parallel_map(_drive_task, tasks, desc="evaluating"), strict=True))


def _drive_task(task: tuple[Any, ...]) -> pd.DataFrame:
    path, world, n, seed, arrive, min_speed, robot_min_speed = task
    return drive(path, world, n, seed, arrive, MAX_STEPS_PER_TARGET, min_speed, robot_min_speed)


def evaluate_runs(
    config: DdpgMaplessConfig,
    specs: Sequence[RunSpec],
    worlds: tuple[str, ...] = EVAL_WORLDS,
    min_speed: float = 0.0,
    driven: Driven | None = None,
) -> pd.DataFrame:
    """Per (variant, seed, world): the target metrics over ``config.eval_targets``
    targets, out of ``driven`` (tables of :func:`drive_runs` with the same arguments) or
    driven now."""
    if driven is None:
        driven = drive_runs(config, specs, worlds, min_speed)
    rows = [
        {
            "variant": spec.variant,
            "seed": spec.seed,
            "world": world,
            **target_metrics(driven[(spec.variant, spec.seed, world)]),
        }
        for spec in specs
        for world in worlds
    ]
    return pd.DataFrame(rows)


def episode_frames(model_path: Path, world: str, seed: int, steps: int) -> list[np.ndarray]:
    """Top-down frames of one episode of the agent (for a GIF), on the robot it was trained
    with."""
    floor = trained_min_speed(model_path.parent)
    env = MaplessNavEnv(world=world, min_speed=floor, render_mode="rgb_array")
    policy = policy_of(load_model(model_path))
    obs, _ = env.reset(seed=seed)
    policy.reset()
    frames = []
    for _ in range(steps):
        obs, _, terminated, _, _ = env.step(policy.act(obs))
        frames.append(env.render())
        if terminated:
            break
    env.close()
    return frames
