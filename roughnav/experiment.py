"""Runs with named artifacts and stages, cached, scheduled on a process pool.

A run is a :class:`RunSpec`: what to train or fit (``trainer``), its typed parameters (a frozen
:class:`TrainParams` dataclass), its seed, the runs whose artifacts it needs (``needs``: a
predictor fitted on collected data, then a planner using it) and the files it produces
(``artifacts``). Its folder holds those artifacts and ``train.json``: the parameters, the
spec's hash, the sha256 of every artifact and of **every roughnav source the run imported**
(trainer module included), and the wall time. A run is reused, not run again, while its spec,
its artifacts, its recorded sources and the runs it needs are all unchanged, so editing a
helper the trainer calls retrains, and editing a figure does not.

Runs execute in fresh spawned worker processes of a :class:`~concurrent.futures.ProcessPoolExecutor`
(one run a process, so a run's imported sources are its own; terminated if the parent dies;
not daemonic, so a run may start its own worker processes, as an asynchronous learner does).
A run declares how many processes it occupies (``workers``) and the scheduler keeps the sum
within ``processes``. One progress bar in the parent counts every run's environment steps
through a shared counter, which a run hands on to its own workers (:class:`Progress`).
``ROUGHNAV_PROCESSES`` and ``ROUGHNAV_TORCH_THREADS`` set the pool size and the torch threads
of each worker (a sweep sets them so that its points do not oversubscribe the CPUs).
"""

from __future__ import annotations

import hashlib
import importlib
import json
import multiprocessing as mp
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pandas as pd
import torch
from tqdm.auto import tqdm

from roughnav.config import TrainParams, params_from_json, params_to_json
from roughnav.paths import (
    AGENTS_DIR,
    EPISODES_FILE,
    MODEL_FILE,
    PACKAGE_DIR,
    REUSE_ENV,
    TRAIN_RECORD,
)
from roughnav.processes import die_with_parent
from roughnav.records import remove_stale_temporaries, sha256_file

EVAL_SEED_OFFSET = 10_000
"""Evaluation seeds are the training seed plus this, so every test start and goal is fresh."""


# -- progress --------------------------------------------------------------------------------


class Progress:
    """A run's progress: ``progress(n)`` adds ``n`` steps to the parent's bar.

    It wraps a shared counter, so it can be handed to the processes a run starts itself (pass
    it as an argument of ``Process``); outside a pool it only counts locally.
    """

    def __init__(self, counter: Any = None) -> None:
        self.counter = counter
        self.local = 0

    def __call__(self, n: int) -> None:
        self.local += n
        if self.counter is not None:
            with self.counter.get_lock():
                self.counter.value += n


# -- runs ------------------------------------------------------------------------------------


Trainer = Callable[["RunSpec", Path, Progress], dict[str, Any]]


@dataclass(frozen=True)
class RunSpec:
    """One run: a name (``variant``), its seed, its typed parameters, and where it lives.

    ``trainer`` is an importable ``"module:function"`` called in a worker process as
    ``trainer(spec, out_dir, progress)``; it writes every name in ``artifacts`` into
    ``out_dir`` (a temporary folder renamed to ``spec.run_dir`` when it returns), calls
    ``progress(n)`` as it works, and returns a JSON-able summary. ``needs`` are runs whose
    artifacts it reads (``spec.needs[i].artifact(name)``): they run first, and retraining one
    of them makes this run stale. ``workers`` is how many processes the run occupies while it
    runs (itself and the workers it starts).
    """

    variant: str
    seed: int
    params: TrainParams
    root: Path
    trainer: str
    artifacts: tuple[str, ...] = (MODEL_FILE, EPISODES_FILE)
    needs: tuple[RunSpec, ...] = ()
    workers: int = 1

    @property
    def run_dir(self) -> Path:
        return self.root / self.variant / f"seed{self.seed}"

    @property
    def key(self) -> str:
        """``<variant>/seed<k>``: the run's name within its root."""
        return f"{self.variant}/seed{self.seed}"

    def artifact(self, name: str) -> Path:
        """Where this run's artifact ``name`` lives once the run is done."""
        if name not in self.artifacts:
            raise KeyError(f"{self.variant}: no artifact {name!r}; it has {self.artifacts}")
        return self.run_dir / name

    def spec_hash(self) -> str:
        """Fingerprint of what the run is: variant, seed, parameters and their class, trainer,
        artifacts and the hashes of the runs it needs. The code it ran is recorded beside it
        (:func:`imported_sources`) and checked by :meth:`is_done`."""
        kind = type(self.params)
        payload = {
            "variant": self.variant,
            "seed": self.seed,
            "params": params_to_json(self.params),
            "params_class": f"{kind.__module__}:{kind.__qualname__}",
            "trainer": self.trainer,
            "artifacts": list(self.artifacts),
            "needs": [n.spec_hash() for n in self.needs],
        }
        text = json.dumps(payload, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def record(self) -> dict[str, Any] | None:
        """This run's ``train.json``, or None where there is none (or it is unreadable)."""
        try:
            return json.loads((self.run_dir / TRAIN_RECORD).read_text())
        except (OSError, ValueError):
            return None

    def is_done(self) -> bool:
        """Whether the folder holds this spec's artifacts, made by the code as it is now from
        the runs it needs as they are now."""
        return self.stale_reason() is None

    def stale_reason(self) -> str | None:
        """Why this run must be trained (again), in a few words; None where it is done.
        ``"damaged: ..."`` marks artifacts that are not the files their training recorded."""
        record = self.record()
        if record is None:
            return "not trained"
        if record.get("spec_hash") != self.spec_hash():
            return "parameters changed"
        digests = record.get("artifacts")
        if not isinstance(digests, dict) or set(digests) != set(self.artifacts):
            return "artifacts changed"
        for name, digest in digests.items():
            path = self.run_dir / name
            if not path.exists():
                return f"damaged: {name} is missing"
            if sha256_file(path) != digest:
                return f"damaged: {name} is not the file its training wrote (truncated or replaced)"
        code = record.get("code")
        if not (isinstance(code, dict) and code and code == code_digests(code)):
            return "code changed"
        inputs = record.get("needs", {})
        for need in self.needs:
            upstream = need.record()
            if not need.is_done() or upstream is None:
                return f"{need.key} retrained"
            if inputs.get(need.key, {}).get("artifacts") != upstream["artifacts"]:
                return f"{need.key} retrained"
        return None


__all__ = [
    "AGENTS_DIR",
    "EPISODES_FILE",
    "EVAL_SEED_OFFSET",
    "MODEL_FILE",
    "TRAIN_RECORD",
    "Progress",
    "RunSpec",
    "TrainParams",
    "load_episodes",
    "load_params",
    "parallel_map",
    "run_all",
]


def load_params(run_dir: Path, cls: type[TrainParams]) -> TrainParams:
    """The typed parameters a run was made with, from its ``train.json``: the one reader.

    Raises:
        FileNotFoundError: when ``run_dir`` has no ``train.json``.
    """
    path = Path(run_dir) / TRAIN_RECORD
    if not path.exists():
        raise FileNotFoundError(f"{run_dir} has no {TRAIN_RECORD}; run the notebook to make it")
    return params_from_json(cls, json.loads(path.read_text())["params"])


def imported_sources() -> dict[str, str]:
    """sha256 of every roughnav source this process has imported, by path relative to the
    package: run in a fresh worker after a run, what that run actually depended on."""
    files = []
    for module in list(sys.modules.values()):
        name = getattr(module, "__file__", None)
        if not name:
            continue
        path = Path(name).resolve()
        if path.suffix == ".py" and path.is_relative_to(PACKAGE_DIR):
            files.append(path.relative_to(PACKAGE_DIR).as_posix())
    return code_digests(sorted(files))


def code_digests(files: Iterable[str]) -> dict[str, str]:
    """sha256 of each named source (relative to the package), ``"missing"`` if it is gone."""
    out = {}
    for rel in files:
        path = PACKAGE_DIR / rel
        out[rel] = sha256_file(path) if path.exists() else "missing"
    return out


def resolve_callable(target: str) -> Callable[..., Any]:
    """The function named by ``"module:function"``."""
    module, name = target.split(":")
    return getattr(importlib.import_module(module), name)


_COUNTER: Any = None


def _init_worker(counter: Any) -> None:
    global _COUNTER
    _COUNTER = counter
    die_with_parent()
    torch.set_num_threads(int(os.environ.get("ROUGHNAV_TORCH_THREADS", "1")))


def execute(spec: RunSpec, progress: Progress | None = None) -> dict[str, Any]:
    """Run ``spec`` here, into a temporary folder renamed into place, and record it."""
    final = spec.run_dir
    tmp = final.with_name(f".{final.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    t0, started = time.perf_counter(), time.time()
    summary = resolve_callable(spec.trainer)(spec, tmp, progress or Progress(_COUNTER))
    missing = [name for name in spec.artifacts if not (tmp / name).exists()]
    if missing:
        raise RuntimeError(f"{spec.trainer} did not write {missing} for {spec.variant}")
    record = {
        "variant": spec.variant,
        "seed": spec.seed,
        "params": params_to_json(spec.params),
        "spec_hash": spec.spec_hash(),
        "artifacts": {name: sha256_file(tmp / name) for name in spec.artifacts},
        "needs": {
            n.key: {
                "run_dir": os.path.relpath(n.run_dir, spec.run_dir),
                "artifacts": (n.record() or {}).get("artifacts"),
            }
            for n in spec.needs
        },
        "code": imported_sources(),
        "wall_seconds": round(time.perf_counter() - t0, 2),
        # when it ran (Unix time): agents trained side by side overlap, and the cost of a
        # notebook from scratch counts the time they took together, not their sum
        "started_unix": round(started, 3),
        "finished_unix": round(time.time(), 3),
        "summary": summary,
    }
    (tmp / TRAIN_RECORD).write_text(json.dumps(record, indent=2, default=str) + "\n")
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    return record


def _stages(specs: Sequence[RunSpec]) -> list[RunSpec]:
    """Every spec and the runs it needs, each once, upstream first."""
    order: list[RunSpec] = []
    seen: set[Path] = set()

    def visit(spec: RunSpec, path: tuple[Path, ...]) -> None:
        if spec.run_dir in path:
            raise ValueError(f"runs need each other in a circle: {spec.run_dir}")
        for need in spec.needs:
            visit(need, (*path, spec.run_dir))
        if spec.run_dir not in seen:
            seen.add(spec.run_dir)
            order.append(spec)

    for spec in specs:
        visit(spec, ())
    return order


def default_processes() -> int:
    """``$ROUGHNAV_PROCESSES``, or 2 where it is not set."""
    return int(os.environ.get("ROUGHNAV_PROCESSES", "2"))


def run_all(
    specs: Sequence[RunSpec], processes: int | None = None, progress: bool = True
) -> list[dict[str, Any]]:
    """Run every spec (and every run it needs) that is not done, upstream runs first and
    independent runs side by side, and return the specs' records in order.

    ``processes`` (default :func:`default_processes`) bounds the processes running at once,
    each run counting its ``workers``.
    """
    processes = processes or default_processes()
    ordered = _stages(specs)
    for spec in ordered:
        remove_stale_temporaries(spec.run_dir.parent, (f".{spec.run_dir.name}.tmp-*",))
    donor = os.environ.get(REUSE_ENV)
    todo = []
    for spec in ordered:
        reason = spec.stale_reason()
        if reason is not None and donor and adopt(spec, Path(donor)):
            reason = None
        if reason is not None and reason.startswith("damaged"):
            print(
                f"{spec.key}: {reason.removeprefix('damaged: ')}; training it again",
                file=sys.stderr,
            )
        if reason is not None:
            todo.append(spec)
    if todo:
        _schedule(todo, processes, progress)
    return [json.loads((s.run_dir / TRAIN_RECORD).read_text()) for s in specs]


def adopt(spec: RunSpec, donor_root: Path) -> bool:
    """Copy ``spec``'s run from ``donor_root`` (another folder of runs) where it is done there
    for this spec, this code and inputs; whether the copy is now done in ``spec.root``. A copy
    that fails (a full disk, an unreadable file) leaves nothing behind and returns False: the
    run is then trained instead."""
    donor = replace(
        spec, root=donor_root, needs=tuple(replace(n, root=donor_root) for n in spec.needs)
    )
    if donor.run_dir.resolve() == spec.run_dir.resolve() or not donor.is_done():
        return False
    tmp = spec.run_dir.with_name(f".{spec.run_dir.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        shutil.copytree(donor.run_dir, tmp)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        print(f"could not copy {donor.run_dir} ({exc}); training it instead", file=sys.stderr)
        return False
    if spec.run_dir.exists():
        shutil.rmtree(spec.run_dir)
    os.replace(tmp, spec.run_dir)
    return spec.is_done()


def _schedule(todo: list[RunSpec], processes: int, show: bool) -> None:
    ctx = mp.get_context("spawn")
    counter = ctx.Value("q", 0)
    total = sum(s.params.total_steps for s in todo)
    bar = tqdm(total=total, desc=f"training {len(todo)} run(s)", unit="step", disable=not show,
               mininterval=5.0)  # fmt: skip
    pending = list(todo)
    waiting = {s.run_dir for s in todo}
    running: dict[Future[dict[str, Any]], RunSpec] = {}
    with ProcessPoolExecutor(
        max(1, min(processes, len(todo))),
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(counter,),
        max_tasks_per_child=1,
    ) as pool:
        while pending or running:
            busy = sum(s.workers for s in running.values())
            for spec in list(pending):
                ready = all(n.run_dir not in waiting for n in spec.needs)
                if ready and (not running or busy + spec.workers <= processes):
                    pending.remove(spec)
                    running[pool.submit(execute, spec)] = spec
                    busy += spec.workers
            done, _ = wait(running, timeout=5.0, return_when=FIRST_COMPLETED)
            for future in done:
                spec = running.pop(future)
                future.result()
                waiting.discard(spec.run_dir)
            bar.update(min(counter.value, total) - bar.n)
    bar.update(total - bar.n)
    bar.close()


def load_episodes(specs: Sequence[RunSpec]) -> pd.DataFrame:
    """Every run's per-episode training log, with ``variant`` and ``seed`` columns."""
    frames = []
    for s in specs:
        df = pd.read_csv(s.run_dir / EPISODES_FILE)
        frames.append(df.assign(variant=s.variant, seed=s.seed))
    return pd.concat(frames, ignore_index=True)


def parallel_map(
    fn: Callable[[Any], Any],
    items: Sequence[Any],
    processes: int | None = None,
    desc: str = "",
    progress: bool = True,
) -> list[Any]:
    """``[fn(x) for x in items]`` in worker processes (spawned, one torch thread each), in
    order, with a progress bar over items; ``fn`` must be importable (a module-level function).

    ``processes`` defaults to :func:`default_processes`; with one process or one item it runs
    here, in this process.
    """
    processes = processes or default_processes()
    bar = tqdm(total=len(items), desc=desc, unit="item", disable=not progress)
    results = []
    if processes <= 1 or len(items) <= 1:
        for item in items:
            results.append(fn(item))
            bar.update(1)
    else:
        with ProcessPoolExecutor(
            min(processes, len(items)),
            mp_context=mp.get_context("spawn"),
            initializer=_init_worker,
            initargs=(None,),
        ) as pool:
            for result in pool.map(fn, items):
                results.append(result)
                bar.update(1)
    bar.close()
    return results
