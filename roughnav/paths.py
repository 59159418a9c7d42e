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
