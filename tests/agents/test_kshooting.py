"""K-shooting MPC: it applies the first action of the best-scored sequence, replays its draws
after a reset, and saves with its scorer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roughnav.agents.kshooting import KShootingMPC, random_sequences
from roughnav.agents.policy import Policy


class SumScorer:
    """Scores a sequence by the sum of its actions (hand-checkable); saves its sign."""

    def __init__(self, sign: float = 1.0) -> None:
        self.sign = sign
        self.calls = 0

    def __call__(self, obs, sequences):
        self.calls += 1
        return self.sign * sequences.sum(axis=1)

    def save(self, path: Path) -> None:
        Path(path).write_text(repr(self.sign))

    @classmethod
    def load(cls, path: Path):
        return cls(float(Path(path).read_text()))


def test_it_applies_the_first_action_of_the_best_sequence_scored_in_one_call():
    scorer = SumScorer()
    mpc = KShootingMPC(scorer, k=50, horizon=4, seed=1)
    action = mpc.act(None)
    best = int(np.argmax(mpc.last_sequences.sum(axis=1)))
    assert action.tolist() == [mpc.last_sequences[best, 0]]
    assert scorer.calls == 1 and mpc.last_scores.shape == (50,) and mpc.last_plan_s > 0


def test_reset_replays_the_same_draws():
    mpc = KShootingMPC(SumScorer(), k=8, horizon=3, seed=5)
    first = [mpc.act(None)[0] for _ in range(3)]
    mpc.reset()
    assert [mpc.act(None)[0] for _ in range(3)] == first


def test_a_scorer_of_the_wrong_shape_is_refused():
    mpc = KShootingMPC(lambda obs, s: s.sum(), k=4, horizon=2)
    with pytest.raises(ValueError, match="shape"):
        mpc.act(None)


def test_save_load_round_trip_and_the_policy_protocol(tmp_path):
    mpc = KShootingMPC(SumScorer(-1.0), k=16, horizon=3, seed=2)
    assert isinstance(mpc, Policy)
    mpc.save(tmp_path / "scorer.txt")
    again = KShootingMPC.load(tmp_path / "scorer.txt")
    assert (again.k, again.horizon, again.seed, again.score.sign) == (16, 3, 2, -1.0)
    assert again.act(None).tolist() == mpc.act(None).tolist()


def test_random_sequences_hold_their_actions_as_asked():
    rng = np.random.default_rng(0)
    free = random_sequences(rng, 2000, 6, 0.0)
    assert free.min() >= -1 and free.max() <= 1 and free.dtype == np.float32
    assert (np.diff(free, axis=1) == 0).mean() == 0.0  # independent draws never repeat
    held = random_sequences(rng, 2000, 6, 0.75)
    assert (np.diff(held, axis=1) == 0).mean() == pytest.approx(0.75, abs=0.02)
    with pytest.raises(ValueError, match="keep"):
        random_sequences(rng, 1, 1, 1.0)
