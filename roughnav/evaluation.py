"""Aggregates across seeds with confidence intervals (IQM and means, stratified bootstrap):
:func:`aggregate` is the book's one aggregator; and the front of ``roughnav evaluate``.

This wraps rliable (Agarwal et al., NeurIPS 2021, "Deep RL at the Edge of the Statistical
Precipice"): scores are arranged as ``(n_runs, n_tasks)`` and resampled over runs within each
task, and the confidence interval is the percentile interval of the bootstrap distribution.

Where every seed has its episodes, :func:`two_level_bootstrap` (and
:func:`two_level_difference` for A - B) carries both sources of variance: it resamples the
seeds, then the episodes within each drawn seed. Every :class:`Estimate` says how it was made
(``method``) and on what (``n``), for the tables of :mod:`roughnav.verdicts`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
from rliable import library as rly
from rliable import metrics
from scipy.stats import trim_mean

from roughnav import paths
from roughnav.config import ParameterError
from roughnav.paths import AGENTS_DIR, MODEL_FILE

SEED = "seed"
STATS = ("iqm", "ci_low", "ci_high", "n_seeds")
"""The columns :func:`aggregate` adds: the IQM over seeds, its CI's ends, and the seeds."""

Metric = Literal["iqm", "mean", "median"]
Statistic = Literal["mean", "iqm"]

RLIABLE = "stratified bootstrap over seeds (rliable)"
"""The start of the ``method`` of every estimate made by :func:`interval_estimate`."""
TWO_LEVEL = "two-level bootstrap: seeds, then episodes within seed"
"""The start of the ``method`` of every estimate made by :func:`two_level_bootstrap`."""
_DRAW_CHUNK = 2_000_000
"""Episode draws held in memory at once by the two-level bootstrap (16 MB of float64)."""


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its confidence interval, how it was made (``method``, e.g.
    "two-level bootstrap: seeds, then episodes within seed (2000 resamples, percentile 95 %
    CI)") and on what (``n``, e.g. "3 seeds × 100 episodes"). ``n_runs`` counts the seeds."""

    value: float
    low: float
    high: float
    n_runs: int
    method: str = ""
    n: str = ""

    def __str__(self) -> str:
        return f"{self.value:.3g} [{self.low:.3g}, {self.high:.3g}]"


def interval_estimate(
    scores: np.ndarray | list[float],
    metric: Metric = "iqm",
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """Aggregate ``scores`` (one per run, or ``(n_runs, n_tasks)``) with a bootstrap CI.

    With a single run the interval collapses to the point: there is nothing to resample, and
    the table says so by showing n_runs = 1.
    """
    funcs = {
        "iqm": metrics.aggregate_iqm,
        "mean": metrics.aggregate_mean,
        "median": metrics.aggregate_median,
    }
    if metric not in funcs:
        raise ValueError(f"metric: unknown {metric!r}; allowed: {', '.join(funcs)}")
    arr = np.asarray(scores, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise ValueError(f"scores: expected shape (n_runs,) or (n_runs, n_tasks), got {arr.shape}")

    def func(x: np.ndarray) -> np.ndarray:
        return np.array([funcs[metric](x)])

    point = float(func(arr)[0])
    runs = arr.shape[0]
    n = _count(runs, "seed") + ("" if arr.shape[1] == 1 else f" × {_count(arr.shape[1], 'task')}")
    if runs == 1:
        return Estimate(
            point, point, point, 1, f"one seed: no interval, the {metric} is the point", n
        )
    # rliable's StratifiedBootstrap draws its resamples from numpy's *global* generator
    # (update_indices calls np.random.choice), whatever random_state it is given: seed that
    # generator for the call and put its state back, so the same scores and seed give the
    # same interval and nothing else's randomness is disturbed.
    saved = np.random.get_state()  # noqa: NPY002
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():  # arch deprecates random_state; rliable passes it
            warnings.simplefilter("ignore", FutureWarning)
            _, intervals = rly.get_interval_estimates(
                {"s": arr},
                func,
                reps=reps,
                confidence_interval_size=confidence,
                random_state=np.random.RandomState(seed),
            )
    finally:
        np.random.set_state(saved)  # noqa: NPY002
    low, high = intervals["s"][:, 0]
    method = f"{RLIABLE}: {_METRIC_NAMES[metric]} over seeds, {_resamples(reps, confidence)}"
    return Estimate(point, float(low), float(high), runs, method, n)


def difference_estimate(
    a: np.ndarray | list[float],
    b: np.ndarray | list[float],
    *,
    relative: bool = False,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """mean(a) - mean(b) (or that difference over mean(b) with ``relative``) with a bootstrap
    percentile CI, the runs of ``a`` and of ``b`` resampled independently (two groups of
    independent seeds). With a single run in either group the interval collapses to the point.
    """
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(x) == 0 or len(y) == 0:
        raise ValueError("difference_estimate: both groups need at least one run")

    def stat(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        d = u.mean(axis=-1) - v.mean(axis=-1)
        return d / v.mean(axis=-1) if relative else d

    point = float(stat(x, y))
    n = min(len(x), len(y))
    counts = f"{_count(len(x), 'seed')} vs {_count(len(y), 'seed')}"
    what = "(mean(a) - mean(b)) / mean(b)" if relative else "mean(a) - mean(b)"
    if n == 1:
        return Estimate(point, point, point, 1, f"one seed in a group: no interval, {what}", counts)
    rng = np.random.default_rng(seed)
    xs = x[rng.integers(0, len(x), (reps, len(x)))]
    ys = y[rng.integers(0, len(y), (reps, len(y)))]
    tail = 50.0 * (1.0 - confidence)
    low, high = np.percentile(stat(xs, ys), [tail, 100.0 - tail])
    method = (
        f"bootstrap over seeds, the two groups resampled independently: {what}, "
        f"{_resamples(reps, confidence)}"
    )
    return Estimate(point, float(low), float(high), n, method, counts)


def two_level_bootstrap(
    per_seed: Sequence[np.ndarray | Sequence[float]],
    statistic: Statistic = "mean",
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """The ``statistic`` ("mean" or "iqm") over seeds of the per-seed mean of episode values,
    with a CI that carries both sources of variance: each of ``reps`` resamples draws the
    seeds with replacement, then, within every drawn seed, its episodes with replacement; the
    CI is the percentile interval of the statistic over resamples. The point estimate is the
    statistic of the observed per-seed means.

    ``per_seed`` holds one array of episode values per seed (lengths may differ). With one
    seed only its episodes are resampled, and ``method`` says that the seed-to-seed variation
    is not in the interval. Deterministic for a ``seed``; numpy's global generator is unused.

    Raises:
        ValueError: no seeds, a seed without episodes, a value that is NaN or infinite (drop
            the episodes that have none first), or an unknown ``statistic``.
    """
    arrays = _episode_arrays(per_seed, "per_seed")
    point = float(_statistic(statistic)(np.array([a.mean() for a in arrays])))
    draws = _two_level_draws(arrays, statistic, reps, np.random.default_rng(seed))
    low, high = _percentile_interval(draws, confidence)
    method = _two_level_method(arrays, statistic, reps, confidence)
    return Estimate(point, low, high, len(arrays), method, _episodes_n(arrays))


def two_level_difference(
    a: Sequence[np.ndarray | Sequence[float]],
    b: Sequence[np.ndarray | Sequence[float]],
    statistic: Statistic = "mean",
    *,
    relative: bool = False,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Estimate:
    """A - B of two independent groups of seeds (e.g. two agents, or one agent's seeds in two
    worlds treated as independent), each group resampled as :func:`two_level_bootstrap` does;
    with ``relative``, (A - B) / |B|. A and B are the ``statistic`` over each group's seeds of
    the per-seed mean of episode values. ``n_runs`` is the smaller group's seed count.

    Raises:
        ValueError: as :func:`two_level_bootstrap`, for either group; with ``relative``, a B of 0.
    """
    xs, ys = _episode_arrays(a, "a"), _episode_arrays(b, "b")
    stat = _statistic(statistic)
    pa, pb = (float(stat(np.array([s.mean() for s in g]))) for g in (xs, ys))
    if relative and pb == 0.0:
        raise ValueError("b: its statistic is 0, so (A - B) / |B| is undefined")
    rng = np.random.default_rng(seed)
    da, db = _two_level_draws(xs, statistic, reps, rng), _two_level_draws(ys, statistic, reps, rng)
    with np.errstate(divide="ignore", invalid="ignore"):
        diff = (da - db) / np.abs(db) if relative else da - db
    point = (pa - pb) / abs(pb) if relative else pa - pb
    low, high = _percentile_interval(diff, confidence)
    what = "(A − B) / |B|" if relative else "A − B"
    method = (
        f"{TWO_LEVEL}, A and B resampled independently; {what} of the "
        f"{_STAT_NAMES[statistic]} ({_resamples(reps, confidence)})"
    )
    n = f"{_episodes_n(xs)} vs {_episodes_n(ys)}"
    return Estimate(point, low, high, min(len(xs), len(ys)), method, n)


def seed_groups(episodes: pd.DataFrame, column: str, by: str = SEED) -> list[np.ndarray]:
    """``episodes[column]`` split by ``by`` (one array per seed, in seed order, episodes
    without a value dropped): the input of :func:`two_level_bootstrap`. A seed left without
    episodes is left out."""
    groups = (part[column].dropna().to_numpy(dtype=float) for _, part in episodes.groupby(by))
    return [g for g in groups if g.size]


_STATISTICS = {
    "mean": lambda x, axis=None: np.mean(x, axis=axis),
    "iqm": lambda x, axis=None: trim_mean(x, 0.25, axis=axis),
}
_STAT_NAMES = {"mean": "mean of per-seed means", "iqm": "IQM of per-seed means"}
_METRIC_NAMES = {"iqm": "IQM", "mean": "mean", "median": "median"}


def _statistic(name: str) -> Callable[..., np.ndarray]:
    if name not in _STATISTICS:
        raise ValueError(f"statistic: unknown {name!r}; allowed: {', '.join(_STATISTICS)}")
    return _STATISTICS[name]


def _count(k: int, what: str) -> str:
    return f"{k} {what}{'' if k == 1 else 's'}"


def _resamples(reps: int, confidence: float) -> str:
    return f"{reps} resamples, percentile {100 * confidence:g} % CI"


def _episode_arrays(groups: Sequence[np.ndarray | Sequence[float]], name: str) -> list[np.ndarray]:
    """Each seed's episode values as a flat float array, checked."""
    arrays = [np.asarray(g, dtype=float).ravel() for g in groups]
    if not arrays:
        raise ValueError(f"{name}: no seeds")
    for i, values in enumerate(arrays):
        if values.size == 0:
            raise ValueError(f"{name}[{i}]: a seed without episodes")
        if not np.isfinite(values).all():
            raise ValueError(
                f"{name}[{i}]: NaN or infinite values; drop the episodes that have none first"
            )
    return arrays


def _two_level_draws(
    arrays: list[np.ndarray], statistic: str, reps: int, rng: np.random.Generator
) -> np.ndarray:
    """``reps`` draws of the statistic: seeds with replacement (all drawn first, so that with
    constant episodes this is the plain bootstrap over seeds), then episodes within each."""
    k = len(arrays)
    sizes = np.array([len(v) for v in arrays])
    flat = np.concatenate(arrays)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    drawn = rng.integers(0, k, size=(reps, k))
    width = int(sizes.max())
    ragged = bool((sizes != width).any())
    means = np.empty((reps, k))
    step = max(1, _DRAW_CHUNK // (k * width))
    for start in range(0, reps, step):
        seeds = drawn[start : start + step]
        n = sizes[seeds][..., None]
        shape = (*seeds.shape, width)
        if ragged:  # each drawn seed's own count: scale uniforms, mask the padding
            picks = np.minimum((rng.random(shape) * n).astype(np.int64), n - 1)
        else:  # one count for all: int32 draws are the fast path
            picks = rng.integers(0, width, size=shape, dtype=np.int32)
        values = flat[offsets[seeds][..., None] + picks]
        if ragged:
            values = np.where(np.arange(width) < n, values, 0.0)
        means[start : start + step] = values.sum(axis=-1) / n[..., 0]
    return _statistic(statistic)(means, axis=1)


def _percentile_interval(draws: np.ndarray, confidence: float) -> tuple[float, float]:
    tail = 50.0 * (1.0 - confidence)
    low, high = np.percentile(draws, [tail, 100.0 - tail])
    return float(low), float(high)


def _episodes_n(arrays: list[np.ndarray]) -> str:
    """E.g. "3 seeds × 100 episodes", or "2 seeds × 80–100 episodes" where they differ."""
    lo, hi = min(len(v) for v in arrays), max(len(v) for v in arrays)
    episodes = _count(hi, "episode") if lo == hi else f"{lo}–{hi} episodes"
    return f"{_count(len(arrays), 'seed')} × {episodes}"


def _two_level_method(arrays: list[np.ndarray], statistic: str, reps: int, conf: float) -> str:
    what = "" if statistic == "mean" else f"{_STAT_NAMES[statistic]}; "
    if len(arrays) == 1:
        return (
            f"{what}one seed: bootstrap over its episodes only, the seed-to-seed variation is "
            f"not in the interval ({_resamples(reps, conf)})"
        )
    return f"{what}{TWO_LEVEL} ({_resamples(reps, conf)})"


def aggregate(tidy: pd.DataFrame, confidence: float = 0.95) -> pd.DataFrame:
    """The book's one aggregator. ``tidy`` has one row per (seed, group..., metric) with its
    ``value``; per combination of every column but ``seed`` and ``value``: the IQM over seeds
    and its stratified-bootstrap confidence interval (:func:`interval_estimate`), as the
    columns of :data:`STATS`."""
    keys = [c for c in tidy.columns if c not in (SEED, "value")]
    rows = []
    for key, group in tidy.groupby(keys, sort=False, dropna=False):
        estimate = interval_estimate(group["value"].to_numpy(dtype=float), confidence=confidence)
        stats = (estimate.value, estimate.low, estimate.high, estimate.n_runs)
        key = key if isinstance(key, tuple) else (key,)
        rows.append({**dict(zip(keys, key, strict=True)), **dict(zip(STATS, stats, strict=True))})
    return pd.DataFrame(rows, columns=[*keys, *STATS])


def aggregate_seeds(
    per_seed: pd.DataFrame,
    metrics: tuple[str, ...],
    by: tuple[str, ...] = ("variant", "world"),
    count: tuple[str, str] | None = None,
) -> pd.DataFrame:
    """Per group of ``by``: the IQM over seeds of every metric with its 95 % stratified-
    bootstrap CI as ``"[low, high]"`` in ``<metric>_ci`` (NaN and ``"n/a"`` where no seed has
    a value, e.g. no time to goal without a goal reached), ``seeds``, and with ``count`` =
    (name, column) that column's first value under ``name`` (e.g. targets per seed). The
    numbers are :func:`aggregate`'s of the table in tidy form."""
    tidy = per_seed.melt(id_vars=[*by, SEED], value_vars=list(metrics), var_name="metric")
    stats = aggregate(tidy.dropna(subset=["value"]))
    found = {tuple(r[[*by, "metric"]]): r for _, r in stats.iterrows()}
    rows = []
    for key, group in per_seed.groupby(list(by), sort=False):
        key = key if isinstance(key, tuple) else (key,)
        row = dict(zip(by, key, strict=True))
        for metric in metrics:
            est = found.get((*key, metric))
            if est is None:
                row[metric], row[f"{metric}_ci"] = float("nan"), "n/a"
                continue
            row[metric] = est["iqm"]
            row[f"{metric}_ci"] = f"[{est['ci_low']:.3g}, {est['ci_high']:.3g}]"
        row["seeds"] = group[SEED].nunique()
        if count is not None:
            row[count[0]] = int(group[count[1]].iloc[0])
        rows.append(row)
    return pd.DataFrame(rows)


def verdict(reported: float, ours: Estimate, tolerance: float) -> str:
    """``reproduced``, ``partly`` or ``not reproduced``, computed from the numbers.

    Reproduced when the paper's number lies inside our confidence interval or within
    ``tolerance`` (relative) of our point estimate; partly when within twice that; otherwise
    not reproduced.
    """
    if ours.low <= reported <= ours.high:
        return "reproduced"
    scale = max(abs(reported), 1e-12)
    gap = abs(ours.value - reported) / scale
    if gap <= tolerance:
        return "reproduced"
    if gap <= 2 * tolerance:
        return "partly"
    return "not reproduced"


def paper_vs_ours(
    rows: list[tuple[str, float, Estimate]], tolerance: float, source: str
) -> pd.DataFrame:
    """The paper's numbers beside ours with CIs and a computed verdict, one row per metric."""

    return pd.DataFrame(
        [
            {
                "metric": name,
                "paper": reported,
                "ours": ours.value,
                "ci_low": ours.low,
                "ci_high": ours.high,
                "n_seeds": ours.n_runs,
                "verdict": verdict(reported, ours, tolerance),
                "paper source": source,
            }
            for name, reported, ours in rows
        ]
    )


def claims_table(rows: list[tuple[str, str, str, bool]], source: str) -> pd.DataFrame:
    """Qualitative claims checked against our measurements: (claim, paper, ours, holds).

    ``holds`` must be computed from our numbers; the verdict follows from it.
    """

    return pd.DataFrame(
        [
            {
                "metric": claim,
                "paper": paper,
                "ours": ours,
                "verdict": "reproduced" if holds else "not reproduced",
                "paper source": source,
            }
            for claim, paper, ours, holds in rows
        ]
    )


def saved_runs(
    paper_id: str,
    profile: str,
    agent: str,
    allowed_agents: Sequence[str],
    env: str,
    allowed_envs: Sequence[str],
    results_dir: Path | None = None,
    model_file: str = MODEL_FILE,
) -> list[Path]:
    """The front of every ``roughnav evaluate <paper_id>``: check ``agent`` and ``env``, then
    the run folders (``agents/<agent>/seed<k>``) of every saved seed of ``agent`` under
    ``results_dir`` (default: ``roughnav.paths.RESULTS_DIR`` as it is at the call), those
    that hold a ``model_file``.

    Raises:
        ParameterError: naming ``agent``, ``env`` or ``profile`` (no saved agents) with what
            is allowed.
    """
    if agent not in allowed_agents:
        raise ParameterError("agent", f"unknown {agent!r}; allowed: {', '.join(allowed_agents)}")
    if env not in allowed_envs:
        raise ParameterError("env", f"unknown {env!r}; allowed: {', '.join(allowed_envs)}")
    folder = (results_dir or paths.RESULTS_DIR) / paper_id / profile / AGENTS_DIR / agent
    runs = sorted(m.parent for m in folder.glob(f"seed*/{model_file}"))
    if not runs:
        raise ParameterError("profile", f"no saved agents in {folder}; run the notebook first")
    return runs
