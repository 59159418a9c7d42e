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
