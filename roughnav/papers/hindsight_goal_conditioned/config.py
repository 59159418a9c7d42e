"""The typed config of hindsight_goal_conditioned, its profiles, the paper's constants and the
typed run parameters; the only module of the paper :mod:`roughnav.registry` imports, so it
imports nothing heavy.

Sources cited in the fields: "Sec." / "Table" / "Fig." are the paper
(papers/hindsight_goal_conditioned.yaml); "Kahn" is Kahn et al.'s generalized computation graphs
(ICRA 2018), whose model the paper adopts, for what the paper leaves unstated. No public code
exists for this paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from roughnav.config import Paper, PaperConfig, TrainParams, param

PAPER_ID = "hindsight_goal_conditioned"
TEST_SEED = 900_000
"""Test drive k resets with seed TEST_SEED + k (fresh terrains no training episode met: a
collection episode of seed s resets with s * 10,000 + its index, below 900,000)."""
WAYPOINT_SEED = 950_000
"""Waypoint run r resets with seed WAYPOINT_SEED + r; its waypoints come from the same seed."""
VALIDATION_SEED = 800_000
"""Terrains for calibrating the roughness thresholds and choosing the planner's goal weight,
never used for a reported number."""
SIZE_M = 20.0
"""Side of the square terrains (m): unstated; ours, room for 8 waypoints at a fifth of the
paper's distances."""
CLASSES = ("smooth", "medium", "rough", "collision")
"""Table I's columns: the measured class of a step, obstacle read as collision."""
CONTROLLERS = ("hindsight", "final_goal", "goal_only")
"""What the waypoint runs compare: the goal-conditioned planner trained by hindsight
relabelling, the same trained on end-of-trajectory goals only (the ablation), and a
controller that steers at the waypoint and ignores the terrain."""


@dataclass(frozen=True)
class HindsightConfig(PaperConfig):
    """A terrain model learned from the IMU, K-shooting MPC, and hindsight goal conditioning."""

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent seeds: each collects its own data and fits its own models",
        "unstated (one run reported); five as rliable recommends; below 90 so that collection "
        "terrains stay below TEST_SEED",
        budget=True,
        at_least=0,
        below=90,
    )
    random_steps: int = param(
        24_000,
        "steps of random driving collected to fit the terrain model (stage 1)",
        "unstated ('a relatively small dataset', Sec. IV); ours: 8,000 s of driving",
        budget=True,
    )
    policy_steps: int = param(
        12_000,
        "steps driven by the stage-1 planner, recorded with poses for hindsight relabelling",
        "unstated (Sec. III-D); ours",
        budget=True,
    )
    fit_steps: int = param(
        8_000,
        "gradient steps of each model fit",
        "Sec. IV: reasonable performance after about 8,000 training steps",
        budget=True,
    )
    batch_size: int = param(32, "minibatch size", "unstated; Kahn: 32", at_least=1)
    learning_rate: float = param(
        5e-4,
        "Adam learning rate of every fit",
        "unstated; Kahn: 1e-4; ours 5e-4, chosen on validation terrains (seeds 800,100-800,103, "
        "4 drives of 120 steps) at quick: the stage-1 planner's smooth share was 0.33, 0.44 "
        "and 0.50 with terrain models fitted at 1e-4, 3e-4 and 5e-4 (seed 0; 0.53 and 0.59 "
        "at 3e-4 and 5e-4 for seed 1; random steering 0.31); at 1e-3 a fit fell to the "
        "majority class",
        above=0,
        at_most=1,
    )
    l2: float = param(
        1e-6,
        "weight of the L2 penalty on the weights (Sec. III-A's lambda)",
        "unstated; ours",
        at_least=0,
    )
    horizon: int = param(
        16,
        "H, the steps the model predicts and the planner plans",
        "Sec. IV: horizons 1 to 16; Kahn: 16; quick 8 (stated as a deviation)",
        budget=True,
        at_least=1,
        at_most=32,
    )
    lstm_size: int = param(
        128, "hidden size of the LSTM", "unstated; Kahn: 128; quick 64", budget=True, at_least=8
    )
    image_width: int = param(
        64,
        "camera image width (pixels)",
        "unstated; Kahn's 64 x 36 grey images",
        budget=True,
        at_least=36,
    )
    image_height: int = param(
        36, "camera image height (pixels)", "unstated; Kahn's 64 x 36", budget=True, at_least=36
    )
    k: int = param(
        256,
        "K, random action sequences scored per planning step",
        "unstated (Sec. III-B); ours; quick 64",
        budget=True,
        at_least=1,
    )
    relabel_bound: int = param(
        16,
        "a relabelled goal lies 1 to this many steps after its sample (Sec. III-D's bound)",
        "Sec. III-D: 'limited to ensure the goal is not excessively far away'; ours: the "
        "horizon (quick 8)",
        budget=True,
        at_least=1,
    )
    goal_data: str = param(
        "both",
        "the drives the goal-conditioned model is fitted on: 'both' (the stage-1 planner's and "
        "the random ones) or 'policy' (the planner's only, as Sec. III-D says)",
        "Sec. III-D explores with the stage-1 policy; ours adds the random drives, on which an "
        "action follows from the goal rather than from the image",
        choices=("both", "policy"),
    )
    goal_weight: float = param(
        2.0,
        "weight of the predicted action distance against the expected class in the goal "
        "planner's score",
        "unstated; ours, chosen on validation terrains (seeds 800,200-800,203, 4 runs of 8 "
        "waypoints, session 16, quick models of seeds 0-2 after stalls became obstacles): "
        "waypoints reached 4.75, 7.5, 7.25, 7.42 and 7.42 of 8 at weights 1, 2, 3, 5 and 10; "
        "2, the smallest on the plateau, gave the most; the goal-only controller reached 7.25. "
        "Sessions 14-15 used 1, fixed before any test run",
        at_least=0,
    )
    physics_hz: float = param(
        240.0,
        "PyBullet physics steps per second (a multiple of the IMU's 60 Hz)",
        "unstated; ours: at 120 Hz the buggy sticks in rough patches and at 60 Hz the IMU "
        "cannot tell the classes apart (measured while building the env)",
        choices=(120.0, 240.0),
    )
    test_drives: int = param(
        10,
        "test drives per seed and policy for Table I, each on a fresh terrain",
        "unstated; ours",
        budget=True,
    )
    test_steps: int = param(
        300,
        "steps of a test drive (100 s), unless it ends in a collision",
        "unstated; ours",
        budget=True,
    )
    waypoint_runs: int = param(
        5,
        "runs of 8 successive waypoints per seed and controller (Fig. 6)",
        "Fig. 6: one run of 8 waypoints shown; ours",
        budget=True,
    )
    waypoints: int = param(
        8, "waypoints per run", "Fig. 6: 8; smoke 2", budget=True, at_least=1, at_most=32
    )

    PROFILES: ClassVar = {
        "smoke": {
            "seeds": (0,),
            "random_steps": 120,
            "policy_steps": 60,
            "fit_steps": 20,
            "horizon": 4,
            "lstm_size": 16,
            "k": 8,
            "relabel_bound": 4,
            "test_drives": 1,
            "test_steps": 20,
            "waypoint_runs": 1,
            "waypoints": 2,
        },
        "quick": {
            "seeds": (0, 1, 2),
            "random_steps": 2_400,
            "policy_steps": 1_200,
            "fit_steps": 1_500,
            "horizon": 8,
            "lstm_size": 64,
            "k": 64,
            "relabel_bound": 8,
            "test_drives": 4,
            "test_steps": 150,
            "waypoint_runs": 3,
        },
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "smooth_on_policy"


@dataclass(frozen=True)
class CollectParams(TrainParams):
    """A collection run: ``total_steps`` of driving, random or by a stage-1 planner."""

    image_width: int
    image_height: int
    physics_hz: float
    horizon: int
    k: int


@dataclass(frozen=True)
class FitParams(TrainParams):
    """A model fit: ``total_steps`` gradient steps; ``relabel`` is how goals are made
    ("" for the terrain model, "hindsight" or "final_goal" for a goal model)."""

    batch_size: int
    learning_rate: float
    l2: float
    horizon: int
    lstm_size: int
    image_width: int
    image_height: int
    relabel: str
    relabel_bound: int
    goal_data: str


@dataclass(frozen=True)
class TestParams(TrainParams):
    """The test stage: Table I drives and waypoint runs (``total_steps`` counts their
    steps, for the progress bar)."""

    physics_hz: float
    image_width: int
    image_height: int
    horizon: int
    k: int
    goal_weight: float
    test_drives: int
    test_steps: int
    waypoint_runs: int
    waypoints: int


PAPER = Paper(
    PAPER_ID,
    "Manderson et al.: self-supervised terrain model, K-shooting MPC, hindsight goals",
    HindsightConfig,
    evaluator=f"roughnav.papers.{PAPER_ID}.evaluate:evaluate_cli",
)
"""This paper's entry in the book (:mod:`roughnav.registry` finds it here)."""
