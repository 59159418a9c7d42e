"""The notebook's exercises (see :mod:`roughnav.exercises`): each checked against the package."""

from __future__ import annotations

from collections.abc import Mapping
from types import SimpleNamespace
from typing import Any

import numpy as np
import torch as th

from roughnav.agents.dqn import DoubleDQN, TdLoggingDQN
from roughnav.envs.object_search import SearchReward
from roughnav.exercises import Exercise


def package_target(
    double: bool,
    rewards: np.ndarray,
    dones: np.ndarray,
    q_online_next: np.ndarray,
    q_target_next: np.ndarray,
    gamma: float,
) -> np.ndarray:
    """The TD target the package's learner computes (DQN or Double DQN) for these Q-values,
    on the rewards as they are (reward scale 1)."""
    fake = SimpleNamespace(
        q_net=lambda _: th.as_tensor(q_online_next),
        q_net_target=lambda _: th.as_tensor(q_target_next),
        reward_scale=1.0,
    )
    cls = DoubleDQN if double else TdLoggingDQN
    fake.next_state_values = lambda obs: cls.next_state_values(fake, obs)
    r, d = th.as_tensor(rewards)[:, None], th.as_tensor(dones)[:, None]
    return TdLoggingDQN.td_targets(fake, r, d, None, gamma).numpy()[:, 0]


def _check_target(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    rng = np.random.default_rng(1)
    batch, actions = 64, 5
    r = rng.normal(size=batch)
    d = (rng.random(batch) < 0.2).astype(float)
    q_on, q_tg = rng.normal(size=(batch, actions)), rng.normal(size=(batch, actions))
    got = np.asarray(answer(r, d, q_on, q_tg, 0.99), dtype=float).reshape(-1)
    want = package_target(True, r, d, q_on, q_tg, 0.99)
    if got.shape == want.shape and np.allclose(got, want, atol=1e-6):
        return True, (
            "the online network picks a', the target network values it: the "
            "package's DoubleDQN gives the same 64 targets."
        )
    if got.shape == want.shape and np.allclose(got, package_target(False, r, d, q_on, q_tg, 0.99)):
        return False, "that is DQN's target (max over the target network), not Double DQN's."
    return False, f"your targets differ from the package's (first: {got[:2]} vs {want[:2]})."


def detection_worth(gamma: float, steps: int = 20) -> float:
    """What the +500 of the first detection, paid on the ``steps``-th step from now, is worth
    now (the first step's reward undiscounted)."""
    return SearchReward().detection * gamma ** (steps - 1)


def _check_discount(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    at_099, at_09 = (float(a) for a in answer)
    want = (detection_worth(0.99), detection_worth(0.9))
    if abs(at_099 - want[0]) < 0.05 and abs(at_09 - want[1]) < 0.05:
        return True, (
            f"{want[0]:.1f} at gamma 0.99 and {want[1]:.1f} at 0.9: with 0.9 a reward "
            "20 steps away is worth a seventh of itself, so the agent looks only a few "
            "steps ahead."
        )
    return False, f"({at_099:.1f}, {at_09:.1f}) is not it."


def first_within(trace: Any, radius: float) -> int:
    """The first step of a search trace whose pose lies within ``radius`` m of the can, or -1."""
    d = np.hypot(trace["x"] - trace["target_x"], trace["y"] - trace["target_y"]).to_numpy()
    hits = np.nonzero(d <= radius)[0]
    return int(trace["t"].iloc[hits[0]]) if len(hits) else -1


def _check_radius(answer: Any, context: Mapping[str, Any]) -> tuple[bool, str]:
    trace = context["trace"]
    want, now = first_within(trace, 0.4), int(trace["t"].iloc[-1])
    if int(answer) == want:
        return True, (
            f"step {want}, {now - want} steps before the episode ended at step "
            f"{now} with the 0.2 m radius."
        )
    return False, f"step {int(answer)} is not it."


EXERCISES = {
    "double_dqn_target": Exercise(
        "Exercise 1 (swap DQN for Double DQN)",
        "for each sample, a' = argmax over q_online_next; the target is "
        "r + gamma (1 - done) q_target_next[a'] (agents/dqn.py, DoubleDQN).",
        _check_target,
    ),
    "discounted_detection": Exercise(
        "Exercise 2 (the discount and the horizon)",
        "a reward paid on the k-th step from now is discounted by gamma^(k - 1); the detection "
        "reward is SearchReward().detection.",
        _check_discount,
    ),
    "goal_radius": Exercise(
        "Exercise 3 (move the goal threshold)",
        "compute the distance of every pose of the trace to the can (target_x, target_y) and "
        "take the first step t where it is at most 0.4 m.",
        _check_radius,
    ),
}
