"""Evaluation: a trained agent drives to targets one after another, one row per target.

:func:`drive_targets` is the test episode (any :class:`~roughnav.agents.policy.Policy`);
:func:`drive` and :func:`evaluate` run it for a saved agent, :func:`drive_runs` and
:func:`evaluate_runs` for every trained run (in worker processes), and :func:`evaluate_cli`
is ``roughnav evaluate ddpg_mapless``; :func:`target_outcomes` lists every target's outcome.
:func:`fig6_probes` drives the Fig. 6 probes (a static and a moving cube starting at the same
place, over several start poses, every trained seed) and :func:`probe_reactions` measures
them (reaction times, time slowed down, outcomes). Every agent drives the robot it was
trained with: its speed floor comes from its run's parameters.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Self

import numpy as np
import pandas as pd
from stable_baselines3 import DDPG

from roughnav import paths
from roughnav.agents.policy import Policy, SB3Policy
from roughnav.config import ParameterError
from roughnav.envs.mapless import ARENA_SIZE, MOVING_SPEED, V_MAX, MaplessNavEnv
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
from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle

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
    points, ``attrs["poses"]`` its poses (world time, x, y, z, yaw; an array a target) and
    ``attrs["final_obs"]`` the observation its last step returned.
    """
    env_u = env.unwrapped
    obs, _ = env.reset(seed=seed)
    policy.reset()
    dt = env_u.world.control_dt
    rows, traj, finals, poses = [], [], [], []
    for k in range(n_targets):
        if targets is not None:
            obs = env_u.set_goal(targets[k])
        goal = tuple(env_u.goal)
        start = env_u.robot.state()
        path, steps, outcome = 0.0, 0, "timeout"
        px, py = start.x, start.y
        points = [(px, py)]
        posed = [(env_u.world.time, start.x, start.y, start.z, start.yaw)]
        while steps < max_steps_per_target:
            obs, _, terminated, _, info = env.step(policy.act(obs))
            steps += 1
            s = env_u.robot.state()
            posed.append((env_u.world.time, s.x, s.y, s.z, s.yaw))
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
        poses.append(np.array(posed))
        finals.append(np.array(obs, dtype=np.float32))
        if outcome == "collision":
            obs, _ = env.reset()
            policy.reset()
        elif outcome == "timeout" and targets is None:
            obs = env_u.set_goal()
    table = pd.DataFrame(rows)
    table.attrs["trajectories"] = traj
    table.attrs["poses"] = poses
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
        table = drive(run / MODEL_FILE, env, episodes, seed, robot_min_speed=floor)
        per_seed[run.name] = target_metrics(table)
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


# -- the Fig. 6 probes -----------------------------------------------------------------------

PROBES = ("none", "static", "moving")
"""The three runs of a Fig. 6 probe: no obstacle, the cube standing still, the cube moving."""
PROBE_STEPS = 120
"""Steps of a probe run (12 s at 10 Hz): time enough to pass the cube and reach the goal."""
CUBE_SIZE = (0.4, 0.4, 0.4)
"""The probe's cube (m), as in the paper's Fig. 6."""
CUBE_TRAVEL = 1.2
"""How far the moving cube goes before it turns back (m; it goes back and forth)."""


@dataclass(frozen=True)
class ProbePose:
    """One Fig. 6 probe: the robot starts at ``start`` (x, y, yaw), facing ``goal``; the cube
    starts at ``cube``, on the line between them, and the moving one crosses that line at
    0.2 m/s towards the robot's left (``side`` = +1) or right (-1)."""

    start: tuple[float, float, float]
    goal: tuple[float, float]
    cube: tuple[float, float]
    side: int


def probe_poses(
    n: int = 8, seed: int = 0, before: float = 1.6, beyond: float = 1.4, margin: float = 0.4
) -> list[ProbePose]:
    """``n`` probes, the k-th approaching from a direction drawn in the k-th of ``n`` equal
    sectors (so that every side is approached) towards a cube drawn in the central 0.8 x 0.8 m
    (so that no two probes are the same drive turned by the square arena's symmetry): the
    robot ``before`` m short of the cube, the goal ``beyond`` m past it, both and the moving
    cube's far end at least ``margin`` m inside the walls. The moving cube goes to the
    robot's left in even probes and to its right in odd ones. Drawn from ``seed``, so the
    same every run.

    Raises:
        ValueError: no pose of some sector fits in 1000 draws (``before``, ``beyond`` or
            ``margin`` too large for the 4 x 4 m arena).
    """
    rng = np.random.default_rng(seed)
    limit = 0.5 * ARENA_SIZE - margin
    poses: list[ProbePose] = []
    for _ in range(1000 * n):
        if len(poses) == n:
            break
        k = len(poses)
        yaw = 2.0 * math.pi * (k + rng.random()) / n
        cube = (float(rng.uniform(-0.4, 0.4)), float(rng.uniform(-0.4, 0.4)))
        ux, uy = math.cos(yaw), math.sin(yaw)
        side = 1 - 2 * (k % 2)
        pose = ProbePose((cube[0] - before * ux, cube[1] - before * uy, yaw),
                         (cube[0] + beyond * ux, cube[1] + beyond * uy), cube, side)  # fmt: skip
        end = _cube_end(pose)
        if all(abs(c) <= limit for c in (*pose.start[:2], *pose.goal, *end)):
            poses.append(pose)
    if len(poses) < n:
        raise ValueError(f"before/beyond/margin: probe {len(poses)} does not fit in the arena")
    return poses


def _cube_end(pose: ProbePose) -> tuple[float, float]:
    """Where the moving cube turns back: :data:`CUBE_TRAVEL` across the robot's line."""
    yaw = pose.start[2]
    nx, ny = -math.sin(yaw) * pose.side, math.cos(yaw) * pose.side
    return (pose.cube[0] + CUBE_TRAVEL * nx, pose.cube[1] + CUBE_TRAVEL * ny)


def probe_layouts(pose: ProbePose) -> dict[str, Layout]:
    """The layouts of the runs of :data:`PROBES` for ``pose``: the same cube (a face towards
    the robot) at the same start, absent, standing, or moving across the robot's line."""
    cube = Obstacle.box(*pose.cube, CUBE_SIZE, yaw=pose.start[2])
    crossing = MovingObstacle(cube, waypoints=(pose.cube, _cube_end(pose)), speed=MOVING_SPEED,
                              mode="pingpong")  # fmt: skip
    return {
        "none": Layout(ARENA_SIZE, ARENA_SIZE),
        "static": Layout(ARENA_SIZE, ARENA_SIZE, obstacles=(cube,)),
        "moving": Layout(ARENA_SIZE, ARENA_SIZE, moving=(crossing,)),
    }


def drive_probe(policy: Policy, env: Any, pose: ProbePose, steps: int) -> list[dict[str, Any]]:
    """One probe run: ``policy`` drives from ``pose``'s start to its goal for up to ``steps``
    steps, stopping at the goal or a collision; one row per step: the action (normalised),
    the robot's own v and omega after its action mapping, its position and the outcome flags."""
    env_u = env.unwrapped
    env.reset(seed=0)
    env_u.robot.reset(*pose.start)
    obs = env_u.set_goal(pose.goal)
    policy.reset()
    rows = []
    for t in range(1, steps + 1):
        action = policy.act(obs)
        obs, _, terminated, _, info = env.step(action)
        s = env_u.robot.state()
        rows.append(
            {
                "step": t,
                "t_s": t * env_u.world.control_dt,
                "a_v": float(action[0]),
                "a_omega": float(action[1]),
                "v": s.v,
                "omega": s.omega,
                "x": s.x,
                "y": s.y,
                "collision": bool(info["collision"]),
                "reached": bool(info["is_success"]),
            }
        )
        if terminated or info["is_success"]:
            break
    return rows


def probe_agent(
    model_path: Path,
    poses: Sequence[ProbePose],
    arrive_distance: float = 0.5,
    steps: int = PROBE_STEPS,
) -> pd.DataFrame:
    """Every probe of ``poses`` driven by the saved agent at ``model_path`` (on the robot it
    was trained with); the rows of :func:`drive_probe` with ``pose`` and ``probe`` columns."""
    policy = policy_of(load_model(model_path))
    floor = trained_min_speed(model_path.parent)
    rows = []
    for k, pose in enumerate(poses):
        for name, layout in probe_layouts(pose).items():
            env = make_eval_env("a", arrive_distance, layout=layout, robot_min_speed=floor)
            try:
                rows += [
                    {"pose": k, "probe": name, **r} for r in drive_probe(policy, env, pose, steps)
                ]
            finally:
                env.close()
    return pd.DataFrame(rows)


def fig6_probes(
    config: DdpgMaplessConfig,
    specs: Sequence[RunSpec],
    poses: Sequence[ProbePose] | None = None,
    steps: int = PROBE_STEPS,
) -> pd.DataFrame:
    """The Fig. 6 probes of every curriculum agent in ``specs`` (evaluation only: the trained
    agents, deterministic actors, fixed starts): :func:`probe_agent`'s rows with a ``seed``
    column, one worker process per agent (:func:`roughnav.experiment.parallel_map`)."""
    poses = list(poses or probe_poses())
    runs = [s for s in specs if s.variant == "curriculum"]
    tasks = [(s.run_dir / MODEL_FILE, poses, config.eval_arrive_distance, steps) for s in runs]
    tables = parallel_map(_probe_task, tasks, desc="Fig. 6 probes")
    return pd.concat(
        [t.assign(seed=s.seed) for s, t in zip(runs, tables, strict=True)], ignore_index=True
    )


def _probe_task(task: tuple[Any, ...]) -> pd.DataFrame:
    return probe_agent(*task)


# -- the Fig. 6 probes' metrics: reactions to the same cube, static and moving -------------

REACTION_THRESHOLD = 0.1
"""How far (normalised action units) a command must depart from the obstacle-free run's to
count as a reaction (the rules of ``fig6_turns_earlier`` and ``fig6_slows_longer``)."""


def _common(run: pd.DataFrame, base: pd.DataFrame, column: str) -> pd.Series:
    """``run[column] - base[column]`` over the steps both runs have, indexed by step."""
    a, b = run.set_index("step")[column], base.set_index("step")[column]
    common = a.index.intersection(b.index)
    return a.loc[common] - b.loc[common]


def _dt(run: pd.DataFrame) -> float:
    """The control period (s), to the nanosecond: every probe time is a whole number of it."""
    return round(float(run["t_s"].iloc[0] / run["step"].iloc[0]), 9)


def _seconds(steps: float, dt: float) -> float:
    """``steps`` control periods in seconds, rounded to the nanosecond so that differences of
    equal step counts are exactly 0."""
    return round(float(steps) * dt, 9)


def reaction_time(
    run: pd.DataFrame,
    base: pd.DataFrame,
    column: str = "a_omega",
    threshold: float = REACTION_THRESHOLD,
) -> tuple[float, bool]:
    """The first time (s) ``run[column]`` departs from the obstacle-free ``base`` run's by more
    than ``threshold``, over the steps both runs have, and False; where it never does, the
    time one step after the last common step and True (censored: no reaction seen)."""
    diff = _common(run, base, column).abs()
    hits = diff.index[diff.to_numpy() > threshold]
    if len(hits):
        return _seconds(hits[0], _dt(run)), False
    return _seconds(len(diff) + 1, _dt(run)), True


def slow_time(
    run: pd.DataFrame, base: pd.DataFrame, threshold: float = REACTION_THRESHOLD
) -> float:
    """Seconds, over the steps both runs have, in which ``run``'s linear command lies more
    than ``threshold`` below the obstacle-free ``base`` run's."""
    return _seconds((_common(run, base, "a_v").to_numpy() < -threshold).sum(), _dt(run))


def probe_outcome(run: pd.DataFrame) -> str:
    """How a probe run ended: ``collision``, ``reached`` (the goal) or ``timeout``."""
    if run["collision"].any():
        return "collision"
    return "reached" if run["reached"].any() else "timeout"


def probe_reactions(traces: pd.DataFrame, threshold: float = REACTION_THRESHOLD) -> pd.DataFrame:
    """Per probe (seed, start pose) of :func:`fig6_probes`: the angular velocity's
    reaction time to the static and to the moving cube (:func:`reaction_time`, with its
    censored flag), ``omega_lead_s`` (static minus moving: positive when the moving cube is
    reacted to earlier), the time slowed down by each (:func:`slow_time`),
    ``slow_time_moving_minus_static_s``, each run's outcome and ``collision_moving`` (1 when
    the moving-cube run ends in a collision)."""
    rows = []
    for (seed, pose), g in traces.groupby(["seed", "pose"], sort=True):
        run = {name: g[g["probe"] == name] for name in PROBES}
        base = run["none"]
        (rs, cs), (rm, cm) = (reaction_time(run[n], base, "a_omega", threshold)
                              for n in ("static", "moving"))  # fmt: skip
        ss, sm = (slow_time(run[n], base, threshold) for n in ("static", "moving"))
        out = {n: probe_outcome(run[n]) for n in PROBES}
        rows.append(
            {
                "seed": int(seed),
                "pose": int(pose),
                "reaction_static_s": rs,
                "static_censored": cs,
                "reaction_moving_s": rm,
                "moving_censored": cm,
                "omega_lead_s": round(rs - rm, 9),
                "slow_static_s": ss,
                "slow_moving_s": sm,
                "slow_time_moving_minus_static_s": round(sm - ss, 9),
                "outcome_none": out["none"],
                "outcome_static": out["static"],
                "outcome_moving": out["moving"],
                "collision_moving": float(out["moving"] == "collision"),
            }
        )
    return pd.DataFrame(rows)


def target_outcomes(driven: Driven, variant: str = "curriculum") -> pd.DataFrame:
    """One row per evaluation target of ``variant``'s agents (the tables of
    :func:`drive_runs`): seed, world, target, 0/1 ``reached``, ``collision`` and
    ``timeout``, and ``time_s`` (reached targets only, else NaN)."""
    rows = []
    for (v, seed, world), table in driven.items():
        if v != variant:
            continue
        for r in table.to_dict("records"):
            rows.append(
                {
                    "seed": seed,
                    "world": world,
                    "target": r["target"],
                    **{o: float(r["outcome"] == o) for o in ("reached", "collision", "timeout")},
                    "time_s": r["time_s"] if r["outcome"] == "reached" else float("nan"),
                }
            )
    return pd.DataFrame(rows)
