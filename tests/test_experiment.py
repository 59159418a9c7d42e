"""experiment: runs with artifacts and stages, cache keys from imported sources, worker
processes that start their own workers, and workers that die with a killed parent."""

import dataclasses
import importlib
import json
import multiprocessing as mp
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from roughnav.config import TrainParams, params_from_json, params_to_json
from roughnav.experiment import (
    MODEL_FILE,
    Progress,
    RunSpec,
    adopt,
    execute,
    load_params,
    run_all,
)
from roughnav.paths import PACKAGE_DIR, REUSE_ENV, TRAIN_RECORD

TOY = "_toy_house"
"""A throwaway package inside roughnav (only sources under the package are recorded)."""

HELPERS = '''
"""A helper the toy trainer calls."""

SCALE = 2


def scaled(x: float) -> float:
    return SCALE * x
'''

FIGURES = '''
"""A figure module: nothing a trainer imports."""


def draw() -> str:
    return "figure"
'''

TRAIN = '''
"""Toy trainers: one that starts two worker processes, and a two-stage pipeline."""

import json
import multiprocessing as mp
from dataclasses import dataclass
from pathlib import Path

from roughnav.config import TrainParams
from roughnav.papers._toy_house.helpers import scaled


@dataclass(frozen=True)
class ToyParams(TrainParams):
    value: float
    workers: int = 2


def _work(progress, path, i, n):
    progress(n)
    Path(path).write_text(json.dumps({"worker": i, "daemon": mp.current_process().daemon}))


def spawning(spec, out_dir, progress):
    """Start ``workers`` processes, each counting its steps on the parent's bar."""
    ctx = mp.get_context("spawn")
    n = spec.params.total_steps // spec.params.workers
    procs = [ctx.Process(target=_work, args=(progress, str(out_dir / f"w{i}.json"), i, n))
             for i in range(spec.params.workers)]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    assert all(p.exitcode == 0 for p in procs)
    (out_dir / "model.zip").write_text(json.dumps({"scaled": scaled(spec.params.value)}))
    (out_dir / "episodes.csv").write_text("timestep\\n1\\n")
    return {"workers": spec.params.workers}


def collect(spec, out_dir, progress):
    data = [spec.params.value + i for i in range(4)]
    (out_dir / "data.json").write_text(json.dumps(data))
    progress(spec.params.total_steps)
    return {"n": len(data)}


def fit(spec, out_dir, progress):
    data = json.loads(spec.needs[0].artifact("data.json").read_text())
    (out_dir / "predictor.json").write_text(json.dumps({"mean": sum(data) / len(data)}))
    progress(spec.params.total_steps)
    return {"fitted_on": len(data)}
'''


@pytest.fixture
def toy():
    """The toy package, written into roughnav/papers and removed afterwards."""
    folder = PACKAGE_DIR / "papers" / TOY
    folder.mkdir()
    (folder / "__init__.py").write_text('"""Toy runs for the experiment tests."""\n')
    (folder / "helpers.py").write_text(HELPERS)
    (folder / "figures.py").write_text(FIGURES)
    (folder / "train.py").write_text(TRAIN)
    importlib.invalidate_caches()
    try:
        yield folder, importlib.import_module(f"roughnav.papers.{TOY}.train")
    finally:
        shutil.rmtree(folder)
        for name in [m for m in sys.modules if m.startswith(f"roughnav.papers.{TOY}")]:
            del sys.modules[name]


def _spec(module, root, value=1.0, **kwargs):
    return RunSpec(
        "spawning",
        0,
        module.ToyParams(total_steps=10, value=value),
        root,
        f"roughnav.papers.{TOY}.train:spawning",
        workers=3,
        **kwargs,
    )


def test_a_run_starts_its_own_worker_processes_and_they_count_progress(toy, tmp_path):
    _, module = toy
    spec = _spec(module, tmp_path)
    before = time.time()
    [record] = run_all([spec], processes=3, progress=False)
    assert json.loads(spec.artifact(MODEL_FILE).read_text()) == {"scaled": 2.0}
    assert before - 0.01 <= record["started_unix"] <= record["finished_unix"] <= time.time()
    assert record["finished_unix"] - record["started_unix"] >= record["wall_seconds"] - 0.01
    workers = [json.loads((spec.run_dir / f"w{i}.json").read_text()) for i in range(2)]
    assert [w["worker"] for w in workers] == [0, 1]
    assert record["summary"] == {"workers": 2}
    assert spec.is_done()


def test_the_progress_of_a_runs_own_workers_reaches_the_shared_counter(toy, tmp_path):
    _, module = toy
    counter = mp.get_context("spawn").Value("q", 0)
    execute(_spec(module, tmp_path), Progress(counter))
    assert counter.value == 10  # two workers, 5 steps each, counted from their processes


def test_editing_a_helper_the_trainer_calls_retrains_and_editing_a_figure_does_not(toy, tmp_path):
    folder, module = toy
    spec = _spec(module, tmp_path)
    [record] = run_all([spec], progress=False)
    code = record["code"]
    assert f"papers/{TOY}/train.py" in code and f"papers/{TOY}/helpers.py" in code
    assert f"papers/{TOY}/figures.py" not in code
    assert "experiment.py" in code
    (folder / "figures.py").write_text(FIGURES + "\n# a new colour\n")
    assert spec.is_done()
    (folder / "helpers.py").write_text(HELPERS.replace("SCALE = 2", "SCALE = 3"))
    assert not spec.is_done()
    run_all([spec], progress=False)
    assert json.loads(spec.artifact(MODEL_FILE).read_text()) == {"scaled": 3.0}
    assert spec.is_done()


def test_a_changed_or_missing_artifact_is_not_done(toy, tmp_path):
    _, module = toy
    spec = _spec(module, tmp_path)
    run_all([spec], progress=False)
    spec.artifact("episodes.csv").write_text("timestep\n2\n")
    assert not spec.is_done()
    run_all([spec], progress=False)
    spec.artifact(MODEL_FILE).unlink()
    assert not spec.is_done()


@pytest.mark.parametrize("damage", ["truncate", "swap"])
def test_a_damaged_artifact_is_named_in_one_line_and_trained_again(toy, tmp_path, capsys, damage):
    """Issue 22, case 6: a truncated model, or a valid one swapped in from another run."""
    _, module = toy
    spec = _spec(module, tmp_path)
    other = _spec(module, tmp_path / "other", value=5.0)
    run_all([spec, other], progress=False)
    good = spec.artifact(MODEL_FILE).read_text()
    if damage == "truncate":
        spec.artifact(MODEL_FILE).write_text(good[: len(good) // 2])
    else:
        spec.artifact(MODEL_FILE).write_text(other.artifact(MODEL_FILE).read_text())
    assert spec.stale_reason().startswith("damaged: model.zip is not the file")
    capsys.readouterr()
    run_all([spec], progress=False)
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"{spec.key}: model.zip is not the file its training wrote (truncated or replaced); "
        "training it again"
    ]
    assert spec.artifact(MODEL_FILE).read_text() == good and spec.is_done()
    run_all([spec], progress=False)
    assert capsys.readouterr().err == ""


def _trained_base(module, root):
    """A trained toy run whose record carries a sentinel wall time (12345 s), which no
    training of the toy writes: a copy of it is told from a run trained anew."""
    base = _spec(module, root)
    run_all([base], progress=False)
    record = json.loads((base.run_dir / TRAIN_RECORD).read_text())
    record["wall_seconds"] = 12345.0
    (base.run_dir / TRAIN_RECORD).write_text(json.dumps(record))
    return base


def test_a_run_done_in_the_reuse_folder_is_copied_not_trained(toy, tmp_path, monkeypatch):
    """A sweep point reuses its base folder's runs (REUSE_ENV): the same spec is copied with
    its record; another spec, or the same one under changed code, is trained."""
    folder, module = toy
    base = _trained_base(module, tmp_path / "base")
    monkeypatch.setenv(REUSE_ENV, str(tmp_path / "base"))
    same, other = _spec(module, tmp_path / "point"), _spec(module, tmp_path / "point", 4.0)
    other = dataclasses.replace(other, variant="other")
    run_all([same, other], progress=False)
    assert (same.run_dir / TRAIN_RECORD).read_bytes() == (base.run_dir / TRAIN_RECORD).read_bytes()
    assert same.is_done() and other.is_done()
    assert json.loads(other.artifact(MODEL_FILE).read_text()) == {"scaled": 8.0}
    (folder / "helpers.py").write_text(HELPERS.replace("SCALE = 2", "SCALE = 3"))
    fresh = _spec(module, tmp_path / "point2")
    run_all([fresh], progress=False)
    assert json.loads(fresh.artifact(MODEL_FILE).read_text()) == {"scaled": 3.0}


def test_a_copy_that_fails_leaves_nothing_and_the_run_is_trained(toy, tmp_path, monkeypatch):
    _, module = toy
    _trained_base(module, tmp_path / "base")

    def full_disk(src, dst, *args, **kwargs):
        Path(dst).mkdir(parents=True)
        (Path(dst) / "half-written").write_text("x")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(shutil, "copytree", full_disk)
    point = _spec(module, tmp_path / "point")
    assert not adopt(point, tmp_path / "base")
    assert [p for p in (tmp_path / "point").rglob("*") if p.is_file()] == []
    monkeypatch.setenv(REUSE_ENV, str(tmp_path / "base"))
    [record] = run_all([point], progress=False)
    assert point.is_done() and record["wall_seconds"] != 12345.0
    assert json.loads(point.artifact(MODEL_FILE).read_text()) == {"scaled": 2.0}


def _pipeline(module, root, value):
    collect = RunSpec("collect", 0, module.ToyParams(total_steps=4, value=value), root,
                      f"roughnav.papers.{TOY}.train:collect", artifacts=("data.json",))  # fmt: skip
    fit = RunSpec("fit", 0, module.ToyParams(total_steps=1, value=0.0), root,
                  f"roughnav.papers.{TOY}.train:fit", artifacts=("predictor.json",),
                  needs=(collect,))  # fmt: skip
    return collect, fit


def test_a_two_stage_pipeline_runs_upstream_first_and_follows_its_input(toy, tmp_path):
    _, module = toy
    collect, fit = _pipeline(module, tmp_path, 1.0)
    [record] = run_all([fit], progress=False)  # the stage it needs runs first, unasked
    assert collect.is_done() and fit.is_done()
    assert json.loads(fit.artifact("predictor.json").read_text()) == {"mean": 2.5}
    assert record["needs"]["collect/seed0"]["artifacts"] == collect.record()["artifacts"]
    mtime = fit.artifact("predictor.json").stat().st_mtime_ns
    run_all([fit], progress=False)  # up to date: nothing runs
    assert fit.artifact("predictor.json").stat().st_mtime_ns == mtime
    collect2, fit2 = _pipeline(module, tmp_path, 5.0)  # new data: the fit is stale too
    assert not fit2.is_done()
    run_all([fit2], progress=False)
    assert json.loads(fit2.artifact("predictor.json").read_text()) == {"mean": 6.5}
    assert collect2.is_done() and not collect.is_done()


def test_an_artifact_a_run_did_not_declare_is_refused(toy, tmp_path):
    _, module = toy
    spec = _spec(module, tmp_path)
    with pytest.raises(KeyError, match="no artifact"):
        spec.artifact("q_stats.csv")


@dataclass(frozen=True)
class _Params(TrainParams):
    net_arch: tuple[int, ...]
    stages: tuple[tuple[str, int], ...]
    gamma: float
    world: str | None = None


def test_typed_params_round_trip_through_train_json(tmp_path):
    params = _Params(total_steps=9, net_arch=(64, 64), stages=(("a", 4), ("b", 5)), gamma=0.9)
    data = params_to_json(params)
    assert data["stages"] == [["a", 4], ["b", 5]]
    assert params_from_json(_Params, data) == params
    (tmp_path / "train.json").write_text(json.dumps({"params": data}))
    assert load_params(tmp_path, _Params) == params
    gamma = data.pop("gamma")
    renamed = {**data, "discount": gamma}
    with pytest.raises(ValueError, match=r"missing: \['gamma'\], unknown: \['discount'\]"):
        params_from_json(_Params, renamed)


PARENT = """
import multiprocessing as mp, os, sys, time
from concurrent.futures import ProcessPoolExecutor
from roughnav.experiment import _init_worker

def busy(_):  # a trainer in the middle of its run: it is not reading the pool's pipe
    print(os.getpid(), flush=True)
    end = time.time() + 60
    while time.time() < end:
        pass

if __name__ == "__main__":
    pool = ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"), initializer=_init_worker,
                               initargs=(None,))
    pool.submit(busy, 0).result()
"""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as fh:  # a zombie has exited too
        return fh.read().split()[2] != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_training_workers_die_with_a_killed_parent(tmp_path):
    script = tmp_path / "parent.py"
    script.write_text(textwrap.dedent(PARENT))
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    worker = int(parent.stdout.readline())
    assert _alive(worker)
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.time() + 10
    while _alive(worker) and time.time() < deadline:
        time.sleep(0.1)
    assert not _alive(worker)
