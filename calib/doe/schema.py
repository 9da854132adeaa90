"""doe.yaml's schema: the keys of each section, their types, defaults and checks."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from calib.config import (
    GROUP_ALIASES,
    F,
    at_least,
    case_paths,
    nonneg,
    parameter_names,
    plain_name,
    positive,
    resolve_name,
    travel_window,
)
from calib.errors import ConfigError, did_you_mean
from calib.space import MAX_REPLICATES

PARAM_SCHEMA = {
    "bounds": F("list", None, doc="[low, high] for a continuous parameter"),
    "scale": F(str, "linear", choices=("linear", "log")),
    "levels": F("list", None, doc="discrete values; 'off' switches a model off"),
    "start": F("any", None, doc="starting value for trial-and-error"),
    "step": F(float, None, check=positive, doc="first step for trial-and-error"),
    "unit": F(str, ""),
}

TARGET_SCHEMA = {
    "name": F(str, "", check=plain_name),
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


def seeds_problem(v: Any) -> str | None:
    """Seeds per point: at least one (none for verification), fewer than the gap
    between the phases' seed ranges."""
    if isinstance(v, int) and not 0 <= v < MAX_REPLICATES:
        return f"must be 0-{MAX_REPLICATES - 1} (seed ranges of search and verification must not overlap)"
    return None


DOE_SCHEMA: dict[str, F] = {
    "name": F(str, "", check=plain_name),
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
            # one level would put every continuous parameter at its low end (linspace(0, 1, 1))
            "levels": F(int, 3, check=at_least(2), doc="levels per continuous parameter (factorial)"),
            "table": F("list", None, doc="explicit points, a list of NAME: value mappings"),
            "seed": F(int, 0, check=nonneg),
        }
    ),
    "optimiser": F(
        {
            "kind": F(str, "surrogate", choices=("none", "trial_and_error", "surrogate")),
            "replicates": F(
                int, 1, check=lambda v: positive(v) or seeds_problem(v), doc="seeds per evaluated point"
            ),
            "verify_replicates": F(
                int, 3, check=seeds_problem, doc="fresh seeds at the declared point before it is trusted"
            ),
            "max_verify_replicates": F(
                int,
                0,
                check=seeds_problem,
                doc="most verification seeds an undecided test may grow to (0: 4 x verify)",
            ),
            "seed": F(int, 0, check=nonneg),
            "batch": F(int, 0, check=nonneg, doc="points asked at once (0: = jobs)"),
            "settings": F("any", None, doc="overrides of optimisers.SurrogateSettings, NAME: value"),
        }
    ),
    "budget": F(int, 30, check=positive, doc="most simulations to start (replicates included)"),
    "tolerance": F(
        float, 2.0, check=positive, doc="k: a target's margin is k x sd unless it states its own tolerance"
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


def check_case_path(name: str, path: Path, raw: Any, key: str, line_of: Any) -> None:
    """A parameter or override name must be an alias or a case's section.key."""
    if name in GROUP_ALIASES:
        return
    if resolve_name(name) not in case_paths():
        raise ConfigError(
            "not a case parameter"
            + did_you_mean(name, parameter_names())
            + "; use an alias (E, mu_r, mu_s, mu_tool, ...) or section.key",
            path,
            line_of,
            key,
        )


def doe_error(msg: str, raw: Any, key: str, path: Path, subkey: str | None = None) -> ConfigError:
    """A ConfigError at ``key`` of the doe ``path``: on the line of ``subkey`` within the
    located mapping ``raw`` where it has one, else on ``raw``'s own line."""
    lines = getattr(raw, "lines", {})
    line = lines.get(subkey) if subkey is not None else getattr(raw, "line", None)
    return ConfigError(msg, path, line or getattr(raw, "line", None), key)


def mapping_at(raw: Any, path: Path, key: str) -> dict:
    """``raw`` as a mapping NAME: value (empty where absent); ConfigError at ``key`` of
    ``path`` where it is something else."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise ConfigError("expected a mapping of NAME: value", path, getattr(raw, "line", None), key)
    return raw
