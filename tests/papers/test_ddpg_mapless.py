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
from roughnav import registry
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
from roughnav.evaluation import aggregate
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
    metrics = ev.evaluate(model_path, "unseen1", n_targets=7, seed=3)
    assert metrics["targets"] == 7
    assert metrics["success"] + metrics["collision"] + metrics["timeout"] == pytest.approx(1.0)
    again = ev.evaluate(model_path, "unseen1", n_targets=7, seed=3)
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


def test_reaction_times_from_known_traces():
    t = np.arange(1, 6) * 0.1
    none = pd.DataFrame({"probe": "none", "t_s": t, "a_v": 1.0, "a_omega": 0.0})
    static = none.assign(probe="static", a_omega=[0, 0, 0, 0.5, 0.5])
    moving = none.assign(probe="moving", a_omega=[0, 0.3, 0.3, 0.3, 0.3])
    out = analysis.reaction_times(pd.concat([none, static, moving]))
    assert out == pytest.approx({"static": 0.4, "moving": 0.2})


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
        ev, "evaluate", lambda m, *a, robot_min_speed: seen.setdefault(m.parent.name,
                                                                      robot_min_speed))  # fmt: skip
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
