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
from calib.doe.parameters import check_design_keys, check_parameter_ends, check_table, load_parameters
from calib.doe.schema import DOE_SCHEMA, check_case_path, doe_error, mapping_at
from calib.doe.targets import (
    check_fill_weighed,
    check_measures,
    check_target_names,
    check_target_windows,
    load_targets,
    warn_untargeted,
    warn_wide_margins,
)
from calib.errors import ConfigError, with_article
from calib.resources import find_case, shipped_case, shipped_hint
from calib.space import Parameter


def _overrides(raw: Any, path: Path, key: str) -> dict[str, Any]:
    """A condition's overrides, each name a case key and each value one its key takes,
    refused at the doe's own line (applied to the case, a bad value would be reported
    against the case file, which does not hold it)."""
    m = mapping_at(raw, path, key)
    for name in m:
        line = m.lines.get(name) if hasattr(m, "lines") else None
        check_case_path(name, path, m, f"{key}.{name}", line)
        if problem := value_problem(name, m[name]):
            raise ConfigError(problem, path, line, f"{key}.{name}")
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
    if "test" in raw and "case" not in raw:
        # a case given where a doe is asked for: its sections would read as unknown keys
        raise ConfigError(
            f"this is a case (it has test: {raw['test']}), not a doe.yaml: calib simulate and calib "
            "render take a case; calib run takes a doe.yaml whose case: names it (docs/doe.md)",
            path,
            raw.lines.get("test"),
        )
    v = validate(raw, DOE_SCHEMA, path)
    opt_raw = raw.get("optimiser") if isinstance(raw.get("optimiser"), dict) else {}
    v["optimiser"]["settings"] = dict(mapping_at(opt_raw.get("settings"), path, "optimiser.settings"))
    most, first = v["optimiser"]["max_verify_replicates"], v["optimiser"]["verify_replicates"]
    if v["optimiser"]["kind"] != "none" and 0 < most < first:  # the cap under the first seeds
        raise doe_error(
            f"max_verify_replicates {most} is below verify_replicates {first}: a verification starts "
            f"with {first} seeds and may grow to the most; give at least {first} (or 0: 4 x verify)",
            opt_raw,
            "optimiser.max_verify_replicates",
            path,
            "max_verify_replicates",
        )
    if budget is not None:
        if budget < 1:
            raise ConfigError(f"--budget {budget}: at least 1 simulation", path, None, "budget")
        v["budget"] = budget
    base = _case_section(raw, v, path, case, fixed)
    params, lines = load_parameters(raw, path)
    conditions, vconds = _condition_sections(raw, path)
    _check_not_searched(
        params, raw, {} if fixed_may_be_searched else dict(fixed or {}), conditions, vconds, path
    )
    check_parameter_ends(params, raw, path)
    _check_fixed_not_overridden(dict(fixed or {}), {**conditions, **vconds}, path)
    _check_set_not_overridden(raw, {**conditions, **vconds}, path)
    _check_not_campaigns_own(raw, conditions, vconds, dict(fixed or {}), path)
    raw_t = raw.get("targets")
    if only:
        conditions, raw_t = _only(only, conditions, raw_t, raw, path)
    targets = load_targets(raw_t, path, "targets", conditions)
    check_measures(targets, raw_t, base.test, path)
    check_fill_weighed(targets, raw_t, base, path)
    check_target_windows(targets, raw_t, base, conditions, path, "targets")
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
    check_target_windows(vtargets, raw_vt, base, {**conditions, **vconds}, path, "validation.targets")
    check_target_names([(targets, raw_t, "targets"), (vtargets, raw_vt, "validation.targets")], path)
    if v["optimiser"]["kind"] != "none":  # a replay or a diagnosis model runs what it is told
        warn_untargeted(conditions, targets, vconds, vtargets, path)
    for t in (*targets, *vtargets):
        t.k = v["tolerance"]  # a stated tolerance over k scales the target's misses (Target.miss_scale)
    warn_wide_margins([*targets, *vtargets], v["tolerance"], path)
    if validation_replicates is not None:
        if validation_replicates < 1:
            raise ConfigError(
                f"--validation-replicates {validation_replicates}: at least 1 seed per condition",
                path,
                None,
                "validation.replicates",
            )
        v["validation"]["replicates"] = validation_replicates
    check_design_keys(raw, v["design"]["kind"], path)
    check_table(v["design"], params, raw, path)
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
        dict(mapping_at(raw.get("diagnosis"), path, "diagnosis")),
        {
            **_setting_lines(raw.get("diagnosis"), "diagnosis"),
            **_setting_lines(opt_raw.get("settings"), "optimiser.settings"),
            **({"budget": raw.lines["budget"]} if raw.lines.get("budget") else {}),
        },
        lines,
        budget_given=budget is not None,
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
    own = v["case"]
    if case is not None:
        v["case"] = str(Path(find_case(case)).resolve())
    base = load_case(_case_path(v["case"], raw, path))
    if case is not None:
        _check_same_test(own, base, raw, path)
    doe_set, cli = _overrides(raw.get("set"), path, "set"), dict(fixed or {})
    merged = {**doe_set, **cli}
    if merged:
        try:
            base = apply_overrides(base, merged)
        except ConfigError as exc:
            raise _override_error(exc, doe_set, cli, raw.get("set"), path) from None
    return base


def _case_path(ref: str, raw: Any, path: Path) -> Path:
    """The case file a doe's ``case:`` (``ref``) names: beside the doe, absolute, under
    ~, or a shipped case's name."""
    case_ref = Path(ref).expanduser()  # ~/cases/x.yaml as a shell would read it
    case_path = case_ref if case_ref.is_absolute() else path.parent / case_ref
    if case_path.is_file() and case_path.resolve() == path.resolve():
        raise doe_error(
            "case: names this doe.yaml itself; name the case file it runs (test:, particles:, ...)",
            raw,
            "case",
            path,
            "case",
        )
    if case_path.is_file():
        return case_path
    if case_path.is_dir():
        cases = sorted(q.name for q in case_path.glob("*.yaml"))[:6]
        raise doe_error(
            f"case: {ref} is a folder ({case_path}); name the case file in it"
            + (f" (it holds {', '.join(cases)})" if cases else ""),
            raw,
            "case",
            path,
            "case",
        )
    # a shipped case's name, looked up among the shipped cases only: a file of that name in
    # the working folder is not this doe's, and taking it would run another case unsaid
    if shipped := shipped_case(ref):
        return shipped
    hint = shipped_hint(ref)
    raise doe_error(
        f"case file not found: {case_path}" + (f"; {hint}" if hint else ""), raw, "case", path, "case"
    )


def _check_same_test(own_ref: str, given: Case, raw: Any, path: Path) -> None:
    """A --case must be a case of the doe's own lab test: its targets and conditions were
    written for that test, and another one fails later on a key that hides the cause (a
    plough doe's depth on a sand bin's thin bed)."""
    try:
        own = load_yaml(_case_path(own_ref, raw, path))
    except ConfigError:
        return  # the doe's own case is missing or broken: --case stands in for it
    own_test = own.get("test") if isinstance(own, dict) else None
    if isinstance(own_test, str) and own_test != given.test:
        raise doe_error(
            f"--case {given.source} is {with_article(given.test)} test, but this doe was written for {with_article(own_test)} "
            f"test (its case: {own_ref}); give {with_article(own_test)} case (e.g. a smoke or paper-scale variant "
            "of its own), or write a doe for the other test",
            raw,
            "case",
            path,
            "case",
        )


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


def _condition_sections(raw: Any, path: Path) -> tuple[dict, dict]:
    """Fitting conditions (default: one named 'default') and validation conditions."""
    craw = mapping_at(raw.get("conditions"), path, "conditions")
    for c in craw:
        _check_name(c, craw, f"conditions.{c}", path)
    conditions = {c: _overrides(spec, path, f"conditions.{c}") for c, spec in craw.items()} or {"default": {}}
    vraw = raw.get("validation") or {}
    vc = mapping_at(vraw.get("conditions") if isinstance(vraw, dict) else None, path, "validation.conditions")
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
    why = plain_name(str(name)) or (None if str(name) else "is empty: give the condition a name")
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


def _set_by_every_condition(name: str, conditions: dict) -> set[str]:
    """The case keys ``name`` stands for when every condition sets all of them itself (a
    condition's value wins over ``set:`` and --set, so ``name``'s value changes no run);
    else an empty set."""
    keys = keys_of(str(name))
    if (
        conditions
        and keys
        and all(keys <= {k for n in spec for k in keys_of(str(n))} for spec in conditions.values())
    ):
        return keys
    return set()


def _check_set_not_overridden(raw: Any, conditions: dict, path: Path) -> None:
    """A doe's ``set:`` value that every condition sets itself changes no run: refuse it
    at its line rather than let it look applied."""
    raw_set = raw.get("set")
    for name in mapping_at(raw_set, path, "set"):
        if keys := _set_by_every_condition(name, conditions):
            raise doe_error(
                f"set.{name} changes no run: every condition sets {', '.join(sorted(keys))} itself, and a "
                "condition's value wins; drop it from set:, or from the conditions",
                raw_set,
                f"set.{name}",
                path,
                name,
            )


#: case keys a campaign sets itself, whatever a doe, a condition or --set gives them, and
#: what to give instead
CAMPAIGNS_OWN = {
    "particles.seed": "a campaign's run takes its replicate number as its seed (1, 2, ... per point, "
    "fresh ones to verify); give optimiser.replicates for more seeds, or calib simulate --set seed=N "
    "for one run on one seed",
    "run.np": "a campaign runs each simulation on the doe's np: ranks; set np: in the doe",
}


def _check_not_campaigns_own(
    raw: Any, conditions: dict, vconds: dict, fixed: dict[str, Any], path: Path
) -> None:
    """A key the campaign sets itself (:data:`CAMPAIGNS_OWN`), in ``set:``, a condition, a
    searched parameter or the command line, is not what the runs get: refuse it where it
    was given."""
    raw_set, raw_p = raw.get("set"), raw.get("parameters")
    vraw = raw.get("validation") if isinstance(raw.get("validation"), dict) else {}
    # (where it was given, the name given, the mapping that holds its line)
    given = [(f"set.{n}", n, raw_set) for n in mapping_at(raw_set, path, "set")]
    given += [(f"parameters.{n}", n, raw_p) for n in (raw_p if isinstance(raw_p, dict) else {})]
    for section, conds, craw in (
        ("conditions", conditions, raw.get("conditions")),
        ("validation.conditions", vconds, vraw.get("conditions")),
    ):
        for c, spec in conds.items():
            given += [(f"{section}.{c}.{n}", n, (craw or {}).get(c)) for n in spec]
    for key, name, node in given:
        if own := sorted(keys_of(str(name)) & set(CAMPAIGNS_OWN)):
            raise doe_error(
                f"{own[0]} is the campaign's to set: {CAMPAIGNS_OWN[own[0]]}", node, key, path, name
            )
    for name, value in fixed.items():
        if own := sorted(keys_of(str(name)) & set(CAMPAIGNS_OWN)):
            raise ConfigError(
                f"{name}={value!r}, given on the command line (--set or --params-from) for {path}: "
                f"{own[0]} is the campaign's to set: {CAMPAIGNS_OWN[own[0]]}",
                None,
                None,
                name,
            )


def _check_fixed_not_overridden(cli: dict[str, Any], conditions: dict, path: Path) -> None:
    """A value from the command line that every condition sets itself (conditions win
    over --set) would change no run: refuse it rather than let it look applied."""
    for name, value in cli.items():
        if keys := _set_by_every_condition(name, conditions):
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
