"""Júnior et al., "TD3-Based DRL for Skid-Steering Robot Navigation in Multi-Scale
Environments": config, training and evaluation.

The notebook ``notebooks/td3_skid_steer.py`` is a narrative over these calls. Sources cited in
the fields: "Sec." / "Table" / "Fig." / "eq." are the paper (papers/td3_skid_steer.yaml);
"Cimurs" is the public code of the method it applies (reiniscimurs/DRL-robot-navigation,
``TD3/train_velodyne_td3.py`` and ``velodyne_env.py``), for what the paper leaves unstated.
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

PAPER_ID = "td3_skid_steer"
WORLDS = ("A", "B", "C")
ROBOTS = ("husky", "diffdrive")
"""``husky``: the skid-steer under PyBullet contact (the paper); ``diffdrive``: the same body
with ideal differential-drive kinematics (the comparison the paper argues, Sec. III-A)."""
NEAR_GOAL = 1.0
"""The pause-near-goal metric counts the time spent within this distance of the goal (m)."""
TEST_SEED_OFFSET = 10_000
"""Test episodes of a run with seed s are drawn from seed ``TEST_SEED_OFFSET + s``."""


@dataclass(frozen=True)
class Td3SkidSteerConfig(PaperConfig):
    """TD3 goal-driven navigation of a skid-steering Husky in environments A, B and C."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds",
        "unstated (one run per environment); five as rliable recommends",
        budget=True,
    )
    train_worlds: tuple[str, ...] = param(
        WORLDS,
        "environments trained in (each its own agents)",
        "Sec. V, Table I: A, B and C; quick trains in B only (the transfer model)",
        budget=True,
    )
    compare_robots: tuple[str, ...] = param(
        ROBOTS,
        "robots trained in B beside the Husky for the skid-steer analysis (when B is trained)",
        "issue: the Husky against an ideal differential drive, same task and budget",
        budget=True,
    )
    total_steps: int = param(
        300_000,
        "environment steps per training run",
        "Table I: 8 h in B; at Gazebo real time and 0.1 s per step about 290k steps",
        budget=True,
    )
    net_arch: tuple[int, ...] = param(
        (800, 600),
        "hidden layers of the actor and of each twin critic",
        "Sec. III-B, Figs. 1-2; quick shrinks them (stated as a deviation)",
        budget=True,
    )
    learning_rate: float = param(1e-3, "Adam learning rate, actor and critics", "Cimurs")
    gamma: float = param(
        0.97,
        "discount factor",
        "deviation: Cimurs uses 0.99999; with eq. 11 any gamma above 0.97 makes stopping "
        "short of the goal worth more than arriving (see the notebook); 0.97 is the break-even",
    )
    tau: float = param(0.005, "soft target-update rate", "Cimurs")
    policy_noise: float = param(0.2, "target policy smoothing noise std", "Cimurs")
    noise_clip: float = param(0.5, "target policy smoothing noise clip", "Cimurs")
    policy_delay: int = param(2, "critic updates per actor update", "Cimurs")
    batch_size: int = param(
        40, "minibatch size", "Cimurs; quick doubles it with half the gradient steps", budget=True
    )
    gradient_ratio: float = param(
        1.0,
        "gradient steps per environment step (after each episode, ratio x its length)",
        "Cimurs: 1 (as many as the episode had steps); quick halves them",
        budget=True,
    )
    n_steps: int = param(
        1,
        "steps of reward summed in each TD target (n-step returns, SB3's NStepReplayBuffer)",
        "Cimurs: 1; quick sums 3 (deviation 6)",
        budget=True,
    )
    buffer_size: int = param(1_000_000, "replay buffer capacity", "Cimurs")
    learning_starts: int = param(
        500, "random-policy steps before learning", "unstated; our choice (one episode)"
    )
    random_near_obstacle: bool = param(
        True,
        "now and then reverse with a random turn for 8-15 steps when an obstacle is close ahead",
        "Cimurs' random_near_obstacle (p 0.15, front lasers, 0.25 m beyond the collision distance)",
    )
    expl_noise_start: float = param(1.0, "exploration noise std at the start", "Cimurs")
    expl_noise_end: float = param(0.1, "exploration noise std after the decay", "Cimurs")
    expl_decay_steps: int = param(
        500_000,
        "steps over which the exploration noise decays linearly",
        "Cimurs; quick decays over half of its run",
        budget=True,
    )
    goal_sigma_start: float = param(
        1.5, "sigma of the goal Gaussian around the start, first episode (m)", "unstated; ours"
    )
    goal_sigma_end: float = param(
        3.5, "sigma of the goal Gaussian once the curriculum is over (m); also the test goals",
        "unstated; ours (Cimurs' goals are up to ~10 m away in a 10 x 10 m world)",
    )  # fmt: skip
    curriculum_episodes: int = param(
        2000,
        "episodes over which the goal sigma grows",
        "Sec. III-E: 'gradually increased across episodes'; length unstated, ours",
        budget=True,
    )
    eval_episodes: int = param(
        100, "test episodes per agent and environment", "unstated; ours", budget=True
    )
    physics_hz: float = param(
        120.0,
        "PyBullet physics rate of the Husky (Hz)",
        "unstated (Gazebo's default is 1000 Hz); quick runs 60 Hz for the env steps it buys; "
        "section 3 of the notebook measures both rates against 240 Hz",
        budget=True,
    )
    device: str = device_param()

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "train_worlds": ("B",),
            "compare_robots": ("husky", "diffdrive"),
            "total_steps": 600,
            "net_arch": (32, 32),
            "expl_decay_steps": 300,
            "curriculum_episodes": 2,
            "eval_episodes": 3,
        },
        "quick": {
            "seeds": (0, 1),
            "train_worlds": ("B",),
            "total_steps": 100_000,
            "net_arch": (128, 128),
            "batch_size": 80,
            "gradient_ratio": 0.5,
            "n_steps": 3,
            "expl_decay_steps": 50_000,
            "curriculum_episodes": 420,
            "eval_episodes": 100,
            "physics_hz": 60.0,
        },
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "success_B"

    def validate(self) -> None:
        super().validate()
        for world in self.train_worlds:
            if world not in WORLDS:
                raise ParameterError("train_worlds", f"unknown {world!r}; allowed: A, B, C")
        if not self.train_worlds:
            raise ParameterError("train_worlds", "name at least one of A, B, C")
        for robot in self.compare_robots:
            if robot not in ROBOTS:
                raise ParameterError("compare_robots", f"unknown {robot!r}; allowed: "
                                     f"{', '.join(ROBOTS)}")  # fmt: skip
        if not 0.0 < self.gamma < 1.0:
            raise ParameterError("gamma", "must be in (0, 1)")
        if not 0.0 < self.gradient_ratio <= 4.0:
            raise ParameterError("gradient_ratio", "must be in (0, 4]")
        if not 0.0 < self.goal_sigma_start <= self.goal_sigma_end:
            raise ParameterError("goal_sigma_start", "must be in (0, goal_sigma_end]")
        if not 0.0 <= self.expl_noise_end <= self.expl_noise_start:
            raise ParameterError("expl_noise_end", "must be in [0, expl_noise_start]")
        if self.physics_hz < 10.0:
            raise ParameterError("physics_hz", "must be >= 10 (one physics step per 0.1 s)")


# -- training -----------------------------------------------------------------------------------


def run_specs(config: Td3SkidSteerConfig, root: Path) -> list[Any]:
    """One run per (environment, seed) with the Husky, and per (robot, seed) in B for the
    robot comparison; a Husky run in B serves both (same spec, trained once)."""
    from roughnav.experiment import RunSpec

    common = {
        "total_steps": config.total_steps,
        "net_arch": list(config.net_arch),
        "learning_rate": config.learning_rate,
        "gamma": config.gamma,
        "tau": config.tau,
        "policy_noise": config.policy_noise,
        "noise_clip": config.noise_clip,
        "policy_delay": config.policy_delay,
        "batch_size": config.batch_size,
        "gradient_ratio": config.gradient_ratio,
        "n_steps": config.n_steps,
        "buffer_size": config.buffer_size,
        "learning_starts": config.learning_starts,
        "random_near_obstacle": config.random_near_obstacle,
        "expl_noise_start": config.expl_noise_start,
        "expl_noise_end": config.expl_noise_end,
        "expl_decay_steps": config.expl_decay_steps,
        "goal_sigma": [config.goal_sigma_start, config.goal_sigma_end],
        "curriculum_episodes": config.curriculum_episodes,
        "physics_hz": config.physics_hz,
        "device": config.device,
    }
    runs = [(world, "husky") for world in config.train_worlds]
    if "B" in config.train_worlds:
        runs += [("B", robot) for robot in config.compare_robots if robot != "husky"]
    return [
        RunSpec(
            variant_name(world, robot),
            seed,
            {**common, "world": world, "robot": robot},
            root,
            f"{__name__}:train",
        )
        for world, robot in runs
        for seed in config.seeds
    ]


def variant_name(world: str, robot: str) -> str:
    """``husky_B``, ``diffdrive_B``, ...: a run's folder name under agents/."""
    return f"{robot}_{world}"


def make_env(
    world: str,
    robot: str,
    *,
    curriculum_episodes: int = 0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
    physics_hz: float = 120.0,
) -> Any:
    """The registered env with its 500-step limit."""
    import gymnasium as gym

    import roughnav  # noqa: F401  (registers the envs)

    return gym.make(
        "roughnav/SkidSteerNav-v0",
        world=world,
        robot=robot,
        goal_sigma=tuple(goal_sigma),
        curriculum_episodes=curriculum_episodes,
        physics_hz=physics_hz,
    )


def train(spec: Any, out_dir: Path, progress: Callable[[int], None]) -> dict[str, Any]:
    """Train TD3 as Cimurs does (gradient steps after each episode, as many as it had steps);
    save the model, the episode log and the Q statistics of every training iteration."""
    import numpy as np
    import pandas as pd
    from stable_baselines3.common.callbacks import BaseCallback

    from roughnav.agents.noise import LinearDecayGaussianNoise
    from roughnav.agents.td3 import NearObstacleExploration, QStatTD3
    from roughnav.devices import resolve_device
    from roughnav.envs.skid_steer import COLLISION_DISTANCE, MAX_RANGE

    p = spec.params
    env = make_env(p["world"], p["robot"], curriculum_episodes=p["curriculum_episodes"],
                   goal_sigma=tuple(p["goal_sigma"]), physics_hz=p["physics_hz"])  # fmt: skip
    noise = LinearDecayGaussianNoise(2, p["expl_noise_start"], p["expl_noise_end"],
                                     p["expl_decay_steps"], seed=spec.seed)  # fmt: skip
    model = QStatTD3(
        "MlpPolicy",
        env,
        learning_rate=p["learning_rate"],
        buffer_size=p["buffer_size"],
        learning_starts=p["learning_starts"],
        batch_size=p["batch_size"],
        tau=p["tau"],
        gamma=p["gamma"],
        n_steps=p["n_steps"],
        train_freq=(1, "episode"),
        gradient_steps=-1,
        action_noise=noise,
        policy_delay=p["policy_delay"],
        target_policy_noise=p["policy_noise"],
        target_noise_clip=p["noise_clip"],
        policy_kwargs={
            "net_arch": {"pi": p["net_arch"], "qf": p["net_arch"]},
            # the same Adam in one kernel: 2.2 ms per 128-128 gradient step, not 2.6-2.8
            "optimizer_kwargs": {"fused": True},
        },
        seed=spec.seed,
        device=resolve_device(p["device"]),
    )
    model.gradient_ratio = p["gradient_ratio"]
    if p["random_near_obstacle"]:  # sectors 7-12 span the front -54..+54 degrees
        model.near_obstacle = NearObstacleExploration(
            slice(7, 13), MAX_RANGE, COLLISION_DISTANCE + 0.25, seed=spec.seed + 7
        )
    rows: list[dict[str, Any]] = []

    class EpisodeLog(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.ret, self.near, self.reported = 0.0, 0, 0

        def _on_step(self) -> bool:
            info, done = self.locals["infos"][0], self.locals["dones"][0]
            self.ret += float(self.locals["rewards"][0])
            self.near += int(info["distance"] < NEAR_GOAL)
            if done:
                success = bool(info["is_success"])
                rows.append(
                    {
                        "timestep": self.num_timesteps,
                        "return": self.ret,
                        "length": info["episode"]["l"] if "episode" in info else 0,
                        "success": success,
                        "collision": bool(info["collision"]),
                        "timeout": not success and not info["collision"],
                        "near_goal_steps": self.near,
                        "goal_sigma": info["goal_sigma"],
                        "noise_sigma": noise.sigma,
                    }
                )
                self.ret, self.near = 0.0, 0
            if self.num_timesteps - self.reported >= 250:
                progress(self.num_timesteps - self.reported)
                self.reported = self.num_timesteps
            return True

    log = EpisodeLog()
    model.learn(int(p["total_steps"]), callback=log)
    progress(model.num_timesteps - log.reported)
    env.close()
    model.save(out_dir / "model.zip")
    episodes = pd.DataFrame(rows)
    episodes.to_csv(out_dir / "episodes.csv", index=False)
    stats = pd.DataFrame(model.q_stats, columns=["updates", "gradient_steps", "q_avg", "q_max",
                                                  "loss"])  # fmt: skip
    stats.to_csv(out_dir / "q_stats.csv", index=False)
    last = episodes.tail(50)
    return {
        "episodes": len(episodes),
        "device": str(model.device),
        "final_success_rate": float(np.mean(last["success"])) if len(last) else 0.0,
    }


def load_model(path: Path) -> Any:
    """A saved agent, on the CPU. SB3 warns, loading one trained with n-step returns, that
    ``n_steps`` is ignored beside the saved ``NStepReplayBuffer`` class: the buffer is set up
    from that class and its saved n and γ, so the warning is silenced here."""
    import warnings

    from roughnav.agents.td3 import QStatTD3

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="`n_steps=", category=UserWarning)
        return QStatTD3.load(path, device="cpu")


def policy_of(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The deterministic actor of an SB3 model as a plain function."""
    from roughnav.evaluation import deterministic_policy

    return deterministic_policy(model)


def run_episodes(
    policy: Callable[[np.ndarray], np.ndarray],
    world: str,
    robot: str,
    n_episodes: int,
    seed: int,
    physics_hz: float = 120.0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> pd.DataFrame:
    """``n_episodes`` test episodes (goals at the curriculum's final σ); one row per episode.

    Columns: ``outcome`` (success / collision / timeout), ``steps``, ``time_s``, ``path_m``,
    ``start_distance_m``, ``near_goal_s`` (time within :data:`NEAR_GOAL` of the goal before
    the episode ended), ``near_goal_excess_s`` (the same less the time a straight drive at
    v_max spends there, for successes), ``min_clearance_m``. Trajectories, goals and
    commands are in ``attrs``.
    """
    import math

    import pandas as pd

    from roughnav.envs.skid_steer import CONTROL_DT, GOAL_RADIUS, V_MAX

    env = make_env(world, robot, physics_hz=physics_hz, goal_sigma=goal_sigma)
    rows, trajectories, goals = [], [], []
    try:
        for k in range(n_episodes):
            obs, info = env.reset(seed=seed * 100_003 + k)
            u = env.unwrapped
            s = u.robot.state()
            goal = tuple(u.goal)
            points, path, near, clearance = [(s.x, s.y)], 0.0, 0, math.inf
            steps, outcome = 0, "timeout"
            while True:
                obs, _, terminated, truncated, info = env.step(policy(obs))
                steps += 1
                s2 = u.robot.state()
                path += math.hypot(s2.x - s.x, s2.y - s.y)
                s = s2
                points.append((s.x, s.y))
                near += int(info["distance"] < NEAR_GOAL)
                clearance = min(clearance, info["clearance"])
                if info["is_success"]:
                    outcome = "success"
                if info["collision"]:
                    outcome = "collision"
                if terminated or truncated:
                    break
            start_d = math.hypot(goal[0] - points[0][0], goal[1] - points[0][1])
            straight = max(min(NEAR_GOAL, start_d) - GOAL_RADIUS, 0.0) / V_MAX
            rows.append(
                {
                    "episode": k,
                    "outcome": outcome,
                    "steps": steps,
                    "time_s": steps * CONTROL_DT,
                    "path_m": path,
                    "start_distance_m": start_d,
                    "near_goal_s": near * CONTROL_DT,
                    "near_goal_excess_s": near * CONTROL_DT - straight
                    if outcome == "success"
                    else float("nan"),
                    "min_clearance_m": clearance,
                }
            )
            trajectories.append(points)
            goals.append(goal)
    finally:
        env.close()
    table = pd.DataFrame(rows)
    table.attrs["trajectories"] = trajectories
    table.attrs["goals"] = goals
    return table


def episode_metrics(episodes: pd.DataFrame) -> dict[str, float]:
    """Outcome rates; mean time, path length and near-goal time over the successes."""
    ok = episodes[episodes["outcome"] == "success"]

    def mean(col: str) -> float:
        return float(ok[col].mean()) if len(ok) else float("nan")

    return {
        "success": float((episodes["outcome"] == "success").mean()),
        "collision": float((episodes["outcome"] == "collision").mean()),
        "timeout": float((episodes["outcome"] == "timeout").mean()),
        "time_s": mean("time_s"),
        "path_m": mean("path_m"),
        "near_goal_s": mean("near_goal_s"),
        "near_goal_excess_s": mean("near_goal_excess_s"),
        "episodes": len(episodes),
    }


def evaluate(
    model_path: Path, world: str, n_episodes: int, seed: int, robot: str = "husky",
    physics_hz: float = 120.0, goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> dict[str, float]:  # fmt: skip
    """Metrics of a saved agent driving ``robot`` in ``world`` over fresh episodes."""
    table = run_episodes(policy_of(load_model(model_path)), world, robot, n_episodes, seed,
                         physics_hz, goal_sigma)  # fmt: skip
    return episode_metrics(table)


def evaluate_cli(
    profile: str, env: str, episodes: int, seed: int, agent: str | None = None
) -> dict[str, Any]:
    """``roughnav evaluate td3_skid_steer``: every saved seed of ``agent`` (default husky_B,
    the model the paper tests everywhere) in environment ``env``."""
    from roughnav.evaluation import trained_params
    from roughnav.paths import RESULTS_DIR

    variant = agent or "husky_B"
    allowed = [variant_name(w, "husky") for w in WORLDS] + ["diffdrive_B"]
    if variant not in allowed:
        raise ParameterError("agent", f"unknown {variant!r}; allowed: {', '.join(allowed)}")
    if env not in WORLDS:
        raise ParameterError("env", f"unknown {env!r}; allowed: {', '.join(WORLDS)}")
    folder = RESULTS_DIR / PAPER_ID / profile / "agents" / variant
    models = sorted(folder.glob("seed*/model.zip"))
    if not models:
        raise ParameterError("profile", f"no saved agents in {folder}; run the notebook first")
    robot = variant.split("_")[0]
    per_seed = {}
    for m in models:  # at the physics rate and goal spread the agent was trained with
        trained = trained_params(m)
        per_seed[m.parent.name] = evaluate(m, env, episodes, seed, robot, trained["physics_hz"],
                                           tuple(trained["goal_sigma"]))  # fmt: skip
    return {"paper": PAPER_ID, "profile": profile, "env": env, "agent": variant,
            "episodes_per_seed": episodes, "seed": seed, "per_seed": per_seed}  # fmt: skip


def _evaluate_task(task: tuple[Any, ...]) -> dict[str, Any]:
    variant, seed, robot, world, path, n, eval_seed, hz, sigma = task
    table = run_episodes(policy_of(load_model(path)), world, robot, n, eval_seed, hz, sigma)
    return {"variant": variant, "seed": seed, "world": world, **episode_metrics(table)}


def evaluate_runs(config: Td3SkidSteerConfig, specs: list[Any]) -> pd.DataFrame:
    """Per (variant, seed, world): test metrics over ``config.eval_episodes`` episodes.

    Every Husky agent is tested in all three environments (the paper tests the one trained
    in B); other robots in B only. Evaluation seeds are disjoint from training seeds
    (10_000 + seed) and shared across agents, so all agents face the same starts and goals.
    """
    import pandas as pd

    from roughnav.experiment import parallel_map

    tasks = []
    for spec in specs:
        robot = spec.params["robot"]
        worlds = WORLDS if robot == "husky" else ("B",)
        for world in worlds:
            tasks.append((spec.variant, spec.seed, robot, world, spec.run_dir / "model.zip",
                          config.eval_episodes, TEST_SEED_OFFSET + spec.seed, config.physics_hz,
                          (config.goal_sigma_start, config.goal_sigma_end)))  # fmt: skip
    return pd.DataFrame(parallel_map(_evaluate_task, tasks, desc="testing"))


METRICS = ("success", "collision", "timeout", "time_s", "path_m", "near_goal_s",
           "near_goal_excess_s")  # fmt: skip


def aggregate(per_seed: pd.DataFrame, by: tuple[str, ...] = ("variant", "world")) -> pd.DataFrame:
    """IQM over seeds with a 95 % stratified-bootstrap CI for every metric."""
    from roughnav.evaluation import aggregate_seeds

    return aggregate_seeds(per_seed, METRICS, by, count=("episodes_per_seed", "episodes"))


# -- the skid-steer analysis ----------------------------------------------------------------------

ICR_COMMANDS = (
    *((v, w) for v in (0.0, 0.3, 0.6, 0.9) for w in (-1.0, -0.5, 0.5, 1.0)),
    (0.5, 0.0),
    (1.0, 0.0),
)
"""The (v, ω) commands of the flat-ground ICR experiment: straight runs, arcs, spins."""


def icr_log(
    commands: tuple[tuple[float, float], ...] = ICR_COMMANDS,
    settle_s: float = 1.0,
    log_s: float = 2.0,
    physics_hz: float = 120.0,
) -> pd.DataFrame:
    """Drive the simulated Husky on flat ground at each (v, ω) command; log tread speeds (wheel
    speed × radius, from the joint states) and body velocities every control step.

    Each command starts from rest at the origin, settles for ``settle_s`` and is logged for
    ``log_s``. Columns: ``v_cmd``, ``omega_cmd``, ``v_left``, ``v_right`` (m/s), ``v``,
    ``v_lat`` (body frame, leftward), ``omega`` (rad/s).
    """
    import math

    import pandas as pd

    from roughnav.envs.skid_steer import CONTROL_DT, OMEGA_MAX, V_MAX
    from roughnav.sim.robots import Husky
    from roughnav.sim.world import World

    world = World(physics_hz=physics_hz, substeps=round(physics_hz * CONTROL_DT))
    rows = []
    try:
        world.add_ground()
        husky = Husky(world, v_max=V_MAX, omega_max=OMEGA_MAX)
        for v_cmd, w_cmd in commands:
            husky.reset(0.0, 0.0, 0.0)
            husky.apply(v_cmd, w_cmd)
            for k in range(round((settle_s + log_s) / CONTROL_DT)):
                world.step()
                if k * CONTROL_DT < settle_s:
                    continue
                s = husky.state()
                left, right = husky.wheel_speeds_measured()
                c, sn = math.cos(s.yaw), math.sin(s.yaw)
                rows.append(
                    {
                        "v_cmd": v_cmd,
                        "omega_cmd": w_cmd,
                        "v_left": left * husky.wheel_radius,
                        "v_right": right * husky.wheel_radius,
                        "v": c * s.lin_vel[0] + sn * s.lin_vel[1],
                        "v_lat": -sn * s.lin_vel[0] + c * s.lin_vel[1],
                        "omega": s.ang_vel[2],
                    }
                )
    finally:
        world.close()
    return pd.DataFrame(rows)


def icr_fit(log: pd.DataFrame) -> tuple[Any, pd.DataFrame]:
    """χ, e and y_ICRv (eqs. 4-5) fitted to the whole log, and per command (turning ones),
    with the yaw-rate error of the ideal differential drive (eq. 1) on the same treads."""
    import pandas as pd

    from roughnav.sim.robots import Husky, estimate_icr_parameters

    def fit(g: pd.DataFrame) -> Any:
        return estimate_icr_parameters(
            g["v_left"], g["v_right"], g["v"], g["omega"], track_width=Husky.TRACK_WIDTH,
            v_lateral=g["v_lat"],
        )  # fmt: skip

    overall = fit(log)
    rows = []
    for (v_cmd, w_cmd), g in log.groupby(["v_cmd", "omega_cmd"], sort=False):
        ideal_omega = (g["v_right"] - g["v_left"]) / Husky.TRACK_WIDTH
        row = {
            "v_cmd": v_cmd,
            "omega_cmd": w_cmd,
            "v_measured": g["v"].mean(),
            "omega_measured": g["omega"].mean(),
            "omega_std": g["omega"].std(),
            "v_lat_measured": g["v_lat"].mean(),
            "omega_ideal_diffdrive": ideal_omega.mean(),
        }
        if w_cmd != 0.0:
            part = fit(g)
            row.update(chi=part.chi, e=part.e, y_icr=part.y_icr)
        rows.append(row)
    return overall, pd.DataFrame(rows)


def physics_rate_check(rates: tuple[float, ...] = (240.0, 120.0, 60.0)) -> pd.DataFrame:
    """The Husky's flat-ground response at each physics rate against the first (the finest):
    per rate, χ fitted to its ICR log (:func:`icr_log`), the largest and the mean relative
    difference of the measured yaw rate from the first rate's over the commands where that
    turns the robot (|ω| > 0.1 rad/s), the same for the forward speed where it drives
    (|v| > 0.1 m/s), and the cost of one env step in B (ms, ``step()`` alone over 300 seeded
    random actions: :func:`roughnav.bench.time_env_steps`)."""
    import pandas as pd

    from roughnav.bench import time_env_steps
    from roughnav.envs.skid_steer import CONTROL_DT

    def response(log: pd.DataFrame) -> pd.DataFrame:
        return log.groupby(["v_cmd", "omega_cmd"])[["v", "omega"]].mean()

    def rel_diff(got: pd.Series, ref: pd.Series, where: pd.Series) -> pd.Series:
        return ((got[where] - ref[where]) / ref[where]).abs()

    logs = {hz: icr_log(physics_hz=hz) for hz in rates}
    ref = response(logs[rates[0]])
    turning, moving = ref["omega"].abs() > 0.1, ref["v"].abs() > 0.1
    rows = []
    for hz, log in logs.items():
        got = response(log)
        if not got.index.equals(ref.index):
            raise ValueError(f"the {hz:g} Hz log has other commands than the {rates[0]:g} Hz one")
        d_omega = rel_diff(got["omega"], ref["omega"], turning)
        d_v = rel_diff(got["v"], ref["v"], moving)
        timing = time_env_steps("roughnav/SkidSteerNav-v0", 300, floor=False, world="B",
                                robot="husky", physics_hz=hz)  # fmt: skip
        step_ms = 1e3 / timing["steps_per_s"]
        rows.append(
            {
                "physics_hz": hz,
                "steps per action": round(hz * CONTROL_DT),
                "chi": icr_fit(log)[0].chi,
                "yaw rate: max rel. diff": float(d_omega.max()),
                "yaw rate: mean rel. diff": float(d_omega.mean()),
                "speed: max rel. diff": float(d_v.max()),
                "speed: mean rel. diff": float(d_v.mean()),
                "env step (ms)": step_ms,
            }
        )
    return pd.DataFrame(rows)


# -- training statistics and Table I ---------------------------------------------------------------


def load_q_stats(specs: list[Any]) -> pd.DataFrame:
    """Every run's Q statistics (one row per training iteration) with variant, seed, world,
    robot and ``timestep``: the environment step at which the iteration ran."""
    import pandas as pd

    frames = []
    for s in specs:
        df = pd.read_csv(s.run_dir / "q_stats.csv")
        episodes = pd.read_csv(s.run_dir / "episodes.csv")
        steps = iteration_steps(df, episodes, s.params["learning_starts"])
        frames.append(df.assign(variant=s.variant, seed=s.seed, world=s.params["world"],
                                robot=s.params["robot"], timestep=steps))  # fmt: skip
    return pd.concat(frames, ignore_index=True)


def iteration_steps(q_stats: pd.DataFrame, episodes: pd.DataFrame, learning_starts: int) -> Any:
    """The environment step of each training iteration of one run.

    SB3 trains once at the end of every episode that ends after ``learning_starts`` steps
    (``train_freq=(1, "episode")``), so the iterations are those episodes, in order, and each
    ran at its episode's final step. Gradient steps (``updates``) count env steps only when
    there is one per env step (``gradient_ratio`` 1); quick takes one per two.
    """
    trained = episodes["timestep"].to_numpy()
    trained = trained[trained > learning_starts]
    if len(trained) != len(q_stats):
        raise ValueError(f"{len(q_stats)} training iterations but {len(trained)} episodes "
                         f"ended after the {learning_starts}-step warm-up")  # fmt: skip
    return trained


def _step_bins(timesteps: Any, total_steps: int, bins: int) -> Any:
    """Each step rounded up to its bin's end (bins of total_steps / bins); an episode that
    ends past ``total_steps`` (training stops at an episode's end) counts in the last bin."""
    import numpy as np

    width = max(total_steps / bins, 1.0)
    k = np.clip(np.ceil(np.asarray(timesteps) / width), 1, bins)
    return np.round(k * width).astype(int)


def bin_series(df: pd.DataFrame, columns: tuple[str, ...], total_steps: int, bins: int = 30
               ) -> pd.DataFrame:  # fmt: skip
    """Per (variant, seed, step bin) the mean of ``columns``; bins of total_steps / bins."""
    out = df.copy()
    out["timestep"] = _step_bins(out["timestep"], total_steps, bins)
    keys = ["variant", "seed", "timestep"]
    return out.groupby(keys)[list(columns)].mean().reset_index()


CONVERGENCE_WINDOW = 0.2
CONVERGENCE_TOLERANCE = 0.1


def converged(stats: pd.DataFrame) -> dict[str, Any]:
    """The convergence criterion of our Table I, for one run's Q statistics.

    Split the training iterations by step into fifths. The run has converged when, between the
    fourth and the last fifth, (1) the average Q changed by at most 10 % of the last fifth's
    magnitude (at least 1), and (2) the critic loss did not rise by more than 10 %. The paper
    judges convergence by eye from the same three curves (Figs. 6-8: Q values "stabilized",
    loss "decreased steadily"); this turns that reading into a rule.
    """
    import numpy as np

    s = stats.sort_values("timestep")
    t = s["timestep"].to_numpy()
    end = t.max() if len(t) else 0
    last = s[t > end * (1 - CONVERGENCE_WINDOW)]
    prev = s[(t > end * (1 - 2 * CONVERGENCE_WINDOW)) & (t <= end * (1 - CONVERGENCE_WINDOW))]
    if len(last) == 0 or len(prev) == 0:
        return {"q_change": float("nan"), "loss_ratio": float("nan"), "converged": False}
    q_last, q_prev = last["q_avg"].mean(), prev["q_avg"].mean()
    q_change = abs(q_last - q_prev) / max(abs(q_last), 1.0)
    loss_ratio = last["loss"].mean() / max(prev["loss"].mean(), 1e-9)
    ok = bool(q_change <= CONVERGENCE_TOLERANCE and loss_ratio <= 1 + CONVERGENCE_TOLERANCE)
    return {"q_change": float(q_change), "loss_ratio": float(np.round(loss_ratio, 6)),
            "converged": ok}  # fmt: skip


def table1(q_stats: pd.DataFrame, records: list[dict[str, Any]]) -> pd.DataFrame:
    """Per Husky run: wall time, steps, final Qmax / Qavg / loss (means over the last fifth of
    training) and the convergence verdict of :func:`converged`."""
    import pandas as pd

    wall = {(r["variant"], r["seed"]): r["wall_seconds"] for r in records}
    rows = []
    husky = q_stats[q_stats["robot"] == "husky"]
    for (variant, seed), g in husky.groupby(["variant", "seed"], sort=False):
        end = g["timestep"].max()
        last = g[g["timestep"] > end * (1 - CONVERGENCE_WINDOW)]
        rows.append(
            {
                "world": g["world"].iloc[0],
                "seed": seed,
                "wall_h": wall[(variant, seed)] / 3600,
                "steps": int(end),
                "q_max": last["q_max"].mean(),
                "q_avg": last["q_avg"].mean(),
                "loss": last["loss"].mean(),
                **converged(g),
            }
        )
    return pd.DataFrame(rows)


def table1_summary(per_run: pd.DataFrame, reported: dict[str, Any]) -> pd.DataFrame:
    """Per environment: our IQM over seeds beside the paper's Table I row."""
    import pandas as pd

    from roughnav.evaluation import interval_estimate

    rows = []
    for world, g in per_run.groupby("world", sort=True):
        row: dict[str, Any] = {"world": world, "seeds": len(g)}
        for col in ("wall_h", "q_max", "q_avg", "loss"):
            est = interval_estimate(g[col].to_numpy(), metric="iqm")
            row[col] = est.value
            row[f"{col}_ci"] = f"[{est.low:.3g}, {est.high:.3g}]"
        row["steps"] = int(g["steps"].median())
        row["converged_share"] = float(g["converged"].mean())
        paper = reported["table1"][world]
        row.update({f"paper_{k}": v for k, v in paper.items() if k != "source"})
        rows.append(row)
    return pd.DataFrame(rows)


# -- figures ---------------------------------------------------------------------------------------


def plot_q_stats(binned: pd.DataFrame, variants: list[str]) -> Any:
    """Figs. 6-8 analogue: average Q, maximum Q and critic loss against steps, one row per
    training environment (mean and min-max band over seeds)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import mean_band

    fig, axes = plt.subplots(len(variants), 3, figsize=(14, 3.2 * len(variants)), squeeze=False)
    for row, variant in zip(axes, variants, strict=True):
        part = binned[binned["variant"] == variant]
        columns = ("q_avg", "q_max", "loss")
        labels = ("average Q", "maximum Q", "critic loss")
        for ax, col, label in zip(row, columns, labels, strict=True):
            mean_band(ax, part, "timestep", col, label=variant)
            ax.set(xlabel="training step", ylabel=label, title=f"{variant}: {label}")
    axes[0][0].legend()
    return fig


def training_curves(episodes: pd.DataFrame, total_steps: int, bins: int = 30) -> pd.DataFrame:
    """Per (variant, seed, step bin): mean episode return, success / collision rates and the
    goal sigma of the curriculum."""
    df = episodes.copy()
    df["timestep"] = _step_bins(df["timestep"], total_steps, bins)
    return (
        df.groupby(["variant", "seed", "timestep"])
        .agg(
            ret=("return", "mean"),
            success=("success", "mean"),
            collision=("collision", "mean"),
            goal_sigma=("goal_sigma", "mean"),
            near_goal_s=("near_goal_steps", "mean"),
        )
        .reset_index()
        .rename(columns={"ret": "return"})
    )


def plot_robot_comparison(curves: pd.DataFrame, binned_q: pd.DataFrame) -> Any:
    """Husky (skid-steer physics) against the ideal differential drive, trained alike in B:
    success rate, episode return and average Q of the training episodes."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import mean_band

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    labels = {"husky_B": "Husky (PyBullet contact, skid-steer)",
              "diffdrive_B": "ideal differential drive (eq. 1)"}  # fmt: skip
    for variant, label in labels.items():
        part = curves[curves["variant"] == variant]
        if part.empty:
            continue
        mean_band(axes[0], part, "timestep", "success", label=label)
        mean_band(axes[1], part, "timestep", "return", label=label)
        mean_band(axes[2], binned_q[binned_q["variant"] == variant], "timestep", "q_avg",
                  label=label)  # fmt: skip
    axes[0].set(ylabel="success rate of training episodes", ylim=(0, 1))
    axes[1].set(ylabel="episode return")
    axes[2].set(ylabel="average Q")
    for ax in axes:
        ax.set_xlabel("training step")
    axes[0].legend(fontsize=8)
    return fig


def sample_trajectories(
    model_path: Path,
    n: int,
    seed: int,
    physics_hz: float = 120.0,
    goal_sigma: tuple[float, float] = (1.5, 3.5),
) -> dict[str, pd.DataFrame]:
    """``n`` test episodes of one agent in each environment, with their trajectories."""
    policy = policy_of(load_model(model_path))
    return {w: run_episodes(policy, w, "husky", n, seed, physics_hz, goal_sigma) for w in WORLDS}


def plot_trajectories(runs: dict[str, pd.DataFrame]) -> Any:
    """Figs. 9-11 analogue: test trajectories top-down in A, B and C (green: reached, red:
    collision, grey: time-out); circles start, stars goals."""
    import matplotlib.pyplot as plt
    import numpy as np

    from roughnav.envs.skid_steer import WORLD_LAYOUT_SEEDS, WORLD_SPECS
    from roughnav.plotting import draw_layout
    from roughnav.sim.arenas import generate_layout

    colours = {"success": "tab:green", "collision": "tab:red", "timeout": "0.5"}
    fig, axes = plt.subplots(1, len(runs), figsize=(5.2 * len(runs), 5.4))
    for ax, (world, table) in zip(np.atleast_1d(axes), runs.items(), strict=True):
        layout = generate_layout(
            WORLD_SPECS[world], np.random.default_rng(WORLD_LAYOUT_SEEDS[world])
        )
        draw_layout(ax, layout)
        for outcome, points, goal in zip(table["outcome"], table.attrs["trajectories"],
                                         table.attrs["goals"], strict=True):  # fmt: skip
            xy = np.asarray(points)
            ax.plot(xy[:, 0], xy[:, 1], color=colours[outcome], lw=1.3)
            ax.plot(*xy[0], "o", color=colours[outcome], ms=4)
            ax.plot(*goal, "*", color="k", ms=9)
        counts = table["outcome"].value_counts().to_dict()
        tally = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        size = f"{layout.size_x:g} x {layout.size_y:g} m"
        ax.set_title(f"environment {world} ({size}): {tally}", fontsize=9)
    return fig


def plot_near_goal(per_episode: pd.DataFrame) -> Any:
    """The pause-near-goal behaviour: distribution of the time spent within 1 m of the goal
    before arriving, against the time a straight drive at v_max needs there."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    ok = per_episode[per_episode["outcome"] == "success"]
    for world, g in ok.groupby("world"):
        ax.hist(g["near_goal_s"], bins=30, alpha=0.5, label=f"environment {world} (n={len(g)})")
    ax.axvline(0.5, color="k", ls="--", lw=1, label="straight drive at 1 m/s (0.5 s)")
    ax.set(xlabel="time within 1 m of the goal before arriving (s)", ylabel="episodes")
    ax.legend(fontsize=8)
    return fig


# -- sweeps -------------------------------------------------------------------------------------


def sweep_rows(per_seed: pd.DataFrame, table1_runs: pd.DataFrame, binned_q: pd.DataFrame
               ) -> list[dict[str, Any]]:  # fmt: skip
    """What a sweep point reports (``metrics.json`` ``sweep_metrics``): per Husky run its
    test success and collision rate in every environment, its Table I numbers, and its binned
    Q statistics (``timestep`` rows)."""
    rows: list[dict[str, Any]] = []
    for r in per_seed.to_dict("records"):
        base = {"variant": r["variant"], "seed": int(r["seed"]), "world": r["world"]}
        rows.append({"metric": "test_success", "value": float(r["success"]), **base})
        rows.append({"metric": "test_collision", "value": float(r["collision"]), **base})
    for r in table1_runs.to_dict("records"):
        base = {"variant": variant_name(r["world"], "husky"), "seed": int(r["seed"]),
                "world": r["world"]}  # fmt: skip
        for metric in ("wall_h", "q_max", "q_avg", "loss", "converged"):
            rows.append({"metric": f"final_{metric}", "value": float(r[metric]), **base})
    husky = binned_q[binned_q["variant"].str.startswith("husky_")]
    for r in husky.to_dict("records"):
        base = {"variant": r["variant"], "seed": int(r["seed"]), "world": r["variant"][-1],
                "timestep": int(r["timestep"])}  # fmt: skip
        rows.extend({"metric": m, "value": float(r[m]), **base} for m in ("q_avg", "q_max", "loss"))
    return rows


def sweep_table(merged: pd.DataFrame) -> pd.DataFrame:
    """The environment sweep as a Table I: per training environment, IQM over seeds of the
    final Q statistics, the converged share, and test success in its own environment."""
    import pandas as pd

    from roughnav.evaluation import interval_estimate

    rows = []
    own = merged[merged["variant"] == "husky_" + merged["world"].astype(str)]
    for world, g in own.groupby("world", sort=True):
        row: dict[str, Any] = {"world": world}
        for metric in ("final_wall_h", "final_q_max", "final_q_avg", "final_loss",
                       "final_converged", "test_success"):  # fmt: skip
            values = g.loc[(g["metric"] == metric) & g["timestep"].isna(), "value"] \
                if "timestep" in g else g.loc[g["metric"] == metric, "value"]  # fmt: skip
            if len(values) == 0:
                continue
            est = interval_estimate(values.to_numpy(), metric="iqm")
            row[metric.removeprefix("final_")] = est.value
            row[f"{metric.removeprefix('final_')}_ci"] = f"[{est.low:.3g}, {est.high:.3g}]"
            row["seeds"] = len(values)
        rows.append(row)
    return pd.DataFrame(rows)


def plot_env_sweep(merged: pd.DataFrame) -> Any:
    """Figs. 6-8 side by side from the environment sweep: average Q, maximum Q and critic
    loss of the Husky trained in each environment (mean and min-max band over seeds)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import mean_band

    curves = merged[merged["timestep"].notna()] if "timestep" in merged else merged.iloc[:0]
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for world, g in curves.groupby("world", sort=True):
        for ax, metric in zip(axes, ("q_avg", "q_max", "loss"), strict=True):
            part = g[g["metric"] == metric].rename(columns={"value": metric})
            mean_band(ax, part, "timestep", metric, label=f"trained in {world}")
    for ax, label in zip(axes, ("average Q", "maximum Q", "critic loss"), strict=True):
        ax.set(xlabel="training step", ylabel=label, title=f"environment sweep: {label}")
    axes[0].legend(fontsize=8)
    return fig


def sweep_figures(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The sweep plotter of this paper (``roughnav sweep td3_skid_steer``)."""
    import matplotlib.pyplot as plt

    from roughnav.plotting import save_figure, use_style

    if "world" not in merged.columns or "timestep" not in merged.columns:
        return []
    use_style()
    fig = plot_env_sweep(merged)
    path = save_figure(fig, out_dir, "fig6_7_8_env_sweep")
    plt.close(fig)
    return [path]


def sweep_table1_runs(merged: pd.DataFrame) -> pd.DataFrame:
    """The environment sweep's Table I numbers per run (world, seed, wall_h, q_max, q_avg,
    loss, converged), in the layout of :func:`table1`."""
    own = merged[(merged["variant"] == "husky_" + merged["world"].astype(str))
                 & merged["metric"].str.startswith("final_")]  # fmt: skip
    if "timestep" in own:
        own = own[own["timestep"].isna()]
    wide = own.assign(metric=own["metric"].str.removeprefix("final_")).pivot_table(
        index=["world", "seed"], columns="metric", values="value"
    )
    wide = wide.reset_index()
    wide["converged"] = wide["converged"].astype(bool)
    return wide
