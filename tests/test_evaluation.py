"""IQM with stratified-bootstrap CIs: deterministic per seed, and the global RNG left alone."""

import numpy as np
import pytest

from roughnav.evaluation import difference_estimate, interval_estimate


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
