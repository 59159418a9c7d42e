"""What a notebook writes into its results folder: tables, metrics, the headline number; and
which points of a sweep it reads ran on its own setup."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from roughnav.paths import MANIFEST
from roughnav.records import read_record, write_json_atomic

METRICS_FILE = "metrics.json"


def out_path(out_dir: str | Path, name: str) -> Path:
    """``out_dir/name``, creating the folder."""
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    return folder / name


def save_table(table: pd.DataFrame, out_dir: str | Path, name: str, floatfmt: str = ".3g") -> Path:
    """Write ``table`` as ``<name>.csv`` and ``<name>.md``; returns the CSV path."""
    csv = out_path(out_dir, f"{name}.csv")
    table.to_csv(csv, index=False)
    out_path(out_dir, f"{name}.md").write_text(
        table.to_markdown(index=False, floatfmt=floatfmt) + "\n"
    )
    return csv


def write_metrics(
    out_dir: str | Path,
    metrics: Mapping[str, Any],
    headline: str,
    ci: tuple[float, float] | None = None,
    sweep_metrics: Mapping[str, float] | Sequence[Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Write ``metrics.json``; ``headline`` names the metric the runner's summary shows.

    ``sweep_metrics`` is what :func:`roughnav.sweep_merge.merge` reads from a sweep point, where the
    numbers in ``metrics`` are not the ones to compare across points: either ``{name: number}``
    or rows ``{"metric": name, "value": number, **extra columns}`` (a ``seed`` column, for
    instance, when one run trains several seeds). Without it the merge takes ``metrics``.
    """
    if headline not in metrics:
        raise KeyError(f"headline metric {headline!r} is not among {sorted(metrics)}")
    data: dict[str, Any] = {
        "headline": {
            "name": headline,
            "value": metrics[headline],
            "ci": list(ci) if ci is not None else None,
        },
        "metrics": dict(metrics),
    }
    if sweep_metrics is not None:
        data["sweep_metrics"] = (
            dict(sweep_metrics)
            if isinstance(sweep_metrics, Mapping)
            else [dict(row) for row in sweep_metrics]
        )
    write_json_atomic(out_path(out_dir, METRICS_FILE), data)
    return data


def defaults_of(config: Any) -> dict[str, Any]:
    """The defaults of ``config``'s dataclass fields: what a sweep point recorded before a
    field existed ran with (:func:`roughnav.results.points_apart`)."""
    return {
        f.name: f.default
        for f in dataclasses.fields(config)
        if f.default is not dataclasses.MISSING
    }


def points_apart(
    folder: Path,
    reference: Mapping[str, Any],
    varied: Iterable[str] = (),
    ignore: Iterable[str] = (),
    defaults: Mapping[str, Any] | None = None,
) -> dict[str, dict[str, tuple[Any, Any]]]:
    """The finished points of the sweep in ``folder`` (its manifest's points with a run record)
    that ran on other settings than ``reference`` (a config's ``to_dict()``), the swept
    ``varied`` fields and the ``ignore``d ones aside: ``{point name: {field: (the point's
    value, reference's)}}``. A field the point's record lacks (a point run before the field
    existed) reads as its value in ``defaults`` (the config class's defaults: a new field's
    default is the behaviour the code had without it), or as None where ``defaults`` has
    none. Empty before the sweep has a manifest, and when every finished point ran on
    ``reference``'s setup."""
    if not (folder / MANIFEST).is_file():
        return {}
    ours = json.loads(json.dumps(dict(reference), default=list))
    before = json.loads(json.dumps(dict(defaults or {}), default=list))
    skip = set(varied) | set(ignore)
    apart: dict[str, dict[str, tuple[Any, Any]]] = {}
    for point in json.loads((folder / MANIFEST).read_text()).get("points", ()):
        record = read_record(folder / point["name"])
        if record is None:
            continue
        ran = {**before, **record.get("parameters", {})}
        diff = {n: (ran.get(n), v) for n, v in ours.items() if n not in skip and ran.get(n) != v}
        if diff:
            apart[point["name"]] = diff
    return apart
