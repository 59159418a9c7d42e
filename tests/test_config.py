"""Config and profile validation: every paper's config, profiles touch budgets only."""

import dataclasses

import pytest

from roughnav import registry
from roughnav.config import PROFILES, ParameterError, valid_values

ALL = list(registry.REGISTRY.values())


@pytest.mark.parametrize("paper", ALL, ids=lambda p: p.paper_id)
def test_every_profile_resolves_and_only_changes_budgets(paper):
    cls = paper.config
    default = cls()
    for profile in PROFILES:
        cfg = cls.for_profile(profile)
        for f in dataclasses.fields(cls):
            if not f.metadata.get("budget"):
                assert getattr(cfg, f.name) == getattr(default, f.name), (profile, f.name)
        assert set(cls.PROFILES.get(profile, {})) <= set(cls.budget_fields())


@pytest.mark.parametrize("paper", ALL, ids=lambda p: p.paper_id)
def test_every_field_has_description_and_source(paper):
    for row in paper.config.describe():
        assert row["help"].strip(), row["name"]
        assert row["source"].strip(), row["name"]


@pytest.mark.parametrize("paper", ALL, ids=lambda p: p.paper_id)
def test_every_field_declares_its_valid_values(paper):
    """Issue 22, case 3: numbers (and tuples of them) a range, strings their choices."""
    for f in dataclasses.fields(paper.config):
        if f.type == "bool":
            continue
        assert valid_values(f), f"{paper.paper_id}.{f.name} declares no range or choices"


HOSTILE = [
    ("batch_size", 0, "must be"),
    ("learning_rate", -1e-3, "must be in (0, 1]"),
    ("learning_rate", float("nan"), "must be a finite number"),
    ("learning_rate", float("inf"), "must be a finite number"),
    ("buffer_size", 0, "must be"),
    ("net_arch", (), "needs at least one item"),
    ("net_arch", (64, 0), "must be"),
    ("gamma", 1.0, "must be in (0, 1)"),
    ("train_freq", 0, "must be"),
    ("seeds", (2**32,), "must be in [0, "),  # 2**32 (SEED_BOUNDS), or a paper's own bound
    ("seeds", (float("inf"),), "expected an integer"),
]


@pytest.mark.parametrize("paper", ALL, ids=lambda p: p.paper_id)
@pytest.mark.parametrize(("name", "value", "message"), HOSTILE, ids=lambda x: repr(x)[:20])
def test_a_value_outside_a_fields_range_is_refused_naming_it(paper, name, value, message):
    if name not in paper.config.field_names():
        pytest.skip(f"{paper.paper_id} has no {name}")
    with pytest.raises(ParameterError) as info:
        registry.resolve(paper.paper_id, "smoke", overrides={name: value})
    assert str(info.value).startswith(f"{name}: ") and message in str(info.value)


def test_a_tuple_of_choices_checks_each_item():
    with pytest.raises(ParameterError, match=r"^train_worlds: 'D' not allowed; allowed: A, B"):
        registry.resolve("td3_skid_steer", "smoke", overrides={"train_worlds": ["B", "D"]})
    cfg = registry.resolve("td3_skid_steer", "smoke", overrides={"compare_robots": []})
    assert cfg.compare_robots == ()


@pytest.mark.parametrize("paper", ALL, ids=lambda p: p.paper_id)
def test_facts_file_has_citation_and_sources(paper):
    facts = paper.facts()
    assert facts["paper_id"] == paper.paper_id
    assert facts["citation"]
    for name, entry in facts.get("reported", {}).items():
        if "value" in entry:
            assert entry.get("source"), name
            continue
        # a table (e.g. Table I by environment): every row carries its numbers and its source
        assert entry, name
        for row, fields in entry.items():
            assert isinstance(fields, dict) and fields.get("source"), f"{name}.{row}"
            assert set(fields) - {"source"}, f"{name}.{row} has no numbers"


PAPER = "ddpg_mapless"


def test_unknown_profile_names_allowed_values():
    with pytest.raises(ParameterError, match=r"profile: unknown profile 'nope'; allowed: smoke"):
        registry.resolve(PAPER, "nope")


def test_unknown_paper_names_allowed_values():
    with pytest.raises(ParameterError, match=r"papers: unknown paper 'nope'; allowed: .*ddpg"):
        registry.resolve("nope", "quick")


def test_unknown_parameter_is_rejected():
    with pytest.raises(ParameterError, match=r"^gama: unknown parameter; allowed: .*gamma"):
        registry.resolve(PAPER, "quick", overrides={"gama": 0.9})


@pytest.mark.parametrize("bad", [0, -3])
def test_non_positive_budget_is_rejected(bad):
    with pytest.raises(ParameterError, match=r"^eval_targets: must be a positive number"):
        registry.resolve(PAPER, "smoke", overrides={"eval_targets": bad})


def test_wrong_type_and_range_are_rejected():
    with pytest.raises(ParameterError, match=r"^steps_stage_a: expected an integer"):
        registry.resolve(PAPER, "smoke", overrides={"steps_stage_a": 2.5})
    with pytest.raises(ParameterError, match=r"^gamma: must be in \(0, 1\)"):
        registry.resolve(PAPER, "smoke", overrides={"gamma": 1.5})
    with pytest.raises(ParameterError, match=r"^net_arch: expected an integer"):
        registry.resolve(PAPER, "smoke", overrides={"net_arch": ["wide"]})


def test_overrides_are_coerced_to_the_field_types():
    cfg = registry.resolve(PAPER, "smoke", overrides={"net_arch": [16, 16], "gamma": 0.9})
    assert cfg.net_arch == (16, 16) and cfg.gamma == 0.9


def test_an_integer_written_as_yaml_reads_1e5_is_taken_and_a_word_is_not():
    cfg = registry.resolve(PAPER, "smoke", overrides={"steps_stage_a": "1e3"})
    assert cfg.steps_stage_a == 1000 and isinstance(cfg.steps_stage_a, int)
    for bad in ("2.5e0", "many"):
        with pytest.raises(ParameterError, match=r"^steps_stage_a: expected an integer"):
            registry.resolve(PAPER, "smoke", overrides={"steps_stage_a": bad})


def test_a_tuple_of_choices_names_each_once():
    cfg = registry.resolve("td3_skid_steer", "smoke", overrides={"train_worlds": ["A", "B"]})
    assert cfg.train_worlds == ("A", "B")
    with pytest.raises(ParameterError, match=r"^train_worlds: give each value once"):
        registry.resolve("td3_skid_steer", "smoke", overrides={"train_worlds": ["B", "B"]})


def test_seeds_are_validated_and_override_the_profile():
    cfg = registry.resolve(PAPER, "smoke", seeds=[3, 4])
    assert cfg.seeds == (3, 4)
    for bad, msg in (
        ([], "at least one"),
        ([1, 1], "distinct"),
        ([-1], r"in \[0, 4294967296\)"),
        ([2**32], r"in \[0, 4294967296\)"),
    ):
        with pytest.raises(ParameterError, match=rf"^seeds: .*{msg}"):
            registry.resolve(PAPER, "smoke", seeds=bad)


def test_profiles_scale_budgets():
    smoke = registry.resolve(PAPER, "smoke")
    quick = registry.resolve(PAPER, "quick")
    paper = registry.resolve(PAPER, "paper")
    assert smoke.steps_stage_a < quick.steps_stage_a < paper.steps_stage_a
    assert len(smoke.seeds) < len(quick.seeds) < len(paper.seeds)


def test_configs_are_frozen():
    cfg = registry.resolve(PAPER, "smoke")
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.eval_targets = 3
