"""Where the workbook's files live. The package is installed editable from the repository."""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(os.environ.get("ROUGHNAV_ROOT", Path(__file__).resolve().parents[1]))
NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
PAPER_FACTS_DIR = REPO_ROOT / "papers"
RESULTS_DIR = REPO_ROOT / "results"
LOCK_FILE = REPO_ROOT / "environment.lock"
PACKAGE_DIR = Path(__file__).resolve().parent

AGENTS_DIR = "agents"
"""The folder of a results folder that holds its trained runs (``agents/<variant>/seed<k>``)."""
REUSE_ENV = "ROUGHNAV_REUSE_AGENTS"
"""Names a folder of trained runs (``<variant>/seed<k>``, like a results folder's agents/)
that :func:`roughnav.experiment.run_all` copies a run from instead of training it, where the
run there is done for the same spec, code and inputs: the runner sets it for a sweep point to
its base folder's agents/, so a point that trains what the base folder has trains nothing."""
TRAIN_RECORD = "train.json"
"""A run's record: its parameters, spec hash, artifact and source digests, wall time."""
MODEL_FILE = "model.zip"
EPISODES_FILE = "episodes.csv"
SEED = "seed"
"""The sweep grid's name for a point's training seed (not a config field)."""
MANIFEST = "sweep.json"
"""A sweep's grid and points, written before any point runs."""


def sweep_folder(
    paper_id: str, profile: str, sweep_name: str, results_dir: Path = RESULTS_DIR
) -> Path:
    """``results/<paper_id>/<profile>/sweeps/<sweep_name>``."""
    return results_dir / paper_id / profile / "sweeps" / sweep_name
