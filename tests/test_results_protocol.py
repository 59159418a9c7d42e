"""The verdict protocol held over the committed results (issue 17).

It applies to every results folder made by the current runner: one whose ``run.json`` lists
its files with their sha256 (``files``). A folder made before that (an old sweep point, a
profile not re-run since) is reported as ``stale`` by ``roughnav list`` and is not judged here;
the three papers' ``quick`` folders must be among the judged ones, so the check cannot pass on
nothing. In each judged folder:

- no absolute path of any machine in any text file it recorded, nor in its ``run.json``;
- its ``reported_vs_ours.csv`` has only verdicts of the vocabulary, agrees with judging its
  stored numbers again, and was judged by the rule its paper's yaml holds now;
and every claim of each paper's yaml has a rule.
"""

import json
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from roughnav import registry, verdicts
from roughnav.paths import PAPER_FACTS_DIR, REPO_ROOT, RESULTS_DIR

TEXT_SUFFIXES = (".ipynb", ".md", ".csv", ".json", ".txt")
ABSOLUTE = re.compile(r"(?<![.\w])/(work|tmp|root|home)/|PosixPath\(")
FACTS = sorted(PAPER_FACTS_DIR.glob("*.yaml"))


def _judged() -> list[Path]:
    folders = []
    for record in sorted(RESULTS_DIR.rglob("run.json")):
        try:
            data = json.loads(record.read_text())
        except ValueError:
            continue
        if isinstance(data.get("files"), dict) and data.get("paper_id"):
            folders.append(record.parent)
    return folders


JUDGED = _judged()


def _where(path: Path) -> str:
    return str(path.relative_to(REPO_ROOT))


def test_the_quick_folders_of_every_paper_are_judged():
    quick = {RESULTS_DIR / p / "quick" for p in registry.REGISTRY}
    assert quick <= set(JUDGED), sorted(_where(p) for p in quick - set(JUDGED))


@pytest.mark.parametrize("folder", JUDGED, ids=_where)
def test_no_absolute_path_of_any_machine_in_a_results_folder(folder):
    files = json.loads((folder / "run.json").read_text())["files"]
    paths = [folder / name for name in files if Path(name).suffix in TEXT_SUFFIXES]
    found = []
    for path in [*paths, folder / "run.json"]:
        for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            found += [f"{_where(path)}:{lineno}: {m.group(0)}" for m in ABSOLUTE.finditer(line)]
    assert found == [], f"{len(found)} absolute paths, the first: {found[:10]}"


@pytest.mark.parametrize("facts_file", FACTS, ids=lambda p: p.stem)
def test_every_claim_of_the_paper_has_a_rule(facts_file):
    facts = yaml.safe_load(facts_file.read_text())
    rules = verdicts.claim_rules(facts)
    assert rules and set(rules) == {c["id"] for c in facts["claims"]}


def _read(table: Path) -> pd.DataFrame:
    return pd.read_csv(table, float_precision="round_trip", keep_default_na=False,
                       na_values=[""])  # fmt: skip


TABLES = [f / "reported_vs_ours.csv" for f in JUDGED if (f / "reported_vs_ours.csv").exists()]


@pytest.mark.parametrize("table", TABLES, ids=_where)
def test_verdicts_are_in_the_vocabulary_and_follow_from_the_numbers(table):
    frame = _read(table)
    outside = sorted(set(frame["verdict"]) - set(verdicts.VOCABULARY))
    assert outside == [], f"verdicts outside the vocabulary: {outside}"
    assert verdicts.recompute(frame) == []


@pytest.mark.parametrize("table", TABLES, ids=_where)
def test_each_verdict_was_judged_by_the_rule_its_paper_holds_now(table):
    """Pre-registration: a table judged by a rule the yaml no longer holds is stale."""
    paper = table.relative_to(RESULTS_DIR).parts[0]
    rules = verdicts.claim_rules(yaml.safe_load((PAPER_FACTS_DIR / f"{paper}.yaml").read_text()))
    frame = _read(table)
    stale = [cid for cid, spec in zip(frame["id"], frame["rule_spec"], strict=True)
             if rules.get(cid) != verdicts.Rule.from_yaml(json.loads(spec)["rule"])]  # fmt: skip
    assert stale == []
