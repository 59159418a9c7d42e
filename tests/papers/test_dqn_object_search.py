"""dqn_object_search: eqs. 10-13, the 29-D state, the detection state machine, the detectors,
the Table 3 statistics, the typed run parameters, the greedy policy and the CLI; and the
verdict protocol's inputs: test units, training spans, every claim's measurement on
hand-made episodes with a known answer, the judged table, its causes and sentences."""

import dataclasses
import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
import torch

import roughnav  # noqa: F401
from roughnav import registry, verdicts
from roughnav.agents.policy import Policy
from roughnav.config import ParameterError, params_from_json, params_to_json
from roughnav.envs import object_search as search
from roughnav.envs.object_search import GoalTracker, ObjectSearchEnv, SearchReward
from roughnav.evaluation import TWO_LEVEL, difference_estimate
from roughnav.experiment import (
    EPISODES_FILE,
    MODEL_FILE,
    TRAIN_RECORD,
    execute,
    load_params,
)
from roughnav.papers.dqn_object_search import analysis, collisions, evaluate, figures, train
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
        {
            "collision": 0.0,
            "goal": 0.0,
            "detection": 0.0,
            "heading": 5.0 * math.sqrt(2.0),
            "near_obstacle": 0.0,
        }  # the paper has no near-obstacle term: 0 even when near
    )
    assert sum(r(**{**kw, "assumed": False}).values()) == 0.0  # searching: nothing
    assert r(**{**kw, "first_detection": True})["detection"] == 500.0
    assert r(**{**kw, "first_detection": True})["heading"] == 0.0
    assert r(**{**kw, "reached": True}) == pytest.approx(
        {"collision": 0.0, "goal": 100.0, "detection": 0.0, "heading": 0.0, "near_obstacle": 0.0}
    )
    assert r(**{**kw, "collided": True, "reached": True}) == pytest.approx(
        {"collision": -100.0, "goal": 0.0, "detection": 0.0, "heading": 0.0, "near_obstacle": 0.0}
    )
    assert r(**{**kw, "near": True})["near_obstacle"] == 0.0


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


# -- the verdict protocol's inputs: test units, training spans, the claims' measurements -------

PARAMS = {"total_steps": 1000, "learning_starts": 200, "gamma": 0.99, "exploration_fraction": 0.1}


def hand_made_episodes(goals: dict, collisions: dict | None = None) -> pd.DataFrame:
    """Per-episode test rows: ``goals[(variant, seed)]`` lists each episode's goals."""
    rows = []
    for (variant, seed), values in goals.items():
        hits = (collisions or {}).get((variant, seed), [False] * len(values))
        for k, (g, c) in enumerate(zip(values, hits, strict=True)):
            rows.append({"variant": variant, "seed": seed, "evaluation": 1 + k // 2, "episode": k,
                         "goals": g, "collision": c, "steps": 100, "return": 0.0,
                         "assumed": 1, "discarded": 0})  # fmt: skip
    return pd.DataFrame(rows)


def training_log(per_run: dict) -> pd.DataFrame:
    """Training episodes: ``per_run[(variant, seed)]`` = [(timestep, return, td_error), ...]."""
    rows = [
        {"variant": v, "seed": s, "timestep": t, "return": r, "td_error": td, "goals": 0}
        for (v, s), episodes in per_run.items()
        for t, r, td in episodes
    ]
    return pd.DataFrame(rows)


def test_per_test_run_counts_each_run_as_table_3_does():
    episodes = hand_made_episodes(
        {("dqn", 0): [1, 2, 0, 3]}, {("dqn", 0): [True, False, True, True]}
    )
    runs = evaluate.per_test_run(episodes)
    assert list(runs.columns) == ["evaluation", "goals", "collisions", "timeouts", "episodes",
                                  "assumed", "discarded", "variant", "seed"]  # fmt: skip
    assert runs[["evaluation", "goals", "collisions", "timeouts", "episodes"]].values.tolist() == [
        [1, 3, 1, 1, 2],
        [2, 3, 2, 0, 2],
    ]
    units = evaluate.test_units(episodes)
    assert units["collisions"].tolist() == [1, 0, 1, 1] and set(units["episodes"]) == {1}


def test_run_data_spans_are_the_quarters_the_rules_name():
    data = evaluate.RunData(training_log({("dqn", 0): [(250, 1.0, 1.0), (251, 2.0, 2.0)]}), PARAMS)
    assert data.span("first") == (0.0, 250.0) and data.span("last") == (750.0, 1000.0)
    assert data.span("learning") == (200.0, 400.0)  # the first quarter after learning starts
    assert data.episodes("dqn", "first")["timestep"].tolist() == [250]  # (after, up to]
    assert data.episodes("dqn", "learning")["timestep"].tolist() == [250, 251]
    assert data.test.empty and list(data.test.columns) == list(evaluate.TEST_UNIT)


def test_test_measurements_known_answers_and_their_unit():
    goals = {("dqn", 0): [1, 1, 1, 1], ("dqn", 1): [2, 2, 2, 2],
             ("ddqn", 0): [2, 2, 2, 2], ("ddqn", 1): [2, 2, 4, 4]}  # fmt: skip
    hits = {k: [True, False, False, False] for k in goals}
    data = evaluate.RunData(
        training_log({}), PARAMS, evaluate.test_units(hand_made_episodes(goals, hits))
    )
    m = analysis.test_measurements(data)
    assert m["goals_per_100_dqn"].estimate.value == pytest.approx(150.0)  # 100 x (1 + 2) / 2
    assert m["goals_per_100_ddqn"].estimate.value == pytest.approx(250.0)
    assert m["collision_rate_dqn"].estimate.value == pytest.approx(0.25)
    gain = m["goals_gain_ddqn_over_dqn"].estimate
    assert gain.value == pytest.approx(100 / 150) and gain.low <= gain.value <= gain.high
    assert m["goals_diff_ddqn_minus_dqn"].estimate.value == pytest.approx(100.0)
    est = m["goals_per_100_dqn"].estimate
    assert est.method.startswith(TWO_LEVEL) and est.n == "2 seeds × 4 episodes"
    # a saved run that kept only its test runs: the second level is the test run, and says so
    runs = evaluate.per_test_run(hand_made_episodes(goals, hits))[list(evaluate.TEST_UNIT)]
    by_run = analysis.test_measurements(
        evaluate.RunData(training_log({}), PARAMS, runs, "test run")
    )
    assert by_run["goals_per_100_dqn"].estimate.value == pytest.approx(150.0)
    assert "test runs within seed" in by_run["goals_per_100_dqn"].estimate.method
    assert by_run["goals_per_100_dqn"].estimate.n == "2 seeds × 2 test runs"


def rising_log(ddqn_rise: int) -> pd.DataFrame:
    """Two seeds per agent; returns 0 then 100 from step ``rise``; TD error 10 early, 5 late."""
    runs = {}
    for variant, rise in (("dqn", 100), ("ddqn", ddqn_rise)):
        for seed in (0, 1):
            runs[variant, seed] = [
                (t, (100.0 if t >= rise else 0.0) + (seed + t % 3), 10.0 if t <= 400 else 5.0)
                for t in range(10, 1001, 10)
            ]
    return training_log(runs)


def test_training_measurements_known_answers():
    data = evaluate.RunData(rising_log(ddqn_rise=300), PARAMS)
    m = analysis.training_measurements(data)
    td = m["td_error_change_dqn"].estimate  # 5 late against 10 early: -50 %
    assert td.value == pytest.approx(-0.5) and td.low == td.high == pytest.approx(-0.5)
    # DDQN is still at 0 in steps 100-300 of the first quarter, DQN at 100: it starts lower
    gap = m["early_reward_gap_ddqn_vs_dqn"].estimate
    assert gap.value < -0.5 and gap.high < -0.1
    rise = m["rise_delay_ddqn_minus_dqn"].estimate  # DDQN rises 200 steps later
    assert rise.value > 0.1 and rise.low > 0.05 and "per-seed values only" in rise.method
    same = analysis.training_measurements(evaluate.RunData(rising_log(ddqn_rise=100), PARAMS))
    assert same["rise_delay_ddqn_minus_dqn"].estimate.value == pytest.approx(0.0)
    assert same["late_reward_spread_ddqn_vs_dqn"].estimate.value == pytest.approx(0.0)


def test_training_measurements_say_why_they_are_missing():
    short = evaluate.RunData(training_log({("dqn", 0): [(900, 1.0, 1.0)]}), PARAMS)
    m = analysis.training_measurements(short)
    assert m["early_reward_gap_ddqn_vs_dqn"].estimate is None
    assert "too few episodes" in m["early_reward_gap_ddqn_vs_dqn"].missing


def test_rise_fraction_is_the_first_step_at_half_the_final_level():
    steps = np.array([100, 200, 300, 400, 1000])
    assert analysis.rise_fraction(steps, np.array([0, 10, 60, 90, 100.0]), 1000) == 0.3
    assert math.isnan(analysis.rise_fraction(steps, np.array([0, 1, 2, 3, -5.0]), 1000))


def test_two_level_spread_difference():
    a = [np.array([0.0, 2.0]), np.array([0.0, 2.0])]  # std sqrt(2) in every seed
    b = [np.array([0.0, 4.0]), np.array([0.0, 4.0])]  # std 2 sqrt(2)
    est = analysis.two_level_spread_difference(a, b)
    assert est.value == pytest.approx(-0.5) and est.low <= est.value <= est.high
    assert (
        est.method.startswith(TWO_LEVEL) and est.n == "2 seeds × 2 episodes vs 2 seeds × 2 episodes"
    )
    assert analysis.two_level_spread_difference(a, b) == est  # deterministic
    with pytest.raises(ValueError, match="two episodes"):
        analysis.two_level_spread_difference([np.array([1.0])], b)


def merged_sweep(late: dict, goals: dict) -> pd.DataFrame:
    """A merged gamma sweep: ``late[(agent, gamma)]`` per-seed reward on the whole curve."""
    rows = []
    for (agent, gamma), values in late.items():
        for seed, v in enumerate(values):
            rows += [
                {
                    "gamma": gamma,
                    "agent": agent,
                    "seed": seed,
                    "timestep": t,
                    "metric": "avg_return",
                    "value": v if t > 750 else 0.0,
                }
                for t in (500, 1000)
            ]
            rows.append(
                {
                    "gamma": gamma,
                    "agent": agent,
                    "seed": seed,
                    "timestep": np.nan,
                    "metric": "test_goals_mean",
                    "value": goals[agent, gamma][seed],
                }
            )
    return pd.DataFrame(rows)  # fmt: skip


def test_gamma_margin_and_its_measurements():
    groups = {0.9: np.array([10.0, 12.0]), 0.95: np.array([8.0, 8.0]), 0.99: np.array([9.0, 9.0])}
    est = analysis.gamma_margin(groups)
    assert est.value == pytest.approx((9 - 11) / 11) and est.low <= est.value <= est.high
    assert "per-seed values only" in est.method and est.n == "3 γ × 2 seeds"
    late = {(a, g): list(v) for a in ("dqn", "ddqn") for g, v in groups.items()}
    cans = {0.9: 80.0, 0.95: 90.0, 0.99: 40.0}
    goals = {(a, g): [cans[g]] * 2 for a in ("dqn", "ddqn") for g in groups}
    merged = merged_sweep(late, goals)
    table = analysis.gamma_per_seed(merged)
    assert table.loc[
        (table["agent"] == "dqn") & (table["gamma"] == 0.9), "late_reward"
    ].tolist() == [10, 12]
    m = analysis.gamma_measurements(merged)
    assert m["gamma099_margin_ddqn"].estimate.value == pytest.approx(-2 / 11)
    sentence = analysis.gamma_sentence(table)
    assert (
        "for DQN, γ = 0.99 is the lowest of 3 (90 at γ = 0.95, 80 at γ = 0.9, 40 at γ = 0.99)"
        in sentence
    )
    assert "ranks 2 of 3 (11 at γ = 0.9, 9 at γ = 0.99, 8 at γ = 0.95)" in sentence
    assert all(x.estimate is None and "not been run" in x.missing
               for x in analysis.gamma_measurements(None).values())  # fmt: skip
    without = analysis.gamma_measurements(merged[merged["gamma"] != 0.99])
    assert "no γ = 0.99" in without["gamma099_margin_dqn"].missing


def test_profile_deviations_name_what_differs_from_the_paper():
    paper = DqnObjectSearchConfig().for_profile("paper")
    assert analysis.profile_deviations(paper.to_dict()) == []
    smoke = DqnObjectSearchConfig().for_profile("smoke", overrides={"gamma": 0.9})
    found = analysis.profile_deviations(smoke.to_dict())
    assert found[0] == "total_steps = 1,500 (paper profile: 150,000; Table 2)"
    assert any(d.startswith("gamma = 0.9 (paper profile: 0.99") for d in found)
    assert not any(d.startswith(("seeds", "detector_views")) for d in found)


def saved_folder(root: Path, per_episode: bool) -> Path:
    folder = root / "paper"
    log = rising_log(300)
    for (variant, seed), part in log.groupby(["variant", "seed"]):
        run = folder / "agents" / variant / f"seed{seed}"
        run.mkdir(parents=True)
        part.drop(columns=["variant", "seed"]).to_csv(run / EPISODES_FILE, index=False)
    goals = {(v, s): [1, 2] * 100 for v in ("dqn", "ddqn") for s in (0, 1)}  # 150 per 100
    crashes = {(v, s): [v == "dqn"] * 200 for v, s in goals}  # every DQN episode collides
    episodes = hand_made_episodes(goals, crashes)
    if per_episode:
        episodes.to_csv(folder / f"{evaluate.PER_EPISODE_TABLE}.csv", index=False)
    else:
        evaluate.per_test_run(episodes).to_csv(
            folder / f"{evaluate.PER_RUN_TABLE}.csv", index=False
        )
    record = {"status": "complete", "parameters": {**PARAMS, "seeds": [0, 1]}}
    (folder / "run.json").write_text(json.dumps(record))
    return folder


@pytest.mark.parametrize(("per_episode", "unit"), [(True, "episode"), (False, "test run")])
def test_load_saved_run(tmp_path, per_episode, unit):
    data = evaluate.load_saved_run(saved_folder(tmp_path, per_episode))
    assert data is not None and data.unit == unit and len(data.training) == 4 * 100
    assert analysis.test_measurements(data)["goals_per_100_dqn"].estimate.value == pytest.approx(
        150
    )
    assert evaluate.load_saved_run(tmp_path / "nothing") is None


def judged_tables(tmp_path):
    data = evaluate.load_saved_run(saved_folder(tmp_path, per_episode=True))
    measured = {**analysis.test_measurements(data), **analysis.training_measurements(data)}
    claims = verdicts.claims(registry.get("dqn_object_search").facts())
    label = "the paper's training budget"
    rows = analysis.judge_claims(claims, [("", measured, ["total_steps = 60,000"]),
                                          (label, measured, [])])  # fmt: skip
    evidence = {k: analysis.Evidence(analysis.claims_per_seed(data), data.parameters)
                for k in ("", label)}  # fmt: skip
    return claims, rows, evidence


def test_judge_claims_gives_every_claim_a_row_and_the_paper_budget_its_own(tmp_path):
    claims, rows, _ = judged_tables(tmp_path)
    table = verdicts.verdict_table(rows)
    assert list(dict.fromkeys(table["id"])) == list(claims)  # every claim, in the yaml's order
    main = table[~table["claim"].str.endswith("(the paper's training budget)")]
    assert len(main) == len(claims)
    gamma = table[table["id"] == "best_gamma_dqn"]
    assert len(gamma) == 1 and gamma["verdict"].iloc[0] == verdicts.NOT_TESTED  # not measured
    assert table.loc[table["id"] == "ddqn_less_overestimation", "verdict"].tolist() == [
        "not tested"
    ]
    goals = table[table["id"] == "goals_dqn"]  # 150 per 100 episodes, exactly the paper's
    assert goals["verdict"].tolist() == [verdicts.REPRODUCED_WITH_DEVIATIONS, verdicts.REPRODUCED]
    assert verdicts.recompute(table) == []


def test_found_paragraphs_give_a_cause_where_not_reproduced(tmp_path):
    _, rows, evidence = judged_tables(tmp_path)
    paragraphs = analysis.found_paragraphs(rows, evidence)
    assert len(paragraphs) == len(rows)
    td = next(p for r, p in zip(rows, paragraphs, strict=True)
              if r.claim.id == "td_error_falls_dqn" and not r.label)  # fmt: skip
    assert "*reproduced with deviations*" in td  # 10 -> 5: it falls
    crash = [p for r, p in zip(rows, paragraphs, strict=True) if r.claim.id == "collision_free_dqn"]
    assert all("*not reproduced*" in p and "Likely cause: DQN ends 100% of its" in p for p in crash)
    budget = "; with the paper's training budget: 1.000 [1.000, 1.000], not reproduced either"
    assert f"{budget}, so the shorter training is not the cause" in crash[0]
    assert "with the paper's" not in crash[1] and "See section 3" in crash[1]


def test_the_collision_cause_names_what_the_collisions_hit(tmp_path):
    _, rows, evidence = judged_tables(tmp_path)
    hits = collisions.collisions_by_hit(pd.DataFrame({
        "variant": ["dqn"] * 4, "seed": [0, 0, 1, 1],
        "collision": [True, True, True, False], "hit": ["moving", "wall", "moving", ""],
    }))  # fmt: skip
    evidence[""] = dataclasses.replace(evidence[""], hits=hits)
    paragraphs = analysis.found_paragraphs(rows, evidence)
    crash = [p for r, p in zip(rows, paragraphs, strict=True) if r.claim.id == "collision_free_dqn"]
    assert (
        ", 67% of them with the two moving cylinders, 0% with the static obstacles and 33% "
        "with the wall (section 3): the robot" in crash[0]
    )
    assert "moving cylinders" not in crash[1]  # the paper profile's run names no hits


def test_per_seed_claims_table_and_the_sentences(tmp_path):
    data = evaluate.load_saved_run(saved_folder(tmp_path, per_episode=True))
    per_seed = analysis.claims_per_seed(data)
    row = per_seed[(per_seed["agent"] == "dqn") & (per_seed["seed"] == 0)].iloc[0]
    assert row["goals_per_100"] == 150 and row["td_error_early"] == 10 and row["td_error_late"] == 5
    assert row["td_error_change"] == pytest.approx(-0.5)
    measured = analysis.test_measurements(data)
    assert analysis.table3_sentence(measured).startswith("DQN reaches 150.0 cans per 100")
    table = analysis.estimates_table(measured, ["goals_per_100_dqn"])
    assert table.loc[0, "value"] == 150 and table.loc[0, "n"] == "2 seeds × 200 episodes"
    binned = analysis.bin_curves(analysis.training_curves(data.training), 1000)
    caption = figures.training_caption(per_seed, binned)
    assert "DQN's falls from 10.0 to 5.0" in caption
    cost = pd.DataFrame({"wall_s": [10.0, 30.0], "steps_per_s": [100.0, 50.0], "steps": [1000] * 2,
                         "paper_wall_s (15 h / 150k steps, scaled)": [360.0] * 2})  # fmt: skip
    assert analysis.cost_sentence(cost).startswith("Training took 20 s per agent on average")


def test_fig10_has_a_legend_for_the_moving_obstacles():
    trace = pd.DataFrame({"t": [0, 1, 2], "x": [0.0, 0.1, 0.2], "y": [0.0, 0.0, 0.0],
                          "confidence": [0.0, 0.8, 0.9], "goal_x": [np.nan, 1.0, 1.0],
                          "goal_y": [np.nan, 0.0, 0.0], "target_x": [1.0] * 3,
                          "target_y": [0.0] * 3,
                          "event": ["start", "assumed", "reached"]})  # fmt: skip
    fig = figures.plot_search(trace, search.search_layout(), search.CONTROL_DT)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "moving obstacle (0.1 m/s) at t = 0 s" in labels and "static obstacle" in labels
    assert "moving obstacle at t = 0.7 s" in labels and "moving obstacle's path" in labels
    assert fig.axes[1].get_legend() is not None
    assert "reaches the can in 2 steps" in figures.search_caption(trace, search.CONTROL_DT)
    plt.close(fig)


def test_agreement_summary_and_its_caption():
    views = pd.DataFrame({"geometric_seen": [True, True, False, False],
                          "pixel_seen": [True, False, False, False],
                          "geometric_confidence": [0.9, 0.8, 0.0, 0.0],
                          "pixel_confidence": [0.85, 0.0, 0.0, 0.0],
                          "geometric_error_m": [0.0, 0.0, np.nan, np.nan],
                          "pixel_error_m": [0.02, np.nan, np.nan, np.nan]})  # fmt: skip
    summary = evaluate.agreement_summary(views)
    caption = figures.agreement_caption(summary)
    assert caption.startswith(
        "Over 4 views the two detectors agree on whether the can is seen in 75%"
    )
    assert "threshold in 75%" in caption and "median of 0.02 m" in caption
