"""The typed config of a3c_rough_terrain, its profiles, the paper's constants and the typed run
parameters; the only module of the paper :mod:`roughnav.registry` imports, so it imports
nothing heavy.

Sources cited in the fields: "Sec." / "Table" / "Fig." / "eq." are the paper
(papers/a3c_rough_terrain.yaml); "Mnih" is the A3C paper the authors follow (Mnih et al., ICML
2016) for what they leave unstated. No public code exists for this paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from roughnav.config import Paper, PaperConfig, ParameterError, TrainParams, param

PAPER_ID = "a3c_rough_terrain"
TRAIN_SIZE_M = 10.0
"""Side of the training terrains (m): 100 m² (Sec. III-C)."""
TEST_SIZES_M2 = (100, 400)
"""Table I's terrain areas (m²); a square terrain of side sqrt(area)."""
TEST_TRAVERSABILITIES = (0.9, 0.85, 0.8)
"""Table I's traversable fractions."""
CONTROL_PERIOD = 0.2
"""Seconds one primitive action is held (unstated in the paper; ours, the same at every
profile: it is part of the task)."""
STUCK_SECONDS = 5.0
"""Stuck is judged over this long (unstated; ours: long enough for a half turn in place at
0.8 rad/s, 3.9 s)."""
STUCK_RULES = ("slip", "displacement")
"""The env's ways of telling "stuck" (:data:`roughnav.envs.terrain_a3c.STUCK_RULES`)."""
BEARING_ENCODINGS = ("angle", "sincos")
"""How the network reads the orientation's goal bearing: ``angle``, as the env gives it
(bearing / pi, the paper's three angles), or ``sincos``, its sine and cosine (roll, pitch,
sin, cos: a goal behind the robot reads the same on both sides of the +-pi wrap)."""
MAX_STEPS = 600
"""n_m, the steps after which an episode ends as a time-out (Sec. III-C)."""
TEST_SEED = 900_000
"""Test episode k of a condition resets with seed TEST_SEED + k: fresh terrains, disjoint from
every training seed (a worker's env is seeded ``seed * 1000 + rank``, below 900,000 for the
seeds the config accepts, < 900), the same for every policy."""
POLICIES = ("a3c", "heuristic", "random")
"""What the test tables compare: the trained agent, the straight-to-goal heuristic, random."""


def condition_name(size_m2: int, traversability: float) -> str:
    """``100_90``: Table I's cell of ``size_m2`` m² at ``traversability``."""
    return f"{size_m2}_{round(traversability * 100)}"


@dataclass(frozen=True)
class A3cRoughTerrainConfig(PaperConfig):
    """A3C-LSTM navigation of a Jaguar 4x4 over unknown generated rough terrain."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds",
        "unstated (one training reported); five as rliable recommends; below 900 so that no "
        "training terrain's seed is a test terrain's (TEST_SEED)",
        budget=True,
        at_least=0,
        below=900,
    )
    workers: int = param(
        9,
        "asynchronous worker processes per training run, each with its own terrain",
        "Sec. III-C: nine agent threads; quick runs two (this machine has two cores)",
        budget=True,
        at_least=1,
        at_most=64,
    )
    total_steps: int = param(
        4_600_000,
        "environment steps per training run, all workers together",
        "Figs. 5-6: converging near 22,000 episodes; at the converged 208 steps each, 4.6M "
        "steps (a lower bound: earlier episodes are longer)",
        budget=True,
    )
    depth_size: int = param(
        84,
        "side of the square depth image (pixels)",
        "Sec. III-B-3: 84 x 84; quick 32 (stated as a deviation)",
        budget=True,
        at_least=24,
        at_most=128,
    )
    elevation_cells: int = param(
        84,
        "side of the robot-centred elevation map (cells over 4 m)",
        "Sec. III-B-3: 84 x 84; quick 48, the smallest the branch's kernels accept",
        budget=True,
        at_least=48,
        at_most=128,
    )
    lstm_size: int = param(
        256,
        "hidden size of the LSTM",
        "unstated; Mnih's 256; quick 128 (stated as a deviation)",
        budget=True,
        at_least=8,
        at_most=1024,
    )
    t_max: int = param(
        60,
        "steps per update (or to a terminal state)",
        "Sec. III-C; quick 20 (stated as a deviation: three times the updates in a budget of "
        "1 % of the paper's)",
        budget=True,
        at_least=1,
    )
    gamma: float = param(0.99, "discount Gamma (eq. 2)", "Sec. III-C", above=0, below=1)
    entropy_coef: float = param(
        0.01,
        "entropy weight zeta (eq. 1)",
        "Sec. III-C; quick 0 (stated as a deviation, adopted by a validation rule: results/"
        "a3c_rough_terrain/validation/entropy_low; at 0.01 quick's agents ended all but "
        "uniform, 1.384 of 1.386 nats)",
        budget=True,
        at_least=0,
    )
    gae_lambda: float = param(
        1.0,
        "lambda of the policy step's advantage (generalised advantage estimation within a "
        "segment; 1.0 is eq. 2's n-step advantage)",
        "Sec. III-C: eq. 2's n-step returns (1.0)",
        at_least=0,
        at_most=1,
    )
    value_coef: float = param(
        0.5, "weight of the value loss (eq. 3) beside the policy loss", "unstated; Mnih", above=0
    )
    learning_rate: float = param(
        1e-4,
        "RMSprop learning rate",
        "Sec. III-C; quick 7e-4 (stated as a deviation, with t_max 20: at the paper's 1e-4 and "
        "60, 60k steps are 1,000 updates and move no weight far from its initialisation)",
        budget=True,
        above=0,
        at_most=1,
    )
    train_conv: bool = param(
        True,
        "whether the learner trains the depth and elevation conv branches (False: they stay "
        "at their seeded random initialisation, fixed random features)",
        "Sec. III-B trains the whole network; quick False (stated as a deviation: the "
        "branches' features, moved by every update, swamp the goal bearing in 60k steps)",
        budget=True,
    )
    bearing_encoding: str = param(
        "angle",
        "how the network reads the goal bearing: 'angle' (bearing / pi, as the env gives it) "
        "or 'sincos' (its sine and cosine, continuous across the wrap behind the robot)",
        "Sec. III-B-3: the orientation's three angles (the paper's 'angle'); quick 'sincos' "
        "(stated as a deviation, adopted by a validation rule: results/a3c_rough_terrain/"
        "validation/orientation)",
        budget=True,
        choices=BEARING_ENCODINGS,
    )
    orientation_skip: bool = param(
        False,
        "whether the encoded orientation also enters the LSTM directly, beside the conv features",
        "Fig. 2: only through the orientation layer added to the elevation features (False); "
        "quick True (stated as a deviation, with bearing_encoding 'sincos')",
        budget=True,
    )
    rms_alpha: float = param(
        0.99, "RMSprop's decay of its squared-gradient average", "unstated; Mnih", above=0, below=1
    )
    rms_eps: float = param(
        1e-5,
        "RMSprop's epsilon",
        "unstated; ours: 1e-5 keeps RMSprop's steps scale-free (Mnih's 0.1 damps every step "
        "whose gradient RMS is below 0.1, and eq. 4's rewards are small)",
        above=0,
        at_most=1,
    )
    max_grad_norm: float = param(
        40.0, "each worker's gradient norm is clipped to this", "unstated; common A3C practice",
        above=0,
    )  # fmt: skip
    train_traversability: tuple[float, ...] = param(
        (0.7, 0.9),
        "(low, high): every training terrain draws its traversable fraction from this range",
        "Sec. III-C: 70-90 %",
        above=0,
        below=1,
        min_items=2,
    )
    stuck_rule: str = param(
        "slip",
        "how the env tells stuck: 'slip' (over 5 s the commands asked for >= 1 m and the base "
        "travelled under a tenth of it) or 'displacement' (the base ended < 5 cm from where "
        "it was 5 s before)",
        "unstated ('stuck, e.g. on a too-steep hill'); ours: slip; sessions 10-11 used "
        "displacement, which ended 10 of 12 random validation episodes that were turning or "
        "dithering, not stuck",
        choices=STUCK_RULES,
    )
    physics_hz: float = param(
        240.0,
        "PyBullet physics steps per second (the control period stays 0.2 s)",
        "unstated (Gazebo's default 1000 Hz); quick 60 Hz, which buys env steps",
        budget=True,
        at_least=30,
        at_most=1000,
    )
    eval_episodes: int = param(
        100,
        "test episodes per agent and Table I cell (each a fresh terrain)",
        "Sec. IV: 600 terrains over the six cells",
        budget=True,
    )

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "workers": 1,
            "total_steps": 300,
            "depth_size": 32,
            "elevation_cells": 48,
            "lstm_size": 16,
            "physics_hz": 60.0,
            "eval_episodes": 2,
        },
        "quick": {
            "seeds": (0, 1, 2),
            "workers": 2,
            "total_steps": 60_000,
            "depth_size": 32,
            "elevation_cells": 48,
            "lstm_size": 128,
            "t_max": 20,
            "learning_rate": 7e-4,
            "train_conv": False,
            "bearing_encoding": "sincos",
            "orientation_skip": True,
            "entropy_coef": 0.0,
            "physics_hz": 60.0,
            "eval_episodes": 20,
        },
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "success_100_90"

    def validate(self) -> None:
        super().validate()
        low, high, *rest = self.train_traversability
        if rest or not low <= high:
            raise ParameterError("train_traversability", "must be (low, high) with low <= high")


@dataclass(frozen=True)
class A3cRoughTerrainParams(TrainParams):
    """The parameters of one training run (``spec.params``, recorded in its train.json): the
    config's training fields."""

    workers: int
    depth_size: int
    elevation_cells: int
    lstm_size: int
    train_conv: bool
    bearing_encoding: str
    orientation_skip: bool
    t_max: int
    gamma: float
    entropy_coef: float
    gae_lambda: float
    value_coef: float
    learning_rate: float
    rms_alpha: float
    rms_eps: float
    max_grad_norm: float
    train_traversability: tuple[float, float]
    stuck_rule: str
    physics_hz: float


PAPER = Paper(
    PAPER_ID,
    "Zhang et al.: A3C over unknown rough terrain",
    A3cRoughTerrainConfig,
    evaluator=f"roughnav.papers.{PAPER_ID}.evaluate:evaluate_cli",
)
"""This paper's entry in the book (:mod:`roughnav.registry` finds it here)."""
