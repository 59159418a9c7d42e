"""Sweeps: grids, point folders, validation first, local and Ray backends, resuming, merging."""

import dataclasses
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from toy_paper import ToyConfig, ToyPaper

from roughnav import registry, runner, sweep, sweep_merge
from roughnav.cli import main
from roughnav.config import ParameterError
from roughnav.evaluation import aggregate
from roughnav.papers.dqn_object_search import analysis as dqn_analysis
from roughnav.results import defaults_of, points_apart, write_metrics

CALLS = "SWEEP_TEST_CALLS"


@pytest.fixture
def toy(monkeypatch):
    paper = ToyPaper("sweep_toy", "A toy notebook", ToyConfig)
    monkeypatch.setitem(registry.REGISTRY, "sweep_toy", paper)
    return paper


def define(grid, results_dir, **options):
    definition, opts = sweep.resolve(
        "sweep_toy", grid=grid, profile="smoke", results_dir=results_dir, **options
    )
    return definition, opts, definition.jobs()


def quiet(*args, **kwargs):
    return sweep.run(*args, progress=False, echo=lambda s: None, **kwargs)


# Executors run in the pool's spawned workers, which import this module to unpickle them.


def counting_executor(job, out_dir, progress):
    """Write what a notebook would, and note the point in the file named by $SWEEP_TEST_CALLS."""
    with open(os.environ[CALLS], "a") as fh:
        fh.write(job.sweep["point"] + "\n")
    point = job.sweep["parameters"]
    write_metrics(out_dir, {"score": point["gamma"] + point["seed"]}, "score")


def dying_executor(job, out_dir, progress):
    """Like a worker killed mid-sweep: the third point takes its process down with it."""
    if job.sweep["point"] == "gamma=0.95,seed=0":
        (out_dir / "partial.png").write_text("half")
        os._exit(1)
    counting_executor(job, out_dir, progress)


def calls(path):
    return path.read_text().split() if path.exists() else []


# --- grids and points -------------------------------------------------------------------------


def test_grid_takes_lists_of_yaml_values_and_inclusive_ranges():
    grid = sweep.parse_grid(["seed=0..3", "gamma=0.9, 0.99", "world=unseen1", "flag=true,false"])
    assert grid == {
        "seed": (0, 1, 2, 3),
        "gamma": (0.9, 0.99),
        "world": ("unseen1",),
        "flag": (True, False),
    }
    assert sweep.parse_grid(["x=-1..1"])["x"] == (-1, 0, 1)
    assert sweep.check_grid({"gamma": [0.9, 0.99], "seed": "0..1", "n": 5}) == {
        "gamma": (0.9, 0.99),
        "seed": (0, 1),
        "n": (5,),
    }


@pytest.mark.parametrize(
    "items",
    [
        ["gamma"],
        ["=0.9"],
        ["gamma="],
        ["gamma=0.9,,0.99"],
        ["gamma=[0.9"],
        ["seed=3..1"],
        ["seed=0.5"],
        ["seed=-1,0"],
        ["seeds=0,1"],
        ["gamma=0.9,0.9"],
        ["gamma=0.9", "gamma=0.99"],
        ["my-param=1"],
        [],
    ],
)
def test_bad_grid_syntax_is_a_parameter_error(items):
    with pytest.raises(ParameterError) as exc:
        sweep.parse_grid(items)
    assert exc.value.parameter in ("grid", "seed")


def test_points_are_the_cartesian_product_with_readable_safe_names():
    points = sweep.grid_points({"seed": (0, 1), "gamma": (0.9, 0.99), "flag": (True,)})
    assert len(points) == 4
    names = [sweep.point_name(p) for p in points]
    assert names == [
        "flag=true,gamma=0.9,seed=0",
        "flag=true,gamma=0.9,seed=1",
        "flag=true,gamma=0.99,seed=0",
        "flag=true,gamma=0.99,seed=1",
    ]
    assert sweep.point_name({"world": "a/b c", "seed": 3}) == "world=a_b_c,seed=3"
    assert sweep.point_name({"lr": 1e-05, "x": None}) == "lr=1e-05,x=null"


def test_points_whose_names_collide_are_refused(toy, tmp_path):
    with pytest.raises(ParameterError, match="both make the folder name"):
        define(["label=a/b,a_b"], tmp_path)


# --- validation before any work ---------------------------------------------------------------


def test_a_number_yaml_reads_as_a_string_is_recorded_as_the_number(toy, tmp_path):
    _, _, jobs = define(["gamma=1e-3,0.5"], tmp_path)
    assert [j.sweep["parameters"]["gamma"] for j in jobs] == [0.001, 0.5]
    assert [j.out_dir.name for j in jobs] == ["gamma=0.001", "gamma=0.5"]
    with pytest.raises(ParameterError, match=r"both make the folder name 'gamma=0\.001'"):
        define(["gamma=1e-3,0.001"], tmp_path)


def test_a_seed_the_generators_cannot_take_is_refused_by_the_grid(toy, tmp_path):
    with pytest.raises(ParameterError, match=r"^seed: seeds must be integers in \[0, 4294967296\)"):
        define([f"seed=0,{2**32}"], tmp_path)


def test_every_point_is_validated_before_anything_is_written(toy, tmp_path):
    with pytest.raises(ParameterError) as exc:
        define(["gamma=0.9,abc", "seed=0..1"], tmp_path)
    assert exc.value.parameter == "gamma" and "expected a number" in str(exc.value)
    with pytest.raises(ParameterError, match="gama: unknown parameter; allowed:"):
        define(["gama=0.9"], tmp_path)
    with pytest.raises(ParameterError, match="backend: unknown backend 'slurm'"):
        define(["gamma=0.9"], tmp_path, backend="slurm")
    with pytest.raises(ParameterError, match="jobs: must be a positive integer"):
        define(["gamma=0.9"], tmp_path, jobs=0)
    with pytest.raises(ParameterError, match="address: is a Ray setting"):
        define(["gamma=0.9"], tmp_path, address="head:6379")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grid", "gamma=0.9,1.5"], "gamma: must be in (0, 1)"),
        (["--grid", "gama=0.9"], "gama: unknown parameter; allowed:"),
        (["--grid", "seed=0..x"], "seed: seeds must be integers in [0, 4294967296)"),
        (["--grid", "seed=0,1", "--backend", "nope"], "backend: unknown backend 'nope'; allowed"),
        (["--name", "nope"], "name: unknown sweep 'nope'; allowed:"),
    ],
)
def test_cli_bad_sweeps_exit_2_in_one_line_and_write_nothing(tmp_path, args, message):
    results = tmp_path / "results"
    proc = subprocess.run(
        [sys.executable, "-m", "roughnav", "sweep", "ddpg_mapless", "--profile", "smoke",
         "--results-dir", str(results), *args],
        capture_output=True,
        text=True,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("roughnav: error: ") and message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not results.exists()


# --- sweep files ------------------------------------------------------------------------------


def test_named_sweeps_come_from_the_sweep_file_and_the_command_line_overrides(toy, tmp_path):
    path = tmp_path / "sweep_toy.sweeps.yaml"
    path.write_text(
        "sweeps:\n"
        "  gamma:\n"
        "    profile: quick\n"
        "    grid: {gamma: [0.9, 0.95, 0.99], seed: 0..1}\n"
        "    jobs: 2\n"
    )
    definition, options = sweep.resolve("sweep_toy", name="gamma", file=path)
    assert definition.profile == "quick" and options.jobs == 2 and options.backend == "local"
    assert definition.grid == {"gamma": (0.9, 0.95, 0.99), "seed": (0, 1)}
    assert len(definition.jobs()) == 6
    assert definition.folder == sweep.RESULTS_DIR / "sweep_toy/quick/sweeps/gamma"
    definition, options = sweep.resolve(
        "sweep_toy", name="gamma", file=path, profile="smoke", jobs=1, grid=["seed=0..2"]
    )
    assert definition.profile == "smoke" and options.jobs == 1
    assert definition.grid == {"seed": (0, 1, 2)}
    with pytest.raises(ParameterError, match="name: unknown sweep 'nope'; allowed: gamma"):
        sweep.resolve("sweep_toy", name="nope", file=path)
    path.write_text("sweeps:\n  g:\n    grid: {gamma: [0.9]}\n    gpus: 1\n")
    with pytest.raises(ParameterError, match=r"'gpus'.*allowed: profile, grid"):
        sweep.resolve("sweep_toy", name="g", file=path)


@pytest.mark.parametrize("paper_id", list(registry.REGISTRY))
def test_committed_sweep_files_define_valid_sweeps(paper_id):
    for name in sweep.file_sweeps(sweep.sweep_file(paper_id)):
        definition, _ = sweep.resolve(paper_id, name=name)
        assert definition.jobs()


# --- running: local and Ray backends, failures, resuming --------------------------------------


def test_local_sweep_of_a_notebook_writes_points_then_merges_and_resumes(toy, tmp_path):
    definition, options, jobs = define(["gamma=0.9,0.99", "seed=0..1"], tmp_path, jobs=2)
    outcomes = quiet(definition, jobs, options)
    assert [o.status for o in outcomes] == ["done"] * 4, [o.error for o in outcomes]
    folder = tmp_path / "sweep_toy/smoke/sweeps/gamma-seed"
    assert sorted(p.name for p in folder.iterdir()) == [
        "gamma=0.9,seed=0",
        "gamma=0.9,seed=1",
        "gamma=0.99,seed=0",
        "gamma=0.99,seed=1",
        "sweep.json",
    ]
    record = json.loads((folder / "gamma=0.99,seed=1/run.json").read_text())
    assert record["status"] == "complete"
    assert record["sweep"] == {
        "name": "gamma-seed",
        "point": "gamma=0.99,seed=1",
        "parameters": {"gamma": 0.99, "seed": 1},
    }
    assert record["seeds"] == [1] and record["parameters"]["gamma"] == 0.99
    assert record["device"] in ("cpu", "cuda")
    assert (folder / "gamma=0.99,seed=1/sweep_toy.ipynb").exists()

    merged, written = sweep_merge.write_merged(toy, "smoke", "gamma-seed", tmp_path)
    assert list(merged.columns) == ["gamma", "seed", "metric", "value"]
    assert len(merged) == 4 * 3 and set(merged["metric"]) == {"score", "half", "processes"}
    score = merged[merged["metric"] == "score"].set_index(["gamma", "seed"])["value"]
    assert score[(0.99, 1)] == pytest.approx(10.9)
    # two points at once on this machine's CPUs: each gets its share of training processes
    processes = merged.loc[merged["metric"] == "processes", "value"]
    assert set(processes) == {max(1, (os.cpu_count() or 1) // 2)}
    assert {p.name for p in written} >= {"merged.csv", "aggregated.csv", "sweep.png"}
    aggregated = pd.read_csv(folder / "aggregated.csv")
    assert list(aggregated.columns) == ["gamma", "metric", "iqm", "ci_low", "ci_high", "n_seeds"]
    assert len(aggregated) == 2 * 3 and set(aggregated["n_seeds"]) == {2}
    row = aggregated[(aggregated["gamma"] == 0.9) & (aggregated["metric"] == "score")].iloc[0]
    assert row["ci_low"] <= row["iqm"] <= row["ci_high"] and row["iqm"] == pytest.approx(9.5)
    pd.testing.assert_frame_equal(
        sweep_merge.load_merged("sweep_toy", "smoke", "gamma-seed", tmp_path), merged
    )

    again = quiet(definition, jobs, options)
    assert [o.status for o in again] == ["skipped"] * 4
    assert again[3].headline["value"] == pytest.approx(10.9)


def test_a_failed_point_names_its_cell_keeps_its_notebook_and_exits_1(toy, tmp_path, capsys):
    code = main(
        ["sweep", "sweep_toy", "--profile", "smoke", "--grid", "explode=false,true", "--jobs",
         "2", "--results-dir", str(tmp_path), "--no-progress"]
    )  # fmt: skip
    out = capsys.readouterr().out
    assert code == 1
    folder = tmp_path / "sweep_toy/smoke/sweeps/explode"
    failed = folder / ".explode=true.failed/sweep_toy.ipynb"
    assert "explode=true: cell 3: ValueError: exploded at gamma=0.99" in out
    assert f"executed notebook: {failed}" in out and failed.exists()
    assert not (folder / "explode=true").exists()
    assert json.loads((folder / "explode=false/run.json").read_text())["status"] == "complete"
    merged = sweep_merge.load_merged("sweep_toy", "smoke", "explode", tmp_path)
    assert set(merged["explode"]) == {False}


def test_an_interrupted_sweep_resumes_with_only_the_missing_points(
    toy, tmp_path, monkeypatch
):  # fmt: skip
    log = tmp_path / "calls.txt"
    monkeypatch.setenv(CALLS, str(log))
    definition, options, jobs = define(["gamma=0.9,0.95", "seed=0..1"], tmp_path, jobs=1)
    first = quiet(definition, jobs, options, executor=dying_executor)
    assert [o.status for o in first] == ["done", "done", "failed", "failed"]
    assert "BrokenProcessPool" in first[2].error
    assert calls(log) == ["gamma=0.9,seed=0", "gamma=0.9,seed=1"]
    assert list(definition.folder.glob(".gamma=0.95,seed=0.tmp-*"))  # what the kill left

    log.unlink()
    second = quiet(definition, jobs, options, executor=counting_executor)
    assert [o.status for o in second] == ["skipped", "skipped", "done", "done"]
    assert calls(log) == ["gamma=0.95,seed=0", "gamma=0.95,seed=1"]
    assert not list(definition.folder.glob(".*.tmp-*"))

    log.unlink()
    third = quiet(definition, jobs, options, executor=counting_executor)
    assert [o.status for o in third] == ["skipped"] * 4 and calls(log) == []
    forced = quiet(definition, jobs, options, executor=counting_executor, force=True)
    assert [o.status for o in forced] == ["done"] * 4 and len(calls(log)) == 4


def main_with_toy(argv):
    """``roughnav`` with the toy paper registered, for a sweep run in a subprocess."""
    registry.REGISTRY["sweep_toy"] = ToyPaper("sweep_toy", "A toy notebook", ToyConfig)
    return main(argv)


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="needs the cluster extra")
def test_ray_backend_runs_the_notebook_in_ray_workers(tmp_path):
    # In a subprocess: importing ray puts its vendored packages on sys.path. Ray's workers
    # inherit the environment, so PYTHONPATH lets them import this module (the toy paper).
    path = os.pathsep.join(filter(None, [str(Path(__file__).parent), os.environ.get("PYTHONPATH")]))
    code = "import sys, test_sweep; sys.exit(test_sweep.main_with_toy(sys.argv[1:]))"
    proc = subprocess.run(
        [sys.executable, "-c", code, "sweep", "sweep_toy", "--profile", "smoke", "--grid",
         "gamma=0.9,0.99", "--grid", "seed=0..1", "--backend", "ray", "--jobs", "2",
         "--results-dir", str(tmp_path), "--no-progress"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": path},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count(" done ") == 4
    merged = sweep_merge.load_merged("sweep_toy", "smoke", "gamma-seed", tmp_path)
    assert len(merged) == 4 * 3
    assert set(merged.loc[merged["metric"] == "processes", "value"]) == {1}  # 1 CPU a point
    record = json.loads(
        (tmp_path / "sweep_toy/smoke/sweeps/gamma-seed/gamma=0.9,seed=1/run.json").read_text()
    )
    assert record["sweep"]["parameters"] == {"gamma": 0.9, "seed": 1}


# --- merging ----------------------------------------------------------------------------------


def test_merge_reads_sweep_metrics_rows_or_else_the_numeric_metrics(toy, tmp_path):
    definition, _, jobs = define(["gamma=0.9,0.99"], tmp_path)
    sweep.write_manifest(definition, jobs, ["test"])

    def rows_per_seed(job, out_dir, progress):
        gamma = job.sweep["parameters"]["gamma"]
        rows = [{"metric": "success", "value": gamma - 0.1 * s, "seed": s} for s in range(3)]
        write_metrics(out_dir, {"mean": gamma, "note": "text"}, "mean", sweep_metrics=rows)

    runner.execute(jobs[0], executor=rows_per_seed)
    runner.execute(jobs[1], executor=rows_per_seed)
    merged = sweep_merge.merge("sweep_toy", "smoke", "gamma", tmp_path)
    assert list(merged.columns) == ["gamma", "seed", "metric", "value"]
    assert len(merged) == 2 * 3
    aggregated = aggregate(merged)
    assert list(aggregated["n_seeds"]) == [3, 3]
    assert aggregated["iqm"].tolist() == pytest.approx([0.8, 0.89])

    assert sweep_merge.point_metrics({"metrics": {"a": 1, "b": "x", "c": True, "d": 2.5}}) == [
        {"metric": "a", "value": 1},
        {"metric": "d", "value": 2.5},
    ]
    assert sweep_merge.point_metrics({"metrics": {"a": 1}, "sweep_metrics": {"z": 3}}) == [
        {"metric": "z", "value": 3}
    ]
    with pytest.raises(ValueError, match="need 'metric' and 'value'"):
        sweep_merge.point_metrics({"sweep_metrics": [{"metric": "a"}]})


def test_merge_of_a_sweep_that_never_ran_names_the_sweeps_there_are(toy, tmp_path):
    assert sweep_merge.load_merged("sweep_toy", "smoke", "nope", tmp_path) is None
    with pytest.raises(ParameterError, match="name: no sweep 'nope' has run"):
        sweep_merge.merge("sweep_toy", "smoke", "nope", tmp_path)


def test_a_papers_sweep_plotter_replaces_the_generic_figure(toy, tmp_path, monkeypatch):
    definition, _, jobs = define(["gamma=0.9"], tmp_path)
    sweep.write_manifest(definition, jobs, ["test"])
    runner.execute(jobs[0], executor=lambda job, out, progress: write_metrics(out, {"a": 1}, "a"))
    seen = []

    def plotter(merged, aggregated, out_dir):
        seen.append((len(merged), list(aggregated["metric"]), out_dir))
        return [out_dir / "custom.png"]

    monkeypatch.setattr(sys.modules[__name__], "plotter", plotter, raising=False)
    paper = dataclasses.replace(toy, sweep_plotter=f"{__name__}:plotter")
    _, written = sweep_merge.write_merged(paper, "smoke", "gamma", tmp_path)
    # the plotter draws into a temporary folder of the sweep's, renamed into place with the rest
    [(rows, metrics, out_dir)] = seen
    assert (rows, metrics) == (1, ["a"]) and out_dir.parent == definition.folder
    assert written[-1] == definition.folder / "custom.png"
    assert not (definition.folder / "sweep.png").exists()


def test_training_workers_take_their_torch_threads_from_the_environment(monkeypatch):
    torch = pytest.importorskip("torch")
    from roughnav import experiment

    before = torch.get_num_threads()
    monkeypatch.setenv("ROUGHNAV_TORCH_THREADS", "3")
    try:
        experiment._init_worker(None)
        assert torch.get_num_threads() == 3
    finally:
        torch.set_num_threads(before)


def test_a_book_notebook_sweeps_at_smoke_and_its_figure_reads_the_merge(tmp_path):
    # the DQN notebook itself, 2 x 2 at the smoke profile: its rows carry their own seed column
    # (equal to the grid's), and its paper's plotter draws the Figs. 14/17 analogue. The profile
    # has run first (gamma 0.99, seed 0): the point equal to it adopts its two agents.
    rc = main(["reproduce", "--papers", "dqn_object_search", "--profile", "smoke",
               "--results-dir", str(tmp_path), "--no-progress"])  # fmt: skip
    assert rc == 0
    rc = main(["sweep", "dqn_object_search", "--profile", "smoke", "--grid", "gamma=0.9,0.99",
               "--grid", "seed=0..1", "--jobs", "2", "--results-dir", str(tmp_path),
               "--no-progress"])  # fmt: skip
    assert rc == 0
    points = tmp_path / "dqn_object_search/smoke/sweeps/gamma-seed"
    reused = {
        p.name: json.loads((p / "run.json").read_text())["reused_agents"]
        for p in points.iterdir()
        if (p / "run.json").exists()
    }
    # every point adopts the profile's two oracle-ceiling runs (they depend on neither gamma
    # nor the training seed); the point equal to the profile also its two agents
    assert reused == {
        "gamma=0.9,seed=0": 2,
        "gamma=0.9,seed=1": 2,
        "gamma=0.99,seed=0": 4,
        "gamma=0.99,seed=1": 2,
    }
    base = tmp_path / "dqn_object_search/smoke/agents/ddqn/seed0/train.json"
    adopted = points / "gamma=0.99,seed=0/agents/ddqn/seed0/train.json"
    assert adopted.read_bytes() == base.read_bytes()
    merged = sweep_merge.load_merged("dqn_object_search", "smoke", "gamma-seed", tmp_path)
    goals = merged[merged["metric"] == "test_goals_mean"]
    assert len(goals) == 2 * 2 * 2 and set(goals["agent"]) == {"dqn", "ddqn"}
    table = dqn_analysis.gamma_table(merged)
    assert len(table) == 4 and set(table["seeds"]) == {2}
    assert (
        tmp_path / "dqn_object_search/smoke/sweeps/gamma-seed/fig14_17_gamma_sweep.png"
    ).exists()


def test_merge_refuses_rows_that_contradict_their_point(toy, tmp_path):
    definition, options, jobs = define(["seed=0..1"], tmp_path, jobs=1)
    quiet(definition, jobs, options, executor=seeded_executor)
    merged = sweep_merge.merge("sweep_toy", "smoke", "seed", tmp_path)
    assert list(merged["seed"]) == [0, 1]  # a row repeating its point's seed is fine
    point = tmp_path / "sweep_toy/smoke/sweeps/seed/seed=1"
    data = json.loads((point / "metrics.json").read_text())
    data["sweep_metrics"] = [{"metric": "score", "value": 1.0, "seed": 7}]
    (point / "metrics.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match="contradict"):
        sweep_merge.merge("sweep_toy", "smoke", "seed", tmp_path)


def seeded_executor(job, out_dir, progress):
    """A notebook reporting per-seed rows, as one that trains several seeds does."""
    seed = job.sweep["parameters"]["seed"]
    write_metrics(out_dir, {"score": 1.0}, "score", sweep_metrics=[
        {"metric": "score", "value": float(seed), "seed": seed}])  # fmt: skip


def test_load_merged_before_any_run_hints_how_to_run_the_sweep(tmp_path, capsys):
    assert sweep_merge.load_merged("sweep_toy", "smoke", "gamma", tmp_path) is None
    assert capsys.readouterr().out == ""
    assert sweep_merge.load_merged("sweep_toy", "smoke", "gamma", tmp_path, hint=True) is None
    assert capsys.readouterr().out.strip() == (
        "no merged gamma sweep at profile 'smoke' yet; run: "
        "roughnav sweep sweep_toy --name gamma --profile smoke"
    )


def test_a_sweep_run_on_other_settings_is_named_when_a_notebook_reads_it(tmp_path, capsys):
    folder = tmp_path / "sweep_toy/smoke/sweeps/gamma"
    points = [{"name": f"gamma={g}", "parameters": {"gamma": g}} for g in (0.9, 0.99)]
    folder.mkdir(parents=True)
    (folder / "sweep.json").write_text(json.dumps({"parameters": ["gamma"], "points": points}))
    pd.DataFrame({"gamma": [0.9], "metric": ["score"], "value": [1.0]}).to_csv(
        folder / "merged.csv", index=False
    )
    config = ToyConfig.for_profile("smoke")
    for g, label in ((0.9, "a"), (0.99, "b")):  # the second point ran with another label
        (folder / f"gamma={g}").mkdir()
        ran = {**config.to_dict(), "gamma": g, "label": label}
        (folder / f"gamma={g}" / "run.json").write_text(json.dumps({"parameters": ran}))
    # the swept gamma differs from the config's at one point and is not reported
    assert sweep_merge.settings_apart("sweep_toy", "smoke", "gamma", config, tmp_path) == {
        "label": ("b", "a")
    }
    same = dataclasses.replace(config, label="b")
    assert sweep_merge.settings_apart("sweep_toy", "smoke", "gamma", same, tmp_path) == {
        "label": ("a", "b")
    }

    assert sweep_merge.load_merged("sweep_toy", "smoke", "gamma", tmp_path) is not None
    assert capsys.readouterr().out == ""  # no config given: nothing to compare
    sweep_merge.load_merged("sweep_toy", "smoke", "gamma", tmp_path, config=config)
    assert capsys.readouterr().out.strip() == (
        "note: the gamma sweep's points ran with label='b' (here 'a'): its table shows that "
        "setup, not this notebook's; to run it on this one: roughnav sweep sweep_toy --name "
        "gamma --profile smoke"
    )
    older = {k: v for k, v in config.to_dict().items() if k != "label"}  # before the field
    (folder / "gamma=0.99" / "run.json").write_text(json.dumps({"parameters": older}))
    assert points_apart(folder, config.to_dict(), ["gamma"]) == {
        "gamma=0.99": {"label": (None, "a")}
    }
    (folder / "gamma=0.99" / "run.json").unlink()  # an unfinished point says nothing
    assert sweep_merge.settings_apart("sweep_toy", "smoke", "gamma", config, tmp_path) == {}
    assert sweep_merge.settings_apart("sweep_toy", "smoke", "nope", config, tmp_path) == {}


def test_a_field_a_sweep_point_never_recorded_reads_as_the_configs_default(tmp_path):
    folder = tmp_path / "sweeps" / "gamma"
    folder.mkdir(parents=True)
    points = [{"name": "gamma=0.9", "parameters": {"gamma": 0.9}}]
    (folder / "sweep.json").write_text(json.dumps({"parameters": ["gamma"], "points": points}))
    (folder / "gamma=0.9").mkdir()
    ran = {"gamma": 0.9, "label": "a"}  # run before the field `width` existed
    (folder / "gamma=0.9" / "run.json").write_text(json.dumps({"parameters": ran}))
    reference = {"gamma": 0.99, "label": "a", "width": 3}
    assert points_apart(folder, reference, ("gamma",)) == {"gamma=0.9": {"width": (None, 3)}}
    assert points_apart(folder, reference, ("gamma",), defaults={"width": 3}) == {}
    assert points_apart(folder, reference, ("gamma",), defaults={"width": 2}) == {
        "gamma=0.9": {"width": (2, 3)}
    }
    assert defaults_of(ToyConfig.for_profile("smoke"))["label"] == ToyConfig().label
