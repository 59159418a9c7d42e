"""ddpg_mapless: the paper's reward, the 14-D observation, evaluation, the CLI."""

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from matplotlib.container import BarContainer

import roughnav.experiment as experiment
import roughnav.paths
from roughnav import registry, verdicts
from roughnav.agents.policy import FunctionPolicy
from roughnav.config import ParameterError, params_from_json, params_to_json
from roughnav.envs import mapless
from roughnav.envs.flat import FlatNavEnv
from roughnav.envs.mapless import (
    COLLISION_RANGE,
    RANGE_NORMALISATION,
    MaplessNavEnv,
    TaiReward,
)
from roughnav.envs.rewards import StepContext
from roughnav.evaluation import TWO_LEVEL, aggregate
from roughnav.experiment import (
    AGENTS_DIR,
    MODEL_FILE,
    TRAIN_RECORD,
    Progress,
    RunSpec,
    load_params,
)
from roughnav.papers.ddpg_mapless import analysis, figures, train
from roughnav.papers.ddpg_mapless import evaluate as ev
from roughnav.papers.ddpg_mapless.config import (
    TEST_FLOOR_VARIANT,
    DdpgMaplessConfig,
    DdpgMaplessParams,
)


def ctx(**kw):
    base = dict(distance=1.0, prev_distance=1.0, heading_error=0.0, min_range=1.0, clearance=1.0,
                reached=False, collided=False, flipped=False, v=0.25, omega=0.0, v_max=0.5,
                omega_max=0.5, dt=0.1)  # fmt: skip
    base.update(kw)
    return StepContext(**base)


def test_reward_hand_computed_cases():
    r = TaiReward()
    # 500 (d_{t-1} - d_t): 4 cm closer is +20, 2 cm further is -10
    assert r(ctx(prev_distance=1.00, distance=0.96)) == pytest.approx(
        {"arrive": 0.0, "collision": 0.0, "progress": 20.0}
    )
    assert sum(r(ctx(prev_distance=1.00, distance=1.02)).values()) == pytest.approx(-10.0)
    assert r(ctx(reached=True, distance=0.1, prev_distance=0.15))["arrive"] == 120.0
    assert sum(r(ctx(reached=True, distance=0.1, prev_distance=0.15)).values()) == 120.0
    assert sum(r(ctx(collided=True, distance=0.9, prev_distance=1.0)).values()) == -100.0


def test_observation_layout_is_14_normalised_values():
    env = MaplessNavEnv(world="b")
    obs, _ = env.reset(seed=4)
    assert obs.shape == (14,) and env.observation_space.shape == (14,)
    assert np.all(obs[:10] >= 0.0) and np.all(obs[:10] <= 1.0)
    # the ten beams span the front 180 degrees, beam 0 to the right
    np.testing.assert_allclose(env.lidar.angles[[0, -1]], [-math.pi / 2, math.pi / 2])
    # a wall straight ahead at a known distance reads (distance - 0) / 3.5 on the middle beams
    env.robot.reset(1.0, -1.0, 0.0)  # facing +x, the wall at x = 2 is 1 m ahead
    obs = env.set_goal((-1.5, -1.5))
    front = obs[4:6]  # beams at -10 and +10 degrees
    np.testing.assert_allclose(front, 1.0 / math.cos(math.radians(10)) / RANGE_NORMALISATION,
                               rtol=1e-3)  # fmt: skip
    s = env.robot.state()
    d = math.hypot(-1.5 - s.x, -1.5 - s.y)
    assert obs[10] == pytest.approx(d / env.distance_scale, abs=1e-6)
    bearing = math.atan2(-1.5 - s.y, -1.5 - s.x)
    assert obs[11] == pytest.approx(bearing / math.pi, abs=1e-6)
    env.close()


def test_action_maps_to_paper_velocity_limits():
    env = MaplessNavEnv(world="a")
    env.reset(seed=0)
    env.robot.reset(0.0, 0.0, 0.0)
    env.step(np.array([1.0, 1.0]))  # full speed, full left turn
    s = env.robot.state()
    assert s.v == pytest.approx(0.5) and s.omega == pytest.approx(0.5)
    env.step(np.array([-1.0, -1.0]))  # stop, full right turn: never reverses
    s = env.robot.state()
    assert s.v == pytest.approx(0.0) and s.omega == pytest.approx(-0.5)
    env.close()


def test_collision_is_min_range_below_c_o():
    env = MaplessNavEnv(world="a")
    env.reset(seed=0)
    # 0.21 m from the wall at x = 2: free; the next step at 0.5 m/s (5 cm) crosses 0.2 m
    env.robot.reset(2.0 - COLLISION_RANGE - 0.01, 0.0, 0.0)
    env.goal = (-1.5, 0.0)
    _, reward, terminated, _, info = env.step(np.array([1.0, 0.0]))
    assert terminated and info["collision"] and reward == -100.0
    env.close()


def test_registered_id_and_worlds():
    for world in ("a", "b", "b_random", "unseen1", "unseen2", "moving"):
        env = gym.make("roughnav/MaplessNav-v0", world=world)
        env.reset(seed=0)
        assert env.spec.max_episode_steps == 250
        env.close()
    with pytest.raises(ValueError, match="world: unknown 'c'"):
        MaplessNavEnv(world="c")


def test_unseen_worlds_are_fixed_whatever_the_episode_seed():
    a, b = MaplessNavEnv(world="unseen1"), MaplessNavEnv(world="unseen1")
    a.reset(seed=1)
    b.reset(seed=2)
    assert a.arena.layout == b.arena.layout
    assert len(a.arena.layout.obstacles) == 5
    a.close()
    b.close()


@pytest.fixture(scope="module")
def tiny_agent(tmp_path_factory):
    root = tmp_path_factory.mktemp("agents")
    config = DdpgMaplessConfig.for_profile("smoke")
    spec = next(s for s in train.run_specs(config, root) if s.variant == "curriculum")
    out = root / "trained"
    out.mkdir()
    progress = Progress()
    summary = train.train(spec, out, progress)
    return out / "model.zip", summary, progress.local, config


def test_training_saves_model_and_episode_log(tiny_agent):
    model_path, summary, steps, config = tiny_agent
    assert model_path.exists()
    assert steps == config.steps_stage_a + config.steps_stage_b
    episodes = (model_path.parent / "episodes.csv").read_text().splitlines()
    assert episodes[0] == "timestep,stage,return,length,goals,collision"
    assert summary["episodes"] == len(episodes) - 1


def test_evaluation_counts_every_target_once(tiny_agent):
    model_path, *_ = tiny_agent
    metrics = ev.target_metrics(ev.drive(model_path, "unseen1", n_targets=7, seed=3))
    assert metrics["targets"] == 7
    assert metrics["success"] + metrics["collision"] + metrics["timeout"] == pytest.approx(1.0)
    again = ev.target_metrics(ev.drive(model_path, "unseen1", n_targets=7, seed=3))
    assert again == pytest.approx(metrics, nan_ok=True)


def test_run_specs_cover_curriculum_and_ablation_with_equal_budgets():
    config = DdpgMaplessConfig.for_profile("quick")
    specs = train.run_specs(config, Path("/tmp/x"))
    assert {(s.variant, s.seed) for s in specs} == {
        (v, s) for v in ("curriculum", "scratch") for s in config.seeds
    }
    totals = {s.variant: sum(n for _, n in s.params.stages) for s in specs}
    assert totals["curriculum"] == totals["scratch"]
    assert isinstance(specs[0], RunSpec)


def test_evaluate_cli_without_saved_agents_exits_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "roughnav", "evaluate", "ddpg_mapless", "--profile", "paper",
         "--env", "unseen1", "--episodes", "3", "--json"],
        capture_output=True, text=True,
        env={"PATH": "/usr/bin:/bin", "ROUGHNAV_ROOT": str(tmp_path)},
    )  # fmt: skip
    assert proc.returncode == 2
    assert "profile: no saved agents" in proc.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "roughnav", "evaluate", "ddpg_mapless", "--env", "nope"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "env: unknown 'nope'" in bad.stderr


def test_spec_hash_changes_with_parameters(monkeypatch):
    config = DdpgMaplessConfig.for_profile("smoke")
    spec = train.run_specs(config, Path("/tmp/x"))[0]
    other = train.run_specs(config.for_profile("smoke", overrides={"gamma": 0.9}), Path("/tmp/x"))[
        0
    ]
    assert spec.spec_hash() != other.spec_hash()
    assert spec.spec_hash() == train.run_specs(config, Path("/tmp/x"))[0].spec_hash()


def test_a_run_is_stale_only_when_code_it_imported_changes(tmp_path, monkeypatch):
    small = {"steps_stage_a": 200, "steps_stage_b": 200}
    config = DdpgMaplessConfig.for_profile("smoke", overrides=small)
    spec = next(s for s in train.run_specs(config, tmp_path) if s.variant == "scratch")
    experiment.run_all([spec], processes=1, progress=False)  # a fresh worker process
    assert spec.is_done()
    code = json.loads((spec.run_dir / "train.json").read_text())["code"]
    assert load_params(spec.run_dir, DdpgMaplessParams) == spec.params  # the typed record
    assert "envs/mapless.py" in code and "experiment.py" in code
    # another paper's env is not what this agent ran: adding or editing it keeps it up to date
    assert "envs/skid_steer.py" not in code and "agents/td3.py" not in code
    real = experiment.sha256_file
    edited = experiment.PACKAGE_DIR / "envs" / "mapless.py"
    monkeypatch.setattr(experiment, "sha256_file", lambda p: "edited" if p == edited else real(p))
    assert not spec.is_done()


def test_same_seed_trains_the_same_curriculum(tiny_agent, tmp_path):
    model_path, _, _, config = tiny_agent
    spec = next(s for s in train.run_specs(config, tmp_path) if s.variant == "curriculum")
    train.train(spec, tmp_path, Progress())
    first = (model_path.parent / "episodes.csv").read_text()
    assert (tmp_path / "episodes.csv").read_text() == first


def test_test_floor_raises_only_the_linear_command_to_5_cm_per_s():
    slow = FunctionPolicy(lambda obs: np.array([-1.0, 0.3], dtype=np.float32))
    floored = ev.FlooredPolicy(slow, 0.05)
    floored.reset()
    a = floored.act(np.zeros(14, dtype=np.float32))
    assert 0.5 * (a[0] + 1.0) * 0.5 == pytest.approx(0.05)  # v = V_MAX (a0 + 1) / 2
    assert a[1] == pytest.approx(0.3)
    fast = ev.FlooredPolicy(FunctionPolicy(lambda obs: np.array([0.5, -1.0], dtype=np.float32)),
                            0.05)  # fmt: skip
    assert fast.act(np.zeros(14)) == pytest.approx([0.5, -1.0])
    with pytest.raises(ParameterError, match="test_min_speed"):
        DdpgMaplessConfig.for_profile("quick", overrides={"test_min_speed": 0.6})


def test_a_robot_that_stands_still_times_out_and_stall_analysis_says_so(
    tiny_agent, tmp_path, monkeypatch
):
    env = ev.make_eval_env("a", 0.5)
    stand = ev.drive_targets(FunctionPolicy(lambda obs: np.array([-1.0, 0.0])), env, 2, 0, 30)
    env.close()
    assert list(stand["outcome"]) == ["timeout", "timeout"]
    assert [len(p) for p in stand.attrs["trajectories"]] == [31, 31]
    assert stand["path_m"].max() == pytest.approx(0.0, abs=1e-9)
    assert len(stand.attrs["final_obs"]) == 2 and stand.attrs["final_obs"][0].shape == (14,)
    model_path, _, _, config = tiny_agent
    params = train.run_specs(config, tmp_path)[0].params
    spec = RunSpec("curriculum", 0, params, tmp_path, "x:y")
    spec_dir = spec.run_dir
    spec_dir.mkdir(parents=True, exist_ok=True)
    (spec_dir / "model.zip").write_bytes(model_path.read_bytes())
    loads = []
    load_model = ev.load_model
    monkeypatch.setattr(analysis, "load_model",
                        lambda path: loads.append(path) or load_model(path))  # fmt: skip
    table = analysis.stall_analysis(config, [spec], world="a")
    assert loads == [spec_dir / "model.zip"]  # one load serves the drive and the critic
    row = table.iloc[0]
    assert row["targets"] == config.eval_targets
    assert 0 <= row["staying_put"] <= row["timeouts"] <= row["targets"]
    if row["timeouts"]:
        assert 0.0 <= row["share_critic_prefers_actor"] <= 1.0
    # the evaluation's own driven tables give the same analysis and metrics as driving again
    driven = ev.drive_runs(config, [spec], worlds=("a",))
    assert list(driven) == [("curriculum", 0, "a")]
    again = ev.evaluate_runs(config, [spec], worlds=("a",))

    def no_driving(*args, **kwargs):
        raise AssertionError("drove again")

    monkeypatch.setattr(analysis, "drive", no_driving)
    monkeypatch.setattr(ev, "drive", no_driving)
    pd.testing.assert_frame_equal(
        analysis.stall_analysis(config, [spec], world="a", driven=driven), table
    )
    pd.testing.assert_frame_equal(ev.evaluate_runs(config, [spec], worlds=("a",), driven=driven),
                                  again)  # fmt: skip
    with pytest.raises(KeyError, match="no driven table"):
        analysis.stall_analysis(config, [spec], world="b", driven=driven)
    assert driven[("curriculum", 0, "a")].attrs["robot_min_speed"] == config.robot_min_speed
    # a floored robot circling on its tightest turn (radius 0.05 / 0.5 = 0.1 m) stays put
    env = ev.make_eval_env("a", 0.5, robot_min_speed=0.05)
    circling = ev.drive_targets(FunctionPolicy(lambda obs: np.array([-1.0, 1.0])), env, 2, 0, 150)
    env.close()
    assert list(circling["outcome"]) == ["timeout", "timeout"]
    assert circling["path_m"].min() == pytest.approx(150 * 0.005, rel=1e-3)  # 0.75 m driven
    circled = analysis.stall_analysis(
        config, [spec], world="a", driven={("curriculum", 0, "a"): circling}
    )
    assert circled.iloc[0][["timeouts", "staying_put"]].tolist() == [2, 2]
    driven[("curriculum", 0, "a")].attrs["min_speed"] = 0.05
    with pytest.raises(ValueError, match="speed floor"):
        analysis.stall_analysis(config, [spec], world="a", driven=driven)


def test_budget_table_aggregates_a_merged_sweep_per_variant_world_and_length(tmp_path):
    per_seed = pd.DataFrame(
        [
            {
                "variant": "curriculum",
                "seed": s,
                "world": "unseen1",
                "success": v,
                "collision": 1 - v,
                "timeout": 0.0,
            }
            for s, v in ((0, 0.2), (1, 0.4))
        ]
    )
    rows = analysis.sweep_rows(per_seed)
    assert len(rows) == 6 and {r["metric"] for r in rows} == {"success", "collision", "timeout"}
    merged = pd.concat(
        [
            pd.DataFrame(rows).assign(steps_stage_b=n, value=lambda d, n=n: d["value"] * n / 40_000)
            for n in (40_000, 80_000)
        ]
    )
    table = analysis.budget_table(merged).set_index("steps_stage_b")
    assert table.loc[40_000, "success"] == pytest.approx(0.3)  # IQM of two = their mean
    assert table.loc[80_000, "success"] == pytest.approx(0.6)
    assert table.loc[40_000, "success_low"] <= 0.3 <= table.loc[40_000, "success_high"]
    assert (table["seeds"] == 2).all()
    fig = figures.plot_budget_sweep(table.reset_index(), {"unseen1": 1.0})
    assert len(fig.axes) == 1
    assert [line.get_ydata()[0] for line in fig.axes[0].lines if line.get_label() == "paper"] == [
        1.0
    ]
    assert analysis.paper_success() == {"unseen1": 1.0}
    plotter = registry.get("ddpg_mapless").sweep_plotter
    assert plotter == "roughnav.papers.ddpg_mapless.figures:sweep_figures"
    paths = figures.sweep_figures(merged, aggregate(merged), tmp_path)
    assert [p.stem for p in paths] == ["budget_sweep"] and paths[0].exists()
    assert figures.sweep_figures(merged.drop(columns="steps_stage_b"), None, tmp_path) == []


def test_fig5_table_compares_detours_from_each_robots_own_start():
    ddpg = pd.DataFrame(
        [
            {"outcome": "reached", "path_m": 3.0, "straight_m": 2.5},  # detour 3 / 2 = 1.5
            {"outcome": "collision", "path_m": 0.4, "straight_m": 1.0},
        ]
    )
    rrt = [
        {
            "reached": True,
            "planned_length": 2.1,
            "driven_length": 2.2,
            "trajectory": np.array([(-0.5, 0.0), (2.0, 0.0)]),
        },
        {
            "reached": True,
            "planned_length": 1.0,
            "driven_length": 1.0,
            "trajectory": np.array([(2.0, 0.0), (2.0, 1.0)]),
        },
    ]
    table = analysis.fig5_table(
        {"ddpg": ddpg, "rrt": rrt, "targets": np.array([(2.0, 0.0), (2.0, 1.0)])}
    )
    assert table.loc[0, "rrt_straight_m"] == pytest.approx(2.5)
    assert table.loc[0, "rrt_detour"] == pytest.approx(1.1)  # 2.2 m over 2.5 - 0.5
    assert table.loc[0, "ratio_ddpg_over_rrt"] == pytest.approx(1.5 / 1.1)
    assert math.isnan(table.loc[1, "ratio_ddpg_over_rrt"])


def test_speed_floor_maps_the_action_onto_floor_to_v_max():
    env = MaplessNavEnv(world="a", min_speed=0.05)
    env.reset(seed=0)
    env.robot.reset(0.0, 0.0, 0.0)
    env.step(np.array([-1.0, 0.0]))  # the slowest command is the floor, not a stop
    s = env.robot.state()
    assert s.v == pytest.approx(0.05) and s.x == pytest.approx(0.005, abs=1e-6)  # 0.1 s
    env.step(np.array([0.0, 0.0]))  # v = 0.05 + 0.45 (0 + 1) / 2
    assert env.robot.state().v == pytest.approx(0.275)
    env.step(np.array([1.0, -1.0]))
    s = env.robot.state()
    assert s.v == pytest.approx(0.5) and s.omega == pytest.approx(-0.5)
    env.close()
    for bad in (-0.1, 0.5):
        with pytest.raises(ValueError, match="min_speed must be in"):
            MaplessNavEnv(world="a", min_speed=bad)


def test_b_random_redraws_five_obstacles_at_every_reset_from_the_episode_seed():
    env = MaplessNavEnv(world="b_random")
    env.reset(seed=0)
    layouts = [env.arena.layout]
    for _ in range(2):  # unseeded resets, as in training: a new layout every time
        env.reset()
        layouts.append(env.arena.layout)
    assert all(len(layout.obstacles) == 5 for layout in layouts)
    assert len({repr(layout) for layout in layouts}) == 3
    env.reset(seed=0)
    assert env.arena.layout == layouts[0]  # the episode seed draws the layout
    fixed = MaplessNavEnv(world="unseen1")
    fixed.reset(seed=0)
    first = fixed.arena.layout
    fixed.reset()
    assert fixed.arena.layout == first  # an unseen world is one fixed layout
    env.close()
    fixed.close()


def test_profiles_place_the_floor_and_the_stage_b_world():
    quick = DdpgMaplessConfig.for_profile("quick")
    paper = DdpgMaplessConfig.for_profile("paper")
    assert (quick.speed_floor, quick.robot_min_speed, quick.stage_b_world) == (
        "always", quick.test_min_speed, "b_random")  # fmt: skip
    assert (paper.speed_floor, paper.robot_min_speed, paper.stage_b_world) == ("test", 0.0, "b")
    assert (paper.batch_size, paper.train_freq) == (64, 1)  # the authors' code
    assert quick.batch_size / quick.train_freq == paper.batch_size  # same samples per env step
    specs = train.run_specs(quick, Path("/tmp/x"))
    for spec in specs:
        assert spec.params.min_speed == 0.05 and spec.params.train_freq == 4
        assert spec.params.stages[-1][0] == "b_random"
    assert [w for w, _ in next(s for s in specs if s.variant == "curriculum").params.stages] == [
        "a", "b_random"]  # fmt: skip
    for field, bad in (("speed_floor", "never"), ("stage_b_world", "c")):
        with pytest.raises(ParameterError, match=rf"^{field}: .*not allowed"):
            DdpgMaplessConfig.for_profile("quick", overrides={field: bad})


def test_floored_agent_trains_and_drives_on_its_own_robot(tmp_path, monkeypatch):
    config = DdpgMaplessConfig.for_profile("smoke", overrides={"speed_floor": "always"})
    spec = next(s for s in train.run_specs(config, tmp_path) if s.variant == "scratch")
    made, real_make = [], gym.make
    monkeypatch.setattr(gym, "make", lambda *a, **k: made.append(k) or real_make(*a, **k))
    train.train(spec, tmp_path, Progress())
    assert [(k["world"], k["min_speed"]) for k in made] == [("b_random", 0.05)]
    model = ev.load_model(tmp_path / "model.zip")
    assert model.train_freq.frequency == config.train_freq == 2
    assert model.batch_size == config.batch_size == 32
    spec.run_dir.mkdir(parents=True, exist_ok=True)
    (spec.run_dir / "model.zip").write_bytes((tmp_path / "model.zip").read_bytes())
    evaluated = DdpgMaplessConfig.for_profile("smoke", overrides={"eval_targets": 3})
    table = ev.drive_runs(evaluated, [spec], worlds=("unseen1",))[("scratch", 0, "unseen1")]
    assert table.attrs["robot_min_speed"] == 0.05  # the evaluation drives the trained robot
    steps = table["steps"].sum()
    # the robot never goes slower than the floor: every step drives at least 5 mm
    assert table["path_m"].sum() >= 0.005 * steps - 1e-6


def test_test_floor_on_a_floored_robot_maps_through_the_robot_range():
    # robot range [0.05, 0.5]: a test floor of 0.1 m/s is a0 >= 2 (0.1 - 0.05) / 0.45 - 1
    slow = FunctionPolicy(lambda obs: np.array([-1.0, 0.2], dtype=np.float32))
    floored = ev.FlooredPolicy(slow, 0.1, 0.05)
    a = floored.act(np.zeros(14, dtype=np.float32))
    assert 0.05 + 0.45 * (a[0] + 1.0) / 2 == pytest.approx(0.1)
    assert a[1] == pytest.approx(0.2)


def test_evaluate_cli_drives_each_agent_on_the_robot_in_its_train_json(tmp_path, monkeypatch):
    params = train.run_specs(DdpgMaplessConfig.for_profile("quick"), tmp_path)[0].params
    folder = tmp_path / "ddpg_mapless" / "quick" / AGENTS_DIR / "curriculum"
    for seed, floor in ((0, 0.05), (1, 0.0)):  # trained with the floor, and without
        run = folder / f"seed{seed}"
        run.mkdir(parents=True)
        (run / MODEL_FILE).write_bytes(b"")
        record = {"params": params_to_json(dataclasses.replace(params, min_speed=floor))}
        (run / TRAIN_RECORD).write_text(json.dumps(record))
    seen = {}
    monkeypatch.setattr(roughnav.paths, "RESULTS_DIR", tmp_path)
    monkeypatch.setattr(
        ev, "drive", lambda m, *a, robot_min_speed: seen.setdefault(m.parent.name,
                                                                   robot_min_speed))  # fmt: skip
    monkeypatch.setattr(ev, "target_metrics", lambda table: {"floor": table})
    out = ev.evaluate_cli("quick", "unseen1", 3, 7)
    assert seen == {"seed0": 0.05, "seed1": 0.0} and set(out["per_seed"]) == {"seed0", "seed1"}
    # an older record without every parameter is not guessed at: retrain it
    (folder / "seed1" / TRAIN_RECORD).write_text(json.dumps({"params": {}}))
    with pytest.raises(ParameterError, match=r"^profile: .*retrain the run"):
        ev.evaluate_cli("quick", "unseen1", 3, 7)
    (folder / "seed1" / TRAIN_RECORD).unlink()
    with pytest.raises(ParameterError, match=r"has no train\.json"):
        ev.evaluate_cli("quick", "unseen1", 3, 7)


def test_typed_params_round_trip_through_train_json(tmp_path):
    for profile in ("smoke", "quick", "paper"):
        for spec in train.run_specs(DdpgMaplessConfig.for_profile(profile), tmp_path):
            assert isinstance(spec.params, DdpgMaplessParams)
            record = params_to_json(spec.params)
            assert isinstance(record["stages"][0], list)  # JSON has lists, the class tuples
            back = params_from_json(DdpgMaplessParams, json.loads(json.dumps(record)))
            assert back == spec.params and isinstance(back.stages[0], tuple)
            assert isinstance(back.net_arch, tuple)
            spec.run_dir.mkdir(parents=True, exist_ok=True)
            (spec.run_dir / TRAIN_RECORD).write_text(json.dumps({"params": record}, indent=2))
            assert load_params(spec.run_dir, DdpgMaplessParams) == spec.params
            assert ev.trained_min_speed(spec.run_dir) == spec.params.min_speed
            assert spec.params.total_steps == sum(n for _, n in spec.params.stages)


def test_deviations_table_and_figure_from_a_merged_sweep(tmp_path):
    rows = []
    for floor, world, base in (("test", "b", 0.2), ("test", "b_random", 0.4),
                               ("always", "b", 0.5), ("always", "b_random", 0.9)):  # fmt: skip
        for seed, bump in ((0, -0.05), (1, 0.05)):
            for w in ("b", "unseen1"):
                for metric, value in (("success", base + bump), ("collision", 1 - base - bump),
                                      ("timeout", 0.0)):  # fmt: skip
                    rows.append({"metric": metric, "value": value, "variant": "curriculum",
                                 "seed": seed, "world": w, "speed_floor": floor,
                                 "stage_b_world": world})  # fmt: skip
    merged = pd.DataFrame(rows)
    table = analysis.deviations_table(merged)
    assert len(table) == 8  # 4 points x 2 worlds
    best = table[(table["speed_floor"] == "always") & (table["stage_b_world"] == "b_random")]
    assert best["success"].to_numpy() == pytest.approx([0.9, 0.9])  # IQM of two = their mean
    assert (best["success_low"] <= 0.9).all() and (best["success_high"] >= 0.9).all()
    fig = figures.plot_deviations(table, {"unseen1": 1.0})
    assert len(fig.axes) == 1 and len(fig.axes[0].patches) == 8  # 4 points x 2 worlds
    # a panel missing some points keeps each point's colour (test-mode rows: floor 'test' only)
    only_test = table[table["speed_floor"] == "test"].assign(variant=TEST_FLOOR_VARIANT)
    fig = figures.plot_deviations(pd.concat([table, only_test]), None)

    def bars(ax):
        return {c.get_label(): c.patches[0].get_facecolor()
                for c in ax.containers if isinstance(c, BarContainer)}  # fmt: skip

    colour, partial = bars(fig.axes[0]), bars(fig.axes[1])
    assert sorted(partial) == ["floor test, (b) b", "floor test, (b) b_random"]
    assert all(partial[label] == colour[label] for label in partial)
    assert len(set(colour.values())) == 4
    paths = figures.sweep_figures(merged, aggregate(merged), tmp_path)
    assert [p.stem for p in paths] == ["deviations_sweep"] and paths[0].exists()


def test_a_random_layout_that_does_not_fit_is_drawn_again_from_the_same_generator(monkeypatch):
    real, calls = FlatNavEnv._make_layout, []

    def flaky(self, rng):
        calls.append(rng)
        if len(calls) <= 2:
            rng.random()  # a failed draw still consumes the generator
            raise RuntimeError("could not place static obstacle")
        return real(self, rng)

    monkeypatch.setattr(FlatNavEnv, "_make_layout", flaky)
    env = MaplessNavEnv(world="b_random")
    env.reset(seed=3)
    assert len(calls) == 3 and len({id(r) for r in calls}) == 1
    assert len(env.arena.layout.obstacles) == 5
    env.close()
    failed = []

    def never(self, rng):
        failed.append(rng)
        raise RuntimeError("could not place")

    monkeypatch.setattr(FlatNavEnv, "_make_layout", never)
    with pytest.raises(RuntimeError, match="could not place"):
        MaplessNavEnv(world="b_random").reset(seed=0)
    assert len(failed) == mapless.LAYOUT_TRIES  # then it gives up
    failed.clear()
    with pytest.raises(RuntimeError, match="could not place"):
        MaplessNavEnv(world="unseen1").reset(seed=0)
    assert len(failed) == 1  # a fixed world's seed would only draw the same layout again


def test_drive_runs_in_workers_give_the_tables_driven_here(tiny_agent, tmp_path):
    model_path, _, _, config = tiny_agent
    spec = RunSpec("curriculum", 0, train.run_specs(config, tmp_path)[0].params, tmp_path, "x:y")
    spec.run_dir.mkdir(parents=True, exist_ok=True)
    (spec.run_dir / "model.zip").write_bytes(model_path.read_bytes())
    driven = ev.drive_runs(config, [spec], worlds=("a", "unseen1"))  # two items: two workers
    for world in ("a", "unseen1"):
        here = ev.drive(
            spec.run_dir / "model.zip", world, config.eval_targets, 10_000,
            config.eval_arrive_distance, robot_min_speed=config.robot_min_speed,
        )  # fmt: skip
        there = driven[("curriculum", 0, world)]
        pd.testing.assert_frame_equal(there, here)
        assert there.attrs["trajectories"] == here.attrs["trajectories"]
        assert there.attrs["robot_min_speed"] == config.robot_min_speed


def test_sweep_table_reads_the_saved_aggregation_instead_of_bootstrapping_again():
    merged = pd.DataFrame(
        [
            {
                "metric": m,
                "value": v + 0.1 * s,
                "variant": "scratch",
                "seed": s,
                "world": "b",
                "steps_stage_b": 70_000,
            }
            for s in (0, 1)
            for m, v in (("success", 0.5), ("collision", 0.2), ("timeout", 0.3))
        ]
    )
    fresh = analysis.budget_table(merged)
    saved = analysis.budget_table(merged, aggregate(merged))
    pd.testing.assert_frame_equal(fresh, saved)
    assert fresh["success"].tolist() == pytest.approx([0.55])


# -- the Fig. 6 probes ---------------------------------------------------------------------------


def _trace(probe, a_v, a_omega, collision=None, reached=None, seed=0, pose=0):
    n = len(a_v)
    return pd.DataFrame({"seed": seed, "pose": pose, "probe": probe, "step": np.arange(1, n + 1),
                         "t_s": 0.1 * np.arange(1, n + 1), "a_v": a_v, "a_omega": a_omega,
                         "collision": collision or [False] * n,
                         "reached": reached or [False] * n})  # fmt: skip


def test_reactions_slow_times_and_outcomes_from_known_traces():
    none = _trace("none", [1.0] * 5, [0.0] * 5, reached=[False] * 4 + [True])
    static = _trace("static", [1, 0.5, 0.5, 1, 1], [0, 0, 0, 0.5, 0.5])  # turns at step 4
    moving = _trace("moving", [1, 1, 0.5, 1], [0, 0.3, 0.3, 0.3], collision=[False] * 3 + [True])
    assert ev.reaction_time(static, none) == (pytest.approx(0.4), False)
    assert ev.reaction_time(moving, none) == (pytest.approx(0.2), False)
    assert ev.slow_time(static, none) == pytest.approx(0.2)  # steps 2 and 3 are 0.5 below
    assert ev.slow_time(moving, none) == pytest.approx(0.1)
    calm = _trace("static", [1.0] * 3, [0.05] * 3)  # never departs by more than 0.1
    assert ev.reaction_time(calm, none) == (pytest.approx(0.4), True)  # censored after step 3
    assert [ev.probe_outcome(t) for t in (none, moving, calm)] == ["reached", "collision",
                                                                    "timeout"]  # fmt: skip
    row = ev.probe_reactions(pd.concat([none, static, moving])).iloc[0]
    assert row["omega_lead_s"] == pytest.approx(0.2)  # 0.4 - 0.2: the moving cube first
    assert row["slow_time_moving_minus_static_s"] == pytest.approx(-0.1)
    assert (row["outcome_static"], row["outcome_moving"], row["collision_moving"]) == (
        "timeout", "collision", 1.0)  # fmt: skip
    assert not row["static_censored"] and not row["moving_censored"]


def test_probe_poses_differ_fit_the_arena_and_alternate_sides():
    poses = ev.probe_poses()
    assert len(poses) == 8 and poses == ev.probe_poses()  # drawn from a fixed seed
    assert [p.side for p in poses] == [1, -1] * 4
    for k, p in enumerate(poses):
        x, y, yaw = p.start
        assert 2 * math.pi * k / 8 <= yaw < 2 * math.pi * (k + 1) / 8  # one per sector
        assert max(abs(c) for c in (x, y, *p.goal)) <= 1.6
        assert max(abs(c) for c in p.cube) <= 0.4
        # the cube is on the straight line from the start to the goal, 1.6 m ahead
        assert math.hypot(p.cube[0] - x, p.cube[1] - y) == pytest.approx(1.6)
        assert math.atan2(p.goal[1] - y, p.goal[0] - x) == pytest.approx(
            math.atan2(math.sin(yaw), math.cos(yaw)))  # fmt: skip
    assert len({p.cube for p in poses}) == 8  # not one drive turned by the arena's symmetry
    with pytest.raises(ValueError, match="does not fit"):
        ev.probe_poses(before=3.0)


def test_probe_layouts_start_the_static_and_the_moving_cube_at_the_same_place():
    pose = ev.probe_poses()[1]  # side -1: to the robot's right
    layouts = ev.probe_layouts(pose)
    assert layouts["none"].obstacles == () and layouts["none"].moving == ()
    (cube,) = layouts["static"].obstacles
    (moving,) = layouts["moving"].moving
    assert (cube.x, cube.y) == pytest.approx(pose.cube)
    assert moving.position(0.0) == pytest.approx(pose.cube)
    assert moving.obstacle == cube and moving.speed == pytest.approx(0.2)
    x, y = moving.position(1.0)  # 0.2 m along, perpendicular to the line, to the right
    yaw = pose.start[2]
    assert (x - cube.x, y - cube.y) == pytest.approx((0.2 * math.sin(yaw), -0.2 * math.cos(yaw)))


def _saved_runs(model_path, config, root, variants=("curriculum",), seeds=(0,)):
    """Run folders of the tiny agent with their train.json, as the notebook's runs have."""
    params = train.run_specs(config, root)[0].params
    specs = [RunSpec(v, s, params, root, "x:y") for v in variants for s in seeds]
    for spec in specs:
        spec.run_dir.mkdir(parents=True, exist_ok=True)
        (spec.run_dir / MODEL_FILE).write_bytes(model_path.read_bytes())
        (spec.run_dir / TRAIN_RECORD).write_text(json.dumps({"params": params_to_json(params)}))
    return specs


def test_a_probe_stops_at_a_collision_and_same_starts_see_the_same_first_step(tiny_agent, tmp_path):
    pose = ev.probe_poses()[0]
    env = ev.make_eval_env("a", 0.5, layout=ev.probe_layouts(pose)["static"])
    straight = FunctionPolicy(lambda obs: np.array([1.0, 0.0], dtype=np.float32))
    rows = ev.drive_probe(straight, env, pose, 60)
    env.close()
    assert rows[-1]["collision"] and len(rows) < 60  # straight into the cube: 1.6 m ahead
    assert [r["step"] for r in rows] == list(range(1, len(rows) + 1))
    assert rows[0]["v"] == pytest.approx(0.5)
    model_path, _, _, config = tiny_agent
    saved = _saved_runs(model_path, config, tmp_path)[0].run_dir / MODEL_FILE
    traces = ev.probe_agent(saved, ev.probe_poses(2), steps=6)
    assert set(traces["probe"]) == set(ev.PROBES) and set(traces["pose"]) == {0, 1}
    first = traces[traces["step"] == 1].set_index(["pose", "probe"])[["a_v", "a_omega"]]
    for k in (0, 1):  # the static and the moving cube start at the same place: same first view
        assert first.loc[(k, "static")].tolist() == first.loc[(k, "moving")].tolist()
    pd.testing.assert_frame_equal(traces, ev.probe_agent(saved, ev.probe_poses(2), steps=6))


def test_fig6_probes_drive_every_curriculum_seed_and_plot_with_legends(tiny_agent, tmp_path):
    model_path, _, _, config = tiny_agent
    specs = _saved_runs(model_path, config, tmp_path, ("curriculum", "scratch"), (0, 3))
    traces = ev.fig6_probes(config, specs, ev.probe_poses(2), steps=4)
    assert sorted(set(traces["seed"])) == [0, 3]  # the curriculum seeds only
    reactions = ev.probe_reactions(traces)
    assert len(reactions) == 4  # 2 seeds x 2 poses
    fig = figures.plot_fig6(traces, reactions, seed=3, pose=1)
    labels = [t.get_text() for ax in fig.axes for t in ax.get_legend().get_texts()]
    for label in ("no cube", "static cube", "moving cube", "seed 0", "seed 3",
                  "same for both cubes", "a run with no reaction (censored)"):  # fmt: skip
        assert label in labels
    assert any(lb.startswith("moving cube: ") for lb in labels)  # the reaction lines
    assert all(ax.get_xlabel() and ax.get_ylabel() for ax in fig.axes)


# -- the claims' measurements and verdicts ------------------------------------------------------


def _targets():
    """Two seeds, three targets a world: success b 2/3 and 1/3, unseen1 3/3 and 2/3."""
    rows = []
    outcomes = {("b", 0): "rrc", ("b", 1): "rct", ("unseen1", 0): "rrr", ("unseen1", 1): "rrc",
                ("unseen2", 0): "rct", ("unseen2", 1): "ctt"}  # fmt: skip
    times = {"b": 5.0, "unseen1": 6.0, "unseen2": 8.0}
    names = {"r": "reached", "c": "collision", "t": "timeout"}
    for (world, seed), code in outcomes.items():
        table = pd.DataFrame(
            [
                {"target": k, "outcome": names[c], "time_s": times[world] + seed}
                for k, c in enumerate(code)
            ]
        )
        rows.append((("curriculum", seed, world), table))
    scratch = pd.DataFrame([{"target": 0, "outcome": "reached", "time_s": 1.0}])
    rows.append((("scratch", 0, "b"), scratch))
    return dict(rows)


def test_target_outcomes_and_measurements_of_every_rule_metric_by_hand():
    targets = ev.target_outcomes(_targets())
    assert len(targets) == 18 and set(targets["seed"]) == {0, 1}  # the curriculum's only
    assert targets["time_s"].notna().sum() == 9  # reached targets only are timed
    fig5 = pd.DataFrame({"ratio_ddpg_over_rrt": [1.1, np.nan, 1.3], "ddpg_detour": [1.2, 1.0, 1.4],
                         "rrt_detour": [1.09, 1.1, 1.08]})  # fmt: skip
    reactions = pd.DataFrame({"seed": [0, 0, 1, 1], "omega_lead_s": [0.0, 0.2, 0.1, 0.1],
                              "slow_time_moving_minus_static_s": [-1.0, 0.0, -0.5, -0.5],
                              "collision_moving": [0.0, 1.0, 0.0, 0.0]})  # fmt: skip
    m = analysis.measure_claims(targets, fig5, 0, reactions)
    assert set(m) == {c.rule.metric for c in verdicts.claims(PAPER_FACTS).values()}
    assert m["success_b"].estimate.value == pytest.approx(0.5)  # (2/3 + 1/3) / 2
    assert m["success_b"].per_seed == pytest.approx({0: 2 / 3, 1: 1 / 3})
    assert m["success_unseen1"].estimate.value == pytest.approx(5 / 6)
    assert m["success_b"].estimate.n == "2 seeds × 3 targets"
    assert m["success_b"].estimate.method.startswith(TWO_LEVEL)
    est = m["success_unseen1"].estimate
    assert est.low <= 2 / 3 and est.high == pytest.approx(1.0)  # the spread within seeds counts
    # seed 1 reaches no target in unseen2: only seed 0 has a difference (8 - 6), and the
    # unseen2 group is seed 0 alone: A = 8, B = the mean of seeds 0 and 1 in unseen1, 6.5
    assert m["time_unseen2_minus_unseen1_s"].per_seed == pytest.approx({0: 2.0})
    assert m["time_unseen2_minus_unseen1_s"].estimate.value == pytest.approx(8.0 - 6.5)
    assert m["path_ratio_ddpg_over_rrt"].estimate.value == pytest.approx(1.2)
    assert m["path_ratio_ddpg_over_rrt"].estimate.n == "1 seed × 2 targets"
    assert m["omega_lead_s"].estimate.value == pytest.approx(0.1)
    assert m["omega_lead_s"].estimate.n == "2 seeds × 2 start poses"
    assert m["slow_time_moving_minus_static_s"].per_seed == pytest.approx({0: -0.5, 1: -0.5})
    assert m["collision_rate_moving"].estimate.value == pytest.approx(0.25)
    none = analysis.measure_claims(targets[targets["world"] != "unseen2"], fig5.iloc[1:2], 0,
                                   reactions)  # fmt: skip
    for metric in ("success_unseen2", "time_unseen2_minus_unseen1_s", "path_ratio_ddpg_over_rrt"):
        assert none[metric].estimate is None and none[metric].missing


PAPER_FACTS = analysis.PAPER.facts()


def _merged():
    rows = []
    for variant, base in (("curriculum", 0.25), (TEST_FLOOR_VARIANT, 0.5)):
        for seed, bump in ((0, -0.05), (1, 0.05)):
            for world in ("b", "unseen1", "unseen2"):
                for metric, value in (("success", base + bump), ("collision", 0.1),
                                      ("timeout", 0.9 - base - bump)):  # fmt: skip
                    point = {"speed_floor": "test", "stage_b_world": "b", "variant": variant}
                    rows.append(
                        {**point, "seed": seed, "world": world, "metric": metric, "value": value}
                    )
                    rows.append({**rows[-1], "stage_b_world": "b_random", "value": 0.99})
    return pd.DataFrame(rows)


def test_paper_setup_rows_read_the_sweep_point_with_seeds_only_cis():
    setup = analysis.paper_setup_measurements(_merged(), "quick")
    assert set(setup) == {"success_b", "success_unseen1", "success_unseen2"}
    labelled = dict(setup["success_unseen1"])
    assert list(labelled) == list(analysis.PAPER_SETUP_LABELS.values())
    plain = labelled[analysis.PAPER_SETUP_LABELS["curriculum"]]
    assert plain.estimate.value == pytest.approx(0.25)  # not the b_random point's 0.99
    assert plain.per_seed == pytest.approx({0: 0.2, 1: 0.3})
    assert "seeds only" in plain.estimate.method and plain.estimate.n == "2 seeds"
    absent = analysis.paper_setup_measurements(None, "smoke")["success_unseen1"]
    assert all(m.estimate is None and "not been run at profile 'smoke'" in m.missing
               for _, m in absent)  # fmt: skip
    causes = analysis.paper_setup_causes(_merged())
    assert "65% time out" in causes[("success_unseen1", analysis.PAPER_SETUP_LABELS["curriculum"])]


def test_run_deviations_name_deviations_8_and_9_where_the_config_uses_them():
    quick = analysis.run_deviations(DdpgMaplessConfig.for_profile("quick"))
    assert len(quick) == 2 and "(deviation 8)" in quick[0] and "(deviation 9)" in quick[1]
    assert analysis.run_deviations(DdpgMaplessConfig.for_profile("paper")) == ()
    only_b = DdpgMaplessConfig.for_profile("quick", overrides={"stage_b_world": "b"})
    assert [d[-13:] for d in analysis.run_deviations(only_b)] == ["(deviation 8)"]


def _measurement(metric, value, low, high):
    est = analysis.Estimate(value, low, high, 2, "test", "2 seeds × 100 targets")
    return analysis.Measurement(metric, est, {0: low, 1: high})


def test_verdict_rows_judge_every_claim_and_give_the_papers_setup_its_own_rows():
    claims = verdicts.claims(PAPER_FACTS)
    measured = {c.rule.metric: _measurement(c.rule.metric, 0.0, -0.01, 0.01)
                for c in claims.values()}  # fmt: skip
    measured["success_unseen1"] = _measurement("success_unseen1", 0.975, 0.96, 0.99)
    setup = analysis.paper_setup_measurements(_merged(), "quick")
    used = analysis.run_deviations(DdpgMaplessConfig.for_profile("quick"))
    rows = analysis.verdict_rows(claims, measured, used, setup)
    assert len(rows) == len(claims) + 6  # two setup rows for each of the three success rates
    table = verdicts.verdict_table(rows)
    assert verdicts.recompute(table) == []
    by = {(r.claim.id, r.label): r.verdict for r in rows}
    ours = by[("success_unseen1", "")]
    assert ours.verdict == verdicts.REPRODUCED_WITH_DEVIATIONS and "(deviation 9)" in ours.reason
    paper_rows = [v for (cid, label), v in by.items() if cid == "success_unseen1" and label]
    assert [v.verdict for v in paper_rows] == [verdicts.NOT_REPRODUCED] * 2
    assert all(v.deviations == () for v in paper_rows)  # the paper's own setup
    assert by[("fig6_turns_earlier", "")].verdict == verdicts.NOT_REPRODUCED  # lead 0 +- 0.01
    per_seed = analysis.per_seed_table(claims, measured, setup)
    assert list(per_seed.columns) == ["id", "setup", "metric", "seed 0", "seed 1"]
    assert len(per_seed) == len(rows)
    with pytest.raises(KeyError, match="no measurement of omega_lead_s"):
        analysis.verdict_rows(claims, {k: v for k, v in measured.items()
                                       if k != "omega_lead_s"}, used)  # fmt: skip
    targets = ev.target_outcomes(_targets())
    fig5 = pd.DataFrame({"ratio_ddpg_over_rrt": [1.1], "ddpg_detour": [1.2], "rrt_detour": [1.09]})
    reactions = pd.DataFrame(
        {
            "seed": [0],
            "reaction_static_s": [0.4],
            "reaction_moving_s": [0.4],
            "static_censored": [False],
            "moving_censored": [True],
            "slow_static_s": [1.2],
            "slow_moving_s": [0.3],
            "collision_moving": [1.0],
            "outcome_static": ["reached"],
        }
    )
    causes = analysis.likely_causes(targets, fig5, reactions)
    assert set(causes) == set(analysis.SEE) and "1 of 1 moving-cube runs" in causes[
        "avoids_moving_cube"]  # fmt: skip
    assert "0.3 s with the moving one" in causes["fig6_slows_longer"]
    paragraphs = analysis.found_paragraphs(rows, causes, analysis.paper_setup_causes(_merged()))
    assert len(paragraphs) == len(rows)  # every not-reproduced row found its cause
    lead = paragraphs[[r.claim.id for r in rows].index("fig6_turns_earlier")]
    assert "Likely cause: the policy sees one scan" in lead and "See section 5" in lead


def test_fig4_and_fig5_have_a_legend_for_every_path_and_marker():
    run = pd.DataFrame([{"goal_x": 0.5, "goal_y": 0.5, "outcome": "reached"},
                        {"goal_x": -0.5, "goal_y": 0.5, "outcome": "collision"}])  # fmt: skip
    run.attrs["trajectories"] = [[(0, 0), (0.5, 0.5)], [(0.5, 0.5), (-0.5, 0.5)]]
    layout = ev.probe_layouts(ev.probe_poses()[0])["static"]
    fig = figures.plot_fig4({"b": (layout, run), "unseen1": (layout, run)}, "agent")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["target 1: reached", "target 2: collision", "target", "obstacle"]
    fig5 = {"layout": layout, "targets": np.array([(0.5, 0.5), (-0.5, 0.5)]), "ddpg": run,
            "rrt": [{"trajectory": np.array(t), "reached": True}
                    for t in run.attrs["trajectories"]]}  # fmt: skip
    fig = figures.plot_fig5(fig5)
    labels = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert labels[:2] == ["to target 1: reached", "to target 2: collision"]
    assert "obstacle" in labels and "target (numbered in order)" in labels
    assert all(ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)" for ax in fig.axes)


def test_show_table_prints_long_text_in_full(capsys):
    text = "a claim whose text runs on well beyond the fifty characters pandas keeps by default"
    analysis.show_table(pd.DataFrame({"claim": [text], "value": [0.123456]}))
    printed = capsys.readouterr().out
    assert text in printed and "0.123" in printed and "0.123456" not in printed
