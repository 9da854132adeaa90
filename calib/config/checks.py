"""Checks of a validated case that span several keys: particles that do not fit their
container, a pour region too small, a tool deeper than its bed, settings that need each
other. They run before LIGGGHTS starts, and each error names the key to change. The
packing estimates they rest on are here too."""

from __future__ import annotations

import math
from typing import Any

from calib.config.case_schema import CASE_SCHEMA, UNUSED_SECTIONS
from calib.config.located import OFF
from calib.errors import ConfigError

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
#: the widest plate (its radius, the box's half width) in cylinder diameters: a pile at 5
#: degrees spreads about 4; LIGGGHTS bins the whole box, so a plate in km (a unit slip)
#: would fill the memory before the first step
MAX_PLATE_DIAMETERS = 20.0
#: fewest force samples a steady window may hold (a mean and its batch-means error need some)
MIN_WINDOW_SAMPLES = 10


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


def _check_pour_top(
    top_m: float, height_m: float, section: str, whose: str, file: Any, height_key: str = "height_m"
) -> None:
    """A pour region's top (``section``.fill_height_m) under the top of what holds it."""
    if top_m > height_m:
        raise ConfigError(
            f"the pour region's top, {top_m:g} m, is above {whose} {height_m:g} m "
            f"({section}.{height_key}): lower it, or raise {section}.{height_key}",
            file,
            None,
            f"{section}.fill_height_m",
        )


#: the shortest pour a case may give, in fall times of a sphere from the pour region's top
#: (sqrt(2 h / g)): under it the spheres are still falling when the next stage starts (the
#: shipped cases give 0.6-3.4 of it, a pile's settle 0.6 in the smoke pour)
MIN_POUR_FALL_TIMES = 0.5
GRAVITY_M_S2 = 9.81


def _check_pour_time(top_m: float, pour_s: float, key: str, file: Any) -> None:
    """A pour (``key``, s) long enough for a sphere to fall from the pour region's top."""
    fall = math.sqrt(2 * top_m / GRAVITY_M_S2)
    if pour_s < MIN_POUR_FALL_TIMES * fall:
        raise ConfigError(
            f"{key} {pour_s:g} s is under {MIN_POUR_FALL_TIMES:g} x the {fall:.2g} s a sphere takes to fall from the pour "
            f"region's top ({top_m:g} m): the spheres would still be in the air when the next stage "
            f"starts; give at least {MIN_POUR_FALL_TIMES * fall:.2g} s (the shipped cases give 0.6-3.4 "
            "times the fall)",
            file,
            None,
            key,
        )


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
    _check_pour_top(cyl["fill_height_m"], cyl["height_m"], "cylinder", "the cylinder's", file)
    _check_pour_time(cyl["fill_height_m"], cyl["settle_s"], "cylinder.settle_s", file)
    if cyl["plate_radius_m"] < cyl["inner_diameter_m"] / 2 + d_max:
        raise ConfigError(
            f"a plate of radius {cyl['plate_radius_m']:g} m (the box's half width) does not hold the "
            f"{cyl['inner_diameter_m']:g} m cylinder; give at least its radius plus a particle "
            "diameter, and room for the pile to spread",
            file,
            None,
            "cylinder.plate_radius_m",
        )
    if cyl["plate_radius_m"] > MAX_PLATE_DIAMETERS * cyl["inner_diameter_m"]:
        raise ConfigError(
            f"a plate of radius {cyl['plate_radius_m']:g} m is "
            f"{cyl['plate_radius_m'] / cyl['inner_diameter_m']:.3g} cylinder diameters: a pile spreads "
            f"a few (about 4 at 5 degrees), and LIGGGHTS bins the whole box; give at most "
            f"{MAX_PLATE_DIAMETERS:g} x cylinder.inner_diameter_m ({MAX_PLATE_DIAMETERS * cyl['inner_diameter_m']:g} m)",
            file,
            None,
            "cylinder.plate_radius_m",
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
    _check_pour_top(b["fill_height_m"], b["box_height_m"], "bin", "the box's", file, "box_height_m")
    _check_pour_time(b["fill_height_m"], b["fill_s"], "bin.fill_s", file)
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
    if "width_m" in TOOL_SHAPE_KEYS[t["kind"]] and t["width_m"] > b["width_m"] - 2 * d_max:
        raise ConfigError(
            f"a tool {t['width_m']} m wide does not fit a bin {b['width_m']} m wide with a particle "
            "diameter either side: narrow the tool or widen bin.width_m",
            file,
            None,
            "tool.width_m",
        )


def check_consistency(data: dict, file: Any) -> None:
    """Everything a schema cannot say about a validated case's ``data``: geometry that
    cannot work and settings that need each other. ConfigError names ``file`` and the key."""
    _check_geometry(data, file)
    if data["contact"]["law"] == "edem" and data["contact"]["yield_strength_Pa"] == OFF:
        raise ConfigError(
            "contact.law edem needs contact.yield_strength_Pa (EDEM's Y: k1 = 5 R* Y)",
            file,
            None,
            "contact.yield_strength_Pa",
        )
    if data["test"] in ("sandbin", "plough"):
        t = data["tool"]
        rot = t["rotate_deg"]
        if len(rot) != 3 or not all(
            isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a) for a in rot
        ):
            raise ConfigError("expected [rx, ry, rz] in degrees", file, None, "tool.rotate_deg")
        if t["kind"] == "stl" and not t["file"]:
            raise ConfigError("tool.kind is stl but tool.file is empty", file, None, "tool.file")
        _check_measure_window(data, file)


#: the tool keys each built-in shape (and a mesh of your own) is built from: under another
#: kind they are not read (tool_mesh), so a value there would run without a word
TOOL_SHAPE_KEYS: dict[str, tuple[str, ...]] = {
    "box": ("width_m", "thickness_m", "height_m"),
    "blade": ("width_m", "height_m", "rake_deg"),
    "tine": ("wing",),
    "ripper": ("element",),
    "mouldboard": ("width_m", "mouldboard"),
    "stl": ("file", "scale", "rotate_deg"),
}
#: the contact keys only one law reads (calib.contact_law): Rocky's law reads none of them
LAW_KEYS: dict[str, tuple[str, ...]] = {
    "rocky": (),
    "edem": ("yield_strength_Pa",),
    "liggghts": ("stiffness_ratio", "plasticity_depth", "adhesion_stiffness", "characteristic_velocity_m_s"),
}


def _default(section: str, key: str) -> Any:
    """The schema default of case key ``section.key`` (a sub-section's as a mapping)."""
    f = CASE_SCHEMA[section].kind[key]
    return {k: g.default for k, g in f.kind.items()} if isinstance(f.kind, dict) else f.default


#: the key that chooses which of a section's keys are read: (section, selector, its table)
_SELECTORS = (("contact", "law", LAW_KEYS), ("tool", "kind", TOOL_SHAPE_KEYS))


def _selection(data: dict, section: str) -> tuple[str, dict[str, tuple[str, ...]]] | None:
    """(the selector's key, its table) of ``section`` in ``data``, where the section has
    one and the test reads the section."""
    for sec, selector, table in _SELECTORS:
        if sec == section and section not in UNUSED_SECTIONS.get(data["test"], ()):
            return f"{section}.{selector}", table
    return None


def unread_reason(data: dict, key: str) -> str | None:
    """Why case key ``key`` (dotted, e.g. ``contact.stiffness_ratio``) is read by nothing
    in ``data``'s decks, where it belongs to another contact law or tool kind; else None."""
    section, _, rest = key.partition(".")
    name = rest.split(".", 1)[0]
    chosen = _selection(data, section)
    if chosen is None:
        return None
    selector, table = chosen
    which = data[section][selector.split(".")[1]]
    owners = [k for k, keys in table.items() if name in keys]
    if not owners or which in owners:
        return None
    return f"{section}.{name} is read by {selector} {' or '.join(owners)} only, and this case's is {which}"


def check_keys_read(
    data: dict,
    file: Any,
    sections: tuple[str, ...] = ("contact", "tool"),
    only: set[str] | None = None,
) -> None:
    """A key of another contact law or tool kind, given a value (not its default), is
    refused: the decks would not read it (a mesh meant to be used with tool.kind left at
    box, a stiffness ratio under Rocky's law), and the run would go on without it.
    ``sections``: those to check. ``only``: the dotted keys to check, where not all
    (a case whose law or kind a condition switches keeps the file's keys of the other
    one, so only the keys the condition itself sets are checked there)."""
    for section in sections:
        chosen = _selection(data, section)
        if chosen is None:
            continue
        selector, table = chosen
        for name in sorted({k for keys in table.values() for k in keys}):
            key = f"{section}.{name}"
            if only is not None and not any(k == key or k.startswith(key + ".") for k in only):
                continue
            if data[section][name] == _default(section, name) or not (why := unread_reason(data, key)):
                continue
            owners = " or ".join(k for k, keys in table.items() if name in keys)
            if section == "tool" and name in TOOL_SHAPE_KEYS["stl"]:
                fix = f"set tool.kind: stl to use the mesh, or remove {key}"
            else:
                fix = f"remove it, or set {selector}: {owners}"
            raise ConfigError(f"{why} (the run would go on without it): {fix}", file, None, key)


def _check_measure_window(data: dict, file: Any) -> None:
    """The steady window lies within the tool's travel and holds force samples."""
    t, m = data["tool"], data["measure"]
    travel, win, last = t["travel_m"], m["window_m"], m["active_length_m"]
    if win is not None and last is not None:
        raise ConfigError(
            "measure.window_m and measure.active_length_m both given: give one",
            file,
            None,
            "measure.window_m",
        )
    if win is not None and not (0 <= win[0] and win[1] <= travel):
        raise ConfigError(
            f"measure.window_m [{win[0]:g}, {win[1]:g}] m is not within the tool's travel, 0-{travel:g} m "
            "(tool.travel_m): move it inside, or lengthen the travel",
            file,
            None,
            "measure.window_m",
        )
    if last is not None and not 0 < last <= travel:
        raise ConfigError(
            f"measure.active_length_m {last:g} m: the last part of the travel is measured, so give "
            f"more than 0 and at most the travel, {travel:g} m",
            file,
            None,
            "measure.active_length_m",
        )
    span = (win[1] - win[0]) if win is not None else (last if last is not None else 0.55 * travel)
    samples = span / t["speed_m_s"] / t["sample_every_s"]
    if samples < MIN_WINDOW_SAMPLES:
        raise ConfigError(
            f"tool.sample_every_s {t['sample_every_s']:g} s gives {samples:.1f} force samples over the "
            f"{span:g} m measured at {t['speed_m_s']:g} m/s; a steady mean needs at least "
            f"{MIN_WINDOW_SAMPLES}: sample more often",
            file,
            None,
            "tool.sample_every_s",
        )
