"""hindsight_goal_conditioned: the recording's samples, the hindsight sampler, relative goals,
the planners' scores, the test drives and the config."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import torch

from roughnav import registry
from roughnav.config import ParameterError
from roughnav.models.terrain import ModelShape, TerrainModel
from roughnav.papers.hindsight_goal_conditioned import analysis
from roughnav.papers.hindsight_goal_conditioned.data import (
    Recording,
    final_goals,
    hindsight_goals,
    relative_goal,
    split_episodes,
    terrain_samples,
    windows,
)
from roughnav.papers.hindsight_goal_conditioned.evaluate import ending
from roughnav.papers.hindsight_goal_conditioned.policies import (
    KEEP,
    GoalOnly,
    RandomSteering,
    TerrainScorer,
)


def recording(episodes: list[int]) -> Recording:
    n = len(episodes)
    ep = np.array(episodes, np.int32)
    first = np.r_[True, ep[1:] != ep[:-1]]
    return Recording(
        frames=np.arange(n, dtype=np.uint8)[:, None, None].repeat(2, 1).repeat(3, 2),
        first=first,
        actions=np.linspace(-1, 1, n).astype(np.float32),
        labels=(np.arange(n) % 4).astype(np.int8),
        true_class=np.zeros(n, np.int8),
        rms=np.zeros(n, np.float32),
        poses=np.stack([np.arange(n), np.zeros(n), np.zeros(n)], 1).astype(np.float32),
        episode=ep,
    )


EPISODES = [0] * 6 + [1] * 3 + [2] * 7


def test_hindsight_goals_lie_in_the_samples_future_of_the_same_episode_within_the_bound():
    rec = recording(EPISODES)
    rng = np.random.default_rng(0)
    starts = np.repeat(np.arange(len(rec)), 200)
    goals = hindsight_goals(rec, starts, 3, rng)
    last = {0: 5, 1: 8, 2: 15}
    for t, g in zip(starts, goals, strict=True):
        e = EPISODES[t]
        if t == last[e]:
            assert g == t  # no future: the caller drops it
        else:
            assert t < g <= min(t + 3, last[e]) and EPISODES[g] == e
    # every allowed offset is drawn
    assert set(goals[starts == 0] - 0) == {1, 2, 3}


def test_final_goals_are_each_trajectorys_end():
    rec = recording(EPISODES)
    assert final_goals(rec, np.array([0, 5, 6, 8, 9, 15])).tolist() == [5, 5, 8, 8, 15, 15]


def test_terrain_samples_keep_their_window_in_one_episode():
    rec = recording(EPISODES)
    starts = terrain_samples(rec, 3)
    assert starts.tolist() == [0, 1, 2, 3, 6, 9, 10, 11, 12, 13]
    actions, labels = windows(rec, starts[:1], 3)
    assert actions.shape == (1, 3) and labels.tolist() == [[0, 1, 2]]


def test_stacks_repeat_an_episodes_first_frame_and_newest_is_last():
    rec = recording(EPISODES)
    s = rec.stacks(np.array([7, 2]), 4) * 255
    assert s[0, :, 0, 0].round().tolist() == [6, 6, 6, 7]  # step 7 is episode 1's second
    assert s[1, :, 0, 0].round().tolist() == [0, 0, 1, 2]


def test_held_out_episodes_are_the_last_ones():
    fit, held = split_episodes(recording(EPISODES), 0.34)
    assert held.tolist() == [False] * 9 + [True] * 7 and (fit == ~held).all()


def test_relative_goal_in_the_body_frame_by_hand():
    pose = np.array([[1.0, 2.0, math.pi / 2]])
    # 1.5 m ahead of a robot facing +y is (1, 3.5): x ahead 1.5, y left 0
    assert relative_goal(pose, np.array([[1.0, 3.5]]), 3.0)[0] == pytest.approx(
        [0.5, 0.0], abs=1e-6
    )
    # 6 m to its right: clipped to length 1
    assert relative_goal(pose, np.array([[7.0, 2.0]]), 3.0)[0] == pytest.approx(
        [0.0, -1.0], abs=1e-6
    )


def test_the_stage1_score_is_minus_the_expected_class_over_the_horizon():
    model = TerrainModel(ModelShape(horizon=2, lstm=8))
    scorer = TerrainScorer(model)
    obs = {"image": np.zeros((4, 36, 64), np.float32), "goal": np.zeros(2, np.float32)}
    seqs = np.random.default_rng(0).uniform(-1, 1, (5, 2)).astype(np.float32)
    with torch.no_grad():
        logits, _ = model(
            torch.as_tensor(obs["image"][None]).expand(5, -1, -1, -1), torch.as_tensor(seqs)
        )
    want = -(logits.softmax(-1) * torch.arange(4.0)).sum((1, 2)).numpy()
    assert scorer(obs, seqs) == pytest.approx(want, rel=1e-5)


def test_an_episode_end_is_named_by_what_ended_it():
    base = {"collision": False, "stuck": False, "off_terrain": False}
    assert ending({**base, "collision": True, "stuck": True}) == "collision"  # the bump first
    assert ending({**base, "stuck": True, "off_terrain": True}) == "stall"
    assert ending({**base, "off_terrain": True}) == "edge"
    assert ending(base) == "flip"  # the env's only other terminal state


def test_episode_ends_split_obstacle_steps_into_bumps_and_stalls_by_hand():
    import pandas as pd

    # policy a: two drives of 100 steps, collision shares 0.03 and 0.01 -> 4 obstacle ends,
    # 1 of them a stall; policy b: one drive, no obstacle end, 2 at the edge
    drives = pd.DataFrame({
        "policy": ["a", "a", "b"], "steps": [100, 100, 150], "collision": [0.03, 0.01, 0.0],
        "stalls": [1, 0, 0], "edge_ends": [0, 1, 2], "flips": [0, 0, 1],
    })  # fmt: skip
    ends = analysis.episode_ends(drives)
    assert ends.loc["a"].to_dict() == {"bumps": 3, "stalls": 1, "edge_ends": 1, "flips": 0,
                                       "steps": 200}  # fmt: skip
    assert ends.loc["b"].to_dict() == {"bumps": 0, "stalls": 0, "edge_ends": 2, "flips": 1,
                                       "steps": 150}  # fmt: skip
    assert analysis.episode_ends_sentence(ends) == (
        "Episode ends over all drives: a: 3 bumps, 1 stalls, 1 at the edge, 0 flips in 200 "
        "steps; b: 0 bumps, 0 stalls, 2 at the edge, 1 flips in 150 steps."
    )


def test_goal_only_refuses_a_lock_that_is_not_positive():
    with pytest.raises(ValueError, match="max_steer"):
        GoalOnly(max_steer=0.0)


def test_goal_only_steers_at_the_waypoint():
    policy = GoalOnly(max_steer=0.5)
    assert policy.act({"goal": np.array([1.0, 0.0])}).tolist() == [0.0]
    assert policy.act({"goal": np.array([0.0, 1.0])}).tolist() == [1.0]  # 90 deg left: full lock
    assert policy.act({"goal": np.array([1.0, -0.2])})[0] == pytest.approx(
        math.atan2(-0.2, 1) / 0.5
    )


def test_thresholds_and_label_agreement_from_a_hand_made_drive():
    import pandas as pd  # local: the one test that builds a table

    steps = pd.DataFrame(
        {
            "true_class": [0, 0, 1, 1, 2, 2],
            "rms": [1.0, 1.0, 2.0, 2.0, 4.0, 4.0],
            "label": [0, 1, 1, 1, 2, 0],
            "bumped": [False] * 6,
        }
    )
    assert analysis.thresholds_from(steps) == (1.5, 3.0)
    assert analysis.label_agreement(steps) == pytest.approx(4 / 6)
    conf = analysis.confusion(steps)
    assert conf.loc["smooth", "medium"] == 0.5 and conf.loc["medium", "medium"] == 1.0


def test_config_refuses_bad_values_by_name():
    with pytest.raises(ParameterError, match="physics_hz"):
        registry.resolve("hindsight_goal_conditioned", "quick", overrides={"physics_hz": 100.0})
    with pytest.raises(ParameterError, match="horizon"):
        registry.resolve("hindsight_goal_conditioned", "quick", overrides={"horizon": 0})


def test_random_steering_holds_its_steering_and_replays_after_reset():
    policy = RandomSteering(3)
    first = [float(policy.act(None)[0]) for _ in range(400)]
    assert np.mean(np.diff(first) == 0) == pytest.approx(KEEP, abs=0.06)
    policy.reset()
    assert [float(policy.act(None)[0]) for _ in range(400)] == first


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "roughnav", "evaluate", *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["hindsight_goal_conditioned", "--agent", "ppo"], "agent: unknown 'ppo'; allowed:"),
        (["hindsight_goal_conditioned", "--waypoints", "0"], "waypoints: must be a positive"),
        (["hindsight_goal_conditioned", "--env", "moon"], "env: unknown 'moon'; allowed: offroad"),
        (["ddpg_mapless", "--env", "unseen1", "--waypoints", "3"], "takes no --waypoints"),
        (["ddpg_mapless"], "env: required"),
    ],
)
def test_evaluate_cli_errors_are_one_line_exit_2(args, message):
    proc = _cli(*args)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and message in proc.stderr


def test_evaluate_cli_reports_shares_and_waypoints_of_the_committed_models():
    proc = _cli("hindsight_goal_conditioned", "--profile", "quick", "--episodes", "1",
                "--waypoints", "1", "--seed", "3", "--json")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["agent"] == "hindsight" and len(out["per_seed"]) == 3
    for row in out["per_seed"].values():
        shares = [row[f"{c}_share"] for c in ("smooth", "medium", "rough", "collision")]
        assert sum(shares) == pytest.approx(1.0) and 0 <= row["waypoints_reached"] <= 1
