"""The house: layers kept by import-linter, files of a readable size, imports at module level,
a registry that stays cheap, and the README's "Adding a paper" recipe tried on a toy paper."""

import ast
import importlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from roughnav import notebooks, registry, runner
from roughnav.paths import NOTEBOOKS_DIR, PACKAGE_DIR, PAPER_FACTS_DIR, REPO_ROOT

MAX_LINES = 700


def test_the_import_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    done = subprocess.run([str(lint)], cwd=REPO_ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Contracts: 3 kept, 0 broken." in done.stdout


def _sources() -> list[Path]:
    return sorted(p for p in PACKAGE_DIR.rglob("*.py") if "__pycache__" not in p.parts)


def test_no_package_file_is_over_700_lines():
    long = {str(p.relative_to(PACKAGE_DIR)): n for p in _sources()
            if (n := len(p.read_text().splitlines())) > MAX_LINES}  # fmt: skip
    assert long == {}


def _local_imports(path: Path) -> list[tuple[int, str]]:
    """Imports inside a function, outside ``if TYPE_CHECKING:``, with their source line."""
    tree = ast.parse(path.read_text())
    lines = path.read_text().splitlines()
    found = []
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        for node in ast.walk(fn):
            if isinstance(node, ast.Import | ast.ImportFrom):
                found.append((node.lineno, lines[node.lineno - 1]))
    return found


def test_function_local_imports_are_rare_and_say_why():
    """Module-level imports are the rule; a function-local one (a heavy optional dependency,
    a command that should not load what it does not run) carries a comment saying why."""
    unexplained = []
    for path in _sources():
        lines = path.read_text().splitlines()
        for lineno, line in _local_imports(path):
            above = lines[lineno - 2] if lineno > 1 else ""
            if "#" not in line and not above.strip().startswith("#"):
                unexplained.append(f"{path.relative_to(PACKAGE_DIR)}:{lineno}: {line.strip()}")
    assert unexplained == []


def test_the_registry_is_cheap_to_import():
    code = "import sys, roughnav.registry as r; print(sorted(m for m in ('torch', 'pybullet', " \
           "'pandas', 'stable_baselines3', 'matplotlib') if m in sys.modules))"  # fmt: skip
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


# -- the "Adding a paper" recipe, on a toy paper --------------------------------------------------

TOY = "recipe_toy"

CONFIG = '''
"""The toy paper's config, run parameters and entry."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from roughnav.config import Paper, PaperConfig, TrainParams, param

PAPER_ID = "recipe_toy"


@dataclass(frozen=True)
class RecipeToyConfig(PaperConfig):
    """A scripted pursuit controller whose gain is "trained" (written down) per seed."""

    gain: float = param(2.0, "bearing gain of the pursuit controller", "Eq. 1 of the toy")
    episodes: int = param(10, "test episodes per seed", "Sec. 2 of the toy", budget=True)

    PROFILES: ClassVar = {
        "smoke": {"seeds": (0, 1), "episodes": 2},
        "quick": {"seeds": (0, 1), "episodes": 5},
        "paper": {},
    }
    HEADLINE: ClassVar[str] = "success"


@dataclass(frozen=True)
class RecipeToyParams(TrainParams):
    gain: float


PAPER = Paper(PAPER_ID, "A toy paper for the recipe test", RecipeToyConfig)
'''

TRAIN = '''
"""The toy paper's runs."""

from __future__ import annotations

import json
from pathlib import Path

from roughnav.experiment import Progress, RunSpec
from roughnav.papers.recipe_toy.config import RecipeToyConfig, RecipeToyParams


def run_specs(config: RecipeToyConfig, root: Path) -> list[RunSpec]:
    return [
        RunSpec("pursuit", seed, RecipeToyParams(total_steps=1, gain=config.gain + seed), root,
                "roughnav.papers.recipe_toy.train:train", artifacts=("policy.json",))
        for seed in config.seeds
    ]


def train(spec: RunSpec, out_dir: Path, progress: Progress) -> dict[str, float]:
    (out_dir / "policy.json").write_text(json.dumps({"gain": spec.params.gain}))
    progress(1)
    return {"gain": spec.params.gain}
'''

EVALUATE = '''
"""The toy paper's policy and test episodes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Self

import gymnasium as gym
import numpy as np

import roughnav  # noqa: F401  (registers the envs)
from roughnav.experiment import EVAL_SEED_OFFSET, RunSpec


class PursuitPolicy:
    """Turn towards the goal's bearing (the observation's fourth value from the end)."""

    def __init__(self, gain: float) -> None:
        self.gain = gain

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.array([1.0, np.clip(self.gain * obs[-3], -1, 1)], dtype=np.float32)

    def save(self, path: Path) -> None:
        path.write_text(json.dumps({"gain": self.gain}))

    @classmethod
    def load(cls, path: Path) -> Self:
        return cls(json.loads(path.read_text())["gain"])


def success_rate(spec: RunSpec, episodes: int) -> float:
    policy = PursuitPolicy.load(spec.artifact("policy.json"))
    env = gym.make("roughnav/MaplessNav-v0", world="a")
    wins = 0
    for k in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED_OFFSET + 100 * spec.seed + k)
        policy.reset()
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            done = terminated or truncated
        wins += bool(info["is_success"])
    env.close()
    return wins / episodes
'''

NOTEBOOK = """# %% [markdown]
# # A toy paper
# It follows the README's recipe.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper
seeds = None  # training seeds; None takes the profile's default
overrides = {}  # config overrides by field name
out_dir = "../results/recipe_toy/quick"  # where figures, tables, agents and metrics go

# %%
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from roughnav import registry
from roughnav.experiment import AGENTS_DIR, run_all
from roughnav.papers.recipe_toy import evaluate, train
from roughnav.plotting import save_figure
from roughnav.results import save_table, write_metrics

config = registry.resolve("recipe_toy", profile, seeds, overrides)
paper = registry.get("recipe_toy")
out = Path(out_dir)
specs = train.run_specs(config, out / AGENTS_DIR)
records = run_all(specs, progress=False)
rates = pd.DataFrame({"seed": [s.seed for s in specs],
                      "success": [evaluate.success_rate(s, config.episodes) for s in specs]})
save_table(rates, out, "success")
fig, ax = plt.subplots()
ax.bar(rates["seed"], rates["success"])
save_figure(fig, out, "success")
write_metrics(out, {"success": float(rates["success"].mean())}, headline="success")
paper.setup_table()
"""

FACTS = """citation: A toy paper, 2026.
setup:
  arena: {value: 4 x 4 m, source: Sec. 2}
"""


@pytest.fixture
def toy_paper():
    """The toy paper's files, written where the recipe puts them and removed afterwards."""
    package = PACKAGE_DIR / "papers" / TOY
    files = [NOTEBOOKS_DIR / f"{TOY}.py", NOTEBOOKS_DIR / f"{TOY}.ipynb",
             PAPER_FACTS_DIR / f"{TOY}.yaml"]  # fmt: skip
    package.mkdir()
    try:
        (package / "__init__.py").write_text('"""A toy paper."""\n')
        (package / "config.py").write_text(CONFIG)
        (package / "train.py").write_text(TRAIN)
        (package / "evaluate.py").write_text(EVALUATE)
        files[0].write_text(NOTEBOOK)
        notebooks.sync_pair(files[0])
        files[2].write_text(FACTS)
        importlib.invalidate_caches()
        yield importlib.reload(registry)
    finally:
        shutil.rmtree(package)
        for path in files:
            path.unlink(missing_ok=True)
        for name in [m for m in sys.modules if m.startswith(f"roughnav.papers.{TOY}")]:
            del sys.modules[name]
        importlib.reload(registry)


def test_adding_a_paper_as_the_readme_says_registers_it_and_runs_it_at_smoke(toy_paper, tmp_path):
    assert TOY in toy_paper.REGISTRY
    assert toy_paper.resolve(TOY, "smoke").episodes == 2
    [job] = runner.plan([TOY], "smoke", results_dir=tmp_path)
    [outcome] = runner.reproduce([job], progress=False, echo=lambda s: None)
    assert outcome.status == "done", outcome.error
    metrics = json.loads((job.out_dir / "metrics.json").read_text())
    assert 0.0 <= metrics["metrics"]["success"] <= 1.0
    for seed, gain in ((0, 2.0), (1, 3.0)):
        run = job.out_dir / "agents" / "pursuit" / f"seed{seed}"
        assert json.loads((run / "policy.json").read_text()) == {"gain": gain}
        assert f"papers/{TOY}/train.py" in json.loads((run / "train.json").read_text())["code"]
    assert (job.out_dir / "success.png").exists() and (job.out_dir / "success.md").exists()
