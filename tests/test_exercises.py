"""Exercises that check themselves (issue 21): the instructor's answers pass, an empty, a wrong
or a failing answer gets "not yet" with a hint (never a traceback), and every check is recorded."""

import json

import numpy as np
import pandas as pd
import pytest

from roughnav import exercises
from roughnav.exercises import DONE, EXERCISES_FILE, NOT_YET

PAPERS = ("ddpg_mapless", "dqn_object_search", "td3_skid_steer", "a3c_rough_terrain")


def _ddpg_table() -> pd.DataFrame:
    table = pd.DataFrame({"goal_x": [1.0, 2.0, 0.0], "goal_y": [0.0, 0.0, 2.0],
                          "outcome": ["reached", "collision", "timeout"]})  # fmt: skip
    # the collision passed 0.6 m from its target, the time-out never came within 1 m
    table.attrs["trajectories"] = [[(0, 0), (0.7, 0), (0.95, 0)], [(1, 0), (1.4, 0)],
                                   [(0, 0), (0, 0.9)]]  # fmt: skip
    return table


def _trace() -> pd.DataFrame:
    x = np.array([0.0, 0.5, 1.0, 1.3, 1.5, 1.65, 1.82])
    return pd.DataFrame({"t": np.arange(7), "x": x, "y": 0.0, "target_x": 2.0, "target_y": 0.0})


CONTEXT = {
    ("ddpg_mapless", "arrive_threshold"): {"table": _ddpg_table()},
    ("dqn_object_search", "goal_radius"): {"trace": _trace()},
}
CASES = [(p, k) for p in PAPERS for k in exercises.exercises(p)]


def test_every_notebook_has_three_exercises_with_a_solution():
    for paper in PAPERS:
        keys = list(exercises.exercises(paper))
        assert len(keys) >= 3, paper
        for key in keys:
            exercises.solution(paper, key, CONTEXT.get((paper, key), {}))  # one exists


@pytest.mark.parametrize(("paper", "key"), CASES)
def test_the_instructors_answer_passes_and_an_empty_one_gets_the_hint(paper, key, tmp_path):
    context = CONTEXT.get((paper, key), {})
    done = exercises.check(paper, key, None, solutions=True, out_dir=tmp_path, **context)
    assert done.status == DONE, done.message
    empty = exercises.judge(paper, key, None, context)
    assert empty.status == NOT_YET and "Hint:" in empty.message
    recorded = json.loads((tmp_path / EXERCISES_FILE).read_text())
    assert recorded[key]["status"] == DONE


def _todo(*args):
    """TODO"""
    return None


def _raises(*args):
    raise ZeroDivisionError("oops")


WRONG = {
    ("ddpg_mapless", "progress_reward"): -15.0,  # the sign of the progress flipped
    ("ddpg_mapless", "arrive_threshold"): 1,  # only the target reached at 0.5 m
    ("ddpg_mapless", "lidar_noise"): lambda obs, sigma, rng: obs + rng.normal(0, sigma, obs.shape),
    ("dqn_object_search", "double_dqn_target"): (
        lambda r, d, q_on, q_tg, g: r + g * (1 - d) * q_tg.max(axis=1)  # DQN's target
    ),
    ("dqn_object_search", "discounted_detection"): (500 * 0.99**20, 500 * 0.9**20),
    ("dqn_object_search", "goal_radius"): 6,  # the step it reached 0.2 m
    ("td3_skid_steer", "eq11_reward"): 0.5 + np.cos(0.5) + 0.8 - 0.4 + 100,
    ("td3_skid_steer", "break_even_gamma"): 0.99999,
    ("td3_skid_steer", "wheel_speeds"): (0.5 / 0.17775 + 1, 0.5 / 0.17775 - 1),
    ("a3c_rough_terrain", "eq4_reward"): 0.05 * 0.06,  # forgot the division by dt
    ("a3c_rough_terrain", "n_step_returns"): [0.01, 0.02, 0.0, -0.5],  # undiscounted rewards
    ("a3c_rough_terrain", "steepest_plane"): 25.0,
}


@pytest.mark.parametrize(("paper", "key"), CASES)
def test_a_wrong_a_todo_and_a_failing_answer_are_not_yet(paper, key):
    context = CONTEXT.get((paper, key), {})
    wrong = exercises.judge(paper, key, WRONG[(paper, key)], context)
    assert wrong.status == NOT_YET and "Hint:" in wrong.message, wrong.message
    assert exercises.judge(paper, key, _todo, context).status == NOT_YET
    failing = exercises.judge(paper, key, _raises, context)
    assert failing.status == NOT_YET
    if callable(exercises.solution(paper, key, context)):
        assert "ZeroDivisionError: oops" in failing.message


def test_the_context_dependent_answers_are_the_ones_hand_counted():
    # the 0.7 m radius counts the reached target and the collision that passed 0.6 m away
    ddpg = CONTEXT[("ddpg_mapless", "arrive_threshold")]
    assert exercises.judge("ddpg_mapless", "arrive_threshold", 2, ddpg).status == DONE
    # the trace comes within 0.4 m of the can (x = 2) at x = 1.65, step 5
    dqn = CONTEXT[("dqn_object_search", "goal_radius")]
    assert exercises.judge("dqn_object_search", "goal_radius", 5, dqn).status == DONE
    # the hand-worked numbers
    assert exercises.judge("a3c_rough_terrain", "eq4_reward", 0.015, {}).status == DONE
    assert exercises.judge("td3_skid_steer", "break_even_gamma", 0.97, {}).status == DONE
    assert exercises.judge("ddpg_mapless", "progress_reward", 15.0, {}).status == DONE


def test_a_check_shows_as_one_escaped_line_in_a_notebook(tmp_path):
    outcome = exercises.check("a3c_rough_terrain", "eq4_reward", 0.015, out_dir=tmp_path)
    assert str(outcome).startswith("Exercise 1 (eq. 4 by hand): done: 0.015 is right")
    wrong = exercises.judge("dqn_object_search", "double_dqn_target", lambda *a: 1 / 0, {})
    shown = wrong._repr_html_()
    assert shown.count("<p>") == 1 and "not yet" in shown
    assert "q_target_next[a&#x27;]" in shown  # the hint's quote escaped, not read as markup
