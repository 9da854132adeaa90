"""The sand-bin decks: the bed fill and the tool pass, with the tool's mesh."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from calib import geometry
from calib.config import Case, largest_radius_m
from calib.contact_law import floor_set
from calib.decks.base import (
    Deck,
    _common,
    _fill,
    _processors,
    _steps,
    _stl_bytes,
    _walls,
    render_template,
)
from calib.errors import GeometryError

BED_RESTART = "bed.restart"  # the settled bed: bin_fill.in writes it, the pass deck reads it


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


def steady_window(case: Case) -> tuple[float, float]:
    """The steady window (m of travel) from ``measure``: window_m, the last
    active_length_m, or by default 40-95 % of the travel."""
    m, travel = case["measure"], case["tool"]["travel_m"]
    if m["window_m"]:
        return float(m["window_m"][0]), float(m["window_m"][1])
    if m["active_length_m"]:
        return max(0.0, travel - m["active_length_m"]), travel
    return 0.4 * travel, 0.95 * travel


def tool_footprint_m(case: Case) -> tuple[tuple[float, float], tuple[float, float]]:
    """Where the tool's bottom meets the undisturbed bed while steady, in the bin's
    coordinates (m): ((x0, x1), (y0, y1)). x: the stretch its front crosses in the steady
    window (the tool's origin starts at x = -start_gap_m, its front at the mesh's largest
    x), kept two particle diameters from the end walls. y: the span of the mesh's points
    within one particle diameter of its lowest point (a plough's share, not the wing above
    it), at least one diameter wide. The tool's depth is taken from the bed's surface
    there. A ConfigError (measure.window_m) if the stretch is shorter than a diameter."""
    t, b = case["tool"], case["bin"]
    d = 2 * case["particles"]["radius_m"]
    mesh = tool_mesh(case)
    lo, hi = mesh.bounds()
    w0, w1 = steady_window(case)
    front = float(hi[0]) - t["start_gap_m"]
    x0, x1 = max(2 * d, w0 + front), min(b["length_m"] - 2 * d, w1 + front)
    if x1 - x0 < d:
        raise case.error(
            f"the tool's front crosses x {w0 + front:.3f}-{w1 + front:.3f} m while steady, which leaves "
            f"{max(x1 - x0, 0.0):.3f} m of bed clear of the end walls to take its depth from: move "
            "measure.window_m inside the bin",
            "measure.window_m",
        )
    pts = mesh.points[np.unique(mesh.triangles)]
    foot = pts[pts[:, 2] <= float(lo[2]) + d, 1]
    y0, y1 = float(foot.min()), float(foot.max())
    if y1 - y0 < d:  # a pointed tip: one cell across it
        mid = 0.5 * (y0 + y1)
        y0, y1 = mid - d / 2, mid + d / 2
    return (x0, x1), (y0, y1)


def tool_mesh(case: Case) -> geometry.Mesh:
    """The tool in the tool convention: front at x = 0, lowest point z = 0, centred y.
    A tool that cannot be built is a ConfigError naming the case file and the key."""
    try:
        return _tool_mesh(case)
    except GeometryError as exc:
        kind = case["tool"]["kind"]
        if kind == "mouldboard":  # width_m is the tool's own key; the shape's sit under mouldboard
            key = "tool.width_m" if exc.key == "width_m" else "tool.mouldboard"
        else:
            key = {"ripper": "tool.element", "stl": "tool.file"}.get(kind, "tool.kind")
        raise case.error(str(exc), key) from None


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
        return geometry.mouldboard(width_m=t["width_m"], **t["mouldboard"])
    path = Path(t["file"]).expanduser()  # ~/meshes/tine.stl as a shell (and a doe's case:) reads it
    if not path.is_absolute():
        path = case.base_dir / path
    # a user's mesh, rotated as asked, then brought into the tool convention
    return geometry.placed_as_tool(geometry.load_stl(path, scale=t["scale"]).rotated(*t["rotate_deg"]))


def _box_key(placed: geometry.Mesh, box: list[float], at_end: bool) -> tuple[str, str]:
    """The case key that makes room for a placed tool mesh leaving the bin's box (m:
    [xlo, xhi, ylo, yhi, zlo, zhi]), and what to do with it: the height first (a tall STL
    leaves at the top wherever it is), then the end its travel takes it past."""
    lo, hi = placed.bounds()
    if hi[2] > box[5]:
        return "bin.box_height_m", f"raise bin.box_height_m above {hi[2]:.3g} m, or lower the tool"
    if lo[2] < box[4]:  # under the floor: deeper than the bed (settled shallower than asked?)
        return (
            "tool.depth_m",
            f"the tool's bottom is {lo[2]:.3g} m, under the bin's floor: lower tool.depth_m",
        )
    if at_end:
        return "tool.travel_m", "shorten tool.travel_m or lengthen the bin"
    return "bin.clearance_m", f"raise bin.clearance_m (room behind x = 0) above {-lo[0]:.3g} m"


def _check_tool_fits(case: Case, mesh: geometry.Mesh, x0: float, z_tool: float) -> None:
    """The tool mesh, placed at ``x0`` (m) with its bottom at ``z_tool`` (m), must fit the
    bin's width (a particle diameter either side) and its box at both ends of the travel;
    else a ConfigError naming the key to change."""
    t, b = case["tool"], case["bin"]
    lo, hi = mesh.bounds()
    d_max = 2 * largest_radius_m(case["particles"])
    stl = t["kind"] == "stl"
    size = max(h - lo_ for lo_, h in zip(lo, hi, strict=True))
    if size < d_max:
        raise case.error(
            f"the tool mesh '{mesh.name}' is {size:.3g} m across at most, smaller than one particle "
            f"({d_max:.3g} m): "
            + (
                "is tool.scale right? (an STL in metres takes 1, one in millimetres 0.001)"
                if stl
                else "enlarge it"
            ),
            "tool.scale" if stl else "tool.kind",
        )
    height = hi[2] - lo[2]
    if height <= t["depth_m"]:
        raise case.error(
            f"the tool mesh '{mesh.name}' is {height:.3g} m tall and goes {t['depth_m']:.3g} m deep: its "
            "top would be under the bed surface and the tool buried; lower tool.depth_m"
            + (" or check tool.scale" if stl else ", or make the tool taller"),
            "tool.depth_m",
        )
    half = max(abs(lo[1]), abs(hi[1]))
    if half > b["width_m"] / 2 - d_max:
        far = stl and 2 * half > 20 * b["width_m"]  # not a bin too narrow: a unit slip
        mm = f" ({geometry.scale_hint(2 * half, t['scale'], 20 * b['width_m'])})" if far else ""
        raise case.error(
            f"the tool mesh '{mesh.name}' is {2 * half:.3g} m wide: with a particle diameter either side "
            f"it needs a bin wider than {2 * half + 2 * d_max:.3g} m{mm}",
            "tool.scale" if mm else "bin.width_m",
        )
    box = bin_box(case)
    for dx, where in ((0.0, "at its start"), (t["travel_m"], "at the end of its travel")):
        placed = mesh.translated(x0 + dx, 0.0, z_tool)
        try:
            geometry.check_fits(placed, box[0::2], box[1::2], f"the tool {where}")
        except GeometryError as exc:
            key, fix = _box_key(placed, box, dx > 0)
            raise case.error(
                f"{str(exc).removesuffix('; enlarge the box or move the tool')}: {fix}", key
            ) from None


def pass_deck(case: Case, bed_restart: Path, bed_surface_m: float, bed_id: str = "") -> Deck:
    """Move the tool through the bed from ``bed_restart``. ``bed_surface_m`` (m) is the
    surface its depth is taken from (``tool.depth_from``: the bed's where the tool meets it,
    or the whole bed's mean); the tool bottom goes to bed_surface_m - depth."""
    t, b, p = case["tool"], case["bin"], case["particles"]
    c = _common(case, f"tool pass, {case['name'] or 'case'}", "f_tool[1] f_tool[3] f_tool[7]", 1000)
    dt = c["dt_s"]
    mesh = tool_mesh(case)
    z_tool = bed_surface_m - t["depth_m"]
    x0 = -t["start_gap_m"]
    lo, hi = mesh.bounds()
    _check_tool_fits(case, mesh, x0, z_tool)
    tool_footprint_m(case)  # its depth has bed to be taken from (said before LIGGGHTS)
    print_every = max(1, round(t["sample_every_s"] / dt))
    values = {
        **c,
        "header": render_template(
            "common/restart_header.in",
            {**c, "processors": _processors(case, "1 * 1"), "restart": BED_RESTART},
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
        needs={BED_RESTART: bed_restart},
        expected_atoms=None,
        meta={
            "dt_s": dt,
            "steps": steps,
            "particles": p["count"],
            "tool_z_m": z_tool,
            "tool_x0_m": x0,
            "pass_start_s": values["n_resettle"] * dt,
            "print_every": print_every,
            "bed_surface_m": bed_surface_m,
            "bed_id": bed_id,
            "tool_bounds_m": [lo.tolist(), hi.tolist()],
        },
    )
