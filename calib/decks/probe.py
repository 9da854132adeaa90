"""Two-body contact probes: one pair of surfaces at a time, checked against the law."""

from __future__ import annotations

from typing import Any

from calib import geometry
from calib.config import Case
from calib.contact_law import FLOOR_TYPE, WALL_TYPE, contact_setup, floor_set, target
from calib.decks.base import (
    Deck,
    _common,
    _fmt,
    _steps,
    _stl_bytes,
    _walls,
    render_template,
)
from calib.errors import ConfigError

PROBE_PAIRS = ("sand_sand", "sand_wall", "sand_tool", "sand_floor")


def probe_pairs(case: Case) -> tuple[str, ...]:
    """The pairs a contact check probes: the floor only when it has values of its own."""
    return PROBE_PAIRS if floor_set(case) else PROBE_PAIRS[:3]


PROBE_CHECK_EVERY = 100  # steps between LIGGGHTS's time-step checks in a probe


def probe_deck(
    case: Case,
    pair: str,
    *,
    speed_m_s: float | None = None,
    load_N: float | None = None,
    duration_s: float,
    spin_rad_s: float = 0.0,
    spin_s: float = 0.0,
) -> Deck:
    """Two bodies of ``case``'s nominal particle, alone: a head-on impact at ``speed_m_s``
    (m/s) run for ``duration_s`` (s), or (``load_N`` given) the pair at rest at the overlap
    of that load, probed for its cohesive force and, spun at ``spin_rad_s`` for ``spin_s``,
    its rolling torque. ``pair`` is sand_sand, sand_wall (a primitive plane, type 3) or
    sand_tool (a mesh plate, type 2). Output: post/probe.txt (impact) or markers (rest)."""
    if pair not in probe_pairs(case):
        raise ValueError(f"pair must be one of {probe_pairs(case)}, got {pair!r}")
    c = _common(case, f"contact probe {pair}, {case['name'] or 'case'}", "", PROBE_CHECK_EVERY)
    dt = c["dt_s"]
    static = load_N is not None
    # at rest: the overlap the load holds; in an impact: a hair's gap before contact
    overlap = load_N / target(case, pair).k_load_N_m if static else None
    if overlap is not None and overlap >= case["particles"]["radius_m"]:
        # past a radius the bodies' centres cross (or the sphere sinks through the
        # plane): no contact law speaks of such an overlap
        raise ConfigError(
            f"contact probe {pair}: a load of {load_N:g} N would press the bodies {overlap:.3g} m "
            f"together, more than the particle radius {case['particles']['radius_m']:g} m "
            f"(material.youngs_modulus_Pa {case['material']['youngs_modulus_Pa']:g}): "
            "give a smaller load (calib contact --load-N) or a stiffer material"
        )
    travel = 0.0 if static else speed_m_s * duration_s
    files: dict[str, bytes] = {}
    bodies, box = _probe_bodies(case, c, pair, overlap, speed_m_s or 0.0, travel, files)
    if static:
        stages = _probe_static_stages(case, pair, load_N, spin_rad_s, _steps(spin_s, dt))
        steps = 2 + _steps(spin_s, dt)
    else:
        steps = _steps(duration_s, dt)
        stages = render_template(
            "probe/collide.in",
            {"speed_m_s": speed_m_s, "print_every": 1, "file": "post/probe.txt", "n_steps": steps},
        )
    values = {
        **c,
        "header": render_template("common/header.in", {**c, "processors": "1 1 1", "box": box}),
        "bodies": bodies,
        "stages": stages,
        # thermo prints f_ts, so it must fall on the check's steps
        "thermo_every": PROBE_CHECK_EVERY * max(1, steps // (10 * PROBE_CHECK_EVERY)),
    }
    n = 2 if pair == "sand_sand" else 1
    return Deck(
        f"probe_{pair}",
        render_template("contact_probe.in", values),
        files=files,
        expected_atoms=n,
        meta={"dt_s": dt, "steps": steps, "particles": n},
    )


def _probe_bodies(
    case: Case,
    c: dict[str, Any],
    pair: str,
    overlap: float | None,
    speed_m_s: float,
    travel_m: float,
    files: dict[str, bytes],
) -> tuple[str, list[float]]:
    """The probe's bodies and its box (m): two spheres along x, or one sphere over a
    plane or a mesh plate along z (whose STL goes into ``files``). ``overlap`` (m) places
    them at rest, else a gap of 1e-4 r before an impact at ``speed_m_s``."""
    p = case["particles"]
    r, rho = p["radius_m"], p["density_kg_m3"]
    static = overlap is not None
    gap = 1e-4 * r
    half = max(0.05, 4 * r + travel_m)
    if pair == "sand_sand":
        bodies = render_template(
            "probe/pair.in",
            {
                "radius_m": r,
                "diameter_m": 2 * r,
                # signed values, written whole: a '-' in the template before a negative
                # number reads '--x', which LIGGGHTS takes as 0
                "centre_x_m": (x := r - overlap / 2 if static else r + gap),
                "left_x_m": -x,
                "density_kg_m3": rho,
                "half_speed_m_s": (v := 0.0 if static else speed_m_s / 2),
                "back_speed_m_s": -v,
            },
        )
        return bodies, [-half, half, -4 * r, 4 * r, -4 * r, 4 * r]
    if pair in ("sand_wall", "sand_floor"):
        surface = _walls(c, [("wz0", "zplane", 0.0, FLOOR_TYPE if pair == "sand_floor" else WALL_TYPE)])
    else:
        files["meshes/plate.stl"] = _stl_bytes(
            geometry.box([-4 * r, -4 * r, -r], [4 * r, 4 * r, 0.0]), "plate.stl"
        )
        surface = render_template("probe/plate.in", c)
    bodies = render_template(
        "probe/wall.in",
        {
            "kind": "tool" if pair == "sand_tool" else "wall",
            "surface": surface.strip(),
            "radius_m": r,
            "diameter_m": 2 * r,
            "centre_z_m": r - overlap if static else r + gap,
            "density_kg_m3": rho,
            "down_speed_m_s": -(0.0 if static else speed_m_s),
        },
    )
    return bodies, [-4 * r, 4 * r, -4 * r, 4 * r, -2 * r, half]


def _probe_static_stages(case: Case, pair: str, load_N: float, spin_rad_s: float, n_spin: int) -> str:
    """Hold the pair at ``load_N`` (N), read the cohesive force with cohesion on and off,
    then spin the body at ``spin_rad_s`` (rad/s) for ``n_spin`` steps for the rolling torque."""
    cs = contact_setup(case)
    cohesive, n = cs.cohesion is not None, cs.ntypes
    sand_sand = pair == "sand_sand"
    return render_template(
        "probe/static.in",
        {
            "load_N": load_N,
            "cohesion_off": (
                f"fix m10 all property/global cohesionEnergyDensity peratomtypepair {n} {_fmt([0.0] * n**2)}"
                if cohesive
                else "# no cohesion"
            ),
            "hold_x_N": load_N if sand_sand else 0.0,
            "hold_z_N": 0.0 if sand_sand else -load_N,
            "hold_other": f"fix hold2 other addforce {_fmt(-load_N)} 0.0 0.0" if sand_sand else "",
            "fn_held": "-f_hold[1]" if sand_sand else "f_hold[3]",
            "spin_rad_s": spin_rad_s,
            "n_spin": n_spin,
        },
    )
