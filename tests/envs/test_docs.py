"""Every registered env is documented Gymnasium-style, with an observation table that fits."""

import importlib
import inspect
import re

import gymnasium as gym
import pytest

import roughnav  # noqa: F401  (registers the envs)
from roughnav.envs import PRESETS

SECTIONS = (
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Starting State",
    "Episode End",
    "Arguments",
)
SEPARATOR = re.compile(r"^:?-+:?$")


def resolve(entry_point: str) -> object:
    """The class or function a registration's ``module:name`` entry point names."""
    module, _, name = entry_point.partition(":")
    return getattr(importlib.import_module(module), name)


def sections(doc: str) -> dict[str, str]:
    """The docstring's ``## Name`` sections, name -> body, in order."""
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in doc.splitlines():
        if line.startswith("## "):
            current = found.setdefault(line[3:].strip(), [])
        elif current is not None:
            current.append(line)
    return {name: "\n".join(body) for name, body in found.items()}


def missing_sections(doc: str) -> list[str]:
    """The Gymnasium sections ``doc`` lacks, or all of them when they are out of order."""
    present = [name for name in sections(doc) if name in SECTIONS]
    missing = [name for name in SECTIONS if name not in present]
    if not missing and tuple(present) != SECTIONS:
        return [f"out of order: {present}"]
    return missing


def first_table(text: str) -> list[list[str]]:
    """The body rows (cells stripped of whitespace and backticks) of the first Markdown table
    in ``text``, without its header and separator rows."""
    rows: list[list[str]] = []
    started = False
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("|"):
            started = True
            cells = [c.strip().strip("`") for c in line.strip("|").split("|")]
            rows.append(cells)
        elif started:
            break
    if len(rows) < 2 or not all(SEPARATOR.match(c) for c in rows[1]):
        return []
    return rows[2:]


def docstring(preset) -> str:
    return inspect.getdoc(resolve(preset.entry_point)) or ""


@pytest.mark.parametrize("preset", PRESETS, ids=[p.env_id for p in PRESETS])
def test_every_env_docstring_has_the_gymnasium_sections(preset):
    assert not missing_sections(docstring(preset)), (
        preset.entry_point,
        missing_sections(docstring(preset)),
    )


@pytest.mark.parametrize("preset", PRESETS, ids=[p.env_id for p in PRESETS])
def test_observation_table_has_a_row_per_observation(preset):
    rows = first_table(sections(docstring(preset)).get("Observation Space", ""))
    assert rows, f"{preset.entry_point}: no observation table"
    assert all(len(r) == 4 for r in rows), "columns: index or key | meaning | unit | range"
    env = gym.make(preset.env_id)
    space = env.observation_space
    env.close()
    if isinstance(space, gym.spaces.Dict):
        keys = [r[0] for r in rows]
        assert len(keys) == len(space.spaces) and set(keys) == set(space.spaces), keys
    else:
        assert len(rows) == gym.spaces.flatdim(space)
        assert [r[0] for r in rows] == [str(i) for i in range(len(rows))]


def test_the_checks_catch_a_missing_section_and_a_short_table():
    doc = "\n".join(f"## {name}\ntext" for name in SECTIONS)
    assert missing_sections(doc) == []
    assert missing_sections(doc.replace("## Rewards", "## Reward")) == ["Rewards"]
    assert missing_sections(doc.replace("## Description", "## Arguments2")) == ["Description"]
    swapped = doc.replace("## Rewards", "## TMP").replace("## Episode End", "## Rewards")
    assert missing_sections(swapped.replace("## TMP", "## Episode End"))[0].startswith("out of")
    table = "| Index | Observation | Unit | Range |\n|---|---|---|---|\n| 0 | x | m | [0, 1] |"
    assert first_table(f"intro\n\n{table}\n\nafter\n| not | this |") == [["0", "x", "m", "[0, 1]"]]
    assert first_table("| a | b |\n| c | d |") == []  # no separator: not a table
