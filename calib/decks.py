"""LIGGGHTS input decks from ``string.Template`` files.

Templates live in ``templates/`` (shipped inside the package as ``calib/templates``).
They use ``@{name}`` placeholders: a :class:`string.Template` with ``@`` as delimiter,
because ``$`` and ``${...}`` belong to LIGGGHTS's own variables. Shared pieces
(header, contact model, walls, fill, monitor, finish) are rendered once and spliced
into the three test templates: ``aor.in``, ``bin_fill.in`` and ``tool_pass.in``.

A :class:`Deck` is everything one LIGGGHTS run needs: the deck text, the mesh files
and what it expects (atom count, markers). Rendering is deterministic: the same case
gives byte-identical decks and meshes, so a run's identity is the hash of its inputs.
"""

from __future__ import annotations

import hashlib
import math
import re
import string
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from calib import __version__, geometry
from calib.config import Case, largest_radius_m
from calib.contact_law import FLOOR_TYPE, WALL_TYPE, contact_setup, floor_set, target, timestep_s
from calib.errors import ConfigError, GeometryError, TemplateError
from calib.resources import template_dir


class DeckTemplate(string.Template):
    delimiter = "@"


@cache
def _template_text(name: str) -> str:
    path = template_dir() / name
    if not path.is_file():
        known = sorted(str(p.relative_to(template_dir())) for p in template_dir().rglob("*.in"))
        raise TemplateError(f"no template '{name}' in {template_dir()}; known: {', '.join(known)}")
    return path.read_text()


def render_template(name: str, values: dict[str, Any]) -> str:
    """Render one template; a placeholder without a value is an error naming it."""
    text = _template_text(name)
    try:
        return DeckTemplate(text).substitute({k: _fmt(v) for k, v in values.items()})
    except KeyError as exc:
        raise TemplateError(f"template '{name}' needs a value for '@{{{exc.args[0]}}}'") from None
    except ValueError as exc:
        raise TemplateError(f"template '{name}': {exc}") from None


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.10g}"
    if isinstance(v, (list, tuple)):
        return " ".join(_fmt(x) for x in v)
    return str(v)


# ------------------------------------------------------------------------ seeds


def _is_prime(n: int) -> bool:
    if n < 2 or n % 2 == 0:
        return n == 2
    return all(n % d for d in range(3, int(math.isqrt(n)) + 1, 2))


def prime_seeds(replicate: int, count: int = 4) -> list[int]:
    """LIGGGHTS wants primes > 10000 (and below 2^31) as seeds: replicate n gets
    ``count`` distinct primes from its own window [100003 + 40009 (n-1), +40009)."""
    if not 1 <= replicate <= 50000 or count > 6:
        raise ValueError(f"replicate must be 1..50000 (got {replicate}) and count <= 6")
    start = 100003 + 40009 * (replicate - 1)
    out = []
    for k in range(count):
        n = start + 6007 * k
        while not _is_prime(n):
            n += 1
        out.append(n)
    return out


# ------------------------------------------------------------------------- decks


def _commands(text: str) -> list[str]:
    """The lines LIGGGHTS executes: comments and blank lines dropped."""
    out = []
    for line in text.splitlines():
        cmd = line.split("#", 1)[0].rstrip()
        if cmd.strip():
            out.append(cmd)
    return out


@dataclass
class Deck:
    """One LIGGGHTS run's inputs. ``files`` maps relative paths to contents;
    ``needs`` lists files that must come from an earlier run (bed.restart)."""

    name: str
    text: str
    files: dict[str, bytes] = field(default_factory=dict)
    needs: dict[str, Path] = field(default_factory=dict)
    expected_atoms: int | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def digest(self) -> str:
        """sha256 of the deck's commands and its files (not of ``needs`` paths, which are
        identified by the digest of the run that made them, in ``meta['bed_id']``).
        Comments are left out: a case's name or calib's version decides no result."""
        h = hashlib.sha256("\n".join(_commands(self.text)).encode())
        for k in sorted(self.files):
            h.update(k.encode())
            h.update(self.files[k])
        h.update(str(self.meta.get("bed_id", "")).encode())
        return h.hexdigest()

    def write(self, run_dir: Path) -> Path:
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "post").mkdir(exist_ok=True)
        for rel, data in self.files.items():
            p = run_dir / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        deck = run_dir / f"in.{self.name}"
        deck.write_text(self.text)
        return deck


def _stl_bytes(mesh: geometry.Mesh, tmp_name: str) -> bytes:
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = geometry.write_stl(mesh, Path(d) / tmp_name)
        return p.read_bytes()


def _contact_values(case: Case, check_every: int) -> tuple[dict[str, Any], str]:
    cs = contact_setup(case)
    rolling = (
        f"fix m9 all property/global coefficientRollingFriction peratomtypepair {cs.ntypes} {_fmt(cs.rolling_friction)}"
        if cs.rolling
        else "# rolling resistance: off"
    )
    cohesion = (
        f"fix m10 all property/global cohesionEnergyDensity peratomtypepair {cs.ntypes} {_fmt(cs.cohesion_J_m3)}"
        if cs.cohesion
        else "# cohesion: off"
    )
    values: dict[str, Any] = {
        "law": cs.law,
        "model": cs.model,
        "model_settings": cs.settings,
        "youngs": cs.youngs,
        "poisson": cs.poisson,
        "restitution": cs.restitution,
        "friction": cs.friction,
        "rolling_fix": rolling,
        "cohesion_fix": cohesion,
        "dt_s": timestep_s(case),
        "check_every": check_every,
        "ntypes": cs.ntypes,
    }
    if cs.law == "liggghts":
        values.update(
            template="common/contact_hysteresis.in",
            vchar=cs.characteristic_velocity_m_s,
            stiffness_ratio=cs.stiffness_ratio,
            adhesion=[cs.adhesion_stiffness] * cs.ntypes**2,
            plasticity=[cs.plasticity_depth] * cs.ntypes**2,
        )
    else:
        values.update(
            template="common/contact_edinburgh.in",
            loading_stiffness=cs.loading_stiffness_N_m,
            unloading_ratio=cs.unloading_ratio,
            zeros=[0.0] * cs.ntypes**2,
        )
    return values, cs.model


def _walls(c: dict[str, Any], planes: list[tuple]) -> str:
    """Primitive walls ``(id, plane, position[, atom type])`` (type 3, the walls', unless
    given); ``c`` holds the model line and its settings."""
    return "".join(
        render_template(
            "common/wall.in",
            {
                "id": pl[0],
                "model": c["model"],
                "model_settings": c["model_settings"],
                "plane": pl[1],
                "position": pl[2],
                "type": pl[3] if len(pl) > 3 else WALL_TYPE,
            },
        )
        for pl in planes
    )


def _fill(case: Case, region: str, count: int, vz: float, density: float) -> str:
    p = case["particles"]
    seeds = prime_seeds(p["seed"], 6)
    r, s = p["radius_m"], p["radius_spread"]
    radii = [r] if s == 0 else [r * (1 - s), r, r * (1 + s)]
    templates, dist = [], []
    for k, rk in enumerate(radii, start=1):
        templates.append(
            render_template(
                "common/particle.in",
                {"id": f"pts{k}", "seed": seeds[2 + k], "density": density, "radius": rk},
            ).rstrip()
        )
        dist += [f"pts{k}", 1.0 / len(radii)]  # equal mass (volume) fractions
    return render_template(
        "common/fill.in",
        {
            "count": count,
            "region": region,
            "templates": "\n".join(templates),
            "seed_dist": seeds[0],
            "n_templates": len(radii),
            "distribution": dist,
            "seed_insert": seeds[1],
            "vz": vz,
        },
    )


_COMMENT_SAFE = re.compile(r"[^A-Za-z0-9_.,:\- ]")


def comment_text(text: str) -> str:
    """Text for a deck comment: anything but letters, digits and _ . , : - and spaces
    becomes '?', so no value can end the comment ('\n'), continue it ('&') or
    substitute into it ('$')."""
    return _COMMENT_SAFE.sub("?", text)


def _processors(case: Case, layout: str) -> str:
    return "* * *" if case["run"]["np"] == 1 else layout


def _common(case: Case, title: str, extra_thermo: str, check_every: int) -> dict[str, Any]:
    contact, model = _contact_values(case, check_every)
    r_max = largest_radius_m(case["particles"])
    return {
        "calib_version": __version__,
        "title": comment_text(title),
        "model": model,
        "model_settings": contact["model_settings"],
        "contact": render_template(contact["template"], contact),
        "monitor": render_template(
            "common/monitor.in",
            {
                "thermo_extra": extra_thermo,
                "thermo_every": case["run"]["thermo_every"],
                "vtk_dump": _vtk_dump(case, contact["dt_s"]),
            },
        ),
        "finish": render_template("common/finish.in", {"final_dump": "post/final.dump"}),
        "skin_m": r_max,
        "dt_s": contact["dt_s"],
        "ntypes": contact["ntypes"],
        "floor_type": FLOOR_TYPE if contact["ntypes"] > WALL_TYPE else WALL_TYPE,
        # LIGGGHTS refuses E > 1 GPa in SI units unless told (steel, PET-G tools)
        "hard_particles": "hard_particles  yes" if max(contact["youngs"]) > 1e9 else "",
    }


def _vtk_dump(case: Case, dt: float) -> str:
    """ParaView frames of the particles (calib.paraview indexes them after the run)."""
    every = case["run"]["vtk_every_s"]
    if every <= 0:
        return "# ParaView output: off (run.vtk_every_s)"
    return f"dump            dvtk all custom/vtk {_steps(every, dt)} post/particles_*.vtu id type x y z radius vx vy vz"


def _steps(duration_s: float, dt: float) -> int:
    return max(1, round(duration_s / dt))


WEIGH_FILL = (
    "\n# the settled fill, as a lab weighs it: mass and centre height give its bulk density"
    "\nvariable        fill_zcm_m equal xcm(all,z)"
    "\nvariable        fill_mass_kg equal mass(all)"
    '\nprint           "CALIB_FILL_ZCM_M ${fill_zcm_m}"'
    '\nprint           "CALIB_FILL_MASS_KG ${fill_mass_kg}"'
)


def aor_deck(case: Case) -> Deck:
    """Lifting-cylinder angle of repose: fill, settle, lift, rest, final dump."""
    cyl, p = case["cylinder"], case["particles"]
    c = _common(case, f"angle of repose, {case['name'] or 'case'}", "f_cyl[3]", 1000)
    dt = c["dt_s"]
    r_in = cyl["inner_diameter_m"] / 2
    r_max = largest_radius_m(p)
    top = cyl["height_m"] + cyl["lift_height_m"] + 0.01
    R = cyl["plate_radius_m"]
    mesh = geometry.lifting_cylinder(cyl["inner_diameter_m"], cyl["height_m"])
    values = {
        **c,
        "header": render_template(
            "common/header.in",
            {**c, "processors": _processors(case, "* * 1"), "box": [-R, R, -R, R, -0.005, top]},
        ),
        "walls": _walls(c, [("plate", "zplane", 0.0, c["floor_type"])]),
        "cylinder_stl": "meshes/cylinder.stl",
        "fill_radius_m": r_in - r_max - 0.001,
        "fill_z0_m": r_max + 0.001,
        "fill_z1_m": min(cyl["fill_height_m"], cyl["height_m"] - r_max),
        "fill": _fill(case, "fillreg", p["count"], -0.2, p["density_kg_m3"]),
        "n_settle": _steps(cyl["settle_s"], dt),
        "lift_speed_m_s": cyl["lift_speed_m_s"],
        "n_lift": _steps(cyl["lift_height_m"] / cyl["lift_speed_m_s"], dt),
        "n_rest": _steps(cyl["rest_s"], dt),
        # on the marker's own line when off: the deck (and its run key) is then unchanged
        "weigh_fill": WEIGH_FILL if cyl["weigh_fill"] else "",
    }
    steps = values["n_settle"] + values["n_lift"] + values["n_rest"]
    return Deck(
        "aor",
        render_template("aor.in", values),
        files={"meshes/cylinder.stl": _stl_bytes(mesh, "cylinder.stl")},
        expected_atoms=p["count"],
        meta={
            "dt_s": dt,
            "steps": steps,
            "particles": p["count"],
            "lift_start_s": values["n_settle"] * dt,
            "lift_end_s": (values["n_settle"] + values["n_lift"]) * dt,
        },
    )


# ---------------------------------------------------------------------- bin tests


def bin_box(case: Case) -> list[float]:
    """Simulation box of a bin test (m): [xlo, xhi, ylo, yhi, zlo, zhi]. The space
    behind x = 0 holds the tool before it enters."""
    b = case["bin"]
    return [
        -b["clearance_m"],
        b["length_m"] + 0.01,
        -b["width_m"] / 2 - 0.01,
        b["width_m"] / 2 + 0.01,
        -0.01,
        b["box_height_m"],
    ]


def _bin_walls(case: Case, c: dict[str, Any]) -> str:
    b = case["bin"]
    return _walls(
        c,
        [
            ("wx0", "xplane", 0.0),
            ("wx1", "xplane", b["length_m"]),
            ("wy0", "yplane", -b["width_m"] / 2),
            ("wy1", "yplane", b["width_m"] / 2),
            ("wz0", "zplane", 0.0, c["floor_type"]),
        ],
    )


def fill_deck(case: Case) -> Deck:
    """Pour and settle the bin; write bed.restart and post/final.dump.

    ``bin.fill_friction`` pours with that sand-sand, sand-wall (and floor) friction (a low-friction
    pour packs denser); every pass deck sets the case's own friction again."""
    b, p = case["bin"], case["particles"]
    if b["fill_friction"] != "off":
        f = b["fill_friction"]
        pour = {"sand_sand.friction": f, "sand_wall.friction": f}
        if floor_set(case):
            pour["sand_floor.friction"] = f
        case = case.with_values(pour)
    c = _common(case, f"bin fill, {case['name'] or 'case'}", "", 1000)
    dt = c["dt_s"]
    rho = p["density_kg_m3"] if b["bed_density_kg_m3"] == "off" else b["bed_density_kg_m3"]
    r_max = largest_radius_m(p)
    values = {
        **c,
        "header": render_template(
            "common/header.in", {**c, "processors": _processors(case, "1 * 1"), "box": bin_box(case)}
        ),
        "walls": _bin_walls(case, c),
        "ins_block": [
            r_max,
            b["length_m"] - r_max,
            -b["width_m"] / 2 + r_max,
            b["width_m"] / 2 - r_max,
            r_max,
            b["fill_height_m"],
        ],
        "fill": _fill(case, "insreg", p["count"], -0.5, rho),
        "n_fill": _steps(b["fill_s"], dt),
    }
    return Deck(
        "fill",
        render_template("bin_fill.in", values),
        expected_atoms=p["count"],
        meta={"dt_s": dt, "steps": values["n_fill"], "particles": p["count"]},
    )


def tool_mesh(case: Case) -> geometry.Mesh:
    """The tool in the tool convention: front at x = 0, lowest point z = 0, centred y.
    A tool that cannot be built is a ConfigError naming the case file and the key."""
    try:
        return _tool_mesh(case)
    except GeometryError as exc:
        key = {"ripper": "tool.element", "stl": "tool.file"}.get(case["tool"]["kind"], "tool.kind")
        raise ConfigError(str(exc), case.source, None, key) from None


def _tool_mesh(case: Case) -> geometry.Mesh:
    t = case["tool"]
    kind = t["kind"]
    if kind == "box":
        return geometry.box_tool(t["width_m"], t["thickness_m"], t["height_m"])
    if kind == "blade":
        return geometry.inclined_blade(t["width_m"], t["height_m"], t["rake_deg"])
    if kind == "tine":
        return geometry.tine(t["wing"])
    if kind == "ripper":
        return geometry.ripper_element(t["element"])
    if kind == "mouldboard":
        return geometry.mouldboard(width_m=t["width_m"])
    path = Path(t["file"])
    if not path.is_absolute():
        path = case.base_dir / path
    # a user's mesh, rotated as asked, then brought into the tool convention
    return geometry.placed_as_tool(geometry.load_stl(path, scale=t["scale"]).rotated(*t["rotate_deg"]))


def _check_tool_fits(case: Case, mesh: geometry.Mesh, x0: float, z_tool: float) -> None:
    """The tool mesh, placed at ``x0`` (m) with its bottom at ``z_tool`` (m), must fit the
    bin's width (a particle diameter either side) and its box at both ends of the travel;
    else a ConfigError naming the key to change."""
    t, b = case["tool"], case["bin"]
    lo, hi = mesh.bounds()
    d_max = 2 * largest_radius_m(case["particles"])
    half = max(abs(lo[1]), abs(hi[1]))
    if half > b["width_m"] / 2 - d_max:
        raise ConfigError(
            f"the tool mesh '{mesh.name}' is {2 * half:.3g} m wide: with a particle diameter either side "
            f"it needs a bin wider than {2 * half + 2 * d_max:.3g} m",
            case.source,
            None,
            "bin.width_m",
        )
    box = bin_box(case)
    for dx, key, label in (
        (
            0.0,
            "bin.clearance_m",
            "the tool at its start: raise bin.clearance_m (room behind x = 0) or bin.box_height_m",
        ),
        (
            t["travel_m"],
            "tool.travel_m",
            "the tool at the end of its travel: shorten tool.travel_m or lengthen the bin",
        ),
    ):
        try:
            geometry.check_fits(mesh.translated(x0 + dx, 0.0, z_tool), box[0::2], box[1::2], label)
        except GeometryError as exc:
            raise ConfigError(str(exc), case.source, None, key) from None


def pass_deck(case: Case, bed_restart: Path, bed_surface_m: float, bed_id: str = "") -> Deck:
    """Move the tool through the bed from ``bed_restart``. ``bed_surface_m`` (m) is the
    settled surface height; the tool bottom goes to bed_surface_m - depth."""
    t, b, p = case["tool"], case["bin"], case["particles"]
    c = _common(case, f"tool pass, {case['name'] or 'case'}", "f_tool[1] f_tool[3] f_tool[7]", 1000)
    dt = c["dt_s"]
    mesh = tool_mesh(case)
    z_tool = bed_surface_m - t["depth_m"]
    x0 = -t["start_gap_m"]
    lo, hi = mesh.bounds()
    _check_tool_fits(case, mesh, x0, z_tool)
    print_every = max(1, round(t["sample_every_s"] / dt))
    values = {
        **c,
        "header": render_template(
            "common/restart_header.in",
            {**c, "processors": _processors(case, "1 * 1"), "restart": "bed.restart"},
        ),
        "density_kg_m3": p["density_kg_m3"],
        "walls": _bin_walls(case, c),
        "tool_stl": "meshes/tool.stl",
        "tool_x0_m": x0,
        "tool_z_m": z_tool,
        "depth_m": t["depth_m"],
        "speed_m_s": t["speed_m_s"],
        "travel_m": t["travel_m"],
        "n_resettle": _steps(b["resettle_s"], dt) if b["resettle_s"] > 0 else 0,
        "n_pass": _steps(t["travel_m"] / t["speed_m_s"], dt),
        "print_every": print_every,
        "force_file": "post/force.txt",
    }
    steps = values["n_resettle"] + values["n_pass"]
    return Deck(
        "pass",
        render_template("tool_pass.in", values),
        files={"meshes/tool.stl": _stl_bytes(mesh, "tool.stl")},
        needs={"bed.restart": bed_restart},
        expected_atoms=None,
        meta={
            "dt_s": dt,
            "steps": steps,
            "particles": p["count"],
            "tool_z_m": z_tool,
            "tool_x0_m": x0,
            "pass_start_s": values["n_resettle"] * dt,
            "bed_surface_m": bed_surface_m,
            "bed_id": bed_id,
            "tool_bounds_m": [lo.tolist(), hi.tolist()],
        },
    )


# ------------------------------------------------------------------ contact probes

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
                "centre_x_m": r - overlap / 2 if static else r + gap,
                "density_kg_m3": rho,
                "half_speed_m_s": 0.0 if static else speed_m_s / 2,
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
            "speed_m_s": 0.0 if static else speed_m_s,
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
