"""Yuan, "Mapless Navigation Using Deep-RL Algorithms": the typed config, its profiles, the
paper's names and the typed run parameters.

Sources cited in the fields: "Sec." / "Fig." are the paper (papers/ddpg_mapless.yaml); "code"
is the authors' public repository (lyuheng/650project: src/ddpg_stage_1.py,
src/environment.py); "Tai" is Tai, Paolo and Liu, IROS 2017, whose network the paper says it
reuses. The registry imports this module, so it imports only light things.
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

PAPER_ID = "ddpg_mapless"
VARIANTS = ("curriculum", "scratch")
"""``curriculum``: stage (a) then (b), as the paper; ``scratch``: (b) only, same total steps."""
EVAL_WORLDS = ("b", "unseen1", "unseen2")
"""The worlds every agent is evaluated in (section 3 of the notebook)."""
CLI_WORLDS = ("a", *EVAL_WORLDS, "moving")
"""The worlds ``roughnav evaluate ddpg_mapless --env`` accepts."""
TEST_FLOOR_VARIANT = "curriculum, test floor"
"""The curriculum agents evaluated in the authors' test mode (only where trained without it)."""


@dataclass(frozen=True)
class DdpgMaplessConfig(PaperConfig):
    """DDPG mapless navigation with a two-stage curriculum (Yuan; Tai et al. 2017)."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds",
        "unstated in the paper (no seed or trial count); five as rliable recommends",
        budget=True,
        **SEED_BOUNDS,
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
        above=0,
        at_most=1,
    )
    gamma: float = param(0.99, "discount factor", "code", above=0, below=1)
    tau: float = param(
        0.001,
        "soft target-update rate",
        "code; quick uses 0.005 (SB3's default) with the shorter run, a stated deviation",
        budget=True,
        above=0,
        at_most=1,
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
    buffer_size: int = param(100_000, "replay buffer capacity", "code", at_least=1)
    learning_starts: int = param(
        1000,
        "random-policy steps before learning",
        "unstated; our choice (SB3 default 100)",
        at_least=0,
    )
    noise_sigma_start: float = param(
        1.0,
        "exploration noise std at the start (normalised action units)",
        "code: var = 1; quick starts at 0.5, a stated deviation",
        budget=True,
        above=0,
        at_most=2,
    )
    noise_sigma_end: float = param(
        0.1,
        "exploration noise std at the end of training",
        "code: x0.9999 every 5 steps after 50k steps, 0.135 at 150k",
        above=0,
        at_most=2,
    )
    noise_hold_fraction: float = param(
        1 / 3,
        "share of training before the noise starts to decay",
        "code: 50k of 150k steps",
        at_least=0,
        below=1,
    )
    arrive_distance: float = param(
        0.2, "c_d, the target radius while training (m)", "code: training threshold", above=0
    )
    eval_arrive_distance: float = param(
        0.5,
        "the target radius when evaluating (m)",
        "code: environment.py sets threshold_arrive = 0.5 when not training",
        above=0,
    )
    test_min_speed: float = param(
        0.05,
        "floor on the linear command in the extra 'authors' test mode' evaluation (m/s)",
        "code: ddpg_stage_1.py testing mode raises a[0] below 0.1 to 0.1; the env halves it",
        at_least=0,
        below=0.5,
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
            "seeds": (0, 1, 2),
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
        if not self.noise_sigma_end <= self.noise_sigma_start:
            raise ParameterError("noise_sigma_end", "must be in (0, noise_sigma_start]")

    @property
    def robot_min_speed(self) -> float:
        """The robot's smallest forward speed in training and evaluation (m/s)."""
        return self.test_min_speed if self.speed_floor == "always" else 0.0


@dataclass(frozen=True)
class DdpgMaplessParams(TrainParams):
    """What one training run of :func:`roughnav.papers.ddpg_mapless.train.train` is given
    (``total_steps``, the sum of the stages' steps, is what its progress counts)."""

    stages: tuple[tuple[str, int], ...]
    """(world, steps) in the order trained: ``(("a", n_a), (b, n_b))`` or ``((b, n),)``."""
    net_arch: tuple[int, ...]
    learning_rate: float
    gamma: float
    tau: float
    batch_size: int
    train_freq: int
    min_speed: float
    """The robot's speed floor in training, and so in every evaluation of the agent (m/s)."""
    buffer_size: int
    learning_starts: int
    noise_sigma_start: float
    noise_sigma_end: float
    noise_hold_fraction: float
    arrive_distance: float
    device: str


PAPER = Paper(
    PAPER_ID,
    "Yuan: DDPG mapless navigation with a curriculum and an RRT* baseline",
    DdpgMaplessConfig,
    evaluator=f"roughnav.papers.{PAPER_ID}.evaluate:evaluate_cli",
    sweep_plotter=f"roughnav.papers.{PAPER_ID}.figures:sweep_figures",
)
"""This paper's entry in the book (:mod:`roughnav.registry` finds it here)."""
