"""The names a parameter or ``--set`` may use for case keys: aliases (``mu_r``), group
aliases (``rolling_resistance``: several keys at once), derived names (``psd_spread``) and
dotted keys, with what each stands for and whether a value suits it on its own."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from calib.config.case_schema import CASE_SCHEMA
from calib.config.checks import mean_particle_volume_m3
from calib.config.schema import field_problem

ALIASES: dict[str, str] = {
    "E": "material.youngs_modulus_Pa",
    "mu_s": "sand_sand.friction",
    "mu_r": "sand_sand.rolling_friction",
    "mu_tool": "sand_tool.friction",
    "mu_r_tool": "sand_tool.rolling_friction",
    "mu_wall": "sand_wall.friction",
    "mu_floor": "sand_floor.friction",
    "e": "sand_sand.restitution",
    "ced": "sand_sand.cohesion_J_m3",
    "ced_tool": "sand_tool.cohesion_J_m3",
    "rho": "particles.density_kg_m3",
    "seed": "particles.seed",
    "depth": "tool.depth_m",
    "speed": "tool.speed_m_s",
    "k_ratio": "contact.stiffness_ratio",
    "Y": "contact.yield_strength_Pa",
}


# one name, several case keys: "rolling resistance off" in Rocky's sense is off everywhere
GROUP_ALIASES: dict[str, tuple[str, ...]] = {
    "rolling_resistance": (
        "sand_sand.rolling_friction",
        "sand_tool.rolling_friction",
        "sand_wall.rolling_friction",
    ),
    "restitution": ("sand_sand.restitution", "sand_tool.restitution", "sand_wall.restitution"),
    "cohesion": ("sand_sand.cohesion_J_m3",),
}


def _psd_at_fixed_volume(data: dict, spread: Any) -> dict[str, Any]:
    """A size spread at the same solid volume: as many particles as fill what the case's
    own particles fill. A lab's wider grading fills its bin or cylinder as deep, whereas a
    spread at a fixed count (equal volume per size, so most particles are the small ones)
    makes a shallower bed and mixes that into the effect."""
    p = data["particles"]
    now = mean_particle_volume_m3(p)
    new = mean_particle_volume_m3({**p, "radius_spread": float(spread)})
    return {"particles.radius_spread": spread, "particles.count": max(1, round(p["count"] * now / new))}


# one name, values of several case keys derived from the case it is applied to
DERIVED: dict[str, tuple[str, Callable[[dict, Any], dict[str, Any]]]] = {
    # (the key it is read back from, the function giving every key it sets)
    "psd_spread": ("particles.radius_spread", _psd_at_fixed_volume),
}


def expand(values: dict[str, Any]) -> dict[str, Any]:
    """Replace group aliases by each of their case keys."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        for path in GROUP_ALIASES.get(k, (k,)):
            out[path] = v
    return out


def case_paths(schema: dict | None = None, prefix: str = "") -> list[str]:
    """Every dotted case key below the top-level sections, at any depth (``bin.width_m``,
    ``tool.mouldboard``, ``tool.mouldboard.top_lift_deg``), in schema order."""
    out = []
    for k, f in (CASE_SCHEMA if schema is None else schema).items():
        path = f"{prefix}{k}"
        if prefix:
            out.append(path)
        if isinstance(f.kind, dict):
            out += case_paths(f.kind, path + ".")
    return out


def parameter_names() -> list[str]:
    """Every name a parameter or override may use: aliases, group aliases, section.key
    (and deeper keys such as tool.mouldboard.top_lift_deg)."""
    return sorted(ALIASES) + sorted(GROUP_ALIASES) + sorted(DERIVED) + case_paths()


def keys_of(name: str) -> set[str]:
    """The case keys a parameter or override name stands for: a group alias's several,
    a derived name's the key it is read back from (the keys it derives follow from the
    case it is applied to)."""
    if name in DERIVED:
        return {DERIVED[name][0]}
    return {ALIASES.get(k, k) for k in expand({name: None})}


def value_problem(name: str, value: Any) -> str | None:
    """What is wrong with ``value`` for case key (or alias) ``name`` on its own, by the
    key's type and check; None if nothing. A derived name's value is checked as the key
    it is read back from (``psd_spread`` as ``particles.radius_spread``); the keys it
    sets from it follow from the case. Checks of the case as a whole (geometry, counts)
    are not made here."""
    if name in DERIVED:
        name = DERIVED[name][0]
    for path in expand({name: None}):
        node: Any = CASE_SCHEMA
        parts = ALIASES.get(path, path).split(".")
        for part in parts[:-1]:
            node = node[part].kind
        f = node[parts[-1]]
        if isinstance(f.kind, dict):
            return None
        problem, _ = field_problem(f, value)
        if problem:
            return problem
    return None


def resolve_name(name: str) -> str:
    """The case key a parameter name stands for (the first one, for a group alias)."""
    if name in GROUP_ALIASES:
        return GROUP_ALIASES[name][0]
    if name in DERIVED:
        return DERIVED[name][0]
    return ALIASES.get(name, name)
