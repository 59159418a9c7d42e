"""Notebook conventions: stored without outputs, paired with a jupytext ``py:percent`` file.

The ``.py`` file is what reviewers read and edit; ``sync`` regenerates the ``.ipynb`` from it,
and ``check`` fails when the two disagree or when a stored notebook carries outputs.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import jupytext
import nbformat

from roughnav.paths import NOTEBOOKS_DIR

PAIR_FORMATS = "ipynb,py:percent"


def _cells(nb: nbformat.NotebookNode) -> list[tuple[str, str, tuple[str, ...]]]:
    return [
        (c.cell_type, c.source.strip(), tuple(sorted(c.get("metadata", {}).get("tags", []))))
        for c in nb.cells
    ]


def check_notebook(ipynb: Path) -> list[str]:
    """Problems with one stored notebook: a missing or disagreeing pair, stored outputs."""
    problems = []
    pair = ipynb.with_suffix(".py")
    nb = nbformat.read(ipynb, as_version=4)
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count")):
            problems.append(f"{ipynb.name}: cell {i} carries outputs; run `make sync`")
            break
    if not pair.exists():
        problems.append(f"{ipynb.name}: no paired {pair.name} (jupytext py:percent)")
        return problems
    if _cells(jupytext.read(pair)) != _cells(nb):
        problems.append(f"{ipynb.name} and {pair.name} disagree; run `make sync`")
    return problems


def check(folder: Path = NOTEBOOKS_DIR) -> list[str]:
    """Problems with every notebook in ``folder``, including ``.py`` files with no notebook."""
    problems = []
    for ipynb in sorted(folder.glob("*.ipynb")):
        problems.extend(check_notebook(ipynb))
    for py in sorted(folder.glob("*.py")):
        if not py.with_suffix(".ipynb").exists():
            problems.append(f"{py.name}: no paired {py.with_suffix('.ipynb').name}")
    return problems


def _stable_ids(nb: nbformat.NotebookNode, previous: Path) -> None:
    """Give ``nb``'s cells the ids of the notebook at ``previous`` position by position, and
    new cells an id derived from their content: nbformat draws random ids, and a notebook
    rewritten with new ids for unchanged cells is a change to its inputs fingerprint."""
    old = []
    if previous.exists():
        old = [c.get("id") for c in nbformat.read(previous, as_version=4).cells]
    for i, cell in enumerate(nb.cells):
        if i < len(old) and old[i]:
            cell.id = old[i]
        else:
            cell.id = hashlib.sha1(f"{i}:{cell.source}".encode()).hexdigest()[:8]


def sync_pair(py: Path) -> bool:
    """Regenerate the stripped ``.ipynb`` beside ``py`` from it; whether it was written (a
    notebook already in agreement with its pair is left byte for byte as it is)."""
    nb = jupytext.read(py)
    _stable_ids(nb, py.with_suffix(".ipynb"))
    nb.metadata["jupytext"] = {"formats": PAIR_FORMATS}
    nb.metadata["kernelspec"] = {
        "display_name": "Python 3 (ipykernel)",
        "language": "python",
        "name": "python3",
    }
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    target = py.with_suffix(".ipynb")
    text = nbformat.writes(nb, version=4)
    if target.exists() and target.read_text() == text:
        return False
    target.write_text(text)
    return True


def sync(folder: Path = NOTEBOOKS_DIR) -> list[Path]:
    """Regenerate each stripped ``.ipynb`` from its ``.py`` pair (:func:`sync_pair`); returns
    the notebooks written."""
    return [py.with_suffix(".ipynb") for py in sorted(folder.glob("*.py")) if sync_pair(py)]
