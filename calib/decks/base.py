"""The pieces every deck shares: the ``@{name}`` template, :class:`Deck`, number
formatting, seeds, the contact-model block, walls, fill and output.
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
from calib.contact_law import FLOOR_TYPE, WALL_TYPE, contact_setup, smallest_rayleigh_time_s, timestep_s
from calib.errors import ConfigError, TemplateError
from calib.resources import template_dir


class DeckTemplate(string.Template):
    delimiter = "@"


#: particle-timesteps a second on one core with these contact models, for estimates only
#: (lab notes: 2.7-3.4e6 with the other core idle; passes beside another job ran 1.8-2.0e6)
PARTICLE_STEPS_PER_S = 3.0e6
#: ``run.timeout_s: auto`` allows this many times a deck's estimate: measured passes have
#: taken up to 2.3 times it with both cores busy, and a run killed near its end wastes it all
TIMEOUT_FACTOR = 4.0
#: and never less than this (s): start-up and small decks
TIMEOUT_FLOOR_S = 3600.0


def estimated_s(deck: Deck) -> float:
    """A deck's wall time on one core (s) at PARTICLE_STEPS_PER_S: steps x particles."""
    return deck.meta.get("steps", 0) * deck.meta.get("particles", 0) / PARTICLE_STEPS_PER_S


def deck_timeout_s(deck: Deck, setting: float | str) -> float:
    """The timeout (s) to run ``deck`` under: ``run.timeout_s`` as set, or for 'auto'
    TIMEOUT_FACTOR times its estimate, at least TIMEOUT_FLOOR_S."""
    if setting == "auto":
        return max(TIMEOUT_FLOOR_S, TIMEOUT_FACTOR * estimated_s(deck))
    return float(setting)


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


#: the most ParaView frames a deck may write (run.vtk_every_s): a series past it is more
#: than ParaView scrolls through, and its files fill the disk (a frame holds every particle)
MAX_VTK_FRAMES = 10_000


def vtk_frames(deck: Deck, case: Case) -> int:
    """How many ParaView frames ``deck`` writes at the case's ``run.vtk_every_s`` (0 off)."""
    every = case["run"]["vtk_every_s"]
    if every <= 0:
        return 0
    return deck.meta.get("steps", 0) // _steps(every, deck.meta["dt_s"])


#: the most time steps one stage of a deck may take: about 30 years of this machine's
#: LIGGGHTS for one particle (PARTICLE_STEPS_PER_S); past it a duration is a typo, and
#: past 2**63 the count is not even an integer LIGGGHTS can hold
MAX_STEPS = 10**15


def _steps(duration_s: float, dt: float) -> int:
    """Time steps of ``dt`` (s) in ``duration_s`` (s), at least 1."""
    n = duration_s / dt
    if not n <= MAX_STEPS:  # inf and nan too
        raise ConfigError(
            f"a duration of {duration_s:g} s at a time step of {dt:g} s is {n:.3g} steps: no run is "
            "that long; check the case's durations (the keys ending in _s) and its time step"
        )
    return max(1, round(n))


def annotate_time_step(deck: Deck, case: Case) -> Deck:
    """``deck`` with ``meta['dt_fraction_rayleigh']``: its time step over the Rayleigh time
    of the case's smallest particle (for the run's report; not part of the digest)."""
    deck.meta["dt_fraction_rayleigh"] = deck.meta["dt_s"] / smallest_rayleigh_time_s(case)
    return deck
