"""The verdict protocol held over the committed results (issue 17), as pytest tests; not
collected by name yet (run it with ``pytest tests/protocol_check.py``) until every notebook
has been re-run under the protocol:

- no absolute path of any machine in any text file under results/;
- every claim of each paper's yaml has a rule;
- every ``reported_vs_ours.csv`` under results/ has only verdicts of the vocabulary, agrees
  with judging its stored numbers again, and was judged by the rule its paper's yaml holds.
"""

import json
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from roughnav import verdicts
from roughnav.paths import PAPER_FACTS_DIR, REPO_ROOT

RESULTS = REPO_ROOT / "results"
TEXT_SUFFIXES = (".ipynb", ".md", ".csv", ".json", ".txt")
ABSOLUTE = re.compile(r"/work/|/tmp/|/root/|/home/|PosixPath\(")
FACTS = sorted(PAPER_FACTS_DIR.glob("*.yaml"))
TABLES = sorted(RESULTS.rglob("reported_vs_ours.csv"))


def _where(path: Path) -> str:
    return str(path.relative_to(REPO_ROOT))


def test_no_absolute_path_of_any_machine_under_results():
    found = []
    for path in sorted(p for p in RESULTS.rglob("*") if p.suffix in TEXT_SUFFIXES):
        for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for match in ABSOLUTE.finditer(line):
                found.append(f"{_where(path)}:{lineno}: {match.group(0)}")
    assert found == [], f"{len(found)} absolute paths, the first: {found[:20]}"


@pytest.mark.parametrize("facts_file", FACTS, ids=lambda p: p.stem)
def test_every_claim_of_the_paper_has_a_rule(facts_file):
    rules = verdicts.claim_rules(yaml.safe_load(facts_file.read_text()))
    assert rules


def _read(table: Path) -> pd.DataFrame:
    return pd.read_csv(table, float_precision="round_trip", keep_default_na=False,
                       na_values=[""])  # fmt: skip


@pytest.mark.parametrize("table", TABLES, ids=_where)
def test_verdicts_are_in_the_vocabulary_and_follow_from_the_numbers(table):
    frame = _read(table)
    outside = sorted(set(frame.get("verdict", [])) - set(verdicts.VOCABULARY))
    assert outside == [], f"verdicts outside the vocabulary: {outside}"
    assert verdicts.recompute(frame) == []


@pytest.mark.parametrize("table", TABLES, ids=_where)
def test_each_verdict_was_judged_by_the_rule_its_paper_holds_now(table):
    """Pre-registration: a table judged by a rule the yaml no longer holds is stale."""
    paper = table.relative_to(RESULTS).parts[0]
    rules = verdicts.claim_rules(yaml.safe_load((PAPER_FACTS_DIR / f"{paper}.yaml").read_text()))
    frame = _read(table)
    assert "rule_spec" in frame.columns, "not a table of roughnav.verdicts.verdict_table"
    stale = []
    for cid, spec in zip(frame["id"], frame["rule_spec"], strict=True):
        held = rules.get(cid)
        if held is None or verdicts.Rule.from_yaml(json.loads(spec)["rule"]) != held:
            stale.append(cid)
    assert stale == []
