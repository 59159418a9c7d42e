"""Yuan, "Mapless Navigation Using Deep-RL Algorithms": config, training and evaluation.

The notebook ``notebooks/ddpg_mapless.py`` is a narrative over these calls. Sources cited in
the fields: "Sec." / "Fig." are the paper (papers/ddpg_mapless.yaml); "code" is the authors'
public repository (lyuheng/650project: src/ddpg_stage_1.py, src/environment.py); "Tai" is
Tai, Paolo and Liu, IROS 2017, whose network the paper says it reuses.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from roughnav.config import PaperConfig, ParameterError, device_param, param

if TYPE_CHECKING:
    from collections.abc import Callable
    from pathlib import Path

    import numpy as np
    import pandas as pd

PAPER_ID = "ddpg_mapless"
VARIANTS = ("curriculum", "scratch")
"""``curriculum``: stage (a) then (b), as the paper; ``scratch``: (b) only, same total steps."""
EVAL_WORLDS = ("b", "unseen1", "unseen2")


@dataclass(frozen=True)
class DdpgMaplessConfig(PaperConfig):
    """DDPG mapless navigation with a two-stage curriculum (Yuan; Tai et al. 2017)."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds",
        "unstated in the paper (no seed or trial count); five as rliable recommends",
        budget=True,
    )
    steps_stage_a: int = param(
        100_000,
        "training steps in stage (a), the arena without obstacles",
        "unstated; our choice (code saves checkpoints every 10k steps up to 280k)",
        budget=True,
    )
    steps_stage_b: int = param(
        100_000,
        "fine-tuning steps in stage (b), four cubes at the corners",
        "unstated; our choice, same as stage (a)",
        budget=True,
    )
    net_arch: tuple[int, ...] = param(
        (512, 512, 512),
        "hidden layers of the actor and of the critic",
        "Tai et al. Fig. 2 (three 512-unit layers); code used 400-300 with batch norm; "
        "quick shrinks it (a budget here, stated as a deviation)",
        budget=True,
    )
    learning_rate: float = param(
        1e-4,
        "Adam learning rate, actor and critic",
        "code; quick raises it to 1e-3 (SB3's default) to learn in a 5x shorter run, a stated "
        "deviation",
        budget=True,
    )
    gamma: float = param(0.99, "discount factor", "code")
    tau: float = param(
        0.001,
        "soft target-update rate",
        "code; quick uses 0.005 (SB3's default) with the shorter run, a stated deviation",
        budget=True,
    )
    batch_size: int = param(
        64,
        "minibatch size",
        "code; quick samples 256 every 4th env step (train_freq), the same transitions per env "
        "step as the code's 64 every step, a stated deviation",
        budget=True,
    )
    train_freq: int = param(
        1,
        "env steps per gradient step",
        "code: one update per env step; quick updates every 4th step on 4x the batch, a stated "
        "deviation (the learner, not the simulator, sets the pace on this CPU)",
        budget=True,
    )
    buffer_size: int = param(100_000, "replay buffer capacity", "code")
    learning_starts: int = param(
        1000, "random-policy steps before learning", "unstated; our choice (SB3 default 100)"
    )
    noise_sigma_start: float = param(
        1.0,
        "exploration noise std at the start (normalised action units)",
        "code: var = 1; quick starts at 0.5, a stated deviation",
        budget=True,
    )
    noise_sigma_end: float = param(
        0.1,
        "exploration noise std at the end of training",
        "code: x0.9999 every 5 steps after 50k steps, 0.135 at 150k",
    )
    noise_hold_fraction: float = param(
        1 / 3, "share of training before the noise starts to decay", "code: 50k of 150k steps"
    )
    arrive_distance: float = param(
        0.2, "c_d, the target radius while training (m)", "code: training threshold"
    )
    eval_arrive_distance: float = param(
        0.5,
        "the target radius when evaluating (m)",
        "code: environment.py sets threshold_arrive = 0.5 when not training",
    )
    test_min_speed: float = param(
        0.05,
        "floor on the linear command in the extra 'authors' test mode' evaluation (m/s)",
        "code: ddpg_stage_1.py testing mode raises a[0] below 0.1 to 0.1; the env halves it",
    )
    speed_floor: str = param(
        "test",
        "where test_min_speed applies: 'test', only in the extra authors'-test-mode evaluation; "
        "'always', the robot's speed range in training and in every evaluation",
        "code: the floor is in the testing branch only; quick uses it always, a stated deviation "
        "(section 7 and the deviations sweep measure what it changes)",
        budget=True,
        choices=("test", "always"),
    )
    stage_b_world: str = param(
        "b",
        "stage (b)'s world: 'b', four cubes at the corners; 'b_random', five obstacles of the "
        "unseen worlds' shapes at random positions, redrawn every episode",
        "Fig. 2(b); quick trains in b_random, a stated deviation (corner cubes never teach an "
        "obstacle in the middle of the arena)",
        budget=True,
        choices=("b", "b_random"),
    )
    eval_targets: int = param(
        100, "targets per seed and evaluation world", "issue: at least 100 per seed", budget=True
    )
    fig5_targets: int = param(
        6, "numbered targets in the Fig. 5 sequence", "Fig. 5 shows six", budget=True
    )
    rrt_time_limit: float = param(
        1.0, "RRT* planning time per target (s)", "unstated; our choice", budget=True
    )
    device: str = device_param()

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "learning_rate": 1e-3,
            "tau": 0.005,
            "noise_sigma_start": 0.5,
            "steps_stage_a": 600,
            "steps_stage_b": 600,
            "net_arch": (32, 32),
            "eval_targets": 5,
            "fig5_targets": 2,
            "rrt_time_limit": 0.2,
            "batch_size": 32,
            "train_freq": 2,
            "speed_floor": "always",
            "stage_b_world": "b_random",
        },
        "quick": {
            "seeds": (0, 1),
            "steps_stage_a": 20_000,
            "steps_stage_b": 140_000,
            "net_arch": (64, 64),
            "learning_rate": 1e-3,
            "tau": 0.005,
            "noise_sigma_start": 0.5,
            "batch_size": 256,
            "train_freq": 4,
            "speed_floor": "always",
            "stage_b_world": "b_random",
        },
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "success_unseen1"

    def validate(self) -> None:
        super().validate()
        if not 0.0 <= self.noise_hold_fraction < 1.0:
            raise ParameterError("noise_hold_fraction", "must be in [0, 1)")
        if not 0.0 < self.noise_sigma_end <= self.noise_sigma_start:
            raise ParameterError("noise_sigma_end", "must be in (0, noise_sigma_start]")
        if not 0.0 < self.gamma < 1.0:
            raise ParameterError("gamma", "must be in (0, 1)")
        if not 0.0 <= self.test_min_speed < 0.5:
            raise ParameterError("test_min_speed", "must be in [0, 0.5) m/s (the speed limit)")

    @property
    def robot_min_speed(self) -> float:
        """The robot's smallest forward speed in training and evaluation (m/s)."""
        return self.test_min_speed if self.speed_floor == "always" else 0.0


# -- training -----------------------------------------------------------------------------------


def run_specs(config: DdpgMaplessConfig, root: Path) -> list[Any]:
    """One training run per (variant, seed): the curriculum and the from-scratch ablation."""
    from roughnav.experiment import RunSpec

    total = config.steps_stage_a + config.steps_stage_b
    common = {
        "net_arch": list(config.net_arch),
        "learning_rate": config.learning_rate,
        "gamma": config.gamma,
        "tau": config.tau,
        "batch_size": config.batch_size,
        "train_freq": config.train_freq,
        "min_speed": config.robot_min_speed,
        "buffer_size": config.buffer_size,
        "learning_starts": config.learning_starts,
        "noise_sigma_start": config.noise_sigma_start,
        "noise_sigma_end": config.noise_sigma_end,
        "noise_hold_fraction": config.noise_hold_fraction,
        "arrive_distance": config.arrive_distance,
        "total_steps": total,
        "device": config.device,
    }
    b = config.stage_b_world
    stages = {
        "curriculum": [["a", config.steps_stage_a], [b, config.steps_stage_b]],
        "scratch": [[b, total]],
    }
    return [
        RunSpec(variant, seed, {**common, "stages": stages[variant]}, root, f"{__name__}:train")
        for variant in VARIANTS
        for seed in config.seeds
    ]


def train(spec: Any, out_dir: Path, progress: Callable[[int], None]) -> dict[str, Any]:
    """Train DDPG through ``spec.params["stages"]``; save the model and the episode log."""
    import gymnasium as gym
    import numpy as np
    import pandas as pd
    from stable_baselines3.common.callbacks import BaseCallback

    import roughnav  # noqa: F401  (registers the envs)
    from roughnav.agents.ddpg import LeanDDPG
    from roughnav.agents.noise import DecayingGaussianNoise
    from roughnav.devices import resolve_device

    p = spec.params
    total = int(p["total_steps"])
    noise = DecayingGaussianNoise(
        2,
        p["noise_sigma_start"],
        p["noise_sigma_end"],
        hold_steps=int(p["noise_hold_fraction"] * total),
        end_steps=total,
        seed=spec.seed,
    )
    rows: list[dict[str, Any]] = []

    class EpisodeLog(BaseCallback):
        def __init__(self, stage: str) -> None:
            super().__init__()
            self.stage, self.ret, self.reported = stage, 0.0, 0

        def _on_step(self) -> bool:
            info, done = self.locals["infos"][0], self.locals["dones"][0]
            self.ret += float(self.locals["rewards"][0])
            if done:
                rows.append(
                    {
                        "timestep": self.num_timesteps,
                        "stage": self.stage,
                        "return": self.ret,
                        "length": info["episode"]["l"] if "episode" in info else 0,
                        "goals": info["goals_reached"],
                        "collision": bool(info["collision"]),
                    }
                )
                self.ret = 0.0
            if self.num_timesteps - self.reported >= 250:
                progress(self.num_timesteps - self.reported)
                self.reported = self.num_timesteps
            return True

    model = None
    for stage, (world, steps) in enumerate(p["stages"]):
        env = gym.make("roughnav/MaplessNav-v0", world=world, arrive_distance=p["arrive_distance"],
                       min_speed=p["min_speed"])  # fmt: skip
        if model is None:
            model = LeanDDPG(  # SB3's DDPG, number for number; only faster
                "MlpPolicy",
                env,
                learning_rate=p["learning_rate"],
                buffer_size=p["buffer_size"],
                learning_starts=p["learning_starts"],
                batch_size=p["batch_size"],
                train_freq=p["train_freq"],
                tau=p["tau"],
                gamma=p["gamma"],
                action_noise=noise,
                policy_kwargs={
                    "net_arch": {"pi": p["net_arch"], "qf": p["net_arch"]},
                    "optimizer_kwargs": {"fused": True},  # one kernel per update (faster on CPU)
                },
                seed=spec.seed,
                device=resolve_device(p["device"]),
            )
        else:
            model.set_env(env)  # discards the last observation: the new env is reset first
            model.env.seed(spec.seed + 1000 * stage)  # ... with a seed, so runs repeat exactly
        log = EpisodeLog(world)
        log.reported = model.num_timesteps
        model.learn(int(steps), callback=log, reset_num_timesteps=False)
        progress(model.num_timesteps - log.reported)
        env.close()
    assert model is not None
    model.save(out_dir / "model.zip")
    episodes = pd.DataFrame(rows, columns=["timestep", "stage", "return", "length", "goals",
                                           "collision"])  # fmt: skip
    episodes.to_csv(out_dir / "episodes.csv", index=False)
    last = episodes.tail(20)
    return {
        "episodes": len(episodes),
        "device": str(model.device),
        "final_goals_per_episode": float(np.mean(last["goals"])) if len(last) else 0.0,
    }


def training_curves(episodes: pd.DataFrame, window: int = 2000) -> pd.DataFrame:
    """Per (variant, seed, step bin): mean episode return and target success rate.

    Success rate is targets reached over targets attempted: an episode attempts its reached
    targets plus the one it was heading for when it ended (collision or time-out).
    """
    import numpy as np

    df = episodes.copy()
    df["bin"] = (np.ceil(df["timestep"] / window) * window).astype(int)
    grouped = df.groupby(["variant", "seed", "bin"])
    out = grouped.agg(ret=("return", "mean"), goals=("goals", "sum"), n=("goals", "size"))
    out["success_rate"] = out["goals"] / (out["goals"] + out["n"])
    return out.reset_index().rename(columns={"bin": "timestep", "ret": "return"})


# -- evaluation ---------------------------------------------------------------------------------


def load_model(path: Path) -> Any:
    from stable_baselines3 import DDPG

    return DDPG.load(path, device="cpu")


def make_eval_env(
    world: str, arrive_distance: float, layout: Any = None, robot_min_speed: float = 0.0
) -> Any:
    """The evaluation env: no time limit (targets time out one by one instead);
    ``robot_min_speed`` is the robot's speed floor (the agent's training one)."""
    from roughnav.envs.mapless import MaplessNavEnv

    return MaplessNavEnv(
        world=world, arrive_distance=arrive_distance, layout=layout, min_speed=robot_min_speed
    )


def drive_targets(
    policy: Callable[[np.ndarray], np.ndarray],
    env: Any,
    n_targets: int,
    seed: int,
    max_steps_per_target: int,
    targets: list[tuple[float, float]] | None = None,
) -> pd.DataFrame:
    """Drive ``policy`` to ``n_targets`` targets in turn; one row per target.

    Each target ends as ``reached`` (time and driven path length recorded), ``collision``
    (the robot restarts from a fresh free pose) or ``timeout`` (no arrival within
    ``max_steps_per_target`` steps; the next target is drawn from where the robot is).
    With ``targets`` the targets are those points in order, else drawn by the env's seeded
    generator. ``attrs["trajectories"]`` holds each target's driven points and
    ``attrs["final_obs"]`` the observation its last step returned.
    """
    import math

    import numpy as np
    import pandas as pd

    env_u = env.unwrapped
    obs, _ = env.reset(seed=seed)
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
            obs, _, terminated, _, info = env.step(policy(obs))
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
        elif outcome == "timeout" and targets is None:
            obs = env_u.set_goal()
    table = pd.DataFrame(rows)
    table.attrs["trajectories"] = traj
    table.attrs["final_obs"] = finals
    return table


def policy_of(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic actor of an SB3 model as a plain function."""
    from roughnav.evaluation import deterministic_policy

    return deterministic_policy(model)


def floored_policy(
    policy: Callable[[np.ndarray], np.ndarray], min_speed: float, robot_min_speed: float = 0.0
) -> Callable[[np.ndarray], np.ndarray]:
    """``policy`` with its linear command raised to at least ``min_speed`` (m/s) on a robot
    whose action maps onto v in [``robot_min_speed``, 0.5] m/s.

    The authors' testing mode (ddpg_stage_1.py) does this with 0.05 m/s so that the robot
    never stands still; the angular command is left as it is.
    """
    import numpy as np

    from roughnav.envs.mapless import V_MAX

    lo = robot_min_speed  # v = lo + (V_MAX - lo) (a0 + 1) / 2
    a_min = 2.0 * (min_speed - lo) / (V_MAX - lo) - 1.0

    def act(obs: np.ndarray) -> np.ndarray:
        action = np.array(policy(obs), dtype=np.float32, copy=True)
        action[0] = max(float(action[0]), a_min)
        return action

    return act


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
    model: str | Path | Any,
    world: str,
    n_targets: int,
    seed: int,
    arrive_distance: float = 0.5,
    max_steps_per_target: int = 250,
    min_speed: float = 0.0,
    robot_min_speed: float = 0.0,
) -> pd.DataFrame:
    """The :func:`drive_targets` table of an agent (a saved agent's path, or the model loaded)
    on ``world`` over ``n_targets`` fresh targets (``seed``); ``min_speed`` > 0 drives it in
    the authors' test mode (:func:`floored_policy`); ``robot_min_speed`` is the robot's own
    speed floor (give the one the agent was trained with)."""
    import os

    env = make_eval_env(world, arrive_distance, robot_min_speed=robot_min_speed)
    try:
        saved = isinstance(model, str | os.PathLike)
        policy = policy_of(load_model(model) if saved else model)
        if min_speed > robot_min_speed:
            policy = floored_policy(policy, min_speed, robot_min_speed)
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
    max_steps_per_target: int = 250,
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
    from roughnav.evaluation import trained_params
    from roughnav.paths import RESULTS_DIR

    variant = agent or "curriculum"
    if variant not in VARIANTS:
        raise ParameterError("agent", f"unknown {variant!r}; allowed: {', '.join(VARIANTS)}")
    worlds = ("a", *EVAL_WORLDS, "moving")
    if env not in worlds:
        raise ParameterError("env", f"unknown {env!r}; allowed: {', '.join(worlds)}")
    folder = RESULTS_DIR / PAPER_ID / profile / "agents" / variant
    models = sorted(folder.glob("seed*/model.zip"))
    if not models:
        raise ParameterError("profile", f"no saved agents in {folder}; run the notebook first")
    per_seed = {
        m.parent.name: evaluate(m, env, episodes, seed,
                                robot_min_speed=trained_params(m).get("min_speed", 0.0))
        for m in models
    }  # fmt: skip
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "targets_per_seed": episodes, "seed": seed, "per_seed": per_seed}  # fmt: skip


Driven = dict[tuple[str, int, str], "pd.DataFrame"]
"""Driven tables of :func:`drive_runs`, keyed by (variant, seed, world)."""


def drive_runs(
    config: DdpgMaplessConfig,
    specs: list[Any],
    worlds: tuple[str, ...] = EVAL_WORLDS,
    min_speed: float = 0.0,
) -> Driven:
    """Per (variant, seed, world): the :func:`drive` table over ``config.eval_targets``
    targets. Evaluation seeds are disjoint from training seeds (10_000 + training seed), so
    every start and target is fresh. Each agent drives the robot it was trained with (its
    spec's speed floor); ``min_speed`` as in :func:`evaluate`. The tables are driven in
    worker processes (:func:`roughnav.experiment.parallel_map`), each one as it would be here.
    """
    from roughnav.experiment import parallel_map

    keys, tasks = [], []
    for spec in specs:
        for world in worlds:
            keys.append((spec.variant, spec.seed, world))
            tasks.append((spec.run_dir / "model.zip", world, config.eval_targets,
                          10_000 + spec.seed, config.eval_arrive_distance, min_speed,
                          spec.params.get("min_speed", 0.0)))  # fmt: skip
    return dict(zip(keys, parallel_map(_drive_task, tasks, desc="evaluating"), strict=True))


def _drive_task(task: tuple[Any, ...]) -> pd.DataFrame:
    path, world, n, seed, arrive, min_speed, robot_min_speed = task
    return drive(path, world, n, seed, arrive, 250, min_speed, robot_min_speed)


def evaluate_runs(
    config: DdpgMaplessConfig,
    specs: list[Any],
    worlds: tuple[str, ...] = EVAL_WORLDS,
    min_speed: float = 0.0,
    driven: Driven | None = None,
) -> pd.DataFrame:
    """Per (variant, seed, world): the target metrics over ``config.eval_targets`` targets,
    from ``driven`` (tables of :func:`drive_runs` with the same arguments) or driven now."""
    import pandas as pd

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


METRICS = ("success", "collision", "timeout", "time_s", "path_m")


def aggregate(per_seed: pd.DataFrame, by: tuple[str, ...] = ("variant", "world")) -> pd.DataFrame:
    """IQM over seeds with a 95 % stratified-bootstrap CI for every metric."""
    from roughnav.evaluation import aggregate_seeds

    return aggregate_seeds(per_seed, METRICS, by, count=("targets_per_seed", "targets"))


def stall_analysis(
    config: DdpgMaplessConfig,
    specs: list[Any],
    world: str = "unseen1",
    window: int = 100,
    still: float = 0.25,
    driven: Driven | None = None,
) -> pd.DataFrame:
    """Why targets time out: per agent, its time-outs on ``world`` (the evaluation's targets and
    seed; the tables come from ``driven``, :func:`drive_runs`, where given), how many end with
    the robot staying put (every position of its last ``window`` steps within ``still`` m of
    where it ends: standing, turning on the spot, or circling as tightly as a robot with a
    speed floor can), and the critic's verdict at each time-out's last state: the median of
    Q(s, the actor's command) minus Q(s, the same turn at full speed). A positive gap means the
    critic itself rates staying there above driving on.
    """
    import numpy as np
    import pandas as pd
    import torch as th

    rows = []
    for spec in specs:
        model = load_model(spec.run_dir / "model.zip")
        key = (spec.variant, spec.seed, world)
        if driven is not None:
            if key not in driven:
                raise KeyError(f"no driven table for {key}; drive_runs(config, specs) makes them")
            table = driven[key]
            if table.attrs.get("min_speed", 0.0) != 0.0:
                raise ValueError(f"the table of {key} was driven with a speed floor")
        else:
            table = drive(model, world, config.eval_targets, 10_000 + spec.seed,
                          config.eval_arrive_distance,
                          robot_min_speed=spec.params.get("min_speed", 0.0))  # fmt: skip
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
    import numpy as np

    from roughnav.agents.planners import PurePursuit, plan_and_follow_sequence
    from roughnav.envs.mapless import COLLISION_RANGE, OMEGA_MAX, V_MAX
    from roughnav.evaluation import trained_params

    floor = trained_params(model_path).get("min_speed", 0.0)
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
    import math

    import pandas as pd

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


def probe_layouts() -> dict[str, Any]:
    """Fig. 6 probes: nothing, a static cube, and a cube crossing at 0.2 m/s, each ahead of a
    robot driving from (-1.5, 0) to (1.5, 0)."""
    from roughnav.envs.mapless import ARENA_SIZE, MOVING_SPEED
    from roughnav.sim.arenas import Layout, MovingObstacle, Obstacle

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
    import math

    import pandas as pd

    from roughnav.evaluation import trained_params

    policy = policy_of(load_model(model_path))
    floor = trained_params(model_path).get("min_speed", 0.0)
    rows = []
    for name, layout in probe_layouts().items():
        env = make_eval_env("a", config.eval_arrive_distance, layout=layout,
                            robot_min_speed=floor)  # fmt: skip
        env.reset(seed=0)
        env.robot.reset(-1.5, 0.0, 0.0)
        obs = env.set_goal((1.5, 0.0))
        for t in range(steps):
            action = policy(obs)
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
    import numpy as np

    base = probe[probe["probe"] == "none"].set_index("t_s")[["a_v", "a_omega"]]
    out = {}
    for name in ("static", "moving"):
        run = probe[probe["probe"] == name].set_index("t_s")[["a_v", "a_omega"]]
        common = run.index.intersection(base.index)
        diff = (run.loc[common] - base.loc[common]).abs().max(axis=1)
        hits = diff[diff > threshold]
        out[name] = float(hits.index[0]) if len(hits) else float(np.inf)
    return out


def episode_frames(model_path: Path, world: str, seed: int, steps: int) -> list[np.ndarray]:
    """Top-down frames of one episode of the agent (for a GIF), on the robot it was trained
    with."""
    from roughnav.envs.mapless import MaplessNavEnv
    from roughnav.evaluation import trained_params

    floor = trained_params(model_path).get("min_speed", 0.0)
    env = MaplessNavEnv(world=world, min_speed=floor, render_mode="rgb_array")
    policy = policy_of(load_model(model_path))
    obs, _ = env.reset(seed=seed)
    frames = []
    for _ in range(steps):
        obs, _, terminated, _, _ = env.step(policy(obs))
        frames.append(env.render())
        if terminated:
            break
    env.close()
    return frames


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
        for metric in ("success", "collision", "timeout")
    ]


def sweep_table(
    merged: pd.DataFrame, keys: tuple[str, ...], aggregated: pd.DataFrame | None = None
) -> pd.DataFrame:
    """Per variant, world and value of the sweep's grid ``keys``: every rate as the IQM over
    seeds with its 95 % CI's ends (``<metric>_low``, ``<metric>_high``) — the sweep's own
    aggregation (:func:`roughnav.sweep.aggregate`, or its saved ``aggregated`` table, which
    spares the bootstrap), one row per point and world."""
    import pandas as pd

    from roughnav.sweep import aggregate

    rates = ("success", "collision", "timeout")
    if aggregated is None:
        aggregated = aggregate(merged[merged["metric"].isin(rates)])
    aggregated = aggregated[aggregated["metric"].isin(rates)]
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


TEST_FLOOR_VARIANT = "curriculum, test floor"
"""The curriculum agents evaluated in the authors' test mode (only where trained without it)."""

DEVIATION_KEYS = ("speed_floor", "stage_b_world")
"""The grid of the ``deviations`` sweep: deviations 8 and 9 of the notebook."""


def deviations_table(merged: pd.DataFrame, aggregated: pd.DataFrame | None = None) -> pd.DataFrame:
    """:func:`sweep_table` of the ``deviations`` sweep (grid: speed floor x stage-(b) world)."""
    return sweep_table(merged, DEVIATION_KEYS, aggregated)


def plot_deviations(table: pd.DataFrame, paper: dict[str, float] | None = None) -> Any:
    """Success rate per evaluation world for each point of the ``deviations`` sweep, one panel
    per variant (IQM over seeds, 95 % CI bars); ``paper`` maps a world to the paper's success
    rate, drawn as a short dashed line over that world's bars."""
    import matplotlib.pyplot as plt
    import numpy as np

    points = sorted({tuple(r) for r in table[list(DEVIATION_KEYS)].to_numpy()})
    worlds = [w for w in EVAL_WORLDS if w in set(table["world"])]
    variants = [v for v in (*VARIANTS, TEST_FLOOR_VARIANT) if v in set(table["variant"])]
    fig, axes = plt.subplots(1, len(variants), figsize=(6.0 * len(variants), 3.8), sharey=True)
    width = 0.8 / len(points)
    for ax, variant in zip(list(np.atleast_1d(axes)), variants, strict=True):
        part = table[table["variant"] == variant]
        for k, point in enumerate(points):
            rows = part[(part["speed_floor"] == point[0]) & (part["stage_b_world"] == point[1])]
            rows = rows.set_index("world").reindex(worlds)
            if rows["success"].isna().all():  # e.g. no test-mode rows where the floor is always
                continue
            x = np.arange(len(worlds)) + (k - (len(points) - 1) / 2) * width
            ax.bar(x, rows["success"], width, label=f"floor {point[0]}, (b) {point[1]}",
                   color=f"C{k}",  # one colour a point in every panel, whatever it skips
                   yerr=[rows["success"] - rows["success_low"],
                         rows["success_high"] - rows["success"]], capsize=2)  # fmt: skip
        for j, world in enumerate(worlds):
            if paper and world in paper:
                ax.hlines(paper[world], j - 0.45, j + 0.45, color="0.3", ls="--", lw=1)
        ax.set_xticks(np.arange(len(worlds)), worlds)
        ax.set(title=variant, ylim=(0, 1.05), xlabel="evaluation world")
    np.atleast_1d(axes)[0].set_ylabel("targets reached (IQM, 95 % CI)")
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(
        "Deviations sweep: speed floor x stage (b) world (dashed: the paper); floor "
        "'test': trained without it, evaluated plain and (its own panel) in test mode"
    )
    fig.tight_layout()
    return fig


def paper_success() -> dict[str, float]:
    """The paper's success rate per evaluation world (only unseen env 1 has one)."""
    from roughnav import papers

    reported = papers.get(PAPER_ID).facts()["reported"]
    return {"unseen1": float(reported["success_unseen1"]["value"])}


def plot_budget_sweep(table: pd.DataFrame, paper: dict[str, float] | None = None) -> Any:
    """Success rate against stage-(b) training steps, one panel per evaluation world, one line
    per variant (IQM over seeds, 95 % CI bars); ``paper`` maps a world to the paper's success
    rate, drawn as a dashed line in its panel."""
    import matplotlib.pyplot as plt
    import numpy as np

    worlds = [w for w in EVAL_WORLDS if w in set(table["world"])]
    fig, axes = plt.subplots(1, len(worlds), figsize=(4.2 * len(worlds), 3.6), sharey=True)
    for ax, world in zip(list(np.atleast_1d(axes)), worlds, strict=True):
        for variant, g in table[table["world"] == world].groupby("variant", sort=False):
            g = g.sort_values("steps_stage_b")
            ax.errorbar(
                g["steps_stage_b"],
                g["success"],
                yerr=[g["success"] - g["success_low"], g["success_high"] - g["success"]],
                marker="o",
                capsize=3,
                label=variant,
            )
        if paper and world in paper:
            ax.axhline(paper[world], color="0.3", ls="--", lw=1, label="paper")
        ax.set(xlabel="steps_stage_b (scratch: a + b steps, all in b)", title=f"world {world}",
               ylim=(0, 1.05))  # fmt: skip
    np.atleast_1d(axes)[0].set_ylabel("targets reached (IQM, 95 % CI)")
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle("Budget sweep: success against training length")
    fig.tight_layout()
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep ddpg_mapless``)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import save_figure, use_style

    if "variant" not in merged.columns:
        return []
    use_style()
    if "steps_stage_b" in merged.columns:
        table, name = budget_table(merged, aggregated), "budget_sweep"
        fig = plot_budget_sweep(table, paper_success())
    elif set(DEVIATION_KEYS) <= set(merged.columns):
        table, name = deviations_table(merged, aggregated), "deviations_sweep"
        fig = plot_deviations(table, paper_success())
    else:
        return []
    path = save_figure(fig, out_dir, name)
    plt.close(fig)
    return [path]
