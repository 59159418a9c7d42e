"""The registry of the book's notebooks: one entry per paper, found, not listed.

Every package ``roughnav/papers/<paper_id>/`` whose ``config`` module defines ``PAPER`` (a
:class:`~roughnav.config.Paper`) is a paper of the book: adding a paper adds files and edits
none. The registry imports each paper's ``config`` module only (no torch, no pybullet), so the
command line validates parameters in well under a second before any work starts; the rest of
a paper (``train``, ``evaluate``, ``analysis``, ``figures``) is named by ``"module:function"``
strings and imported only where it is used.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Mapping, Sequence
from typing import Any

import roughnav.papers
from roughnav.config import PROFILES, Paper, PaperConfig, ParameterError


def discover() -> dict[str, Paper]:
    """Every paper package's ``PAPER``, by paper id, in alphabetical order."""
    found = {}
    for info in sorted(pkgutil.iter_modules(roughnav.papers.__path__), key=lambda m: m.name):
        if not info.ispkg:
            continue
        config = importlib.import_module(f"roughnav.papers.{info.name}.config")
        paper = getattr(config, "PAPER", None)
        if not isinstance(paper, Paper):
            raise TypeError(f"roughnav/papers/{info.name}/config.py defines no PAPER entry")
        if paper.paper_id != info.name:
            raise ValueError(f"{info.name}: its PAPER says paper_id {paper.paper_id!r}")
        found[paper.paper_id] = paper
    return found


REGISTRY: Mapping[str, Paper] = discover()


def get(paper_id: str) -> Paper:
    """The registered paper ``paper_id``, or a :class:`ParameterError` listing the ids."""
    try:
        return REGISTRY[paper_id]
    except KeyError:
        allowed = ", ".join(REGISTRY)
        raise ParameterError("papers", f"unknown paper {paper_id!r}; allowed: {allowed}") from None


def resolve(
    paper_id: str,
    profile: str = "quick",
    seeds: Sequence[int] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> PaperConfig:
    """The validated config of ``paper_id`` at ``profile``; what every notebook calls first."""
    return get(paper_id).config.for_profile(profile, seeds=seeds, overrides=overrides)


__all__ = ["PROFILES", "REGISTRY", "Paper", "get", "resolve"]
