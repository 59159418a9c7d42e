"""Notebook conventions, and every notebook executed at the smoke profile through papermill."""

import json
import shutil
import subprocess

import nbformat
import pytest

from roughnav import notebooks, registry, runner
from roughnav.paths import NOTEBOOKS_DIR, REPO_ROOT


def test_repository_notebooks_are_stripped_and_paired():
    assert notebooks.check() == []


def test_every_registered_paper_has_a_notebook_pair():
    for paper in registry.REGISTRY.values():
        assert paper.notebook.exists() and paper.pair.exists(), paper.paper_id


@pytest.fixture
def copy(tmp_path):
    shutil.copy(NOTEBOOKS_DIR / "ddpg_mapless.py", tmp_path)
    shutil.copy(NOTEBOOKS_DIR / "ddpg_mapless.ipynb", tmp_path)
    return tmp_path


def test_check_catches_stored_outputs(copy):
    nb_path = copy / "ddpg_mapless.ipynb"
    nb = nbformat.read(nb_path, as_version=4)
    code = next(c for c in nb.cells if c.cell_type == "code")
    code.outputs = [nbformat.v4.new_output("stream", name="stdout", text="hi")]
    nbformat.write(nb, nb_path)
    assert any("carries outputs" in p for p in notebooks.check(copy))


def test_check_catches_a_pair_that_disagrees(copy):
    py = copy / "ddpg_mapless.py"
    py.write_text(py.read_text() + "\n# %%\nprint('edited only in the py file')\n")
    assert any("disagree" in p for p in notebooks.check(copy))
    notebooks.sync(copy)
    assert notebooks.check(copy) == []


def test_check_catches_a_missing_pair(copy):
    (copy / "ddpg_mapless.py").unlink()
    assert any("no paired ddpg_mapless.py" in p for p in notebooks.check(copy))


def test_parameters_cell_is_tagged_and_documented():
    for paper in registry.REGISTRY.values():
        nb = nbformat.read(paper.notebook, as_version=4)
        cells = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
        assert len(cells) == 1, paper.paper_id
        lines = [ln for ln in cells[0].source.splitlines() if "=" in ln]
        names = {ln.split("=")[0].strip() for ln in lines}
        assert {"profile", "seeds", "overrides", "out_dir"} <= names
        assert all("#" in ln for ln in lines), "every parameter carries a comment"


def test_an_interactive_run_writes_to_a_scratch_folder_git_ignores():
    """Run all in JupyterLab, a notebook must not overwrite the committed results."""
    for paper in registry.REGISTRY.values():
        nb = nbformat.read(paper.notebook, as_version=4)
        [cell] = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
        scope: dict = {}
        exec(cell.source, scope)  # the parameters cell is plain assignments
        lab = f"results/{paper.paper_id}/lab"
        assert scope["out_dir"] == f"../{lab}", paper.paper_id
        assert lab in nb.cells[0].source, "the first cell says where an interactive run writes"
        ignored = subprocess.run(["git", "check-ignore", "-q", f"{lab}/metrics.json"],
                                 cwd=REPO_ROOT, check=False)  # fmt: skip
        assert ignored.returncode == 0, f"git does not ignore {lab}/"


@pytest.mark.parametrize("paper_id", list(registry.REGISTRY))
def test_notebook_runs_at_smoke_profile(paper_id, tmp_path):
    [job] = runner.plan([paper_id], "smoke", results_dir=tmp_path)
    [outcome] = runner.reproduce([job], progress=False, echo=lambda s: None)
    assert outcome.status == "done", outcome.error
    # its wall time is in the run record; budgets are measured (make bench, the README), not
    # asserted: a test that times itself fails on a loaded machine, not on a slow notebook
    record = json.loads((job.out_dir / "run.json").read_text())
    assert record["status"] == "complete"
    executed = nbformat.read(job.out_dir / f"{paper_id}.ipynb", as_version=4)
    assert any(c.get("outputs") for c in executed.cells if c.cell_type == "code")
    assert (job.out_dir / "metrics.json").exists()
    assert list(job.out_dir.glob("*.png")) and list(job.out_dir.glob("*.md"))
    assert list(job.out_dir.glob("replay_*.html")), "every notebook writes a 3-D replay"
    # run as a student first meets it: every exercise says "not yet" with its hint
    checks = json.loads((job.out_dir / "exercises.json").read_text())
    assert len(checks) >= 3
    assert all(c["status"] == "not yet" and "Hint:" in c["message"] for c in checks.values())


@pytest.mark.parametrize("paper_id", list(registry.REGISTRY))
def test_every_exercise_passes_with_the_instructors_solutions(paper_id, tmp_path, monkeypatch):
    parameters = runner.Job.notebook_parameters
    with_solutions = property(lambda job: {**parameters.fget(job), "solutions": True})
    monkeypatch.setattr(runner.Job, "notebook_parameters", with_solutions)
    [job] = runner.plan([paper_id], "smoke", results_dir=tmp_path)
    [outcome] = runner.reproduce([job], progress=False, echo=lambda s: None)
    assert outcome.status == "done", outcome.error
    checks = json.loads((job.out_dir / "exercises.json").read_text())
    assert len(checks) >= 3
    assert {k: c["message"] for k, c in checks.items() if c["status"] != "done"} == {}


def test_sync_of_an_agreeing_pair_leaves_the_notebook_as_it_is(copy):
    before = (copy / "ddpg_mapless.ipynb").read_text()
    assert notebooks.sync(copy) == []
    assert (copy / "ddpg_mapless.ipynb").read_text() == before
    # an edit rewrites the notebook, keeping the ids of the cells before it
    py = copy / "ddpg_mapless.py"
    py.write_text(py.read_text() + "\n# %%\nprint('new cell')\n")
    assert notebooks.sync(copy) == [copy / "ddpg_mapless.ipynb"]
    old = nbformat.reads(before, as_version=4).cells
    new = nbformat.read(copy / "ddpg_mapless.ipynb", as_version=4).cells
    assert [c.id for c in new[: len(old)]] == [c.id for c in old]
    assert len(new) == len(old) + 1
