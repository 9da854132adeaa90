"""Material and contact parameters: from the papers' terms to LIGGGHTS's.

LIGGGHTS's ``hooke/hysteresis`` normal model (see its source, NormalModel<HOOKE_HYSTERESIS>)
is a Walton-Braun style hysteretic spring:

* loading stiffness ``k1 = 16/15 sqrt(R*) Y* (15 m* V^2 / (16 sqrt(R*) Y*))^(1/5)``, set by
  Young's modulus ``Y`` (``youngsModulus``), Poisson's ratio and the
  ``characteristicVelocity`` ``V``;
* unloading/reloading stiffness rising from k1 to ``k2max = k1 * coefficientMaxElasticStiffness``
  as the largest overlap reaches ``k2max/(k2max-k1) * coefficientPlasticityDepth * 2 R*``;
* an adhesive branch ``-kc * delta`` with ``kc = k1 * coefficientAdhesionStiffness``;
* plus a viscous damping force set by ``coefficientRestitution``.

How each paper parameter maps (and what does not):

===============================  ===========================================================
paper                            LIGGGHTS
===============================  ===========================================================
Young's modulus, Poisson ratio   ``youngsModulus``, ``poissonsRatio`` per atom type (exact)
restitution e (Rocky, EDEM)      ``coefficientMaxElasticStiffness = 1/e^2`` (the Walton-Braun
                                 K2 = K1/e^2), and ``coefficientRestitution = e`` for the
                                 viscous term. The viscous term dissipates *on top of* the
                                 hysteresis, so LIGGGHTS's effective restitution is lower than e.
static friction                  ``coefficientFriction`` (exact)
dynamic friction (Rocky)         not mappable: LIGGGHTS has one Coulomb coefficient; the
                                 static value is used and the dynamic one is reported unused
tangential stiffness ratio 1     LIGGGHTS's hooke sets kt = kn (exact for ratio 1 only)
rolling resistance (type C)      ``rolling_friction epsd2`` + ``coefficientRollingFriction``
cohesion energy density          ``cohesion sjkr`` + ``cohesionEnergyDensity`` (F = k A)
EDEM yield strength Y_s          K1 = 5 r_eq Y_s is matched by solving the hooke k1 above for
                                 ``characteristicVelocity`` (see :func:`edem_yield_to_hooke`);
                                 k2 = k1/e^2 as for restitution. Not mappable: EDEM keeps K2
                                 constant from the first contact, LIGGGHTS ramps k2 with the
                                 largest overlap (keep plasticity_depth small to approach it);
                                 EDEM's residual-overlap update is LIGGGHTS's own.
EDEM constant directional torque  epsd2 is an elastic-plastic spring-limited torque, not
rolling model                    the constant one (CDT); the coefficient carries over.
===============================  ===========================================================

Atom types: 1 = particles (sand/soil), 2 = tool (or lifting cylinder), 3 = container walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from calib.config import OFF, Case

N_TYPES = 3
SAND, TOOL, WALL = 1, 2, 3


def shear_modulus(E: float, nu: float) -> float:
    """G = E / (2 (1 + nu)), Pa."""
    return E / (2.0 * (1.0 + nu))


def rayleigh_time_s(radius_m: float, density_kg_m3: float, E: float, nu: float) -> float:
    """Rayleigh wave time of a sphere, s: pi r sqrt(rho/G) / (0.1631 nu + 0.8766)."""
    G = shear_modulus(E, nu)
    return math.pi * radius_m * math.sqrt(density_kg_m3 / G) / (0.1631 * nu + 0.8766)


def effective_modulus(E1: float, nu1: float, E2: float, nu2: float) -> float:
    """Y* = 1 / ((1-nu1^2)/E1 + (1-nu2^2)/E2), Pa (as LIGGGHTS computes Yeff)."""
    return 1.0 / ((1 - nu1**2) / E1 + (1 - nu2**2) / E2)


def sphere_mass_kg(radius_m: float, density_kg_m3: float) -> float:
    return density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3


def hooke_k1_N_m(Yeff: float, reff_m: float, meff_kg: float, v_char_m_s: float) -> float:
    """LIGGGHTS hooke loading stiffness k1 (N/m) for effective modulus/radius/mass."""
    s = math.sqrt(reff_m)
    return 16.0 / 15.0 * s * Yeff * (15.0 * meff_kg * v_char_m_s**2 / (16.0 * s * Yeff)) ** 0.2


def v_char_for_k1(k1_N_m: float, Yeff: float, reff_m: float, meff_kg: float) -> float:
    """Invert :func:`hooke_k1_N_m`: the characteristicVelocity (m/s) that gives k1."""
    s = math.sqrt(reff_m)
    ratio = k1_N_m * 15.0 / (16.0 * s * Yeff)
    return math.sqrt(ratio**5 * 16.0 * s * Yeff / (15.0 * meff_kg))


def edem_yield_to_hooke(
    yield_Pa: float, restitution: float, radius_m: float, density_kg_m3: float, E: float, nu: float
) -> dict[str, float]:
    """Map EDEM's hysteretic-spring yield strength (K1 = 5 r_eq Y, K2 = K1/e^2) onto
    hooke/hysteresis for two equal particles of ``radius_m``.

    Returns ``characteristic_velocity_m_s`` (gives the same K1 at this radius and mass),
    ``stiffness_ratio`` (= 1/e^2) and ``k1_N_m``. r_eq = r/2 for two equal spheres.
    """
    r_eq = radius_m / 2.0
    k1 = 5.0 * r_eq * yield_Pa
    meff = sphere_mass_kg(radius_m, density_kg_m3) / 2.0
    Yeff = effective_modulus(E, nu, E, nu)
    return {
        "characteristic_velocity_m_s": v_char_for_k1(k1, Yeff, r_eq, meff),
        "stiffness_ratio": 1.0 / restitution**2,
        "k1_N_m": k1,
    }


@dataclass(frozen=True)
class ContactSetup:
    """What the decks need: model keywords and property/global values (3x3 matrices,
    row-major, atom types sand, tool, wall)."""

    rolling: bool
    cohesion: str | None  # 'sjkr' / 'sjkr2' or None
    youngs: tuple[float, float, float]
    poisson: tuple[float, float, float]
    restitution: tuple[float, ...]
    friction: tuple[float, ...]
    rolling_friction: tuple[float, ...]
    cohesion_J_m3: tuple[float, ...]
    stiffness_ratio: tuple[float, ...]
    adhesion_stiffness: float
    plasticity_depth: float
    characteristic_velocity_m_s: float

    @property
    def model(self) -> str:
        """The model selection for pair_style gran and fix wall/gran."""
        m = "model hooke/hysteresis tangential history"
        if self.cohesion:
            m += f" cohesion {self.cohesion}"
        if self.rolling:
            m += " rolling_friction epsd2"
        return m


def _num(v) -> float:
    return 0.0 if v == OFF or v is None else float(v)


def _matrix(pp: float, pt: float, pw: float, tw: float | None = None) -> tuple[float, ...]:
    """Symmetric 3x3 (sand, tool, wall) from the three sand interactions; tool-wall
    contacts never happen, so they take the tool value."""
    tw = pt if tw is None else tw
    return (pp, pt, pw, pt, tw, tw, pw, tw, tw)


def contact_setup(case: Case) -> ContactSetup:
    """Turn a case's material and interaction sections into LIGGGHTS property values."""
    m, c = case["material"], case["contact"]
    pairs = [case["sand_sand"], case["sand_tool"], case["sand_wall"]]
    rolling = any(p["rolling_friction"] != OFF for p in pairs)
    cohesive = any(p["cohesion_J_m3"] != OFF and _num(p["cohesion_J_m3"]) > 0 for p in pairs)

    def ratio(p: dict) -> float:
        if c["stiffness_ratio"] == "auto":
            return max(1.0 / p["restitution"] ** 2, 1.01)  # LIGGGHTS requires > 1
        return float(c["stiffness_ratio"])

    return ContactSetup(
        rolling=rolling,
        cohesion=c["cohesion_model"] if cohesive else None,
        youngs=(m["youngs_modulus_Pa"], m["tool_youngs_modulus_Pa"], m["wall_youngs_modulus_Pa"]),
        poisson=(m["poisson_ratio"], m["tool_poisson_ratio"], m["wall_poisson_ratio"]),
        restitution=_matrix(*(p["restitution"] for p in pairs)),
        friction=_matrix(*(p["friction"] for p in pairs)),
        rolling_friction=_matrix(*(_num(p["rolling_friction"]) for p in pairs)),
        cohesion_J_m3=_matrix(*(_num(p["cohesion_J_m3"]) for p in pairs)),
        stiffness_ratio=_matrix(*(ratio(p) for p in pairs)),
        adhesion_stiffness=c["adhesion_stiffness"],
        plasticity_depth=c["plasticity_depth"],
        characteristic_velocity_m_s=_v_char(case),
    )


def _v_char(case: Case) -> float:
    """characteristicVelocity: as given, or solved from an EDEM yield strength so that
    the sand-sand k1 equals 5 r_eq Y at the nominal radius (a PSD matches it there only)."""
    c, p, m = case["contact"], case["particles"], case["material"]
    if c["yield_strength_Pa"] == OFF:
        return c["characteristic_velocity_m_s"]
    return edem_yield_to_hooke(
        c["yield_strength_Pa"],
        case["sand_sand"]["restitution"],
        p["radius_m"],
        p["density_kg_m3"],
        m["youngs_modulus_Pa"],
        m["poisson_ratio"],
    )["characteristic_velocity_m_s"]


def auto_timestep_s(case: Case) -> float:
    """A stable time step (s): the smaller of 6 % of the Rayleigh time of the smallest
    particle and 1/12 of the unloading contact time pi sqrt(m*/k2max) of the stiffest
    sand-sand/sand-wall pair (the hysteretic k2 is stiffer than k1)."""
    p, m = case["particles"], case["material"]
    r_min = p["radius_m"] * (1.0 - p["radius_spread"])
    rho = p["density_kg_m3"]
    E, nu = m["youngs_modulus_Pa"], m["poisson_ratio"]
    t_r = rayleigh_time_s(r_min, rho, E, nu)
    cs = contact_setup(case)
    meff = sphere_mass_kg(r_min, rho) / 2.0
    k1 = hooke_k1_N_m(effective_modulus(E, nu, E, nu), r_min / 2.0, meff, cs.characteristic_velocity_m_s)
    # walls: reff = r, meff = m, Y* with the stiff wall: k1 is larger
    Ew, nuw = m["wall_youngs_modulus_Pa"], m["wall_poisson_ratio"]
    k1w = hooke_k1_N_m(effective_modulus(E, nu, Ew, nuw), r_min, 2 * meff, cs.characteristic_velocity_m_s)
    kr = max(cs.stiffness_ratio)
    t_c = min(math.pi * math.sqrt(meff / (k1 * kr)), math.pi * math.sqrt(2 * meff / (k1w * kr)))
    return min(0.06 * t_r, t_c / 12.0)


def timestep_s(case: Case) -> float:
    dt = case["run"]["timestep_s"]
    return auto_timestep_s(case) if dt == "auto" else float(dt)


UNMAPPED = {
    "dynamic_friction": "LIGGGHTS has one Coulomb friction coefficient; the static value is used",
    "tangential_stiffness_ratio": "hooke sets kt = kn; only a ratio of 1 is represented",
    "geometry_density": "meshes are kinematic (moved at set speed); their density plays no role",
}
