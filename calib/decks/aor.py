"""The lifting-cylinder angle-of-repose deck."""

from __future__ import annotations

from calib import geometry
from calib.config import Case, largest_radius_m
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
