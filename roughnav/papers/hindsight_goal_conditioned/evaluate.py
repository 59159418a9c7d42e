"""The test stage and the evaluation front of hindsight_goal_conditioned.

* :func:`drive` -- a Table I drive: a policy on a fresh terrain for ``steps`` steps (where
  an episode ends -- a collision, a stall, the edge -- a new terrain follows); the share of its
  steps in each measured class.
* :func:`waypoint_run` -- a Fig. 6 run: 8 successive waypoints drawn at the paper's distances
  (scaled) from the start, the same for every controller; a waypoint not reached in its step
  budget is skipped, a collision or a stall ends the run.
* :func:`test_stage` -- a seed's test run (the last stage of :mod:`.train`): Table I drives of
  the stage-1 planner and of random steering, and waypoint runs of the three controllers.
* :func:`evaluate_cli` -- ``roughnav evaluate hindsight_goal_conditioned``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch

from roughnav import paths
from roughnav.config import ParameterError
from roughnav.envs.offroad import OffRoadNavEnv
from roughnav.evaluation import saved_runs
from roughnav.experiment import Progress, RunSpec, load_params
from roughnav.models.terrain import TerrainModel
from roughnav.papers.hindsight_goal_conditioned.config import (
    CLASSES,
    CONTROLLERS,
    PAPER_ID,
    TEST_SEED,
    WAYPOINT_SEED,
    TestParams,
)
from roughnav.papers.hindsight_goal_conditioned.data import make_env
from roughnav.papers.hindsight_goal_conditioned.policies import GoalOnly, RandomSteering, planner
from roughnav.papers.hindsight_goal_conditioned.train import (
    DRIVES,
    MODEL,
    PATHS,
    WAYPOINT_RUNS,
)
from roughnav.sim.robots import CarLike

STEP_M = 1.0 / 3.0
"""About how far the buggy drives in a step at its cruising 1 m/s (m)."""
WAYPOINT_BUDGET = 3.0
"""A waypoint is skipped after this many times the steps its straight-line distance needs."""


def ending(info: dict[str, Any]) -> str:
    """What ended an episode, from its last step's ``info``: "collision" (the bump sensor),
    "stall" (the env's stall rule), "edge" (it left the terrain) or "flip"."""
    if info["collision"]:
        return "collision"
    if info["stuck"]:
        return "stall"
    return "edge" if info["off_terrain"] else "flip"


def drive(env: OffRoadNavEnv, policy: Any, seed: int, steps: int) -> dict[str, Any]:
    """One Table I drive of ``steps`` steps from a reset with ``seed``: where an episode ends
    (a collision, the terrain's edge) the env resets (a new terrain, from the same stream) and
    the drive goes on. Returns its row (shares of measured and true classes, collisions per
    step, planning time per step, episodes) and its first episode's path with each step's
    measured class."""
    policy.reset()
    obs, _ = env.reset(seed=seed)
    class_map = env.terrain.class_map
    labels, true, xy, plan, ends = [], [], [], [], []
    for _ in range(steps):
        action = policy.act(obs)
        plan.append(getattr(policy, "last_plan_s", 0.0))
        obs, _, terminated, _, info = env.step(action)
        labels.append(info["label"])
        true.append(info["true_class"])
        if not ends:
            xy.append((info["x"], info["y"]))
        if terminated:
            ends.append(ending(info))
            policy.reset()
            obs, _ = env.reset()
    lab, tru = np.bincount(labels, minlength=4), np.bincount(true, minlength=4)
    row: dict[str, Any] = {"steps": len(labels), "plan_ms": 1e3 * float(np.mean(plan))}
    row.update({c: lab[i] / len(labels) for i, c in enumerate(CLASSES)})
    row.update({f"true_{c}": tru[i] / len(labels) for i, c in enumerate(CLASSES[:3])})
    row.update(
        {
            "episodes": len(ends) + 1,
            "edge_ends": ends.count("edge"),
            "stalls": ends.count("stall"),
            "flips": ends.count("flip"),
        }
    )
    first = labels[: len(xy)]
    path = np.array(xy, dtype=np.float32)
    return {"row": row, "path": path, "labels": np.array(first), "class_map": class_map}


def calibration_drive(
    steps: int, seed: int, image_width: int, image_height: int, physics_hz: float
) -> pd.DataFrame:
    """Random steering for ``steps`` steps on terrains of ``seed`` (episode e: ``seed + e``),
    one row per step: the generator's class under the vehicle, the window's RMS acceleration,
    the measured label and whether the bump sensor fired (section 1's evidence)."""
    env = make_env(image_width, image_height, physics_hz)
    policy = RandomSteering(seed)
    rows, episode = [], 0
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        obs, _, terminated, _, info = env.step(policy.act(obs))
        rows.append(
            {
                "true_class": info["true_class"],
                "rms": info["rms"],
                "label": info["label"],
                "bumped": info["collision"],
                "episode": episode,
            }
        )
        if terminated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    env.close()
    return pd.DataFrame(rows)


def waypoint_chain(env: OffRoadNavEnv, seed: int, n: int) -> np.ndarray:
    """``n`` successive waypoints from the start of the env's current episode, each drawn
    from the one before by the env's waypoint rule, with a generator of ``seed``."""
    rng = np.random.default_rng(seed)
    state = env.robot.state()
    x, y, out = state.x, state.y, []
    for _ in range(n):
        x, y = env._sample_goal(rng, x, y)
        out.append((x, y))
    return np.array(out)


def waypoint_run(env: OffRoadNavEnv, policy: Any, seed: int, n: int) -> dict[str, Any]:
    """One Fig. 6 run on the terrain of ``seed``; returns its row, its path, its poses
    (x, y, z, yaw) and measured classes step by step, and the waypoints."""
    policy.reset()
    obs, _ = env.reset(seed=seed)
    chain = waypoint_chain(env, seed, n)
    labels, xy, poses = [], [], []
    reached, target, steps_on, terminated = 0, 0, 0, False
    start = env.robot.state()
    budget = _budget((start.x, start.y), chain[0])
    env.goal = chain[0]
    obs["goal"] = env.goal_vector(start)
    while target < n and not terminated:
        obs, _, terminated, _, info = env.step(policy.act(obs))
        labels.append(info["label"])
        xy.append((info["x"], info["y"]))
        s = env.robot.state()
        poses.append((s.x, s.y, s.z, s.yaw))
        steps_on += 1
        done = info["is_success"] or steps_on >= budget
        if info["is_success"]:
            reached += 1
        if done:
            target += 1
            steps_on = 0
            if target < n:
                budget = _budget(xy[-1], chain[target])
                env.goal = chain[target]
                obs["goal"] = env.goal_vector(env.robot.state())
    lab = np.bincount(labels, minlength=4) / max(len(labels), 1)
    row: dict[str, Any] = {"reached": reached, "waypoints": n, "steps": len(labels)}
    row.update({c: float(lab[i]) for i, c in enumerate(CLASSES)})
    row["ended_by"] = ending(info) if terminated else "done"
    return {
        "row": row,
        "path": np.array(xy, dtype=np.float32),
        "poses": np.array(poses),
        "labels": np.array(labels),
        "waypoints": chain,
    }


def _budget(a: Any, b: Any) -> int:
    return max(10, math.ceil(WAYPOINT_BUDGET * math.dist(a, b) / STEP_M))


def controllers(
    p: TestParams, hindsight: Path, final_goal: Path, seed: int, max_steer: float
) -> dict[str, Any]:
    """The waypoint controllers of a seed, by :data:`CONTROLLERS` name (``max_steer``: the
    vehicle's full lock, for the goal-only controller)."""
    return {
        "hindsight": planner(TerrainModel.load(hindsight), p.k, p.goal_weight, seed),
        "final_goal": planner(TerrainModel.load(final_goal), p.k, p.goal_weight, seed),
        "goal_only": GoalOnly(max_steer),
    }


def test_stage(spec: RunSpec, out: Path, progress: Progress) -> dict[str, Any]:
    """A seed's Table I drives (stage-1 planner and random steering on the same fresh
    terrains) and its waypoint runs (each controller on the same terrains and waypoints)."""
    torch.set_num_threads(1)  # planning time is reported per step on one thread
    p: TestParams = spec.params  # type: ignore[assignment]
    terrain_run, hindsight_run, final_run = spec.needs
    env = make_env(p.image_width, p.image_height, p.physics_hz)
    policies = {
        "on_policy": planner(TerrainModel.load(terrain_run.artifact(MODEL)), p.k, 0.0, spec.seed),
        "random": RandomSteering(spec.seed),
    }
    rows, kept = [], {}
    for name, policy in policies.items():
        for k in range(p.test_drives):
            got = drive(env, policy, TEST_SEED + k, p.test_steps)
            rows.append({"seed": spec.seed, "policy": name, "drive": k, **got["row"]})
            progress(got["row"]["steps"])
            if k == 0:
                kept[f"{name}_path"], kept[f"{name}_labels"] = got["path"], got["labels"]
                kept["drive_class_map"] = got["class_map"]
    pd.DataFrame(rows).to_csv(out / DRIVES, index=False)
    runs = []
    assert isinstance(env.robot, CarLike)  # the drives above reset it
    ctrl = controllers(
        p,
        hindsight_run.artifact(MODEL),
        final_run.artifact(MODEL),
        spec.seed,
        env.robot.max_steer,
    )
    for name in CONTROLLERS:
        for r in range(p.waypoint_runs):
            got = waypoint_run(env, ctrl[name], WAYPOINT_SEED + r, p.waypoints)
            runs.append({"seed": spec.seed, "controller": name, "run": r, **got["row"]})
            progress(got["row"]["steps"])
            if r == 0:
                kept[f"{name}_waypoint_path"] = got["path"]
                kept["waypoints"] = got["waypoints"]
                kept["waypoint_class_map"] = env.terrain.class_map
    env.close()
    pd.DataFrame(runs).to_csv(out / WAYPOINT_RUNS, index=False)
    with open(out / PATHS, "wb") as fh:
        np.savez_compressed(fh, **kept)
    return {"drives": len(rows), "waypoint_runs": len(runs)}


def evaluate_cli(
    profile: str,
    env: str | None = None,
    episodes: int = 10,
    seed: int = 0,
    agent: str | None = None,
    waypoints: int = 8,
) -> dict[str, Any]:
    """``roughnav evaluate hindsight_goal_conditioned``: every saved seed's stage-1 planner
    on ``episodes`` drives of a freshly generated terrain (seeds ``seed`` ...) for terrain
    shares, and its goal-conditioned planner (``--agent hindsight``, or ``final_goal``) on
    as many runs of ``waypoints`` waypoints."""
    torch.set_num_threads(1)
    agent = agent or "hindsight"
    if waypoints < 1:
        raise ParameterError("waypoints", f"must be a positive number, got {waypoints}")
    runs = saved_runs(
        PAPER_ID,
        profile,
        agent,
        CONTROLLERS[:2],
        env or "offroad",
        ("offroad",),
        paths.RESULTS_DIR,
        model_file=MODEL,
    )
    root = runs[0].parent.parent
    per_seed = {}
    for run in runs:
        try:
            p = load_params(root / "test" / run.name, TestParams)
        except FileNotFoundError as err:
            raise ParameterError("profile", str(err)) from err
        assert isinstance(p, TestParams)
        s = int(run.name.removeprefix("seed"))
        envir = make_env(p.image_width, p.image_height, p.physics_hz)
        mpc = planner(TerrainModel.load(root / "terrain" / run.name / MODEL), p.k, 0.0, s)
        goal = planner(TerrainModel.load(run / MODEL), p.k, p.goal_weight, s)
        drives = pd.DataFrame(
            [drive(envir, mpc, seed + e, p.test_steps)["row"] for e in range(episodes)]
        )
        wp = pd.DataFrame(
            [waypoint_run(envir, goal, seed + e, waypoints)["row"] for e in range(episodes)]
        )
        envir.close()
        per_seed[run.name] = {
            **{f"{c}_share": float(drives[c].mean()) for c in CLASSES},
            "waypoints_reached": float(wp["reached"].mean()),
            "waypoints": waypoints,
            "plan_ms": float(drives["plan_ms"].mean()),
        }
    return {
        "paper": PAPER_ID,
        "profile": profile,
        "env": "offroad",
        "agent": agent,
        "episodes_per_seed": episodes,
        "seed": seed,
        "per_seed": per_seed,
    }
