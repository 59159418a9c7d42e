"""Aggregates across seeds with confidence intervals (IQM and means, stratified bootstrap):
:func:`aggregate` is the book's one aggregator; and the front of ``roughnav evaluate``.

This wraps rliable (Agarwal et al., NeurIPS 2021, "Deep RL at the Edge of the Statistical
Precipice"): scores are arranged as ``(n_runs, n_tasks)`` and resampled over runs within each
task, and the confidence interval is the percentile interval of the bootstrap distribution.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import pandas as pd
from rliable import library as rly
from rliable import metrics

from roughnav import paths
from roughnav.config import ParameterError
from roughnav.paths import AGENTS_DIR, MODEL_FILE

SEED = "seed"
STATS = ("iqm", "ci_low", "ci_high", "n_seeds")
"""The columns :func:`aggregate` adds: the IQM over seeds, its CI's ends, and the seeds."""

Metric = Literal["iqm", "mean", "median"]


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its confidence interval."""

    value: float
    low: float
    high: float
    n_runs: int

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
    if arr.shape[0] == 1:
        return Estimate(point, point, point, 1)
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
    return Estimate(point, float(low), float(high), arr.shape[0])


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
    if n == 1:
        return Estimate(point, point, point, 1)
    rng = np.random.default_rng(seed)
    xs = x[rng.integers(0, len(x), (reps, len(x)))]
    ys = y[rng.integers(0, len(y), (reps, len(y)))]
    tail = 50.0 * (1.0 - confidence)
    low, high = np.percentile(stat(xs, ys), [tail, 100.0 - tail])
    return Estimate(point, float(low), float(high), n)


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
) -> list[Path]:
    """The front of every ``roughnav evaluate <paper_id>``: check ``agent`` and ``env``, then
    the run folders (``agents/<agent>/seed<k>``) of every saved seed of ``agent`` under
    ``results_dir`` (default: ``roughnav.paths.RESULTS_DIR`` as it is at the call).

    Raises:
        ParameterError: naming ``agent``, ``env`` or ``profile`` (no saved agents) with what
            is allowed.
    """
    if agent not in allowed_agents:
        raise ParameterError("agent", f"unknown {agent!r}; allowed: {', '.join(allowed_agents)}")
    if env not in allowed_envs:
        raise ParameterError("env", f"unknown {env!r}; allowed: {', '.join(allowed_envs)}")
    folder = (results_dir or paths.RESULTS_DIR) / paper_id / profile / AGENTS_DIR / agent
    runs = sorted(m.parent for m in folder.glob(f"seed*/{MODEL_FILE}"))
    if not runs:
        raise ParameterError("profile", f"no saved agents in {folder}; run the notebook first")
    return runs
