"""The registry of the workbook's notebooks: one entry per source paper.

Importing this module is cheap (no torch, no pybullet), so the command line can validate
parameters in well under a second before any work starts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from roughnav.config import PROFILES, PaperConfig, ParameterError
from roughnav.papers.ddpg_mapless import DdpgMaplessConfig
from roughnav.papers.dqn_object_search import DqnObjectSearchConfig
from roughnav.papers.td3_skid_steer import Td3SkidSteerConfig
from roughnav.paths import NOTEBOOKS_DIR, PAPER_FACTS_DIR

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Paper:
    """One notebook of the book: its id, config class, and where its files live."""

    paper_id: str
    title: str
    config: type[PaperConfig]
    evaluator: str | None = None
    """``"module:function"`` behind ``roughnav evaluate <paper_id>``, if the paper has one."""
    sweep_plotter: str | None = None
    """``"module:function"`` drawing a sweep's figures, called as ``fn(merged, aggregated,
    out_dir) -> list[Path]`` (see :func:`roughnav.sweep.write_merged`); without one a sweep
    gets the generic figure of :func:`roughnav.sweep.plot_sweep`."""

    @property
    def notebook(self) -> Path:
        return NOTEBOOKS_DIR / f"{self.paper_id}.ipynb"

    @property
    def pair(self) -> Path:
        return NOTEBOOKS_DIR / f"{self.paper_id}.py"

    @property
    def facts_file(self) -> Path:
        return PAPER_FACTS_DIR / f"{self.paper_id}.yaml"

    def setup_table(self) -> pd.DataFrame:
        """The setup as the paper states it (``setup`` in its facts file), with sources."""
        import pandas as pd

        setup = self.facts()["setup"]
        return pd.DataFrame(
            [{"fact": k, "value": v["value"], "source": v["source"]} for k, v in setup.items()]
        )

    def facts(self) -> dict[str, Any]:
        """The paper's citation, setup and reported numbers from ``papers/<paper_id>.yaml``."""
        with self.facts_file.open() as fh:
            return yaml.safe_load(fh)


REGISTRY: Mapping[str, Paper] = {
    p.paper_id: p
    for p in (
        Paper(
            "ddpg_mapless",
            "Yuan: DDPG mapless navigation with a curriculum and an RRT* baseline",
            DdpgMaplessConfig,
            "roughnav.papers.ddpg_mapless:evaluate_cli",
            "roughnav.papers.ddpg_mapless:sweep_figures",
        ),
        Paper(
            "dqn_object_search",
            "Lee & Yusuf: DQN vs Double DQN searching for and reaching a target object",
            DqnObjectSearchConfig,
            "roughnav.papers.dqn_object_search:evaluate_cli",
            "roughnav.papers.dqn_object_search:sweep_figures",
        ),
        Paper(
            "td3_skid_steer",
            "Júnior et al.: TD3 on a skid-steering Husky in three environment scales",
            Td3SkidSteerConfig,
            "roughnav.papers.td3_skid_steer:evaluate_cli",
            "roughnav.papers.td3_skid_steer:sweep_figures",
        ),
    )
}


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
    seeds: list[int] | tuple[int, ...] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> PaperConfig:
    """The validated config of ``paper_id`` at ``profile``; what every notebook calls first."""
    return get(paper_id).config.for_profile(profile, seeds=seeds, overrides=overrides)


__all__ = ["PROFILES", "REGISTRY", "Paper", "get", "resolve"]
