"""The Case: a validated case file, loaded or built from a dict, and its ``--set``
overrides (docs/cases.md); the schema is in :mod:`.case_schema`, the names a key may go
by in :mod:`.names`, the geometry checks in :mod:`.checks`."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from calib.config.case_schema import CASE_SCHEMA, UNUSED_SECTIONS
from calib.config.checks import check_consistency, check_keys_read
from calib.config.located import key_line, load_yaml
from calib.config.names import DERIVED, expand, keys_of, parameter_names, resolve_name, value_problem
from calib.config.schema import OFF, validate
from calib.errors import ConfigError, did_you_mean, with_article


@dataclass
class Case:
    """A validated case: ``data`` holds every section with defaults filled."""

    data: dict
    source: Path | None = None
    overrides: dict[str, Any] = field(default_factory=dict)

    @property
    def test(self) -> str:
        return self.data["test"]

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def get(self, path: str) -> Any:
        node: Any = self.data
        for part in resolve_name(path).split("."):
            node = node[part]
        return node

    def with_values(self, values: dict[str, Any]) -> Case:
        """A copy with dotted-path (or alias) values replaced; validated again."""
        return apply_overrides(self, values)

    @property
    def base_dir(self) -> Path:
        return self.source.parent if self.source else Path.cwd()

    def error(self, message: str, key: str) -> ConfigError:
        """A ConfigError about ``key`` (dotted) of this case, for checks made after loading
        (geometry, time step): the file and the key's line in it; where the run's value
        (or one under it) is not the file's (a condition, the doe's ``set``, a searched
        parameter, ``--set``), that value instead of a line that does not hold it."""
        return located_error(message, self.source, key, self.overrides)


def located_error(message: str, source: Path | None, key: str, overrides: dict[str, Any]) -> ConfigError:
    """A ConfigError about ``key`` of the case file ``source``: its line there, or, where
    ``overrides`` set it (or a key under it), those values, since the file's line does
    not hold the value that failed."""
    given = {k: v for k, v in overrides.items() if k == key or k.startswith(key + ".")}
    if given:
        values = ", ".join(f"{k} {v!r}" for k, v in given.items())
        return ConfigError(f"{message} (in this run {values}, not the case file's value)", source, None, key)
    return ConfigError(message, source, key_line(source, key), key)


def _placed(e: ConfigError, source: Path | None, overrides: dict[str, Any]) -> ConfigError:
    """``e`` with its line found, where it names a key but no line: checks made on
    validated values, or on plain data, no longer see the file's lines, so the line (or
    the override that set the value) is found here."""
    if e.line is not None or not e.key:
        return e
    return located_error(e.message, source, e.key, overrides)


def _checked(data: dict, source: Path | None, overrides: dict[str, Any]) -> None:
    """check_consistency and check_keys_read, with their errors placed (:func:`_placed`).
    A section whose law or kind the overrides switch (a condition ``tool.kind: tine`` on
    a box case) keeps the file's keys of the other: there only the keys the overrides
    set are checked."""
    given = {k for name in overrides for k in keys_of(name)}
    switched = tuple(s for s, sel in (("contact", "contact.law"), ("tool", "tool.kind")) if {s, sel} & given)
    try:
        check_consistency(data, source)
        check_keys_read(data, source, tuple(s for s in ("contact", "tool") if s not in switched))
        check_keys_read(data, source, switched, only=given)
    except ConfigError as e:
        raise _placed(e, source, overrides) from None


def load_case(path: str | Path) -> Case:
    """Load and validate a case YAML file, or a shipped case by name (``smoke/aor``)."""
    from calib.resources import find_case

    path = find_case(path)
    raw = load_yaml(path)
    if "test" not in raw and any(k in raw for k in ("case", "parameters", "targets")):
        # a doe.yaml given where a case is asked for: its keys would read as unknown
        raise ConfigError(
            "this is a doe.yaml (it has case:, parameters: or targets:), not a case: calib run "
            "takes a doe; calib simulate and calib render take the case it names in case:",
            path,
            raw.lines.get("case") or 1,
        )
    data = validate(raw, CASE_SCHEMA, path)
    for section in UNUSED_SECTIONS.get(data["test"], ()):
        if section in raw:
            raise ConfigError(_unused(section, data["test"]), path, raw.lines.get(section), section)
    _checked(data, path, {})
    return Case(data=data, source=path.resolve())


def _unused(section: str, test: str) -> str:
    return f"{with_article(test)} test does not use the {section} section: remove it (or is the test wrong?)"


def case_from_dict(raw: dict, source: Path | None = None, overrides: dict[str, Any] | None = None) -> Case:
    """A validated Case from ``raw`` (a case's data, perhaps with ``overrides`` applied:
    dotted name -> value, which its errors then name instead of the file's line)."""
    try:
        data = validate(raw, CASE_SCHEMA, source)
    except ConfigError as e:  # ``raw`` is plain data here, without the file's lines
        raise _placed(e, source, overrides or {}) from None
    _checked(data, source, overrides or {})
    return Case(data=data, source=source)


def parse_value(text: str) -> Any:
    """``--set`` values: numbers, 'off', 'auto', true/false, lists such as ``[0.15, 0.35]``,
    or strings."""
    t = text.strip()
    if t.startswith("[") and t.endswith("]"):  # e.g. measure.window_m=[0.15,0.35]
        inner = t[1:-1].strip()
        return [parse_value(x) for x in inner.split(",")] if inner else []
    if t.lower() in ("off", "none", "no"):
        return OFF
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t


def apply_overrides(case: Case, values: dict[str, Any]) -> Case:
    """Return a new Case with dotted-path values set (aliases allowed), revalidated."""
    data = copy.deepcopy(case.data)
    derived = {k: v for k, v in values.items() if k in DERIVED}
    direct = {k: v for k, v in values.items() if k not in DERIVED}
    for name, value in derived.items():  # from the case as given, before the other values
        if problem := value_problem(name, value):  # before it is computed with
            raise ConfigError(problem, None, None, name)
        direct = {**DERIVED[name][1](data, value), **direct}
    named: dict[str, tuple[str, Any]] = {}  # case key -> (the name that set it, its value)
    for name, value in expand(direct).items():
        path = resolve_name(name)
        if path in named and named[path][1] != value:
            # two names for one key (mu_s and sand_sand.friction): one would silently win
            first, was = named[path]
            raise ConfigError(
                f"{first} and {name} both set {path}, to {was!r} and {value!r}: give it once",
                None,
                None,
                name,
            )
        named[path] = (name, value)
        if path == "test" and value != data["test"]:  # a test's decks, measures and keys are its own
            raise ConfigError(
                f"the test cannot be changed from {data['test']} to {value!r} by a value set over "
                "the case: give a case file of that test (--case, or the doe's case:)",
                None,
                None,
                name,
            )
        parts = path.split(".")
        if parts[0] in UNUSED_SECTIONS.get(data["test"], ()):  # a condition or --set for another test
            raise ConfigError(_unused(parts[0], data["test"]), None, None, name)
        node: Any = data
        schema: Any = CASE_SCHEMA
        for i, part in enumerate(parts):
            if not isinstance(schema, dict) or part not in schema:
                raise ConfigError(
                    f"unknown parameter {name!r}" + did_you_mean(path, parameter_names()), None, None, name
                )
            f = schema[part]
            if i < len(parts) - 1:
                node = node[part]
                schema = f.kind
            elif isinstance(f.kind, dict) and not isinstance(value, dict):
                keys = list(f.kind)  # in the schema's order: the first is the main one
                raise ConfigError(
                    f"{name} is a section ({', '.join(keys)}): set one of its keys, e.g. {path}.{keys[0]}=...",
                    None,
                    None,
                    name,
                )
            else:
                node[part] = value
    overrides = {**case.overrides, **{resolve_name(k): v for k, v in values.items()}}
    new = case_from_dict(data, case.source, overrides)
    new.overrides = overrides
    return new
