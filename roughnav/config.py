"""Typed, frozen experiment configs with profiles.

Every paper has one frozen dataclass deriving from :class:`PaperConfig`. Each field is declared
with :func:`param`, which records a one-line description and the field's source in the paper
(or ``"unstated; our choice because ..."``). Fields marked ``budget=True`` are the only ones a
profile may change: a profile (``smoke``, ``quick``, ``paper``) scales budgets, never the task.

The defaults of a config are the paper's own setup, i.e. the ``paper`` profile. Profiles are
mappings of budget-field overrides, and user overrides (papermill parameters, ``-p name=value``)
are applied on top and validated here, before any work starts.
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Self

import yaml

from roughnav.paths import NOTEBOOKS_DIR, PAPER_FACTS_DIR

if TYPE_CHECKING:
    import pandas as pd

PROFILES: tuple[str, ...] = ("smoke", "quick", "paper")
"""The profiles every paper offers, cheapest first."""


class ParameterError(ValueError):
    """A bad parameter: the message names the parameter and the allowed values."""

    def __init__(self, parameter: str, message: str) -> None:
        self.parameter = parameter
        super().__init__(f"{parameter}: {message}")


@dataclass(frozen=True)
class Bounds:
    """The valid range of a numeric field (of each item, for a tuple field), and how few items
    a tuple field may have. ``None`` leaves that side open; NaN and infinities never pass."""

    at_least: float | None = None
    above: float | None = None
    at_most: float | None = None
    below: float | None = None
    min_items: int = 1

    @property
    def declared(self) -> bool:
        """Whether any side of the range is stated."""
        return any(v is not None for v in (self.at_least, self.above, self.at_most, self.below))

    def __str__(self) -> str:
        def number(x: float) -> str:
            return str(int(x)) if float(x).is_integer() else f"{x:g}"

        low = (
            f"[{number(self.at_least)}"
            if self.at_least is not None
            else f"({number(self.above)}"
            if self.above is not None
            else "(-inf"
        )
        high = (
            f"{number(self.at_most)}]"
            if self.at_most is not None
            else f"{number(self.below)})"
            if self.below is not None
            else "inf)"
        )
        return f"{low}, {high}"

    def check(self, name: str, value: float) -> None:
        """Raise :class:`ParameterError` unless ``value`` lies in the range."""
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(name, f"must be a finite number, got {value!r}")
        ok = (
            (self.at_least is None or value >= self.at_least)
            and (self.above is None or value > self.above)
            and (self.at_most is None or value <= self.at_most)
            and (self.below is None or value < self.below)
        )
        if not ok:
            raise ParameterError(name, f"must be {self.words()}, got {value!r}")

    def words(self) -> str:
        """The range as a phrase: "a positive number", "in [0, 1)", ..."""
        sides = (self.at_least, self.above, self.at_most, self.below)
        if sides == (None, 0, None, None):
            return "a positive number"
        if sides == (0, None, None, None):
            return "a non-negative number"
        return f"in {self}"


POSITIVE = Bounds(above=0)
"""What a budget field is unless it says otherwise: a positive number (each item positive)."""


def param(
    default: Any,
    help: str,
    source: str,
    *,
    budget: bool = False,
    choices: tuple[Any, ...] | None = None,
    at_least: float | None = None,
    above: float | None = None,
    at_most: float | None = None,
    below: float | None = None,
    min_items: int = 1,
) -> Any:
    """Declare a config field with its description, its source in the paper and its valid
    values, checked before any work starts.

    Every field says what it accepts: numbers (and the items of a tuple of numbers) a range,
    through ``at_least`` / ``above`` (the low side, closed / open) and ``at_most`` / ``below``
    (the high side); strings (and the items of a tuple of strings) their ``choices``. A budget
    field without a range must be positive. Tuples need ``min_items`` items (default 1); a
    tuple of choices names each choice at most once.

    Args:
        default: the paper's value (the ``paper`` profile).
        help: one line saying what the field controls.
        source: where the value comes from ("Table 2", "Sec. III-B", or
            "unstated; our choice because ...").
        budget: whether profiles may change it (steps, episodes, seeds, evaluation size).
        choices: the allowed values, if the field is categorical.
    """
    bounds = Bounds(at_least, above, at_most, below, min_items)
    if budget and not bounds.declared:
        bounds = dataclasses.replace(POSITIVE, min_items=min_items)
    metadata = {
        "help": help,
        "source": source,
        "budget": budget,
        "choices": choices,
        "bounds": bounds,
    }
    if isinstance(default, list | dict | set):
        raise TypeError("use tuples or frozen values for config defaults")
    return dataclasses.field(default=default, metadata=metadata)


def valid_values(f: dataclasses.Field[Any]) -> str:
    """What field ``f`` accepts, in words: its choices or its range ("" where it says none)."""
    choices = f.metadata.get("choices")
    if choices is not None:
        return _list(choices)
    bounds = f.metadata.get("bounds")
    return str(bounds) if bounds is not None and bounds.declared else ""


DEVICES: tuple[str, ...] = ("auto", "cpu", "cuda")
"""What a config's ``device`` field may say (see :func:`roughnav.devices.resolve_device`)."""


def device_param() -> Any:
    """The ``device`` field of a config whose trainers use torch: auto, cpu or cuda."""
    return param(
        "auto",
        "torch device of the learners (auto: CUDA when available)",
        "our choice",
        choices=DEVICES,
    )


SEED_BOUNDS = {"at_least": 0, "below": 2**32}
"""A training seed: what numpy's and torch's generators accept."""


def _coerce(name: str, annotation: Any, value: Any) -> Any:
    """Convert ``value`` to the field's annotated type, or raise :class:`ParameterError`."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(annotation)
        if value is None and type(None) in options:
            return None
        errors = []
        for option in options:
            if option is type(None):
                continue
            try:
                return _coerce(name, option, value)
            except ParameterError as exc:
                errors.append(str(exc))
        raise ParameterError(name, f"{value!r} does not fit {annotation}")
    if origin is tuple:
        if isinstance(value, str | bytes) or not isinstance(value, tuple | list):
            value = (value,)
        args = typing.get_args(annotation)
        item_type = args[0] if args else Any
        return tuple(_coerce(name, item_type, v) for v in value)
    if annotation is Any:
        return value
    if annotation is bool:
        if isinstance(value, bool):
            return value
        raise ParameterError(name, f"expected true or false, got {value!r}")
    if annotation is int:
        if isinstance(value, str):  # YAML 1.1 reads 1e5 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                raise ParameterError(name, f"expected an integer, got {value!r}") from None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(name, f"expected an integer, got {value!r}")
        if (isinstance(value, float) and not math.isfinite(value)) or int(value) != value:
            raise ParameterError(name, f"expected an integer, got {value!r}")
        return int(value)
    if annotation is float:
        if isinstance(value, str):  # YAML 1.1 reads 1e-3 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                raise ParameterError(name, f"expected a number, got {value!r}") from None
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(name, f"expected a number, got {value!r}")
        return float(value)
    if annotation is str:
        if not isinstance(value, str):
            raise ParameterError(name, f"expected a string, got {value!r}")
        return value
    return value


@dataclasses.dataclass(frozen=True)
class PaperConfig:
    """Base of every paper's config: the seeds, plus validation and profile resolution.

    Subclasses add their fields with :func:`param` and set ``PROFILES`` to a mapping from
    profile name to budget-field overrides (``paper`` is usually empty: the defaults are the
    paper's).
    """

    seeds: tuple[int, ...] = param(
        (0, 1, 2, 3, 4),
        "independent training seeds; every table aggregates over them",
        "unstated in most papers; five seeds as rliable recommends as a minimum",
        budget=True,
        **SEED_BOUNDS,
    )

    PROFILES: ClassVar[Mapping[str, Mapping[str, Any]]] = {"smoke": {}, "quick": {}, "paper": {}}
    HEADLINE: ClassVar[str] = ""
    """Name of the metric shown in ``roughnav reproduce``'s summary table."""
    HEADLINE_CLAIM: ClassVar[str] = ""
    """The claim (id, or its rule's metric) results/README.md leads with; "" for the claim
    that judges ``HEADLINE``."""

    def __post_init__(self) -> None:
        self.validate()

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def budget_fields(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls) if f.metadata.get("budget"))

    @classmethod
    def describe(cls) -> list[dict[str, Any]]:
        """One row per field: name, default, help, source, whether it is a budget."""
        return [
            {
                "name": f.name,
                "default": f.default,
                "help": f.metadata.get("help", ""),
                "source": f.metadata.get("source", ""),
                "budget": bool(f.metadata.get("budget")),
                "valid": valid_values(f),
            }
            for f in dataclasses.fields(cls)
        ]

    @classmethod
    def for_profile(
        cls,
        profile: str,
        seeds: tuple[int, ...] | list[int] | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> Self:
        """The config of ``profile`` with ``seeds`` and ``overrides`` applied and validated."""
        if profile not in PROFILES:
            raise ParameterError(
                "profile", f"unknown profile {profile!r}; allowed: {_list(PROFILES)}"
            )
        values: dict[str, Any] = dict(cls.PROFILES.get(profile, {}))
        for name, value in (overrides or {}).items():
            if name not in cls.field_names():
                raise ParameterError(
                    name, f"unknown parameter; allowed: {_list(cls.field_names())}"
                )
            values[name] = value
        if seeds is not None:
            values["seeds"] = seeds
        hints = typing.get_type_hints(cls)
        coerced = {name: _coerce(name, hints[name], value) for name, value in values.items()}
        return cls(**coerced)

    def validate(self) -> None:
        """Fail fast on a bad value, naming the parameter and the allowed values."""
        hints = typing.get_type_hints(type(self))
        for f in dataclasses.fields(self):
            value = _coerce(f.name, hints[f.name], getattr(self, f.name))
            object.__setattr__(self, f.name, value)
            check_field(f, value)
        if len(set(self.seeds)) != len(self.seeds):
            raise ParameterError("seeds", f"seeds must be distinct, got {self.seeds}")

    def table(self) -> pd.DataFrame:
        """This configuration as the table a notebook shows: name, value, the values it
        accepts, help, source, and whether profiles may change it."""
        import pandas as pd  # heavy: only here, so that importing a config stays cheap

        values = [getattr(self, name) for name in self.field_names()]
        return pd.DataFrame(self.describe()).assign(value=values)[
            ["name", "value", "valid", "help", "source", "budget"]
        ]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able values of every field."""
        return {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()
        }


def check_field(f: dataclasses.Field[Any], value: Any) -> None:
    """Raise :class:`ParameterError` unless ``value`` is one field ``f`` accepts: one of its
    choices, inside its range, and (for a tuple) with enough items that all pass."""
    items = value if isinstance(value, tuple) else (value,)
    bounds: Bounds | None = f.metadata.get("bounds")
    if isinstance(value, tuple) and bounds is not None and len(value) < bounds.min_items:
        count = "one item" if bounds.min_items == 1 else f"{bounds.min_items} items"
        raise ParameterError(f.name, f"needs at least {count}, got {value!r}")
    choices = f.metadata.get("choices")
    if isinstance(value, tuple) and choices is not None and len(set(value)) != len(value):
        raise ParameterError(f.name, f"give each value once, got {value!r}")
    for item in items:
        if choices is not None and item not in choices:
            raise ParameterError(f.name, f"{item!r} not allowed; allowed: {_list(choices)}")
        if isinstance(item, int | float) and not isinstance(item, bool) and bounds is not None:
            bounds.check(f.name, item)


@dataclass(frozen=True)
class TrainParams:
    """Base of every paper's run parameters: a frozen dataclass, saved to ``train.json`` by
    :func:`params_to_json` and read back by :func:`load_params` (never by string keys).

    ``total_steps`` is what the progress bar counts (environment steps, or any unit of work
    the trainer reports through :class:`Progress`).
    """

    total_steps: int


def params_to_json(params: TrainParams) -> dict[str, Any]:
    """The parameters as plain JSON values, tuples as lists."""
    return json.loads(json.dumps(dataclasses.asdict(params)))


def _coerce_json(annotation: Any, value: Any) -> Any:
    """JSON lists back into the tuples a field's annotation declares (nested too)."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        for option in typing.get_args(annotation):
            if option is type(None) and value is None:
                return None
        options = [o for o in typing.get_args(annotation) if o is not type(None)]
        return _coerce_json(options[0], value) if len(options) == 1 else value
    if origin is tuple and isinstance(value, list | tuple):
        args = typing.get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce_json(args[0], v) for v in value)
        if args:
            return tuple(_coerce_json(a, v) for a, v in zip(args, value, strict=True))
        return tuple(value)
    return value


def params_from_json(cls: type[TrainParams], data: Mapping[str, Any]) -> TrainParams:
    """``cls`` from its JSON record; a missing or unknown key is an error, not a default."""
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    missing, unknown = names - set(data), set(data) - names
    if missing or unknown:
        raise ValueError(
            f"{cls.__name__}: recorded parameters do not match the class "
            f"(missing: {sorted(missing)}, unknown: {sorted(unknown)}); retrain the run"
        )
    return cls(**{name: _coerce_json(hints[name], data[name]) for name in names})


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
    out_dir) -> list[Path]`` (see :func:`roughnav.sweep_merge.write_merged`); without one a sweep
    gets the generic figure of :func:`roughnav.sweep_merge.plot_sweep`."""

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
        import pandas as pd  # heavy: only here, so that importing a config stays cheap

        setup = self.facts()["setup"]
        return pd.DataFrame(
            [{"fact": k, "value": v["value"], "source": v["source"]} for k, v in setup.items()]
        )

    def facts(self) -> dict[str, Any]:
        """The paper's citation, setup and reported numbers from ``papers/<paper_id>.yaml``."""
        with self.facts_file.open() as fh:
            return yaml.safe_load(fh)


def _list(values: tuple[Any, ...] | list[Any]) -> str:
    return ", ".join(str(v) for v in values)
