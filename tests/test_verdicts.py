"""The verdict protocol: every comparison must pass, fail and be inconclusive on hand-made
estimates; deviations are named; the yaml schema fails loudly; every claim of the three papers
has a rule that can pass and can fail; recompute catches a verdict edited by hand."""

import json
import math

import pandas as pd
import pytest
import yaml

from roughnav import verdicts
from roughnav.evaluation import Estimate
from roughnav.paths import PAPER_FACTS_DIR
from roughnav.verdicts import (
    INCONCLUSIVE,
    NOT_REPRODUCED,
    NOT_TESTED,
    REPRODUCED,
    REPRODUCED_WITH_DEVIATIONS,
    VOCABULARY,
    Claim,
    Rule,
    assess,
    assess_all,
    claim_rules,
    judge,
    recompute,
    verdict_table,
)

PAPERS = ("ddpg_mapless", "dqn_object_search", "td3_skid_steer", "hindsight_goal_conditioned")


def ci(low: float, high: float) -> Estimate:
    return Estimate((low + high) / 2, low, high, 3, "hand-made", "3 seeds × 100 episodes")


def rule(comparison: str, value: float | None = None, tolerance: float = 0.05, **kw) -> Rule:
    return Rule(comparison, "m", "a measure", value, tolerance, "a reason", **kw)


def facts(path_id: str) -> dict:
    return yaml.safe_load((PAPER_FACTS_DIR / f"{path_id}.yaml").read_text())


def test_the_vocabulary():
    assert VOCABULARY == ("reproduced", "reproduced with deviations", "not reproduced",
                          "inconclusive", "not tested")  # fmt: skip


# -- each comparison on hand-made estimates ------------------------------------------------


@pytest.mark.parametrize(
    ("low", "high", "expected"),
    [
        (0.97, 1.0, REPRODUCED),  # the paper's 1.00 inside a CI no wider than the band
        (0.955, 0.99, REPRODUCED),  # 1.00 outside the CI, but the CI inside the band
        (0.80, 0.90, NOT_REPRODUCED),  # the CI excludes the band [0.95, 1.05]
        (1.10, 1.20, NOT_REPRODUCED),  # from above
        (0.86, 0.97, INCONCLUSIVE),  # straddles the band's lower edge
        (0.50, 1.00, INCONCLUSIVE),  # contains 1.00 but is 5x wider than the band
    ],
)
def test_match(low, high, expected):
    assert judge(rule("match", 1.0), ci(low, high)).verdict == expected


def test_match_reason_is_computed_from_the_numbers():
    v = judge(rule("match", 1.0), ci(0.86, 0.94))
    assert v.verdict == NOT_REPRODUCED
    assert v.reason == (
        "the paper's 1.00 lies outside our CI [0.860, 0.940], and the CI excludes the band "
        "1.00 ± 0.05"
    )


@pytest.mark.parametrize(
    ("comparison", "low", "high", "expected"),
    [
        ("at_least", 0.85, 0.95, REPRODUCED),  # lo >= 0.9 - 0.05
        ("at_least", 0.60, 0.84, NOT_REPRODUCED),  # hi < 0.85
        ("at_least", 0.80, 0.95, INCONCLUSIVE),
        ("at_most", 0.00, 0.10, REPRODUCED),  # hi <= 0.05 + 0.05
        ("at_most", 0.11, 0.30, NOT_REPRODUCED),  # lo > 0.10
        ("at_most", 0.05, 0.20, INCONCLUSIVE),
    ],
)
def test_bounds_with_slack(comparison, low, high, expected):
    value = 0.9 if comparison == "at_least" else 0.05
    assert judge(rule(comparison, value), ci(low, high)).verdict == expected


@pytest.mark.parametrize(
    ("comparison", "low", "high", "expected"),
    [
        ("greater", 0.08, 0.20, REPRODUCED),  # the whole CI above the smallest difference
        ("greater", -0.01, 0.01, NOT_REPRODUCED),  # no difference, tight CI around 0
        ("greater", 0.01, 0.04, NOT_REPRODUCED),  # a difference, but smaller than counts
        ("greater", -0.30, -0.10, NOT_REPRODUCED),  # the other way round
        ("greater", -0.30, 0.30, INCONCLUSIVE),  # no difference, wide CI
        ("greater", 0.02, 0.30, INCONCLUSIVE),
        ("less", -0.20, -0.08, REPRODUCED),
        ("less", -0.01, 0.01, NOT_REPRODUCED),
        ("less", 0.10, 0.30, NOT_REPRODUCED),
        ("less", -0.30, 0.30, INCONCLUSIVE),
    ],
)
def test_differences(comparison, low, high, expected):
    assert judge(rule(comparison), ci(low, high)).verdict == expected


def test_not_tested_always_says_why_and_takes_no_estimate():
    r = Rule("not_tested", not_tested="the paper measures no overestimation")
    v = judge(r, None)
    assert (v.verdict, v.reason) == (NOT_TESTED, "the paper measures no overestimation")
    with pytest.raises(ValueError, match="not_tested"):
        judge(r, ci(0.0, 1.0))


def test_a_missing_estimate_is_not_tested_only_with_the_reason():
    with pytest.raises(ValueError, match="missing"):
        judge(rule("match", 1.0), None)
    v = judge(rule("match", 1.0), None, missing="the sweep has not been run")
    assert v.verdict == NOT_TESTED and "the sweep has not been run" in v.reason


def test_a_nan_estimate_is_inconclusive_and_an_inverted_ci_is_refused():
    nan = float("nan")
    assert judge(rule("at_least", 0.9), Estimate(nan, nan, nan, 0)).verdict == INCONCLUSIVE
    with pytest.raises(ValueError, match="CI low"):
        judge(rule("at_least", 0.9), Estimate(0.5, 0.6, 0.4, 2))


def test_deviations_turn_reproduced_into_reproduced_with_deviations_and_are_named():
    passing = ci(0.97, 1.0)
    v = judge(rule("match", 1.0), passing, deviations=["speed floor 0.05 m/s", "random layouts"])
    assert v.verdict == REPRODUCED_WITH_DEVIATIONS
    assert "speed floor 0.05 m/s" in v.reason and "random layouts" in v.reason
    assert v.deviations == ("speed floor 0.05 m/s", "random layouts")
    # the rule's own deviations count too, once each
    r = rule("match", 1.0, deviations=("PyBullet, not Gazebo",))
    v = judge(r, passing, deviations=["PyBullet, not Gazebo"])
    assert v.verdict == REPRODUCED_WITH_DEVIATIONS and v.deviations == ("PyBullet, not Gazebo",)
    # a failure stays a failure, and says what it was measured with
    v = judge(rule("match", 1.0), ci(0.5, 0.6), deviations=["speed floor 0.05 m/s"])
    assert v.verdict == NOT_REPRODUCED and "measured with deviations" in v.reason


# -- the yaml schema -----------------------------------------------------------------------

GOOD = {"metric": "success", "measure": "success rate", "comparison": "at_least",
        "value": 0.9, "tolerance": 0.05, "reason": "no number in the paper"}  # fmt: skip


def test_a_rule_round_trips_through_yaml():
    r = Rule.from_yaml({**GOOD, "deviations": ["a"], "unit": "s"})
    assert r == Rule("at_least", "success", "success rate", 0.9, 0.05, "no number in the paper",
                     "s", ("a",))  # fmt: skip
    assert Rule.from_yaml(r.to_yaml()) == r


@pytest.mark.parametrize(
    ("mapping", "message"),
    [
        ({k: v for k, v in GOOD.items() if k != "tolerance"}, r"rule\.tolerance: missing"),
        ({k: v for k, v in GOOD.items() if k != "reason"}, r"rule\.reason: missing"),
        ({k: v for k, v in GOOD.items() if k != "value"}, r"rule\.value: missing"),
        ({k: v for k, v in GOOD.items() if k != "comparison"}, r"rule\.comparison: missing"),
        ({**GOOD, "comparison": "roughly"}, r"rule\.comparison: unknown 'roughly'"),
        ({**GOOD, "tolerence": 0.1}, r"rule\.tolerence: unknown key"),
        ({**GOOD, "value": True}, r"rule\.value: expected a number"),
        ({**GOOD, "tolerance": -0.1}, r"rule\.tolerance: must be finite and >= 0"),
        ({"comparison": "not_tested"}, r"rule\.not_tested: missing"),
        ({**GOOD, "not_tested": "why"}, r"rule\.not_tested: given for a at_least rule"),
        ("match 1.0", r"rule: expected a mapping"),
    ],
)
def test_rule_from_yaml_fails_loudly_naming_the_key(mapping, message):
    with pytest.raises(ValueError, match=message):
        Rule.from_yaml(mapping)


def test_a_difference_rule_needs_no_value_and_not_tested_needs_only_its_reason():
    assert Rule.from_yaml({**GOOD, "comparison": "greater", "value": None}).value is None
    r = Rule.from_yaml({"comparison": "not_tested", "not_tested": "argued, not measured"})
    assert not r.testable and r.describe() == "not tested: argued, not measured"


@pytest.mark.parametrize(
    ("claims", "message"),
    [
        (None, r"claims: missing"),
        (["A plain string claim, the old schema."], r"claims\[0\]: a str, not a mapping"),
        ([{"id": "a", "text": "t", "source": "s"}], r"claims\[0\] \(a\)\.rule: missing"),
        ([{"id": "a", "text": "t", "rule": GOOD}], r"claims\[0\] \(a\)\.source: missing"),
        ([{"id": "a", "text": "t", "source": "s", "rule": GOOD, "verdict": "reproduced"}],
         r"claims\[0\] \(a\)\.verdict: unknown key"),
        ([{"id": "a b", "text": "t", "source": "s", "rule": GOOD}], r"\.id: not a name"),
        ([{"id": "a", "text": "t", "source": "s", "rule": GOOD}] * 2, r"\.id: repeated"),
        ([{"id": "a", "text": "t", "source": "s", "rule": {**GOOD, "tolerance": "5 %"}}],
         r"claims\[0\] \(a\)\.rule\.tolerance: expected a number"),
    ],
)  # fmt: skip
def test_claims_fail_loudly_naming_the_claim_and_key(claims, message):
    with pytest.raises(ValueError, match=message):
        claim_rules({"claims": claims})


@pytest.mark.parametrize("paper", PAPERS)
def test_every_claim_of_every_paper_has_a_parseable_rule(paper):
    found = verdicts.claims(facts(paper))
    assert len(found) >= 5
    metrics = [c.rule.metric for c in found.values() if c.rule.testable]
    assert len(metrics) == len(set(metrics)), "two claims of one paper read the same metric"
    for claim in found.values():
        assert claim.text and claim.source
        if claim.rule.testable:
            assert claim.rule.reason and claim.rule.measure and claim.rule.metric
        else:
            assert claim.rule.not_tested


def _outcomes(r: Rule) -> tuple[Estimate, Estimate]:
    """A CI that must pass ``r`` and one that must fail it, made from the rule alone."""
    v, t = r.value or 0.0, r.tolerance
    d = max(t, 0.1 * abs(v), 0.1)
    passing, failing = {
        "match": ((v, v), (v + t + d, v + t + 2 * d)),
        "at_least": ((v, v + d), (v - t - 2 * d, v - t - d)),
        "at_most": ((v - d, v), (v + t + d, v + t + 2 * d)),
        "greater": ((t + d, t + 2 * d), (-d, 0.0)),
        "less": ((-t - 2 * d, -t - d), (0.0, d)),
    }[r.comparison]
    return ci(*passing), ci(*failing)


@pytest.mark.parametrize("paper", PAPERS)
def test_every_rule_of_every_paper_can_pass_can_fail_and_can_be_inconclusive(paper):
    """A rule that cannot fail on plausible outcomes is a defect (issue 17)."""
    for cid, r in claim_rules(facts(paper)).items():
        if not r.testable:
            continue
        passing, failing = _outcomes(r)
        expected = REPRODUCED_WITH_DEVIATIONS if r.deviations else REPRODUCED
        assert judge(r, passing).verdict == expected, cid
        assert judge(r, failing).verdict == NOT_REPRODUCED, cid
        wide = ci(min(passing.low, failing.low), max(passing.high, failing.high))
        assert judge(r, wide).verdict == INCONCLUSIVE, cid


# -- the table, recompute, show and the computed conclusions -------------------------------


def claim(r: Rule, cid: str = "success_unseen1") -> Claim:
    return Claim(cid, "The agent reaches 100 % of targets.", "Sec. IV", r, "1.00")


def table() -> pd.DataFrame:
    match = claim(rule("match", 1.0))
    rows = [
        assess(match, ci(0.86, 0.94)),
        assess(match, ci(0.97, 1.0), deviations=["speed floor"], label="with the floor"),
        assess(claim(rule("greater"), "gain"), ci(-0.3, 0.3)),
        assess(claim(Rule("not_tested", not_tested="argued only"), "argued"), None),
        assess(match, None, missing="the deviations sweep has not been run", label="paper's"),
    ]
    return verdict_table(rows)


def test_the_table_has_a_row_per_judged_claim_with_the_columns():
    t = table()
    assert list(t.columns) == list(verdicts.COLUMNS)
    assert list(t["verdict"]) == [NOT_REPRODUCED, REPRODUCED_WITH_DEVIATIONS, INCONCLUSIVE,
                                  NOT_TESTED, NOT_TESTED]  # fmt: skip
    first = t.iloc[0]
    assert (first["ours"], first["ci_low"], first["ci_high"]) == pytest.approx((0.9, 0.86, 0.94))
    assert first["n"] == "3 seeds × 100 episodes" and first["ci_method"] == "hand-made"
    assert (
        first["rule"] == "a measure [m]: equal to the paper's 1.00 within ± 0.05, because a reason"
    )
    assert t.iloc[1]["claim"] == "The agent reaches 100 % of targets (with the floor)"
    assert math.isnan(t.iloc[3]["ours"]) and t.iloc[3]["reason"] == "argued only"


def test_recompute_agrees_with_a_sound_table_also_after_a_csv_round_trip(tmp_path):
    t = table()
    assert recompute(t) == []
    t.to_csv(tmp_path / "t.csv", index=False)
    assert recompute(pd.read_csv(tmp_path / "t.csv", float_precision="round_trip")) == []


def test_recompute_catches_a_verdict_edited_by_hand():
    t = table()
    t.loc[0, "verdict"] = REPRODUCED  # kinder than the numbers
    t.loc[2, "verdict"] = "partly"  # not a word of the vocabulary
    t.loc[3, "rule"] = "any outcome passes"
    problems = recompute(t)
    assert len(problems) == 3
    assert problems[0].startswith("row 0 (success_unseen1): stored 'reproduced', the rule "
                                  "gives 'not reproduced'")  # fmt: skip
    assert "'partly' is not in the vocabulary" in problems[1]
    assert "rule text" in problems[2]


def test_recompute_catches_numbers_edited_by_hand_and_an_unreadable_rule():
    t = table()
    t.loc[0, "ci_high"] = 1.0  # the verdict no longer follows from the stored CI
    spec = json.loads(t.loc[2, "rule_spec"])
    spec["rule"]["comparison"] = "roughly"
    t.loc[2, "rule_spec"] = json.dumps(spec)
    problems = recompute(t)
    assert len(problems) == 2 and "the rule gives 'inconclusive'" in problems[0]
    assert "cannot be judged again" in problems[1]
    assert recompute(t.drop(columns=["rule_spec"]))[0].startswith("columns missing: rule_spec")


def test_show_renders_every_character_and_numbers_to_their_precision(capsys):
    t = table()
    long_reason = "because " + "a long reason " * 20
    t.loc[0, "rule"] = long_reason
    verdicts.show(t)
    out = capsys.readouterr().out
    assert long_reason.strip() in out
    assert "rule_spec" not in out and "..." not in out
    assert "0.860" in out and "0.86 " not in out  # one digit beyond the tolerance's 0.05


def test_found_paragraph_is_assembled_from_the_numbers():
    not_reproduced = assess(claim(rule("match", 1.0)), ci(0.86, 0.94))
    with pytest.raises(ValueError, match="cause"):
        verdicts.found_paragraph(not_reproduced)
    text = verdicts.found_paragraph(
        not_reproduced, cause="the paper's training gives 0.25", see="section 7."
    )
    assert text.startswith("**The agent reaches 100 % of targets** — *not reproduced*.")
    for part in ("The paper: 1.00 (Sec. IV)", "Ours: 0.900, 95 % CI [0.860, 0.940]",
                 "(3 seeds × 100 episodes; hand-made)", "within ± 0.05, because a reason.",
                 "The paper's 1.00 lies outside our CI", "Likely cause: the paper's training "
                 "gives 0.25.", "See section 7."):  # fmt: skip
        assert part in text
    inconclusive = verdicts.found_paragraph(assess(claim(rule("greater")), ci(-0.3, 0.3)))
    assert "Likely cause: our CI is 0.600 wide; more seeds or episodes would narrow it." in (
        inconclusive
    )
    untested = assess(claim(Rule("not_tested", not_tested="argued only")), None)
    assert verdicts.found_paragraph(untested).endswith("— *not tested*. Argued only.")


def test_found_section_counts_the_verdicts_and_keeps_paragraphs_apart():
    md = verdicts.found_section(["First.", "Second."], table())
    assert md == (
        "## What we found\n\nOf 5 judged rows: 1 reproduced with deviations, 1 not reproduced, "
        "1 inconclusive, 2 not tested.\n\nFirst.\n\nSecond.\n"
    )


def test_assess_all_judges_every_claim_in_order_with_its_reason_or_its_deviations():
    claims = {
        "a": Claim("a", "A holds.", "Table 1", Rule("match", "ma", "A", 1.0, 0.05, "why")),
        "b": Claim("b", "B holds.", "Table 1", Rule("match", "mb", "B", 1.0, 0.05, "why")),
        "c": Claim("c", "C holds.", "Sec. 2", Rule("not_tested", not_tested="no simulator")),
        "d": Claim("d", "D holds.", "Fig. 3", Rule("match", "md", "D", 1.0, 0.05, "why")),
    }
    measured = {"ma": ci(0.99, 1.01), "mb": "the run has no B", "md": ci(0.99, 1.01)}
    rows = assess_all(claims, measured, ["a smaller budget"], exempt=("d",))
    assert [r.claim.id for r in rows] == ["a", "b", "c", "d"]
    got = [r.verdict.verdict for r in rows]
    assert got == [REPRODUCED_WITH_DEVIATIONS, NOT_TESTED, NOT_TESTED, REPRODUCED]
    assert rows[1].missing == "the run has no B" and rows[3].deviations == ()
    labelled = assess_all(claims, measured, label="paper profile", measured_only=True)
    assert [r.claim.id for r in labelled] == ["a", "d"]
    assert all(r.label == "paper profile" for r in labelled)


def test_the_papers_value_is_written_to_its_own_precision_beside_a_coarser_tolerance():
    r = rule("match", 0.841, 0.1)
    assert r.decimals == 1 and r.value_decimals == 3
    assert r.criterion() == "equal to the paper's 0.841 within ± 0.1"
    assert r.criterion(legacy=True) == "equal to the paper's 0.8 within ± 0.1"
    assert rule("match", 0.85, 0.05).value_decimals == 2  # no more than the tolerance needs
    assert rule("match", 1 / 3, 0.1).value_decimals == 4  # at most 4
    verdict = judge(r, Estimate(0.25, 0.05, 0.5, 40))
    assert "the paper's 0.841 lies outside our CI [0.05, 0.50]" in verdict.reason
    assert "the band 0.841 ± 0.1" in verdict.reason
    assert rule("at_least", 0.841, 0.1).criterion() == "at least 0.841, with 0.1 slack"


def test_recompute_accepts_a_rule_text_written_before_session_20_and_no_other():
    t = table()
    spec = json.loads(t.loc[0, "rule_spec"])
    spec["rule"] = {**spec["rule"], "value": 0.841, "tolerance": 0.1}
    r = Rule.from_yaml(spec["rule"])
    assert r.describe(legacy=True) != r.describe()  # 0.8 against 0.841
    t.loc[0, "rule_spec"] = json.dumps(spec)
    t.loc[0, "verdict"] = judge(r, Estimate(float(t.loc[0, "ours"]), float(t.loc[0, "ci_low"]),
                                            float(t.loc[0, "ci_high"]), 0)).verdict  # fmt: skip
    for text in (r.describe(), r.describe(legacy=True)):
        t.loc[0, "rule"] = text
        assert recompute(t) == []
    t.loc[0, "rule"] = r.describe().replace("0.841", "0.84")
    assert "rule text" in recompute(t)[0]
