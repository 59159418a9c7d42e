"""a3c_rough_terrain: the run's env, the baselines by hand, the test loop's determinism, the
Table I estimates on a hand-made table, the training curves' window, and the trainer's
record on a tiny run."""

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from roughnav import registry
from roughnav.agents.a3c import A3CPolicy
from roughnav.evaluation import two_level_bootstrap
from roughnav.experiment import AGENTS_DIR, Progress, run_all
from roughnav.papers.a3c_rough_terrain import analysis, behaviour, evaluate, train, validation
from roughnav.papers.a3c_rough_terrain.config import CONTROL_PERIOD, STUCK_SECONDS
from roughnav.papers.a3c_rough_terrain.network import TerrainA3CNet

SMOKE = registry.resolve("a3c_rough_terrain", "smoke")


def smoke_episodes(policy, n, first=0):
    """Test episodes ``first`` .. ``first + n - 1`` of the 100 m², 90 % cell at the smoke
    profile's image sizes and physics rate."""
    return evaluate.run_episodes(policy, 100, 0.9, n, depth_size=SMOKE.depth_size,
                                 elevation_cells=SMOKE.elevation_cells,
                                 physics_hz=SMOKE.physics_hz, first=first)  # fmt: skip


def small_env(**kwargs):
    return train.make_env(depth_size=32, elevation_cells=48, physics_hz=60.0, **kwargs)


def test_the_run_env_holds_each_primitive_for_the_control_period():
    env = small_env(traversability=0.9)
    assert env.world.control_dt == pytest.approx(CONTROL_PERIOD)
    assert env.task.stuck_steps == round(STUCK_SECONDS / CONTROL_PERIOD)
    assert env.max_steps == 600
    check_env(env, skip_render_check=True)
    env.close()


def test_a_physics_rate_that_does_not_divide_the_control_period_is_refused():
    with pytest.raises(ValueError, match="physics_hz"):
        train.make_env(physics_hz=47.0)


def test_training_terrains_draw_their_traversability_from_the_range():
    env = small_env(traversability=(0.7, 0.9))
    drawn = set()
    for seed in range(4):
        env.reset(seed=seed)
        drawn.add(round(env.traversability, 6))
        assert 0.7 <= env.traversability <= 0.9
    assert len(drawn) == 4
    env.close()


@pytest.mark.parametrize(
    ("bearing", "action"),
    [
        (0.5, evaluate.LEFT),
        (-0.5, evaluate.RIGHT),
        (0.1, evaluate.FORWARD),
        (-0.19, evaluate.FORWARD),
    ],
)
def test_the_heuristic_turns_toward_the_goal_then_drives(bearing, action):
    obs = {"orientation": np.array([0.0, 0.0, bearing / math.pi], dtype=np.float32)}
    assert evaluate.HeuristicPolicy(tolerance=0.2).act(obs) == action


def test_the_random_policy_is_reproducible_per_episode_seed():
    a, b = evaluate.RandomPolicy(), evaluate.RandomPolicy()
    a.reseed(7)
    b.reseed(7)
    assert [a.act(None) for _ in range(20)] == [b.act(None) for _ in range(20)]


def test_the_same_test_episode_is_the_same_for_every_call():
    one = smoke_episodes(evaluate.HeuristicPolicy(), 2, first=3)
    two = smoke_episodes(evaluate.HeuristicPolicy(), 2, first=3)
    cols = ["episode", "outcome", "steps", "start_distance_m", "final_distance_m", "path_m"]
    pd.testing.assert_frame_equal(one[cols], two[cols])
    assert list(one["episode"]) == [3, 4]
    assert set(one["outcome"]) <= set(evaluate.OUTCOMES)


def _table(rows):
    return pd.DataFrame(
        [
            {"policy": p, "seed": s, "condition": c, "outcome": o, "steps": 10, "action_time_s": t}
            for p, s, c, o, t in rows
        ]
    )


def test_the_claim_estimates_on_a_hand_made_table():
    rows = []
    for seed, wins in ((0, 3), (1, 1)):  # seed 0: 3 of 4 in 100_90; seed 1: 1 of 4
        rows += [
            ("a3c", seed, "100_90", "success" if k < wins else "stuck", 0.002) for k in range(4)
        ]
        rows += [("a3c", seed, "100_80", "success" if k < 1 else "flip", 0.004) for k in range(4)]
    rows += [("heuristic", 0, "100_90", "success" if k < 1 else "stuck", 0.0) for k in range(4)]
    for cond in ("100_85", "400_90", "400_85", "400_80"):
        rows += [("a3c", s, cond, "timeout", 0.003) for s in (0, 1)]
    est = analysis.claim_estimates(_table(rows))
    assert est["success_100_90"].value == pytest.approx(0.5)  # mean of 0.75 and 0.25
    assert est["trend_100_90_minus_80"].value == pytest.approx(0.25)
    assert est["gain_over_heuristic_100_90"].value == pytest.approx(0.25)
    assert est["size_400_over_100_90"].value == pytest.approx(-1.0)  # (0 - 0.5) / 0.5
    # failed episodes per seed: seed 0 has 1 stuck, 3 flips and 4 time-outs; seed 1 3, 3, 4
    seed0 = [1.0] * 1 + [0.0] * 3 + [0.0] * 4
    seed1 = [1.0] * 3 + [0.0] * 3 + [0.0] * 4
    expected = two_level_bootstrap([np.array(seed0), np.array(seed1)])
    assert est["stuck_share_of_failures"].value == pytest.approx(expected.value)
    # per seed (4 x 2 ms + 4 x 4 ms + 8 x 3 ms) / 16 episodes = 3 ms
    assert est["action_time_s"].value == pytest.approx(0.003)


def test_training_curves_average_the_last_window_at_common_episode_counts():
    episodes = pd.DataFrame(
        {
            "seed": [0] * 6 + [1] * 4,
            "timestep": list(range(6)) + list(range(4)),
            "return": [0, 1, 2, 3, 4, 5, 10, 10, 10, 10],
            "length": [5] * 10,
            "outcome": ["stuck"] * 10,
        }
    )
    curves = analysis.training_curves(episodes, window=2, points=3)
    # seed 1 has 4 episodes: read at episodes 2..4 for both seeds
    assert sorted(set(curves["episode"])) == [2, 3, 4]
    seed0 = curves[curves["seed"] == 0].set_index("episode")["return"]
    assert seed0.to_dict() == {2: 0.5, 3: 1.5, 4: 2.5}


def test_a_tiny_training_run_writes_its_policy_and_log(tmp_path):
    spec = train.run_specs(SMOKE, tmp_path)[0]
    progress = Progress()
    summary = train.train(spec, tmp_path, progress)
    assert (tmp_path / train.POLICY_FILE).exists()
    log = pd.read_csv(tmp_path / "episodes.csv")
    assert list(log.columns) == list(train.EPISODE_COLUMNS)
    assert summary["steps"] >= SMOKE.total_steps and progress.local == summary["steps"]
    assert set(summary["seconds_per_worker"][0]) == {"env_s", "act_s", "learn_s"}
    policy = evaluate.load_policy("a3c", tmp_path / train.POLICY_FILE)
    table = smoke_episodes(policy, 1)
    assert len(table) == 1 and table["action_time_s"].iloc[0] > 0


def test_with_train_conv_off_training_moves_all_but_the_conv_branches(tmp_path):
    spec = train.run_specs(SMOKE, tmp_path)[0]
    params = dataclasses.replace(spec.params, train_conv=False, t_max=5)
    train.train(dataclasses.replace(spec, params=params), tmp_path, Progress())
    trained = evaluate.load_policy("a3c", tmp_path / train.POLICY_FILE).model.state_dict()
    torch.manual_seed(spec.seed)  # the learner seeds torch so before it builds the model
    initial = train.TerrainA3CNet(**train.network_kwargs(params)).state_dict()
    moved = {k for k in initial if not torch.equal(initial[k], trained[k])}
    assert moved and not any(k.startswith(("depth.", "elevation.")) for k in moved)
    assert {k.split(".")[0] for k in moved} >= {"orientation", "lstm", "actor", "critic"}


def _cli(*args, env=None):
    return subprocess.run(
        [sys.executable, "-m", "roughnav", "evaluate", "a3c_rough_terrain", *args],
        capture_output=True, text=True, timeout=120, env=env,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--size", "100"], "size: --size and --traversability go together"),
        (["--env", "100_90", "--size", "100", "--traversability", "0.9"], "env: give --env"),
        (["--size", "300", "--traversability", "0.9"], "env: unknown '300_90'; allowed: 100_90"),
        (["--env", "100_90", "--agent", "ppo"], "agent: unknown 'ppo'; allowed: a3c"),
    ],
)
def test_evaluate_cli_errors_are_one_line_exit_2(args, message):
    proc = _cli(*args)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1 and message in proc.stderr


def test_evaluate_cli_tests_every_saved_seed_in_a_table_i_cell(tmp_path):
    root = tmp_path / "repo"
    agents = root / "results" / "a3c_rough_terrain" / "smoke" / AGENTS_DIR
    run_all(train.run_specs(SMOKE, agents), processes=1, progress=False)
    env = {**os.environ, "ROUGHNAV_ROOT": str(root)}
    proc = _cli("--profile", "smoke", "--size", "100", "--traversability", "0.9",
                "--episodes", "2", "--seed", "5", "--json", env=env)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert result["env"] == "100_90" and result["episodes_per_seed"] == 2
    [(name, seed0)] = result["per_seed"].items()
    assert name == "seed0"
    # the same two test episodes, run here: the command tested that agent on those terrains
    policy = evaluate.load_policy("a3c", agents / "a3c" / "seed0" / train.POLICY_FILE)
    here = smoke_episodes(policy, 2, first=5)
    assert seed0["mean_steps"] == here["steps"].mean()
    for o in evaluate.OUTCOMES:
        assert seed0[f"{o}_rate"] == (here["outcome"] == o).mean()


def test_the_stuck_claim_waits_for_an_agent_that_reaches_half_its_goals():
    rows = [("a3c", 0, cond, "success" if k == 0 else "stuck", 0.001)
            for cond in ("100_90", "100_85", "100_80", "400_90", "400_85", "400_80")
            for k in range(4)]  # fmt: skip
    rows += [("heuristic", 0, "100_90", "success", 0.0)]
    est = analysis.claim_estimates(_table(rows))
    assert est["success_100_90"].value == pytest.approx(0.25)
    assert isinstance(est["stuck_share_of_failures"], str)
    assert "under the 50%" in est["stuck_share_of_failures"]


@pytest.mark.parametrize(
    ("big", "ending"),
    [(0.225, "4 times the budget raised it by 0.125."),
     (0.05, "4 times the budget did not raise it (-0.050).")],
)  # fmt: skip
def test_the_budget_sentence_orders_the_budgets_and_says_what_more_steps_did(big, ending):
    table = pd.DataFrame(
        {
            "total_steps": ["240000", "240000", "60000", "60000"],  # as a merged CSV reads back
            "policy": ["a3c", "heuristic", "a3c", "heuristic"],
            "success_100_90": [big, 0.8, 0.1, 0.8],
            "seeds": [2, 1, 2, 1],
        }
    )
    assert analysis.budget_sentence(table) == (
        f"The agent's success on 100_90: 0.100 at 60,000 steps (mean of 2 seeds), {big:.3f} at "
        f"240,000 steps (mean of 2 seeds); the straight-to-goal heuristic's 0.800. {ending}"
    )


def test_the_learner_sentence_reads_both_points_of_the_sweep_table():
    table = pd.DataFrame(
        {
            "train_conv": [True, True, False, False],
            "policy": ["a3c", "heuristic", "a3c", "heuristic"],
            "success_100_90": [0.05, 0.8, 0.7, 0.8],
            "seeds": [2, 2, 2, 2],
        }
    )
    expected = (
        "The agent's success on 100_90, the whole network trained: 0.050 (mean of 2 seeds); "
        "the conv branches fixed: 0.700 (mean of 2 seeds)."
    )
    assert analysis.learner_sentence(table) == expected
    table["train_conv"] = table["train_conv"].astype(str)  # as a merged CSV reads back
    assert analysis.learner_sentence(table) == expected


def test_the_likely_cause_of_a_low_success_names_the_budget_sweeps_largest_point():
    from types import SimpleNamespace

    from roughnav.papers.a3c_rough_terrain.config import A3cRoughTerrainConfig

    row = SimpleNamespace(claim=SimpleNamespace(id="success_100_90"),
                          verdict=SimpleNamespace(verdict="not reproduced"))  # fmt: skip
    test = pd.DataFrame({"policy": ["a3c"] * 4 + ["heuristic"] * 4, "condition": "100_90",
                         "outcome": ["success", "stuck", "stuck", "timeout"] + ["success"] * 4,
                         "seed": 0, "steps": 100})  # fmt: skip
    summary = pd.DataFrame({"episodes": [150, 160], "success (last 50)": [0.0, 0.1]})
    shares = analysis.outcome_shares(test)
    quick, paper = A3cRoughTerrainConfig.for_profile("quick"), A3cRoughTerrainConfig()
    sweep = pd.DataFrame({"total_steps": ["60000", "240000"], "policy": "a3c",
                          "success_100_90": [0.1, 0.4], "seeds": 2})  # fmt: skip
    bare = analysis.likely_causes([row], summary, shares, test, quick, paper)["success_100_90"]
    assert (
        "it reaches 25% of the 100 m², 90 % test goals (greedy) against the heuristic's 100%"
        in (bare)
    )
    assert "budget sweep" not in bare and bare.endswith("is 'stuck'")
    cause = analysis.likely_causes([row], summary, shares, test, quick, paper, sweep)
    assert "; trained on 240,000 steps (the budget sweep), an agent reaches 40% there;" in cause[
        "success_100_90"]  # fmt: skip
    apart = {"bearing_encoding": ("angle", "sincos"), "orientation_skip": (False, True)}
    other = analysis.likely_causes([row], summary, shares, test, quick, paper, sweep, apart)
    assert (
        "; trained on 240,000 steps (the budget sweep) with another setup (bearing_encoding "
        "angle, orientation_skip false), not this notebook's, an agent reaches 40% there;"
    ) in other["success_100_90"]
    two = pd.concat([test, test[test["policy"] == "a3c"].assign(seed=1, outcome="timeout")])
    spread = analysis.likely_causes([row], summary, analysis.outcome_shares(two), two, quick,
                                    paper)["success_100_90"]  # fmt: skip
    assert (
        "; the seeds land far apart (on 100 m², 90 %: 0.25, 0.00), seed 1's test episodes "
        "ending most often in 'timeout' (100% of them)"
    ) in spread


def test_the_budget_difference_bootstraps_the_largest_point_against_the_smallest(tmp_path):
    points = [{"name": f"total_steps={n}", "parameters": {"total_steps": n}}
              for n in (60000, 240000, 960000)]  # fmt: skip
    (tmp_path / "sweep.json").write_text(json.dumps({"points": points}))

    def episodes(successes_per_seed):
        rows = [{"policy": "a3c", "seed": seed, "condition": "100_90",
                 "outcome": "success" if k < n else "timeout"}
                for seed, n in enumerate(successes_per_seed) for k in range(20)]  # fmt: skip
        return pd.DataFrame(rows)

    (tmp_path / "total_steps=60000").mkdir()
    episodes([2, 2]).to_csv(tmp_path / "total_steps=60000" / "test_episodes.csv", index=False)
    assert analysis.budget_difference(tmp_path) is None  # one point finished
    (tmp_path / "total_steps=240000").mkdir()
    episodes([12, 14]).to_csv(tmp_path / "total_steps=240000" / "test_episodes.csv", index=False)
    d = analysis.budget_difference(tmp_path)  # 960000 unfinished: 240000 against 60000
    assert d.value == pytest.approx(0.65 - 0.10) and 0 < d.low < d.value < d.high
    table = pd.DataFrame({"total_steps": [60000, 240000], "policy": "a3c",
                          "success_100_90": [0.10, 0.65], "seeds": 2})  # fmt: skip
    text = analysis.budget_sentence(table, difference=d)
    assert "4 times the budget raised it by 0.550, +0.550 [" in text
    n = "2 seeds × 20 episodes vs 2 seeds × 20 episodes"
    assert text.endswith(f"over seeds and episodes: {n}), a CI that excludes no change.")


def _validation(successes):
    """Validation episodes: ``successes[coef]`` lists each seed's successes out of 10."""
    rows = [{"entropy_coef": coef, "seed": 500 + k, "outcome": "success" if e < n else "stuck"}
            for coef, per_seed in successes.items() for k, n in enumerate(per_seed)
            for e in range(10)]  # fmt: skip
    return pd.DataFrame(rows)


@pytest.mark.parametrize(
    ("successes", "adopt"),
    [({0.01: [1, 1, 1], 0.001: [3, 2, 2]}, True),  # +0.133, higher on 3 of 3
     ({0.01: [1, 1, 1], 0.001: [2, 2, 1]}, False),  # higher on 2, but +0.067 < 0.10
     ({0.01: [1, 1, 1], 0.001: [6, 1, 0]}, False),  # +0.133, but higher on 1 of 3
     ({0.01: [3, 3, 3], 0.001: [1, 1, 1]}, False)],  # worse
)  # fmt: skip
def test_the_entropy_rule_adopts_only_a_gain_of_a_tenth_on_most_seeds(successes, adopt):
    d = analysis.decide_entropy(_validation(successes))
    assert d["adopt"] is adopt
    assert d["entropy_coef_for_quick"] == (0.001 if adopt else 0.01)
    expected = np.mean(successes[0.001]) / 10 - np.mean(successes[0.01]) / 10
    assert d["gain"] == pytest.approx(expected)
    assert d["difference_ci"]["low"] <= d["gain"] <= d["difference_ci"]["high"]


def test_the_entropy_rule_refuses_weights_trained_on_different_seeds():
    episodes = _validation({0.01: [1, 1, 1], 0.001: [2, 2, 2]})
    episodes.loc[episodes["entropy_coef"] == 0.001, "seed"] += 10
    with pytest.raises(ValueError, match="same seeds"):
        analysis.decide_entropy(episodes)


def test_the_committed_entropy_decision_is_the_rule_applied_to_its_episodes():
    folder = analysis.ENTROPY_VALIDATION
    committed = json.loads((folder / "result.json").read_text())
    committed.pop("wall_seconds_per_run")
    assert analysis.decide_entropy(pd.read_csv(folder / "validation_episodes.csv")) == committed
    text = analysis.entropy_validation_sentence()
    assert text.startswith("The entropy weight, judged on validation seeds by a rule written")
    assert ("so quick keeps the paper's 0.01" in text) != committed["adopt"]
    assert analysis.entropy_validation_sentence(folder / "nope") == ""


def test_a_sweep_point_at_the_notebooks_own_setting_is_named_same_agents_or_another_training(
    tmp_path,
):
    points = [{"name": f"total_steps={n}", "parameters": {"total_steps": n}}
              for n in (60000, 240000)]  # fmt: skip
    (tmp_path / "sweep.json").write_text(json.dumps({"points": points}))
    for seed in (0, 1):
        agent = tmp_path / "total_steps=60000" / "agents" / "a3c" / f"seed{seed}"
        agent.mkdir(parents=True)
        record = {"seed": seed, "artifacts": {"policy.pt": f"old{seed}"}}
        (agent / "train.json").write_text(json.dumps(record))
    table = pd.DataFrame({"total_steps": [60000, 240000], "policy": "a3c",
                          "success_100_90": [0.10, 0.225], "seeds": 2})  # fmt: skip
    test = pd.DataFrame({"policy": "a3c", "condition": "100_90", "seed": [0] * 4 + [1] * 4,
                         "outcome": ["success"] + ["stuck"] * 7})  # fmt: skip

    def sentence(hashes, value=60000):
        return analysis.own_point_sentence(tmp_path, table, "total_steps", value, test, hashes)

    assert sentence({0: "old0", 1: "old1"}) == (
        "The sweep's `total_steps` = 60000 point is this notebook's own run, the same agents."
    )
    other = sentence({0: "new0", 1: "new1"})
    assert other.startswith(
        "The sweep's `total_steps` = 60000 point is this notebook's "
        "configuration trained at another time (other agents, the same "
        "seeds): success on 100_90 0.100 there against 0.125 here."
    )
    assert "seeds [0, 1]" in sentence({0: "new0"})
    assert sentence({0: "old0", 1: "old1"}, value=120000) == ""  # no point at this budget
    assert sentence({0: "old0", 1: "old1"}, value=240000) == ""  # a point without agents yet

    # the point's run record lacks the fields added since (read as their defaults, angle and
    # no skip), which a quick config with the sine-cosine reading does not share
    quick = registry.resolve("a3c_rough_terrain", "quick")
    ran = {k: v for k, v in quick.to_dict().items()
           if k not in ("bearing_encoding", "orientation_skip", "gae_lambda")}  # fmt: skip
    (tmp_path / "total_steps=60000" / "run.json").write_text(json.dumps({"parameters": ran}))
    apart = analysis.own_point_sentence(tmp_path, table, "total_steps", 60000, test,
                                        {0: "new0", 1: "new1"}, config=quick)  # fmt: skip
    assert apart == (
        "The sweep's `total_steps` = 60000 point is not this notebook's configuration: it ran "
        "with bearing_encoding angle, orientation_skip false (here sincos, true). Its success "
        "on 100_90 was 0.100 there against 0.125 here."
    )
    paper_reading = dataclasses.replace(quick, bearing_encoding="angle", orientation_skip=False)
    assert analysis.own_point_sentence(tmp_path, table, "total_steps", 60000, test,
                                       {0: "new0", 1: "new1"},
                                       config=paper_reading).startswith(
        "The sweep's `total_steps` = 60000 point is this notebook's configuration trained"
    )  # fmt: skip


def test_the_setting_rule_judges_any_column_by_its_rule():
    episodes = _validation({0.01: [1, 1, 1], 0.001: [3, 2, 2]})
    episodes["orientation"] = episodes.pop("entropy_coef").map(
        {0.01: "angle", 0.001: "sincos+skip"}
    )
    d = analysis.decide_setting(episodes, "orientation", analysis.ORIENTATION_RULE)
    assert d["adopt"] and d["orientation_for_quick"] == "sincos+skip"
    assert d["gain"] == pytest.approx(0.4 / 3) and d["seeds_higher"] == 3
    at_the_bar = {**analysis.ORIENTATION_RULE, "gain_at_least": 0.4 / 3}  # 0.1333...
    assert analysis.decide_setting(episodes, "orientation", at_the_bar)["adopt"]
    stricter = {**analysis.ORIENTATION_RULE, "gain_at_least": 0.2}
    assert not analysis.decide_setting(episodes, "orientation", stricter)["adopt"]
    with pytest.raises(ValueError, match="both orientation values need the same seeds"):
        analysis.decide_setting(episodes[episodes["orientation"] == "angle"], "orientation",
                                analysis.ORIENTATION_RULE)  # fmt: skip


def test_the_orientation_reading_is_a_deviation_only_where_it_is_not_the_papers():
    paper = registry.resolve("a3c_rough_terrain", "paper")
    assert not any("deviation 6" in d for d in analysis.deviations(paper, paper))
    ours = dataclasses.replace(paper, bearing_encoding="sincos", orientation_skip=True)
    (line,) = [d for d in analysis.deviations(ours, paper) if "deviation 6" in d]
    assert line.endswith("bearing_encoding sincos vs angle, orientation_skip yes vs no")


def _committed_validation(folder):
    """A validation folder's committed decision (without its timings) and its episodes."""
    committed = json.loads((folder / "result.json").read_text())
    committed.pop("wall_seconds_per_run")
    return committed, pd.read_csv(folder / "validation_episodes.csv")


def test_the_committed_orientation_decision_is_the_rule_applied_to_its_episodes():
    folder = analysis.ORIENTATION_VALIDATION
    committed, episodes = _committed_validation(folder)
    assert analysis.decide_setting(episodes, "orientation", analysis.ORIENTATION_RULE) == committed
    quick = registry.resolve("a3c_rough_terrain", "quick")
    adopted = (quick.bearing_encoding, quick.orientation_skip) == ("sincos", True)
    assert adopted == committed["adopt"]  # quick follows the decision
    text = analysis.orientation_validation_sentence()
    assert text.startswith("How the network reads the orientation, judged on validation seeds")
    assert ("so quick adopts it" in text) == committed["adopt"]
    assert "(the CI includes zero: the rule decides, not the CI)" in text
    assert analysis.orientation_validation_sentence(folder / "nope") == ""


def test_the_heuristic_only_turns_toward_the_goal_and_a_constant_left_turn_both_ways():
    table = smoke_episodes(evaluate.HeuristicPolicy(), 1)
    assert table["turns_toward"].iloc[0] > 0 and table["turns_away"].iloc[0] == 0
    assert table["reverse_steps"].iloc[0] == 0  # it only ever drives forward

    class AlwaysLeft:
        def reset(self):
            pass

        def act(self, obs):
            return evaluate.LEFT

    spun = smoke_episodes(AlwaysLeft(), 1).iloc[0]  # a spin passes the goal on both sides
    assert spun["turns_toward"] > 0 and spun["turns_away"] > 0

    class AlwaysBack(AlwaysLeft):
        def act(self, obs):
            return evaluate.BACKWARD

    backed = smoke_episodes(AlwaysBack(), 1).iloc[0]
    assert backed["reverse_steps"] == backed["steps"] > 0
    assert backed["turns_toward"] == backed["turns_away"] == 0


def test_the_turn_table_pools_each_policys_episodes_and_splits_the_agent_by_seed():
    test = pd.DataFrame({
        "policy": ["a3c", "a3c", "a3c", "heuristic"],
        "seed": [0, 0, 1, 0],
        "turns_toward": [3, 1, 2, 10],
        "turns_away": [1, 3, 6, 0],
        "reverse_steps": [5, 5, 30, 0],
        "steps": [10, 10, 40, 20],
    })  # fmt: skip
    turns = behaviour.turn_table(test)
    assert turns["share toward"].tolist() == [0.5, 0.25, 1.0]
    assert turns["share of steps in reverse"].tolist() == [0.5, 0.75, 0.0]
    text = behaviour.turn_sentence(turns)
    assert "A3C (ours) 0.38 (per seed 0.50, 0.25); straight to goal 1.00." in text
    assert text.endswith(
        "the share of steps in reverse tells apart: A3C (ours) 0.62 (per seed 0.50, 0.75); "
        "straight to goal 0.00."
    )
    assert text.startswith("Of the turns in place chosen with the goal more than 0.2 rad off")


def test_the_committed_gae_decision_is_the_rule_applied_to_its_episodes():
    folder = analysis.GAE_VALIDATION
    committed, episodes = _committed_validation(folder)
    assert analysis.decide_setting(episodes, "gae_lambda", analysis.GAE_RULE) == committed
    quick = registry.resolve("a3c_rough_terrain", "quick")
    assert quick.gae_lambda == committed["gae_lambda_for_quick"]  # quick follows the decision
    text = analysis.gae_validation_sentence()
    assert text.startswith("The policy step's advantage estimate, judged on validation seeds")
    assert ("so quick keeps eq. 2's advantage" in text) != committed["adopt"]


def _entropy_episodes(successes: dict[float, tuple[int, int, int]]) -> pd.DataFrame:
    """Hand-made validation episodes: per weight, the successes of seeds 500-502 in 10."""
    rows = [
        {"entropy_coef": coef, "seed": seed, "outcome": "success" if k < won else "timeout"}
        for coef, wins in successes.items()
        for seed, won in zip((500, 501, 502), wins, strict=True)
        for k in range(10)
    ]
    return pd.DataFrame(rows)


def test_the_lower_entropy_rules_adopt_the_better_passing_weight_or_keep_the_papers():
    # 0.001 gains 0.2 on all three seeds, 0 gains 0.4 on two: both pass, 0 is higher
    both = validation.decide_entropy_low(_entropy_episodes(
        {0.01: (2, 2, 2), 0.001: (4, 4, 4), 0.0: (8, 8, 2)}))  # fmt: skip
    assert both["candidates"]["0.001"]["adopt"] and both["candidates"]["0.0"]["adopt"]
    assert both["candidates"]["0.0"]["gain"] == pytest.approx(0.4)
    assert both["adopt"] and both["entropy_coef_for_quick"] == 0.0
    # a tie of the means goes to the larger weight
    tie = validation.decide_entropy_low(_entropy_episodes(
        {0.01: (2, 2, 2), 0.001: (4, 4, 4), 0.0: (6, 4, 2)}))  # fmt: skip
    assert tie["entropy_coef_for_quick"] == 0.001
    # 0 gains 0.1 on one seed only and 0.001 under 0.1: neither passes
    none = validation.decide_entropy_low(_entropy_episodes(
        {0.01: (2, 2, 2), 0.001: (3, 2, 3), 0.0: (5, 2, 2)}))  # fmt: skip
    assert not none["adopt"] and none["entropy_coef_for_quick"] == 0.01
    assert validation.entropy_low_sentence(Path("/nonexistent")) == ""


def test_decisiveness_weights_each_episode_by_its_steps_and_skips_the_baselines():
    test = pd.DataFrame({
        "policy": ["a3c", "a3c", "a3c", "heuristic"],
        "seed": [0, 0, 1, 0],
        "steps": [10, 30, 20, 5],
        "policy_entropy": [1.0, 1.4, 1.2, float("nan")],
        "likeliest_p": [0.5, 0.3, 0.4, float("nan")],
        "outcome": ["success", "timeout", "success", "success"],
    })  # fmt: skip
    table = behaviour.decisiveness_table(test)
    assert table["seed"].tolist() == [0, 1]
    assert table["entropy (nats)"].tolist() == pytest.approx([1.3, 1.2])  # (10 + 42) / 40
    assert table["likeliest action p"].tolist() == pytest.approx([0.35, 0.4])
    assert table["greedy success"].tolist() == [0.5, 1.0]
    assert behaviour.decisiveness_sentence(table).endswith(
        "seed 0 1.300 nats and 0.35, seed 1 1.200 nats and 0.40. A uniform choice among the "
        "four primitives is 1.386 nats and 0.25."
    )


def test_a_trained_policys_test_episodes_carry_its_action_distribution():
    kwargs = {"depth_size": 32, "elevation_size": 48, "lstm_size": 8, "train_conv": False}
    torch.manual_seed(0)
    policy = A3CPolicy(TerrainA3CNet(**kwargs), train.NETWORK, kwargs)
    row = smoke_episodes(policy, 1).iloc[0]
    assert 0.0 < row["policy_entropy"] <= behaviour.UNIFORM_ENTROPY + 1e-9
    assert 0.25 <= row["likeliest_p"] <= 1.0
    assert math.isnan(smoke_episodes(evaluate.HeuristicPolicy(), 1).iloc[0]["policy_entropy"])


def test_the_committed_lower_entropy_decision_is_the_rules_applied_to_its_episodes():
    folder = validation.ENTROPY_LOW_VALIDATION
    committed, episodes = _committed_validation(folder)
    assert validation.decide_entropy_low(episodes) == committed
    quick = registry.resolve("a3c_rough_terrain", "quick")
    assert quick.entropy_coef == committed["entropy_coef_for_quick"]  # quick follows it
    text = validation.entropy_low_sentence()
    assert text.startswith("The entropy weight again, with the orientation read as sine")
    assert f"so quick adopts zeta = {quick.entropy_coef:g}." in text


def test_the_entropy_weight_is_a_deviation_only_where_it_is_not_the_papers():
    paper = registry.resolve("a3c_rough_terrain", "paper")
    assert not any("deviation 9" in d for d in analysis.deviations(paper, paper))
    quick = registry.resolve("a3c_rough_terrain", "quick")
    (line,) = [d for d in analysis.deviations(quick, paper) if "deviation 9" in d]
    assert (
        line == "the learner's entropy weight vs the paper's (deviation 9): entropy_coef 0 vs 0.01"
    )


def test_sampled_episodes_draw_from_the_policy_reproducibly_on_the_test_terrains(tmp_path):
    specs = train.run_specs(SMOKE, tmp_path)
    run_all(specs, processes=1, progress=False)
    first = evaluate.sampled_episodes(SMOKE, specs, chunk=1)
    again = evaluate.sampled_episodes(SMOKE, specs, chunk=1)
    assert len(first) == SMOKE.eval_episodes and set(first["condition"]) == {"100_90"}
    pd.testing.assert_frame_equal(first.drop(columns="action_time_s"),
                                  again.drop(columns="action_time_s"))  # fmt: skip
    greedy = smoke_episodes(evaluate.load_policy("a3c", specs[0].run_dir / train.POLICY_FILE), 2)
    assert first["start_distance_m"].tolist() == greedy["start_distance_m"].tolist()


def test_greedy_vs_sampled_tables_both_ways_of_acting_per_seed():
    test = pd.DataFrame(
        {
            "policy": ["a3c"] * 4 + ["heuristic"],
            "seed": [0, 0, 1, 1, 0],
            "condition": "100_90",
            "outcome": ["success", "timeout", "timeout", "timeout", "success"],
        }
    )
    sampled = pd.DataFrame(
        {
            "policy": "a3c",
            "seed": [0, 0, 1, 1],
            "condition": "100_90",
            "outcome": ["success", "success", "success", "timeout"],
        }
    )
    table = behaviour.greedy_vs_sampled(test, sampled)
    assert table["seed 0"].tolist() == [0.5, 1.0] and table["seed 1"].tolist() == [0.0, 0.5]
    assert table["success"].tolist() == [0.25, 0.75]
    text = behaviour.sampled_sentence(table)
    assert text.startswith("On 100_90, taking the likeliest action the agents reach 0.250 [")
    assert (
        "drawing each action from the network's distribution, on the same terrains, 0.750" in text
    )
