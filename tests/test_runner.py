"""The runner: run.json contents, the atomic write, skip-if-up-to-date, interrupted runs."""

import json
import os
import subprocess
import sys

import pytest

from roughnav import records, runner
from roughnav.results import write_metrics


def fake_executor(calls):
    """An executor that writes what a notebook would, counting its calls."""

    def execute(job, out_dir, progress):
        calls.append(out_dir)
        (out_dir / f"{job.paper.paper_id}.ipynb").write_text("{}")
        write_metrics(out_dir, {"mean_return": 21.5}, "mean_return", ci=(20.0, 23.0))

    return execute


def failing_executor(job, out_dir, progress):
    (out_dir / "partial.png").write_text("half")
    raise RuntimeError("cell 3 raised")


def interrupted_executor(job, out_dir, progress):
    (out_dir / "partial.png").write_text("half")
    raise KeyboardInterrupt


@pytest.fixture
def job(tmp_path):
    return runner.plan(["ddpg_mapless"], "smoke", results_dir=tmp_path)[0]


def test_run_json_records_how_the_result_was_made(job):
    calls = []
    [outcome] = runner.reproduce([job], executor=fake_executor(calls), echo=lambda s: None)
    assert outcome.status == "done"
    record = json.loads((job.out_dir / "run.json").read_text())
    assert record["status"] == "complete"
    assert record["paper_id"] == "ddpg_mapless" and record["profile"] == "smoke"
    assert record["parameters"]["eval_targets"] == job.config.eval_targets
    assert record["seeds"] == list(job.config.seeds)
    assert set(record["git"]) == {"commit", "dirty"}
    assert record["environment_lock_sha256"] == records.sha256_file(records.LOCK_FILE)
    assert len(record["environment_lock_sha256"]) == 64
    assert record["packages"]["pybullet"] and record["packages"]["torch"].startswith("2.13.0")
    assert record["machine"]["cpu_count"] == os.cpu_count() and record["machine"]["cpu_model"]
    assert record["torch"]["device"]
    assert record["device"] in ("cpu", "cuda") and record["sweep"] is None
    assert record["started"] <= record["finished"] and record["wall_seconds"] >= 0
    assert record["headline"] == {"name": "mean_return", "value": 21.5, "ci": [20.0, 23.0]}
    assert record["inputs_sha256"] == job.fingerprint()


def test_up_to_date_results_are_skipped_and_force_reruns(job):
    calls = []
    execute = fake_executor(calls)
    runner.reproduce([job], executor=execute, echo=lambda s: None)
    [again] = runner.reproduce([job], executor=execute, echo=lambda s: None)
    assert again.status == "skipped" and len(calls) == 1
    assert again.headline["value"] == 21.5
    [forced] = runner.reproduce([job], executor=execute, force=True, echo=lambda s: None)
    assert forced.status == "done" and len(calls) == 2


def test_changed_parameters_make_results_stale(job, tmp_path):
    calls = []
    runner.reproduce([job], executor=fake_executor(calls), echo=lambda s: None)
    other = runner.plan(["ddpg_mapless"], "smoke", seeds=[7], results_dir=tmp_path)[0]
    assert runner.folder_status(other) == "stale"
    runner.reproduce([other], executor=fake_executor(calls), echo=lambda s: None)
    assert len(calls) == 2
    assert json.loads((other.out_dir / "run.json").read_text())["seeds"] == [7]


def test_changed_input_file_makes_results_stale(job, monkeypatch, tmp_path):
    runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    assert runner.folder_status(job) == "complete"
    extra = tmp_path / "extra_source.py"
    extra.write_text("x = 1\n")
    monkeypatch.setattr(runner, "source_files", lambda: [*records.source_files(), extra])
    assert runner.folder_status(job) == "stale"


def test_folder_without_complete_record_is_not_trusted(job):
    job.out_dir.mkdir(parents=True)
    (job.out_dir / "figure.png").write_text("x")
    assert runner.folder_status(job) == "stale"
    record = {"status": "running", "inputs_sha256": job.fingerprint()}
    (job.out_dir / "run.json").write_text(json.dumps(record))
    assert runner.folder_status(job) == "stale"


def test_failure_keeps_previous_complete_results_and_moves_partial_aside(job):
    runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    before = (job.out_dir / "run.json").read_text()
    [outcome] = runner.reproduce([job], executor=failing_executor, force=True, echo=lambda s: None)
    assert outcome.status == "failed" and "cell 3 raised" in outcome.error
    assert (job.out_dir / "run.json").read_text() == before
    assert not (job.out_dir / "partial.png").exists()
    failed = job.out_dir.parent / ".smoke.failed"
    assert (failed / "partial.png").exists() and not (failed / "run.json").exists()
    assert outcome.notebook == failed  # the executor wrote no notebook before it failed
    assert not list(job.out_dir.parent.glob(".smoke.tmp-*"))


def test_other_papers_still_run_after_a_failure(tmp_path):
    jobs = runner.plan(["ddpg_mapless"], "smoke", results_dir=tmp_path)
    jobs += runner.plan(["ddpg_mapless"], "quick", results_dir=tmp_path)
    calls = []
    good = fake_executor(calls)

    def first_fails(job, out_dir, progress):
        if job.profile == "smoke":
            failing_executor(job, out_dir, progress)
        good(job, out_dir, progress)

    outcomes = runner.reproduce(jobs, executor=first_fails, echo=lambda s: None)
    assert [o.status for o in outcomes] == ["failed", "done"]


def test_interrupt_leaves_no_result_folder(job):
    with pytest.raises(KeyboardInterrupt):
        runner.execute(job, executor=interrupted_executor)
    assert not job.out_dir.exists()
    assert not list(job.out_dir.parent.glob(".smoke.*"))


def test_killed_run_leftovers_are_cleaned_and_never_trusted(job):
    # A run killed with SIGKILL leaves its temporary folder; its pid is then dead.
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    leftover = job.out_dir.parent / f".smoke.tmp-{dead.stdout.strip()}"
    leftover.mkdir(parents=True)
    (leftover / "run.json").write_text(json.dumps({"status": "complete"}))
    assert runner.folder_status(job) == "missing"
    [outcome] = runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    assert outcome.status == "done"
    assert not leftover.exists()
    assert runner.folder_status(job) == "complete"


def test_leftovers_are_cleaned_even_when_the_result_is_skipped(job):
    runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    leftover = job.out_dir.parent / ".smoke.tmp-999999999"
    leftover.mkdir()
    [outcome] = runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    assert outcome.status == "skipped"
    assert not leftover.exists()


def test_summary_rows_show_headline_and_wall_time(job):
    outcomes = runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    [row] = runner.summary_rows(outcomes)
    assert row["paper"] == "ddpg_mapless" and row["status"] == "done"
    assert row["headline"] == "mean_return = 21.5 [20, 23]"
    assert row["wall time"].endswith(" s")


def test_trained_agents_are_carried_into_the_next_run(job):
    runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    (job.out_dir / "agents" / "curriculum").mkdir(parents=True)
    (job.out_dir / "agents" / "curriculum" / "model.zip").write_text("weights")
    seen = []

    def executor(job_, out_dir, progress):
        seen.append((out_dir / "agents" / "curriculum" / "model.zip").read_text())
        fake_executor([])(job_, out_dir, progress)

    runner.reproduce([job], executor=executor, force=True, echo=lambda s: None)
    assert seen == ["weights"]


def test_a_new_run_keeps_the_profiles_sweeps(job):
    # sweeps live in results/<paper>/<profile>/sweeps/ and are their own jobs: a re-run of
    # the notebook replaces everything else in the folder but must not delete them
    runner.reproduce([job], executor=fake_executor([]), echo=lambda s: None)
    point = job.out_dir / "sweeps" / "gamma" / "gamma=0.9"
    point.mkdir(parents=True)
    (point / "run.json").write_text("{}")
    (job.out_dir / "stale_figure.png").write_text("old")
    runner.reproduce([job], executor=fake_executor([]), force=True, echo=lambda s: None)
    assert (point / "run.json").read_text() == "{}"
    assert not (job.out_dir / "stale_figure.png").exists()
    failed = runner.execute(job, executor=failing_executor)
    assert failed.status == "failed" and (point / "run.json").exists()
