"""A sweep's results: its folder, merging the points' metrics, aggregating and plotting them.

A notebook reads a merged sweep with :func:`load_merged`; ``roughnav sweep`` writes it with
:func:`write_merged` when its points have run (see :mod:`roughnav.sweep`). A merge's outputs
(the merged and aggregated tables, the figures) are written together: into a temporary folder,
then renamed into place, the previous merge's other outputs removed, so that the folder never
holds a table of one merge beside a figure of another.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from roughnav.config import ParameterError
from roughnav.evaluation import STATS, aggregate
from roughnav.paths import MANIFEST, RESULTS_DIR, sweep_folder
from roughnav.plotting import save_figure, use_style
from roughnav.records import read_record, remove_stale_temporaries
from roughnav.registry import Paper
from roughnav.results import METRICS_FILE, defaults_of, points_apart, save_table

# --- merging ----------------------------------------------------------------------------------


def point_metrics(data: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The ``{metric, value, ...}`` rows of one point's ``metrics.json``.

    ``sweep_metrics`` (see :func:`roughnav.results.write_metrics`) when the notebook wrote it:
    ``{name: number}`` or a list of rows with ``metric``, ``value`` and any extra columns;
    otherwise every number in ``metrics``.
    """
    chosen = data.get("sweep_metrics")
    if chosen is None:
        chosen = {
            k: v
            for k, v in data.get("metrics", {}).items()
            if isinstance(v, int | float) and not isinstance(v, bool)
        }
    if isinstance(chosen, Mapping):
        return [{"metric": k, "value": v} for k, v in chosen.items()]
    rows = [dict(row) for row in chosen]
    for row in rows:
        if not {"metric", "value"} <= set(row):
            raise ValueError(f"sweep_metrics rows need 'metric' and 'value', got {row}")
    return rows


def read_manifest(folder: Path) -> dict[str, Any]:
    """A sweep's ``sweep.json``; a :class:`ParameterError` listing the sweeps run if none."""
    try:
        return json.loads((folder / MANIFEST).read_text())
    except (OSError, ValueError):
        run = ", ".join(sorted(p.parent.name for p in folder.parent.glob(f"*/{MANIFEST}")))
        raise ParameterError(
            "name", f"no sweep {folder.name!r} has run in {folder.parent}; run: {run or 'none'}"
        ) from None


def merge(
    paper_id: str, profile: str, sweep_name: str, results_dir: Path = RESULTS_DIR
) -> pd.DataFrame:
    """One tidy row per (point, metric) of the sweep's complete points.

    Columns: the grid's parameters (``seed`` included when swept), any extra columns of the
    notebooks' ``sweep_metrics`` rows, ``metric`` and ``value``. Points that have not
    completed (failed, or not run yet) are left out.
    """
    folder = sweep_folder(paper_id, profile, sweep_name, results_dir)
    manifest = read_manifest(folder)
    parameters = manifest["parameters"]
    rows = []
    for point in manifest["points"]:
        point_dir = folder / point["name"]
        record = read_record(point_dir)
        if record is None or record.get("status") != "complete":
            continue
        try:
            data = json.loads((point_dir / METRICS_FILE).read_text())
        except OSError:
            continue  # a notebook that writes no metrics.json has nothing to merge
        for row in point_metrics(data):
            # a row may repeat its grid value (its seed, when seeds are swept), not contradict it
            clash = {k for k in set(row) & set(parameters) if row[k] != point["parameters"][k]}
            if clash:
                raise ValueError(
                    f"{point_dir}: sweep_metrics columns {sorted(clash)} contradict the point's "
                    f"grid values {point['parameters']}"
                )
            rows.append({**point["parameters"], **row})
    extras = list(
        dict.fromkeys(c for r in rows for c in r if c not in (*parameters, "metric", "value"))
    )
    return pd.DataFrame(rows, columns=[*parameters, *extras, "metric", "value"])


def plot_sweep(merged: pd.DataFrame, aggregated: pd.DataFrame, out_dir: Path) -> list[Path]:
    """The generic sweep figure: one panel per metric, its IQM over seeds with 95 % CI bars
    against the first parameter other than ``seed`` that takes several values (one line per
    combination of any others that do). Values that are not finite (a reaction time that
    never happened) are left out of the figure, not the tables. A sweep over seeds alone gets
    no figure; its tables say it all."""
    keys = [c for c in aggregated.columns if c not in ("metric", *STATS)]
    if not keys or aggregated.empty:
        return []
    varying = [k for k in keys if aggregated[k].nunique(dropna=False) > 1] or keys[:1]
    x, hue = varying[0], varying[1:]
    numeric = pd.api.types.is_numeric_dtype(aggregated[x])
    levels = list(dict.fromkeys(aggregated[x]))
    metrics = list(dict.fromkeys(aggregated["metric"]))
    ncols = min(3, len(metrics))
    nrows = math.ceil(len(metrics) / ncols)
    use_style()
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.2 * nrows), squeeze=False)
    for ax, metric in zip(axes.flat, metrics, strict=False):
        table = aggregated[aggregated["metric"] == metric]
        lines = table.groupby(hue, sort=False, dropna=False) if hue else [((), table)]
        for key, line in lines:
            line = line.sort_values(x) if numeric else line
            xs = np.asarray(line[x] if numeric else [levels.index(v) for v in line[x]], float)
            values = line[["iqm", "ci_low", "ci_high"]].to_numpy(dtype=float)
            shown = np.isfinite(values).all(axis=1)
            iqm, low, high = values[shown].T
            ax.errorbar(
                xs[shown],
                iqm,
                yerr=[iqm - low, high - iqm],
                marker="o",
                capsize=3,
                label=", ".join(f"{h}={v}" for h, v in zip(hue, key, strict=True)) or None,
            )
        if not numeric:
            ax.set_xticks(range(len(levels)), [str(v) for v in levels])
        ax.set_title(metric)
        ax.set_xlabel(x)
        ax.set_ylabel("IQM over seeds")
        if hue:
            ax.legend(fontsize=8)
    for ax in axes.flat[len(metrics) :]:
        ax.set_visible(False)
    n = int(aggregated["n_seeds"].max())
    fig.suptitle(f"Sweep over {x}: IQM over seeds (up to {n}) with 95 % bootstrap CIs")
    fig.tight_layout()
    path = save_figure(fig, out_dir, "sweep")
    plt.close(fig)
    return [path]


OUTPUT_SUFFIXES = (".csv", ".md", ".png", ".svg", ".pdf")
"""What a merge writes at the top of a sweep folder (beside ``sweep.json`` and the points)."""


def write_merged(
    paper: Paper, profile: str, sweep_name: str, results_dir: Path = RESULTS_DIR
) -> tuple[pd.DataFrame, list[Path]]:
    """Merge a sweep and write ``merged``, ``aggregated`` (CSV + Markdown) and its figures
    (the paper's ``sweep_plotter``, else :func:`plot_sweep`), all together; returns the
    merged table and the files written. A merge of no complete point writes the empty
    ``merged`` table and removes the previous merge's aggregated table and figures."""
    folder = sweep_folder(paper.paper_id, profile, sweep_name, results_dir)
    merged = merge(paper.paper_id, profile, sweep_name, results_dir)
    remove_stale_temporaries(folder, (".merge.tmp-*",))  # left by a killed merge
    tmp = folder / f".merge.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        written = [save_table(merged, tmp, "merged")]
        if not merged.empty:
            aggregated = aggregate(merged)
            written.append(save_table(aggregated, tmp, "aggregated"))
            written += [Path(p) for p in _plotter(paper)(merged, aggregated, tmp)]
        _move_outputs(tmp, folder)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return merged, [folder / p.relative_to(tmp) if p.is_relative_to(tmp) else p for p in written]


def _plotter(paper: Paper) -> Any:
    """The paper's ``sweep_plotter`` (``"module:function"``), else :func:`plot_sweep`."""
    if not paper.sweep_plotter:
        return plot_sweep
    module, name = paper.sweep_plotter.split(":")
    return getattr(importlib.import_module(module), name)


def _move_outputs(tmp: Path, folder: Path) -> None:
    """Rename every output in ``tmp`` into ``folder``, then remove the outputs of the previous
    merge that this one did not write (top-level files with an output suffix)."""
    new = {p.name for p in tmp.iterdir()}
    for name in sorted(new):
        target = folder / name
        if target.is_dir():
            shutil.rmtree(target)
        os.replace(tmp / name, target)
    for path in folder.iterdir():
        stale = path.is_file() and path.suffix in OUTPUT_SUFFIXES and not path.name.startswith(".")
        if stale and path.name not in new:
            path.unlink()


def settings_apart(
    paper_id: str,
    profile: str,
    sweep_name: str,
    config: Any,
    results_dir: Path = RESULTS_DIR,
) -> dict[str, tuple[Any, Any]]:
    """The settings the sweep's finished points ran with that differ from ``config``'s,
    leaving out those the sweep varies: ``{name: (the first differing point's value,
    config's value)}`` (:func:`roughnav.results.points_apart`, over every point). Empty when
    every point ran on ``config``'s other settings, or before the sweep has a manifest."""
    folder = sweep_folder(paper_id, profile, sweep_name, results_dir)
    if not (folder / MANIFEST).is_file():
        return {}
    varied = read_manifest(folder).get("parameters", ())
    apart: dict[str, tuple[Any, Any]] = {}
    for diff in points_apart(
        folder, config.to_dict(), varied, defaults=defaults_of(config)
    ).values():
        for name, values in diff.items():
            apart.setdefault(name, values)
    return apart


def load_merged(
    paper_id: str,
    profile: str,
    sweep_name: str,
    results_dir: Path = RESULTS_DIR,
    *,
    hint: bool = False,
    config: Any = None,
) -> pd.DataFrame | None:
    """A sweep's merged table (``merged.csv``) for a notebook to read, or None before any;
    with ``hint`` a missing one prints the command that runs the sweep. With ``config`` (the
    notebook's), a sweep whose points ran on other settings than the swept ones (see
    :func:`settings_apart`) prints which, so that a reader does not take its table for this
    setup's."""
    path = sweep_folder(paper_id, profile, sweep_name, results_dir) / "merged.csv"
    if path.exists():
        apart = (
            {}
            if config is None
            else settings_apart(paper_id, profile, sweep_name, config, results_dir)
        )
        if apart:
            ran = ", ".join(f"{k}={v!r} (here {ours!r})" for k, (v, ours) in apart.items())
            print(f"note: the {sweep_name} sweep's points ran with {ran}: its table shows that "
                  f"setup, not this notebook's; to run it on this one: roughnav sweep {paper_id} "
                  f"--name {sweep_name} --profile {profile}")  # fmt: skip
        return pd.read_csv(path)
    if hint:
        print(f"no merged {sweep_name} sweep at profile {profile!r} yet; run: "
              f"roughnav sweep {paper_id} --name {sweep_name} --profile {profile}")  # fmt: skip
    return None
