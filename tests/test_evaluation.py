"""IQM with stratified-bootstrap CIs: deterministic per seed, and the global RNG left alone."""

import numpy as np
import pytest

from roughnav.evaluation import (
    Estimate,
    difference_estimate,
    interval_estimate,
    two_level_bootstrap,
    two_level_difference,
)


def test_same_scores_and_seed_give_the_same_interval_every_time():
    scores = [85.6, 85.8, 35.2, 78.8, 69.4]
    first = interval_estimate(scores)
    np.random.seed(123)  # noqa: NPY002  (whatever the global generator has done meanwhile)
    np.random.random(7)  # noqa: NPY002
    again = interval_estimate(scores)
    assert (first.low, first.high) == (again.low, again.high)
    assert first.low <= first.value <= first.high
    other = interval_estimate(scores, seed=1)
    assert (other.low, other.high) != (first.low, first.high)


def test_the_global_generator_is_left_where_it_was():
    np.random.seed(5)  # noqa: NPY002
    expected = np.random.random(3)  # noqa: NPY002
    np.random.seed(5)  # noqa: NPY002
    interval_estimate([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(np.random.random(3), expected)  # noqa: NPY002


def test_one_run_collapses_the_interval_and_iqm_of_known_scores():
    est = interval_estimate([3.0])
    assert (est.value, est.low, est.high, est.n_runs) == (3.0, 3.0, 3.0, 1)
    # IQM of 1..8: the mean of the middle half, 3..6
    assert interval_estimate(np.arange(1.0, 9.0)).value == pytest.approx(4.5)
    assert difference_estimate([4.0, 6.0], [1.0, 3.0]).value == pytest.approx(3.0)


def test_aggregate_seeds_per_group_with_missing_values():
    import pandas as pd

    from roughnav.evaluation import aggregate_seeds

    per_seed = pd.DataFrame(
        {
            "variant": ["a", "a", "b", "b"],
            "seed": [0, 1, 0, 1],
            "success": [0.5, 0.7, 1.0, 1.0],
            "time_s": [3.0, 5.0, float("nan"), float("nan")],
            "targets": [100, 100, 100, 100],
        }
    )
    table = aggregate_seeds(per_seed, ("success", "time_s"), by=("variant",),
                            count=("targets_per_seed", "targets"))  # fmt: skip
    a, b = table.to_dict("records")
    assert a["variant"] == "a" and a["success"] == pytest.approx(0.6) and a["seeds"] == 2
    assert a["time_s"] == pytest.approx(4.0) and a["targets_per_seed"] == 100
    assert b["success"] == 1.0 and b["success_ci"] == "[1, 1]"
    assert np.isnan(b["time_s"]) and b["time_s_ci"] == "n/a"


# -- the two-level (seed, then episode) bootstrap ------------------------------------------


def _seeds_only(means: np.ndarray, reps: int = 2000, seed: int = 0) -> tuple[float, float]:
    """The percentile bootstrap over seeds alone, drawing the seeds as the two-level one does."""
    rng = np.random.default_rng(seed)
    draws = means[rng.integers(0, len(means), size=(reps, len(means)))].mean(axis=1)
    low, high = np.percentile(draws, [2.5, 97.5])
    return float(low), float(high)


def _episodes(seed_means, n=100, spread=0.3, seed=4):
    rng = np.random.default_rng(seed)
    return [m + spread * rng.standard_normal(n) for m in seed_means]


def test_two_level_bootstrap_covers_the_mean_and_says_how_it_was_made():
    per_seed = _episodes([0.9, 1.0, 1.1])
    est = two_level_bootstrap(per_seed)
    assert est.value == pytest.approx(np.mean([s.mean() for s in per_seed]))
    assert est.low < est.value < est.high
    assert est.n_runs == 3 and est.n == "3 seeds × 100 episodes"
    assert est.method == (
        "two-level bootstrap: seeds, then episodes within seed (2000 resamples, percentile 95 % CI)"
    )
    ragged = two_level_bootstrap([np.ones(80), np.zeros(100)])
    assert ragged.n == "2 seeds × 80–100 episodes" and ragged.value == 0.5


def test_two_level_bootstrap_is_deterministic_for_a_seed_and_leaves_numpy_alone():
    per_seed = _episodes([0.2, 0.5, 0.4, 0.7])
    np.random.seed(5)  # noqa: NPY002
    expected = np.random.random(3)  # noqa: NPY002
    np.random.seed(5)  # noqa: NPY002
    first = two_level_bootstrap(per_seed, seed=3)
    np.testing.assert_array_equal(np.random.random(3), expected)  # noqa: NPY002
    assert first == two_level_bootstrap(per_seed, seed=3)
    assert (first.low, first.high) != (two_level_bootstrap(per_seed, seed=4).low,
                                       two_level_bootstrap(per_seed, seed=4).high)  # fmt: skip


def test_two_level_ci_is_wider_than_the_seeds_only_ci_when_episodes_vary_within_seed():
    per_seed = _episodes([0.50, 0.52, 0.48, 0.51, 0.49], n=20, spread=0.5)
    two = two_level_bootstrap(per_seed)
    low, high = _seeds_only(np.array([s.mean() for s in per_seed]))
    assert two.high - two.low > 1.5 * (high - low)


def test_two_level_ci_collapses_to_the_seeds_only_ci_when_every_episode_of_a_seed_is_equal():
    means = np.array([0.25, 0.5, 0.75, 1.0, 0.5])
    per_seed = [np.full(n, m) for m, n in zip(means, (30, 40, 50, 30, 40), strict=True)]
    est = two_level_bootstrap(per_seed, seed=7)
    assert (est.low, est.high) == pytest.approx(_seeds_only(means, seed=7), abs=1e-12)


def test_two_level_known_answers():
    # one seed of episodes 0 and 1: the resampled mean is 0, 0.5 or 1 (1/4, 1/2, 1/4)
    one = two_level_bootstrap([np.array([0.0, 1.0])])
    assert (one.value, one.low, one.high) == (0.5, 0.0, 1.0)
    assert one.method.startswith("one seed: bootstrap over its episodes only")
    # many seeds and episodes: the bootstrap variance of the mean of k seed means is
    # (var of the seed means + mean of var_j / n_j) / k (variances with divisor n)
    per_seed = _episodes(np.linspace(-1.0, 1.0, 30), n=50, spread=2.0, seed=9)
    means = np.array([s.mean() for s in per_seed])
    sd = np.sqrt((means.var() + np.mean([s.var() / len(s) for s in per_seed])) / len(per_seed))
    est = two_level_bootstrap(per_seed, reps=20000)
    assert est.high - est.low == pytest.approx(2 * 1.96 * sd, rel=0.05)
    # the IQM of the per-seed means of 1..8 is the mean of 3..6
    iqm = two_level_bootstrap([np.full(5, float(k)) for k in range(1, 9)], statistic="iqm")
    assert iqm.value == pytest.approx(4.5) and iqm.method.startswith("IQM of per-seed means")


def test_two_level_difference_of_two_groups_of_seeds():
    a, b = [np.full(10, 3.0), np.full(10, 3.0)], [np.full(10, 1.0), np.full(10, 1.0)]
    est = two_level_difference(a, b)
    assert (est.value, est.low, est.high) == (2.0, 2.0, 2.0)
    assert est.n == "2 seeds × 10 episodes vs 2 seeds × 10 episodes"
    assert "A and B resampled independently" in est.method
    assert two_level_difference(a, b, relative=True).value == pytest.approx(2.0)
    noisy = two_level_difference(_episodes([1.0, 1.1, 0.9]), _episodes([0.0, 0.1, -0.1], seed=5))
    assert noisy.low < noisy.value < noisy.high and noisy.low > 0.5
    with pytest.raises(ValueError, match="undefined"):
        two_level_difference(a, [np.zeros(3)], relative=True)


def test_two_level_refuses_what_it_cannot_resample():
    with pytest.raises(ValueError, match="per_seed: no seeds"):
        two_level_bootstrap([])
    with pytest.raises(ValueError, match=r"per_seed\[1\]: a seed without episodes"):
        two_level_bootstrap([[1.0], []])
    with pytest.raises(ValueError, match=r"per_seed\[0\]: NaN"):
        two_level_bootstrap([[1.0, float("nan")]])
    with pytest.raises(ValueError, match="statistic: unknown 'median'"):
        two_level_bootstrap([[1.0, 2.0]], statistic="median")


def test_estimates_say_their_method_and_n_and_old_constructions_still_work():
    assert str(Estimate(1.0, 0.5, 2.0, 3)) == "1 [0.5, 2]"
    assert Estimate(1.0, 0.5, 2.0, 3).method == ""
    est = interval_estimate([1.0, 2.0, 3.0, 4.0, 5.0])
    assert est.method.startswith("stratified bootstrap over seeds (rliable)") and est.n == "5 seeds"
    assert interval_estimate([3.0]).n == "1 seed"
    assert difference_estimate([4.0, 6.0], [1.0, 3.0]).n == "2 seeds vs 2 seeds"


def test_seed_groups_split_an_episode_table_by_seed():
    import pandas as pd

    from roughnav.evaluation import seed_groups

    episodes = pd.DataFrame({"seed": [1, 0, 1, 0, 2], "x": [1.0, 2.0, 3.0, float("nan"), None]})
    groups = seed_groups(episodes, "x")
    assert [g.tolist() for g in groups] == [[2.0], [1.0, 3.0]]
