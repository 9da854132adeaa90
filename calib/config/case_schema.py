"""The case schema: the lab tests, the scalar measures each writes, and every section's
fields with their defaults, checks and units (docs/cases.md)."""

from __future__ import annotations

import math
from typing import Any

from calib.config.schema import (
    MAX_PARTICLES,
    MAX_REPLICATE,
    OFF,
    F,
    adhesion_stiffness,
    between,
    characteristic_velocity,
    coefficient,
    cohesion_energy,
    duration,
    duration_or_zero,
    mesh_scale,
    modulus,
    nonneg,
    particle_radius,
    plain_name,
    positive,
    restitution,
    solid_density,
    stiffness_ratio,
    travel_window,
    yield_strength,
)

TESTS = ("angle_of_repose", "sandbin", "plough")
# the sections a test never reads: a value stated there changes no deck, only the run key
UNUSED_SECTIONS: dict[str, tuple[str, ...]] = {
    "angle_of_repose": ("bin", "tool", "measure"),
    "sandbin": ("cylinder",),
    "plough": ("cylinder",),
}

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
#: what a measured value can physically be, for the measures that have a limit (lower,
#: upper, why): a target or recording outside it is a typo, another unit or a sign
#: convention turned round, never a measurement
MEASURE_LIMITS: dict[str, tuple[float, float, str]] = {
    **{
        # no granular pile stands under 2 deg: 0.52 is 30 deg in radians
        m: (2.0, 90.0, "an angle of a pile's flank lies between 2 and 90 deg (is it in radians?)")
        for m in ("angle_deg", "angle_all_azimuth_deg", "cone_angle_deg")
    },
    "draught_N": (
        0.0,
        math.inf,
        "a draught resists the travel: it is positive in calib (+x against the tool)",
    ),
    "furrow_area_mm2": (0.0, math.inf, "an area is positive"),
    "energy_J": (0.0, math.inf, "the work of pulling the tool is positive"),
    "total_force_N": (0.0, math.inf, "a magnitude is positive"),
    # a lab pile is centimetres to a metre: 52 is 52 mm in metres
    "pile_height_m": (0.0, 10.0, "a pile's height lies between 0 and 10 m (is it in mm?)"),
    "base_radius_m": (0.0, 10.0, "a pile's radius lies between 0 and 10 m (is it in mm?)"),
    "fill_height_m": (0.0, 10.0, "a fill's height lies between 0 and 10 m (is it in mm?)"),
    "fill_bulk_density_kg_m3": (
        100.0,
        20000.0,
        "a bulk density lies between 100 and 20,000 kg/m3 (is it in g/cm3?)",
    ),
}


def measure_problem(measure: str, value: float) -> str | None:
    """Why ``value`` cannot be a measured ``measure`` (its units), or None."""
    lo, hi, why = MEASURE_LIMITS.get(measure, (-math.inf, math.inf, ""))
    if math.isnan(value) or lo < value < hi:  # a missing value is the readers' to refuse
        return None
    return f"{measure} {value:g} cannot be measured: {why}"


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
            check=coefficient,
            doc="Coulomb (static) friction coefficient",
            key_default=friction,
        ),
        "restitution": F(float, 0.3, check=restitution, doc="coefficient of restitution"),
        "rolling_friction": F(
            "float_or_off",
            None,
            required=True,
            check=coefficient,
            doc="epsd2 coefficient, or off",
            key_default=rolling,
        ),
        "cohesion_J_m3": F("float_or_off", OFF, check=cohesion_energy, doc="SJKR cohesion energy density"),
    }


def _floor_interaction() -> dict[str, F]:
    """The floor (a bin's floor, the AoR plate) where it differs from the side walls.
    Every value left unset takes sand_wall's; setting any gives the floor an atom type of
    its own (type 4), which the settled bed carries too."""
    return {
        "friction": F(
            float, None, check=coefficient, doc="Coulomb friction on the floor (unset: sand_wall's)"
        ),
        "restitution": F(float, None, check=restitution, doc="unset: sand_wall's"),
        "rolling_friction": F(
            "float_or_off", None, check=coefficient, doc="epsd2 coefficient, or off (unset: sand_wall's)"
        ),
        "cohesion_J_m3": F("float_or_off", None, check=cohesion_energy, doc="unset: sand_wall's"),
    }


CASE_SCHEMA: dict[str, F] = {
    "test": F(str, required=True, choices=TESTS),
    "name": F(str, "", check=plain_name, doc="letters, digits, _ - . (it names the decks)"),
    "description": F(str, ""),
    "particles": F(
        {
            "radius_m": F(float, required=True, check=particle_radius),
            "radius_spread": F(
                float,
                0.0,
                check=between(0.0, 0.9),
                doc="PSD: radii r(1-s), r, r(1+s) in equal volume; 0 = monodisperse",
            ),
            "density_kg_m3": F(float, 2650.0, check=solid_density),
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
            "youngs_modulus_Pa": F(float, None, required=True, check=modulus, key_default=1.7e6),
            "poisson_ratio": F(float, 0.3, check=between(0.0, 0.5)),
            "tool_youngs_modulus_Pa": F(float, 2.2e9, check=modulus),
            "tool_poisson_ratio": F(float, 0.3, check=between(0.0, 0.5)),
            "wall_youngs_modulus_Pa": F(float, 2.2e9, check=modulus),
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
                check=stiffness_ratio,
                doc="law liggghts: coefficientMaxElasticStiffness k2/k1; auto = 1 (viscous restitution only)",
            ),
            "plasticity_depth": F(float, 0.05, check=positive),
            "adhesion_stiffness": F(float, 0.0, check=adhesion_stiffness),
            "characteristic_velocity_m_s": F(float, 0.5, check=characteristic_velocity),
            "yield_strength_Pa": F(
                "float_or_off",
                OFF,
                check=yield_strength,
                doc="law edem: EDEM's hysteretic-spring yield strength, k1 = 5 R* Y",
            ),
            "cohesion_model": F(str, "sjkr", choices=("sjkr", "sjkr2")),
        }
    ),
    "run": F(
        {
            "timestep_s": F("float_or_auto", "auto", check=duration),
            "np": F(int, 1, check=positive, doc="MPI ranks"),
            "timeout_s": F(
                "float_or_auto",
                "auto",
                check=positive,
                doc="kill a LIGGGHTS run after this many s; auto = 4x the deck's estimate, at least 3600",
            ),
            "thermo_every": F(int, 2000, check=between(1, 2**31 - 1, hi_open=False)),
            "vtk_every_s": F(
                float,
                0.0,
                check=duration_or_zero,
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
            "settle_s": F(float, 0.3, check=duration),
            "rest_s": F(float, 0.4, check=duration),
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
            "fill_s": F(float, 1.0, check=duration),
            "resettle_s": F(
                float,
                0.05,
                check=duration_or_zero,
                doc="settling after the restart with this run's parameters",
            ),
            "clearance_m": F(
                float, 0.4, check=positive, doc="room behind x = 0 where the tool waits before it enters"
            ),
            "box_height_m": F(float, 0.6, check=positive, doc="top of the simulation box"),
            "fill_friction": F(
                "float_or_off",
                OFF,
                check=coefficient,
                doc="sand-sand and sand-wall friction while the bed is poured (lower packs denser); "
                "off = the case's own",
            ),
            "bed_density_kg_m3": F(
                "float_or_off",
                OFF,
                check=solid_density,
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
            "rake_deg": F(
                float, 45.0, check=between(0.0, 90.0), doc="the blade's angle to the horizontal, 0-90 deg"
            ),
            "mouldboard": F(
                {
                    "share_angle_deg": F(
                        float, 25.0, check=between(5.0, 60.0), doc="slope of the share to the horizontal"
                    ),
                    "top_lift_deg": F(
                        float,
                        75.0,
                        check=between(30.0, 110.0),
                        doc="slope of the mouldboard at its top (steeper lifts the slice higher)",
                    ),
                    "edge_angle_deg": F(
                        float,
                        40.0,
                        check=between(15.0, 75.0),
                        doc="cutting edge to the travel direction, in plan",
                    ),
                    "top_edge_angle_deg": F(
                        float,
                        50.0,
                        check=between(15.0, 80.0),
                        doc="generatrix to the travel direction at the top (the twist from edge_angle_deg turns the slice)",
                    ),
                },
                doc="shape of the generated mouldboard body (tool.kind mouldboard; see calib.geometry.tools.mouldboard)",
            ),
            "file": F(str, ""),
            "scale": F(float, 1.0, check=mesh_scale, doc="STL unit scale, 0.001 for mm files"),
            "rotate_deg": F(
                "list",
                [0.0, 0.0, 0.0],
                doc="STL rotation [about x, about y, about z] in degrees, applied in that order before placing",
            ),
            "depth_m": F(float, 0.1, check=positive),
            # runs stored before this key placed the tool from the whole bed's mean surface:
            # key_default keeps their keys, so a case that says 'bed' finds them again
            "depth_from": F(
                str,
                "path",
                choices=("path", "bed"),
                key_default="bed",
                doc="the surface depth_m is taken from: 'path', the bed's mean surface where the "
                "tool's bottom meets it while steady (the stretch its front crosses, the span of "
                "its bottom: what a depth gauge on the soil reads); 'bed', the mean over the "
                "whole bed, which a surface lower at the walls and the ends pulls down, so the "
                "tool cuts deeper than depth_m",
            ),
            "speed_m_s": F(float, 0.1, check=positive),
            "travel_m": F(float, 0.3, check=positive),
            "start_gap_m": F(float, 0.002, check=nonneg, doc="gap between the tool front and x=0"),
            "sample_every_s": F(float, 0.01, check=duration, doc="force output interval"),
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
