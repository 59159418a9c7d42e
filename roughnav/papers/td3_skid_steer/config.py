"""The typed config of td3_skid_steer, its profiles, the paper's constants and the typed run
parameters; the only module of the paper :mod:`roughnav.registry` imports, so it imports
nothing heavy.

Sources cited in the fields: "Sec." / "Table" / "Fig." / "eq." are the paper
(papers/td3_skid_steer.yaml); "Cimurs" is the public code of the method it applies
(reiniscimurs/DRL-robot-navigation, ``TD3/train_velodyne_td3.py`` and ``velodyne_env.py``),
for what the paper leaves unstated.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from roughnav.config import (
    SEED_BOUNDS,
    Paper,
    PaperConfig,
    ParameterError,
    TrainParams,
    device_param,
    param,
)

PAPER_ID = "td3_skid_steer"
WORLDS = ("A", "B", "C")
ROBOTS = ("husky", "diffdrive")
"""``husky``: the skid-steer under PyBullet contact (the paper); ``diffdrive``: the same body
with ideal differential-drive kinematics (the comparison the paper argues, Sec. III-A)."""
NEAR_GOAL = 1.0
"""The pause-near-goal metric counts the time spent within this distance of the goal (m)."""
Q_STATS_FILE = "q_stats.csv"
"""A run's Q statistics, one row per training iteration (an artifact beside its model)."""


def variant_name(world: str, robot: str) -> str:
    """``husky_B``, ``diffdrive_B``, ...: a run's folder name under agents/."""
    return f"{robot}_{world}"


@dataclass(frozen=True)
class Td3SkidSteerConfig(PaperConfig):
    """TD3 goal-driven navigation of a skid-steering Husky in environments A, B and C."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds",
        "unstated (one run per environment); five as rliable recommends",
        budget=True,
        **SEED_BOUNDS,
    )
    train_worlds: tuple[str, ...] = param(
        WORLDS,
        "environments trained in (each its own agents)",
        "Sec. V, Table I: A, B and C; quick trains in B only (the transfer model)",
        budget=True,
        choices=WORLDS,
    )
    compare_robots: tuple[str, ...] = param(
        ROBOTS,
        "robots trained in B beside the Husky for the skid-steer analysis (when B is trained)",
        "issue: the Husky against an ideal differential drive, same task and budget",
        budget=True,
        choices=ROBOTS,
        min_items=0,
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
    learning_rate: float = param(
        1e-3, "Adam learning rate, actor and critics", "Cimurs", above=0, at_most=1
    )
    gamma: float = param(
        0.97,
        "discount factor",
        "deviation: Cimurs uses 0.99999; with eq. 11 any gamma above 0.97 makes stopping "
        "short of the goal worth more than arriving (see the notebook); 0.97 is the break-even",
        above=0,
        below=1,
    )
    tau: float = param(0.005, "soft target-update rate", "Cimurs", above=0, at_most=1)
    policy_noise: float = param(0.2, "target policy smoothing noise std", "Cimurs", at_least=0)
    noise_clip: float = param(0.5, "target policy smoothing noise clip", "Cimurs", at_least=0)
    policy_delay: int = param(2, "critic updates per actor update", "Cimurs", at_least=1)
    batch_size: int = param(
        40, "minibatch size", "Cimurs; quick doubles it with half the gradient steps", budget=True
    )
    gradient_ratio: float = param(
        1.0,
        "gradient steps per environment step (after each episode, ratio x its length)",
        "Cimurs: 1 (as many as the episode had steps); quick halves them",
        budget=True,
        above=0,
        at_most=4,
    )
    n_steps: int = param(
        1,
        "steps of reward summed in each TD target (n-step returns, SB3's NStepReplayBuffer)",
        "Cimurs: 1; quick sums 3 (deviation 6)",
        budget=True,
    )
    buffer_size: int = param(1_000_000, "replay buffer capacity", "Cimurs", at_least=1)
    learning_starts: int = param(
        500, "random-policy steps before learning", "unstated; our choice (one episode)", at_least=0
    )
    random_near_obstacle: bool = param(
        True,
        "now and then reverse with a random turn for 8-15 steps when an obstacle is close ahead",
        "Cimurs' random_near_obstacle (p 0.15, front lasers, 0.25 m beyond the collision distance)",
    )
    expl_noise_start: float = param(
        1.0, "exploration noise std at the start", "Cimurs", at_least=0, at_most=2
    )
    expl_noise_end: float = param(
        0.1, "exploration noise std after the decay", "Cimurs", at_least=0, at_most=2
    )
    expl_decay_steps: int = param(
        500_000,
        "steps over which the exploration noise decays linearly",
        "Cimurs; quick decays over half of its run",
        budget=True,
    )
    goal_sigma_start: float = param(
        1.5,
        "sigma of the goal Gaussian around the start, first episode (m)",
        "unstated; ours",
        above=0,
    )
    goal_sigma_end: float = param(
        3.5, "sigma of the goal Gaussian once the curriculum is over (m); also the test goals",
        "unstated; ours (Cimurs' goals are up to ~10 m away in a 10 x 10 m world)",
        above=0,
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
        at_least=10,
        at_most=1000,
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
            "seeds": (0, 1, 2),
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
    HEADLINE_CLAIM: ClassVar[str] = "transfer_success_B"

    def validate(self) -> None:
        super().validate()
        if not self.goal_sigma_start <= self.goal_sigma_end:
            raise ParameterError("goal_sigma_start", "must be in (0, goal_sigma_end]")
        if not self.expl_noise_end <= self.expl_noise_start:
            raise ParameterError("expl_noise_end", "must be in [0, expl_noise_start]")


@dataclass(frozen=True)
class Td3SkidSteerParams(TrainParams):
    """The parameters of one training run (``spec.params``, recorded in its train.json): the
    config's training fields, the goal spread as (start, end) and the run's world and robot."""

    net_arch: tuple[int, ...]
    learning_rate: float
    gamma: float
    tau: float
    policy_noise: float
    noise_clip: float
    policy_delay: int
    batch_size: int
    gradient_ratio: float
    n_steps: int
    buffer_size: int
    learning_starts: int
    random_near_obstacle: bool
    expl_noise_start: float
    expl_noise_end: float
    expl_decay_steps: int
    goal_sigma: tuple[float, float]
    """(sigma of the first episode's goals, sigma once the curriculum is over), in m."""
    curriculum_episodes: int
    physics_hz: float
    device: str
    world: str
    """``A``, ``B`` or ``C``: the environment trained in."""
    robot: str
    """``husky`` or ``diffdrive`` (:data:`ROBOTS`)."""


PAPER = Paper(
    PAPER_ID,
    "Júnior et al.: TD3 on a skid-steering Husky in three environment scales",
    Td3SkidSteerConfig,
    evaluator=f"roughnav.papers.{PAPER_ID}.evaluate:evaluate_cli",
    sweep_plotter=f"roughnav.papers.{PAPER_ID}.figures:sweep_figures",
)
"""This paper's entry in the book (:mod:`roughnav.registry` finds it here)."""
