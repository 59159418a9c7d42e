"""Reliability, tried as a hostile user would (issue 22): no open port, no orphaned worker, no
traceback for a malformed value, no folder called complete that is not, one grid a sweep name,
one writer a folder; and the runner's hygiene (no machine path in a result, the cost of a
result from scratch, a console without the kernel's shutdown noise)."""

import dataclasses
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping
from pathlib import Path

import nbformat
import pandas as pd
import pytest
from toy_paper import NOTEBOOK_ENV, ToyConfig, ToyPaper

from roughnav import registry, runner, sweep, sweep_merge
from roughnav.cli import main
from roughnav.config import ParameterError
from roughnav.paths import REPO_ROOT
from roughnav.results import write_metrics

TESTS = Path(__file__).parent
NOISE = (
    "Kernel is running over TCP without encryption",
    "--- Logging error ---",
    "I/O operation on closed file",
    "Task was destroyed but it is pending!",
    "KeyboardInterrupt caught in kernel",
)


def toy_paper() -> ToyPaper:
    return ToyPaper("toy", "A toy notebook", ToyConfig)


@pytest.fixture
def toy(monkeypatch):
    paper = toy_paper()
    monkeypatch.setitem(registry.REGISTRY, "toy", paper)
    return paper


def main_with_toy(argv):
    """``roughnav`` with the toy paper registered, for a command run in a subprocess."""
    registry.REGISTRY["toy"] = toy_paper()
    return main(argv)


def child_env(**extra: str) -> dict[str, str]:
    """The environment of a subprocess that imports this module (and its spawned workers)."""
    path = os.pathsep.join(filter(None, [str(TESTS), os.environ.get("PYTHONPATH")]))
    return {**os.environ, "PYTHONPATH": path, **extra}


def roughnav_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "roughnav", *args], capture_output=True, text=True, cwd=cwd
    )


def one_line_error(proc: subprocess.CompletedProcess, code: int, *needles: str) -> None:
    assert proc.returncode == code, proc.stdout + proc.stderr
    assert proc.stderr.startswith("roughnav: error: "), proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    for needle in needles:
        assert needle in proc.stderr


def notebook(path: Path, *code: str) -> Path:
    """A notebook with the book's parameters cell, then ``code`` cells."""
    nb = nbformat.v4.new_notebook()
    params = 'profile = "smoke"\nseeds = None\noverrides = {}\nout_dir = "."'
    nb.cells = [nbformat.v4.new_code_cell(params, metadata={"tags": ["parameters"]})]
    nb.cells += [nbformat.v4.new_code_cell(c) for c in code]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)
    return path


def fake_executor(calls, agents=()):
    """Writes what a notebook would (its notebook, metrics, the named agents trained)."""

    def execute(job, out_dir, progress):
        calls.append(out_dir)
        (out_dir / f"{job.paper.paper_id}.ipynb").write_text("{}")
        write_metrics(out_dir, {"score": 1.0}, "score")
        for key, seconds, *interval in agents:
            run_dir = out_dir / "agents" / key
            run_dir.mkdir(parents=True, exist_ok=True)
            (run_dir / "model.zip").write_text(f"weights of {key}")
            record = {"wall_seconds": seconds}
            if interval:
                record["started_unix"], record["finished_unix"] = interval
            (run_dir / "train.json").write_text(json.dumps(record))

    return execute


def quiet(jobs, **kwargs):
    return runner.reproduce(jobs, echo=lambda s: None, **kwargs)


@pytest.fixture
def job(tmp_path):
    return runner.plan(["ddpg_mapless"], "smoke", results_dir=tmp_path / "results")[0]


# --- 1. a local Ray instance listens on 127.0.0.1 only -----------------------------------------

LISTENING = """
import json, os, psutil
from roughnav import sweep

def listening():
    addresses = set()
    for proc in [psutil.Process(), *psutil.Process().children(recursive=True)]:
        try:
            connections = proc.net_connections(kind="inet")
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
        addresses |= {(c.laddr.ip, c.laddr.port) for c in connections
                      if c.status == psutil.CONN_LISTEN}
    return sorted(addresses)

with sweep.ray_pool(sweep.Options(backend="ray", jobs=1), 1):
    import ray  # imported by the sweep, as it does, before the instance starts
    assert ray.get(ray.remote(lambda: os.getpid()).remote()) != os.getpid()  # a worker is up
    print(json.dumps(listening()))
"""


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="needs the cluster extra")
def test_a_local_ray_instance_listens_on_loopback_only():
    pytest.importorskip("psutil")
    proc = subprocess.run(
        [sys.executable, "-c", LISTENING], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    listening = json.loads(proc.stdout.strip().splitlines()[-1])
    assert len(listening) >= 3  # the GCS, the raylet, the worker (at least)
    exposed = [a for a in listening if a[0] not in ("127.0.0.1", "::ffff:127.0.0.1", "::1")]
    assert exposed == [], f"listening beyond the loopback interface: {exposed}"


# --- 2. a killed sweep takes its workers and their kernels with it -----------------------------


def kernels_under(proc) -> list:
    """The ipykernel processes under ``proc``."""
    psutil = pytest.importorskip("psutil")
    kernels = []
    for p in proc.children(recursive=True):
        try:
            if "ipykernel" in " ".join(p.cmdline()):
                kernels.append(p)
        except psutil.Error:
            pass
    return kernels


def test_a_killed_sweep_takes_its_workers_and_their_kernels_with_it(tmp_path):
    psutil = pytest.importorskip("psutil")
    sleepy = notebook(tmp_path / "sleepy.ipynb", "import time\ntime.sleep(600)")
    code = "import sys, test_reliability; sys.exit(test_reliability.main_with_toy(sys.argv[1:]))"
    parent = subprocess.Popen(
        [sys.executable, "-c", code, "sweep", "toy", "--profile", "smoke", "--grid",
         "seed=0..1", "--jobs", "2", "--results-dir", str(tmp_path / "results"),
         "--no-progress"],
        env=child_env(**{NOTEBOOK_ENV: str(sleepy)}),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )  # fmt: skip
    tree = psutil.Process(parent.pid)
    descendants = []
    try:
        deadline = time.monotonic() + 180
        while len(kernels_under(tree)) < 2:  # both points busy in their notebook
            assert parent.poll() is None and time.monotonic() < deadline, "no kernels started"
            time.sleep(0.5)
        time.sleep(1.0)  # the kernels' parent pollers are running
        descendants = tree.children(recursive=True)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        _, alive = psutil.wait_procs(descendants, timeout=10)
        assert alive == [], f"outlived the killed sweep: {[p.cmdline()[:3] for p in alive]}"
    finally:
        for p in [*descendants, tree]:
            try:
                p.kill()
            except psutil.Error:
                pass


# --- 4. malformed values: one line, exit code 2 (1 for the environment), nothing written -------


def test_a_value_that_is_not_yaml_is_one_line_naming_it(tmp_path):
    results = tmp_path / "results"
    proc = roughnav_cli("reproduce", "--results-dir", str(results), "-p", "gamma=[1,")
    one_line_error(proc, 2, "gamma: '[1,' is not a value")
    assert not results.exists()


# --- 3. fields that are not budgets: a range or choices, checked before any work ------------


@pytest.mark.parametrize(
    ("value", "needle"),
    [
        ("batch_size=0", "batch_size: must be in [1, inf), got 0"),
        ("learning_rate=-1e-3", "learning_rate: must be in (0, 1]"),
        ("learning_rate=.nan", "learning_rate: must be a finite number"),
        ("buffer_size=0", "buffer_size: must be in [1, inf)"),
        ("net_arch=[]", "net_arch: needs at least one item"),
        ("train_freq=0", "train_freq: must be in [1, inf)"),
    ],
)
def test_a_value_outside_its_range_is_one_line_and_keeps_the_good_results(tmp_path, value, needle):
    results = tmp_path / "results"
    good = results / "dqn_object_search" / "smoke"
    good.mkdir(parents=True)
    (good / "metrics.json").write_text('{"goals_ddqn": 56.0}\n')
    proc = roughnav_cli("reproduce", "--papers", "dqn_object_search", "--profile", "smoke",
                        "--results-dir", str(results), "-p", value)  # fmt: skip
    one_line_error(proc, 2, needle)
    assert sorted(p.name for p in good.iterdir()) == ["metrics.json"]
    assert (good / "metrics.json").read_text() == '{"goals_ddqn": 56.0}\n'


def test_a_seed_outside_what_the_generators_take_is_one_line(tmp_path):
    results = tmp_path / "results"
    proc = roughnav_cli("reproduce", "--papers", "dqn_object_search", "--profile", "smoke",
                        "--results-dir", str(results), "--seeds", str(2**32))  # fmt: skip
    one_line_error(proc, 2, "seeds: must be in [0, 4294967296), got 4294967296")
    assert not results.exists()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("sweeps:\n  g:\n    grid: 5\n", "sweep 'g' needs a 'grid' mapping NAME: VALUES, got 5"),
        ("sweeps:\n  g:\n    grid: [gamma]\n", "got ['gamma']"),
        ("sweeps:\n  g:\n    grid: {gamma: [0.9}\n", "is not valid YAML (line 3)"),
        ("sweeps:\n  g:\n    grid: {gamma: [0.9]}\n    profile: [quick]\n", "profile: unknown"),
    ],
)
def test_a_malformed_sweep_file_is_one_line_naming_it(tmp_path, text, needle):
    path = tmp_path / "bad.sweeps.yaml"
    path.write_text(text)
    results = tmp_path / "results"
    proc = roughnav_cli("sweep", "ddpg_mapless", "--file", str(path), "--name", "g",
                        "--results-dir", str(results))  # fmt: skip
    one_line_error(proc, 2, needle)
    assert not results.exists()


def test_a_grid_that_is_not_a_mapping_is_a_parameter_error():
    for grid in (5, ["gamma"], "gamma"):
        with pytest.raises(ParameterError, match="expected a mapping of names to values"):
            sweep.check_grid(grid)


def unwritable(tmp_path: Path) -> Path:
    """A results folder this process cannot create, as root too (sysfs refuses everyone)."""
    if os.geteuid() == 0:
        return Path("/sys/roughnav-reliability-test/results")
    locked = tmp_path / "read-only"
    locked.mkdir()
    locked.chmod(0o500)
    return locked / "results"


@pytest.mark.parametrize("command", ["reproduce", "sweep"])
def test_an_unwritable_results_folder_is_one_line_exit_1(tmp_path, command):
    results = unwritable(tmp_path)
    args = ["--papers", "ddpg_mapless"] if command == "reproduce" else ["ddpg_mapless", "--grid",
                                                                         "seed=0"]  # fmt: skip
    proc = roughnav_cli(command, *args, "--profile", "smoke", "--results-dir", str(results))
    one_line_error(proc, 1, str(results.parent))
    assert not results.exists()


# --- 5. complete means every file its run recorded is there, unchanged --------------------------


@pytest.mark.parametrize(
    "damage",
    ["delete metrics.json", "delete the notebook", "delete agents/", "change a model"],
)
def test_a_folder_missing_or_changing_a_recorded_file_is_not_complete(job, damage):
    calls = []
    execute = fake_executor(calls, agents=[("curriculum/seed0", 60.0)])
    quiet([job], executor=execute)
    record = json.loads((job.out_dir / "run.json").read_text())
    assert set(record["files"]) == {
        "ddpg_mapless.ipynb",
        "metrics.json",
        "agents/curriculum/seed0/model.zip",
        "agents/curriculum/seed0/train.json",
    }
    assert runner.folder_status(job) == "complete"
    if damage == "delete metrics.json":
        (job.out_dir / "metrics.json").unlink()
    elif damage == "delete the notebook":
        (job.out_dir / "ddpg_mapless.ipynb").unlink()
    elif damage == "delete agents/":
        for path in sorted((job.out_dir / "agents").rglob("*"), reverse=True):
            path.unlink() if path.is_file() else path.rmdir()
        (job.out_dir / "agents").rmdir()
    else:
        (job.out_dir / "agents/curriculum/seed0/model.zip").write_text("other weights")
    assert runner.folder_status(job) == "stale"
    assert runner.folder_problem(job)
    [again] = quiet([job], executor=execute)
    assert again.status == "done" and len(calls) == 2
    assert runner.folder_status(job) == "complete"


def test_a_folder_recorded_without_a_manifest_is_not_complete(job):
    quiet([job], executor=fake_executor([]))
    record = json.loads((job.out_dir / "run.json").read_text())
    del record["files"]  # as run.json was written before manifests
    (job.out_dir / "run.json").write_text(json.dumps(record))
    assert runner.folder_status(job) == "stale"
    assert "lists no files" in runner.folder_problem(job)


def test_list_verifies_the_files(job, capsys):
    quiet([job], executor=fake_executor([]))
    assert main(["list", "--results-dir", str(job.results_dir)]) == 0
    assert "smoke: complete" in capsys.readouterr().out
    (job.out_dir / "metrics.json").unlink()
    assert main(["list", "--results-dir", str(job.results_dir)]) == 0
    assert "smoke: stale" in capsys.readouterr().out


# --- 7. a sweep name keeps one grid; a merge writes its outputs together ------------------------


def toy_sweep(grid, results_dir, **options):
    definition, opts = sweep.resolve("toy", grid=grid, name="g", profile="smoke",
                                     results_dir=results_dir, **options)  # fmt: skip
    return definition, opts, definition.jobs()


def score_executor(job, out_dir, progress):
    point = job.sweep["parameters"]
    write_metrics(out_dir, {"score": point["gamma"] + point.get("seed", 0)}, "score")


def test_a_sweep_name_run_with_another_grid_is_refused_unless_forced(toy, tmp_path, capsys):
    definition, _, jobs = toy_sweep(["gamma=0.9,0.99"], tmp_path)
    sweep.write_manifest(definition, jobs, ["test"])
    before = (definition.folder / "sweep.json").read_text()
    code = main(["sweep", "toy", "--profile", "smoke", "--name", "g", "--grid", "gamma=0.5",
                 "--results-dir", str(tmp_path), "--no-progress"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "name: sweep 'g' has run with grid" in err and "--force" in err
    assert (definition.folder / "sweep.json").read_text() == before
    assert [p.name for p in definition.folder.iterdir()] == ["sweep.json"]  # nothing else

    other, options, other_jobs = toy_sweep(["gamma=0.5"], tmp_path, jobs=1)
    sweep.check_name(definition)  # the same grid again is fine
    with pytest.raises(ParameterError, match="has run with grid"):
        sweep.run(other, other_jobs, options, progress=False, executor=score_executor)
    outcomes = sweep.run(other, other_jobs, options, force=True, progress=False,
                         executor=score_executor, echo=lambda s: None)  # fmt: skip
    assert [o.status for o in outcomes] == ["done"]
    assert json.loads((definition.folder / "sweep.json").read_text())["grid"] == {"gamma": [0.5]}


def test_an_empty_merge_removes_the_stale_table_and_figures(toy, tmp_path):
    definition, options, jobs = toy_sweep(["gamma=0.9,0.99"], tmp_path, jobs=1)
    sweep.run(definition, jobs, options, progress=False, executor=score_executor,
              echo=lambda s: None)  # fmt: skip
    _, written = sweep_merge.write_merged(toy, "smoke", "g", tmp_path)
    names = {p.name for p in written}
    assert {"merged.csv", "aggregated.csv", "sweep.png"} <= names
    assert all(p.parent == definition.folder and p.exists() for p in written)
    assert (definition.folder / "sweep.svg").exists()

    for job in jobs:  # no point complete any more
        (job.out_dir / "run.json").unlink()
    merged, written = sweep_merge.write_merged(toy, "smoke", "g", tmp_path)
    assert merged.empty and [p.name for p in written] == ["merged.csv"]
    left = sorted(p.name for p in definition.folder.iterdir() if p.is_file())
    assert left == ["merged.csv", "merged.md", "sweep.json"]
    assert pd.read_csv(definition.folder / "merged.csv").empty


def broken_plotter(merged, aggregated, out_dir):
    (Path(out_dir) / "half.png").write_text("half a figure")
    raise RuntimeError("the plotter broke")


def test_a_failed_merge_leaves_the_previous_outputs_as_they_were(toy, tmp_path, monkeypatch):
    definition, options, jobs = toy_sweep(["gamma=0.9,0.99"], tmp_path, jobs=1)
    sweep.run(definition, jobs, options, progress=False, executor=score_executor,
              echo=lambda s: None)  # fmt: skip
    sweep_merge.write_merged(toy, "smoke", "g", tmp_path)
    before = {p.name: p.read_bytes() for p in definition.folder.iterdir() if p.is_file()}
    (jobs[0].out_dir / "metrics.json").write_text(json.dumps(
        {"headline": {"name": "score", "value": 5.0}, "metrics": {"score": 5.0}}))  # fmt: skip
    broken = dataclasses.replace(toy, sweep_plotter=f"{__name__}:broken_plotter")
    with pytest.raises(RuntimeError, match="the plotter broke"):
        sweep_merge.write_merged(broken, "smoke", "g", tmp_path)
    after = {p.name: p.read_bytes() for p in definition.folder.iterdir() if p.is_file()}
    assert after == before
    assert not list(definition.folder.glob(".merge.tmp-*"))


# --- 8. one writer a folder ---------------------------------------------------------------------

HOLDER = """
import sys, time
from pathlib import Path
from roughnav import runner
folder, started, stop = (Path(a) for a in sys.argv[1:4])
def slow(job, out_dir, progress):
    started.write_text("started")
    deadline = time.monotonic() + 120
    while not stop.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    (out_dir / "metrics.json").write_text("{}")
[job] = runner.plan(["ddpg_mapless"], "smoke", results_dir=folder)
[outcome] = runner.reproduce([job], executor=slow, echo=lambda s: None)
sys.exit(0 if outcome.status == "done" else 3)
"""


def wait_for(path: Path, proc: subprocess.Popen, seconds: float = 60.0) -> None:
    deadline = time.monotonic() + seconds
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"{path} never came"
        time.sleep(0.1)


def test_a_second_reproduce_of_a_folder_being_written_is_refused(tmp_path):
    results, started, stop = tmp_path / "results", tmp_path / "started", tmp_path / "stop"
    first = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(results), str(started), str(stop)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_for(started, first)
        second = roughnav_cli("reproduce", "--papers", "ddpg_mapless", "--profile", "smoke",
                              "--force", "--results-dir", str(results))  # fmt: skip
        one_line_error(second, 1, "is being written by another roughnav run", str(first.pid))
        assert sorted(p.name for p in (results / "ddpg_mapless").iterdir()) == [
            ".smoke.lock",
            f".smoke.tmp-{first.pid}",
        ]  # the second run touched nothing of the first's
    finally:
        stop.write_text("stop")
        out, err = first.communicate(timeout=120)
    assert first.returncode == 0, out + err
    assert json.loads((results / "ddpg_mapless/smoke/run.json").read_text())["status"]
    assert not (results / "ddpg_mapless/.smoke.lock").exists()  # the last holder removed it


def test_a_sweep_is_refused_while_another_writes_it(toy, tmp_path):
    definition, options, jobs = toy_sweep(["gamma=0.9"], tmp_path, jobs=1)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom pathlib import Path\n"
         "from roughnav import sweep\nwith sweep.sweep_lock(Path(sys.argv[1])):\n"
         "    Path(sys.argv[2]).write_text('held'); time.sleep(60)",
         str(definition.folder), str(tmp_path / "held")],
    )  # fmt: skip
    try:
        wait_for(tmp_path / "held", holder)
        with pytest.raises(runner.FolderBusy, match=f"pid {holder.pid}"):
            sweep.run(definition, jobs, options, progress=False, executor=score_executor)
        assert not (definition.folder / "sweep.json").exists()
        # the sweep holds its profile folder shared: a run of the notebook waits for none of it
        [profile_job] = runner.plan(["toy"], "smoke", results_dir=tmp_path)
        with pytest.raises(runner.FolderBusy, match="a sweep"):
            quiet([profile_job], executor=fake_executor([]))
    finally:
        holder.kill()
        holder.wait()


def test_a_lock_is_reentrant_in_its_process_and_released_by_a_kill(tmp_path):
    folder = tmp_path / "a" / "smoke"
    with runner.folder_lock(folder), runner.folder_lock(folder):
        assert runner.lock_file(folder).read_text().strip() == str(os.getpid())
    assert not runner.lock_file(folder).exists()
    held = tmp_path / "held"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom pathlib import Path\n"
         "from roughnav import runner\nwith runner.folder_lock(Path(sys.argv[1])):\n"
         "    Path(sys.argv[2]).write_text('held'); time.sleep(60)", str(folder), str(held)],
    )  # fmt: skip
    wait_for(held, holder)
    with pytest.raises(runner.FolderBusy):
        with runner.folder_lock(folder):
            pass
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    with runner.folder_lock(folder):  # the kernel dropped the dead holder's lock
        pass


# --- issue 17: no machine path, the cost from scratch, a clean console --------------------------


def strings(value):
    if isinstance(value, str):
        yield value
    elif isinstance(value, Mapping):
        for k, v in value.items():
            yield from strings(k)
            yield from strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from strings(v)


def test_run_json_names_no_path_of_this_machine(job):
    command = [str(REPO_ROOT / ".venv/bin/roughnav"), "reproduce", "--results-dir",
               str(job.results_dir), f"--results-dir={job.results_dir}"]  # fmt: skip
    quiet([job], executor=fake_executor([]), command=command)
    record = json.loads((job.out_dir / "run.json").read_text())
    assert record["command"][:2] == ["roughnav", "reproduce"]
    absolute = [s for s in strings(record) if os.path.isabs(s) or str(REPO_ROOT) in s]
    assert absolute == []
    assert runner.portable(REPO_ROOT / "results" / "x") == "results/x"
    assert runner.portable_command(["/x/roughnav/__main__.py", "list"]) == ["roughnav", "list"]


def test_from_scratch_seconds_add_the_training_of_every_agent_reused(job):
    quiet([job], executor=fake_executor([], agents=[("a/seed0", 100.0), ("a/seed1", 40.0)]))
    first = json.loads((job.out_dir / "run.json").read_text())
    assert first["reused_agents"] == 0
    assert first["from_scratch_seconds"] == first["wall_seconds"]
    # the next run reuses seed0 and seed1, and trains seed2 (its time is in its wall time)
    quiet([job], executor=fake_executor([], agents=[("a/seed2", 7.0)]), force=True)
    second = json.loads((job.out_dir / "run.json").read_text())
    assert second["reused_agents"] == 2
    assert second["from_scratch_seconds"] == pytest.approx(second["wall_seconds"] + 140.0, abs=0.02)
    # retraining seed0 rewrites its record: it is this run's work, not a reused agent's
    quiet([job], executor=fake_executor([], agents=[("a/seed0", 90.0)]), force=True)
    third = json.loads((job.out_dir / "run.json").read_text())
    assert third["reused_agents"] == 2  # seed1 and seed2
    assert third["from_scratch_seconds"] == pytest.approx(third["wall_seconds"] + 47.0, abs=0.02)


def test_training_seconds_count_side_by_side_runs_once():
    runs = [
        {"wall_seconds": 10.0, "started_unix": 100.0, "finished_unix": 110.0},
        {"wall_seconds": 10.0, "started_unix": 105.0, "finished_unix": 115.0},  # overlaps: +5
        {"wall_seconds": 2.0, "started_unix": 106.0, "finished_unix": 108.0},  # inside: +0
        {"wall_seconds": 5.0, "started_unix": 200.0, "finished_unix": 205.0},  # apart: +5
        {"wall_seconds": 7.0},  # recorded before the timestamps: counted whole
    ]
    assert runner.training_seconds(runs) == pytest.approx(15.0 + 5.0 + 7.0)
    assert runner.training_seconds([]) == 0.0


def test_from_scratch_seconds_count_agents_trained_side_by_side_once(job):
    agents = [("a/seed0", 100.0, 1000.0, 1100.0), ("a/seed1", 90.0, 1005.0, 1095.0),
              ("a/seed2", 50.0, 1100.0, 1150.0)]  # fmt: skip
    quiet([job], executor=fake_executor([], agents=agents))
    quiet([job], executor=fake_executor([]), force=True)
    record = json.loads((job.out_dir / "run.json").read_text())
    assert record["reused_agents"] == 3
    assert record["from_scratch_seconds"] == pytest.approx(record["wall_seconds"] + 150.0, abs=0.02)


def test_a_sweep_point_reuses_its_base_folders_agents_and_counts_their_time(job):
    """The kernel of a sweep point sees REUSE_ENV naming the base folder's agents/ (a plain
    run does not); an agent it adopts from there (its train.json the base's) counts as reused."""
    quiet([job], executor=fake_executor([], agents=[("a/seed0", 100.0), ("a/seed1", 40.0)]))
    point = dataclasses.replace(job, folder=job.out_dir / "sweeps" / "s" / "p", sweep={"name": "s"})
    seen = []

    def adopting(job, out_dir, progress):
        seen.append(os.environ.get(runner.REUSE_ENV))
        shutil.copytree(Path(seen[-1]) / "a" / "seed0", out_dir / "agents" / "a" / "seed0")
        fake_executor([], agents=[("a/seed1", 9.0)])(job, out_dir, progress)  # trained anew

    quiet([point], executor=adopting)
    assert seen == [str((job.out_dir / "agents").resolve())]
    record = json.loads((point.out_dir / "run.json").read_text())
    assert record["reused_agents"] == 1
    assert record["from_scratch_seconds"] == pytest.approx(record["wall_seconds"] + 100.0, abs=0.02)
    quiet([job], executor=lambda job, out, progress: seen.append(os.environ.get(runner.REUSE_ENV))
          or fake_executor([])(job, out, progress), force=True)  # fmt: skip
    assert seen[-1] is None


def test_a_notebook_runs_in_its_folder_with_portable_paths_and_a_quiet_console(
    toy, tmp_path, capfd
):  # fmt: skip
    [job] = runner.plan(["toy"], "smoke", overrides={"gamma": 0.5}, results_dir=tmp_path)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    stale = Path(tempfile.mkdtemp(prefix="roughnav-kernel-", suffix=f"-{dead}"))  # a killed run's
    mine = f"roughnav-kernel-*-{os.getpid()}"  # not another pytest-xdist worker's kernels
    sockets = set(Path(tempfile.gettempdir()).glob(mine))
    [outcome] = runner.reproduce([job], progress=False, command=["roughnav", "reproduce"])
    assert outcome.status == "done", outcome.error
    err = capfd.readouterr().err
    assert [n for n in NOISE if n in err] == [], err
    nb = nbformat.read(job.out_dir / "toy.ipynb", as_version=4)
    meta = nb.metadata["papermill"]
    assert meta["parameters"]["out_dir"] == "."
    assert meta["input_path"] == runner.portable(job.paper.notebook)
    assert meta["output_path"] == runner.portable(job.out_dir / "toy.ipynb")
    assert not any(os.path.isabs(s) for s in strings(dict(meta)))
    [injected] = [c for c in nb.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert 'out_dir = "."' in injected.source
    assert json.loads((job.out_dir / "metrics.json").read_text())["metrics"]["score"] == 5.0
    assert set(Path(tempfile.gettempdir()).glob(mine)) <= sockets  # removed
    assert not stale.exists()


def test_the_kernel_noise_filter_drops_the_shutdown_noise_and_keeps_the_rest():
    stderr = [
        "[IPKernelApp] WARNING | Kernel is running over TCP without encryption. ...\n",
        "a warning that means something\n",
        "[IPKernelApp] ERROR | KeyboardInterrupt caught in kernel.\n",
        "Task was destroyed but it is pending!\n",
        "task: <Task pending name='Task-60' coro=<Kernel.dispatch_control() running>>\n",
        "--- Logging error ---\n",
        "Traceback (most recent call last):\n",
        '  File "logging/__init__.py", line 1113, in emit\n',
        "ValueError: I/O operation on closed file.\n",
        "Call stack:\n",
        "Message: 'bye'\n",
        "Arguments: ()\n",
        "Fatal Python error: Segmentation fault\n",
    ]
    assert list(runner.kernel_noise_filter(stderr)) == [
        "a warning that means something\n",
        "Fatal Python error: Segmentation fault\n",
    ]
