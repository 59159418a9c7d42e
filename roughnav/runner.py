"""Execute the book's notebooks headlessly with papermill, atomically and skipping what is done.

Each (paper, profile) pair owns ``results/<paper_id>/<profile>/``. A run executes the notebook
into a hidden temporary sibling folder, writes ``run.json`` last, and only then renames the
folder into place, so an interrupted run never leaves a folder that looks complete. A folder is
*complete* when its ``run.json`` says so and its inputs fingerprint matches the current inputs;
``reproduce`` skips complete folders unless forced. A sweep point (:mod:`roughnav.sweep`) is a
job with a folder of its own; its temporary and failed folders are hidden siblings of it too.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roughnav import registry
from roughnav.config import PROFILES, PaperConfig, ParameterError
from roughnav.devices import resolve_device
from roughnav.paths import LOCK_FILE, RESULTS_DIR
from roughnav.records import (
    RUN_RECORD,
    build_record,
    inputs_fingerprint,
    now,
    read_record,
    remove_stale_temporaries,
    source_files,
    write_json_atomic,
)
from roughnav.results import METRICS_FILE

KERNEL_NAME = "python3"
REUSABLE = "agents"
"""Subfolder of a results folder carried into the next run of the same job, so that trained
agents whose training inputs are unchanged are loaded instead of trained again
(see :class:`roughnav.experiment.RunSpec`)."""
KEPT = "sweeps"
"""Subfolder a run of the same job keeps as it is: the profile's sweeps
(``roughnav.sweep``) are separate jobs and outlive any one run of the notebook."""


@dataclass(frozen=True)
class Job:
    """One notebook to execute at one profile, with its resolved and validated parameters."""

    paper: registry.Paper
    profile: str
    config: PaperConfig
    seeds: tuple[int, ...] | None
    overrides: Mapping[str, Any]
    results_dir: Path
    folder: Path | None = None
    """The results folder, if not ``results_dir/<paper_id>/<profile>`` (a sweep point's)."""
    sweep: Mapping[str, Any] | None = None
    """For a sweep point: the sweep's name, the point's name and its grid parameters."""

    @property
    def out_dir(self) -> Path:
        return self.folder or self.results_dir / self.paper.paper_id / self.profile

    @property
    def failed_dir(self) -> Path:
        """Where a failed run's partly executed notebook is kept: a hidden sibling."""
        return self.out_dir.parent / f".{self.out_dir.name}.failed"

    @property
    def device(self) -> str:
        """The torch device the run trains on: the config's ``device`` field resolved here,
        or what ``auto`` resolves to for a config without one."""
        return resolve_device(getattr(self.config, "device", "auto"))

    @property
    def notebook_parameters(self) -> dict[str, Any]:
        """What papermill injects into the notebook's ``parameters`` cell."""
        return {
            "profile": self.profile,
            "seeds": list(self.seeds) if self.seeds is not None else None,
            "overrides": dict(self.overrides),
        }

    def fingerprint(self) -> str:
        files = [
            self.paper.notebook,
            self.paper.pair,
            self.paper.facts_file,
            LOCK_FILE,
            *source_files(),
        ]
        return inputs_fingerprint(files, {"profile": self.profile, **self.config.to_dict()})


@dataclass
class Outcome:
    """What happened to one job, for the summary table."""

    job: Job
    status: str  # "done" | "skipped" | "failed"
    wall_seconds: float = 0.0
    headline: Mapping[str, Any] | None = None
    error: str = ""
    notebook: Path | None = None
    """For a failed run: the partly executed notebook, kept for inspection."""


def plan(
    paper_ids: Sequence[str] | None,
    profile: str,
    seeds: Sequence[int] | None = None,
    overrides: Mapping[str, Any] | None = None,
    results_dir: Path = RESULTS_DIR,
) -> list[Job]:
    """Resolve and validate every job before any work; raises ParameterError on bad input."""
    if profile not in PROFILES:
        raise ParameterError(
            "profile", f"unknown profile {profile!r}; allowed: {', '.join(PROFILES)}"
        )
    ids = list(paper_ids) if paper_ids else list(registry.REGISTRY)
    return [make_job(registry.get(i), profile, seeds, overrides, results_dir) for i in ids]


def make_job(
    paper: registry.Paper,
    profile: str,
    seeds: Sequence[int] | None,
    overrides: Mapping[str, Any] | None,
    results_dir: Path,
    folder: Path | None = None,
    sweep: Mapping[str, Any] | None = None,
) -> Job:
    """One validated job; raises ParameterError on a bad parameter or an unavailable device."""
    seed_tuple = tuple(seeds) if seeds is not None else None
    config = paper.config.for_profile(profile, seeds=seed_tuple, overrides=overrides)
    if "device" in config.field_names():
        resolve_device(config.device)
    overrides = dict(overrides or {})
    return Job(paper, profile, config, seed_tuple, overrides, results_dir, folder, sweep)


def folder_status(job: Job) -> str:
    """``complete``, ``stale`` (made from other inputs or unfinished) or ``missing``."""
    record = read_record(job.out_dir)
    if record is None:
        return "missing" if not job.out_dir.exists() else "stale"
    if record.get("status") != "complete" or record.get("inputs_sha256") != job.fingerprint():
        return "stale"
    return "complete"


def clean_leftovers(job: Job) -> list[Path]:
    """Remove temporary folders that interrupted runs of this job left behind."""
    patterns = (f".{job.out_dir.name}.tmp-*", f".{job.out_dir.name}.old-*")
    return remove_stale_temporaries(job.out_dir.parent, patterns)


def papermill_execute(job: Job, out_dir: Path, progress: bool) -> None:
    import papermill  # heavy (1.5 s): planning and validating jobs must not wait for it

    parameters = {**job.notebook_parameters, "out_dir": str(out_dir)}
    papermill.execute_notebook(
        str(job.paper.notebook),
        str(out_dir / f"{job.paper.paper_id}.ipynb"),
        parameters=parameters,
        kernel_name=KERNEL_NAME,
        progress_bar=progress,
        cwd=str(job.paper.notebook.parent),
    )


Executor = Callable[[Job, Path, bool], None]


def execute(
    job: Job,
    *,
    progress: bool = True,
    command: list[str] | None = None,
    executor: Executor = papermill_execute,
) -> Outcome:
    """Execute one job into a temporary folder and rename it into place on success."""
    clean_leftovers(job)
    job.out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = job.out_dir.parent / f".{job.out_dir.name}.tmp-{os.getpid()}"
    failed = job.failed_dir
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    reusable = job.out_dir / REUSABLE
    if reusable.is_dir():  # trained agents; the notebook reuses those whose spec still matches
        shutil.copytree(reusable, tmp / REUSABLE)
    fingerprint = job.fingerprint()
    started, t0 = now(), time.perf_counter()
    try:
        executor(job, tmp, progress)
    except Exception as exc:  # the notebook failed: keep it for inspection, out of the way
        shutil.rmtree(failed, ignore_errors=True)
        os.replace(tmp, failed)
        notebook = failed / f"{job.paper.paper_id}.ipynb"
        return Outcome(
            job,
            "failed",
            time.perf_counter() - t0,
            error=failure_message(exc),
            notebook=notebook if notebook.exists() else failed,
        )
    except BaseException:  # interrupted: leave nothing that looks like a result
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    wall = time.perf_counter() - t0
    headline = read_headline(tmp)
    record = build_record(
        paper_id=job.paper.paper_id,
        profile=job.profile,
        parameters=job.config.to_dict(),
        inputs_sha256=fingerprint,
        started=started,
        finished=now(),
        wall_seconds=wall,
        status="complete",
        headline=headline,
        command=command or sys.argv,
        device=job.device,
        sweep=job.sweep,
    )
    write_json_atomic(tmp / RUN_RECORD, record)
    _swap_into_place(tmp, job.out_dir)
    shutil.rmtree(failed, ignore_errors=True)
    return Outcome(job, "done", wall, headline)


def failure_message(exc: Exception) -> str:
    """One line on why a notebook failed; for a failed cell, ``cell N: Ename: evalue``."""
    from papermill.exceptions import PapermillExecutionError  # heavy, as above

    if isinstance(exc, PapermillExecutionError):
        return f"cell {exc.exec_count}: {exc.ename}: {exc.evalue}"
    return f"{type(exc).__name__}: {exc}"


def _swap_into_place(tmp: Path, final: Path) -> None:
    """Replace ``final`` by ``tmp``, moving ``final``'s :data:`KEPT` subfolder across."""
    old = final.parent / f".{final.name}.old-{os.getpid()}"
    kept = final / KEPT
    if kept.is_dir() and not (tmp / KEPT).exists():
        os.replace(kept, tmp / KEPT)
    if final.exists():
        os.replace(final, old)
    os.replace(tmp, final)
    shutil.rmtree(old, ignore_errors=True)


def read_headline(folder: Path) -> dict[str, Any] | None:
    """The headline metric a notebook wrote into ``metrics.json``, if any."""
    try:
        return json.loads((folder / METRICS_FILE).read_text()).get("headline")
    except (OSError, ValueError):
        return None


def reproduce(
    jobs: Sequence[Job],
    *,
    force: bool = False,
    progress: bool = True,
    command: list[str] | None = None,
    executor: Executor = papermill_execute,
    echo: Callable[[str], None] = print,
) -> list[Outcome]:
    """Run every job that is not complete (or all with ``force``); the others still run on
    failure."""
    outcomes = []
    for i, job in enumerate(jobs, 1):
        label = f"[{i}/{len(jobs)}] {job.paper.paper_id} ({job.profile})"
        for leftover in clean_leftovers(job):
            echo(f"{label}: removed {leftover.name}, left by an interrupted run")
        if not force and folder_status(job) == "complete":
            record = read_record(job.out_dir) or {}
            echo(f"{label}: up to date in {job.out_dir}, skipped")
            outcomes.append(
                Outcome(job, "skipped", record.get("wall_seconds", 0.0), record.get("headline"))
            )
            continue
        echo(f"{label}: executing {job.paper.notebook.name} -> {job.out_dir}")
        outcome = execute(job, progress=progress, command=command, executor=executor)
        if outcome.status == "failed":
            echo(f"{label}: FAILED after {outcome.wall_seconds:.1f} s: {outcome.error}")
            echo(f"    the partly executed notebook: {outcome.notebook}")
        outcomes.append(outcome)
    return outcomes


def format_headline(headline: Mapping[str, Any] | None) -> str:
    """``name = value [low, high]`` for a summary table, or ``-``."""
    if not headline:
        return "-"
    value = headline.get("value")
    shown = f"{value:.3g}" if isinstance(value, int | float) else str(value)
    text = f"{headline.get('name', '')} = {shown}"
    if headline.get("ci"):
        lo, hi = headline["ci"]
        text += f" [{lo:.3g}, {hi:.3g}]"
    return text


def summary_rows(outcomes: Sequence[Outcome]) -> list[dict[str, Any]]:
    """Rows of the end-of-run table: paper, profile, status, wall time, headline metric."""
    return [
        {
            "paper": o.job.paper.paper_id,
            "profile": o.job.profile,
            "status": o.status,
            "wall time": f"{o.wall_seconds:.1f} s",
            "headline": format_headline(o.headline),
        }
        for o in outcomes
    ]
