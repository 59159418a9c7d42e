"""The toy paper the sweep and reliability tests share: a config with fields to sweep and a
paper whose notebook is a fixture that writes metrics.json in about a second (or the notebook
named by ``$RELIABILITY_NOTEBOOK``)."""

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

from roughnav import registry
from roughnav.config import PaperConfig, param

FIXTURES = Path(__file__).parent / "fixtures"
NOTEBOOK_ENV = "RELIABILITY_NOTEBOOK"


@dataclasses.dataclass(frozen=True)
class ToyConfig(PaperConfig):
    """The config of the toy notebooks: fields to sweep."""

    gamma: float = param(0.99, "discount factor", "test fixture")
    explode: bool = param(False, "make the notebook's second code cell raise", "test fixture")
    label: str = param("a", "a free-form label", "test fixture")

    PROFILES: ClassVar[Mapping[str, Mapping[str, Any]]] = {
        "smoke": {"seeds": (0,)},
        "quick": {"seeds": (0,)},
        "paper": {},
    }


@dataclasses.dataclass(frozen=True)
class ToyPaper(registry.Paper):
    """A paper whose notebook is ``$RELIABILITY_NOTEBOOK``, else the fixture sweep_toy.ipynb."""

    @property
    def notebook(self) -> Path:
        return Path(os.environ.get(NOTEBOOK_ENV, FIXTURES / "sweep_toy.ipynb"))

    @property
    def pair(self) -> Path:
        return self.notebook.with_suffix(".py")

    @property
    def facts_file(self) -> Path:
        return self.notebook.with_suffix(".yaml")
