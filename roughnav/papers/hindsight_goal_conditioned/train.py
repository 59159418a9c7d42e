"""hindsight_goal_conditioned's stages as runs: collect -> fit -> plan -> relabel -> fit -> test.

Per seed:

1. ``random``: drive with random steering, recording frames, actions and measured classes.
2. ``terrain``: fit the terrain model (Sec. III-A) on it; its held-out accuracy per horizon.
3. ``policy``: drive with K-shooting MPC over that model (the stage-1 policy), recording poses.
4. ``hindsight`` and ``final_goal``: fit the goal-conditioned model (Sec. III-E), initialised
   from the terrain model, on goals relabelled from the stage-1 drives -- future steps of the
   same trajectory within a bound (Sec. III-D), or, for the ablation, each trajectory's end.
5. ``test``: Table I drives and waypoint runs (:mod:`.evaluate`).

A run's recorded sources are what its module imports: this one imports neither the analysis
nor the figures, so editing those refits nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import torch

from roughnav.agents.kshooting import random_sequences
from roughnav.envs.offroad import GOAL_RANGE
from roughnav.experiment import Progress, RunSpec
from roughnav.models.terrain import (
    ModelShape,
    TerrainModel,
    action_loss,
    class_loss,
    horizon_accuracy,
)
from roughnav.papers.hindsight_goal_conditioned.config import (
    CollectParams,
    FitParams,
    HindsightConfig,
    TestParams,
)
from roughnav.papers.hindsight_goal_conditioned.data import (
    Recording,
    concatenate,
    final_goals,
    hindsight_goals,
    make_env,
    record,
    relative_goal,
    split_episodes,
    terrain_samples,
    windows,
)
from roughnav.papers.hindsight_goal_conditioned.policies import KEEP, RandomSteering, planner

MODULE = "roughnav.papers.hindsight_goal_conditioned"
DATA_FILE = "data.npz"
MODEL = "model.pt"
FIT_LOG = "fit.csv"
ACCURACY = "accuracy.csv"
DRIVES = "drives.csv"
WAYPOINT_RUNS = "waypoints.csv"
PATHS = "paths.npz"
FRAMES = 4
"""Stacked frames of the state (Sec. III-A: the last four images)."""
HELD_OUT = 0.2
"""Share of a recording's episodes (each its own terrain) held out of a fit, for accuracy."""
RELABELS = ("hindsight", "final_goal")


def run_specs(config: HindsightConfig, root: Path) -> dict[str, list[RunSpec]]:
    """Every stage's run per seed, by stage name; each run needs its upstream stages."""
    collect = CollectParams(
        total_steps=config.random_steps,
        image_width=config.image_width,
        image_height=config.image_height,
        physics_hz=config.physics_hz,
        horizon=config.horizon,
        k=config.k,
    )

    def fit(steps: int, relabel: str) -> FitParams:
        return FitParams(
            total_steps=steps,
            batch_size=config.batch_size,
            learning_rate=config.learning_rate,
            l2=config.l2,
            horizon=config.horizon,
            lstm_size=config.lstm_size,
            image_width=config.image_width,
            image_height=config.image_height,
            relabel=relabel,
            relabel_bound=config.relabel_bound,
            goal_data=config.goal_data,
        )

    waypoint_steps = config.waypoint_runs * 3 * config.waypoints * 40
    test = TestParams(
        total_steps=2 * config.test_drives * config.test_steps + waypoint_steps,
        physics_hz=config.physics_hz,
        image_width=config.image_width,
        image_height=config.image_height,
        horizon=config.horizon,
        k=config.k,
        goal_weight=config.goal_weight,
        test_drives=config.test_drives,
        test_steps=config.test_steps,
        waypoint_runs=config.waypoint_runs,
        waypoints=config.waypoints,
    )
    out: dict[str, list[RunSpec]] = {s: [] for s in ("random", "terrain", "policy", *RELABELS)}
    out["test"] = []
    for seed in config.seeds:
        random = RunSpec(
            "random", seed, collect, root, f"{MODULE}.train:collect_random", artifacts=(DATA_FILE,)
        )
        terrain = RunSpec(
            "terrain",
            seed,
            fit(config.fit_steps, ""),
            root,
            f"{MODULE}.train:fit_terrain",
            artifacts=(MODEL, FIT_LOG, ACCURACY),
            needs=(random,),
        )
        policy_params = CollectParams(**{**collect.__dict__, "total_steps": config.policy_steps})
        policy = RunSpec(
            "policy",
            seed,
            policy_params,
            root,
            f"{MODULE}.train:collect_policy",
            artifacts=(DATA_FILE,),
            needs=(terrain,),
        )
        goals = [
            RunSpec(
                relabel,
                seed,
                fit(config.fit_steps, relabel),
                root,
                f"{MODULE}.train:fit_goal",
                artifacts=(MODEL, FIT_LOG, ACCURACY),
                needs=(terrain, random, policy),
            )
            for relabel in RELABELS
        ]
        tests = RunSpec(
            "test",
            seed,
            test,
            root,
            f"{MODULE}.evaluate:test_stage",
            artifacts=(DRIVES, WAYPOINT_RUNS, PATHS),
            needs=(terrain, *goals),
        )
        for name, spec in zip(
            ("random", "terrain", "policy", *RELABELS, "test"),
            (random, terrain, policy, *goals, tests),
            strict=True,
        ):
            out[name].append(spec)
    return out


def collection_seed(seed: int, policy: bool) -> int:
    """Reset seed of a collection run's first episode (episode e adds e): disjoint between
    seeds, between the two collections, and from the test terrains."""
    return seed * 10_000 + (5_000 if policy else 0)


# -- stage 1 and 3: collect -----------------------------------------------------------------


def collect_random(spec: RunSpec, out: Path, progress: Progress) -> dict[str, Any]:
    """Random steering for ``total_steps`` steps."""
    p: CollectParams = spec.params  # type: ignore[assignment]
    env = make_env(p.image_width, p.image_height, p.physics_hz)
    policy = RandomSteering(spec.seed)
    rec = record(env, policy.act, p.total_steps, collection_seed(spec.seed, False), progress)
    env.close()
    rec.save(out / DATA_FILE)
    return _recording_summary(rec)


def collect_policy(spec: RunSpec, out: Path, progress: Progress) -> dict[str, Any]:
    """The stage-1 planner (K-shooting MPC over the terrain model) for ``total_steps``."""
    p: CollectParams = spec.params  # type: ignore[assignment]
    model = TerrainModel.load(spec.needs[0].artifact(MODEL))
    mpc = planner(model, p.k, 0.0, spec.seed)
    env = make_env(p.image_width, p.image_height, p.physics_hz)
    rec = record(env, mpc.act, p.total_steps, collection_seed(spec.seed, True), progress)
    env.close()
    rec.save(out / DATA_FILE)
    return _recording_summary(rec)


def _recording_summary(rec: Recording) -> dict[str, Any]:
    shares = np.bincount(rec.labels, minlength=4) / max(len(rec), 1)
    return {
        "steps": len(rec),
        "episodes": int(rec.episode.max()) + 1 if len(rec) else 0,
        "label_shares": [round(float(s), 4) for s in shares],
    }


# -- stage 2 and 4: fit ---------------------------------------------------------------------


def model_shape(p: FitParams, goal: bool) -> ModelShape:
    return ModelShape(
        frames=FRAMES,
        height=p.image_height,
        width=p.image_width,
        horizon=p.horizon,
        lstm=p.lstm_size,
        goal=goal,
    )


def fit_terrain(spec: RunSpec, out: Path, progress: Progress) -> dict[str, Any]:
    """Sec. III-A: the class cross-entropy with an L2 penalty, Adam, minibatches drawn
    uniformly from the fit episodes' windows; then the accuracy per horizon step on the
    held-out episodes (terrains the fit never saw)."""
    p: FitParams = spec.params  # type: ignore[assignment]
    rec = Recording.load(spec.needs[0].artifact(DATA_FILE))
    torch.manual_seed(spec.seed)
    rng = np.random.default_rng(spec.seed)
    model = TerrainModel(model_shape(p, goal=False))
    fit_mask, held_mask = split_episodes(rec, HELD_OUT)
    starts = terrain_samples(rec, p.horizon)
    fit_starts, held_starts = starts[fit_mask[starts]], starts[held_mask[starts]]
    optimiser = torch.optim.Adam(model.parameters(), lr=p.learning_rate)
    log = []
    model.train()
    for step in range(p.total_steps):
        batch = fit_starts[rng.integers(len(fit_starts), size=p.batch_size)]
        actions, labels = windows(rec, batch, p.horizon)
        logits, _ = model(torch.as_tensor(rec.stacks(batch, FRAMES)), torch.as_tensor(actions))
        loss = class_loss(logits, torch.as_tensor(labels), model, p.l2)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        log.append({"step": step + 1, "loss": loss.item()})
        progress(1)
    model.eval()
    model.save(out / MODEL)
    pd.DataFrame(log).to_csv(out / FIT_LOG, index=False)
    accuracy = held_out_accuracy(model, rec, held_starts, fit_starts, p.horizon)
    accuracy.to_csv(out / ACCURACY, index=False)
    return {
        "held_out_windows": len(held_starts),
        "accuracy_h1": float(accuracy["accuracy"].iloc[0]),
    }


@torch.no_grad()
def held_out_accuracy(
    model: TerrainModel, rec: Recording, held: np.ndarray, fit: np.ndarray, horizon: int
) -> pd.DataFrame:
    """Accuracy of the most likely class at each horizon step on the held-out windows, beside
    the accuracy of always guessing the fit windows' most common label (a floor)."""
    actions, labels = windows(rec, held, horizon)
    chunks = []
    for chunk in np.array_split(np.arange(len(held)), max(1, len(held) // 256)):
        goal = torch.zeros(len(chunk), 2) if model.shape.goal else None
        logits, _ = model(
            torch.as_tensor(rec.stacks(held[chunk], FRAMES)), torch.as_tensor(actions[chunk]), goal
        )
        chunks.append(logits)
    accuracy = (
        horizon_accuracy(torch.cat(chunks), torch.as_tensor(labels))
        if len(held)
        else [np.nan] * horizon
    )
    _, fit_labels = windows(rec, fit, horizon)
    common = int(np.bincount(fit_labels.ravel(), minlength=4).argmax()) if len(fit) else 0
    return pd.DataFrame(
        {
            "horizon": np.arange(1, horizon + 1),
            "accuracy": accuracy,
            "majority_floor": (labels == common).mean(0) if len(held) else np.nan,
            "windows": len(held),
        }
    )


def fit_goal(spec: RunSpec, out: Path, progress: Progress) -> dict[str, Any]:
    """Sec. III-D, E: the goal-conditioned model, its conv, LSTM and class head initialised
    from the terrain model; each minibatch draws sample steps from the stage-1 drives (and
    the random ones, with ``goal_data`` "both"; each recording's last fifth of episodes held
    out), a goal for each (``relabel``: a future step within ``relabel_bound``, or the
    trajectory's end) and the recorded H actions from there; the loss is the class
    cross-entropy on the recorded actions plus the squared error of the goal head's predicted
    actions against them."""
    p: FitParams = spec.params  # type: ignore[assignment]
    terrain_run, random_run, policy_run = spec.needs
    recs = [Recording.load(policy_run.artifact(DATA_FILE))]
    if p.goal_data == "both":
        recs.insert(0, Recording.load(random_run.artifact(DATA_FILE)))
    masks = [split_episodes(r, HELD_OUT) for r in recs]
    rec = concatenate(recs)
    fit_mask = np.concatenate([m[0] for m in masks])
    held_mask = np.concatenate([m[1] for m in masks])
    torch.manual_seed(spec.seed)
    rng = np.random.default_rng(spec.seed + 7)
    model = TerrainModel(model_shape(p, goal=True))
    base = TerrainModel.load(terrain_run.artifact(MODEL)).state_dict()
    model.load_state_dict(base, strict=False)
    starts = terrain_samples(rec, p.horizon)
    fit_starts, held_starts = starts[fit_mask[starts]], starts[held_mask[starts]]
    optimiser = torch.optim.Adam(model.parameters(), lr=p.learning_rate)
    log = []
    model.train()
    for step in range(p.total_steps):
        batch = fit_starts[rng.integers(len(fit_starts), size=p.batch_size)]
        images, goal, recorded, labels = goal_batch(rec, batch, p, rng)
        state = model.encode(images, goal)
        logits, _ = model.predict(state, torch.as_tensor(recorded))
        loss_c = class_loss(logits, torch.as_tensor(labels), model, p.l2)
        loss_d = action_loss(model.recorded_actions(state), torch.as_tensor(recorded))
        loss = loss_c + loss_d
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        log.append({"step": step + 1, "loss": loss.item(), "action_loss": loss_d.item()})
        progress(1)
    model.eval()
    model.save(out / MODEL)
    pd.DataFrame(log).to_csv(out / FIT_LOG, index=False)
    ranking = held_out_ranking(model, rec, held_starts, p, np.random.default_rng(spec.seed + 9))
    ranking.to_csv(out / ACCURACY, index=False)
    return {"held_out_windows": len(held_starts), "ranking": float(ranking["ranked_first"].iloc[0])}


def goal_batch(
    rec: Recording, batch: np.ndarray, p: FitParams, rng: np.random.Generator
) -> tuple[torch.Tensor, torch.Tensor, np.ndarray, np.ndarray]:
    """Images, relabelled goals, recorded actions and labels of sample steps ``batch``
    (a sample whose goal would be itself is given its next step's goal)."""
    if p.relabel == "hindsight":
        goal_steps = hindsight_goals(rec, batch, p.relabel_bound, rng)
    else:
        goal_steps = final_goals(rec, batch)
    goal_steps = np.maximum(goal_steps, np.minimum(batch + 1, len(rec) - 1))
    goal = relative_goal(rec.poses[batch], rec.poses[goal_steps, :2], GOAL_RANGE)
    recorded, labels = windows(rec, batch, p.horizon)
    return torch.as_tensor(rec.stacks(batch, FRAMES)), torch.as_tensor(goal), recorded, labels


@torch.no_grad()
def held_out_ranking(
    model: TerrainModel, rec: Recording, held: np.ndarray, p: FitParams, rng: np.random.Generator
) -> pd.DataFrame:
    """On held-out drives with hindsight goals (whatever the model was fitted on): how often
    the recorded sequence gets the smallest predicted distance among itself and 15 random
    sequences drawn as the planner draws them (chance: 1/16), with its true goal and with that
    goal mirrored left for right. A model that uses the goal ranks the recorded sequence first
    less often when the goal is mirrored; one that predicts the driver from the images alone
    does not."""
    if len(held) == 0:
        return pd.DataFrame(
            {
                "ranked_first": [np.nan],
                "ranked_first_mirrored_goal": [np.nan],
                "chance": [1 / 16],
                "windows": [0],
            }
        )
    hp = FitParams(**{**p.__dict__, "relabel": "hindsight"})
    picks = held[rng.integers(len(held), size=min(len(held), 256))]
    images, goal, recorded, _ = goal_batch(rec, picks, hp, rng)
    wins = np.zeros(2)
    mirror = torch.tensor([1.0, -1.0])
    for b in range(len(picks)):
        seqs = np.concatenate([recorded[b : b + 1], random_sequences(rng, 15, p.horizon, KEEP)])
        for k, g in enumerate((goal[b : b + 1], goal[b : b + 1] * mirror)):
            _, distance = model.predict(
                model.encode(images[b : b + 1], g), torch.as_tensor(seqs, dtype=torch.float32)
            )
            assert distance is not None
            wins[k] += int(distance.sum(1).argmin()) == 0
    return pd.DataFrame(
        {
            "ranked_first": [wins[0] / len(picks)],
            "ranked_first_mirrored_goal": [wins[1] / len(picks)],
            "chance": [1 / 16],
            "windows": [len(picks)],
        }
    )
