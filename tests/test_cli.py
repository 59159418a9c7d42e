"""The command line: clear one-line errors with exit code 2, nothing written, fast."""

import subprocess
import sys

import pytest

from roughnav.cli import main


def run_cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "roughnav", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--profile", "nope"], "profile: unknown profile 'nope'; allowed: smoke, quick, paper"),
        (["--papers", "nope"], "papers: unknown paper 'nope'; allowed: a3c_rough_terrain, ddpg"),
        (["-p", "gama=0.9"], "gama: unknown parameter; allowed:"),
        (
            ["--papers", "ddpg_mapless", "-p", "eval_targets=0"],
            "eval_targets: must be a positive number, got 0",
        ),
        (
            ["--papers", "ddpg_mapless", "-p", "steps_stage_a=-5"],
            "steps_stage_a: must be a positive number, got -5",
        ),
    ],
)
def test_bad_parameters_exit_2_quickly_and_write_nothing(tmp_path, args, message):
    results = tmp_path / "results"
    proc = run_cli("reproduce", "--results-dir", str(results), *args)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert not results.exists()


def test_bad_seeds_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--seeds", "a,b", "--results-dir", str(tmp_path / "r")])
    assert exc.value.code == 2
    assert "--seeds: expected comma-separated integers" in capsys.readouterr().err


def test_list_shows_papers_and_result_state(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "ddpg_mapless" in out
    assert "notebooks/ddpg_mapless.ipynb" in out
    assert "smoke:" in out and "quick:" in out and "paper:" in out
