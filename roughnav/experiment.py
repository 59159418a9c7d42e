"""Train -> checkpoint -> evaluate, cached and resumable, with seeds run in parallel.

A training run is identified by a :class:`RunSpec` (what to train, with which parameters and
seed). Its folder holds ``model.zip``, ``episodes.csv`` (one row per training episode) and
``train.json`` (the spec, its hash, the sha256 of every simulation and learning source the
run imported, wall time); a run whose ``train.json`` matches its spec and whose recorded
sources are unchanged is loaded instead of trained again, so re-running a notebook cell or
an interrupted notebook resumes where it stopped. Runs are executed in worker processes (one
torch thread each, terminated if the parent dies) and a single progress bar in the parent
counts their environment steps. ``ROUGHNAV_PROCESSES`` and
``ROUGHNAV_TORCH_THREADS`` set how many workers and how many torch threads each (a sweep sets
them so that its points, run side by side, do not oversubscribe the CPUs).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import multiprocessing as mp
import os
import shutil
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from roughnav.paths import PACKAGE_DIR
from roughnav.records import remove_stale_temporaries, sha256_file

TRAIN_RECORD = "train.json"
EPISODES_FILE = "episodes.csv"
MODEL_FILE = "model.zip"


@dataclass(frozen=True)
class RunSpec:
    """One training run: a name (``variant``), its seed, its parameters, and where it lives.

    ``trainer`` is an importable ``"module:function"`` called in the worker as
    ``trainer(spec, out_dir, progress)``; it must save ``model.zip`` and ``episodes.csv`` into
    ``out_dir`` (a temporary folder renamed to ``spec.run_dir`` when it returns), call
    ``progress(n)`` as it takes environment steps, and return a JSON-able summary.
    """

    variant: str
    seed: int
    params: Mapping[str, Any]
    root: Path
    trainer: str

    @property
    def run_dir(self) -> Path:
        return self.root / self.variant / f"seed{self.seed}"

    def spec_hash(self) -> str:
        """Fingerprint of what the run is: its parameters and seed, the trainer and the
        trainer's source. The code it ran is recorded beside it (:func:`training_code`)."""
        payload = {
            "variant": self.variant,
            "seed": self.seed,
            "params": dict(self.params),
            "trainer": self.trainer,
            "trainer_source": inspect.getsource(_resolve(self.trainer)),
        }
        text = json.dumps(payload, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def is_done(self) -> bool:
        """Whether the run's folder holds a model trained by this spec with the code as it is
        now: every source file recorded in ``train.json`` still has its recorded sha256."""
        try:
            record = json.loads((self.run_dir / TRAIN_RECORD).read_text())
        except (OSError, ValueError):
            return False
        if record.get("spec_hash") != self.spec_hash():
            return False
        if not (self.run_dir / MODEL_FILE).exists():
            return False
        code = record.get("code")
        return isinstance(code, dict) and bool(code) and code == code_digests(code)


TRAINING_PACKAGES = ("sim", "envs", "agents")
"""roughnav's subpackages whose sources a trained agent depends on, with experiment.py."""


def training_code() -> dict[str, str]:
    """sha256 of every roughnav source under :data:`TRAINING_PACKAGES` (and experiment.py) that
    this process has imported, by path relative to the package: what a training run recorded
    after it finished has actually run. Adding or editing a module a trainer never imports
    (another paper's env, say) leaves its agents up to date."""
    files = []
    for module in list(sys.modules.values()):
        name = getattr(module, "__file__", None)
        if not name:
            continue
        path = Path(name).resolve()
        if not path.is_relative_to(PACKAGE_DIR) or path.suffix != ".py":
            continue
        rel = path.relative_to(PACKAGE_DIR)
        if rel.parts[0] in TRAINING_PACKAGES or rel.as_posix() == "experiment.py":
            files.append(rel.as_posix())
    return code_digests(sorted(files))


def code_digests(files: Iterable[str]) -> dict[str, str]:
    """sha256 of each named source (relative to the package), ``"missing"`` if it is gone."""
    out = {}
    for rel in files:
        path = PACKAGE_DIR / rel
        out[rel] = sha256_file(path) if path.exists() else "missing"
    return out


def _resolve(trainer: str) -> Callable[..., dict[str, Any]]:
    import importlib

    module, name = trainer.split(":")
    return getattr(importlib.import_module(module), name)


_COUNTER: Any = None


def _die_with_parent() -> None:
    """Ask Linux to SIGTERM this worker when its parent dies (a killed notebook or sweep must
    not leave orphaned trainers holding the CPUs); a no-op elsewhere."""
    import ctypes
    import signal
    import sys

    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
        except OSError:
            pass


def _init_worker(counter: Any) -> None:
    global _COUNTER
    _COUNTER = counter
    _die_with_parent()
    import torch

    torch.set_num_threads(int(os.environ.get("ROUGHNAV_TORCH_THREADS", "1")))


def _progress(n: int) -> None:
    if _COUNTER is not None:
        with _COUNTER.get_lock():
            _COUNTER.value += n


def _run_one(spec: RunSpec) -> dict[str, Any]:
    """Train one run into a temporary folder, then rename it into place."""
    final = spec.run_dir
    tmp = final.with_name(f".{final.name}.tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    t0 = time.perf_counter()
    summary = _resolve(spec.trainer)(spec, tmp, _progress)
    record = {
        "variant": spec.variant,
        "seed": spec.seed,
        "params": dict(spec.params),
        "spec_hash": spec.spec_hash(),
        "code": training_code(),
        "wall_seconds": round(time.perf_counter() - t0, 2),
        "summary": summary,
    }
    (tmp / TRAIN_RECORD).write_text(json.dumps(record, indent=2, default=str) + "\n")
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    return record


def total_steps(spec: RunSpec) -> int:
    """Environment steps a run will take, for the progress bar (``params["total_steps"]``)."""
    return int(spec.params.get("total_steps", 0))


def run_all(
    specs: Sequence[RunSpec], processes: int | None = None, progress: bool = True
) -> list[dict[str, Any]]:
    """Train every run that is not done (in parallel) and return all their records in order.

    ``processes`` defaults to ``$ROUGHNAV_PROCESSES``, or 2 where it is not set.
    """
    from tqdm.auto import tqdm

    if processes is None:
        processes = int(os.environ.get("ROUGHNAV_PROCESSES", "2"))
    for spec in specs:
        remove_stale_temporaries(spec.run_dir.parent, (f".{spec.run_dir.name}.tmp-*",))
    todo = [s for s in specs if not s.is_done()]
    if todo:
        ctx = mp.get_context("spawn")
        counter = ctx.Value("q", 0)
        total = sum(total_steps(s) for s in todo)
        bar = tqdm(
            total=total,
            desc=f"training {len(todo)} run(s)",
            unit="step",
            disable=not progress,
            mininterval=5.0,
        )
        with ctx.Pool(
            min(processes, len(todo)), initializer=_init_worker, initargs=(counter,)
        ) as pool:
            pending = pool.map_async(_run_one, todo)
            while not pending.ready():
                pending.wait(5.0)
                bar.update(min(counter.value, total) - bar.n)
            pending.get()
            bar.update(total - bar.n)
            bar.close()
    return [json.loads((s.run_dir / TRAIN_RECORD).read_text()) for s in specs]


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

    ``processes`` defaults to ``$ROUGHNAV_PROCESSES``, or 2 where it is not set; with one
    process or one item it runs here, in this process.
    """
    from tqdm.auto import tqdm

    if processes is None:
        processes = int(os.environ.get("ROUGHNAV_PROCESSES", "2"))
    bar = tqdm(total=len(items), desc=desc, unit="item", disable=not progress)
    if processes <= 1 or len(items) <= 1:
        results = []
        for item in items:
            results.append(fn(item))
            bar.update(1)
        bar.close()
        return results
    ctx = mp.get_context("spawn")
    with ctx.Pool(min(processes, len(items)), initializer=_init_worker, initargs=(None,)) as pool:
        results = []
        for result in pool.imap(fn, items):
            results.append(result)
            bar.update(1)
    bar.close()
    return results
