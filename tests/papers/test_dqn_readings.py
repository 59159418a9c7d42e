"""dqn_object_search, issue #18: the candidate readings of the paper's episode rules (step
limit, spawn, can kept across a reset, control period, reward constants) on hand-made
episodes, and the oracle searchers whose ceilings judge them."""

import math

import numpy as np
import pandas as pd
import pytest

import roughnav  # noqa: F401
from roughnav.config import ParameterError
from roughnav.envs import object_search as search
from roughnav.envs.object_search import SearchReading, SearchReward
from roughnav.papers.dqn_object_search import collisions as hits
from roughnav.papers.dqn_object_search import config as dqn_config
from roughnav.papers.dqn_object_search import oracle, train
from roughnav.papers.dqn_object_search.config import DqnObjectSearchConfig, DqnParams


def ghost(reading, seed=3):
    env = train.make_env(0.0, reading=reading, solid=False)
    env.reset(seed=seed)
    return env


@pytest.mark.parametrize(("limit", "end", "goals"), [("episode", 100, 1), ("target", 250, 2)])
def test_a_can_at_step_90_and_another_at_150_end_or_continue_as_the_reading_says(limit, end, goals):
    env = ghost(SearchReading(step_limit=limit))
    base = env.unwrapped
    for t in range(1, 400):
        if t in (90, 150):  # 0.1 m behind the can, facing it: this step reaches it
            tx, ty = base.target
            base.robot.reset(float(tx) - 0.1, float(ty), 0.0)
        _, _, terminated, truncated, info = env.step(2 if t in (90, 150) else 0)
        if t in (90, 150) and t < end:
            assert info["is_success"] and info["attempt_steps"] == 0
        if terminated or truncated:
            break
    assert t == end and truncated and not terminated
    assert info["goals_reached"] == goals
    env.close()


def test_the_target_reading_is_cut_at_its_cap():
    reading = SearchReading(step_limit="target")
    assert reading.max_episode_steps == search.TARGET_CAP
    assert SearchReading().max_episode_steps == search.EPISODE_STEPS == 100
    env = ghost(reading)
    base = env.unwrapped
    for t in range(1, search.TARGET_CAP + 1):
        if t % 50 == 0:  # a can every 50 steps: no attempt ever runs out
            tx, ty = base.target
            base.robot.reset(float(tx) - 0.1, float(ty), 0.0)
        _, _, terminated, truncated, info = env.step(2 if t % 50 == 0 else 0)
        if terminated or truncated:
            break
    assert t == search.TARGET_CAP and truncated and info["goals_reached"] == 20
    env.close()


@pytest.mark.parametrize("spawn", search.SPAWNS)
def test_spawn_rules_are_respected(spawn):
    env = ghost(SearchReading(spawn=spawn))
    base = env.unwrapped
    rng = np.random.default_rng(0)
    robot = (1.5, -0.5)
    cans = np.array([base._sample_goal(rng, *robot) for _ in range(300)])
    far = np.hypot(cans[:, 0] - robot[0], cans[:, 1] - robot[1])
    assert far.min() >= 1.0  # every reading keeps a new can at least 1 m from the robot
    in_box = np.abs(cans).max(axis=1) <= search.SPAWN_BOX
    near = far <= search.NEAR_DISTANCE
    assert in_box.all() == (spawn == "box")  # the arena draws outside the box too
    assert near.all() == (spawn == "near")
    assert all(base.arena.is_free(x, y, 0.3) for x, y in cans)
    env.close()


@pytest.mark.parametrize("keep", [True, False])
def test_the_can_survives_a_collision_reset_only_when_the_reading_keeps_it(keep):
    env = train.make_env(0.0, reading=SearchReading(keep_target=keep))
    env.reset(seed=5)
    base = env.unwrapped
    base.robot.reset(2.8, 0.0, 0.0)  # facing the wall at x = 3
    for _ in range(5):
        _, reward, terminated, _, info = env.step(2)
        if terminated:
            break
    assert terminated and info["collision"] and reward == -100.0
    before = info["target"]
    _, info = env.reset()
    assert (info["target"] == before) == keep
    _, info = env.reset(seed=5)  # a seeded reset starts afresh in either reading
    env.close()


def test_a_collision_names_what_it_hit():
    env = train.make_env(0.0)
    env.reset(seed=5)
    base = env.unwrapped
    base.robot.reset(2.8, 0.0, 0.0)  # facing the wall at x = 3
    for _ in range(5):
        _, _, terminated, _, info = env.step(2)
        assert info["hit"] == ("wall" if terminated else "")
        if terminated:
            break
    assert terminated and info["collision"]
    env.reset(seed=5)
    mover = base.arena.moving_positions()[0]  # its first waypoint, (-2.4, 0.75)
    base.robot.reset(float(mover[0]) + 0.35, float(mover[1]), math.pi)  # facing it, 0.2 m off
    _, _, terminated, _, info = env.step(2)
    assert terminated and info["hit"] == "moving"
    env.close()


def test_collisions_by_hit_on_hand_made_episodes():
    episodes = pd.DataFrame({
        "variant": ["ddqn"] * 4 + ["dqn"] * 2,
        "seed": [0, 0, 1, 1, 0, 0],
        "collision": [True, False, True, True, False, False],
        "hit": ["moving", "", "static", "moving", "", ""],
    })  # fmt: skip
    table = hits.collisions_by_hit(episodes).set_index(["variant", "seed"])
    assert table.loc[("ddqn", 0), ["collisions", "moving", "static", "wall"]].tolist() == [
        0.5, 0.5, 0.0, 0.0]  # fmt: skip
    assert table.loc[("ddqn", 1), "collisions"] == 1.0
    assert table.loc[("ddqn", 1), "share moving"] == 0.5
    assert table.loc[("dqn", 0), "collisions"] == 0.0
    assert math.isnan(table.loc[("dqn", 0), "share moving"])
    assert hits.hit_sentence(table.reset_index()) == (
        "DQN collided in none of its 2 test episodes; DDQN collided in 3 of its 4 test "
        "episodes (2 moving, 1 static, 0 wall; 67% with a moving obstacle)."
    )


def test_control_period_and_reward_constants():
    env = train.make_env(0.0, reading=SearchReading(control_dt=0.2, reward="robotis4"))
    env.reset(seed=5)
    base = env.unwrapped
    assert base.world.control_dt == pytest.approx(0.2)
    assert isinstance(base.reward_fn, SearchReward)
    assert (base.reward_fn.collision, base.reward_fn.goal) == (-500.0, 1000.0)
    base.robot.reset(0.0, 2.49, math.pi)  # 0.51 m from the wall at y = 3, along it
    _, _, _, _, info = env.step(2)
    assert info["reward_near_obstacle"] == 0.0
    base.robot.reset(0.0, 2.55, math.pi)  # 0.45 m from it
    _, _, _, _, info = env.step(2)
    assert info["reward_near_obstacle"] == -5.0 and not info["collision"]
    base.robot.reset(0.0, 2.85, math.pi / 2)  # into the wall: 0.096 m after the step
    _, reward, terminated, _, info = env.step(2)
    assert terminated and reward == -500.0 and info["reward_near_obstacle"] == 0.0
    env.close()
    terms = SearchReward.of("robotis1")(action=2, collided=False, reached=True,
                                        first_detection=False, assumed=True, heading_error=0.0,
                                        distance=0.1, start_distance=2.0, near=True)  # fmt: skip
    assert terms == {"collision": 0.0, "goal": 200.0, "detection": 0.0, "heading": 0.0,
                     "near_obstacle": 0.0}  # fmt: skip


def test_bad_readings_are_refused_and_the_config_names_the_same_choices():
    for bad in ({"step_limit": "attempt"}, {"spawn": "ring"}, {"reward": "x"},
                {"control_dt": 0.0}):  # fmt: skip
        with pytest.raises(ValueError, match=next(iter(bad))):
            SearchReading(**bad)
    assert dqn_config.STEP_LIMITS == search.STEP_LIMITS
    assert dqn_config.SPAWNS == search.SPAWNS and dqn_config.REWARDS == search.REWARDS
    with pytest.raises(ParameterError, match="step_limit"):
        DqnObjectSearchConfig(step_limit="attempt").validate()
    config = DqnObjectSearchConfig(target_spawn="box", keep_target=True, control_dt=0.2)
    reading = DqnParams.of(config, "ddqn").reading()
    assert reading == SearchReading("target", "box", True, 0.2, "paper")
    assert dqn_config.reading_of(config) == reading


# -- the oracle -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("bearing_deg", "expected"),
    [(0.0, 2), (45.0, 0), (15.0, 1), (-10.0, 3), (-30.0, 4), (-170.0, 4)],
)
def test_pursuit_turns_onto_the_target(bearing_deg, expected):
    b = math.radians(bearing_deg)
    pose = (1.0, 1.0, 0.3)
    target = (1.0 + 2.0 * math.cos(0.3 + b), 1.0 + 2.0 * math.sin(0.3 + b))
    assert oracle.pursuit_action(pose, target, 0.36) == expected


def test_the_perfect_searcher_cannot_beat_the_kinematic_bound_and_is_deterministic():
    # each new can is >= 1 m away and counts within 0.2 m: >= 0.8 m of driving at 0.15 m/s
    for dt in (0.36, 0.2):
        reading = SearchReading(control_dt=dt)
        table = oracle.run_searcher(reading, "perfect", 4, seed=11)
        bound = 100 // math.ceil(0.8 / (0.15 * dt))
        assert (table["goals"] <= bound).all() and (table["goals"] >= 1).all()
        assert (table["steps"] == 100).all() and (table["end"] == "timeout").all()
        pd.testing.assert_frame_equal(table, oracle.run_searcher(reading, "perfect", 4, seed=11))
    # at 0.2 s a perfect robot gets ~1 can an episode: well under the paper's 1.71 best
    slow = oracle.run_searcher(SearchReading(control_dt=0.2), "perfect", 6, seed=11)
    assert slow["goals"].mean() < oracle.PAPER_BEST_RUN / 100


def test_the_detector_searcher_turns_until_it_sees_something():
    env = ghost(SearchReading())
    base = env.unwrapped
    base.place((0.0, 0.0, 0.0), (-2.0, 0.0))  # the can behind the robot: nothing assumed
    searcher = oracle.ScriptedSearcher("detector")
    assert base.tracker.goal is None and searcher(base) == 0
    base.place((0.0, 0.0, 0.0), (1.5, 0.3))  # in view, close: assumed, pursued
    assert base.tracker.goal is not None and searcher(base) in (1, 2)
    with pytest.raises(ValueError, match="knowledge"):
        oracle.ScriptedSearcher("psychic")
    env.close()


def test_ruled_out_is_the_perfect_searchers_ci_below_the_papers_best_run():
    table = pd.DataFrame({
        "reading": ["a", "a", "b", "b"], "searcher": ["perfect", "detector"] * 2,
        "ci_high": [165.0, 120.0, 400.0, 150.0],
    })  # fmt: skip
    assert oracle.ruled_out(table).tolist() == [True, True, False, False]
    assert oracle.ruled_out(table, best_run=100).tolist() == [False] * 4


def test_oracle_run_specs_write_their_ceilings(tmp_path):
    config = DqnObjectSearchConfig().for_profile("smoke")
    specs = oracle.run_specs(config, tmp_path)
    assert [s.variant for s in specs] == ["oracle_perfect", "oracle_detector"]
    assert specs[0].params.total_steps == config.oracle_episodes * len(oracle.READINGS)
    few = {k: oracle.READINGS[k] for k in list(oracle.READINGS)[:2]}
    table = oracle.ceilings(few, 2, 5, ("perfect",))
    assert list(table["reading"]) == list(few) and (table["episodes"] == 2).all()
    assert (table["ci_low"] <= table["goals_per_100"]).all()
    assert (table["goals_per_100"] <= table["ci_high"]).all()


# -- the learner fields -----------------------------------------------------------------------


@pytest.mark.parametrize(("terminal", "scale"), [(False, 1.0), (True, 0.01)])
def test_time_outs_and_reward_scale_reach_the_learner(tmp_path, terminal, scale):
    import torch as th

    from roughnav.agents.dqn import TdLoggingDQN

    config = DqnObjectSearchConfig(timeouts_terminal=terminal, reward_scale=scale, device="cpu")
    p = DqnParams.of(config, "ddqn")
    env = train.make_env(0.0, reading=p.reading())
    model = train.build_model(p, env, seed=0)
    # SB3 stores a time-out as terminal exactly when it does not handle time-outs
    assert model.replay_buffer.handle_timeout_termination is (not terminal)
    assert model.reward_scale == scale
    obs = th.zeros((1, 29))
    target = model.td_targets(th.tensor([[200.0]]), th.tensor([[1.0]]), obs, 0.99)
    assert target.item() == pytest.approx(200.0 * scale)  # terminal: the scaled reward alone
    model.save(tmp_path / "m.zip")
    assert TdLoggingDQN.load(tmp_path / "m.zip", device="cpu").reward_scale == scale
    env.close()
    with pytest.raises(ValueError, match="reward_scale"):
        TdLoggingDQN("MlpPolicy", env, reward_scale=0.0)


def test_a_saved_run_from_another_setup_is_not_judged_as_this_one():
    from roughnav.papers.dqn_object_search import sweeps

    paper = DqnObjectSearchConfig().for_profile("paper").to_dict()
    assert sweeps.setup_mismatch(paper) == []
    older = {k: v for k, v in paper.items() if k not in ("step_limit", "reward_scale")}
    assert sweeps.setup_mismatch(older) == ["step_limit", "reward_scale"]
    assert sweeps.setup_mismatch({**paper, "control_dt": 0.2}) == ["control_dt"]
    assert sweeps.setup_mismatch({**paper, "seeds": [0]}) == []  # not the paper's setup
    # a run saved before the dueling head existed ran without it, the paper profile's value
    assert sweeps.setup_mismatch({k: v for k, v in paper.items() if k != "dueling"}) == []
    assert sweeps.setup_mismatch({**paper, "dueling": True}) == ["dueling"]


def test_sweep_points_made_under_another_setup_are_left_out(tmp_path):
    import json

    from roughnav.papers.dqn_object_search import sweeps

    config = DqnObjectSearchConfig().for_profile("quick").to_dict()
    folder = tmp_path / "gamma"
    points = [{"name": f"gamma={g}", "parameters": {"gamma": g}} for g in (0.9, 0.99)]
    folder.mkdir()
    (folder / "sweep.json").write_text(json.dumps({"points": points}))
    before_dueling = {k: v for k, v in config.items() if k != "dueling"}  # ran without it
    for g, params in ((0.9, {**config, "gamma": 0.9, "step_limit": "episode"}),
                      (0.99, {**before_dueling, "gamma": 0.99, "seeds": [5]})):  # fmt: skip
        (folder / f"gamma={g}").mkdir()
        record = {"status": "complete", "parameters": json.loads(json.dumps(params, default=list))}
        (folder / f"gamma={g}" / "run.json").write_text(json.dumps(record))
    merged = pd.DataFrame({"gamma": [0.9, 0.99], "metric": ["m", "m"], "value": [1.0, 2.0]})
    kept, text = sweeps.current_points(merged, folder, "gamma", config)
    assert kept["gamma"].tolist() == [0.99]  # another seed list is not another setup, nor
    # a record from before the dueling head (it ran without one)
    assert "`0.9`" in text and "`step_limit`" in text
    assert sweeps.current_points(None, folder, "gamma", config) == (None, "")


def test_a_sweep_tables_collisions_come_from_each_points_per_seed_table(tmp_path):
    import json

    from roughnav.papers.dqn_object_search import sweeps

    folder = tmp_path / "readings_reward"
    points = [{"name": f"reward_constants={r}", "parameters": {"reward_constants": r}}
              for r in ("paper", "robotis4", "robotis1")]  # fmt: skip
    folder.mkdir()
    (folder / "sweep.json").write_text(json.dumps({"points": points}))
    for r, rates in (("paper", (0.3, 0.2, 0.1)), ("robotis4", (0.05, 0.05, 0.05))):
        (folder / f"reward_constants={r}").mkdir()
        csv = folder / f"reward_constants={r}" / f"{sweeps.PER_SEED_TABLE}.csv"
        pd.DataFrame({"variant": "ddqn", "seed": [0, 1, 2], "mean": 100.0, "std": 1.0,
                      "max": 110, "collision_rate": rates}).to_csv(
            csv, index=False)  # fmt: skip
    collisions = sweeps.point_collisions(folder, "reward_constants")  # robotis1: unfinished
    assert sorted(set(collisions["reward_constants"])) == ["paper", "robotis4"]
    goals = pd.DataFrame({
        "reward_constants": ["paper"] * 3 + ["robotis4"] * 3, "agent": "ddqn",
        "seed": [0, 1, 2] * 2, "metric": "test_goals_mean",
        "value": [150.0, 160.0, 170.0, 120.0, 120.0, 120.0],
    })  # fmt: skip
    merged = pd.concat([goals, goals.assign(metric="final_avg_return")], ignore_index=True)
    table = sweeps.sweep_table(merged, "reward_constants", collisions).set_index(
        "reward_constants")  # fmt: skip
    assert table.loc["paper", "collision_rate"] == pytest.approx(0.2)  # IQM of 3 = the mean
    assert table.loc["robotis4", "collision_rate"] == pytest.approx(0.05)
    assert table.loc["robotis4", "test_goals_mean"] == pytest.approx(120.0)
    text = sweeps.field_sweep_sentence(table.reset_index(), "reward_constants", "paper")
    assert "`robotis4` 120.0 [120.0, 120.0] with 0.05 [0.05, 0.05] collisions per episode" in text
    assert "The adopted `paper` gives the most." in text
    text = sweeps.field_sweep_sentence(table.reset_index(), "reward_constants", "robotis4")
    assert "The most is at `paper`, not at the adopted `robotis4`." in text  # 160 > [120, 120]
    rows = (merged["reward_constants"] == "robotis4") & (merged["metric"] == "test_goals_mean")
    merged.loc[rows, "value"] = [150.0, 160.0, 171.0]
    table = sweeps.sweep_table(merged, "reward_constants", collisions)
    text = sweeps.field_sweep_sentence(table, "reward_constants", "paper")
    assert "The most is at `robotis4`, not at the adopted `paper`, a difference inside" in text
    assert "collision_rate" not in sweeps.sweep_table(merged, "reward_constants").columns


def test_the_reward_validation_sentence_reads_the_decision(tmp_path):
    import json

    from roughnav.papers.dqn_object_search import sweeps

    assert sweeps.reward_validation_sentence(tmp_path) == ""
    decision = {"robotis4_collisions_per_episode": 0.212, "paper_collisions_per_episode": 0.29,
                "robotis4_goals_per_100": 123.2, "paper_goals_per_100": 184.07,
                "tests": {"collisions_below_0.2": False, "goals_at_least_100": True},
                "adopt_robotis4": False, "n": "3 seeds"}  # fmt: skip
    (tmp_path / "decision.json").write_text(json.dumps(decision))
    text = sweeps.reward_validation_sentence(tmp_path)
    assert "123.2 cans per 100 episodes with 0.212 collisions" in text
    assert "keeps the paper's (the rule's test failed: collisions below 0.2)" in text
    (tmp_path / "decision.json").write_text(json.dumps({**decision, "adopt_robotis4": True}))
    assert "so the config adopts them." in sweeps.reward_validation_sentence(tmp_path)


def test_the_committed_reward_validation_is_where_the_notebook_reads_it():
    from roughnav.papers.dqn_object_search import sweeps

    assert (sweeps.REWARD_VALIDATION / "decide.py").is_file()
    assert "so the config keeps the paper's" in sweeps.reward_validation_sentence()


def _validation(paper, stage4):
    """A hand-made validation result: (collisions, goals) per seed for each constants."""
    out = {}
    for name, runs in (("paper", paper), ("robotis4", stage4)):
        for seed, (c, g) in zip((100, 101, 102), runs, strict=False):
            out[f"{name}/{seed}"] = {"collisions_per_episode": c, "goals_per_100": g}
    return out


@pytest.mark.parametrize(
    ("paper_collisions", "stage4", "adopt", "failed"),
    [
        (0.3, ((0.15, 150.0), (0.1, 120.0), (0.2, 130.0)), True, []),  # 0.15 < 0.2, 133 cans
        (0.3, ((0.25, 150.0), (0.2, 120.0), (0.2, 130.0)), False, ["collisions_below_0.2"]),
        (0.3, ((0.1, 90.0), (0.1, 100.0), (0.1, 101.0)), False, ["goals_at_least_100"]),  # 97
        (0.18, ((0.19, 150.0),) * 3, False, ["fewer_collisions_than_paper"]),
    ],
)
def test_the_reward_rule_adopts_stage_4_only_when_every_test_passes(
    paper_collisions, stage4, adopt, failed
):
    from roughnav.papers.dqn_object_search import sweeps

    paper = tuple((paper_collisions, g) for g in (180.0, 170.0, 160.0))
    decision = sweeps.decide_reward_constants(_validation(paper, stage4))
    assert decision["adopt_robotis4"] is adopt
    assert [name for name, ok in decision["tests"].items() if not ok] == failed
    assert decision["paper_goals_per_100"] == pytest.approx(170.0)


def test_the_reward_rule_refuses_runs_on_different_seeds():
    from roughnav.papers.dqn_object_search import sweeps

    with pytest.raises(ValueError, match="must be the same"):
        sweeps.decide_reward_constants(_validation(((0.2, 100.0),) * 3, ((0.1, 100.0),) * 2))


def test_the_committed_decision_is_the_rule_applied_to_the_committed_result():
    import json

    from roughnav.papers.dqn_object_search import sweeps

    folder = sweeps.REWARD_VALIDATION
    decision = json.loads((folder / "decision.json").read_text())
    again = sweeps.decide_reward_constants(json.loads((folder / "result.json").read_text()))
    assert {k: decision[k] for k in again} == again


def _dueling_episodes(plain, dueling, episodes=10):
    """Hand-made validation episodes: per seed (collisions, cans) counts out of ``episodes``
    test episodes for each arm; the cans fall on the first episodes, one each."""
    rows = []
    for flag, arm in ((False, plain), (True, dueling)):
        for seed, (collisions, cans) in zip((100, 101, 102), arm, strict=False):
            rows += [
                {
                    "dueling": flag,
                    "seed": seed,
                    "episode": e,
                    "collision": e < collisions,
                    "goals": int(e < cans),
                }
                for e in range(episodes)
            ]
    return pd.DataFrame(rows)


@pytest.mark.parametrize(
    ("dueling", "adopt", "failed"),
    [
        # plain: 3, 3, 3 collisions in 10 (0.3), 9 cans in 10 (90 per 100) on every seed
        (((2, 9), (2, 9), (3, 8)), True, []),  # 0.233: 0.067 fewer, on 2 seeds, 3.3 cans fewer
        (((3, 9), (3, 9), (3, 9)), False, ["collisions_fewer_by", "seeds_fewer"]),  # as many
        (((0, 9), (3, 9), (3, 9)), False, ["seeds_fewer"]),  # 0.1 fewer, but on one seed
        (((2, 7), (2, 8), (2, 9)), True, []),  # 80 cans: exactly the 10 fewer the rule allows
        (((2, 7), (2, 7), (2, 9)), False, ["goals_drop_at_most"]),  # 76.7: 13.3 fewer
    ],
)
def test_the_dueling_rule_adopts_the_head_only_when_every_test_passes(dueling, adopt, failed):
    from roughnav.papers.dqn_object_search import sweeps

    plain = ((3, 9),) * 3
    decision = sweeps.decide_dueling(_dueling_episodes(plain, dueling))
    assert decision["adopt"] is adopt
    assert [name for name, ok in decision["tests"].items() if not ok] == failed
    assert decision["mean_collisions"]["plain"] == pytest.approx(0.3)
    assert decision["mean_goals_per_100"]["plain"] == pytest.approx(90.0)
    ci = decision["difference_ci"]
    assert ci["low"] <= ci["value"] <= ci["high"] and "3 seeds" in ci["n"]


def test_the_dueling_rule_refuses_runs_on_different_seeds():
    from roughnav.papers.dqn_object_search import sweeps

    with pytest.raises(ValueError, match="must be the same"):
        sweeps.decide_dueling(_dueling_episodes(((3, 9),) * 3, ((2, 9),) * 2))


def test_the_dueling_sentence_says_what_the_rule_decided(tmp_path):
    import json

    from roughnav.papers.dqn_object_search import sweeps

    assert sweeps.dueling_validation_sentence(tmp_path) == ""
    decision = sweeps.decide_dueling(_dueling_episodes(((3, 9),) * 3, ((2, 9), (2, 9), (3, 8))))
    (tmp_path / "decision.json").write_text(json.dumps(decision))
    text = sweeps.dueling_validation_sentence(tmp_path)
    assert "0.233 collisions per episode" in text and "without it 0.300" in text
    assert text.endswith("so quick adopts the head.")


@pytest.mark.parametrize("dueling", [False, True])
def test_the_dueling_field_picks_the_q_network_of_both_agents(dueling):
    import dataclasses

    from roughnav.agents.dqn import DuelingQNetwork

    config = dataclasses.replace(DqnObjectSearchConfig().for_profile("smoke"), dueling=dueling)
    env = train.make_env(config.detector_noise, reading=dqn_config.reading_of(config))
    try:
        for agent in ("dqn", "ddqn"):
            p = DqnParams.of(config, agent)
            assert p.dueling is dueling
            model = train.build_model(p, env, seed=0)
            assert isinstance(model.q_net, DuelingQNetwork) is dueling
            assert isinstance(model.q_net_target, DuelingQNetwork) is dueling
    finally:
        env.close()


def test_the_committed_dueling_decision_is_the_rule_applied_to_the_committed_episodes():
    import json

    from roughnav.papers.dqn_object_search import sweeps

    folder = sweeps.DUELING_VALIDATION
    decision = json.loads((folder / "decision.json").read_text())
    again = json.loads(json.dumps(sweeps.decide_dueling(pd.read_csv(folder / "episodes.csv"))))
    assert again == decision
    assert set(decision["collisions_per_episode"]["plain"]) == {"100", "101", "102"}
