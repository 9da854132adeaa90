"""The contact law: the papers' contact models, and the LIGGGHTS settings that reproduce them.

A case names the model it follows in ``contact.law`` (docs/contact.md has the equations):

``rocky``
    Ansys Rocky's hysteretic linear spring (Walton and Braun) with type C rolling
    resistance (kure2021, katinas2025). Loading stiffness from Young's modulus and the
    particle size, ``K = 1 / (1/(E_a d) + 1/(E_b d))`` (d the particle diameter; a wall
    or tool takes its own E over the same d), unloading stiffness ``K/e^2``, no viscous
    term, rolling torque limit ``mu_r r F_n`` (r the particle radius: the contact is r
    from the centre).
``edem``
    EDEM's hysteretic spring with linear cohesion (ucgul2020). ``K1 = 5 R* Y`` (Y the
    yield strength, R* = r_a r_b/(r_a + r_b), a wall counts as R* = r), ``K2 = K1/e^2``,
    rolling torque ``mu_r F_n r``, cohesion ``F = xi A``.
``liggghts``
    LIGGGHTS's own ``hooke/hysteresis`` written as the case says (characteristic
    velocity, stiffness ratio, plasticity depth) with viscous damping from the
    restitution. Its targets are its own equations.

Both paper laws are written as LIGGGHTS's ``edinburgh/stiffness`` model with a linear
overlap exponent and ``fixKc on``: loading on k1 (``LoadingStiffness``, N/m, per type
pair), unloading and reloading on the constant k2 = k1 ``UnloadingStiffness``, no force
below the plastic overlap (``limitForce``), tangential stiffness kt = k1, and
``coefficientRestitution = 1`` so that no viscous term is added: the restitution comes
from k1/k2 alone, as in both papers' models. ``hooke/hysteresis`` cannot do this: it
ramps k2 with the largest overlap, so its restitution depends on the impact speed.

What LIGGGHTS cannot match is returned by :func:`differences` (and printed by
``calib contact``): one k1 per type pair (a size distribution is matched at the nominal
radius), epsd2's rolling stiffness, and EDEM's constant directional torque.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from calib.config import OFF, Case

PAIRS = ("sand_sand", "sand_tool", "sand_wall")
PAIR_LABELS = {
    "sand_sand": "sand-sand",
    "sand_tool": "sand-tool",
    "sand_wall": "sand-wall",
    "sand_floor": "sand-floor",
}
WALL_TYPE, FLOOR_TYPE = 3, 4  # atom types of the side walls and of a floor of its own


def floor_set(case: Case) -> bool:
    """Whether the case gives the floor values of its own (sand_floor), hence type 4."""
    return any(v is not None for v in case["sand_floor"].values())


def pairs(case: Case) -> tuple[str, ...]:
    """The interactions the decks set: sand with sand, tool and walls, and the floor
    when it has values of its own."""
    return (*PAIRS, "sand_floor") if floor_set(case) else PAIRS


def interaction(case: Case, pair: str) -> dict[str, Any]:
    """One interaction's values; the floor's unset values are the side walls'."""
    if pair != "sand_floor":
        return case[pair]
    wall, floor = case["sand_wall"], case["sand_floor"]
    return {k: (floor.get(k) if floor.get(k) is not None else v) for k, v in wall.items()}


# ----------------------------------------------------------------- small physics


def sphere_mass_kg(radius_m: float, density_kg_m3: float) -> float:
    return density_kg_m3 * 4.0 / 3.0 * math.pi * radius_m**3


def effective_modulus(E1: float, nu1: float, E2: float, nu2: float) -> float:
    """Y* = 1 / ((1-nu1^2)/E1 + (1-nu2^2)/E2), Pa (as LIGGGHTS computes Yeff)."""
    return 1.0 / ((1 - nu1**2) / E1 + (1 - nu2**2) / E2)


def hooke_k1_N_m(Yeff: float, reff_m: float, meff_kg: float, v_char_m_s: float) -> float:
    """LIGGGHTS hooke loading stiffness (N/m): 16/15 sqrt(R*) Y* (15 m* V^2/(16 sqrt(R*) Y*))^(1/5)."""
    s = math.sqrt(reff_m)
    return 16.0 / 15.0 * s * Yeff * (15.0 * meff_kg * v_char_m_s**2 / (16.0 * s * Yeff)) ** 0.2


def series(*k: float) -> float:
    """Springs in series: 1 / sum(1/k)."""
    return 1.0 / sum(1.0 / x for x in k)


@dataclass(frozen=True)
class PairGeometry:
    """One interaction at the nominal particle size: effective radius R* (m), effective
    mass m* (kg; a wall is immovable, so m* = m) and the particle radius r (m)."""

    reff_m: float
    meff_kg: float
    radius_m: float

    @classmethod
    def of(cls, pair: str, radius_m: float, density_kg_m3: float) -> PairGeometry:
        m = sphere_mass_kg(radius_m, density_kg_m3)
        if pair == "sand_sand":
            return cls(radius_m / 2.0, m / 2.0, radius_m)
        return cls(radius_m, m, radius_m)


# --------------------------------------------------------------------- targets


@dataclass(frozen=True)
class PairTarget:
    """What the target model's equations give for one interaction (SI units)."""

    pair: str
    k_load_N_m: float
    k_unload_N_m: float
    restitution_input: float  # the case's e for this interaction
    rolling_radius_m: float  # torque limit = mu_r * rolling_radius * F_n
    mu_r: float
    cohesion_J_m3: float
    reff_m: float
    viscous: bool  # the restitution comes from a dashpot (law liggghts)

    def rolling_limit_Nm(self, Fn_N: float) -> float:
        return self.mu_r * self.rolling_radius_m * Fn_N

    @property
    def cohesion_stiffness_N_m(self) -> float:
        """Linear cohesion F = xi A with the contact circle A = 2 pi R* delta (small overlap)
        pulls like a spring of this stiffness (N/m)."""
        return 2.0 * math.pi * self.reff_m * self.cohesion_J_m3

    @property
    def restitution(self) -> float:
        """Restitution of a head-on impact under the target law. For the hysteretic loop
        with cohesion c: e^2 = (k1^2/k2 - c) / (k1 - c); without cohesion e = sqrt(k1/k2)."""
        if self.viscous:
            return self.restitution_input
        k1, k2, c = self.k_load_N_m, self.k_unload_N_m, self.cohesion_stiffness_N_m
        return math.sqrt(max(k1 * k1 / k2 - c, 0.0) / (k1 - c))


def _modulus(case: Case, pair: str) -> tuple[float, float]:
    m = case["material"]
    if pair == "sand_tool":
        return m["tool_youngs_modulus_Pa"], m["tool_poisson_ratio"]
    if pair in ("sand_wall", "sand_floor"):
        return m["wall_youngs_modulus_Pa"], m["wall_poisson_ratio"]
    return m["youngs_modulus_Pa"], m["poisson_ratio"]


def _num(v) -> float:
    return 0.0 if v == OFF or v is None else float(v)


def target(case: Case, pair: str, radius_m: float | None = None) -> PairTarget:
    """The target law's values for ``pair`` at ``radius_m`` (default: the nominal radius)."""
    law = case["contact"]["law"]
    p = case["particles"]
    r = radius_m or p["radius_m"]
    g = PairGeometry.of(pair, r, p["density_kg_m3"])
    inter = interaction(case, pair)
    e = inter["restitution"]
    mu_r = _num(inter["rolling_friction"])
    coh = _num(inter["cohesion_J_m3"])
    E = case["material"]["youngs_modulus_Pa"]
    if law == "rocky":
        k1 = series(E * 2 * r, _modulus(case, pair)[0] * 2 * r)
        return PairTarget(pair, k1, k1 / e**2, e, r, mu_r, coh, g.reff_m, False)
    if law == "edem":
        k1 = 5.0 * g.reff_m * case["contact"]["yield_strength_Pa"]
        return PairTarget(pair, k1, k1 / e**2, e, r, mu_r, coh, g.reff_m, False)
    # liggghts: its own hooke k1 and the case's stiffness ratio
    nu = case["material"]["poisson_ratio"]
    Eb, nub = _modulus(case, pair)
    k1 = hooke_k1_N_m(
        effective_modulus(E, nu, Eb, nub), g.reff_m, g.meff_kg, case["contact"]["characteristic_velocity_m_s"]
    )
    k2 = k1 * liggghts_stiffness_ratio(case, pair)
    return PairTarget(pair, k1, k2, e, g.reff_m, mu_r, coh, g.reff_m, True)


def liggghts_stiffness_ratio(case: Case, pair: str) -> float:
    """coefficientMaxElasticStiffness for the ``liggghts`` law: as given, or 1 (auto):
    the viscous term alone then sets the restitution (no hysteresis on top of it)."""
    k = case["contact"]["stiffness_ratio"]
    return 1.0 if k == "auto" else float(k)


# ------------------------------------------------------------ LIGGGHTS settings


@dataclass(frozen=True)
class ContactSetup:
    """What the decks need: the model line and property/global values (ntypes x ntypes
    matrices, row-major, atom types sand, tool, wall and, when set, floor)."""

    law: str
    rolling: bool
    cohesion: str | None  # 'sjkr' / 'sjkr2' or None
    youngs: tuple[float, ...]  # per atom type
    poisson: tuple[float, ...]
    restitution: tuple[float, ...]
    friction: tuple[float, ...]
    rolling_friction: tuple[float, ...]
    cohesion_J_m3: tuple[float, ...]
    # edinburgh/stiffness (rocky, edem)
    loading_stiffness_N_m: tuple[float, ...] = ()
    unloading_ratio: tuple[float, ...] = ()
    # hooke/hysteresis (liggghts)
    stiffness_ratio: tuple[float, ...] = ()
    adhesion_stiffness: float = 0.0
    plasticity_depth: float = 0.05
    characteristic_velocity_m_s: float = 0.5
    ntypes: int = 3  # atom types: sand, tool, walls (and a floor of its own: 4)

    @property
    def model(self) -> str:
        """The model selection for pair_style gran and fix wall/gran."""
        normal = "hooke/hysteresis" if self.law == "liggghts" else "edinburgh/stiffness"
        m = f"model {normal} tangential history"
        if self.cohesion:
            m += f" cohesion {self.cohesion}"
        if self.rolling:
            m += " rolling_friction epsd2"
        return m

    @property
    def settings(self) -> str:
        """Model settings: after the model on pair_style, at the end of a fix wall/gran line."""
        # fixKc: a constant adhesion stiffness (here 0), the plain Walton-Braun loop
        return "" if self.law == "liggghts" else "fixKc on"


def _matrix(pp: float, pt: float, pw: float, pf: float | None = None) -> tuple[float, ...]:
    """Symmetric, row-major: 3x3 (sand, tool, wall) from the three sand interactions, or
    4x4 with the floor's (``pf``). Contacts between bodies that never touch (tool-wall,
    wall-floor...) take the tool value."""
    if pf is None:
        return (pp, pt, pw, pt, pt, pt, pw, pt, pt)
    return (pp, pt, pw, pf, pt, pt, pt, pt, pw, pt, pt, pt, pf, pt, pt, pt)


def rolling_coefficient(case: Case, pair: str) -> float:
    """coefficientRollingFriction: epsd2 limits the torque at mu R* |F_n|; the papers'
    type C and CDT models at mu_r r |F_n|, so the paper laws scale mu_r by r/R*."""
    t = target(case, pair)
    if case["contact"]["law"] == "liggghts":
        return t.mu_r
    return t.mu_r * t.rolling_radius_m / PairGeometry.of(pair, t.rolling_radius_m, 1.0).reff_m


def contact_setup(case: Case) -> ContactSetup:
    """Turn a case's material and interaction sections into LIGGGHTS property values."""
    m, c = case["material"], case["contact"]
    law = c["law"]
    ps = pairs(case)
    inter = {p: interaction(case, p) for p in ps}
    # a coefficient of 0 is no torque: the same decks as off (as cohesion's 0 is)
    rolling = any(_num(inter[p]["rolling_friction"]) > 0 for p in ps)
    cohesive = any(_num(inter[p]["cohesion_J_m3"]) > 0 for p in ps)
    n = len(ps)  # atom types: the floor, when set, is type 4 with the walls' material
    common = dict(
        law=law,
        rolling=rolling,
        cohesion=c["cohesion_model"] if cohesive else None,
        youngs=(
            m["youngs_modulus_Pa"],
            m["tool_youngs_modulus_Pa"],
            *[m["wall_youngs_modulus_Pa"]] * (n - 2),
        ),
        poisson=(m["poisson_ratio"], m["tool_poisson_ratio"], *[m["wall_poisson_ratio"]] * (n - 2)),
        friction=_matrix(*(inter[p]["friction"] for p in ps)),
        rolling_friction=_matrix(*(rolling_coefficient(case, p) for p in ps)),
        cohesion_J_m3=_matrix(*(_num(inter[p]["cohesion_J_m3"]) for p in ps)),
        ntypes=n,
    )
    if law == "liggghts":
        return ContactSetup(
            **common,
            restitution=_matrix(*(inter[p]["restitution"] for p in ps)),
            stiffness_ratio=_matrix(*(liggghts_stiffness_ratio(case, p) for p in ps)),
            adhesion_stiffness=c["adhesion_stiffness"],
            plasticity_depth=c["plasticity_depth"],
            characteristic_velocity_m_s=c["characteristic_velocity_m_s"],
        )
    targets = [target(case, p) for p in ps]
    return ContactSetup(
        **common,
        restitution=(1.0,) * n * n,  # no viscous term: the restitution is k1/k2's alone
        loading_stiffness_N_m=_matrix(*(t.k_load_N_m for t in targets)),
        unloading_ratio=_matrix(*(t.k_unload_N_m / t.k_load_N_m for t in targets)),
    )


# ------------------------------------------------------------------- time step


@dataclass(frozen=True)
class TimestepSettings:
    """The automatic time step: a fraction of sqrt(m*/k_unload) of the stiffest, lightest
    interaction, and at most a fraction of the Rayleigh time (LIGGGHTS warns above 0.2).

    0.35 is about Rocky's own choice (kure2021's run: 2.9e-5 s for 10 mm spheres, 0.34) and
    5 % of a contact at e = 0.3; two-body probes at 0.3 and 0.4 kept the restitution within
    0.005 of the target from 0.05 to 2 m/s."""

    fraction_of_sqrt_m_over_k: float = 0.35
    max_rayleigh_fraction: float = 0.15
    # an explicit run.timestep_s beyond either bound is refused before any run: two-body
    # impacts lose 22 % of the restitution at 1.4 sqrt(m/k) and double it at 2, where
    # velocity Verlet diverges (docs/contact.md); past 0.3 of the Rayleigh time LIGGGHTS
    # loses particles (the runner's diagnosis)
    refuse_fraction_of_sqrt_m_over_k: float = 1.0
    refuse_rayleigh_fraction: float = 0.3
    # the farthest the tool (or lifting cylinder) may move in one step, in smallest sphere
    # radii: the shipped cases move 0.0006-0.008 of one; at 0.05 it overlaps a sphere by a
    # twentieth of its radius before the contact answers (a typo: 1000 m/s for 1)
    max_wall_step_fraction_of_radius: float = 0.05


TIMESTEP = TimestepSettings()


def rayleigh_time_s(radius_m: float, density_kg_m3: float, E: float, nu: float) -> float:
    """Rayleigh wave time of a sphere, s: pi r sqrt(rho/G) / (0.1631 nu + 0.8766)."""
    G = E / (2.0 * (1.0 + nu))
    return math.pi * radius_m * math.sqrt(density_kg_m3 / G) / (0.1631 * nu + 0.8766)


def smallest_radius_m(case: Case) -> float:
    p = case["particles"]
    return p["radius_m"] * (1.0 - p["radius_spread"])


def oscillation_time_s(case: Case) -> float:
    """min over interactions of sqrt(m*/k_unload) (s), with the smallest particle's mass
    and the nominal stiffness (the paper laws' k1 is one value per type pair)."""
    p = case["particles"]
    r_min = smallest_radius_m(case)
    out = math.inf
    for pair in pairs(case):
        t = target(case, pair, r_min if case["contact"]["law"] == "liggghts" else None)
        meff = PairGeometry.of(pair, r_min, p["density_kg_m3"]).meff_kg
        out = min(out, math.sqrt(meff / t.k_unload_N_m))
    return out


def smallest_rayleigh_time_s(case: Case) -> float:
    """The Rayleigh time (s) of the case's smallest particle."""
    p, m = case["particles"], case["material"]
    return rayleigh_time_s(
        smallest_radius_m(case), p["density_kg_m3"], m["youngs_modulus_Pa"], m["poisson_ratio"]
    )


def auto_timestep_s(case: Case, settings: TimestepSettings = TIMESTEP) -> float:
    return min(
        settings.fraction_of_sqrt_m_over_k * oscillation_time_s(case),
        settings.max_rayleigh_fraction * smallest_rayleigh_time_s(case),
    )


def timestep_caution(case: Case, settings: TimestepSettings = TIMESTEP) -> str | None:
    """A warning for an explicit ``run.timestep_s`` above the automatic fraction of
    sqrt(m*/k_unload) yet within the refused bound, or None: two-body impacts there lose
    the restitution by several per cent (``bench/timestep_sweep.py``)."""
    step = _explicit_step(case)
    if step is None or timestep_problem(case, settings, step):
        return None
    dt, t_osc, _ = step
    if dt / t_osc <= settings.fraction_of_sqrt_m_over_k * (1 + 1e-9):
        return None
    return (
        f"run.timestep_s is {dt:.3g} s, {dt / t_osc:.2f} x sqrt(m*/k_unload) of the stiffest "
        f"interaction: above the automatic {settings.fraction_of_sqrt_m_over_k:g} x, two-body impacts "
        f"lose the restitution by several per cent (docs/contact.md, 'The time step'); auto gives "
        f"{auto_timestep_s(case, settings):.3g} s here"
    )


def timestep_problem(
    case: Case, settings: TimestepSettings = TIMESTEP, step: tuple[float, float, float] | None = None
) -> str | None:
    """Why the case's explicit ``run.timestep_s`` is too large to integrate its contacts,
    or None (``auto`` never is): a sentence naming the bound it breaks and the largest
    step that passes. ``step``: :func:`_explicit_step` of the case, where known."""
    step = step or _explicit_step(case)
    if step is None:
        return None
    dt, t_osc, t_r = step
    limit = min(settings.refuse_fraction_of_sqrt_m_over_k * t_osc, settings.refuse_rayleigh_fraction * t_r)
    if dt <= limit:
        return None
    return (
        f"run.timestep_s is {dt:.3g} s: {dt / t_osc:.2f} x sqrt(m*/k_unload) of the stiffest "
        f"interaction ({t_osc:.3g} s) and {100 * dt / t_r:.0f} % of the smallest particle's Rayleigh "
        f"time ({t_r:.3g} s). Beyond {settings.refuse_fraction_of_sqrt_m_over_k:g} x sqrt(m*/k_unload) or "
        f"{100 * settings.refuse_rayleigh_fraction:.0f} % of the Rayleigh time the contacts are not "
        f"integrated (the restitution is lost, particles are thrown out). Set run.timestep_s to "
        f"auto ({auto_timestep_s(case, settings):.3g} s here) or to at most {limit:.3g} s"
    )


def wall_step_problem(case: Case, settings: TimestepSettings = TIMESTEP) -> tuple[str, str] | None:
    """Why the case's tool (or lifting cylinder) moves too far in one time step to meet
    the spheres by contact (more than ``max_wall_step_fraction_of_radius`` of the smallest
    radius), or None: (a sentence naming the speed that passes, the speed's key)."""
    dt = timestep_s(case)
    p = case["particles"]
    r_min = p["radius_m"] * (1 - p["radius_spread"])
    key = "cylinder.lift_speed_m_s" if case.test == "angle_of_repose" else "tool.speed_m_s"
    section, name = key.split(".")
    v = case[section][name]
    frac = settings.max_wall_step_fraction_of_radius
    if v * dt <= frac * r_min:
        return None
    return (
        f"{key} {v:g} m/s moves the {section} {1e3 * v * dt:.3g} mm a time step ({dt:.3g} s), "
        f"{v * dt / r_min:.2g} x the smallest sphere's radius: the spheres would be struck through, "
        f"not met by contact; at most {frac:g} of a radius a step, so at most {frac * r_min / dt:.3g} m/s "
        "at this step (is it in mm/s?)",
        key,
    )


def _explicit_step(case: Case) -> tuple[float, float, float] | None:
    """(the explicit step, sqrt(m*/k_unload) of the stiffest interaction, the smallest
    particle's Rayleigh time), all in s; None for ``auto``."""
    dt = case["run"]["timestep_s"]
    if dt == "auto":
        return None
    return float(dt), oscillation_time_s(case), smallest_rayleigh_time_s(case)


def timestep_s(case: Case) -> float:
    dt = case["run"]["timestep_s"]
    return auto_timestep_s(case) if dt == "auto" else float(dt)


def contact_time_s(t: PairTarget, meff_kg: float) -> float:
    """Duration (s) of a Walton-Braun contact: half a period on k1, half on k2."""
    return math.pi / 2.0 * (math.sqrt(meff_kg / t.k_load_N_m) + math.sqrt(meff_kg / t.k_unload_N_m))


# ------------------------------------------------------------------ differences


def differences(case: Case) -> list[str]:
    """What the LIGGGHTS settings do not reproduce of the target law, with its size."""
    law = case["contact"]["law"]
    p = case["particles"]
    out: list[str] = []
    if law == "liggghts":
        if any(liggghts_stiffness_ratio(case, q) > 1 for q in pairs(case)):
            out.append(
                "hooke/hysteresis with a stiffness ratio > 1 dissipates through the viscous term and the "
                "hysteresis at once, and ramps k2 with the largest overlap: its restitution depends on the "
                "impact speed and is below the case's e (calib contact shows by how much)"
            )
        return out
    s = p["radius_spread"]
    if s > 0:
        lo = target(case, "sand_sand", p["radius_m"] * (1 - s)).k_load_N_m
        hi = target(case, "sand_sand", p["radius_m"] * (1 + s)).k_load_N_m
        nom = target(case, "sand_sand").k_load_N_m
        out.append(
            f"one k1 per type pair: sand-sand pairs of the smallest and largest radius get {nom:.4g} N/m "
            f"where the target law gives {lo:.4g} and {hi:.4g} N/m ({(nom / lo - 1) * 100:+.0f} % and "
            f"{(nom / hi - 1) * 100:+.0f} %)"
        )
    if any(_num(interaction(case, q)["rolling_friction"]) > 0 for q in pairs(case)):
        if law == "edem":
            out.append(
                "EDEM's constant directional torque is written as epsd2 with the same limit mu_r r F_n: "
                "below the limit epsd2 is an elastic spring (k_r = k1 R*^2), CDT applies the full torque "
                "whenever the contact rolls"
            )
        else:
            out.append(
                "type C rolling: the torque limit mu_r r F_n is matched; epsd2's rolling stiffness is "
                "k1 R*^2 (a quarter of k_t r^2 for two equal spheres)"
            )
    if law == "edem":
        out.append(
            "EDEM's tangential stiffness multiplier is not in the paper: LIGGGHTS uses k_t = k1; "
            "cohesion: sjkr's contact area is the sphere-intersection circle"
        )
    return out
