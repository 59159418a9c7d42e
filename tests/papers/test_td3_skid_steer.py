"""td3_skid_steer: eq. 11, the 24-D state, the A/B/C layouts, the goal curriculum, the TD3
statistics, the ICR fit, the convergence rule, run specs and the CLI; the verdicts: test
episodes and their per-seed tables, the claims' estimates on hand-made outcomes, every rule
passing and failing, the deviations, the computed causes, the figures' legends."""

import json
import math
import warnings
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import roughnav  # noqa: F401
from roughnav import registry, verdicts
from roughnav.agents.noise import LinearDecayGaussianNoise
from roughnav.config import ParameterError, params_from_json, params_to_json
from roughnav.envs import skid_steer as ss
from roughnav.envs.rewards import StepContext
from roughnav.evaluation import TWO_LEVEL, Estimate
from roughnav.experiment import TRAIN_RECORD, Progress, load_params
from roughnav.papers.td3_skid_steer import analysis, evaluate, figures, train
from roughnav.papers.td3_skid_steer.config import Td3SkidSteerParams
from roughnav.sim.arenas import generate_layout
from roughnav.sim.robots import Husky, IcrKinematicModel


def ctx(**kw):
    base = dict(distance=2.0, prev_distance=2.1, heading_error=0.0, min_range=3.0, clearance=3.0,
                reached=False, collided=False, flipped=False, v=0.5, omega=0.0, v_max=1.0,
                omega_max=1.0, dt=0.1)  # fmt: skip
    base.update(kw)
    return StepContext(**base)


# -- eq. 11 -----------------------------------------------------------------------------------


def test_eq11_hand_computed_cases():
    r = ss.Td3Reward()
    # 1/d + cos(theta) + v - |omega| = 1/2 + 1 + 0.5 - 0 = 2.0
    assert sum(r(ctx()).values()) == pytest.approx(2.0)
    # d = 4, theta = 60 deg, v = 0.2, omega = -0.8: 0.25 + 0.5 + 0.2 - 0.8 = 0.15
    terms = r(ctx(distance=4.0, heading_error=math.radians(60), v=0.2, omega=-0.8))
    assert terms["distance"] == pytest.approx(0.25)
    assert terms["heading"] == pytest.approx(0.5)
    assert terms["turn"] == pytest.approx(-0.8)
    assert sum(terms.values()) == pytest.approx(0.15)
    # facing away and reversing: 1 + (-1) + (-1) - 0 = -1
    assert sum(r(ctx(distance=1.0, heading_error=math.pi, v=-1.0)).values()) == pytest.approx(-1)
    assert sum(r(ctx(reached=True, distance=0.4)).values()) == 100.0
    assert sum(r(ctx(collided=True)).values()) == -100.0
    # the goal outranks a collision in the same step (Cimurs' get_reward: target first)
    assert sum(r(ctx(reached=True, collided=True, distance=0.4)).values()) == 100.0


def test_lingering_value_break_even():
    # standing at 0.5 m facing the goal pays 3 per step: 3 / (1 - gamma)
    assert ss.lingering_value(0.95, 0.5) == pytest.approx(60.0)
    assert ss.lingering_value(0.97, 0.5) == pytest.approx(100.0)
    assert ss.lingering_value(0.99999, 0.5) > 1e5


def test_env_reward_terms_match_eq11_and_collision_at_0_7_m():
    env = ss.SkidSteerNavEnv(world="B", robot="diffdrive")
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.array([0.6, -0.3], dtype=np.float32))
    d, theta = info["distance"], env.goal_polar(env.robot.state())[1]
    assert not terminated  # a start keeps 1 m from obstacles: one step cannot end it
    assert reward == pytest.approx(1 / d + math.cos(theta) + 0.6 - 0.3, rel=1e-5)
    # 0.65 m from the west wall (obstacles keep 2 m from walls): a collision, -100, the end
    hx = 0.5 * ss.WORLD_SPECS["B"].size_x
    env.robot.reset(-hx + 0.65, 0.0, 0.0)
    assert env.arena.distance(-hx + 0.65, 0.0) == pytest.approx(0.65, abs=1e-6)
    _, reward, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert info["collision"] and terminated and reward == -100.0
    assert info["clearance"] == pytest.approx(0.65, abs=1e-6)
    # 0.75 m away is no collision
    env.reset(seed=0)
    env.robot.reset(-hx + 0.75, 0.0, 0.0)
    _, _, terminated, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert not info["collision"]
    env.close()


# -- the 24-D state ---------------------------------------------------------------------------


def _clear_cone(layout, hx):
    """(x0, y) from which every beam of sector 10 (0..15 deg) reaches the east wall unblocked."""
    for x0 in (4.0, 6.0, 8.0):
        for y in np.linspace(-0.5 * layout.size_y + 1, 0.5 * layout.size_y - 4, 100):
            ok = all(
                np.all(np.asarray(layout.distance(xs, y + (xs - x0) * math.tan(a))) >= 0.2)
                for a in np.radians([0, 3, 6, 9, 12, 15])
                for xs in [np.linspace(x0, hx - 0.5, 100)]
            )
            if ok and layout.distance(x0, y) > ss.COLLISION_DISTANCE:
                return x0, float(y)
    raise AssertionError("no clear view of the east wall")


def test_observation_layout_24_values_against_known_geometry():
    env = ss.SkidSteerNavEnv(world="B", robot="diffdrive")
    obs, _ = env.reset(seed=1)
    assert obs.shape == (24,) and env.observation_space.shape == (24,)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    layout = env.arena.layout
    hx = 0.5 * layout.size_x
    x0, y = _clear_cone(layout, hx)
    env.robot.reset(x0, y, 0.0)  # facing +x: the east wall is hx - x0 ahead
    obs = env.set_goal((x0 + 3.0, y + 4.0))
    # 20 sectors of 18 deg from straight behind, counter-clockwise: sector 10 spans 0..15 deg,
    # its minimum is the perpendicular distance to the wall
    assert obs[10] == pytest.approx((hx - x0) / ss.MAX_RANGE, abs=2e-3)
    assert np.all(obs[:20] >= 0.0) and np.all(obs[:20] <= 1.0)
    assert obs[20] == pytest.approx(5.0 / ss.MAX_RANGE, abs=1e-5)  # hypot(3, 4) / 10
    assert obs[21] == pytest.approx(math.atan2(4.0, 3.0) / math.pi, abs=1e-5)  # left positive
    np.testing.assert_array_equal(obs[22:], [0.0, 0.0])  # no action yet
    obs, *_ = env.step(np.array([0.5, -0.25], dtype=np.float32))
    np.testing.assert_allclose(obs[22:], [0.5, -0.25])
    env.close()


def test_layout_sizes_and_contents():
    sizes = {w: (s.size_x, s.size_y) for w, s in ss.WORLD_SPECS.items()}
    assert sizes == {"A": (24.0, 28.0), "B": (20.0, 20.0), "C": (14.0, 14.0)}
    for world, spec in ss.WORLD_SPECS.items():
        layout = generate_layout(spec, np.random.default_rng(ss.WORLD_LAYOUT_SEEDS[world]))
        assert (layout.size_x, layout.size_y) == sizes[world]
        assert {o.shape for o in layout.obstacles} <= {"box", "cylinder"}  # solid, no hollows
    info = {w: ss.world_info(w) for w in "ABC"}
    assert info["A"].free_share > info["B"].free_share > info["C"].free_share  # A sparsest
    assert info["C"].partitions == 2 and info["A"].partitions == info["B"].partitions == 0
    # the same seed always gives the same world
    env1, env2 = (
        ss.SkidSteerNavEnv(world="C", robot="diffdrive"),
        ss.SkidSteerNavEnv(world="C", robot="diffdrive"),
    )
    env1.reset(seed=0)
    env2.reset(seed=5)
    assert env1.arena.layout == env2.arena.layout
    env1.close()
    env2.close()


def test_goal_curriculum_grows_sigma_and_goals_keep_rules():
    cur = ss.GoalCurriculum(1.0, 3.0, episodes=10)
    assert [cur.sigma(k) for k in (0, 5, 10, 50)] == pytest.approx([1.0, 2.0, 3.0, 3.0])
    assert ss.GoalCurriculum(1.0, 3.0, episodes=0).sigma(0) == 3.0
    with pytest.raises(ValueError, match="sigma_start"):
        ss.GoalCurriculum(3.0, 1.0)
    env = ss.SkidSteerNavEnv(world="B", robot="diffdrive", goal_sigma=(1.0, 3.0),
                             curriculum_episodes=4)  # fmt: skip
    sigmas, distances = [], []
    for k in range(8):
        _, info = env.reset(seed=k)
        sigmas.append(info["goal_sigma"])
        s = env.robot.state()
        distances.append(math.dist(env.goal, (s.x, s.y)))
        assert env.arena.distance(*env.goal) >= ss.FREE_CLEARANCE
    assert sigmas == pytest.approx([1.0, 1.5, 2.0, 2.5, 3.0, 3.0, 3.0, 3.0])
    assert min(distances) >= ss.MIN_GOAL_DISTANCE
    env.close()


def test_bad_env_arguments_are_named():
    with pytest.raises(ValueError, match="world"):
        ss.SkidSteerNavEnv(world="D")
    with pytest.raises(ValueError, match="robot"):
        ss.SkidSteerNavEnv(robot="tank")


def test_same_seed_same_husky_rollout():
    def rollout():
        env = ss.SkidSteerNavEnv(world="B", robot="husky")
        obs, _ = env.reset(seed=3)
        rng = np.random.default_rng(0)
        out = [obs]
        for _ in range(15):
            obs, *_ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
            out.append(obs)
        env.close()
        return np.array(out)

    np.testing.assert_array_equal(rollout(), rollout())


def test_icr_switch_robot_turns_as_its_model_says():
    model = IcrKinematicModel(track_width=Husky.TRACK_WIDTH, chi=0.5, e=0.0)
    env = ss.SkidSteerNavEnv(world="B", robot="icr", icr_model=model)
    env.reset(seed=0)
    env.robot.apply(0.0, 0.8)  # the controller inverts the model: the command is executed
    assert env.robot.state().omega == pytest.approx(0.8)
    env.close()


# -- TD3 and its statistics --------------------------------------------------------------------


def test_linear_decay_noise_schedule():
    noise = LinearDecayGaussianNoise(2, 1.0, 0.1, decay_steps=10, seed=0)
    sigmas = []
    for _ in range(12):
        sigmas.append(noise.sigma)
        noise()
    assert sigmas[0] == 1.0 and sigmas[5] == pytest.approx(0.55)
    assert sigmas[10:] == pytest.approx([0.1, 0.1])
    with pytest.raises(ValueError):
        LinearDecayGaussianNoise(2, 0.1, 1.0, 10)


def test_qstat_td3_records_one_row_per_episode_and_round_trips(tmp_path):
    from roughnav.agents.td3 import QStatTD3

    env = train.make_env("B", "diffdrive")
    model = QStatTD3("MlpPolicy", env, learning_starts=50, batch_size=16, train_freq=(1, "episode"),
                     gradient_steps=-1, policy_kwargs={"net_arch": [16, 16]}, seed=0)  # fmt: skip
    model.learn(400)
    stats = pd.DataFrame(model.q_stats)
    assert len(stats) >= 1
    assert stats["gradient_steps"].sum() == stats["updates"].iloc[-1] == model._n_updates
    assert (stats["q_max"] >= stats["q_avg"]).all() and (stats["loss"] >= 0).all()
    model.save(tmp_path / "m.zip")
    loaded = QStatTD3.load(tmp_path / "m.zip", device="cpu")
    assert loaded.q_stats == []  # not saved with the model
    obs, _ = env.reset(seed=0)
    np.testing.assert_allclose(loaded.predict(obs, deterministic=True)[0],
                               model.predict(obs, deterministic=True)[0])  # fmt: skip
    env.close()


def test_gradient_ratio_scales_the_gradient_steps_after_each_episode():
    from roughnav.agents.td3 import QStatTD3

    env = train.make_env("B", "diffdrive")
    model = QStatTD3("MlpPolicy", env, learning_starts=50, batch_size=16, train_freq=(1, "episode"),
                     gradient_steps=-1, policy_kwargs={"net_arch": [16, 16]}, seed=0)  # fmt: skip
    model.learn(100)  # fills the replay buffer
    model.q_stats, updates = [], model._n_updates
    model.gradient_ratio = 0.5
    model.train(7, 16)  # an episode of 7 steps: round(3.5) = 4 gradient steps
    model.train(1, 16)  # never fewer than one
    assert [r["gradient_steps"] for r in model.q_stats] == [4, 1]
    assert model._n_updates == updates + 5
    model.gradient_ratio = 1.0
    model.train(7, 16)
    assert model.q_stats[-1]["gradient_steps"] == 7
    env.close()
    with pytest.raises(ParameterError, match="gradient_ratio"):
        registry.resolve("td3_skid_steer", "quick", overrides={"gradient_ratio": 0})
    quick = registry.resolve("td3_skid_steer", "quick")
    assert quick.gradient_ratio * quick.batch_size == 40  # Cimurs' samples per env step


@pytest.mark.parametrize("n_steps", [1, 3])
def test_td_targets_sum_n_rewards(n_steps, tmp_path):
    """Every reward 1, no episode end, a target critic that says 1 whatever it is asked and
    never moves (tau 0): a TD target sums the next n rewards and bootstraps with g^n,
    1 + g + ... + g^(n-1) + g^n, except at the newest n - 1 transitions (fewer rewards to sum,
    cut there, and bootstrapped with g^k). With g = 0.5: 1.5 for n = 1; 1.875 for n = 3, and
    1.5 or 1.75 at the cut ones (a target bootstrapped with g instead of g^3 would be 2.25)."""
    import torch
    from stable_baselines3.common.logger import Logger

    from roughnav.agents.td3 import QStatTD3

    env = train.make_env("B", "diffdrive")
    gamma = 0.5
    model = QStatTD3("MlpPolicy", env, gamma=gamma, tau=0.0, n_steps=n_steps, batch_size=64,
                     policy_kwargs={"net_arch": [8]}, seed=0)  # fmt: skip
    model.set_logger(Logger(folder=None, output_formats=[]))
    obs = np.zeros((1, 24), dtype=np.float32)
    for _ in range(200):
        model.replay_buffer.add(obs, obs, np.zeros((1, 2)), np.ones(1), np.zeros(1), [{}])
    with torch.no_grad():
        for param in model.critic_target.parameters():
            param.zero_()
        for q_net in model.critic_target.q_networks:
            q_net[-1].bias.fill_(1.0)
    model.train(20, 64)
    full = sum(gamma**i for i in range(n_steps)) + gamma**n_steps
    assert full == (1.5 if n_steps == 1 else 1.875)
    assert model.q_stats[-1]["q_max"] == pytest.approx(full)
    assert 1.5 - 1e-6 <= model.q_stats[-1]["q_avg"] <= full + 1e-6
    env.close()
    model.save(tmp_path / "m.zip")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # load_model silences SB3's n_steps warning, nothing else
        loaded = evaluate.load_model(tmp_path / "m.zip")
    assert loaded.n_steps == n_steps and loaded.gamma == gamma
    assert getattr(loaded.replay_buffer, "n_steps", 1) == n_steps
    assert registry.resolve("td3_skid_steer", "quick").n_steps == 3
    assert registry.resolve("td3_skid_steer", "paper").n_steps == 1  # Cimurs


# -- analysis ---------------------------------------------------------------------------------


def test_icr_fit_recovers_known_parameters():
    truth = IcrKinematicModel(track_width=Husky.TRACK_WIDTH, chi=0.55, e=0.05, y_icr=-0.1)
    rows = []
    for v_cmd, w_cmd in ((0.5, 0.5), (0.3, -1.0), (0.0, 1.0), (0.8, 0.0)):
        left, right = v_cmd - 0.4 * w_cmd, v_cmd + 0.4 * w_cmd
        v, v_lat, omega = truth.forward(left, right)
        rows += [dict(v_cmd=v_cmd, omega_cmd=w_cmd, v_left=left, v_right=right, v=v,
                      v_lat=v_lat, omega=omega)] * 3  # fmt: skip
    model, table = analysis.icr_fit(pd.DataFrame(rows))
    assert (model.chi, model.e, model.y_icr) == pytest.approx((0.55, 0.05, -0.1), abs=1e-9)
    assert table.loc[table["omega_cmd"] != 0, "chi"].to_numpy() == pytest.approx(0.55)
    assert math.isnan(table.loc[table["omega_cmd"] == 0, "chi"].iloc[0])


def test_simulated_husky_slips_as_its_controller_assumes():
    commands = ((0.5, 0.5), (0.5, -0.5), (0.0, 1.0), (0.0, -1.0))  # symmetric: e near 0
    log = analysis.icr_log(commands=commands, settle_s=0.5, log_s=0.5)
    model, _ = analysis.icr_fit(log)
    # the controller widens the track 1.875 x, so chi is near 1 / 1.875 = 0.53
    assert 0.4 < model.chi < 0.7 and abs(model.e) < 0.1


def _stats(q, loss):
    t = np.arange(1, len(q) + 1) * 100
    return pd.DataFrame({"timestep": t, "q_avg": q, "loss": loss})


def test_convergence_rule():
    flat = _stats(np.r_[np.linspace(0, 50, 50), np.full(50, 50.0)], np.full(100, 10.0))
    assert analysis.converged(flat)["converged"]
    drifting = _stats(np.linspace(0, 100, 100), np.full(100, 10.0))
    r = analysis.converged(drifting)
    # fifths of 20 iterations: mean Q 100 * 89.5 / 99 (last) against 100 * 69.5 / 99
    assert not r["converged"] and r["q_change"] == pytest.approx(20 / 89.5)
    rising_loss = _stats(np.full(100, 50.0), np.linspace(10, 30, 100))
    assert not analysis.converged(rising_loss)["converged"]
    assert not analysis.converged(_stats(np.array([]), np.array([])))["converged"]


def test_run_specs_and_config_errors(tmp_path):
    quick = registry.resolve("td3_skid_steer", "quick")
    assert [s.variant for s in train.run_specs(quick, tmp_path)] == [
        "husky_B", "husky_B", "husky_B", "diffdrive_B", "diffdrive_B", "diffdrive_B"]  # fmt: skip
    only_a = registry.resolve("td3_skid_steer", "quick", overrides={"train_worlds": ["A"]})
    assert {s.variant for s in train.run_specs(only_a, tmp_path)} == {"husky_A"}
    paper = registry.resolve("td3_skid_steer", "paper")
    assert paper.net_arch == (800, 600) and len(paper.seeds) == 5
    assert {s.variant for s in train.run_specs(paper, tmp_path)} == {
        "husky_A", "husky_B", "husky_C", "diffdrive_B"}  # fmt: skip
    with pytest.raises(ParameterError, match="train_worlds"):
        registry.resolve("td3_skid_steer", "quick", overrides={"train_worlds": ["D"]})
    with pytest.raises(ParameterError, match="compare_robots"):
        registry.resolve("td3_skid_steer", "quick", overrides={"compare_robots": ["tank"]})


def test_run_params_are_typed_and_round_trip_through_train_json(tmp_path):
    quick = registry.resolve("td3_skid_steer", "quick")
    specs = train.run_specs(quick, tmp_path)
    for spec in specs:
        assert type(spec.params) is Td3SkidSteerParams
        assert spec.params.total_steps == quick.total_steps
        assert spec.artifacts == ("model.zip", "episodes.csv", "q_stats.csv")
        assert spec.trainer == "roughnav.papers.td3_skid_steer.train:train"
    husky, diff = specs[0].params, specs[-1].params
    assert (husky.world, husky.robot, diff.robot) == ("B", "husky", "diffdrive")
    assert husky.net_arch == (128, 128) and husky.goal_sigma == (1.5, 3.5)
    assert (husky.n_steps, husky.physics_hz, husky.batch_size) == (3, 60.0, 80)
    data = json.loads(json.dumps(params_to_json(husky)))  # as train.json holds it
    assert data["net_arch"] == [128, 128] and data["goal_sigma"] == [1.5, 3.5]
    back = params_from_json(Td3SkidSteerParams, data)
    assert back == husky and isinstance(back.net_arch, tuple)
    assert isinstance(back.goal_sigma, tuple)
    run = tmp_path / "run"
    run.mkdir()
    (run / TRAIN_RECORD).write_text(json.dumps({"params": data}))
    assert load_params(run, Td3SkidSteerParams) == husky
    with pytest.raises(ValueError, match="missing"):
        params_from_json(Td3SkidSteerParams, {k: v for k, v in data.items() if k != "gamma"})


def test_evaluate_cli_errors_name_the_parameter(tmp_path, monkeypatch):
    with pytest.raises(ParameterError, match="env"):
        evaluate.evaluate_cli("quick", "D", 1, 0)
    with pytest.raises(ParameterError, match="agent"):
        evaluate.evaluate_cli("quick", "B", 1, 0, agent="tank_B")
    monkeypatch.setattr("roughnav.paths.RESULTS_DIR", tmp_path)
    with pytest.raises(ParameterError, match="no saved agents"):
        evaluate.evaluate_cli("quick", "B", 1, 0)
    seed_dir = tmp_path / "td3_skid_steer" / "quick" / "agents" / "husky_B" / "seed0"
    seed_dir.mkdir(parents=True)
    (seed_dir / "model.zip").write_bytes(b"")
    with pytest.raises(ParameterError, match=r"no train\.json"):
        evaluate.evaluate_cli("quick", "B", 1, 0)
    # with its record, the CLI tests at the recorded physics rate and goal spread
    quick = registry.resolve("td3_skid_steer", "quick")
    params = replace(train.run_params(quick, "B", "husky"), physics_hz=60.0, goal_sigma=(1, 2))
    record = {"params": params_to_json(params)}
    (seed_dir / TRAIN_RECORD).write_text(json.dumps(record))
    calls = []
    monkeypatch.setattr(evaluate, "evaluate_agent", lambda *a: calls.append(a) or {"success": 1.0})
    out = evaluate.evaluate_cli("quick", "A", 3, 5)
    assert calls == [(seed_dir / "model.zip", "A", 3, 5, "husky", 60.0, (1, 2))]
    assert out["per_seed"] == {"seed0": {"success": 1.0}}


def test_physics_rate_check_compares_each_rate_with_the_finest(monkeypatch):
    """Synthetic logs: at rate r every yaw rate is (1 + 240 / r / 100 - 0.01) times 240 Hz's
    (120 Hz: +1 %, 60 Hz: +3 %), speeds 2 % slower below 240 Hz; chi is the rate / 1000."""
    from types import SimpleNamespace

    def fake_log(physics_hz):
        k = 240.0 / physics_hz / 100 - 0.01
        rows = [{"v_cmd": v, "omega_cmd": w, "v": v * (1 - 0.02 * (physics_hz < 240)),
                 "omega": w * (1 + k), "v_lat": 0.0, "v_left": 0.0, "v_right": 0.0}
                for v, w in [(0.0, 1.0), (0.5, 0.0), (0.5, -0.5)] for _ in range(3)]  # fmt: skip
        return pd.DataFrame(rows).assign(hz=physics_hz)

    monkeypatch.setattr(analysis, "icr_log", fake_log)
    monkeypatch.setattr(
        analysis, "icr_fit", lambda log: (SimpleNamespace(chi=log["hz"].iloc[0] / 1000), None)
    )
    table = analysis.physics_rate_check((240.0, 120.0, 60.0)).set_index("physics_hz")
    np.testing.assert_allclose(table["yaw rate: max rel. diff"], [0.0, 0.01, 0.03], atol=1e-12)
    np.testing.assert_allclose(table["yaw rate: mean rel. diff"], [0.0, 0.01, 0.03], atol=1e-12)
    np.testing.assert_allclose(table["speed: max rel. diff"], [0.0, 0.02, 0.02], atol=1e-12)
    assert list(table["chi"]) == [0.24, 0.12, 0.06]
    assert list(table["steps per action"]) == [24, 12, 6]
    assert (table["env step (ms)"] > 0).all()


def test_episode_metrics_and_near_goal_excess():
    table = pd.DataFrame(
        [
            dict(outcome="success", time_s=4.0, path_m=3.0, near_goal_s=2.5,
                 near_goal_excess_s=2.0),
            dict(outcome="collision", time_s=1.0, path_m=1.0, near_goal_s=0.0,
                 near_goal_excess_s=float("nan")),
            dict(outcome="timeout", time_s=50.0, path_m=9.0, near_goal_s=0.0,
                 near_goal_excess_s=float("nan")),
            dict(outcome="success", time_s=2.0, path_m=1.0, near_goal_s=0.5,
                 near_goal_excess_s=0.0),
        ]
    )  # fmt: skip
    m = evaluate.episode_metrics(table)
    assert (m["success"], m["collision"], m["timeout"]) == (0.5, 0.25, 0.25)
    assert (m["time_s"], m["path_m"], m["near_goal_s"], m["near_goal_excess_s"]) == (
        3.0, 2.0, 1.5, 1.0)  # fmt: skip


def test_near_obstacle_exploration_spells():
    from roughnav.agents.td3 import NearObstacleExploration

    rule = NearObstacleExploration(slice(0, 2), scale=10.0, distance=0.95, probability=1.0, seed=0)
    far = np.array([0.5, 0.5, 0.01], dtype=np.float32)  # entry 2 is not "front"
    assert rule(far) is None
    near = np.array([0.09, 0.5, 0.5], dtype=np.float32)  # 0.9 m < 0.95 m
    spell = [rule(near)]
    while rule.remaining > 0:
        spell.append(rule(far))  # a spell, once started, runs on wherever the robot goes
    assert 8 <= len(spell) < 15
    assert all(a[0] == -1.0 and a[1] == spell[0][1] for a in spell)
    assert rule(far) is None
    never = NearObstacleExploration(slice(0, 2), 10.0, 0.95, probability=0.0)
    assert never(near) is None


def test_trainer_stores_the_near_obstacle_actions_it_takes(tmp_path):
    from roughnav.agents.td3 import NearObstacleExploration, QStatTD3

    env = train.make_env("B", "diffdrive")
    model = QStatTD3("MlpPolicy", env, learning_starts=10, batch_size=8, train_freq=(1, "episode"),
                     gradient_steps=-1, policy_kwargs={"net_arch": [8]}, seed=0)  # fmt: skip
    # distance 20 m: always "near", probability 1: every action is a reversing spell
    model.near_obstacle = NearObstacleExploration(slice(7, 13), 10.0, 20.0, probability=1.0)
    model.learn(30)
    actions = model.replay_buffer.actions[: model.replay_buffer.pos, 0]
    assert np.all(actions[:, 0] == -1.0)
    env.close()


def test_q_statistics_are_placed_at_the_env_step_they_ran(tmp_path):
    """One training iteration per episode after the warm-up, at that episode's last step,
    with round(ratio x its length) gradient steps (never fewer than one)."""
    # smoke trains 600 steps: the first episode (at most 500 steps) ends within the warm-up
    overrides = {"learning_starts": 500, "gradient_ratio": 0.5, "n_steps": 3}
    config = registry.resolve("td3_skid_steer", "smoke", overrides=overrides)
    spec = next(s for s in train.run_specs(config, tmp_path) if s.variant == "diffdrive_B")
    spec.run_dir.mkdir(parents=True)
    train.train(spec, spec.run_dir, Progress())
    stats = pd.read_csv(spec.run_dir / "q_stats.csv")
    episodes = pd.read_csv(spec.run_dir / "episodes.csv")
    trained = episodes[episodes["timestep"] > 500]
    assert len(episodes) > len(stats) == len(trained) >= 1
    steps = analysis.iteration_steps(stats, episodes, 500)
    np.testing.assert_array_equal(steps, trained["timestep"].to_numpy())
    expected = [max(1, round(0.5 * n)) for n in trained["length"]]
    assert list(stats["gradient_steps"]) == expected
    q = analysis.load_q_stats([spec])
    assert list(q["timestep"]) == list(steps) and q["timestep"].iloc[-1] >= config.total_steps
    with pytest.raises(ValueError, match="iterations"):
        analysis.iteration_steps(stats, episodes.iloc[:-1], 500)
    with pytest.raises(ValueError, match="iterations"):
        analysis.iteration_steps(stats, episodes, 0)
    model = evaluate.load_model(spec.run_dir / "model.zip")  # the trainer passed n_steps through
    assert model.n_steps == 3 and model.replay_buffer.n_steps == 3


def test_step_bins_put_late_episodes_in_the_last_bin():
    # bins of 100 steps over 1000: 1 -> 100, 100 -> 100, 101 -> 200, 1000 -> 1000, 1350 -> 1000
    got = analysis._step_bins([0, 1, 100, 101, 1000, 1350], 1000, 10)
    assert list(got) == [100, 100, 100, 200, 1000, 1000]
    # quick: 100k steps in 30 bins of 3333.3; the last bin ends at 100k exactly
    assert list(analysis._step_bins([3333, 3334, 99_999, 100_400], 100_000, 30)) == [
        3333, 6667, 100_000, 100_000]  # fmt: skip


def test_break_even_gamma_and_config_defaults_agree_with_the_env():
    assert ss.break_even_gamma(0.5) == pytest.approx(0.97)
    assert ss.lingering_value(ss.break_even_gamma(0.8), 0.8) == pytest.approx(100.0)
    paper = registry.resolve("td3_skid_steer", "paper")
    assert (paper.goal_sigma_start, paper.goal_sigma_end) == ss.GOAL_SIGMA
    assert paper.gamma <= ss.break_even_gamma()  # arriving is worth at least stopping short


# -- the verdicts: test episodes, estimates, rules, causes (issue 17) -------------------------


def _episodes(variant, seed, world, outcomes, excess=None):
    """Hand-made test episodes of one run: outcome per episode, near-goal excess on successes."""
    excess = excess or [1.5] * len(outcomes)
    return pd.DataFrame(
        [
            {"variant": variant, "seed": seed, "world": world, "episode": k, "outcome": o,
             "steps": 10, "time_s": 1.0, "path_m": 1.0, "start_distance_m": 2.0,
             "near_goal_s": 1.0, "min_clearance_m": 1.0,
             "near_goal_excess_s": x if o == "success" else float("nan")}
            for k, (o, x) in enumerate(zip(outcomes, excess, strict=True))
        ]
    )  # fmt: skip


S, C, T = "success", "collision", "timeout"


def _test_set():
    """husky_B: 2 seeds x 4 episodes in A, B and C; diffdrive_B in B. Success in B: seed 0
    2/4, seed 1 3/4 (mean 0.625); the ideal drive 4/4 and 3/4 (0.875)."""
    frames = [
        _episodes("husky_B", 0, "B", [S, S, C, T], excess=[0.5, 2.0, 0, 0]),
        _episodes("husky_B", 1, "B", [S, S, S, C], excess=[1.0, 1.2, 3.0, 0]),
        _episodes("diffdrive_B", 0, "B", [S, S, S, S]),
        _episodes("diffdrive_B", 1, "B", [S, S, S, C]),
    ]
    for world in ("A", "C"):
        frames += [_episodes("husky_B", 0, world, [S, C, C, T]),
                   _episodes("husky_B", 1, world, [S, S, C, C])]  # fmt: skip
    return evaluate.episode_outcomes(pd.concat(frames, ignore_index=True))


def test_episode_outcomes_mark_each_outcome_and_the_pauses():
    out = _test_set()
    b0 = out[(out["variant"] == "husky_B") & (out["seed"] == 0) & (out["world"] == "B")]
    assert list(b0["success"]) == [1, 1, 0, 0] and list(b0["collision"]) == [0, 0, 1, 0]
    assert list(b0["timeout"]) == [0, 0, 0, 1]
    # excess 0.5 s: no pause, 2.0 s: a pause (> 1 s); no pause value off the successes
    assert list(b0["paused"].iloc[:2]) == [0.0, 1.0] and b0["paused"].iloc[2:].isna().all()
    b1 = out[(out["variant"] == "husky_B") & (out["seed"] == 1) & (out["world"] == "B")]
    assert list(b1["paused"].iloc[:3]) == [0.0, 1.0, 1.0]  # 1.0 s exactly is no pause


def test_per_seed_tables_of_the_test_episodes():
    out = _test_set()
    per_seed = evaluate.per_seed_metrics(out)
    assert list(per_seed.columns[:3]) == ["variant", "seed", "world"]
    first = per_seed.iloc[0]
    assert (first["variant"], first["seed"], first["world"]) == ("husky_B", 0, "B")
    assert (first["success"], first["collision"], first["timeout"], first["episodes"]) == (
        0.5, 0.25, 0.25, 4)  # fmt: skip
    assert first["near_goal_excess_s"] == pytest.approx(1.25)  # mean of 0.5 and 2.0
    inputs = evaluate.claim_inputs_per_seed(out).set_index(["variant", "seed", "world"])
    assert inputs.loc[("husky_B", 1, "B"), "pause_share"] == pytest.approx(2 / 3)
    assert inputs.loc[("husky_B", 1, "B"), "successes"] == 3
    assert inputs.loc[("diffdrive_B", 0, "B"), "success"] == 1.0


def test_evaluate_episodes_tests_husky_everywhere_and_others_in_b(monkeypatch, tmp_path):
    quick = registry.resolve("td3_skid_steer", "quick", overrides={"eval_episodes": 2})
    specs = train.run_specs(quick, tmp_path)
    calls = []

    def fake_run(policy, world, robot, n, seed, hz, sigma):
        calls.append((world, robot, n, seed))
        table = pd.DataFrame({"episode": range(n), "outcome": [S, C][:n], "time_s": 1.0,
                              "path_m": 1.0, "near_goal_s": 0.5,
                              "near_goal_excess_s": [0.0, float("nan")][:n]})  # fmt: skip
        table.attrs["trajectories"] = [[(0, 0)]] * n
        return table

    monkeypatch.setattr(evaluate, "run_episodes", fake_run)
    monkeypatch.setattr(evaluate.Td3Policy, "load", classmethod(lambda cls, path: None))
    monkeypatch.setattr(evaluate, "parallel_map", lambda fn, items, desc: [fn(x) for x in items])
    episodes = evaluate.evaluate_episodes(quick, specs)
    husky = episodes[episodes["variant"] == "husky_B"]
    assert sorted(set(husky["world"])) == ["A", "B", "C"]
    assert set(episodes.loc[episodes["variant"] == "diffdrive_B", "world"]) == {"B"}
    seeds = len(quick.seeds)  # 2 episodes x seeds x (the Husky in A, B, C + the diff drive in B)
    assert len(episodes) == 2 * seeds * (3 + 1) and episodes.attrs == {}
    assert {c[3] for c in calls} == {s.seed + evaluate.EVAL_SEED_OFFSET for s in specs}
    per_seed = evaluate.evaluate_runs(quick, specs)
    pd.testing.assert_frame_equal(per_seed, evaluate.per_seed_metrics(episodes))
    assert (per_seed["success"] == 0.5).all() and (per_seed["episodes"] == 2).all()


def test_eq11_table_shows_every_gamma_to_its_precision():
    table = analysis.eq11_table()
    shown = analysis.eq11_display(table)
    assert list(shown["gamma"]) == ["0.9", "0.95", "0.97", "0.99", "0.99999"]  # not "1.0"
    assert list(shown["horizon 1/(1-gamma) (steps)"]) == [
        "10.0", "20.0", "33.3", "100.0", "100,000.0"]  # fmt: skip
    # standing at 1 m pays 1/1 + 1 = 2 a step: 2 / (1 - 0.9) = 20
    assert table["value of standing at 1.0 m"].iloc[0] == pytest.approx(20.0)
    assert shown["value of standing at 1.0 m"].iloc[-1] == "200,000.0"
    assert (table["arriving"] == 100.0).all()


def _sweep():
    """An envs sweep's merged table: A with final_q_change rows, C only with binned curves
    (q_avg 40 in the fourth fifth, 50 in the last: q_change |50 - 40| / 50 = 0.2), B's Husky
    tested in A (test success 0.9 and 0.7)."""
    rows = [{"train_worlds": "A", "variant": "husky_A", "seed": s, "world": "A",
             "timestep": float("nan"), "metric": "final_q_change", "value": q}
            for s, q in ((0, 0.04), (1, 0.06))]  # fmt: skip
    for seed in (0, 1):
        for t in range(100, 1001, 100):
            q = 50.0 if t > 800 else 40.0 if t > 600 else float(t) / 20
            for metric, value in (("q_avg", q), ("loss", 1.0)):
                rows.append({"train_worlds": "C", "variant": "husky_C", "seed": seed,
                             "world": "C", "timestep": float(t), "metric": metric,
                             "value": value})  # fmt: skip
        rows.append({"train_worlds": "B", "variant": "husky_B", "seed": seed, "world": "A",
                     "timestep": float("nan"), "metric": "test_success",
                     "value": (0.9, 0.7)[seed]})  # fmt: skip
    rows.append({"train_worlds": "A", "variant": "husky_A", "seed": 0, "world": "B",
                 "timestep": float("nan"), "metric": "test_success", "value": 0.1})  # fmt: skip
    return pd.DataFrame(rows)


def test_q_change_from_a_sweep_and_from_this_run():
    swept = analysis.sweep_q_change(_sweep())
    got = {(r["world"], r["seed"]): (r["q_change"], r["source"]) for _, r in swept.iterrows()}
    assert got[("A", 0)] == (0.04, "envs sweep") and got[("A", 1)][0] == 0.06
    assert got[("C", 0)][0] == pytest.approx(0.2) and "binned" in got[("C", 0)][1]
    runs = pd.DataFrame({"world": ["C"], "seed": [0], "q_change": [0.01]})
    both = analysis.q_changes(runs, _sweep())
    assert list(zip(both["world"], both["source"], strict=True)) == [
        ("A", "envs sweep"),
        ("A", "envs sweep"),
        ("C", "this run"),
    ]  # this run's C wins
    assert analysis.q_changes(runs).equals(runs.assign(source="this run"))


def test_sweep_rows_carry_the_convergence_rule_q_change():
    t1 = pd.DataFrame([{"world": "B", "seed": 0, "wall_h": 0.1, "q_max": 2.0, "q_avg": 1.0,
                        "loss": 0.5, "q_change": 0.03, "converged": True}])  # fmt: skip
    empty = pd.DataFrame(columns=["variant", "seed", "world", "success", "collision"])
    binned = pd.DataFrame(columns=["variant", "seed", "timestep", "q_avg", "q_max", "loss"])
    rows = analysis.sweep_rows(empty, t1, binned)
    assert {"metric": "final_q_change", "value": 0.03, "variant": "husky_B", "seed": 0,
            "world": "B"} in rows  # fmt: skip


def test_deviations_are_computed_from_the_config():
    quick = registry.resolve("td3_skid_steer", "quick")
    paper = registry.resolve("td3_skid_steer", "paper")
    used = analysis.deviations(quick, paper)
    assert not any(";" in d for d in used)  # verdicts join them with "; "
    assert any("gamma 0.97" in d for d in used)
    budget = next(d for d in used if "deviation 6" in d)
    assert "total_steps 100000 vs 300000" in budget and "net_arch 128x128 vs 800x600" in budget
    assert "seeds" not in budget and "eval_episodes" not in budget  # not the paper's setup
    own = analysis.deviations(paper, paper)
    assert not any("deviation 6" in d for d in own) and len(own) == len(used) - 1
    cimurs = registry.resolve("td3_skid_steer", "paper", overrides={"gamma": 0.99999})
    assert not any("deviation 3" in d for d in analysis.deviations(cimurs, paper))


def test_claim_estimates_known_answers():
    q = pd.DataFrame({"world": ["B", "B", "A"], "seed": [0, 1, 0],
                      "q_change": [0.02, 0.04, float("nan")],
                      "source": "this run"})  # fmt: skip
    got = analysis.claim_estimates(_test_set(), q, "husky_B", ("B",))
    assert got["q_change_B"].value == pytest.approx(0.03)
    assert got["q_change_B"].method.startswith("per-seed values only")
    assert got["q_change_B"].n == "2 seeds"
    assert "too short" in got["q_change_A"] and "no Husky trained in C" in got["q_change_C"]
    success_b = got["transfer_success_B"]
    assert success_b.value == pytest.approx(0.625)  # mean of 2/4 and 3/4
    assert success_b.method.startswith(TWO_LEVEL) and success_b.n == "2 seeds × 4 episodes"
    assert 0.25 <= success_b.low <= 0.625 <= success_b.high <= 1.0
    assert got["transfer_collision_A"].value == pytest.approx(0.5)  # 2/4 and 2/4
    assert got["transfer_success_C"].value == pytest.approx(0.375)  # 1/4 and 2/4
    diff = got["success_diffdrive_minus_husky_B"]
    assert diff.value == pytest.approx(0.875 - 0.625) and "A − B" in diff.method
    # successes in B: seed 0 pauses in 1 of 2, seed 1 in 2 of 3
    assert got["pause_share"].value == pytest.approx((1 / 2 + 2 / 3) / 2)
    only_a = analysis.claim_estimates(_test_set().iloc[:0], q.iloc[:0], "husky_A", ("A",))
    assert all(isinstance(v, str) for v in only_a.values())
    assert "no Husky trained in B" in only_a["transfer_success_A"]


def test_sweep_estimates_are_per_seed_only():
    got = analysis.sweep_estimates(_sweep())
    assert got["q_change_A"].value == pytest.approx(0.05) and got["q_change_A"].n == "2 seeds"
    assert got["q_change_C"].value == pytest.approx(0.2)
    assert got["transfer_success_A"].value == pytest.approx(0.8)  # husky_B's, not husky_A's
    assert "no episodes" in got["transfer_success_A"].method
    assert "transfer_collision_A" not in got and "q_change_B" not in got


def _claims():
    return verdicts.claims(registry.get("td3_skid_steer").facts())


def _est(low, high):
    return Estimate((low + high) / 2, low, high, 3, "hand-made", "3 seeds")


@pytest.mark.parametrize(
    ("claim", "low", "high", "expected"),
    [
        ("converges_B", 0.02, 0.06, "reproduced with deviations"),  # every seed within 10 %
        ("converges_B", 0.15, 0.30, "not reproduced"),  # the average Q still moves
        ("converges_C", 0.05, 0.15, "inconclusive"),
        ("not_converged_A", 0.15, 0.30, "reproduced with deviations"),  # A keeps moving
        ("not_converged_A", 0.02, 0.06, "not reproduced"),  # A settles as B does
        ("transfer_success_C", 0.86, 0.95, "reproduced with deviations"),
        ("transfer_success_C", 0.40, 0.55, "not reproduced"),
        ("transfer_collision_B", 0.00, 0.08, "reproduced with deviations"),
        ("transfer_collision_B", 0.15, 0.30, "not reproduced"),
        ("skid_steer_harder", 0.08, 0.20, "reproduced with deviations"),
        ("skid_steer_harder", -0.04, 0.04, "not reproduced"),  # a tie fails
        ("pauses_near_goal", 0.00, 0.03, "not reproduced"),
    ],
)
def test_each_rule_can_pass_and_fail_on_plausible_outcomes(claim, low, high, expected):
    """The convergence rule discriminates: the same outcome cannot pass as converged in B and
    as not converged in A."""
    claims = _claims()
    metric = claims[claim].rule.metric
    rows = analysis.judge_claims(claims, {metric: _est(low, high)}, ["a deviation"])
    row = next(r for r in rows if r.claim.id == claim)
    assert row.verdict.verdict == expected
    assert "a deviation" in row.verdict.reason


def test_judge_claims_names_what_is_missing_and_keeps_table1_untested():
    claims = _claims()
    rows = analysis.judge_claims(claims, {"q_change_B": _est(0.02, 0.06)}, ["a deviation"])
    assert [r.claim.id for r in rows] == list(claims)  # every claim, in the yaml's order
    by_id = {r.claim.id: r for r in rows}
    assert by_id["table1_values"].verdict.verdict == "not tested"
    assert "gamma 0.99999" in by_id["table1_values"].verdict.reason
    assert by_id["pauses_near_goal"].verdict.verdict == "not tested"
    assert "computes no pause_share" in by_id["pauses_near_goal"].verdict.reason
    table = verdicts.verdict_table(rows)
    assert verdicts.recompute(table) == []
    labelled = analysis.judge_claims(claims, {"q_change_B": _est(0.02, 0.06)}, label="paper",
                                     measured_only=True)  # fmt: skip
    assert [r.claim.id for r in labelled] == ["converges_B"] and labelled[0].label == "paper"
    assert labelled[0].verdict.verdict == "reproduced"  # no deviations passed


def test_every_claim_not_reproduced_gets_a_computed_cause():
    claims = _claims()
    testable = [c for c in claims.values() if c.rule.testable]
    # every testable claim not reproduced: each needs its cause, or found_paragraph raises
    far = {"q_change_B": _est(0.5, 0.6), "q_change_C": _est(0.5, 0.6),
           "q_change_A": _est(0.01, 0.02), "success_diffdrive_minus_husky_B": _est(-0.02, 0.02),
           "pause_share": _est(0.0, 0.01)}  # fmt: skip
    far |= {c.rule.metric: _est(0.3, 0.4) for c in testable if c.rule.metric not in far}
    far |= {f"transfer_collision_{w}": _est(0.5, 0.6) for w in "ABC"}
    rows = analysis.judge_claims(claims, far)
    assert {r.verdict.verdict for r in rows if r.claim.rule.testable} == {"not reproduced"}
    quick = registry.resolve("td3_skid_steer", "quick")
    paper = registry.resolve("td3_skid_steer", "paper")
    causes = analysis.likely_causes(_test_set(), quick, paper, (0.48, 0.64))
    paragraphs = analysis.found_paragraphs(rows, causes)
    assert len(paragraphs) == len(rows)
    text = {r.claim.id: p for r, p in zip(rows, paragraphs, strict=True)}
    assert "Likely cause: training stops after 100,000 steps, 33% of" in text["converges_B"]
    # husky_B in C: collisions 2/4 and 2/4 (mean 50 %), time-outs 1/4 and 0 (12.5 %)
    assert "in C 50% of the test episodes end in a collision and 12% time out" in (
        text["transfer_success_C"])  # fmt: skip
    assert "chi 0.48 to 0.64" in text["skid_steer_harder"]
    assert "See section 7" in text["transfer_success_A"]
    # without test episodes (a sweep's rows) the transfer causes still exist
    bare = analysis.likely_causes(_test_set().iloc[:0], paper, paper, (0.5, 0.6))
    assert "trained in B only, never in A" in bare["transfer_success_A"]
    assert "even at the paper profile's" in bare["converges_B"]


def test_trajectory_figure_has_a_legend_for_every_colour_and_marker():
    def run(outcomes):
        table = pd.DataFrame({"outcome": outcomes})
        table.attrs["trajectories"] = [[(0.0, 0.0), (1.0, 1.0)] for _ in outcomes]
        table.attrs["goals"] = [(2.0, 2.0) for _ in outcomes]
        return table

    fig = figures.plot_trajectories({"A": run([S, C]), "B": run([T]), "C": run([C])})
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["path: success", "path: collision", "path: time-out",
                      "start (path's colour)", "goal", "collision", "obstacle", "wall"]  # fmt: skip
    crosses = [line for ax in fig.axes for line in ax.lines if line.get_marker() == "x"]
    assert len(crosses) == 2  # one where each collision ended
    assert all(ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)" for ax in fig.axes)
    plt.close(fig)


def test_curve_legends_name_the_band_only_when_there_is_one():
    binned = pd.DataFrame({"variant": "husky_B", "seed": [0, 0, 1, 1], "timestep": [1, 2] * 2,
                           "q_avg": 1.0, "q_max": 2.0, "loss": 0.5})  # fmt: skip
    fig = figures.plot_q_stats(binned, ["husky_B"])
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert texts == ["husky_B: mean over seeds (n=2)", "shaded: min-max over seeds"]
    assert fig.axes[0].get_xlabel() == "training step (environment steps)"
    plt.close(fig)
    fig = figures.plot_q_stats(binned[binned["seed"] == 0], ["husky_B"])
    assert len(fig.axes[0].get_legend().get_texts()) == 1
    plt.close(fig)
