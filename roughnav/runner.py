"""Execute the book's notebooks headlessly with papermill, atomically and skipping what is done.

Each (paper, profile) pair owns ``results/<paper_id>/<profile>/``. A run executes the notebook
into a hidden temporary sibling folder, writes ``run.json`` last, and only then renames the
folder into place, so an interrupted run never leaves a folder that looks complete. ``run.json``
lists every file the run wrote with its sha256 (``files``); a folder is *complete* when its
``run.json`` says so, its inputs fingerprint matches the current inputs and every listed file is
there unchanged. ``reproduce`` skips complete folders unless forced. One process at a time
writes a folder: a run holds the lock file beside it (``.<profile>.lock``) and a second run is
refused in one line (:class:`FolderBusy`). A sweep point (:mod:`roughnav.sweep`) is a job with a
folder of its own; its temporary and failed folders and its lock are hidden siblings of it too.

Nothing the runner writes names this machine's folders: the notebook runs in its results folder
(``out_dir = "."``), and the paths papermill records and the command in ``run.json`` are
relative to the repository root (:func:`portable`).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import re
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from roughnav import registry
from roughnav.config import PROFILES, PaperConfig, ParameterError
from roughnav.devices import resolve_device
from roughnav.paths import (
    AGENTS_DIR,
    LOCK_FILE,
    REPO_ROOT,
    RESULTS_DIR,
    REUSE_ENV,
    TRAIN_RECORD,
)
from roughnav.records import (
    RUN_RECORD,
    build_record,
    inputs_fingerprint,
    now,
    read_record,
    remove_stale_temporaries,
    sha256_file,
    source_files,
    write_json_atomic,
)
from roughnav.results import METRICS_FILE

KERNEL_NAME = "python3"
REUSABLE = AGENTS_DIR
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
    def base_dir(self) -> Path | None:
        """For a sweep point, the folder of its paper and profile, whose trained agents the
        point reuses where its runs are the same (``None`` for a plain run)."""
        if self.folder is None:
            return None
        return self.results_dir / self.paper.paper_id / self.profile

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


# --- what a complete folder is ---------------------------------------------------------------


def folder_files(folder: Path) -> dict[str, str]:
    """The folder's manifest: the sha256 of every file in it by its path relative to it, but
    ``run.json`` (which holds the manifest) and the :data:`KEPT` sweeps (jobs of their own).
    Trained agents are files of the run like any other: a deleted or changed model is noticed."""
    files = {}
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder)
        if rel.parts[0] == KEPT or rel == Path(RUN_RECORD) or not path.is_file():
            continue
        files[rel.as_posix()] = sha256_file(path)
    return files


def folder_problem(job: Job) -> str | None:
    """Why the job's folder is not complete and up to date, or None when it is."""
    record = read_record(job.out_dir)
    if record is None:
        return "no run record"
    if record.get("status") != "complete":
        return "its run did not finish"
    if record.get("inputs_sha256") != job.fingerprint():
        return "made from other inputs"
    files = record.get("files")
    if not isinstance(files, dict):
        return "its run record lists no files (written before run records had them)"
    for name, digest in files.items():
        path = job.out_dir / name
        if not path.is_file():
            return f"{name} is missing"
        if sha256_file(path) != digest:
            return f"{name} has changed since its run"
    return None


def folder_status(job: Job) -> str:
    """``complete``, ``stale`` (made from other inputs, unfinished, or a file its run recorded
    is missing or changed) or ``missing``."""
    if read_record(job.out_dir) is None:
        return "missing" if not job.out_dir.exists() else "stale"
    return "complete" if folder_problem(job) is None else "stale"


def clean_leftovers(job: Job) -> list[Path]:
    """Remove temporary folders that interrupted runs of this job left behind."""
    patterns = (f".{job.out_dir.name}.tmp-*", f".{job.out_dir.name}.old-*")
    return remove_stale_temporaries(job.out_dir.parent, patterns)


# --- one writer a folder ----------------------------------------------------------------------


class FolderBusy(BlockingIOError):
    """Another process holds a results folder's lock: it is writing the folder right now."""


_HELD: dict[Path, int] = {}
"""The lock files this process holds, and their descriptors (a lock is re-entrant here)."""


def lock_file(folder: Path) -> Path:
    """The lock of a results folder: ``.<name>.lock`` beside it (git ignores it)."""
    return folder.parent / f".{folder.name}.lock"


@contextlib.contextmanager
def folder_lock(folder: Path, *, shared: bool = False) -> Iterator[None]:
    """Hold ``folder``'s lock (``flock`` on :func:`lock_file`) while the block runs, without
    waiting: raises :class:`FolderBusy` naming the holder where another process has it.

    A run takes it exclusively; a sweep takes its profile folder's ``shared``, so sweeps of one
    profile run side by side while a run of the profile's notebook waits for none of them. The
    last holder removes the lock file; the kernel releases a lock with its holder's last
    descriptor, so a killed run leaves none held (its file is reused).
    """
    path = lock_file(folder).absolute()
    if path in _HELD:
        yield
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = _acquire(path, folder, shared)
    _HELD[path] = fd
    try:
        yield
    finally:
        del _HELD[path]
        with contextlib.suppress(BlockingIOError):  # held by others too: they remove it
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            path.unlink(missing_ok=True)  # held alone: no one can take this file meanwhile
        os.close(fd)


def _acquire(path: Path, folder: Path, shared: bool) -> int:
    """The descriptor of ``path``, locked; retried where its holder removed the file while
    this process waited for it (the lock is then on a file nobody else will open)."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
            os.close(fd)
            who = f"pid {holder}" if holder.isdigit() else "a sweep"
            raise FolderBusy(
                f"{folder} is being written by another roughnav run ({who}); "
                "wait for it to finish or stop it"
            ) from None
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    if not shared:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd


# --- paths in what a run writes ---------------------------------------------------------------


def portable(path: str | os.PathLike[str]) -> str:
    """``path`` (relative ones to the working directory) as a run records it: relative to the
    repository root, with ``..`` where it lies outside, so that nothing under results/ names
    this machine's folders."""
    return Path(os.path.relpath(os.path.abspath(path), REPO_ROOT)).as_posix()


def portable_command(argv: Sequence[str]) -> list[str]:
    """A command line as a run records it: the program by its name (``roughnav`` for
    ``python -m roughnav``), every absolute path in it :func:`portable`."""
    if not argv:
        return []
    program = Path(argv[0]).name
    words = ["roughnav" if program == "__main__.py" else program]
    for arg in argv[1:]:
        flag, sep, value = arg.partition("=")
        if sep and flag.startswith("-") and os.path.isabs(value):
            words.append(f"{flag}={portable(value)}")
        else:
            words.append(portable(arg) if os.path.isabs(arg) else arg)
    return words


# --- papermill and its kernel -----------------------------------------------------------------

_NOISE = re.compile(
    r"Kernel is running over TCP without encryption|KeyboardInterrupt caught in kernel"
)
"""Lines a kernel writes to its stderr that say nothing: the TCP warning (our kernels talk over
IPC sockets, so it should not come) and the log line of the interrupt jupyter_client sends
every kernel before shutting it down."""
_NOISE_BLOCKS = {
    "--- Logging error ---": (re.compile(r"Arguments: "), 80),
    "Task was destroyed but it is pending!": (re.compile(r"task: "), 1),
}
"""Blocks of a kernel's shutdown noise: their first line, the line that ends them and at most
how many lines follow it: a log handler of the kernel writing to its closed stream, and asyncio
reporting the kernel's control task cancelled by the shutdown."""


def kernel_noise_filter(lines: Iterable[str]) -> Iterator[str]:
    """The lines of a kernel's stderr that mean something: without its shutdown noise."""
    lines = iter(lines)
    for line in lines:
        if _NOISE.search(line):
            continue
        block = _NOISE_BLOCKS.get(line.strip())
        if block is None:
            yield line
            continue
        end, most = block
        for n, inner in enumerate(lines, 1):
            if end.match(inner) or n >= most:
                break


def _forward(fd: int, sink: IO[str]) -> None:
    """Copy a kernel's stderr from the pipe ``fd`` to ``sink`` as it comes, less its noise."""
    with os.fdopen(fd, errors="replace") as stream:
        for line in kernel_noise_filter(stream):
            sink.write(line)
            sink.flush()


@contextlib.contextmanager
def quiet_kernel(sink: IO[str] | None = None) -> Iterator[type]:
    """A kernel manager class for papermill: its kernel talks over IPC sockets in a private
    temporary folder (no TCP port, no warning about one) and its stderr comes to ``sink``
    (default ``sys.stderr``) without the shutdown noise (:func:`kernel_noise_filter`)."""
    from jupyter_client.manager import AsyncKernelManager  # heavy, like papermill, its user

    temp = Path(tempfile.gettempdir())
    remove_stale_temporaries(temp, ("roughnav-kernel-*",))  # a killed run's kernel sockets
    sockets = tempfile.mkdtemp(prefix="roughnav-kernel-", suffix=f"-{os.getpid()}", dir=temp)
    read, write = os.pipe()
    forwarder = threading.Thread(
        target=_forward, args=(read, sink or sys.stderr), name="kernel-stderr", daemon=True
    )
    forwarder.start()

    class QuietKernelManager(AsyncKernelManager):
        def __init__(self, **kwargs: Any) -> None:
            super().__init__(**kwargs)
            self.transport = "ipc"
            self.ip = os.path.join(sockets, "kernel")

        async def start_kernel(self, **kw: Any) -> None:
            await super().start_kernel(**{**kw, "stderr": write})

    try:
        yield QuietKernelManager
    finally:
        os.close(write)
        forwarder.join(timeout=5.0)
        shutil.rmtree(sockets, ignore_errors=True)


def papermill_execute(job: Job, out_dir: Path, progress: bool) -> None:
    """Execute the job's notebook into ``out_dir`` with papermill, its kernel running in
    ``out_dir`` (so ``out_dir = "."``, true wherever the folder is renamed to); the paths
    papermill records in the notebook are then made :func:`portable`."""
    import papermill  # heavy (1.5 s): planning and validating jobs must not wait for it

    notebook = out_dir.absolute() / f"{job.paper.paper_id}.ipynb"  # papermill changes cwd
    try:
        with quiet_kernel() as manager:
            papermill.execute_notebook(
                str(job.paper.notebook.absolute()),
                str(notebook),
                parameters={**job.notebook_parameters, "out_dir": "."},
                kernel_name=KERNEL_NAME,
                progress_bar=progress,
                cwd=str(notebook.parent),
                kernel_manager_class=manager,
            )
    finally:
        if notebook.exists():
            portable_metadata(notebook, job)


def portable_metadata(notebook: Path, job: Job) -> None:
    """Rewrite the paths papermill recorded in an executed notebook relative to the repository
    root: the notebook it ran, and where the result lives once renamed into place."""
    import nbformat  # papermill's, loaded by it already: only after a notebook ran

    nb = nbformat.read(notebook, as_version=4)
    meta = nb.metadata.get("papermill")
    if meta is None:
        return
    meta["input_path"] = portable(job.paper.notebook)
    meta["output_path"] = portable(job.out_dir / notebook.name)
    nbformat.write(nb, notebook)


Executor = Callable[[Job, Path, bool], None]


# --- one run ----------------------------------------------------------------------------------


def agent_records(folder: Path) -> dict[str, str]:
    """The sha256 of every trained agent's ``train.json`` under ``folder/agents``."""
    root = folder / REUSABLE
    if not root.is_dir():
        return {}
    return {p.relative_to(folder).as_posix(): sha256_file(p) for p in root.rglob(TRAIN_RECORD)}


def reused_training(folder: Path, carried: Mapping[str, set[str]]) -> list[dict[str, Any]]:
    """The recorded training of each agent the run reused: one whose ``train.json`` is one of
    those carried in (``carried``: from the folder's previous run, or the base folder's agents
    a sweep point adopts) and the same after this run (a retrained agent's record is
    rewritten, with this run's time). Each is the record's ``wall_seconds`` and, where it has
    them, ``started_unix`` and ``finished_unix``."""
    reused = []
    for name, digests in carried.items():
        path = folder / name
        if path.is_file() and sha256_file(path) in digests:
            try:
                record = json.loads(path.read_text())
                reused.append({k: float(record.get(k) or 0.0) for k in TRAINING_TIMES})
            except (OSError, ValueError, TypeError, AttributeError):
                reused.append(dict.fromkeys(TRAINING_TIMES, 0.0))
    return reused


TRAINING_TIMES = ("wall_seconds", "started_unix", "finished_unix")
"""The fields of a ``train.json`` that say how long and when an agent was trained."""


def training_seconds(runs: Iterable[Mapping[str, float]]) -> float:
    """The wall time a set of training runs took together: the length of the union of their
    ``[started_unix, finished_unix]`` intervals (runs side by side count once), plus the
    ``wall_seconds`` of any run recorded without them (counted whole)."""
    intervals, total = [], 0.0
    for run in runs:
        start, end = run.get("started_unix") or 0.0, run.get("finished_unix") or 0.0
        if start > 0.0 and end >= start:
            intervals.append((start, end))
        else:
            total += run.get("wall_seconds") or 0.0
    reach = -math.inf
    for start, end in sorted(intervals):
        total += max(0.0, end - max(start, reach))
        reach = max(reach, end)
    return total


def carried_records(tmp: Path, base: Path | None) -> dict[str, set[str]]:
    """The ``train.json`` digests a run may reuse, by path: those in its own folder ``tmp``
    and, for a sweep point, those of its base folder ``base``."""
    carried: dict[str, set[str]] = {}
    for folder in (tmp, base):
        if folder is not None:
            for name, digest in agent_records(folder).items():
                carried.setdefault(name, set()).add(digest)
    return carried


@contextlib.contextmanager
def reusing(base: Path | None) -> Iterator[None]:
    """The notebook's kernel (started inside) reuses ``base``'s agents: :data:`REUSE_ENV`
    set for its duration, removed for a plain run."""
    before = os.environ.pop(REUSE_ENV, None)
    if base is not None and (base / REUSABLE).is_dir():
        os.environ[REUSE_ENV] = str((base / REUSABLE).resolve())
    try:
        yield
    finally:
        os.environ.pop(REUSE_ENV, None)
        if before is not None:
            os.environ[REUSE_ENV] = before


def execute(
    job: Job,
    *,
    progress: bool = True,
    command: list[str] | None = None,
    executor: Executor = papermill_execute,
) -> Outcome:
    """Execute one job into a temporary folder and rename it into place on success, holding
    the folder's lock (:class:`FolderBusy` where another process holds it)."""
    with folder_lock(job.out_dir):
        return _execute(job, progress, command or sys.argv, executor)


def _execute(job: Job, progress: bool, command: list[str], executor: Executor) -> Outcome:
    """:func:`execute`, its folder's lock held."""
    clean_leftovers(job)
    job.out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = job.out_dir.parent / f".{job.out_dir.name}.tmp-{os.getpid()}"
    failed = job.failed_dir
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    reusable = job.out_dir / REUSABLE
    if reusable.is_dir():  # trained agents; the notebook reuses those whose spec still matches
        shutil.copytree(reusable, tmp / REUSABLE)
    carried = carried_records(tmp, job.base_dir)
    fingerprint = job.fingerprint()
    started, t0 = now(), time.perf_counter()
    try:
        with reusing(job.base_dir):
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
    reused = reused_training(tmp, carried)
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
        command=portable_command(command),
        device=job.device,
        sweep=job.sweep,
    )
    record = _after(record, "wall_seconds", {
        "from_scratch_seconds": round(wall + training_seconds(reused), 2),
        "reused_agents": len(reused),
    })  # fmt: skip
    record["files"] = folder_files(tmp)
    write_json_atomic(tmp / RUN_RECORD, record)
    _swap_into_place(tmp, job.out_dir)
    shutil.rmtree(failed, ignore_errors=True)
    return Outcome(job, "done", wall, headline)


def _after(record: Mapping[str, Any], key: str, extra: Mapping[str, Any]) -> dict[str, Any]:
    """``record`` with ``extra``'s items placed right after ``key``."""
    out: dict[str, Any] = {}
    for k, v in record.items():
        out[k] = v
        if k == key:
            out.update(extra)
    return out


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
    failure. Every job's folder lock is taken before any work, so a run that would race
    another one is refused (:class:`FolderBusy`) having done nothing."""
    with contextlib.ExitStack() as locks:
        for job in jobs:
            locks.enter_context(folder_lock(job.out_dir))
        return [
            _reproduce_one(job, f"[{i}/{len(jobs)}] {job.paper.paper_id} ({job.profile})",
                           force, progress, command, executor, echo)
            for i, job in enumerate(jobs, 1)
        ]  # fmt: skip


def _reproduce_one(
    job: Job,
    label: str,
    force: bool,
    progress: bool,
    command: list[str] | None,
    executor: Executor,
    echo: Callable[[str], None],
) -> Outcome:
    """One job of :func:`reproduce`: skipped when complete, else executed, and said so."""
    for leftover in clean_leftovers(job):
        echo(f"{label}: removed {leftover.name}, left by an interrupted run")
    if not force and folder_status(job) == "complete":
        record = read_record(job.out_dir) or {}
        echo(f"{label}: up to date in {job.out_dir}, skipped")
        return Outcome(job, "skipped", record.get("wall_seconds", 0.0), record.get("headline"))
    echo(f"{label}: executing {job.paper.notebook.name} -> {job.out_dir}")
    outcome = execute(job, progress=progress, command=command, executor=executor)
    if outcome.status == "failed":
        echo(f"{label}: FAILED after {outcome.wall_seconds:.1f} s: {outcome.error}")
        echo(f"    the partly executed notebook: {outcome.notebook}")
    return outcome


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
