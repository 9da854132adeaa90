"""doe.yaml: one file that describes a calibration campaign.

It names the case, the parameters to search, the conditions to simulate, the measured
targets, the design, the optimiser, the budget and the parallelism. It is validated
completely on load: any problem raises :class:`calib.errors.ConfigError` with the
file, line and key path, before a single simulation starts. ``docs/doe.md`` and
``cases/smoke/doe_aor.yaml`` show every key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import pandas as pd

from calib.config import (
    CASE_SCHEMA,
    GROUP_ALIASES,
    MEASURES_BY_TEST,
    Case,
    F,
    apply_overrides,
    expand,
    load_case,
    load_yaml,
    nonneg,
    parameter_names,
    positive,
    resolve_name,
    travel_window,
    validate,
)
from calib.errors import ConfigError, did_you_mean
from calib.resources import find_case
from calib.space import MAX_REPLICATES, Parameter, Target, level_number

__all__ = ["Doe", "Parameter", "Target", "level_number", "load_doe", "BED_LEVEL"]

# case keys that change the particles of a bed (a restart fixes them)
# a settled bed fixes these: its particles, its bin, and its atom types (a floor of its
# own is a fourth type, and its friction shapes the pour)
BED_LEVEL = ("particles.radius_m", "particles.radius_spread", "particles.count", "bin.", "sand_floor.")

PARAM_SCHEMA = {
    "bounds": F("list", None, doc="[low, high] for a continuous parameter"),
    "scale": F(str, "linear", choices=("linear", "log")),
    "levels": F("list", None, doc="discrete values; 'off' switches a model off"),
    "start": F("any", None, doc="starting value for trial-and-error"),
    "step": F(float, None, check=positive, doc="first step for trial-and-error"),
    "unit": F(str, ""),
}

TARGET_SCHEMA = {
    "name": F(str, ""),
    "measure": F(str, required=True, doc="a result key, e.g. angle_deg or draught_N"),
    "condition": F(str, ""),
    "mean": F(float, None),
    "sd": F(float, None, check=positive),
    "n": F(int, 3, check=positive),
    "trace": F(str, "", doc="CSV of a recorded trace (x_m, Fx_N, ...)"),
    "window_m": F("list", None, check=travel_window),
    "weight": F(float, 1.0, check=positive),
    "tolerance": F(
        float,
        None,
        check=positive,
        doc="equivalence margin in the measure's units (default: doe tolerance x sd)",
    ),
}


def _replicates(v: Any) -> str | None:
    """Seeds per point: at least one (none for verification), fewer than the gap
    between the phases' seed ranges."""
    if isinstance(v, int) and not 0 <= v < MAX_REPLICATES:
        return f"must be 0-{MAX_REPLICATES - 1} (seed ranges of search and verification must not overlap)"
    return None


DOE_SCHEMA: dict[str, F] = {
    "name": F(str, ""),
    "description": F(str, ""),
    "case": F(str, required=True, doc="path of the case YAML (relative to this file) or a shipped case"),
    "set": F("any", None, doc="fixed overrides of the case, NAME: value"),
    "parameters": F("any", None, doc="NAME: {bounds|levels, scale, start, step}"),
    "conditions": F("any", None, doc="NAME: {case overrides}; default one condition 'default'"),
    "targets": F("list", None),
    "design": F(
        {
            "kind": F(str, "lhs", choices=("none", "table", "factorial", "lhs", "sobol", "oat")),
            "runs": F(int, 0, check=nonneg, doc="points for lhs/sobol (0: 2 x parameters + 2)"),
            "levels": F(int, 3, check=positive, doc="levels per continuous parameter (factorial)"),
            "table": F("list", None, doc="explicit points, a list of NAME: value mappings"),
            "seed": F(int, 0),
        }
    ),
    "optimiser": F(
        {
            "kind": F(str, "surrogate", choices=("none", "trial_and_error", "surrogate")),
            "replicates": F(
                int, 1, check=lambda v: positive(v) or _replicates(v), doc="seeds per evaluated point"
            ),
            "verify_replicates": F(
                int, 3, check=_replicates, doc="fresh seeds at the declared point before it is trusted"
            ),
            "max_verify_replicates": F(
                int,
                0,
                check=_replicates,
                doc="most verification seeds an undecided test may grow to (0: 4 x verify)",
            ),
            "seed": F(int, 0),
            "batch": F(int, 0, check=nonneg, doc="points asked at once (0: = jobs)"),
            "settings": F("any", None, doc="overrides of optimisers.SurrogateSettings, NAME: value"),
        }
    ),
    "budget": F(int, 30, check=positive, doc="most simulations to start (replicates included)"),
    "tolerance": F(
        float, 2.0, check=positive, doc="declare when |sim - target| <= tolerance x combined scatter"
    ),
    "jobs": F(int, 1, check=positive, doc="simulations at once"),
    "np": F(int, 1, check=positive, doc="MPI ranks per simulation"),
    "diagnosis": F("any", None, doc="overrides of calib.diagnosis.DiagnosisSettings, NAME: value"),
    "validation": F(
        {
            "conditions": F("any", None),
            "targets": F("list", None),
            "replicates": F(int, 3, check=positive),
        }
    ),
}


@dataclass
class Doe:
    source: Path
    name: str
    case: Case
    parameters: list[Parameter]
    conditions: dict[str, dict[str, Any]]
    targets: list[Target]
    design: dict[str, Any]
    optimiser: dict[str, Any]
    budget: int
    tolerance: float
    jobs: int
    np: int
    validation_conditions: dict[str, dict[str, Any]] = field(default_factory=dict)
    validation_targets: list[Target] = field(default_factory=list)
    validation_replicates: int = 3
    diagnosis: dict[str, Any] = field(default_factory=dict)  # DiagnosisSettings overrides
    diagnosis_line: int | None = None
    parameter_lines: dict[str, int | None] = field(default_factory=dict)  # doe.yaml line of each
    preflighted: bool = False  # its decks were checked (simulation.preflight_doe); subsets inherit it

    def case_for(self, condition: str, params: dict[str, Any], replicate: int) -> Case:
        """The case of one run: base case + condition + parameters + replicate seed."""
        values = {**self.all_conditions()[condition], **params, "particles.seed": replicate}
        return apply_overrides(self.case, values)

    def bed_case_for(self, condition: str, replicate: int, params: dict[str, Any] | None = None) -> Case:
        """The case whose bed a run starts from: pass-level parameters (E, friction,
        density...) are left at the base values, so all trials of a condition and
        replicate share one settled bed; bed-level ones (particle size and count, PSD,
        bin) make their own bed, since a restart fixes the particles."""
        bed_level = {k: v for k, v in expand(params or {}).items() if resolve_name(k).startswith(BED_LEVEL)}
        return apply_overrides(
            self.case, {**self.all_conditions()[condition], **bed_level, "particles.seed": replicate}
        )

    def all_conditions(self) -> dict[str, dict[str, Any]]:
        return {**self.conditions, **self.validation_conditions}

    def subset(
        self,
        name: str,
        conditions: list[str],
        *,
        parameters: list[Parameter] | None = None,
        targets: list[Target] | None = None,
        design: dict[str, Any] | None = None,
        optimiser: dict[str, Any] | None = None,
        budget: int | None = None,
    ) -> Doe:
        """A derived campaign on this doe's case, such as a diagnosis's signature runs or
        its re-calibration.

        ``conditions`` are chosen among this doe's (fitting or validation) conditions;
        ``parameters`` must name case keys; ``targets`` must sit on those conditions and
        be measures of the case's test. ``design`` and ``optimiser`` are validated and
        completed with defaults exactly as a doe.yaml's sections are. The budget
        defaults to one run per table point, condition and replicate. Raises
        ConfigError naming the first thing that is wrong."""
        known = self.all_conditions()
        unknown = [c for c in conditions if c not in known]
        if unknown or not conditions:
            raise ConfigError(f"{name}: unknown or no conditions {unknown}; defined: {', '.join(known)}")
        parameters = list(parameters or [])
        for p in parameters:
            _check_case_path(p.name, self.source, {}, f"{name}.parameters.{p.name}", None)
        targets = list(targets or [])
        for t in targets:
            if t.condition not in conditions or t.measure not in MEASURES_BY_TEST[self.case.test]:
                raise ConfigError(
                    f"{name}: target {t.name} ({t.measure} at {t.condition}) is not a measure of a "
                    f"{self.case.test} test on one of the conditions {', '.join(conditions)}"
                )
        sections = validate(
            {"design": design or {"kind": "none"}, "optimiser": optimiser or {"kind": "none"}},
            {"design": DOE_SCHEMA["design"], "optimiser": DOE_SCHEMA["optimiser"]},
            self.source,
            f"{name}.",
        )
        opt = sections["optimiser"]
        if opt["kind"] != "none" and not targets:
            raise ConfigError(f"{name}: an optimiser needs at least one target")
        rows = len(sections["design"]["table"] or []) or 1
        return replace(
            self,
            name=name,
            parameters=parameters,
            conditions={c: known[c] for c in conditions},
            targets=targets,
            design=sections["design"],
            optimiser=opt,
            budget=budget or rows * len(conditions) * opt["replicates"],
            validation_conditions={},
            validation_targets=[],
        )


def _err(msg: str, raw: Any, key: str, path: Path, subkey: str | None = None) -> ConfigError:
    lines = getattr(raw, "lines", {})
    line = lines.get(subkey) if subkey is not None else getattr(raw, "line", None)
    return ConfigError(msg, path, line or getattr(raw, "line", None), key)


def _check_case_path(name: str, path: Path, raw: Any, key: str, line_of: Any) -> None:
    if name in GROUP_ALIASES:
        return
    target = resolve_name(name)
    parts = target.split(".")
    ok = (
        len(parts) == 2
        and parts[0] in CASE_SCHEMA
        and isinstance(CASE_SCHEMA[parts[0]].kind, dict)
        and parts[1] in CASE_SCHEMA[parts[0]].kind
    )
    if not ok:
        raise ConfigError(
            "not a case parameter"
            + did_you_mean(name, parameter_names())
            + "; use an alias (E, mu_r, mu_s, mu_tool, ...) or section.key",
            path,
            line_of,
            key,
        )


def _mapping(raw: Any, path: Path, key: str) -> dict:
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError("expected a mapping of NAME: value", path, getattr(raw, "line", None), key)
    return raw


def _overrides(raw: Any, path: Path, key: str) -> dict[str, Any]:
    m = _mapping(raw, path, key)
    for name in m:
        _check_case_path(name, path, m, f"{key}.{name}", m.lines.get(name) if hasattr(m, "lines") else None)
    return dict(m)


def _targets(raw: Any, path: Path, key: str, conditions: dict) -> list[Target]:
    out = []
    for i, t in enumerate(raw or []):
        tkey = f"{key}[{i}]"
        v = validate(t, TARGET_SCHEMA, path, tkey + ".")
        cond = v["condition"] or next(iter(conditions))
        if cond not in conditions:
            raise _err(
                f"unknown condition '{cond}'; defined: {', '.join(conditions)}",
                t,
                tkey + ".condition",
                path,
                "condition",
            )
        trace = None
        win = None
        if v["window_m"] is not None:  # checked by travel_window
            win = (float(v["window_m"][0]), float(v["window_m"][1]))
        if v["trace"]:
            tp = (path.parent / v["trace"]).resolve()
            if not tp.is_file():
                raise _err(f"trace file not found: {tp}", t, tkey + ".trace", path, "trace")
            trace = pd.read_csv(tp)
            col = "Fx_N" if v["measure"].startswith("draught") else "Fz_N"
            if "x_m" not in trace or col not in trace:
                raise _err(f"trace {tp} needs columns x_m and {col}", t, tkey + ".trace", path, "trace")
            sel = trace if win is None else trace[(trace.x_m >= win[0]) & (trace.x_m <= win[1])]
            if v["mean"] is None:
                v["mean"] = float(sel[col].mean())
            if v["sd"] is None:
                v["sd"] = float(sel[col].std(ddof=1))
        if v["mean"] is None or v["sd"] is None:
            raise _err("a target needs mean and sd (or a trace to take them from)", t, tkey, path)
        out.append(
            Target(
                v["name"] or f"{v['measure']}@{cond}",
                v["measure"],
                cond,
                v["mean"],
                v["sd"],
                v["n"],
                v["weight"],
                trace,
                win,
                v["tolerance"],
            )
        )
    return out


def load_doe(
    path: str | Path,
    case: str | Path | None = None,
    fixed: dict[str, Any] | None = None,
    budget: int | None = None,
    only: list[str] | None = None,
    validate_only: list[str] | None = None,
    validation_replicates: int | None = None,
) -> Doe:
    """Load and validate a doe.yaml, section by section.

    ``case`` replaces the doe's case file (e.g. a smoke or paper-scale variant),
    ``fixed`` adds fixed overrides (e.g. parameters calibrated by an earlier campaign),
    ``budget`` replaces the budget, ``only`` keeps just these fitting conditions (and
    the targets on them), ``validate_only`` just these validation conditions (a first
    look before the whole validation) and ``validation_replicates`` replaces the seeds
    per validation condition. What needs the decks (a mesh that does not fit, a parameter
    end that breaks a case) is checked by :func:`calib.simulation.preflight_doe`, which
    a campaign runs before its first simulation.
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
    raw_t = raw.get("targets")
    if only:
        conditions, raw_t = _only(only, conditions, raw_t, raw, path)
    targets = _targets(raw_t, path, "targets", conditions)
    _check_measures(targets, raw_t, base.test, path)
    _check_fill_weighed(targets, raw_t, base, path)
    if v["optimiser"]["kind"] != "none" and not targets:
        raise _err("an optimiser needs at least one target", raw, "targets", path)
    vraw = raw.get("validation") if isinstance(raw.get("validation"), dict) else {}
    raw_vt = vraw.get("targets")
    if validate_only:
        vconds, raw_vt = _validate_only(validate_only, vconds, conditions, raw_vt, raw, path)
    vtargets = _targets(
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
        v["name"] or path.stem,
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
        getattr(raw.get("diagnosis"), "line", None),
        lines,
    )


def _case_section(raw: Any, v: dict, path: Path, case: str | Path | None, fixed: dict | None) -> Case:
    """The doe's case (or ``case`` instead), with ``set:`` and ``fixed`` applied."""
    if case is not None:
        v["case"] = str(Path(find_case(case)).resolve())
    case_ref = Path(v["case"])
    case_path = case_ref if case_ref.is_absolute() else path.parent / case_ref
    if not case_path.is_file():
        shipped = find_case(v["case"])
        if not shipped.is_file():
            raise _err(f"case file not found: {case_path}", raw, "case", path, "case")
        case_path = shipped
    base = load_case(case_path)
    fixed = {**_overrides(raw.get("set"), path, "set"), **(fixed or {})}
    if fixed:
        try:
            base = apply_overrides(base, fixed)
        except ConfigError as exc:
            raise _err(exc.message, raw.get("set"), "set", path) from None
    return base


def _parameter_section(raw: Any, path: Path) -> tuple[list[Parameter], dict[str, int | None]]:
    """The searched parameters and the line each is defined on."""
    praw = _mapping(raw.get("parameters"), path, "parameters")
    params = [_parameter(name, spec, praw, path) for name, spec in praw.items()]
    return params, {name: praw.lines.get(name) for name in praw}


def _parameter(name: str, spec: Any, praw: Any, path: Path) -> Parameter:
    key = f"parameters.{name}"
    _check_case_path(name, path, praw, key, praw.lines.get(name))
    p = validate(spec, PARAM_SCHEMA, path, key + ".")
    if (p["bounds"] is None) == (p["levels"] is None):
        raise _err("give either bounds: [low, high] or levels: [...]", spec, key, path)
    bounds = None
    if p["bounds"] is not None:
        b = p["bounds"]
        if len(b) != 2 or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in b):
            raise _err("bounds must be two numbers [low, high]", spec, key + ".bounds", path, "bounds")
        if b[0] >= b[1]:
            raise _err(
                f"bounds in the wrong order: {b[0]} >= {b[1]} (write [low, high])",
                spec,
                key + ".bounds",
                path,
                "bounds",
            )
        if p["scale"] == "log" and b[0] <= 0:
            raise _err("log scale needs bounds > 0", spec, key + ".bounds", path, "bounds")
        bounds = (float(b[0]), float(b[1]))
    elif len(p["levels"]) < 1:
        raise _err("levels must not be empty", spec, key + ".levels", path, "levels")
    start = p["start"]
    if start is not None:
        if bounds is not None and not (isinstance(start, (int, float)) and bounds[0] <= start <= bounds[1]):
            raise _err(
                f"start {start!r} is outside the bounds [{bounds[0]:g}, {bounds[1]:g}]",
                spec,
                key + ".start",
                path,
                "start",
            )
        if bounds is None and start not in p["levels"]:
            raise _err(f"start {start!r} is not one of the levels", spec, key + ".start", path, "start")
    return Parameter(name, resolve_name(name), bounds, p["scale"], p["levels"], start, p["step"])


def _condition_sections(raw: Any, path: Path) -> tuple[dict, dict]:
    """Fitting conditions (default: one named 'default') and validation conditions."""
    craw = _mapping(raw.get("conditions"), path, "conditions")
    conditions = {c: _overrides(spec, path, f"conditions.{c}") for c, spec in craw.items()} or {"default": {}}
    vraw = raw.get("validation") or {}
    vc = _mapping(vraw.get("conditions") if isinstance(vraw, dict) else None, path, "validation.conditions")
    vconds = {}
    for cname, cspec in vc.items():
        if cname in conditions:
            raise _err(
                f"validation condition '{cname}' is also a fitting condition",
                vc,
                f"validation.conditions.{cname}",
                path,
                cname,
            )
        vconds[cname] = _overrides(cspec, path, f"validation.conditions.{cname}")
    return conditions, vconds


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


def _check_measures(targets: list[Target], raw_t: Any, test: str, path: Path) -> None:
    known = MEASURES_BY_TEST[test]
    for i, t in enumerate(targets):
        if t.measure not in known:
            raise _err(
                f"'{t.measure}' is not a measure of a {test} test"
                + did_you_mean(t.measure, known)
                + f"; measures: {', '.join(known)}",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )


def _check_fill_weighed(targets: list[Target], raw_t: Any, case: Case, path: Path) -> None:
    """A target on the fill's bulk density needs the deck that weighs it."""
    if case.test != "angle_of_repose" or case["cylinder"]["weigh_fill"]:
        return
    for i, t in enumerate(targets):
        if t.measure.startswith("fill_"):
            raise _err(
                f"'{t.measure}' is only measured with cylinder.weigh_fill: true in the case "
                "(or --set cylinder.weigh_fill=true)",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )


def _check_table(design: dict, params: list[Parameter], raw: Any, path: Path) -> None:
    """A table design: every row a mapping that sets every parameter (and case keys)."""
    if design["kind"] != "table":
        return
    if not design["table"]:
        raise _err(
            "design kind 'table' needs a table: list of points", raw.get("design"), "design.table", path
        )
    names = {p.name for p in params} | {p.path for p in params}
    for i, row in enumerate(design["table"]):
        if not isinstance(row, dict):
            raise _err("each table row is a mapping NAME: value", design["table"], f"design.table[{i}]", path)
        for k in row:
            if k not in names:
                _check_case_path(k, path, row, f"design.table[{i}].{k}", row.lines.get(k))
        missing = [p.name for p in params if p.name not in row and p.path not in row]
        if missing:
            raise _err(
                f"this row gives no value for {', '.join(missing)} (every row sets every parameter)",
                design["table"],
                f"design.table[{i}]",
                path,
            )
