"""A doe's searched parameters: each one's bounds or levels and start checked, no case
key searched twice, every end of a range a value its key takes, and a table design's rows
inside them (``parameters:`` and ``design.table``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from calib.config import OFF, keys_of, resolve_name, validate, value_problem
from calib.doe.schema import PARAM_SCHEMA, check_case_path, doe_error, mapping_at
from calib.errors import ConfigError
from calib.space import Parameter


def load_parameters(raw: Any, path: Path) -> tuple[list[Parameter], dict[str, int | None]]:
    """The searched parameters and the line each is defined on."""
    praw = mapping_at(raw.get("parameters"), path, "parameters")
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
    if not isinstance(spec, dict):  # mu_r: 0.3, a value where its search belongs
        raise ConfigError(
            f"expected its search ({{bounds: [low, high]}} or {{levels: [...]}}), got {spec!r}; "
            "a fixed value goes under set:",
            path,
            praw.lines.get(name),
            key,
        )
    p = validate(spec, PARAM_SCHEMA, path, key + ".")
    if (p["bounds"] is None) == (p["levels"] is None):
        raise doe_error("give either bounds: [low, high] or levels: [...]", spec, key, path)
    if p["levels"] is not None and p["scale"] == "log":
        # levels are run as listed: a scale would change nothing, silently
        raise doe_error(
            "scale: log applies to bounds; levels are run as listed: remove scale",
            spec,
            key + ".scale",
            path,
            "scale",
        )
    bounds = None
    if p["bounds"] is not None:
        b = p["bounds"]
        if len(b) != 2 or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in b
        ):
            raise doe_error(
                "bounds must be two finite numbers [low, high]", spec, key + ".bounds", path, "bounds"
            )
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
    elif len(p["levels"]) < 2:
        raise doe_error(
            "levels must hold at least two values: a parameter of one level is searched over nothing "
            "(fix it with set: instead)",
            spec,
            key + ".levels",
            path,
            "levels",
        )
    elif repeated := sorted(
        {repr(v) for i, v in enumerate(p["levels"]) if _level_key(v) in map(_level_key, p["levels"][:i])}
    ):
        raise doe_error(
            f"levels repeat {', '.join(repeated)}: each level is one point of the search, give it once",
            spec,
            key + ".levels",
            path,
            "levels",
        )
    start = p["start"]
    if start is not None:
        if bounds is not None and (isinstance(start, bool) or not isinstance(start, (int, float))):
            # "0.3" in quotes is text, and yes/no read as booleans: not "outside the bounds"
            shown = "a yes/no value" if isinstance(start, bool) else f"{start!r}, text"
            raise doe_error(
                f"start is {shown}, not a number: write it unquoted, e.g. start: {bounds[0]:g}",
                spec,
                key + ".start",
                path,
                "start",
            )
        if bounds is not None and not (bounds[0] <= start <= bounds[1]):
            raise doe_error(
                f"start {start!r} is outside the bounds [{bounds[0]:g}, {bounds[1]:g}]",
                spec,
                key + ".start",
                path,
                "start",
            )
        if bounds is None and start not in p["levels"]:
            raise doe_error(f"start {start!r} is not one of the levels", spec, key + ".start", path, "start")
    step = p["step"]
    if step is not None and bounds is None:
        raise doe_error(
            "step applies to bounds (trial-and-error steps by it); levels are tried one by one: remove step",
            spec,
            key + ".step",
            path,
            "step",
        )
    if step is not None and step >= bounds[1] - bounds[0]:
        # the first step would land past a bound and be clipped to it: a jump, not a step
        raise doe_error(
            f"step {step:g} is not narrower than the range [{bounds[0]:g}, {bounds[1]:g}] "
            f"({bounds[1] - bounds[0]:g} wide): give a step well inside it, e.g. "
            f"{(bounds[1] - bounds[0]) / 4:.3g}, or none (a quarter of the range"
            f"{', in log space' if p['scale'] == 'log' else ''})",
            spec,
            key + ".step",
            path,
            "step",
        )
    return Parameter(name, resolve_name(name), bounds, p["scale"], p["levels"], start, step)


def check_parameter_ends(params: list[Parameter], raw: Any, path: Path) -> None:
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


#: the design keys each design kind reads (besides kind): one set under another kind would
#: do nothing, silently (a table under lhs runs the lhs)
DESIGN_READS = {
    "none": (),
    "table": ("table",),
    "factorial": ("levels",),
    "lhs": ("runs", "seed"),
    "sobol": ("runs", "seed"),
    "oat": (),
}


def check_design_keys(raw: Any, kind: str, path: Path) -> None:
    """Every key given under ``design:`` is one its ``kind`` (validated) reads
    (:data:`DESIGN_READS`)."""
    d = raw.get("design")
    if not isinstance(d, dict):
        return
    reads = DESIGN_READS.get(kind, ())
    for k in d:
        if k != "kind" and k not in reads:
            users = [kd for kd, ks in DESIGN_READS.items() if k in ks]
            said = f"by kind {' or '.join(users)}" if users else "by no kind"
            raise doe_error(
                f"design kind {kind} does not read {k} (it is read {said}): remove it, or change the kind",
                d,
                f"design.{k}",
                path,
                k,
            )


def check_table(design: dict, params: list[Parameter], raw: Any, path: Path) -> None:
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
            # checked here, at the row's own line: applied to the case it would be reported
            # against the case file, which does not hold it
            if problem := value_problem(k, row[k]):
                raise doe_error(problem, row, f"design.table[{i}].{k}", path, k)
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


def _level_key(v: Any) -> tuple:
    """What a level stands for: 'off', false and null alike (one switched-off model), a
    number by its value (0.1 and 1e-1), else the value itself; not ==, for which 0 and
    false are one."""
    if v is None or v is False or v == OFF:
        return ("off",)
    if isinstance(v, bool):
        return ("true",)
    if isinstance(v, (int, float)):
        return ("number", float(v))
    return ("value", repr(v))
