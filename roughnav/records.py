"""Run records: what ``run.json`` says about how a results folder was made.

``run.json`` is written last into a results folder, so its presence with ``"status":
"complete"`` marks the folder complete. ``inputs_sha256`` fingerprints everything the result
depends on (notebook, its jupytext pair, the roughnav sources, the lock, the paper's facts file
and the resolved parameters); a folder whose fingerprint differs from the current one is stale.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

from roughnav.paths import LOCK_FILE, PACKAGE_DIR, REPO_ROOT

RUN_RECORD = "run.json"
SCHEMA_VERSION = 1


def sha256_file(path: Path) -> str:
    """Hex sha256 of a file's bytes, or of the empty string if it does not exist."""
    digest = hashlib.sha256()
    if path.exists():
        digest.update(path.read_bytes())
    return digest.hexdigest()


def source_files(package_dir: Path = PACKAGE_DIR) -> list[Path]:
    """The package's Python sources, in a stable order."""
    return sorted(p for p in package_dir.rglob("*.py") if "__pycache__" not in p.parts)


def inputs_fingerprint(
    files: Iterable[Path], parameters: Mapping[str, Any], root: Path = REPO_ROOT
) -> str:
    """sha256 over the named files' paths and bytes and the canonical JSON of ``parameters``."""
    digest = hashlib.sha256()
    for path in files:
        name = path.relative_to(root) if path.is_relative_to(root) else path
        digest.update(str(name).encode())
        digest.update(b"\0")
        digest.update(sha256_file(path).encode())
    digest.update(json.dumps(parameters, sort_keys=True, default=str).encode())
    return digest.hexdigest()


def git_state(root: Path = REPO_ROOT) -> dict[str, Any]:
    """The commit checked out and whether the work tree differs from it outside results/."""

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(
                ["git", *args], cwd=root, capture_output=True, text=True, timeout=10, check=True
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip()

    commit = git("rev-parse", "HEAD")
    # results/ is output, not input: regenerating results must not mark the sources dirty
    status = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results")
    return {"commit": commit, "dirty": bool(status) if status is not None else None}


def cpu_model() -> str:
    """The CPU's model name, from /proc/cpuinfo where there is one."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def torch_device() -> dict[str, Any]:
    """torch's version and the device a trainer would use here."""
    try:
        import torch  # optional here: a run record can be written without torch installed
    except ImportError:
        return {"version": None, "device": "cpu", "cuda_available": False}
    cuda = torch.cuda.is_available()
    return {
        "version": torch.__version__,
        "device": torch.cuda.get_device_name(0) if cuda else "cpu",
        "cuda_available": cuda,
        "num_threads": torch.get_num_threads(),
    }


def package_versions() -> dict[str, str]:
    """Every installed distribution and its version, sorted by name."""
    versions = {d.metadata["Name"].lower(): d.version for d in metadata.distributions()}
    return dict(sorted(versions.items()))


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def build_record(
    *,
    paper_id: str,
    profile: str,
    parameters: Mapping[str, Any],
    inputs_sha256: str,
    started: str,
    finished: str,
    wall_seconds: float,
    status: str,
    headline: Mapping[str, Any] | None,
    command: list[str],
    device: str,
    sweep: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The full run record of one executed notebook.

    ``device`` is the torch device the run resolved to (``"cpu"`` or ``"cuda"``); ``sweep``
    names the sweep and the point a sweep's run belongs to, with the point's grid parameters.
    """
    return {
        "schema_version": SCHEMA_VERSION,
        "paper_id": paper_id,
        "profile": profile,
        "status": status,
        "parameters": dict(parameters),
        "seeds": list(parameters.get("seeds", [])),
        "inputs_sha256": inputs_sha256,
        "command": command,
        "git": git_state(),
        "environment_lock_sha256": sha256_file(LOCK_FILE),
        "started": started,
        "finished": finished,
        "wall_seconds": round(wall_seconds, 2),
        "headline": dict(headline) if headline else None,
        "sweep": dict(sweep) if sweep else None,
        "device": device,
        "machine": {
            "cpu_model": cpu_model(),
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
            "python": sys.version.split()[0],
        },
        "torch": torch_device(),
        "packages": package_versions(),
    }


def write_json_atomic(path: Path, data: Mapping[str, Any]) -> None:
    """Write JSON to ``path`` through a temporary file and a rename."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=False, default=str) + "\n")
    os.replace(tmp, path)


def pid_alive(pid: int) -> bool:
    """Whether a process with this id exists (so its temporary folders are still in use)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(parent: Path, patterns: Iterable[str]) -> list[Path]:
    """Remove folders named ``<...>-<pid>`` matching ``patterns`` whose process is gone.

    Atomic writers here build ``.<name>.tmp-<pid>`` folders and rename them into place; a
    killed writer leaves its folder behind, never in place of a complete one.
    """
    removed = []
    if not parent.exists():
        return removed
    for pattern in patterns:
        for folder in parent.glob(pattern):
            pid_text = folder.name.rsplit("-", 1)[-1]
            if pid_text.isdigit() and int(pid_text) != os.getpid() and pid_alive(int(pid_text)):
                continue
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(folder)
    return removed


def read_record(folder: Path) -> dict[str, Any] | None:
    """The run record in ``folder``, or None if there is none or it is unreadable."""
    try:
        return json.loads((folder / RUN_RECORD).read_text())
    except (OSError, ValueError):
        return None
