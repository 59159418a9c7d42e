"""The config of dqn_object_search, its constants and the typed parameters of one run.

Sources cited in the fields: "Sec." / "Table" / "Fig." / "eq." are the paper
(papers/dqn_object_search.yaml); "SB2" is the DQN class of Stable Baselines 2, whose defaults
the paper says it kept; "ROBOTIS" is the TurtleBot3 machine-learning package whose stage
reward the paper uses. Light on purpose: :mod:`roughnav.registry` imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from roughnav.config import (
    SEED_BOUNDS,
    Paper,
    PaperConfig,
    ParameterError,
    TrainParams,
    device_param,
    param,
)

if TYPE_CHECKING:
    from roughnav.envs.object_search import SearchReading

PAPER_ID = "dqn_object_search"
AGENTS = ("dqn", "ddqn")
"""``dqn``: SB3's DQN target (max over the target network); ``ddqn``: Double DQN (eq. 3)."""
ENV_ID = "roughnav/ObjectSearch-v0"
EVAL_ENVS = ("search",)
"""The worlds ``roughnav evaluate dqn_object_search --env`` accepts: the search arena."""
DETECTORS = ("geometric", "pixel")
"""The object detectors of the search env: the geometric stand-in and the pixel detector."""
STEP_LIMITS = ("episode", "target")
SPAWNS = ("arena", "box", "near")
REWARDS = ("paper", "robotis1", "robotis4")
"""The choices of the reading fields (:class:`roughnav.envs.object_search.SearchReading`, which
checks the same; repeated here because this module must not import the env)."""


NOT_SETUP = ("seeds", "device", "detector_views", "oracle_episodes")
"""Config fields that are not the paper's setup (it trains one agent of each kind; the views
check our own detector), so a profile that changes them deviates from nothing it states."""


@dataclass(frozen=True)
class DqnObjectSearchConfig(PaperConfig):
    """DQN vs Double DQN searching for and reaching a target object (Lee & Yusuf 2022)."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds, each training both agents",
        "unstated in the paper (one run per agent); five as rliable recommends",
        budget=True,
        **SEED_BOUNDS,
    )
    total_steps: int = param(150_000, "training steps per agent", "Table 2", budget=True)
    gamma: float = param(0.99, "discount factor", "Table 2; Figs. 14/17 sweep it", above=0, below=1)
    learning_rate: float = param(5e-4, "Adam learning rate", "Table 2", above=0, at_most=1)
    buffer_size: int = param(1_000_000, "replay buffer capacity", "Table 2", at_least=1)
    batch_size: int = param(64, "minibatch size", "Table 2", at_least=1)
    exploration_initial_eps: float = param(1.0, "initial epsilon", "Table 2", at_least=0, at_most=1)
    exploration_final_eps: float = param(0.02, "final epsilon", "Table 2", at_least=0, at_most=1)
    exploration_fraction: float = param(
        0.1,
        "share of training over which epsilon anneals linearly",
        "Table 2 'epsilon annealing factor 0.1', read as SB2's exploration_fraction",
        above=0,
        at_most=1,
    )
    target_update_interval: int = param(
        500, "steps between target-network copies", "Table 2", at_least=1
    )
    net_arch: tuple[int, ...] = param(
        (64, 64),
        "hidden layers of the Q-network",
        "Sec. 3.6: SB2's default MLP, 2 x 64",
        at_least=1,
    )
    dueling: bool = param(
        False,
        "a dueling head: Q = V + A - mean A, value and advantage each from its own hidden layers",
        "SB2's DQN default (dueling=True), which the paper kept (Sec. 3.6); ours a plain MLP, "
        "deviation 5 (roughnav.agents.dqn.DuelingDQNPolicy)",
    )
    learning_starts: int = param(
        1000, "random-policy steps before learning", "SB2 default", at_least=0
    )
    train_freq: int = param(1, "environment steps per gradient step", "SB2 default", at_least=1)
    detector_noise: float = param(
        0.05,
        "std of the geometric detector's confidence noise",
        "unstated (the paper's SSD detector has its own errors); our choice",
        at_least=0,
        at_most=1,
    )
    step_limit: str = param(
        "target",
        "where the 100-step limit counts from: the episode start, or the last can reached",
        "Sec. 4: an episode ends when the robot 'does not reach the target object location "
        "within 100 time-step limits' and after a target it 'will continue from the last "
        "state'; the oracle ceilings (section 2) rule out 'episode' at 0.36 s",
        choices=STEP_LIMITS,
    )
    target_spawn: str = param(
        "arena",
        "where a new can is drawn: the free arena, a +-2 m box around the origin, or within "
        "2 m of the robot (each at least 1 m from it)",
        "Sec. 4 'random location'; 'box' is ROBOTIS stage 4's extent; 'near' our bound",
        choices=SPAWNS,
    )
    keep_target: bool = param(
        False,
        "the can stays where it was across a reset (a new one only when reached)",
        "unstated in the paper; ROBOTIS keeps its goal across the collision reset",
    )
    control_dt: float = param(
        0.36,
        "seconds per step",
        "unstated; 15 h for 150,000 steps (Sec. 4) is 0.36 s; ROBOTIS steps at the laser's 5 Hz "
        "(0.2 s)",
        above=0,
        at_most=1,
    )
    reward_constants: str = param(
        "paper",
        "collision / arrival / near-obstacle constants: the paper's +-100, or ROBOTIS stage 1 "
        "(+-200) or stage 4 (-500 / +1000, -5 within 0.5 m of an obstacle)",
        "Sec. 3.4 (3); ROBOTIS turtlebot3_dqn environment_stage_1/4",
        choices=REWARDS,
    )
    reward_scale: float = param(
        0.01,
        "factor on the rewards in the TD targets (the Q-values are in scaled units)",
        "ours, not the paper's (1): chosen on validation seeds 100-102 among 1, 0.01, time-outs "
        "as terminal and lr 1e-4 (issue #18; the `learner` sweep shows 1 beside it)",
        above=0,
    )
    timeouts_terminal: bool = param(
        False,
        "store a time-out as terminal (no bootstrap), as Stable Baselines 2 did",
        "SB2's DQN stores done = True at a time-out; SB3 bootstraps it (our default)",
    )
    oracle_episodes: int = param(
        100,
        "episodes per reading and scripted searcher of the oracle ceilings",
        "issue #18: an oracle under each candidate reading; quick 40, for the book's budget",
        budget=True,
    )
    evaluations: int = param(5, "independent test runs per agent", "Sec. 4, Table 3", at_least=2)
    eval_episodes: int = param(
        100, "episodes per test run", "Sec. 4: 100 test episodes", budget=True
    )
    detector_views: int = param(
        300,
        "random camera views on which the pixel and geometric detectors are compared",
        "issue: a few hundred views",
        budget=True,
    )
    device: str = device_param()

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "total_steps": 1500,
            "eval_episodes": 5,
            "detector_views": 20,
            "oracle_episodes": 2,
        },
        "quick": {"seeds": (0, 1, 2), "total_steps": 60_000, "oracle_episodes": 40},
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "goals_ddqn"

    def validate(self) -> None:
        super().validate()
        if not self.exploration_final_eps <= self.exploration_initial_eps:
            raise ParameterError(
                "exploration_final_eps", "need 0 <= final <= initial <= 1 (epsilon)"
            )


@dataclass(frozen=True)
class DqnParams(TrainParams):
    """What one training run of an agent gets (``total_steps`` from :class:`TrainParams`):
    the config's learner and detector fields, and which agent (:data:`AGENTS`) it is."""

    agent: str
    gamma: float
    learning_rate: float
    buffer_size: int
    batch_size: int
    exploration_initial_eps: float
    exploration_final_eps: float
    exploration_fraction: float
    target_update_interval: int
    net_arch: tuple[int, ...]
    dueling: bool
    learning_starts: int
    train_freq: int
    detector_noise: float
    step_limit: str
    target_spawn: str
    keep_target: bool
    control_dt: float
    reward_constants: str
    reward_scale: float
    timeouts_terminal: bool
    device: str

    def reading(self) -> SearchReading:
        """The env's reading of the episode rules under these parameters."""
        return reading_of(self)

    @classmethod
    def of(cls, config: DqnObjectSearchConfig, agent: str) -> DqnParams:
        """The parameters of ``agent``'s runs under ``config``."""
        return cls(
            total_steps=config.total_steps,
            agent=agent,
            gamma=config.gamma,
            learning_rate=config.learning_rate,
            buffer_size=config.buffer_size,
            batch_size=config.batch_size,
            exploration_initial_eps=config.exploration_initial_eps,
            exploration_final_eps=config.exploration_final_eps,
            exploration_fraction=config.exploration_fraction,
            target_update_interval=config.target_update_interval,
            net_arch=tuple(config.net_arch),
            dueling=config.dueling,
            learning_starts=config.learning_starts,
            train_freq=config.train_freq,
            detector_noise=config.detector_noise,
            step_limit=config.step_limit,
            target_spawn=config.target_spawn,
            keep_target=config.keep_target,
            control_dt=config.control_dt,
            reward_constants=config.reward_constants,
            reward_scale=config.reward_scale,
            timeouts_terminal=config.timeouts_terminal,
            device=config.device,
        )


@dataclass(frozen=True)
class OracleParams(TrainParams):
    """What the oracle-ceiling run gets: ``total_steps`` is its episodes, all readings and
    searchers together (the unit of its progress bar)."""

    episodes: int
    detector_noise: float


def reading_of(values: Any) -> SearchReading:
    """The :class:`~roughnav.envs.object_search.SearchReading` of a config or params object
    (anything with the five reading fields)."""
    # the env pulls in PyBullet, and this module stays light (the registry imports it)
    from roughnav.envs.object_search import SearchReading

    return SearchReading(
        step_limit=values.step_limit,
        spawn=values.target_spawn,
        keep_target=values.keep_target,
        control_dt=values.control_dt,
        reward=values.reward_constants,
    )


PAPER = Paper(
    PAPER_ID,
    "Lee & Yusuf: DQN vs Double DQN searching for and reaching a target object",
    DqnObjectSearchConfig,
    evaluator=f"roughnav.papers.{PAPER_ID}.evaluate:evaluate_cli",
    sweep_plotter=f"roughnav.papers.{PAPER_ID}.figures:sweep_figures",
)
"""This paper's entry in the book (:mod:`roughnav.registry` finds it here)."""
