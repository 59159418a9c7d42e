"""Papermill parameter sweeps: one notebook over a grid of parameters, resumable, then merged.

A sweep executes a paper's notebook once per point of a grid, the cartesian product of a few
parameters' values, at one profile. ``seed`` is special: it is the point's training seed
(``seeds=(s,)``); every other name is a config field, validated like a ``-p`` override. Every
point is validated before any runs. A sweep is defined on the command line
(``--grid gamma=0.9,0.99 --grid seed=0..4``) or by name in ``notebooks/<paper_id>.sweeps.yaml``::

    sweeps:
      gamma:                      # roughnav sweep <paper_id> --name gamma
        profile: quick
        grid: {gamma: [0.9, 0.95, 0.99], seed: 0..1}
        jobs: 2

Its results live in ``results/<paper_id>/<profile>/sweeps/<name>/``:

- ``sweep.json``: the sweep's grid and points, written before any point runs;
- ``<point>/`` (``gamma=0.9,seed=0``): a results folder as ``roughnav reproduce`` writes one,
  atomically and skipped when complete and up to date, so an interrupted sweep resumes; its
  ``run.json`` also names the sweep and the point's parameters;
- ``.<point>.failed/``: a failed point's partly executed notebook;
- ``merged.csv|md``: one row per (point, metric): the point's parameters, ``metric``, ``value``;
- ``aggregated.csv|md``: per parameter combination and metric, the IQM over seeds and its 95 %
  stratified-bootstrap CI;
- ``sweep.png|svg``: the paper's sweep figure (``Paper.sweep_plotter``) or the generic one.

A sweep name keeps one grid: running it again with another grid is refused unless forced
(:func:`check_name`). One sweep process at a time writes a sweep's folder (it holds the lock
beside it, and its profile folder's lock shared: :func:`sweep_lock`).

Points run side by side in a process pool (``local``) or as Ray tasks (``ray``, the optional
``cluster`` extra). Each point's environment caps its threads (``OMP_NUM_THREADS``,
``MKL_NUM_THREADS``, ``ROUGHNAV_TORCH_THREADS``) and its training processes
(``ROUGHNAV_PROCESSES``), so that the points do not oversubscribe the CPUs. A local pool's
workers die with the sweep (Linux's parent-death signal), and the kernels they run with them.
The local Ray instance of ``--backend ray`` listens on 127.0.0.1 only; a cluster given by
``--address`` is the user's.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.util
import itertools
import json
import multiprocessing as mp
import os
import re
import sys
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from tqdm.auto import tqdm

from roughnav import registry, runner
from roughnav.config import PROFILES, SEED_BOUNDS, ParameterError
from roughnav.paths import MANIFEST, NOTEBOOKS_DIR, RESULTS_DIR, SEED, sweep_folder
from roughnav.processes import die_with_parent
from roughnav.records import read_record, write_json_atomic

BACKENDS: tuple[str, ...] = ("local", "ray")
FILE_KEYS = ("profile", "grid", "jobs", "backend", "cpus_per_point", "gpus_per_point")
"""What one named sweep of a sweep file may set; the command line overrides each."""

_RANGE = re.compile(r"(-?\d+)\.\.(-?\d+)")
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SWEEP_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._+=,-]*")
_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]")


# --- grids and points -------------------------------------------------------------------------


def parse_values(name: str, text: str) -> list[Any]:
    """The values of ``text``: ``a,b,c`` (each read as YAML) or an inclusive range ``0..9``."""
    text = text.strip()
    span = _RANGE.fullmatch(text)
    if span:
        low, high = int(span[1]), int(span[2])
        if low > high:
            raise ParameterError("grid", f"{name}={text} is an empty range; write low..high")
        return list(range(low, high + 1))
    parts = [p.strip() for p in text.split(",")]
    if "" in parts:
        raise ParameterError("grid", f"{name}={text}: expected values a,b,c or a range 0..9")
    values = []
    for part in parts:
        try:
            values.append(yaml.safe_load(part))
        except yaml.YAMLError:
            raise ParameterError("grid", f"{name}: {part!r} is not a value") from None
    return values


def parse_grid(items: Sequence[str]) -> dict[str, tuple[Any, ...]]:
    """The grid of ``--grid NAME=VALUES`` items, checked (see :func:`check_grid`)."""
    grid: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError("grid", f"expected NAME=a,b,c or NAME=0..9, got {item!r}")
        if name in grid:
            raise ParameterError("grid", f"{name} is given twice; give each name once")
        grid[name] = parse_values(name, text)
    return check_grid(grid)


def check_grid(grid: Mapping[str, Any]) -> dict[str, tuple[Any, ...]]:
    """``grid`` with its values as tuples, or a :class:`ParameterError` naming what is wrong.

    A value that is a string is parsed as on the command line (``0..9``, ``a,b``), a list is
    taken as it is and anything else is a single value. Names are config fields or ``seed``
    (never ``seeds``: a point trains one seed); each needs at least one value and no value
    twice; seeds are integers in [0, 2^32).
    """
    if not isinstance(grid, Mapping):
        raise ParameterError(
            "grid", f"expected a mapping of names to values such as {{gamma: [0.9, 0.99]}}, "
            f"got {grid!r}"
        )  # fmt: skip
    if not grid:
        raise ParameterError("grid", "a sweep needs at least one NAME=VALUES")
    checked = {}
    for name, raw in grid.items():
        if not isinstance(name, str) or not _IDENTIFIER.fullmatch(name):
            raise ParameterError("grid", f"{name!r} is not a parameter name")
        if name == "seeds":
            raise ParameterError("grid", "sweep seeds with seed=0..4 (one seed a point)")
        if isinstance(raw, str):
            values = parse_values(name, raw)
        else:
            values = list(raw) if isinstance(raw, list | tuple) else [raw]
        if not values:
            raise ParameterError("grid", f"{name} has no values")
        if len({json.dumps(v, sort_keys=True, default=str) for v in values}) != len(values):
            raise ParameterError("grid", f"{name} lists a value twice: {values}")
        low, high = SEED_BOUNDS["at_least"], SEED_BOUNDS["below"]
        if name == SEED and any(type(v) is not int or not low <= v < high for v in values):
            raise ParameterError(SEED, f"seeds must be integers in [{low}, {high}), got {values}")
        checked[name] = tuple(values)
    return checked


def parameter_order(names: Sequence[str]) -> list[str]:
    """Grid names in the order of folder names and table columns: sorted, ``seed`` last."""
    return sorted(n for n in names if n != SEED) + ([SEED] if SEED in names else [])


def grid_points(grid: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """The cartesian product of the grid: one ``{name: value}`` per point, in a stable order."""
    names = parameter_order(list(grid))
    return [
        dict(zip(names, combo, strict=True))
        for combo in itertools.product(*(grid[n] for n in names))
    ]


def point_name(point: Mapping[str, Any]) -> str:
    """A readable, filesystem-safe folder name for a point: ``gamma=0.9,seed=0``."""

    def text(value: Any) -> str:
        shown = value if isinstance(value, str) else json.dumps(value, default=str)
        return _UNSAFE.sub("_", shown)

    return ",".join(f"{name}={text(point[name])}" for name in parameter_order(list(point)))


@dataclass(frozen=True)
class Sweep:
    """A named grid over one paper's notebook at one profile."""

    paper: registry.Paper
    name: str
    profile: str
    grid: Mapping[str, tuple[Any, ...]]
    results_dir: Path = RESULTS_DIR

    @property
    def folder(self) -> Path:
        return sweep_folder(self.paper.paper_id, self.profile, self.name, self.results_dir)

    def jobs(self) -> list[runner.Job]:
        """One validated job per point; a :class:`ParameterError` before anything is written."""
        jobs, seen = [], {}
        for raw in grid_points(self.grid):
            seeds = (raw[SEED],) if SEED in raw else None
            overrides = {k: v for k, v in raw.items() if k != SEED}
            job = runner.make_job(self.paper, self.profile, seeds, overrides, self.results_dir)
            point = {
                k: v if k == SEED else _as_read(v, getattr(job.config, k)) for k, v in raw.items()
            }
            name = point_name(point)
            if name in seen:
                raise ParameterError(
                    "grid", f"{seen[name]} and {point} both make the folder name {name!r}"
                )
            seen[name] = point
            info = {"name": self.name, "point": name, "parameters": point}
            overrides = {k: v for k, v in point.items() if k != SEED}
            jobs.append(
                dataclasses.replace(job, overrides=overrides, folder=self.folder / name, sweep=info)
            )
        return jobs


def _as_read(raw: Any, value: Any) -> Any:
    """A grid value as the config reads it where YAML left a number a string (``1e-3``), so
    the manifest, the folder name and the merged table hold the number; else as given."""
    if isinstance(raw, str) and isinstance(value, int | float) and not isinstance(value, bool):
        return value
    return raw


# --- sweep files and options ------------------------------------------------------------------


def sweep_file(paper_id: str) -> Path:
    """Where a paper's named sweeps are committed: beside its notebook."""
    return NOTEBOOKS_DIR / f"{paper_id}.sweeps.yaml"


def file_sweeps(path: Path) -> dict[str, dict[str, Any]]:
    """The named sweeps in a sweep file, their keys checked; ``{}`` where there is no file."""
    if not path.exists():
        return {}
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise ParameterError("file", f"{path} is not valid YAML{where}: {problem}") from None
    sweeps = data.get("sweeps") if isinstance(data, dict) else None
    if not isinstance(sweeps, dict):
        raise ParameterError("file", f"{path}: expected 'sweeps: {{NAME: {{grid: ...}}}}'")
    for name, entry in sweeps.items():
        if not isinstance(entry, dict) or not isinstance(entry.get("grid"), dict):
            got = entry.get("grid") if isinstance(entry, dict) else entry
            raise ParameterError(
                "file", f"{path}: sweep {name!r} needs a 'grid' mapping NAME: VALUES, got {got!r}"
            )
        unknown = sorted(set(entry) - set(FILE_KEYS))
        if unknown:
            allowed = ", ".join(FILE_KEYS)
            raise ParameterError("file", f"{path}: sweep {name!r}: {unknown}; allowed: {allowed}")
    return {str(name): entry for name, entry in sweeps.items()}


@dataclass(frozen=True)
class Options:
    """How a sweep's points are run."""

    backend: str = "local"
    jobs: int | None = None
    """Points at once; default: the CPUs here (local) or the cluster's CPUs over
    ``cpus_per_point`` (ray)."""
    cpus_per_point: int | None = None
    """CPUs each point may use (its training processes); default: the CPUs here over
    ``jobs`` (local), 1 (ray)."""
    gpus_per_point: float = 0.0
    """GPUs Ray reserves for each point (fractions share one); ray only."""
    address: str | None = None
    """A running Ray cluster's ``HEAD:6379``; without it the ray backend starts a local one."""

    def check(self) -> None:
        """A :class:`ParameterError` naming the first bad option, before any work."""
        if self.backend not in BACKENDS:
            raise ParameterError(
                "backend", f"unknown backend {self.backend!r}; allowed: {', '.join(BACKENDS)}"
            )
        for name in ("jobs", "cpus_per_point"):
            value = getattr(self, name)
            if value is not None and (type(value) is not int or value < 1):
                raise ParameterError(name, f"must be a positive integer, got {value!r}")
        gpus = self.gpus_per_point
        if isinstance(gpus, bool) or not isinstance(gpus, int | float) or gpus < 0:
            raise ParameterError("gpus_per_point", f"must be a number >= 0, got {gpus!r}")
        if self.backend == "local" and (self.address or gpus):
            name = "address" if self.address else "gpus_per_point"
            raise ParameterError(name, "is a Ray setting; allowed with --backend ray")
        if self.backend == "ray" and importlib.util.find_spec("ray") is None:
            raise ParameterError(
                "backend",
                "ray is not installed here (make venv installs environment.lock, which pins it); "
                "allowed: local",
            )


def resolve(
    paper_id: str,
    *,
    name: str | None = None,
    grid: Sequence[str] = (),
    file: Path | None = None,
    profile: str | None = None,
    results_dir: Path = RESULTS_DIR,
    backend: str | None = None,
    jobs: int | None = None,
    cpus_per_point: int | None = None,
    gpus_per_point: float | None = None,
    address: str | None = None,
) -> tuple[Sweep, Options]:
    """The sweep and its options from the command line over the sweep file's named entry.

    With ``grid`` items the grid is the command line's (``name`` defaults to its parameter
    names joined by ``-``); without, ``name`` must be a sweep of the file. Every setting given
    here (not None) overrides the file's. Raises :class:`ParameterError` on bad input.
    """
    paper = registry.get(paper_id)
    path = file or sweep_file(paper_id)
    if file is not None and not file.exists():
        raise ParameterError("file", f"no such sweep file: {file}")
    defined = file_sweeps(path)
    if grid:
        parsed = parse_grid(grid)
        name = name or "-".join(parameter_order(list(parsed)))
        entry = defined.get(name, {})
    else:
        allowed = ", ".join(defined) or f"none: {path} defines no sweeps"
        if name is None:
            raise ParameterError("grid", f"give --grid NAME=VALUES or --name; sweeps: {allowed}")
        if name not in defined:
            raise ParameterError("name", f"unknown sweep {name!r}; allowed: {allowed}")
        entry = defined[name]
        parsed = check_grid(entry["grid"])
    if not _SWEEP_NAME.fullmatch(name):
        raise ParameterError("name", f"{name!r}: use letters, digits and . _ + = , -")
    profile = profile or entry.get("profile", "quick")
    if not isinstance(profile, str) or profile not in PROFILES:
        raise ParameterError(
            "profile", f"unknown profile {profile!r}; allowed: {', '.join(PROFILES)}"
        )
    given = {
        "backend": backend,
        "jobs": jobs,
        "cpus_per_point": cpus_per_point,
        "gpus_per_point": gpus_per_point,
        "address": address,
    }
    settings = {k: entry[k] for k in given if k in entry}
    settings.update({k: v for k, v in given.items() if v is not None})
    options = Options(**settings)
    options.check()
    return Sweep(paper, name, profile, parsed, results_dir), options


# --- running ----------------------------------------------------------------------------------


def thread_env(cpus: int) -> dict[str, str]:
    """The environment of a point allowed ``cpus`` CPUs: that many training processes
    (:func:`roughnav.experiment.run_all`) of one torch thread each, single-threaded BLAS."""
    return {
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "ROUGHNAV_TORCH_THREADS": "1",
        "ROUGHNAV_PROCESSES": str(cpus),
    }


@dataclass(frozen=True)
class PointTask:
    """What a worker needs to execute one point."""

    job: runner.Job
    env: Mapping[str, str]
    command: list[str]
    executor: runner.Executor


def run_point(task: PointTask) -> runner.Outcome:
    """Execute one point in this worker process, under the point's thread limits."""
    os.environ.update(task.env)
    return runner.execute(task.job, progress=False, command=task.command, executor=task.executor)


@dataclass(frozen=True)
class Pool:
    """A backend while it runs: how to submit a point, how many at once, CPUs for each."""

    submit: Callable[[PointTask], Future[runner.Outcome]]
    slots: int
    cpus_per_point: int


LOOPBACK = "127.0.0.1"


@contextmanager
def local_pool(options: Options, points: int) -> Iterator[Pool]:
    """``points`` points in a pool of up to ``jobs`` spawned processes on this machine, each
    of which dies with this process."""
    cpus = os.cpu_count() or 1
    slots = min(options.jobs or cpus, points)
    executor = ProcessPoolExecutor(
        slots,
        mp_context=mp.get_context("spawn"),
        initializer=die_with_parent,
        initargs=(os.getpid(),),
    )
    try:
        yield Pool(
            lambda task: executor.submit(run_point, task),
            slots,
            options.cpus_per_point or max(1, cpus // slots),
        )
    finally:
        executor.shutdown(cancel_futures=True)


def start_ray(options: Options, points: int) -> Any:
    """Connect to the cluster at ``address``, or start a local Ray instance for ``jobs``
    points at once whose every server listens on 127.0.0.1 only; returns the ``ray`` module.

    Ray has no authentication: a local instance must not be reachable from the network. Ray
    binds its servers to the node's address, and takes the loopback one as the node's where
    multi-machine clusters are off (``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0``, read when ray is
    imported); the address it got is checked, and a non-loopback one refused.
    """
    if options.address:
        import ray  # the optional `cluster` extra, heavy to import: only for --backend ray

        ray.init(address=options.address, log_to_driver=False)
        return ray
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    import ray  # as above

    slots = min(options.jobs or os.cpu_count() or 1, points)
    ray.init(
        address="local",  # a new instance, never one found through RAY_ADDRESS
        num_cpus=slots * (options.cpus_per_point or 1),
        include_dashboard=False,
        log_to_driver=False,
        _node_ip_address=LOOPBACK,
    )
    address = ray.get_runtime_context().gcs_address
    if address.rpartition(":")[0] != LOOPBACK:
        ray.shutdown()
        raise OSError(
            f"the local Ray instance listens on {address}, not on {LOOPBACK}: refusing to run "
            "(was ray imported before the sweep?); use --backend local"
        )
    return ray


@contextmanager
def ray_pool(options: Options, points: int) -> Iterator[Pool]:
    """``points`` points as Ray tasks reserving ``cpus_per_point`` CPUs and ``gpus_per_point``
    GPUs each, on the cluster at ``address`` or on a local Ray instance (:func:`start_ray`)."""
    cpus = options.cpus_per_point or 1
    gpus = options.gpus_per_point
    ray = start_ray(options, points)
    try:
        resources = ray.cluster_resources()
        for name, kind, need in (("cpus_per_point", "CPU", cpus), ("gpus_per_point", "GPU", gpus)):
            have = resources.get(kind, 0)
            if need > have:
                raise ParameterError(
                    name, f"{need:g} a point, but the cluster has {have:g} {kind}s"
                )
        slots = options.jobs or int(resources["CPU"] // cpus)
        if gpus:
            slots = min(slots, int(resources["GPU"] // gpus))
        task = ray.remote(run_point).options(num_cpus=cpus, num_gpus=gpus, max_retries=0)
        yield Pool(lambda t: task.remote(t).future(), min(slots, points), cpus)
    finally:
        ray.shutdown()


POOLS: Mapping[str, Callable[[Options, int], AbstractContextManager[Pool]]] = {
    "local": local_pool,
    "ray": ray_pool,
}
"""The backends: each runs a number of points with the given options."""


def grid_json(grid: Mapping[str, Sequence[Any]]) -> dict[str, list[Any]]:
    """A grid as ``sweep.json`` records it."""
    return {k: list(v) for k, v in grid.items()}


def check_name(sweep: Sweep, force: bool = False) -> None:
    """A :class:`ParameterError` where the sweep's name has run with another grid: a name keeps
    one grid, so that its folder, its merged table and its figures always describe one sweep.
    With ``force`` the new grid replaces the old (the old points' folders stay, unread)."""
    try:
        old = json.loads((sweep.folder / MANIFEST).read_text()).get("grid")
    except (OSError, ValueError, AttributeError):
        return
    new = grid_json(sweep.grid)
    if force or _same_grid(old, new):
        return
    raise ParameterError(
        "name",
        f"sweep {sweep.name!r} has run with grid {json.dumps(old)}, not "
        f"{json.dumps(new)}; give this one another --name, or --force to replace it",
    )


def _same_grid(old: Any, new: Mapping[str, list[Any]]) -> bool:
    """Whether a recorded grid makes the same points as ``new`` (in any order of values)."""

    def canonical(grid: Any) -> Any:
        if not isinstance(grid, Mapping):
            return grid
        return {str(k): sorted(json.dumps(v, sort_keys=True) for v in vals)
                for k, vals in grid.items()}  # fmt: skip

    return canonical(old) == canonical(new)


@contextmanager
def sweep_lock(folder: Path) -> Iterator[None]:
    """Hold a sweep folder's lock, and its profile folder's shared, while the block runs:
    :class:`roughnav.runner.FolderBusy` where another sweep of that name runs, or a run of the
    profile's notebook (which moves the sweeps across when it renames its folder)."""
    with runner.folder_lock(folder.parent.parent, shared=True), runner.folder_lock(folder):
        yield


def write_manifest(sweep: Sweep, jobs: Sequence[runner.Job], command: list[str]) -> Path:
    """Write ``sweep.json``: the sweep's grid and points, which :func:`merge` reads."""
    sweep.folder.mkdir(parents=True, exist_ok=True)
    path = sweep.folder / MANIFEST
    manifest = {
        "paper_id": sweep.paper.paper_id,
        "profile": sweep.profile,
        "name": sweep.name,
        "grid": grid_json(sweep.grid),
        "parameters": parameter_order(list(sweep.grid)),
        "points": [{"name": j.out_dir.name, "parameters": j.sweep["parameters"]} for j in jobs],
        "command": runner.portable_command(command),
    }
    write_json_atomic(path, manifest)
    return path


def run(
    sweep: Sweep,
    jobs: Sequence[runner.Job],
    options: Options,
    *,
    force: bool = False,
    progress: bool = True,
    command: list[str] | None = None,
    executor: runner.Executor = runner.papermill_execute,
    echo: Callable[[str], None] | None = None,
) -> list[runner.Outcome]:
    """Run every point that is not complete and up to date (every point with ``force``).

    A live line counts points done, running, failed and skipped, with an ETA. A failed point
    does not stop the others; its outcome names the cell that failed and keeps the notebook.
    Returns one outcome per job, in order. Refused before anything is written where the name
    has run with another grid (:func:`check_name`) or another process writes the sweep
    (:func:`sweep_lock`).
    """
    check_name(sweep, force)
    with sweep_lock(sweep.folder):
        return _run(sweep, jobs, options, force, progress, list(command or sys.argv), executor,
                    echo or tqdm.write)  # fmt: skip


def _run(
    sweep: Sweep,
    jobs: Sequence[runner.Job],
    options: Options,
    force: bool,
    progress: bool,
    command: list[str],
    executor: runner.Executor,
    say: Callable[[str], None],
) -> list[runner.Outcome]:
    """:func:`run`, its checks passed and its lock held."""
    write_manifest(sweep, jobs, command)
    outcomes: dict[int, runner.Outcome] = {}
    todo: deque[int] = deque()
    for i, job in enumerate(jobs):
        for leftover in runner.clean_leftovers(job):
            say(f"{job.out_dir.name}: removed {leftover.name}, left by an interrupted run")
        if not force and runner.folder_status(job) == "complete":
            record = read_record(job.out_dir) or {}
            wall = record.get("wall_seconds", 0.0)
            outcomes[i] = runner.Outcome(job, "skipped", wall, record.get("headline"))
        else:
            todo.append(i)
    if not todo:
        return [outcomes[i] for i in range(len(jobs))]
    skipped = len(outcomes)
    with POOLS[options.backend](options, len(todo)) as pool:
        env = thread_env(pool.cpus_per_point)
        bar = tqdm(
            total=len(todo),
            desc=f"sweep {sweep.name}",
            unit="point",
            smoothing=0,
            disable=not progress,
        )
        pending: dict[Future[runner.Outcome], int] = {}

        def show() -> None:
            failed = sum(o.status == "failed" for o in outcomes.values())
            done = len(outcomes) - skipped - failed
            bar.set_postfix_str(
                f"done {done}, running {len(pending)}, failed {failed}, skipped {skipped}",
                refresh=False,
            )

        def finish(i: int, outcome: runner.Outcome) -> None:
            outcomes[i] = outcome
            if outcome.status == "failed":
                say(f"{outcome.job.out_dir.name}: FAILED: {outcome.error}")
            show()
            bar.update()

        while todo or pending:
            while todo and len(pending) < pool.slots:
                i = todo.popleft()
                try:
                    pending[pool.submit(PointTask(jobs[i], env, command, executor))] = i
                except Exception as exc:  # a broken pool: the point is not run
                    finish(i, _infrastructure_failure(jobs[i], exc))
            show()
            finished, _ = wait(pending, timeout=2.0, return_when=FIRST_COMPLETED)
            for future in finished:
                i = pending.pop(future)
                try:
                    outcome = dataclasses.replace(future.result(), job=jobs[i])
                except Exception as exc:  # the worker died or the cluster lost it
                    outcome = _infrastructure_failure(jobs[i], exc)
                finish(i, outcome)
            bar.refresh()  # the elapsed time and ETA move on while points run
        bar.close()
    return [outcomes[i] for i in range(len(jobs))]


def _infrastructure_failure(job: runner.Job, exc: Exception) -> runner.Outcome:
    return runner.Outcome(job, "failed", error=f"{type(exc).__name__}: {exc}")


def summary_rows(outcomes: Sequence[runner.Outcome]) -> list[dict[str, Any]]:
    """Rows of the end-of-sweep table: point, status, wall seconds, headline metric."""
    return [
        {
            "point": o.job.out_dir.name,
            "status": o.status,
            "wall s": round(o.wall_seconds, 1),
            "headline": runner.format_headline(o.headline),
        }
        for o in outcomes
    ]


def failure_lines(outcomes: Sequence[runner.Outcome]) -> list[str]:
    """For each failed point: why (the cell that failed) and where its notebook is kept."""
    lines = []
    for o in outcomes:
        if o.status == "failed":
            lines.append(f"{o.job.out_dir.name}: {o.error}")
            if o.notebook is not None:
                lines.append(f"    executed notebook: {o.notebook}")
    return lines
