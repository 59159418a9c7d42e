"""dqn_object_search: eqs. 10-13, the 29-D state, the detection state machine, the detectors,
the Table 3 statistics, the typed run parameters, the greedy policy and the CLI."""

import functools
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch

import roughnav  # noqa: F401
from roughnav.agents.policy import Policy
from roughnav.config import ParameterError, params_from_json, params_to_json
from roughnav.envs import object_search as search
from roughnav.envs.object_search import GoalTracker, ObjectSearchEnv, SearchReward
from roughnav.evaluation import difference_estimate
from roughnav.experiment import (
    EPISODES_FILE,
    MODEL_FILE,
    TRAIN_RECORD,
    execute,
    load_params,
)
from roughnav.papers.dqn_object_search import analysis, evaluate, train
from roughnav.papers.dqn_object_search.config import DqnObjectSearchConfig, DqnParams
from roughnav.sim.arenas import Layout, Obstacle
from roughnav.sim.sensors import ColourDetector, GeometricDetector

TRAINER = "roughnav.papers.dqn_object_search.train:train"


@pytest.mark.parametrize(
    ("action", "bearing_deg", "expected"),
    [
        (2, 0.0, 5.0),  # straight on towards a goal ahead: the best action
        (0, 0.0, 2.5),  # hard left with the goal ahead: half
        (4, 0.0, 2.5),
        (0, 45.0, 5.0),  # goal 45 degrees to the left: hard left (+1.5 rad/s) is best
        (4, -45.0, 5.0),
        (2, 90.0, 0.0),  # a quarter turn off: zero
        (2, 180.0, -5.0),  # facing away: -5
        (1, 22.5, 5.0),
    ],
)
def test_heading_reward_hand_computed(action, bearing_deg, expected):
    assert search.heading_reward(action, math.radians(bearing_deg)) == pytest.approx(expected)


def test_distance_factor_and_the_product_of_eq_13():
    assert search.distance_factor(2.0, 2.0) == pytest.approx(2.0)
    assert search.distance_factor(1.0, 2.0) == pytest.approx(math.sqrt(2.0))
    assert search.distance_factor(0.0, 2.0) == pytest.approx(1.0)
    r = SearchReward()
    kw = dict(action=2, collided=False, reached=False, first_detection=False, assumed=True,
              heading_error=0.0, distance=1.0, start_distance=2.0)  # fmt: skip
    assert r(**kw) == pytest.approx(
        {"collision": 0.0, "goal": 0.0, "detection": 0.0, "heading": 5.0 * math.sqrt(2.0)}
    )
    assert sum(r(**{**kw, "assumed": False}).values()) == 0.0  # searching: nothing
    assert r(**{**kw, "first_detection": True})["detection"] == 500.0
    assert r(**{**kw, "first_detection": True})["heading"] == 0.0
    assert r(**{**kw, "reached": True}) == pytest.approx(
        {"collision": 0.0, "goal": 100.0, "detection": 0.0, "heading": 0.0}
    )
    assert r(**{**kw, "collided": True, "reached": True}) == pytest.approx(
        {"collision": -100.0, "goal": 0.0, "detection": 0.0, "heading": 0.0}
    )


def test_tracker_assumes_refines_confirms_and_discards():
    t = GoalTracker()
    assert t.update(0.65, (2.0, 0.0), (0.0, 0.0)) == ""  # below 0.70: nothing assumed
    assert t.goal is None
    assert t.update(0.75, (2.0, 0.0), (0.0, 0.0)) == "assumed"
    assert t.goal == (2.0, 0.0) and t.start_distance == pytest.approx(2.0) and not t.confirmed
    assert t.update(0.80, (2.1, 0.0), (0.5, 0.0)) == ""  # refined, still unconfirmed
    assert t.goal == (2.1, 0.0)
    assert t.update(0.0, None, (1.0, 0.0)) == ""  # out of view, 1.1 m away
    # within 1 m and confidence never above 0.85: discarded, the search resumes
    assert t.update(0.84, (2.1, 0.0), (1.2, 0.0)) == "discarded"
    assert t.goal is None
    # an unconfirmed detection inside 1 m assumes nothing: no assume-discard flicker
    assert t.update(0.80, (2.1, 0.0), (1.3, 0.0)) == "" and t.goal is None
    assert t.update(0.90, (2.1, 0.0), (1.3, 0.0)) == "assumed" and t.confirmed
    t.reset()
    # confirmed once above 0.85, it survives the 1 m check
    assert t.update(0.9, (2.0, 0.0), (0.0, 0.0)) == "assumed" and t.confirmed
    assert t.update(0.0, None, (1.5, 0.0)) == "" and t.goal == (2.0, 0.0)


def quiet_env(layout=None):
    env = ObjectSearchEnv(
        detector=functools.partial(GeometricDetector, mount=search.CAMERA_MOUNT), layout=layout
    )
    env.reset(seed=0)
    return env


def test_observation_is_the_29_values_of_eq_7():
    env = quiet_env(Layout(6.0, 6.0))  # walls only
    assert env.observation_space.shape == (29,)
    # robot at (1, 0) facing +x, can behind it: nothing detected
    obs = env.place((1.0, 0.0, 0.0), (-1.0, 0.0))
    assert obs.shape == (29,)
    angles = env.lidar.angles
    assert angles[12] == pytest.approx(0.0) and angles[0] == pytest.approx(-math.pi)
    assert obs[12] == pytest.approx(2.0, abs=1e-3)  # the east wall's inner face at x = 3
    assert obs[18] == pytest.approx(3.0, abs=1e-3)  # north wall, beam at +90 degrees
    # straight back: the west wall is 4 m away (clipped to 3.5); the 12 cm can is below the
    # 20 cm laser plane, so only the camera finds it
    assert obs[0] == pytest.approx(search.MAX_RANGE)
    np.testing.assert_allclose(obs[24:27], [0.0, 5.0, 0.0])  # eq. 7 before any detection
    # nearest obstacle: the east wall, 2 m, straight ahead
    assert obs[27] == pytest.approx(obs[:24].min()) and obs[28] == pytest.approx(angles[12])
    # can 1 m ahead and 0.5 m to the left: detected, its polar coordinates in the state
    obs = env.place((1.0, 0.0, 0.0), (2.0, 0.5))
    model = env.detector.confidence_model
    cam = np.array([1.07, 0.0, 0.2])
    rel = np.array([2.0, 0.5, 0.5 * search.CAN_HEIGHT]) - cam
    expected = model(float(np.linalg.norm(rel)), math.atan2(rel[1], rel[0]))
    assert obs[24] == pytest.approx(expected, abs=1e-6) and obs[24] >= 0.7
    assert obs[25] == pytest.approx(math.hypot(1.0, 0.5), abs=1e-6)
    assert obs[26] == pytest.approx(math.atan2(0.5, 1.0), abs=1e-6)
    env.close()


def test_first_detection_pays_500_once_and_arrival_respawns_the_can():
    env = quiet_env(Layout(6.0, 6.0))
    env.place((-0.5, 0.0, 0.0), (2.8, 0.0))  # 3.2 m from the camera: too far to assume
    assert env.tracker.goal is None
    for _ in range(10):  # straight on until the detector assumes the can
        _, reward, _, _, info = env.step(2)
        if info["event"] == "assumed":
            break
    assert info["event"] == "assumed" and reward == pytest.approx(500.0)
    _, reward, _, _, info = env.step(2)
    assert info["reward_detection"] == 0.0 and info["reward_heading"] > 0.0
    # already in view when placed (as at a reset): the +500 comes on the next step, once
    env.place((0.0, 0.0, 0.0), (1.6, 0.0))
    assert env.tracker.goal is not None
    _, reward, _, _, info = env.step(2)
    assert info["event"] == "" and reward == pytest.approx(500.0)
    _, reward, _, _, info = env.step(2)
    assert info["reward_detection"] == 0.0
    before = info["target"]
    for _ in range(40):
        _, _, terminated, _, info = env.step(2)
        if info["is_success"]:
            break
    assert info["is_success"] and info["reward_goal"] == 100.0 and not terminated
    assert info["goals_reached"] == 1 and info["target"] != before
    env.close()


def test_a_reach_in_the_colliding_step_counts_as_a_collision_only():
    env = quiet_env(Layout(6.0, 6.0, obstacles=(Obstacle.box(0.5, 0.0, (0.2, 2.0, 0.5)),)))
    env.place((0.24, 0.0, 0.0), (0.38, 0.1))  # can just short of the box, within reach
    _, reward, terminated, _, info = env.step(2)
    assert terminated and info["collision"] and not info["is_success"]
    assert reward == -100.0 and info["goals_reached"] == 0
    env.close()


def test_collision_ends_the_episode_with_minus_100():
    env = quiet_env(Layout(6.0, 6.0, obstacles=(Obstacle.box(0.5, 0.0, (0.2, 2.0, 0.5)),)))
    env.place((0.0, 0.0, 0.0), (-2.0, -2.0))
    for _ in range(20):
        _, reward, terminated, _, info = env.step(2)
        if terminated:
            break
    assert terminated and info["collision"] and reward == -100.0
    x = info["pose"][0]
    # the footprint came within 0.13 - 0.105 m of the box face at x = 0.4
    assert 0.4 - search.COLLISION_RANGE - 0.06 < x <= 0.4 - search.COLLISION_RANGE + 1e-9
    env.close()


def test_registered_with_the_paper_limits():
    env = gym.make("roughnav/ObjectSearch-v0")
    assert env.spec.max_episode_steps == search.EPISODE_STEPS == 100
    assert env.action_space.n == 5 and search.YAW_RATES == (1.5, 0.75, 0.0, -0.75, -1.5)
    assert env.unwrapped.world.control_dt == pytest.approx(search.CONTROL_DT)
    env.reset(seed=0)
    s = env.unwrapped.robot.state()
    assert (s.x, s.y) == (0.0, 0.0)  # every episode starts at the origin
    env.close()


def test_pixel_detector_agrees_with_the_geometry():
    env = quiet_env(Layout(6.0, 6.0, obstacles=(Obstacle.box(1.0, -1.0, (0.3, 0.3, 0.5)),)))
    pixel = ColourDetector(mount=search.CAMERA_MOUNT)
    env.place((0.0, 0.0, 0.0), (2.0, 0.4))
    d = pixel.detect(env.robot)
    assert d.position is not None
    # it sees the can's near surface: within a can radius or so of the centre
    assert math.hypot(d.position[0] - 2.0, d.position[1] - 0.4) < 0.06
    # the same confidence model, times the visible share of the can's pixels (<= 1)
    assert 0.8 * env.detection.confidence <= d.confidence <= env.detection.confidence + 0.02
    env.place((0.0, 0.0, math.pi), (2.0, 0.4))  # facing away
    assert pixel.detect(env.robot).position is None
    env.place((0.0, 0.0, -math.pi / 4), (2.0, -2.0))  # behind the box
    assert pixel.detect(env.robot).position is None and env.detection.position is None
    env.close()


def test_table3_statistics_and_the_difference_ci():
    per_run = pd.DataFrame(
        {"variant": ["dqn"] * 5 + ["ddqn"] * 5, "seed": [0] * 10,
         "goals": [140, 150, 160, 145, 155, 150, 160, 170, 155, 165],
         "collisions": [1] * 10, "episodes": [100] * 10}
    )  # fmt: skip
    t = analysis.table3(per_run).set_index("variant")
    assert t.loc["dqn", "mean"] == 150 and t.loc["dqn", "max"] == 160
    assert t.loc["dqn", "std"] == pytest.approx(np.std([140, 150, 160, 145, 155], ddof=1))
    assert t.loc["ddqn", "collision_rate"] == pytest.approx(0.01)
    est = difference_estimate([10.0, 12.0], [8.0, 8.0])
    assert est.value == pytest.approx(3.0) and est.low <= 3.0 <= est.high
    assert difference_estimate([12.0], [8.0], relative=True).value == pytest.approx(0.5)


def test_config_rejects_bad_values():
    with pytest.raises(ParameterError, match="gamma"):
        DqnObjectSearchConfig().for_profile("smoke", overrides={"gamma": 1.5})
    with pytest.raises(ParameterError, match="device"):
        DqnObjectSearchConfig().for_profile("smoke", overrides={"device": "tpu"})


def test_run_specs_carry_typed_params_that_round_trip_through_train_json():
    config = DqnObjectSearchConfig().for_profile("smoke", overrides={"gamma": 0.95})
    specs = train.run_specs(config, Path("agents"))
    assert [(s.variant, s.seed) for s in specs] == [("dqn", 0), ("ddqn", 0)]
    assert all(s.root == Path("agents") and s.trainer == TRAINER for s in specs)
    p = specs[1].params
    assert isinstance(p, DqnParams) and p.agent == "ddqn" and p.gamma == 0.95
    assert p.total_steps == 1500 and p.net_arch == (64, 64) and isinstance(p.net_arch, tuple)
    data = params_to_json(p)
    assert data["net_arch"] == [64, 64]  # JSON has lists ...
    back = params_from_json(DqnParams, data)
    assert back == p and isinstance(back.net_arch, tuple)  # ... the dataclass tuples again
    with pytest.raises(ValueError, match="missing"):
        params_from_json(DqnParams, {k: v for k, v in data.items() if k != "gamma"})


def test_a_tiny_run_records_its_params_and_its_greedy_policy_is_the_q_argmax(tmp_path):
    config = DqnObjectSearchConfig().for_profile(
        "smoke", overrides={"total_steps": 300, "learning_starts": 100, "device": "cpu"}
    )
    spec = train.run_specs(config, tmp_path)[1]
    record = execute(spec)
    assert spec.is_done() and record["summary"]["device"] == "cpu"
    for name in (MODEL_FILE, EPISODES_FILE, TRAIN_RECORD):
        assert (spec.run_dir / name).exists()
    assert load_params(spec.run_dir, DqnParams) == spec.params
    episodes = pd.read_csv(spec.run_dir / EPISODES_FILE)
    assert list(episodes.columns) == list(train.EPISODE_COLUMNS)
    assert len(episodes) == record["summary"]["episodes"] > 0
    assert episodes["timestep"].is_monotonic_increasing and episodes["timestep"].max() <= 300
    model = evaluate.load_model(spec.run_dir / MODEL_FILE, "ddqn")
    policy = evaluate.greedy_policy(model)
    assert isinstance(policy, Policy)
    obs = np.random.default_rng(0).uniform(0.0, 3.0, (8, 29)).astype(np.float32)
    with torch.no_grad():
        expected = model.q_net(torch.as_tensor(obs)).argmax(dim=1).tolist()
    policy.reset()
    assert [policy.act(o) for o in obs] == expected
    table = evaluate.evaluate(spec.run_dir / MODEL_FILE, "ddqn", 2, 2, seed=5)
    assert list(table["evaluation"]) == [1, 2] and set(table["episodes"]) == {2}
    assert (table["collisions"] + table["timeouts"] == table["episodes"]).all()
    with pytest.raises(FileNotFoundError):
        load_params(tmp_path, DqnParams)


def test_agent_class_and_make_env_reject_unknown_names():
    with pytest.raises(ParameterError, match="agent"):
        train.agent_class("a2c")
    with pytest.raises(ValueError, match="detector"):
        train.make_env(0.0, detector="ssd")


def test_evaluate_cli_errors_exit_2(tmp_path):
    for args in (["--env", "nope"], ["--env", "search", "--agent", "a2c"]):
        proc = subprocess.run(
            [sys.executable, "-m", "roughnav", "evaluate", "dqn_object_search", *args],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert proc.returncode == 2
        assert proc.stderr.count("\n") == 1 and "roughnav: error:" in proc.stderr
