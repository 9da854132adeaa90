"""A small schema language: fields with a kind, a default, a check and a doc line;
:func:`validate` fills defaults and names the file, line and dotted key of any error."""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from calib.config.located import OFF, Located
from calib.errors import ConfigError, did_you_mean


@dataclass
class F:
    """One field of a schema: ``kind`` is float, int, str, bool, 'float_or_off',
    'float_or_auto', 'list' or a nested schema (dict). ``choices`` restrict values."""

    kind: Any
    default: Any = None
    required: bool = False
    choices: tuple | None = None
    check: Callable[[Any], str | None] | None = None
    doc: str = ""
    # the value a run key leaves out for a field that has no default (any more), so that
    # runs stored before it became required keep their keys (calib.identity.run_key)
    key_default: Any = None


def positive(v: Any) -> str | None:
    ok = v is None or v in (OFF, "auto") or (isinstance(v, (int, float)) and v > 0)
    return None if ok else "must be > 0"


def nonneg(v: Any) -> str | None:
    return None if v is None or v == OFF or (isinstance(v, (int, float)) and v >= 0) else "must be >= 0"


_NAME_CHARS = r"A-Za-z0-9_.\-"  # what a name may hold: letters, digits, _ . -
_PLAIN = re.compile(f"[{_NAME_CHARS}]*")


def plainly(text: str) -> str:
    """``text`` with every character a name may not hold (:func:`plain_name`) made '-'."""
    return re.sub(f"[^{_NAME_CHARS}]", "-", text)


def plain_name(v: Any) -> str | None:
    """Names that reach a deck (its header comment) or a file name: letters, digits, _ - .
    A newline in a name would otherwise end the comment and start a LIGGGHTS command."""
    if isinstance(v, str) and _PLAIN.fullmatch(v):
        return None
    return "may hold only letters, digits, '_', '-' and '.' (no spaces or line breaks)"


def between(lo: float, hi: float, hi_open: bool = True) -> Callable[[Any], str | None]:
    """A check for lo <= v < hi (or <= hi)."""

    def check(v: Any) -> str | None:
        if v is None or v == OFF or v == "auto":
            return None
        ok = lo <= v < hi if hi_open else lo <= v <= hi
        return None if ok else f"must be in [{lo:g}, {hi:g}{')' if hi_open else ']'}"

    return check


def at_least(lo: float) -> Callable[[Any], str | None]:
    def check(v: Any) -> str | None:
        return None if v in (None, OFF, "auto") or v >= lo else f"must be >= {lo:g}"

    return check


# the most particles calib will render: beyond this a typo (1e9) would run for months
MAX_PARTICLES = 20_000_000
MAX_REPLICATE = 50_000  # seeds map to disjoint windows of LIGGGHTS primes (decks.prime_seeds)


def travel_window(v: Any) -> str | None:
    """A window of tool travel [x0, x1] (m), x0 < x1; None means the default window."""
    if v is None:
        return None
    ok = (
        isinstance(v, list)
        and len(v) == 2
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    )
    return None if ok and v[0] < v[1] else "expected [x0, x1] with x0 < x1 (metres of travel)"


#: the largest friction and rolling-resistance coefficients a case may state: far past any
#: sand's (the papers': 0.1-1.5), so that a typo (60 for 0.6) is caught, not simulated
MAX_FRICTION = 5.0


def coefficient(v: Any) -> str | None:
    """A friction or rolling-resistance coefficient: 0 to :data:`MAX_FRICTION` (or off)."""
    if v is None or v == OFF or (isinstance(v, (int, float)) and 0 <= v <= MAX_FRICTION):
        return None
    if isinstance(v, (int, float)) and v < 0:
        return "must be >= 0"
    return f"must be at most {MAX_FRICTION:g} (sands lie within 0.1-1.5; is it a typo?)"


#: the longest simulated time a case may state for one stage (s): lab tests last seconds,
#: so more is a typo (or minutes), and the stage's step count would overflow
MAX_DURATION_S = 1e4


def duration(v: Any) -> str | None:
    """A simulated time in s: > 0 and at most :data:`MAX_DURATION_S` (or auto)."""
    if v is None or v == "auto" or (isinstance(v, (int, float)) and 0 < v <= MAX_DURATION_S):
        return None
    return f"must be > 0 and at most {MAX_DURATION_S:g} s of simulated time (lab tests last seconds)"


def duration_or_zero(v: Any) -> str | None:
    """:func:`duration`, or 0 (a stage left out)."""
    return None if v == 0 else duration(v)


def plausible(lo: float, hi: float, unit: str, hint: str) -> Callable[[Any], str | None]:
    """A check for a physical value in [lo, hi] ``unit``: outside it is a typo or another
    unit, said with ``hint``."""

    def check(v: Any) -> str | None:
        if v is None or v in (OFF, "auto") or (isinstance(v, (int, float)) and lo <= v <= hi):
            return None
        return f"must be in [{lo:g}, {hi:g}]{' ' + unit if unit else ''} ({hint})"

    return check


#: the largest sphere radius a case may state (m): DEM soils use spheres of 0.5-60 mm, so
#: past half a metre the case is in millimetres (radius_m: 4 for 4 mm)
MAX_PARTICLE_RADIUS_M = 0.5
#: the smallest: past 10 µm the particle counts and the time step are nothing a bench
#: test runs (and near 0 the volumes divide by it)
MIN_PARTICLE_RADIUS_M = 1e-5


def particle_radius(v: Any) -> str | None:
    """A sphere radius in m: at least :data:`MIN_PARTICLE_RADIUS_M`, at most
    :data:`MAX_PARTICLE_RADIUS_M`."""
    if problem := positive(v):
        return problem
    if isinstance(v, (int, float)) and v < MIN_PARTICLE_RADIUS_M:
        return f"must be at least {MIN_PARTICLE_RADIUS_M:g} m (10 µm: DEM soils use spheres of 0.5-60 mm)"
    if isinstance(v, (int, float)) and v > MAX_PARTICLE_RADIUS_M:
        return (
            f"must be at most {MAX_PARTICLE_RADIUS_M:g} m (DEM soils use spheres of 0.5-60 mm; "
            "is the case in millimetres?)"
        )
    return None


#: the solid densities a particle may have (kg/m3): cork to tungsten; 2.65 is sand in g/cm3
SOLID_DENSITY_RANGE_KG_M3 = (100.0, 20000.0)
#: the largest unloading-to-loading stiffness ratio k2/k1 a case may state: the papers'
#: hysteretic springs have k2/k1 = 1/e², so 1e4 is a restitution of 0.01; past it the time
#: step (set by k2) shrinks towards nothing
MAX_STIFFNESS_RATIO = 1e4
stiffness_ratio = plausible(1.0, MAX_STIFFNESS_RATIO, "", "k2/k1 = 1/e² for a restitution e; 1e4 is e 0.01")
solid_density = plausible(*SOLID_DENSITY_RANGE_KG_M3, "kg/m3", "quartz sand is 2650; is it in g/cm3?")

#: the range of Young's moduli a case may state (Pa): DEM soils use about 1e5-1e10, steel
#: 2e11; outside it is a typo or a unit slip (GPa for Pa), and near 0 the time step and the
#: springs divide by it
MODULUS_RANGE_PA = (1e3, 1e13)
modulus = plausible(*MODULUS_RANGE_PA, "Pa", "DEM soils use about 1e5-1e10 Pa; is it a typo or another unit?")


#: restitution as low as this and no lower: the hysteretic laws' unloading spring is
#: k1 / e², so e 1e-3 is a million times stiffer and the time step a thousand times shorter
MIN_RESTITUTION = 0.01
restitution = plausible(MIN_RESTITUTION, 1.0, "", "the unloading spring is k1/e²: e 0.01 is already 10⁴ k1")
#: SJKR cohesion energy densities soils are calibrated at (J/m³): 1e3-1e6 (ucgul2020's loam
#: 10,540); past 1e8 a sphere of 10 mm holds more than its weight a thousandfold
COHESION_RANGE_J_M3 = (0.0, 1e8)
cohesion_energy = plausible(
    *COHESION_RANGE_J_M3, "J/m3", "soils' SJKR cohesion lies within about 1e3-1e6 J/m3"
)
#: LIGGGHTS's hooke/hysteresis adhesion stiffness, as a multiple of k1
adhesion_stiffness = plausible(0.0, 100.0, "", "the adhesion branch's stiffness as a multiple of k1")
characteristic_velocity = plausible(
    1e-3, 100.0, "m/s", "the impact speed k1 is set at: tool speeds are 0.01-10 m/s"
)
#: EDEM's hysteretic-spring yield strength (Pa): ucgul2020 calibrates 0.5-8 MPa
yield_strength = plausible(1e3, 1e11, "Pa", "EDEM's Y for soils lies within about 0.1-10 MPa; is it in MPa?")
#: an STL's unit scale: 1e-6 (µm) to 1e3; a mm file is 0.001, inches 0.0254
mesh_scale = plausible(1e-6, 1e3, "", "0.001 reads a millimetre file, 0.0254 one in inches")


def fraction(v: Any) -> str | None:
    return None if v is None or (isinstance(v, (int, float)) and 0 < v <= 1) else "must be in (0, 1]"


def type_ok(kind: Any, v: Any) -> tuple[bool, Any]:
    # .inf and .nan are YAML floats, but no physical input: reject them as numbers
    is_num = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    if kind is float:
        return is_num, float(v) if is_num else v
    if kind is int:
        # 2e4 is how engineers write 20000 (and YAML reads it as a float): a whole float is
        # the integer; 2.5 is not
        if is_num and isinstance(v, float) and v.is_integer() and abs(v) < 2**53:
            return True, int(v)
        return isinstance(v, int) and not isinstance(v, bool), v
    if kind is str:
        return isinstance(v, str), v
    if kind is bool:
        if v == OFF:  # 'no'/'off' read as a switched-off model: here it means false
            return True, False
        return isinstance(v, bool), v
    if kind == "float_or_off":
        # identity, not ==: 0 == False, and a friction of 0 is a friction, not 'off'
        if v is None or v is False or (isinstance(v, str) and v == OFF):
            return True, OFF
        return is_num, float(v) if is_num else v
    if kind == "float_or_auto":
        if v == "auto":
            return True, v
        return is_num, float(v) if is_num else v
    if kind == "list":
        return isinstance(v, list), v
    if kind == "any":
        return True, v
    raise TypeError(kind)


KIND_NAMES = {
    float: "a finite number",
    int: "an integer",
    str: "a string",
    bool: "true or false",
    "float_or_off": "a number or 'off'",
    "float_or_auto": "a number or 'auto'",
    "list": "a list",
    "any": "a value",
}


def validate(data: Any, schema: dict[str, F], file: str | Path | None, prefix: str = "") -> dict:
    """Check ``data`` against ``schema``; return a plain dict with defaults filled.

    Unknown keys, wrong types, missing required keys and failed checks raise
    ConfigError with file, line and dotted key path (and a did-you-mean hint).
    """
    if not isinstance(data, dict):
        raise ConfigError("expected a mapping", file, getattr(data, "line", None), prefix or None)
    lines = getattr(data, "lines", {})
    for key in data:
        if key not in schema:
            msg = "unknown key" + did_you_mean(key, schema)
            msg += f"; allowed here: {', '.join(sorted(schema))}"
            raise ConfigError(msg, file, lines.get(key), prefix + key)
    out: dict[str, Any] = {}
    for key, f in schema.items():
        path = prefix + key
        line = lines.get(key, getattr(data, "line", None))
        # None is "unset" (the default), except that a float_or_off reads it as off, unless
        # unset is its default (the floor's values: unset means the walls')
        unset_default = f.kind == "float_or_off" and f.default is None and not f.required
        if f.required and key in data and data[key] is None:  # a required key left empty
            choice = " (or off)" if f.kind == "float_or_off" else ""
            raise ConfigError(f"has no value: state one{choice}", file, line, path)
        if key not in data or data[key] is None and (f.kind != "float_or_off" or unset_default):
            if isinstance(f.kind, dict):
                sub = data.get(key) or Located()
                out[key] = validate(sub, f.kind, file, path + ".")
                continue
            if f.required:
                what = f" ({f.doc})" if f.doc else ""
                raise ConfigError(
                    f"required key is missing{what}: state it in the file",
                    file,
                    getattr(data, "line", None),
                    path,
                )
            out[key] = copy.deepcopy(f.default)
            continue
        v = data[key]
        if isinstance(f.kind, dict):
            if not isinstance(v, dict):  # named at its own line, as a section of keys
                keys = list(f.kind)
                raise ConfigError(
                    f"expected a section of keys ({', '.join(keys[:4])}{', ...' if len(keys) > 4 else ''}), "
                    f"got {v!r}",
                    file,
                    line,
                    path,
                )
            out[key] = validate(v, f.kind, file, path + ".")
            continue
        problem, v = field_problem(f, v)
        if problem:
            raise ConfigError(problem, file, line, path)
        out[key] = v
    return out


def field_problem(f: F, v: Any) -> tuple[str | None, Any]:
    """What is wrong with value ``v`` for field ``f`` (a leaf: its type, choices and
    check), or None; and ``v`` as the field holds it ('off' for a switched-off model...)."""
    ok, conv = type_ok(f.kind, v)
    if not ok:
        # YAML reads on/yes/true as a boolean: name it as written rather than Python's True
        shown = "a yes/no value (YAML reads on, yes and true as one)" if isinstance(v, bool) else repr(v)
        return f"expected {KIND_NAMES[f.kind]}, got {shown}", v
    if f.choices is not None and conv not in f.choices:
        return f"{conv!r} is not one of {', '.join(map(str, f.choices))}", conv
    problem = f.check(conv) if f.check is not None else None
    return (f"{conv!r} {problem}" if problem else None), conv


# --------------------------------------------------------------------- case schema
