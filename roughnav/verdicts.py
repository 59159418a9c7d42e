"""The verdict protocol, written once for every paper: each claim of ``papers/<id>.yaml``
carries its rule *before* any run, and the verdict is computed from our estimate by that rule.

Vocabulary (:data:`VOCABULARY`): ``reproduced``, ``reproduced with deviations`` (reproduced,
measured with deviations from the paper's setup, which the verdict names), ``not reproduced``,
``inconclusive`` (our CI cannot tell) and ``not tested`` (with the reason why).

The schema of a claim in ``papers/<id>.yaml``::

    claims:
      - id: success_unseen1          # unique key (letters, digits, _): the notebook looks it up
        text: >-                     # the claim, as the paper makes it
          The agent reaches 100 % of targets in an unseen environment.
        source: "Sec. IV, Fig. 4a"   # where the paper makes it
        paper: "1.00 (100 %)"        # optional: what the paper reports, for the table's
                                     # `paper` column (default: the rule's value)
        rule:                        # written before any run; see Rule and judge
          metric: success_unseen1    # the name of the estimate the notebook must supply
          measure: >-                # that metric in words
            success rate over fresh targets in unseen env 1
          comparison: match          # match | at_least | at_most | greater | less | not_tested
          value: 1.0                 # match: the paper's value; at_least/at_most: the
                                     # threshold; greater/less: the paper's difference, if it
                                     # gives one (shown, not judged)
          tolerance: 0.05            # absolute, in the metric's unit (see Rule)
          reason: >-                 # why this tolerance (and threshold)
            the paper reports one unrepeated test
          unit: ""                   # optional, e.g. "s", "goals"
          deviations: []             # optional: deviations any measurement of it needs
          not_tested: ""             # comparison not_tested only, and then required: why

``metric``, ``measure``, ``tolerance`` and ``reason`` are required for every comparison but
``not_tested``; ``value`` for ``match``, ``at_least`` and ``at_most``. A boolean or
qualitative outcome is expressed as a number with a rule (e.g. a success rate ``at_least``
0.9), never as a hand-written True. Unknown keys, a missing key or an unknown comparison raise
:class:`ValueError` naming the key.

In a notebook::

    claims = verdicts.claims(facts)
    rows = [
        verdicts.assess(claims["success_unseen1"], success1, deviations=used),
        verdicts.assess(claims["success_unseen1"], paper_setup, label="the paper's setup"),
    ]
    table = verdicts.verdict_table(rows)
    verdicts.save(table, out)          # reported_vs_ours.csv (full) and .md (formatted)
    verdicts.show(table)
    ...
    Markdown(verdicts.found_section([verdicts.found_paragraph(r, see="section 3") ...], table))

The comparisons, on our estimate's 95 % CI (exactly in :class:`Rule`): ``match`` (reproduced
when the CI lies inside the band value ± tolerance, or holds the paper's value while no wider
than the band; not reproduced when it lies wholly outside the band), ``at_least`` /
``at_most`` (the tolerance is slack on the threshold), ``greater`` / ``less`` (our estimate is
a difference A - B; the tolerance is the smallest difference that counts, so that no
difference with a tight CI fails), ``not_tested``. Whatever the CI cannot decide is
``inconclusive``: a CI that holds the paper's value but is wider than the band proves nothing.

``deviations`` passed to :func:`judge` / :func:`assess` are the ones this run used (e.g. from
its config); the rule's own ``deviations`` are added to them. Where a claim passes only with
deviations, the paper's own setup gets its own row: the same claim assessed on that run's
estimate, with a ``label`` and without those deviations. :func:`recompute` re-derives every
verdict of a saved table from its numbers and its ``rule_spec`` column.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import pandas as pd
from IPython.display import display

from roughnav.evaluation import Estimate
from roughnav.results import out_path

REPRODUCED = "reproduced"
REPRODUCED_WITH_DEVIATIONS = "reproduced with deviations"
NOT_REPRODUCED = "not reproduced"
INCONCLUSIVE = "inconclusive"
NOT_TESTED = "not tested"
VOCABULARY = (REPRODUCED, REPRODUCED_WITH_DEVIATIONS, NOT_REPRODUCED, INCONCLUSIVE, NOT_TESTED)

COMPARISONS = ("match", "at_least", "at_most", "greater", "less", "not_tested")
_TESTABLE = ("metric", "measure", "tolerance", "reason")
_REQUIRED = {
    "match": (*_TESTABLE, "value"),
    "at_least": (*_TESTABLE, "value"),
    "at_most": (*_TESTABLE, "value"),
    "greater": _TESTABLE,
    "less": _TESTABLE,
    "not_tested": ("not_tested",),
}
_RULE_KEYS = ("comparison", "metric", "measure", "value", "tolerance", "reason", "unit",
              "deviations", "not_tested")  # fmt: skip
_CLAIM_KEYS = ("id", "text", "source", "paper", "rule")
_ID = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")

COLUMNS = ("id", "claim", "paper", "ours", "ci_low", "ci_high", "ci_method", "n", "rule",
           "verdict", "reason", "source", "rule_spec")  # fmt: skip
"""The columns of :func:`verdict_table`; ``rule_spec`` (the rule and the run's deviations as
JSON) is what :func:`recompute` judges again, and :func:`show` leaves it out."""


@dataclass(frozen=True)
class Rule:
    """A claim's rule: what is measured (``metric``, ``measure``), how it is compared, the
    paper's value or threshold (``value``), an absolute ``tolerance`` with its ``reason``.

    With our estimate's 95 % CI [lo, hi] (``v`` the value, ``t`` the tolerance):

    - ``match``: ours should equal the paper's ``v`` within ±t. *reproduced* when the whole CI
      lies inside the band [v - t, v + t], or when ``v`` lies inside the CI and the CI is no
      wider than the band (2t); *not reproduced* when the CI lies wholly outside the band;
      *inconclusive* otherwise (the CI straddles an edge of the band, or is wider than it).
    - ``at_least`` (``at_most``): ours should be >= v (<= v), t is slack. *reproduced* when
      lo >= v - t (hi <= v + t); *not reproduced* when hi < v - t (lo > v + t); else
      *inconclusive*.
    - ``greater`` (``less``): ours is a difference A - B, which should exceed t (be below -t):
      t is the smallest difference that counts. *reproduced* when lo > t (hi < -t); *not
      reproduced* when hi <= t (lo >= -t): the CI rules out a difference that counts, so no
      difference with a tight CI around 0 fails; *inconclusive* otherwise (a wide CI).
    - ``not_tested``: always *not tested*, for the reason in ``not_tested``.

    ``deviations``: deviations from the paper's setup that any measurement of this claim
    needs (a reproduced claim is then *reproduced with deviations*).
    """

    comparison: str
    metric: str = ""
    measure: str = ""
    value: float | None = None
    tolerance: float = 0.0
    reason: str = ""
    unit: str = ""
    deviations: tuple[str, ...] = ()
    not_tested: str = ""

    def __post_init__(self) -> None:
        if self.comparison not in COMPARISONS:
            raise ValueError(
                f"rule.comparison: unknown {self.comparison!r}; allowed: {', '.join(COMPARISONS)}"
            )
        if not (math.isfinite(self.tolerance) and self.tolerance >= 0):
            raise ValueError(f"rule.tolerance: must be finite and >= 0, got {self.tolerance}")
        if self.testable and self.not_tested:
            raise ValueError(f"rule.not_tested: given for a {self.comparison} rule")
        for key in _REQUIRED[self.comparison]:
            if key != "tolerance" and getattr(self, key) in (None, ""):
                needs = ", ".join(_REQUIRED[self.comparison])
                raise ValueError(f"rule.{key}: missing (a {self.comparison} rule needs {needs})")

    @property
    def testable(self) -> bool:
        """Whether an estimate is judged (every comparison but ``not_tested``)."""
        return self.comparison != "not_tested"

    @classmethod
    def from_yaml(cls, mapping: Mapping[str, Any]) -> Rule:
        """The rule of a ``rule:`` mapping of ``papers/<id>.yaml`` (the module's schema).

        Raises:
            ValueError: naming the key: not a mapping, an unknown key, a missing key, an
                unknown comparison, a value that is not a number (a bool included).
        """
        if not isinstance(mapping, Mapping):
            raise ValueError(f"rule: expected a mapping, got {type(mapping).__name__}")
        unknown = sorted(set(mapping) - set(_RULE_KEYS))
        if unknown:
            raise ValueError(f"rule.{unknown[0]}: unknown key; allowed: {', '.join(_RULE_KEYS)}")
        if "comparison" not in mapping:
            raise ValueError(f"rule.comparison: missing; one of {', '.join(COMPARISONS)}")
        comparison = mapping["comparison"]
        if comparison not in COMPARISONS:
            raise ValueError(
                f"rule.comparison: unknown {comparison!r}; allowed: {', '.join(COMPARISONS)}"
            )
        for key in _REQUIRED[comparison]:
            if mapping.get(key) in (None, ""):
                needs = ", ".join(_REQUIRED[comparison])
                raise ValueError(f"rule.{key}: missing (a {comparison} rule needs {needs})")
        deviations = mapping.get("deviations") or ()
        if isinstance(deviations, str) or not all(isinstance(d, str) for d in deviations):
            raise ValueError("rule.deviations: expected a list of strings")
        value = mapping.get("value")
        return cls(
            comparison=comparison,
            metric=_text(mapping, "metric"),
            measure=_text(mapping, "measure"),
            value=None if value is None else _number(value, "value"),
            tolerance=_number(mapping.get("tolerance", 0.0), "tolerance"),
            reason=_text(mapping, "reason"),
            unit=_text(mapping, "unit"),
            deviations=tuple(deviations),
            not_tested=_text(mapping, "not_tested"),
        )

    def to_yaml(self) -> dict[str, Any]:
        """The mapping :meth:`from_yaml` reads back to this rule (empty fields left out)."""
        out = {k: v for k, v in asdict(self).items() if v not in (None, "", ())}
        out["comparison"] = self.comparison
        if "deviations" in out:
            out["deviations"] = list(out["deviations"])
        return out

    @property
    def decimals(self) -> int:
        """Decimals to write the rule's numbers with: those of the tolerance (or, with no
        tolerance, of the value, at least 2); measurements get one more."""
        scale = self.tolerance or abs(self.value or 0.0)
        places = _places(scale)
        return places if self.tolerance else max(places, 2)

    @property
    def value_decimals(self) -> int:
        """Decimals to write the paper's value with: :attr:`decimals`, or the value's own where
        it has more (0.841 beside a tolerance of 0.1), at most 4."""
        return max(self.decimals, min(_places(abs(self.value or 0.0)), 4))

    def describe(self, legacy: bool = False) -> str:
        """The rule in words: what is measured, the comparison, value, tolerance and reason
        (``legacy``: as tables written before session 20 have it, the value at the
        tolerance's precision)."""
        if not self.testable:
            return f"not tested: {self.not_tested}"
        needs = f"; needs deviations: {'; '.join(self.deviations)}" if self.deviations else ""
        criterion = self.criterion(legacy)
        return f"{self.measure} [{self.metric}]: {criterion}, because {self.reason}{needs}"

    def criterion(self, legacy: bool = False) -> str:
        """The comparison with its numbers, e.g. "at least 0.90, with 0.05 slack"; the
        paper's value at :attr:`value_decimals` (``legacy``: at :attr:`decimals`)."""
        if not self.testable:
            return "not tested"
        d, u = self.decimals, f" {self.unit}" if self.unit else ""
        v, t = _fmt(self.value, d if legacy else self.value_decimals), _fmt(self.tolerance, d)
        return {
            "match": f"equal to the paper's {v}{u} within ± {t}{u}",
            "at_least": f"at least {v}{u}, with {t}{u} slack",
            "at_most": f"at most {v}{u}, with {t}{u} slack",
            "greater": f"greater than +{t}{u}, the smallest difference that counts",
            "less": f"less than -{t}{u}, the smallest difference that counts",
        }[self.comparison]


@dataclass(frozen=True)
class Verdict:
    """A word of :data:`VOCABULARY`, one sentence computed from the numbers that says why,
    and the deviations the measurement used."""

    verdict: str
    reason: str
    deviations: tuple[str, ...] = ()


@dataclass(frozen=True)
class Claim:
    """One claim of a paper's facts: its ``id``, the ``text``, where the paper makes it
    (``source``), what the paper reports (``paper``, shown in the table) and its ``rule``."""

    id: str
    text: str
    source: str
    rule: Rule
    paper: str = ""


@dataclass(frozen=True)
class Row:
    """A claim judged on one estimate: a row of :func:`verdict_table`. ``label`` tells rows
    of the same claim apart (e.g. "the paper's own setup"); ``missing`` is why there is no
    estimate, where there is none."""

    claim: Claim
    estimate: Estimate | None
    verdict: Verdict
    label: str = ""
    deviations: tuple[str, ...] = ()
    missing: str = ""


def judge(
    rule: Rule,
    estimate: Estimate | None,
    deviations: Sequence[str] = (),
    missing: str | None = None,
) -> Verdict:
    """The verdict of ``rule`` on ``estimate`` (see :class:`Rule` for each comparison).

    ``deviations``: those this run used, added to the rule's own; a reproduced claim with any
    becomes ``reproduced with deviations`` and the reason names them. A NaN estimate is
    ``inconclusive``. No estimate (None) is ``not tested``, and then ``missing`` must say why
    (e.g. "the gamma sweep has not been run at this profile").

    Raises:
        ValueError: an estimate for a ``not_tested`` rule, None without ``missing``, or a CI
            whose low end is above its high end.
    """
    used = tuple(dict.fromkeys([*rule.deviations, *deviations]))
    if not rule.testable:
        if estimate is not None:
            raise ValueError(f"estimate: the rule of {rule.metric or 'this claim'} is not_tested")
        return Verdict(NOT_TESTED, rule.not_tested, used)
    if estimate is None:
        if not missing:
            raise ValueError(f"missing: no estimate of {rule.metric}; say why it is missing")
        return Verdict(NOT_TESTED, f"no measurement of {rule.metric}: {missing}", used)
    lo, hi = float(estimate.low), float(estimate.high)
    if lo > hi:
        raise ValueError(f"estimate: CI low {lo} is above its high {hi}")
    if any(math.isnan(x) for x in (estimate.value, lo, hi)):
        verdict, reason = INCONCLUSIVE, f"our estimate of {rule.metric} is not a number"
    else:
        verdict, reason = _COMPARE[rule.comparison](rule, lo, hi)
    if used and verdict == REPRODUCED:
        verdict, reason = (
            REPRODUCED_WITH_DEVIATIONS,
            f"{reason}; with deviations: {'; '.join(used)}",
        )
    elif used:
        reason = f"{reason}; measured with deviations: {'; '.join(used)}"
    return Verdict(verdict, reason, used)


def _match(rule: Rule, lo: float, hi: float) -> tuple[str, str]:
    v, t, d = float(rule.value), rule.tolerance, rule.decimals  # type: ignore[arg-type]
    vd = rule.value_decimals
    ci, band = _ci(lo, hi, d + 1), f"the band {_fmt(v, vd)} ± {_fmt(t, d)}"
    inside = lo <= v <= hi
    paper = f"the paper's {_fmt(v, vd)} lies {'inside' if inside else 'outside'} our CI {ci}"
    if v - t <= lo and hi <= v + t:
        return REPRODUCED, f"{paper}, and the CI lies inside {band}"
    if inside and hi - lo <= 2 * t:
        return REPRODUCED, f"{paper}, which is no wider than {band}"
    if hi < v - t or lo > v + t:
        return NOT_REPRODUCED, f"{paper}, and the CI excludes {band}"
    if inside:
        return INCONCLUSIVE, f"{paper}, but the CI is wider ({_fmt(hi - lo, d + 1)}) than {band}"
    return INCONCLUSIVE, f"{paper}, and the CI straddles an edge of {band}"


def _bound(rule: Rule, lo: float, hi: float) -> tuple[str, str]:
    v, t, d = float(rule.value), rule.tolerance, rule.decimals  # type: ignore[arg-type]
    vd = rule.value_decimals
    ci = _ci(lo, hi, d + 1)
    if rule.comparison == "at_least":
        edge, bar = v - t, f"{_fmt(v, vd)} - {_fmt(t, d)} = {_fmt(v - t, vd)}"
        if lo >= edge:
            return REPRODUCED, f"our CI {ci} lies at or above {bar}"
        if hi < edge:
            return NOT_REPRODUCED, f"our CI {ci} lies wholly below {bar}"
        return INCONCLUSIVE, f"our CI {ci} straddles {bar}"
    edge, bar = v + t, f"{_fmt(v, vd)} + {_fmt(t, d)} = {_fmt(v + t, vd)}"
    if hi <= edge:
        return REPRODUCED, f"our CI {ci} lies at or below {bar}"
    if lo > edge:
        return NOT_REPRODUCED, f"our CI {ci} lies wholly above {bar}"
    return INCONCLUSIVE, f"our CI {ci} straddles {bar}"


def _difference(rule: Rule, lo: float, hi: float) -> tuple[str, str]:
    t, d = rule.tolerance, rule.decimals
    ci = f"the CI of the difference {_ci(lo, hi, d + 1)}"
    if rule.comparison == "greater":
        bar = f"+{_fmt(t, d)}, the smallest difference that counts"
        if lo > t:
            return REPRODUCED, f"{ci} lies above {bar}"
        if hi <= t:
            return NOT_REPRODUCED, f"{ci} rules out a difference above {bar}"
        return INCONCLUSIVE, f"{ci} straddles {bar}"
    bar = f"-{_fmt(t, d)}, the smallest difference that counts"
    if hi < -t:
        return REPRODUCED, f"{ci} lies below {bar}"
    if lo >= -t:
        return NOT_REPRODUCED, f"{ci} rules out a difference below {bar}"
    return INCONCLUSIVE, f"{ci} straddles {bar}"


_COMPARE = {
    "match": _match,
    "at_least": _bound,
    "at_most": _bound,
    "greater": _difference,
    "less": _difference,
}


def claims(facts: Mapping[str, Any]) -> dict[str, Claim]:
    """Every claim of a paper's facts (its loaded ``papers/<id>.yaml``), by id, in order.

    Raises:
        ValueError: naming the claim and the key: no ``claims`` list, a claim that is not a
            mapping (a plain string of the old schema), a missing or unknown key, a repeated
            or malformed id, or a rule :meth:`Rule.from_yaml` refuses.
    """
    items = facts.get("claims")
    if not isinstance(items, list) or not items:
        raise ValueError("claims: missing or empty; a list of {id, text, source, rule}")
    out: dict[str, Claim] = {}
    for i, item in enumerate(items):
        where = f"claims[{i}]"
        if not isinstance(item, Mapping):
            raise ValueError(
                f"{where}: a {type(item).__name__}, not a mapping {{id, text, source, rule}}"
            )
        where = f"claims[{i}] ({item.get('id', '?')})"
        unknown = sorted(set(item) - set(_CLAIM_KEYS))
        if unknown:
            raise ValueError(
                f"{where}.{unknown[0]}: unknown key; allowed: {', '.join(_CLAIM_KEYS)}"
            )
        for key in ("id", "text", "source", "rule"):
            if item.get(key) in (None, ""):
                raise ValueError(f"{where}.{key}: missing")
        cid = str(item["id"])
        if not _ID.match(cid) or cid in out:
            raise ValueError(
                f"{where}.id: {'repeated' if cid in out else 'not a name of letters, digits and _'}"
            )
        try:
            rule = Rule.from_yaml(item["rule"])
        except ValueError as err:
            raise ValueError(f"{where}.{err}") from err
        paper = str(
            item.get("paper")
            or (_fmt(rule.value, rule.value_decimals) if rule.comparison == "match" else "")
        )
        out[cid] = Claim(cid, str(item["text"]).strip(), str(item["source"]), rule, paper)
    return out


def claim_rules(facts: Mapping[str, Any]) -> dict[str, Rule]:
    """The rule of every claim in a paper's facts, by claim id (see :func:`claims`)."""
    return {cid: claim.rule for cid, claim in claims(facts).items()}


def assess(
    claim: Claim,
    estimate: Estimate | None,
    deviations: Sequence[str] = (),
    *,
    label: str = "",
    missing: str | None = None,
) -> Row:
    """``claim`` judged on ``estimate`` (:func:`judge`), as a row of :func:`verdict_table`."""
    verdict = judge(claim.rule, estimate, deviations, missing)
    return Row(claim, estimate, verdict, label, tuple(deviations), missing or "")


def assess_all(
    claims: Mapping[str, Claim],
    measured: Mapping[str, Estimate | str],
    deviations: Sequence[str] = (),
    *,
    label: str = "",
    measured_only: bool = False,
    exempt: Sequence[str] = (),
) -> list[Row]:
    """Every claim judged by its rule on ``measured[rule.metric]`` with the run's
    ``deviations``, in claim order; a text there, or no entry, is why it is not tested (a
    ``not_tested`` rule says its own reason). ``exempt`` names claims judged without the
    run's deviations (a comparison of two policies on the same runs, say). With
    ``measured_only`` (a further, labelled row set, e.g. another profile's run) only the
    claims with an estimate get a row."""
    rows = []
    for claim in claims.values():
        rule = claim.rule
        got = measured.get(rule.metric, f"this notebook computes no {rule.metric}")
        dev = () if claim.id in exempt else deviations
        if isinstance(got, Estimate) and rule.testable:
            rows.append(assess(claim, got, dev, label=label))
        elif not measured_only:
            missing = got if rule.testable else None
            rows.append(assess(claim, None, dev if missing else (), label=label, missing=missing))
    return rows


def verdict_table(rows: Sequence[Row]) -> pd.DataFrame:
    """The ``reported_vs_ours`` table: one row per judged claim, the columns of
    :data:`COLUMNS`; numbers are kept at full precision (:func:`show` formats them)."""
    records = []
    for row in rows:
        est, rule = row.estimate, row.claim.rule
        nan = float("nan")
        spec = {
            "rule": rule.to_yaml(),
            "deviations": list(row.deviations),
            "missing": row.missing or None,
        }
        records.append(
            {
                "id": row.claim.id,
                "claim": f"{_sentence(row.claim.text)} ({row.label})"
                if row.label
                else row.claim.text,
                "paper": row.claim.paper,
                "ours": est.value if est else nan,
                "ci_low": est.low if est else nan,
                "ci_high": est.high if est else nan,
                "ci_method": est.method if est else "",
                "n": (est.n or f"{est.n_runs} seeds") if est else "",
                "rule": rule.describe(),
                "verdict": row.verdict.verdict,
                "reason": row.verdict.reason,
                "source": row.claim.source,
                "rule_spec": json.dumps(spec, ensure_ascii=False, sort_keys=True),
            }
        )
    return pd.DataFrame(records, columns=list(COLUMNS))


def recompute(table: pd.DataFrame) -> list[str]:
    """Judge every row of a ``reported_vs_ours`` table again from its stored numbers
    (``ours``, ``ci_low``, ``ci_high``) and ``rule_spec``; the disagreements, one line each:
    a verdict outside the vocabulary, a verdict the rule does not give, a rule text that is
    not its rule's, a row whose rule cannot be read. Empty when the table is sound."""
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        return [f"columns missing: {', '.join(missing)} (not a table of verdict_table)"]
    problems = []
    for i, row in enumerate(table.to_dict("records")):
        where = f"row {i} ({row['id']})"
        if row["verdict"] not in VOCABULARY:
            problems.append(f"{where}: verdict {row['verdict']!r} is not in the vocabulary")
            continue
        try:
            spec = json.loads(row["rule_spec"])
            rule = Rule.from_yaml(spec["rule"])
            est = None
            if rule.testable and not spec.get("missing"):
                est = Estimate(float(row["ours"]), float(row["ci_low"]), float(row["ci_high"]), 0)
            again = judge(rule, est, spec.get("deviations", ()), spec.get("missing"))
        except (ValueError, TypeError, KeyError) as err:
            problems.append(f"{where}: its rule cannot be judged again: {err}")
            continue
        if again.verdict != row["verdict"]:
            problems.append(
                f"{where}: stored {row['verdict']!r}, the rule gives "
                f"{again.verdict!r} ({again.reason})"
            )
        if row["rule"] not in (rule.describe(), rule.describe(legacy=True)):
            problems.append(f"{where}: the rule text is not its rule_spec's")
    return problems


def show(table: pd.DataFrame) -> None:
    """Display a ``reported_vs_ours`` table in full (no truncated text, every row and
    column), each row's numbers to its rule's precision, without ``rule_spec``."""
    with pd.option_context(
        "display.max_colwidth",
        None,
        "display.max_rows",
        None,
        "display.max_columns",
        None,
        "display.width",
        None,
    ):
        display(_formatted(table))


def save(table: pd.DataFrame, out_dir: str | Path, name: str = "reported_vs_ours") -> Path:
    """Write ``<name>.csv`` (every column at full precision, what :func:`recompute` and the
    protocol check read) and ``<name>.md`` (as :func:`show` displays it); returns the CSV."""
    csv = out_path(out_dir, f"{name}.csv")
    table.to_csv(csv, index=False)
    text = _formatted(table).to_markdown(index=False, disable_numparse=True)
    out_path(out_dir, f"{name}.md").write_text(text + "\n")
    return csv


def _formatted(table: pd.DataFrame) -> pd.DataFrame:
    out = table.drop(columns=["rule_spec"]).astype(object)
    for i, spec in enumerate(table["rule_spec"]):
        d = Rule.from_yaml(json.loads(spec)["rule"]).decimals + 1
        for col in ("ours", "ci_low", "ci_high"):
            out.iat[i, out.columns.get_loc(col)] = _fmt(table[col].iloc[i], d)
    return out


def found_paragraph(row: Row, *, cause: str | None = None, see: str | None = None) -> str:
    """One paragraph of the "What we found" section, assembled from ``row``: the claim, the
    verdict, the paper's number and ours with its CI, n and method, the rule's reason; the
    likely ``cause`` where not reproduced (required then; for an inconclusive verdict the CI's
    width is named if no cause is given); and where to ``see`` it (a cell, figure or sweep).

    Raises:
        ValueError: a ``not reproduced`` verdict without a ``cause``.
    """
    claim, est, verdict = row.claim, row.estimate, row.verdict
    if verdict.verdict == NOT_REPRODUCED and not cause:
        raise ValueError(f"cause: {claim.id} is not reproduced; say its most likely cause")
    label = f" ({row.label})" if row.label else ""
    parts = [f"**{_sentence(claim.text)}**{label} — *{verdict.verdict}*."]
    if claim.rule.testable and est is not None:
        d = claim.rule.decimals + 1
        unit = f" {claim.rule.unit}" if claim.rule.unit else ""
        paper = f"The paper: {claim.paper} ({claim.source}). " if claim.paper else ""
        parts.append(
            f"{paper}Ours: {_fmt(est.value, d)}{unit}, 95 % CI {_ci(est.low, est.high, d)} "
            f"({est.n or f'{est.n_runs} seeds'}; {est.method or 'method not recorded'})."
        )
        parts.append(
            f"The rule, set before the run: {claim.rule.criterion()}, because "
            f"{_sentence(claim.rule.reason)}. {_capital(verdict.reason)}."
        )
        if verdict.verdict == INCONCLUSIVE and not cause:
            cause = (
                f"our CI is {_fmt(est.high - est.low, d)}{unit} wide; more seeds or "
                "episodes would narrow it"
            )
    else:
        parts.append(f"{_capital(verdict.reason)}.")
    if cause:
        parts.append(f"Likely cause: {_sentence(cause)}.")
    if see:
        parts.append(f"See {_sentence(see)}.")
    return " ".join(parts)


def found_section(paragraphs: Sequence[str], table: pd.DataFrame | None = None) -> str:
    """The "What we found" section as Markdown (for ``IPython.display.Markdown``): with
    ``table``, first a line counting its verdicts; then one paragraph per claim."""
    blocks = ["## What we found"]
    if table is not None:
        counts = table["verdict"].value_counts()
        tally = ", ".join(f"{counts[v]} {v}" for v in VOCABULARY if v in counts)
        blocks.append(f"Of {len(table)} judged rows: {tally}.")
    return "\n\n".join([*blocks, *paragraphs]) + "\n"


def _text(mapping: Mapping[str, Any], key: str) -> str:
    value = mapping.get(key) or ""
    if not isinstance(value, str):
        raise ValueError(f"rule.{key}: expected text, got {type(value).__name__}")
    return " ".join(value.split())


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"rule.{key}: expected a number, got {value!r}")
    return float(value)


def _places(x: float) -> int:
    """The decimals ``x`` is written with (at most 6)."""
    return next((d for d in range(7) if abs(round(x, d) - x) <= 1e-9 * x), 6)


def _fmt(x: float | None, decimals: int) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{x:.{decimals}f}"


def _ci(lo: float, hi: float, decimals: int) -> str:
    return f"[{_fmt(lo, decimals)}, {_fmt(hi, decimals)}]"


def _sentence(text: str) -> str:
    """``text`` without its final full stop, so that paragraphs add their own."""
    return text.strip().rstrip(".")


def _capital(text: str) -> str:
    """``text`` as a sentence: its first letter capitalised, without its final full stop."""
    text = _sentence(text)
    return text[:1].upper() + text[1:]
