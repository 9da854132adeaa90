"""The case schema and the Case: the lab tests, their measures, the aliases, the
geometry checks and ``--set`` overrides (docs/cases.md)."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from calib.config.located import load_yaml
from calib.config.schema import (
    MAX_PARTICLES,
    MAX_REPLICATE,
    OFF,
    F,
    at_least,
    between,
    fraction,
    nonneg,
    plain_name,
    positive,
    travel_window,
    validate,
)
from calib.errors import ConfigError, did_you_mean

TESTS = ("angle_of_repose", "sandbin", "plough")

# the scalar measures each test writes to result.json (calib.simulation), for targets
_TOOL_MEASURES = (
    "draught_N",
    "draught_sd_N",
    "draught_se_N",
    "vertical_N",
    "vertical_sd_N",
    "vertical_se_N",
    "lateral_N",
    "total_force_N",
    "energy_J",
)
MEASURES_BY_TEST: dict[str, tuple[str, ...]] = {
    "angle_of_repose": (
        "angle_deg",
        "angle_sd_deg",
        "angle_all_azimuth_deg",
        "cone_angle_deg",
        "pile_height_m",
        "base_radius_m",
        "fill_bulk_density_kg_m3",  # with cylinder.weigh_fill
        "fill_height_m",
    ),
    "sandbin": _TOOL_MEASURES,
    "plough": (*_TOOL_MEASURES, "furrow_area_mm2"),
}


def _interaction(friction: float, rolling: Any) -> dict[str, F]:
    """One interaction pair. Friction and rolling resistance are what a calibration is
    about, so a case states them (``off`` for no rolling resistance): a default would
    silently be one paper's answer. ``friction``/``rolling`` are only the values that
    run keys made before they were required leave out."""
    return {
        "friction": F(
            float,
            None,
            required=True,
            check=nonneg,
            doc="Coulomb (static) friction coefficient",
            key_default=friction,
        ),
        "restitution": F(float, 0.3, check=fraction, doc="coefficient of restitution"),
        "rolling_friction": F(
            "float_or_off",
            None,
            required=True,
            check=nonneg,
            doc="epsd2 coefficient, or off",
            key_default=rolling,
        ),
        "cohesion_J_m3": F("float_or_off", OFF, check=nonneg, doc="SJKR cohesion energy density"),
    }


def _floor_interaction() -> dict[str, F]:
    """The floor (a bin's floor, the AoR plate) where it differs from the side walls.
    Every value left unset takes sand_wall's; setting any gives the floor an atom type of
    its own (type 4), which the settled bed carries too."""
    return {
        "friction": F(float, None, check=nonneg, doc="Coulomb friction on the floor (unset: sand_wall's)"),
        "restitution": F(float, None, check=fraction, doc="unset: sand_wall's"),
        "rolling_friction": F(
            "float_or_off", None, check=nonneg, doc="epsd2 coefficient, or off (unset: sand_wall's)"
        ),
        "cohesion_J_m3": F("float_or_off", None, check=nonneg, doc="unset: sand_wall's"),
    }


CASE_SCHEMA: dict[str, F] = {
    "test": F(str, required=True, choices=TESTS),
    "name": F(str, "", check=plain_name, doc="letters, digits, _ - . (it names the decks)"),
    "description": F(str, ""),
    "particles": F(
        {
            "radius_m": F(float, required=True, check=positive),
            "radius_spread": F(
                float,
                0.0,
                check=between(0.0, 0.9),
                doc="PSD: radii r(1-s), r, r(1+s) in equal volume; 0 = monodisperse",
            ),
            "density_kg_m3": F(float, 2650.0, check=positive),
            "count": F(int, required=True, check=between(1, MAX_PARTICLES, hi_open=False)),
            "seed": F(
                int,
                1,
                check=between(1, MAX_REPLICATE, hi_open=False),
                doc="replicate number; mapped to LIGGGHTS primes",
            ),
        }
    ),
    "material": F(
        {
            "youngs_modulus_Pa": F(float, None, required=True, check=positive, key_default=1.7e6),
            "poisson_ratio": F(float, 0.3, check=between(0.0, 0.5)),
            "tool_youngs_modulus_Pa": F(float, 2.2e9, check=positive),
            "tool_poisson_ratio": F(float, 0.3, check=between(0.0, 0.5)),
            "wall_youngs_modulus_Pa": F(float, 2.2e9, check=positive),
            "wall_poisson_ratio": F(float, 0.3, check=between(0.0, 0.5)),
        }
    ),
    "sand_sand": F(_interaction(0.7, 0.14)),
    "sand_tool": F(_interaction(0.4, 0.14)),
    "sand_wall": F(_interaction(0.5, 0.14)),
    "sand_floor": F(_floor_interaction()),
    "contact": F(
        {
            "law": F(
                str,
                "rocky",
                choices=("rocky", "edem", "liggghts"),
                doc="the contact model the case follows (docs/contact.md): Rocky's hysteretic linear "
                "spring, EDEM's hysteretic spring (needs yield_strength_Pa), or LIGGGHTS's "
                "hooke/hysteresis as written",
            ),
            "stiffness_ratio": F(
                "float_or_auto",
                "auto",
                check=at_least(1.0),
                doc="law liggghts: coefficientMaxElasticStiffness k2/k1; auto = 1 (viscous restitution only)",
            ),
            "plasticity_depth": F(float, 0.05, check=positive),
            "adhesion_stiffness": F(float, 0.0, check=nonneg),
            "characteristic_velocity_m_s": F(float, 0.5, check=positive),
            "yield_strength_Pa": F(
                "float_or_off",
                OFF,
                check=positive,
                doc="law edem: EDEM's hysteretic-spring yield strength, k1 = 5 R* Y",
            ),
            "cohesion_model": F(str, "sjkr", choices=("sjkr", "sjkr2")),
        }
    ),
    "run": F(
        {
            "timestep_s": F("float_or_auto", "auto", check=positive),
            "np": F(int, 1, check=positive, doc="MPI ranks"),
            "timeout_s": F(float, 3600.0, check=positive),
            "thermo_every": F(int, 2000, check=positive),
            "vtk_every_s": F(
                float,
                0.0,
                check=nonneg,
                doc="ParaView output: particles (and the tool) as a .vtu series every so many s; 0 = off",
            ),
        }
    ),
    "cylinder": F(
        {
            "inner_diameter_m": F(float, 0.100, check=positive),
            "height_m": F(float, 0.20, check=positive),
            "fill_height_m": F(
                float,
                0.19,
                check=positive,
                doc="top of the pour region; loose pouring needs ~3x the sample volume",
            ),
            "lift_speed_m_s": F(float, 0.05, check=positive),
            "lift_height_m": F(float, 0.10, check=positive),
            "settle_s": F(float, 0.3, check=positive),
            "rest_s": F(float, 0.4, check=positive),
            "plate_radius_m": F(float, 0.16, check=positive),
            "weigh_fill": F(
                bool,
                False,
                doc="weigh the settled fill before the lift: fill_bulk_density_kg_m3, fill_height_m "
                "(off by default so that older AoR decks, and the runs stored for them, stay the same)",
            ),
        }
    ),
    "bin": F(
        {
            "length_m": F(float, 0.5, check=positive),
            "width_m": F(float, 0.2, check=positive),
            "fill_height_m": F(float, 0.38, check=positive, doc="height of the pour region"),
            "fill_s": F(float, 1.0, check=positive),
            "resettle_s": F(
                float, 0.05, check=nonneg, doc="settling after the restart with this run's parameters"
            ),
            "clearance_m": F(
                float, 0.4, check=positive, doc="room behind x = 0 where the tool waits before it enters"
            ),
            "box_height_m": F(float, 0.6, check=positive, doc="top of the simulation box"),
            "fill_friction": F(
                "float_or_off",
                OFF,
                check=nonneg,
                doc="sand-sand and sand-wall friction while the bed is poured (lower packs denser); "
                "off = the case's own",
            ),
            "bed_density_kg_m3": F(
                "float_or_off",
                OFF,
                check=positive,
                doc="particle density of the bed fill if not particles.density",
            ),
        }
    ),
    "tool": F(
        {
            "kind": F(str, "box", choices=("box", "tine", "ripper", "mouldboard", "blade", "stl")),
            "wing": F(int, 0, choices=(0, 1, 2, 3)),
            "element": F(str, "Org", check=plain_name),
            "width_m": F(float, 0.03, check=positive),
            "thickness_m": F(float, 0.01, check=positive),
            "height_m": F(float, 0.25, check=positive),
            "rake_deg": F(float, 45.0, check=positive),
            "file": F(str, ""),
            "scale": F(float, 1.0, check=positive, doc="STL unit scale, 0.001 for mm files"),
            "rotate_deg": F(
                "list",
                [0.0, 0.0, 0.0],
                doc="STL rotation [about x, about y, about z] in degrees, applied in that order before placing",
            ),
            "depth_m": F(float, 0.1, check=positive),
            "speed_m_s": F(float, 0.1, check=positive),
            "travel_m": F(float, 0.3, check=positive),
            "start_gap_m": F(float, 0.002, check=nonneg, doc="gap between the tool front and x=0"),
            "sample_every_s": F(float, 0.01, check=positive, doc="force output interval"),
        }
    ),
    "measure": F(
        {
            "window_m": F("list", None, check=travel_window, doc="[x0, x1] travel window for steady means"),
            "active_length_m": F(float, None, doc="alternatively: the last L metres of travel"),
            "furrow": F(bool, False, doc="measure the furrow profile behind the tool"),
        }
    ),
}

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


def expand(values: dict[str, Any]) -> dict[str, Any]:
    """Replace group aliases by each of their case keys."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        for path in GROUP_ALIASES.get(k, (k,)):
            out[path] = v
    return out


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


def parameter_names() -> list[str]:
    """Every name a parameter or override may use: aliases, group aliases, section.key."""
    return (
        sorted(ALIASES)
        + sorted(GROUP_ALIASES)
        + [f"{s}.{k}" for s, f in CASE_SCHEMA.items() if isinstance(f.kind, dict) for k in f.kind]
    )


def resolve_name(name: str) -> str:
    """The case key a parameter name stands for (the first one, for a group alias)."""
    if name in GROUP_ALIASES:
        return GROUP_ALIASES[name][0]
    return ALIASES.get(name, name)


# the solid fraction that LIGGGHTS's insert/pack reliably reaches in a pour region (random
# insertion without overlaps: 22.7k spheres in a 0.125 m3 region stopped at 0.33, 3000
# spheres filled a smoke plough region at 0.30)
POUR_PACKING = 0.32


def mean_particle_volume_m3(p: dict) -> float:
    """Mean volume (m3) of one particle of the three-size PSD (equal volume fractions)."""
    r, s = p["radius_m"], p["radius_spread"]
    radii = [r] if s == 0 else [r * (1 - s), r, r * (1 + s)]
    # equal volume per size: the number-weighted mean volume is the harmonic mean
    vols = [4 / 3 * math.pi * x**3 for x in radii]
    return len(vols) / sum(1 / v for v in vols)


BED_PACKING = 0.6  # solid fraction of a settled bed, for estimates before it exists


def largest_radius_m(p: dict) -> float:
    """Radius (m) of the largest particle of the three-size PSD of ``particles`` ``p``."""
    return p["radius_m"] * (1 + p["radius_spread"])


def estimated_bed_height_m(data: dict) -> float:
    """Bed height (m) a bin test's particles make at a solid fraction of BED_PACKING."""
    p, b = data["particles"], data["bin"]
    return p["count"] * mean_particle_volume_m3(p) / (BED_PACKING * b["length_m"] * b["width_m"])


def _check_geometry(data: dict, file: Any) -> None:
    """Particles, containers and pour regions that cannot work, before LIGGGHTS starts."""
    p = data["particles"]
    d_max = 2 * largest_radius_m(p)
    need = p["count"] * mean_particle_volume_m3(p) / POUR_PACKING  # m3 of loose pour
    if data["test"] == "angle_of_repose":
        _check_cylinder(data, file, d_max, need)
    else:
        _check_bin(data, file, d_max, need)


def _check_cylinder(data: dict, file: Any, d_max: float, need: float) -> None:
    """The lifting cylinder: wide enough for the particles, room to pour them."""
    p = data["particles"]
    cyl = data["cylinder"]
    if cyl["inner_diameter_m"] < 3 * d_max:
        raise ConfigError(
            f"the largest particle ({d_max * 1000:.3g} mm) is too large for a cylinder of "
            f"{cyl['inner_diameter_m'] * 1000:.3g} mm: it needs at least 3 diameters; "
            "use smaller particles or a wider cylinder",
            file,
            None,
            "particles.radius_m",
        )
    top = min(cyl["fill_height_m"], cyl["height_m"] - d_max / 2)
    if top < 2 * d_max:
        raise ConfigError(
            f"{cyl['fill_height_m']} m leaves no room to pour particles of {d_max * 1000:.3g} mm "
            "(at least 2 diameters)",
            file,
            None,
            "cylinder.fill_height_m",
        )
    r_in = cyl["inner_diameter_m"] / 2 - d_max / 2 - 0.001
    room = math.pi * r_in**2 * (top - d_max / 2)
    if need > room:
        raise ConfigError(
            f"{p['count']} particles need about {need * 1e6:.4g} cm3 of pour region, the cylinder "
            f"holds {room * 1e6:.4g} cm3 up to its fill height: raise cylinder.fill_height_m "
            "(and height_m) or lower particles.count",
            file,
            None,
            "particles.count",
        )


def _check_bin(data: dict, file: Any, d_max: float, need: float) -> None:
    """The bin: room to pour, a bed deeper than the tool, a tool narrower than the bin."""
    p = data["particles"]
    b, t = data["bin"], data["tool"]
    if b["fill_height_m"] < 2 * d_max:
        raise ConfigError(
            f"{b['fill_height_m']} m leaves no room to pour particles of {d_max * 1000:.3g} mm",
            file,
            None,
            "bin.fill_height_m",
        )
    room = (b["length_m"] - d_max) * (b["width_m"] - d_max) * (b["fill_height_m"] - d_max / 2)
    if need > room:
        raise ConfigError(
            f"{p['count']} particles need about {need:.3g} m3 of pour region, the bin holds "
            f"{room:.3g} m3 up to bin.fill_height_m: raise it (and box_height_m) or lower particles.count",
            file,
            None,
            "particles.count",
        )
    bed = estimated_bed_height_m(data)
    if t["depth_m"] > bed - d_max:
        raise ConfigError(
            f"a tool {t['depth_m']} m deep reaches the floor of a bed about {bed:.3g} m deep "
            f"({p['count']} particles in {b['length_m']} x {b['width_m']} m): lower tool.depth_m or "
            "raise particles.count",
            file,
            None,
            "tool.depth_m",
        )
    if t["kind"] in ("box", "blade", "mouldboard") and t["width_m"] > b["width_m"] - 2 * d_max:
        raise ConfigError(
            f"a tool {t['width_m']} m wide does not fit a bin {b['width_m']} m wide with a particle "
            "diameter either side: narrow the tool or widen bin.width_m",
            file,
            None,
            "tool.width_m",
        )


def _check_consistency(data: dict, file: Any) -> None:
    _check_geometry(data, file)
    if data["contact"]["law"] == "edem" and data["contact"]["yield_strength_Pa"] == OFF:
        raise ConfigError(
            "contact.law edem needs contact.yield_strength_Pa (EDEM's Y: k1 = 5 R* Y)",
            file,
            None,
            "contact.yield_strength_Pa",
        )
    if data["test"] in ("sandbin", "plough"):
        rot = data["tool"]["rotate_deg"]
        if len(rot) != 3 or not all(isinstance(a, (int, float)) and math.isfinite(a) for a in rot):
            raise ConfigError("expected [rx, ry, rz] in degrees", file, None, "tool.rotate_deg")
        if data["tool"]["kind"] == "stl" and not data["tool"]["file"]:
            raise ConfigError("tool.kind is stl but tool.file is empty", file, None, "tool.file")


def load_case(path: str | Path) -> Case:
    """Load and validate a case YAML file, or a shipped case by name (``smoke/aor``)."""
    from calib.resources import find_case

    path = find_case(path)
    raw = load_yaml(path)
    data = validate(raw, CASE_SCHEMA, path)
    _check_consistency(data, path)
    return Case(data=data, source=path.resolve())


def case_from_dict(raw: dict, source: Path | None = None) -> Case:
    data = validate(raw, CASE_SCHEMA, source)
    _check_consistency(data, source)
    return Case(data=data, source=source)


def parse_value(text: str) -> Any:
    """``--set`` values: numbers, 'off', 'auto', true/false, or strings."""
    t = text.strip()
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
    for name, value in expand(values).items():
        path = resolve_name(name)
        parts = path.split(".")
        node: Any = data
        schema: Any = CASE_SCHEMA
        for i, part in enumerate(parts):
            if not isinstance(schema, dict) or part not in schema:
                raise ConfigError(
                    "unknown parameter" + did_you_mean(path, parameter_names()), None, None, name
                )
            f = schema[part]
            if i < len(parts) - 1:
                node = node[part]
                schema = f.kind
            else:
                node[part] = value
    new = case_from_dict(data, case.source)
    new.overrides = {**case.overrides, **{resolve_name(k): v for k, v in values.items()}}
    return new
