"""Loading a doe.yaml, section by section, every problem a ConfigError with file, line
and key before a simulation starts."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from calib.config import (
    Case,
    apply_overrides,
    keys_of,
    load_case,
    load_yaml,
    plain_name,
    plainly,
    resolve_name,
    validate,
    value_problem,
)
from calib.doe.model import Doe
from calib.doe.schema import DOE_SCHEMA, PARAM_SCHEMA, check_case_path, doe_error
from calib.doe.targets import check_fill_weighed, check_measures, load_targets
from calib.errors import ConfigError
from calib.resources import find_case
from calib.space import Parameter


def _mapping(raw: Any, path: Path, key: str) -> dict:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError("expected a mapping of NAME: value", path, getattr(raw, "line", None), key)
    return raw


def _overrides(raw: Any, path: Path, key: str) -> dict[str, Any]:
    m = _mapping(raw, path, key)
    for name in m:
        check_case_path(name, path, m, f"{key}.{name}", m.lines.get(name) if hasattr(m, "lines") else None)
    return dict(m)


def load_doe(
    path: str | Path,
    case: str | Path | None = None,
    fixed: dict[str, Any] | None = None,
    budget: int | None = None,
    only: list[str] | None = None,
    validate_only: list[str] | None = None,
    validation_replicates: int | None = None,
    fixed_may_be_searched: bool = False,
) -> Doe:
    """Load and validate a doe.yaml, section by section.

    ``case`` replaces the doe's case file (e.g. a smoke or paper-scale variant),
    ``fixed`` adds fixed overrides (e.g. parameters calibrated by an earlier campaign),
    ``budget`` replaces the budget, ``only`` keeps just these fitting conditions (and
    the targets on them), ``validate_only`` just these validation conditions (a first
    look before the whole validation) and ``validation_replicates`` replaces the seeds
    per validation condition. A ``fixed`` value for a searched parameter is an error
    (the search would override it) unless ``fixed_may_be_searched``: a diagnosis's
    calibrated point, where its model stands before it searches again. What needs the
    decks (a mesh that does not fit, a parameter end that breaks a case) is checked by
    :func:`calib.simulation.preflight_doe`, which a campaign runs before its first
    simulation.
    """
    path = Path(find_case(path)).resolve()  # a file, or a shipped doe such as smoke/doe_aor
    raw = load_yaml(path)
    v = validate(raw, DOE_SCHEMA, path)
    opt_raw = raw.get("optimiser") if isinstance(raw.get("optimiser"), dict) else {}
    v["optimiser"]["settings"] = dict(_mapping(opt_raw.get("settings"), path, "optimiser.settings"))
    if budget is not None:
        if budget < 1:
            raise ConfigError(f"--budget {budget}: at least 1 simulation", path, None, "budget")
        v["budget"] = budget
    base = _case_section(raw, v, path, case, fixed)
    params, lines = _parameter_section(raw, path)
    conditions, vconds = _condition_sections(raw, path)
    _check_not_searched(
        params, raw, {} if fixed_may_be_searched else dict(fixed or {}), conditions, vconds, path
    )
    _check_parameter_ends(params, raw, path)
    _check_fixed_not_overridden(dict(fixed or {}), {**conditions, **vconds}, path)
    raw_t = raw.get("targets")
    if only:
        conditions, raw_t = _only(only, conditions, raw_t, raw, path)
    targets = load_targets(raw_t, path, "targets", conditions)
    check_measures(targets, raw_t, base.test, path)
    check_fill_weighed(targets, raw_t, base, path)
    if v["optimiser"]["kind"] != "none" and not targets:
        raise doe_error("an optimiser needs at least one target", raw, "targets", path)
    _check_search_and_budget(v, params, conditions, raw, path, budget is not None)
    vraw = raw.get("validation") if isinstance(raw.get("validation"), dict) else {}
    raw_vt = vraw.get("targets")
    if validate_only:
        vconds, raw_vt = _validate_only(validate_only, vconds, conditions, raw_vt, raw, path)
    vtargets = load_targets(
        raw_vt, path, "validation.targets", {**conditions, **vconds} if vconds else conditions
    )
    if validation_replicates is not None:
        if validation_replicates < 1:
            raise ConfigError(
                f"--validation-replicates {validation_replicates}: at least 1 seed per condition",
                path,
                None,
                "validation.replicates",
            )
        v["validation"]["replicates"] = validation_replicates
    _check_table(v["design"], params, raw, path)
    return Doe(
        path,
        v["name"] or default_name(path),
        base,
        params,
        conditions,
        targets,
        v["design"],
        v["optimiser"],
        v["budget"],
        v["tolerance"],
        v["jobs"],
        v["np"],
        vconds,
        vtargets,
        v["validation"]["replicates"],
        dict(_mapping(raw.get("diagnosis"), path, "diagnosis")),
        {
            **_setting_lines(raw.get("diagnosis"), "diagnosis"),
            **_setting_lines(opt_raw.get("settings"), "optimiser.settings"),
        },
        lines,
    )


def default_name(path: Path) -> str:
    """An unnamed doe's campaign name: its folder's and its own (``trials-doe`` for
    trials/doe.yaml), so unnamed doe.yaml files in two folders are two campaigns and one
    store refuses the other's runs."""
    return plainly(f"{path.parent.name}-{path.stem}")


def _setting_lines(section: Any, key: str) -> dict[str, int]:
    """The lines of a settings section (``key``) and of each of its names."""
    out = {f"{key}.{k}": n for k, n in getattr(section, "lines", {}).items()}
    line = getattr(section, "line", None)
    return {key: line, **out} if line else out


def _check_search_and_budget(
    v: dict, params: list[Parameter], conditions: dict, raw: Any, path: Path, budget_given: bool
) -> None:
    """An optimiser has a parameter to search, and the budget holds one point: a point
    runs in every condition at once (each with its replicates), or not at all. A
    diagnosis model (design and optimiser 'none') runs nothing itself."""
    kind = v["optimiser"]["kind"]
    if kind != "none" and not params:
        raise doe_error(
            f"optimiser {kind} searches parameters, and none is given: add one, or use optimiser "
            "kind none with a table design to run the case as it is",
            raw,
            "parameters",
            path,
        )
    if v["design"]["kind"] == "none" and kind == "none":
        return
    per_point = len(conditions) * v["optimiser"]["replicates"]
    if v["budget"] < per_point:
        raise ConfigError(
            f"budget {v['budget']} cannot run one point: each runs {per_point} simulations "
            f"({len(conditions)} condition(s) x {v['optimiser']['replicates']} replicate(s)); "
            f"give at least {per_point}",
            path,
            None if budget_given else raw.lines.get("budget"),
            "budget",
        )


def _case_section(raw: Any, v: dict, path: Path, case: str | Path | None, fixed: dict | None) -> Case:
    """The doe's case (or ``case`` instead), with ``set:`` and ``fixed`` applied."""
    if case is not None:
        v["case"] = str(Path(find_case(case)).resolve())
    case_ref = Path(v["case"])
    case_path = case_ref if case_ref.is_absolute() else path.parent / case_ref
    if not case_path.is_file():
        try:
            shipped = find_case(v["case"])
        except ConfigError as exc:  # a mistyped shipped name: its near names
            raise doe_error(
                f"case file not found: {case_path}; {exc.message}", raw, "case", path, "case"
            ) from None
        if not shipped.is_file():
            raise doe_error(f"case file not found: {case_path}", raw, "case", path, "case")
        case_path = shipped
    base = load_case(case_path)
    doe_set, cli = _overrides(raw.get("set"), path, "set"), dict(fixed or {})
    merged = {**doe_set, **cli}
    if merged:
        try:
            base = apply_overrides(base, merged)
        except ConfigError as exc:
            raise _override_error(exc, doe_set, cli, raw.get("set"), path) from None
    return base


def _override_error(exc: ConfigError, doe_set: dict, cli: dict, raw_set: Any, path: Path) -> ConfigError:
    """The error of a bad fixed value, naming where the value came from: the doe's
    ``set:`` (its line and key) or the command line (--set, --params-from)."""
    # the validator names the case's key; find the override that set it (aliases allowed)
    bad = next((n for n in (*cli, *doe_set) if exc.key and resolve_name(n) == exc.key), None)
    if bad is not None and bad in cli:
        return ConfigError(
            f"{bad}={cli[bad]!r}, given on the command line (--set or --params-from) for {path}: "
            f"{exc.message}",
            None,
            None,
            bad,
        )
    if bad is not None:
        return doe_error(exc.message, raw_set, f"set.{bad}", path, bad)
    # an error on a key no override names (a deck check the values together fail)
    given = ", ".join(f"{k}={v!r}" for k, v in cli.items())
    if cli and not doe_set:
        return ConfigError(
            f"{path} with {given} from the command line (--set or --params-from): {exc.message}"
        )
    if cli:
        return doe_error(
            f"with the doe's set: and {given} from the command line: {exc.message}", raw_set, "set", path
        )
    return doe_error(exc.message, raw_set, "set", path)


def _check_parameter_ends(params: list[Parameter], raw: Any, path: Path) -> None:
    """Each end of a parameter's bounds (each level) must be a value its case key takes
    (type and range, :func:`calib.config.value_problem`): said at the parameter's bounds,
    rather than at a run in the box's middle. What depends on the case as a whole (a
    derived count, the geometry) is checked with the decks (``preflight_doe``)."""
    praw = raw.get("parameters") or {}
    for p in params:
        where = "levels" if p.discrete else "bounds"
        for v in p.levels if p.discrete else p.bounds:
            why = value_problem(p.name, v)
            if why:
                raise doe_error(
                    f"{p.name} = {v!r} at an end of its range: {why}",
                    praw.get(p.name),
                    f"parameters.{p.name}.{where}",
                    path,
                    where,
                )


def _parameter_section(raw: Any, path: Path) -> tuple[list[Parameter], dict[str, int | None]]:
    """The searched parameters and the line each is defined on."""
    praw = _mapping(raw.get("parameters"), path, "parameters")
    params = [_parameter(name, spec, praw, path) for name, spec in praw.items()]
    owner: dict[str, str] = {}  # case key -> the parameter searching it
    for prm in params:
        for key in sorted(keys_of(prm.name)):
            # one key under two names (mu_r and sand_sand.rolling_friction, a group and one
            # of its keys, tool.mouldboard and a key inside it): two searches of one value
            clash = next(
                (
                    o
                    for k, o in owner.items()
                    if k == key or key.startswith(k + ".") or k.startswith(key + ".")
                ),
                None,
            )
            if clash:
                raise doe_error(
                    f"{prm.name} sets {key}, which parameter {clash!r} searches already: search each value once",
                    praw,
                    f"parameters.{prm.name}",
                    path,
                    prm.name,
                )
            owner[key] = prm.name
    return params, {name: praw.lines.get(name) for name in praw}


def _parameter(name: str, spec: Any, praw: Any, path: Path) -> Parameter:
    key = f"parameters.{name}"
    check_case_path(name, path, praw, key, praw.lines.get(name))
    p = validate(spec, PARAM_SCHEMA, path, key + ".")
    if (p["bounds"] is None) == (p["levels"] is None):
        raise doe_error("give either bounds: [low, high] or levels: [...]", spec, key, path)
    bounds = None
    if p["bounds"] is not None:
        b = p["bounds"]
        if len(b) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in b):
            raise doe_error("bounds must be two numbers [low, high]", spec, key + ".bounds", path, "bounds")
        if b[0] >= b[1]:
            raise doe_error(
                f"bounds in the wrong order: {b[0]} >= {b[1]} (write [low, high])",
                spec,
                key + ".bounds",
                path,
                "bounds",
            )
        if p["scale"] == "log" and b[0] <= 0:
            raise doe_error("log scale needs bounds > 0", spec, key + ".bounds", path, "bounds")
        bounds = (float(b[0]), float(b[1]))
    elif len(p["levels"]) < 1:
        raise doe_error("levels must not be empty", spec, key + ".levels", path, "levels")
    elif repeated := sorted({repr(v) for i, v in enumerate(p["levels"]) if v in p["levels"][:i]}):
        raise doe_error(
            f"levels repeat {', '.join(repeated)}: each level is one point of the search, give it once",
            spec,
            key + ".levels",
            path,
            "levels",
        )
    start = p["start"]
    if start is not None:
        if bounds is not None and not (isinstance(start, (int, float)) and bounds[0] <= start <= bounds[1]):
            raise doe_error(
                f"start {start!r} is outside the bounds [{bounds[0]:g}, {bounds[1]:g}]",
                spec,
                key + ".start",
                path,
                "start",
            )
        if bounds is None and start not in p["levels"]:
            raise doe_error(f"start {start!r} is not one of the levels", spec, key + ".start", path, "start")
    return Parameter(name, resolve_name(name), bounds, p["scale"], p["levels"], start, p["step"])


def _condition_sections(raw: Any, path: Path) -> tuple[dict, dict]:
    """Fitting conditions (default: one named 'default') and validation conditions."""
    craw = _mapping(raw.get("conditions"), path, "conditions")
    for c in craw:
        _check_name(c, craw, f"conditions.{c}", path)
    conditions = {c: _overrides(spec, path, f"conditions.{c}") for c, spec in craw.items()} or {"default": {}}
    vraw = raw.get("validation") or {}
    vc = _mapping(vraw.get("conditions") if isinstance(vraw, dict) else None, path, "validation.conditions")
    vconds = {}
    for cname, cspec in vc.items():
        _check_name(cname, vc, f"validation.conditions.{cname}", path)
        if cname in conditions:
            raise doe_error(
                f"validation condition '{cname}' is also a fitting condition",
                vc,
                f"validation.conditions.{cname}",
                path,
                cname,
            )
        vconds[cname] = _overrides(cspec, path, f"validation.conditions.{cname}")
    return conditions, vconds


def _check_name(name: Any, raw: Any, key: str, path: Path) -> None:
    """A condition name labels log lines, listings and plots: plain characters only."""
    why = plain_name(str(name))
    if why:
        raise doe_error(f"condition name {str(name)!r} {why}", raw, key, path, name)


def _check_not_searched(
    params: list[Parameter], raw: Any, cli: dict[str, Any], conditions: dict, vconds: dict, path: Path
) -> None:
    """A value fixed for a searched parameter would be overridden by the search in every
    run, silently: refuse it, naming where it was given (the command line, ``set:`` or a
    condition) and the parameter's line."""
    # a fixed name is overridden when every case key it sets is a searched one's (a
    # group alias fixed beside one of its keys searched still fixes the others)
    searched = {k: p for p in params for k in keys_of(p.name)}

    def hit(names: Any) -> tuple[str, Parameter] | None:
        for n in names or {}:
            keys = keys_of(str(n))
            if keys and keys <= searched.keys():
                return str(n), searched[next(iter(sorted(keys)))]
        return None

    def why(name: str, p: Parameter) -> str:
        return f"{name} is fixed here, but the doe searches it as parameter {p.name!r}: the search would override it"

    if found := hit(cli):
        n, p = found
        raise ConfigError(
            f"{n}={cli[n]!r}, given on the command line (--set or --params-from) for {path}: {why(n, p)}; "
            f"drop it from the command line, or remove {p.name!r} from the doe's parameters",
            None,
            None,
            n,
        )
    if found := hit(raw.get("set")):
        n, p = found
        raise doe_error(f"{why(n, p)}; remove one of the two", raw.get("set"), f"set.{n}", path, n)
    vraw = raw.get("validation") if isinstance(raw.get("validation"), dict) else {}
    for section, conds, craw in (
        ("conditions", conditions, raw.get("conditions")),
        ("validation.conditions", vconds, vraw.get("conditions")),
    ):
        for c, spec in conds.items():
            if found := hit(spec):
                n, p = found
                raise doe_error(
                    f"{why(n, p)} (a condition may set what the search leaves fixed, not what it searches)",
                    (craw or {}).get(c),
                    f"{section}.{c}.{n}",
                    path,
                    n,
                )


def _check_fixed_not_overridden(cli: dict[str, Any], conditions: dict, path: Path) -> None:
    """A value from the command line that every condition sets itself (conditions win
    over --set) would change no run: refuse it rather than let it look applied."""
    for name, value in cli.items():
        keys = keys_of(str(name))
        if (
            conditions
            and keys
            and all(keys <= {k for n in spec for k in keys_of(str(n))} for spec in conditions.values())
        ):
            raise ConfigError(
                f"{name}={value!r}, given on the command line (--set or --params-from) for {path}: every "
                f"condition sets {', '.join(sorted(keys))} itself, and a condition's value wins, so it "
                "would change no run; drop it, or change the conditions",
                None,
                None,
                name,
            )


def _only(only: list[str], conditions: dict, raw_t: Any, raw: Any, path: Path) -> tuple[dict, Any]:
    """Keep just the fitting conditions ``only`` and the targets on them."""
    unknown = [c for c in only if c not in conditions]
    if unknown:
        raise ConfigError(
            f"unknown condition(s) {', '.join(unknown)}; defined: {', '.join(conditions)}",
            path,
            getattr(raw.get("conditions"), "line", None),
            "conditions",
        )
    first = next(iter(conditions))
    kept = {k: v for k, v in conditions.items() if k in only}
    raw_t = [t for t in (raw_t or []) if isinstance(t, dict) and (t.get("condition") or first) in kept]
    return kept, raw_t


def _validate_only(
    names: list[str], vconds: dict, conditions: dict, raw_vt: Any, raw: Any, path: Path
) -> tuple[dict, Any]:
    """Keep just the validation conditions ``names`` and the validation targets on them
    (or on a fitting condition, which the validation scores at the calibrated point)."""
    unknown = [c for c in names if c not in vconds]
    if unknown:
        vraw = raw.get("validation") if isinstance(raw.get("validation"), dict) else {}
        raise ConfigError(
            f"unknown validation condition(s) {', '.join(unknown)}; defined: {', '.join(vconds) or 'none'}",
            path,
            getattr(vraw.get("conditions"), "line", None) if vraw else None,
            "validation.conditions",
        )
    kept = {k: v for k, v in vconds.items() if k in names}
    first = next(iter(conditions))
    scored = {**conditions, **kept}
    raw_vt = [t for t in (raw_vt or []) if isinstance(t, dict) and (t.get("condition") or first) in scored]
    return kept, raw_vt


def _check_table(design: dict, params: list[Parameter], raw: Any, path: Path) -> None:
    """A table design: every row a mapping that sets every parameter (and case keys)."""
    if design["kind"] != "table":
        return
    if not design["table"]:
        raise doe_error(
            "design kind 'table' needs a table: list of points", raw.get("design"), "design.table", path
        )
    names = {p.name for p in params} | {p.path for p in params}
    for i, row in enumerate(design["table"]):
        if not isinstance(row, dict):
            raise doe_error(
                "each table row is a mapping NAME: value", design["table"], f"design.table[{i}]", path
            )
        for k in row:
            if k not in names:
                check_case_path(k, path, row, f"design.table[{i}].{k}", row.lines.get(k))
        missing = [p.name for p in params if p.name not in row and p.path not in row]
        if missing:
            raise doe_error(
                f"this row gives no value for {', '.join(missing)} (every row sets every parameter)",
                design["table"],
                f"design.table[{i}]",
                path,
            )
        for p in params:
            k = p.name if p.name in row else p.path
            if why := _off_range(p, row[k]):
                raise doe_error(f"{k} = {row[k]!r} {why}", row, f"design.table[{i}].{k}", path, k)


def _off_range(p: Parameter, value: Any) -> str | None:
    """Why a table row's value lies outside parameter ``p``'s levels or bounds, or None."""
    if p.discrete:
        return None if value in p.levels else f"is not one of its levels {p.levels}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"is not a number (its parameter has bounds [{p.bounds[0]:g}, {p.bounds[1]:g}])"
    if not p.bounds[0] <= value <= p.bounds[1]:
        return f"is outside its bounds [{p.bounds[0]:g}, {p.bounds[1]:g}]: widen them or change the row"
    return None
