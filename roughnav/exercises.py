"""Exercises that check themselves: the end of every notebook (issue 21).

A paper's exercises live in ``roughnav/papers/<id>/exercises.py`` as :data:`EXERCISES`, a
mapping from a key to an :class:`Exercise` whose ``check`` judges an answer against the
package's own code (the env's reward, the agent's target, the robot's kinematics), never
against a number typed beside it. The instructor's answers live in
``roughnav/papers/<id>/solutions.py`` (:data:`SOLUTIONS`), not in the notebook: the notebook's
``solutions`` parameter (papermill) makes :func:`check` judge them instead of the student's.

:func:`check` never raises on a wrong answer: it says in one line ``done: ...`` or
``not yet: ...`` with a hint of what to look at (the :class:`Outcome` it returns, which a
notebook shows as one line), and records the outcome in ``<out_dir>/exercises.json`` so that
a test can read what every check said.
"""

from __future__ import annotations

import html
import importlib
import json
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

EXERCISES_FILE = "exercises.json"
DONE, NOT_YET = "done", "not yet"

Checker = Callable[[Any, Mapping[str, Any]], tuple[bool, str]]
"""``check(answer, context) -> (right, what to say)``; ``context`` is what the notebook passed
(its tables and traces)."""


@dataclass(frozen=True)
class Exercise:
    """One exercise: what ``check`` needs to judge an answer, and the hint for an empty one."""

    title: str
    hint: str
    check: Checker


@dataclass(frozen=True)
class Outcome:
    """What :func:`check` said; a notebook shows it as one line (its HTML form)."""

    key: str
    title: str
    status: str
    message: str

    def __str__(self) -> str:
        return f"{self.title}: {self.status}: {self.message}"

    def _repr_html_(self) -> str:
        colour = "#2ca02c" if self.status == DONE else "#d62728"
        return (f'<p><strong>{html.escape(self.title)}</strong>: <strong style="color: '
                f'{colour}">{self.status}</strong>: {html.escape(self.message)}</p>')  # fmt: skip


def _module(paper_id: str, name: str) -> Any:
    return importlib.import_module(f"roughnav.papers.{paper_id}.{name}")


def exercises(paper_id: str) -> dict[str, Exercise]:
    """The paper's exercises, in the notebook's order."""
    return dict(_module(paper_id, "exercises").EXERCISES)


def solution(paper_id: str, key: str, context: Mapping[str, Any]) -> Any:
    """The instructor's answer to ``key`` (computed from ``context`` where it depends on it)."""
    return _module(paper_id, "solutions").SOLUTIONS[key](context)


def _empty(answer: Any) -> bool:
    if answer is None or answer is Ellipsis:
        return True
    if callable(answer):  # a function the student has not filled in yet returns None
        return getattr(answer, "__doc__", None) == "TODO" or _returns_none(answer)
    return False


def _returns_none(fn: Callable[..., Any]) -> bool:
    code = getattr(fn, "__code__", None)
    # a body that is only ``return None`` (or ``pass``): constants (None,) and no names used
    return code is not None and code.co_names == () and set(code.co_consts) <= {None}


def judge(paper_id: str, key: str, answer: Any, context: Mapping[str, Any]) -> Outcome:
    """The outcome of ``answer``: ``not yet`` with the hint when it is empty, wrong, or raises
    (its error named, no traceback); ``done`` when the check accepts it."""
    exercise = exercises(paper_id)[key]
    title = exercise.title
    if _empty(answer):
        return Outcome(key, title, NOT_YET, f"fill in your answer. Hint: {exercise.hint}")
    try:
        right, said = exercise.check(answer, context)
    except Exception as exc:  # a student's code may fail in any way: say how, not a traceback
        return Outcome(key, title, NOT_YET, f"your answer raised {type(exc).__name__}: {exc}. "
                                            f"Hint: {exercise.hint}")  # fmt: skip
    if right:
        return Outcome(key, title, DONE, said)
    return Outcome(key, title, NOT_YET, f"{said} Hint: {exercise.hint}")


def check(
    paper_id: str,
    key: str,
    answer: Any,
    *,
    solutions: bool = False,
    out_dir: str | Path | None = None,
    **context: Any,
) -> Outcome:
    """Judge the student's ``answer`` (the instructor's with ``solutions``) and record the
    outcome in ``<out_dir>/exercises.json``; the returned :class:`Outcome` is the cell's one
    line of output."""
    if solutions:
        answer = solution(paper_id, key, context)
    outcome = judge(paper_id, key, answer, context)
    if out_dir is not None:
        record(Path(out_dir), outcome)
    return outcome


def record(out_dir: Path, outcome: Outcome) -> Path:
    """Add ``outcome`` to ``out_dir/exercises.json`` (through a temporary file and a rename)."""
    path = out_dir / EXERCISES_FILE
    try:
        done = json.loads(path.read_text())
    except (OSError, ValueError):
        done = {}
    done[outcome.key] = {
        "title": outcome.title,
        "status": outcome.status,
        "message": outcome.message,
    }
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(done, indent=2) + "\n")
    os.replace(tmp, path)
    return path


def close(got: float, want: float, tol: float, unit: str = "") -> tuple[bool, str]:
    """A number checked to ``tol``: ``(right, what to say)``."""
    if abs(float(got) - want) <= tol:
        return True, f"{float(got):.4g}{unit} is right (the package computes {want:.4g}{unit})."
    return False, f"{float(got):.4g}{unit} is not it."
