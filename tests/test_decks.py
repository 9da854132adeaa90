from __future__ import annotations

import math
from pathlib import Path

import pytest

from calib import contact_law
from calib.config import load_case
from calib.decks import aor_deck, fill_deck, pass_deck, prime_seeds, render_template
from calib.errors import ConfigError, TemplateError
from calib.resources import cases_dir

CASES = cases_dir()


def smoke(name: str):
    return load_case(CASES / "smoke" / f"{name}.yaml")


def test_rendering_is_deterministic(tmp_path):
    a, b = aor_deck(smoke("aor")), aor_deck(smoke("aor"))
    assert a.text == b.text and a.files == b.files and a.digest() == b.digest()
    changed = aor_deck(smoke("aor").with_values({"mu_r": 0.3}))
    assert changed.digest() != a.digest()


def test_decks_have_no_unrendered_placeholders():
    c = smoke("sandbin")
    for d in (aor_deck(smoke("aor")), fill_deck(c), pass_deck(c, Path("bed.restart"), 0.15)):
        assert "@{" not in d.text
        assert "CALIB_END" in d.text


def test_missing_variable_names_it():
    with pytest.raises(TemplateError, match=r"@\{position\}"):
        render_template("common/wall.in", {"id": "w", "model": "m", "plane": "zplane", "type": 3})


def test_unknown_template():
    with pytest.raises(TemplateError, match="no template"):
        render_template("nosuch.in", {})


def test_contact_models_switch():
    c = smoke("aor")
    assert "rolling_friction epsd2" in aor_deck(c).text
    off = c.with_values({"mu_r": "off", "mu_r_tool": "off", "sand_wall.rolling_friction": "off"})
    t = aor_deck(off).text
    assert "rolling_friction epsd2" not in t and "coefficientRollingFriction" not in t
    plough = load_case(CASES / "smoke" / "plough.yaml")
    assert "cohesion sjkr" in fill_deck(plough).text
    assert "cohesionEnergyDensity peratomtypepair 3 10540" in fill_deck(plough).text


def test_interactions_are_separate():
    c = smoke("sandbin").with_values({"mu_s": 0.7, "mu_tool": 0.25, "mu_wall": 0.55})
    line = next(ln for ln in fill_deck(c).text.splitlines() if "coefficientFriction" in ln)
    vals = [float(v) for v in line.split()[-9:]]
    assert vals[0] == 0.7 and vals[1] == 0.25 and vals[2] == 0.55 and vals[3] == 0.25 and vals[6] == 0.55


def test_a_floor_of_its_own_is_a_fourth_atom_type():
    from calib.decks import probe_deck, probe_pairs
    from calib.doe import load_doe

    base = smoke("sandbin")
    c = base.with_values({"mu_floor": 0.9})
    fill = fill_deck(c).text
    assert "create_box      4 domain" in fill
    floor = next(ln for ln in fill.splitlines() if "wz0" in ln)
    side = next(ln for ln in fill.splitlines() if "wy0" in ln)
    assert "primitive type 4 zplane" in floor and "primitive type 3 yplane" in side
    line = next(ln for ln in fill.splitlines() if "coefficientFriction" in ln)
    m = [float(v) for v in line.split()[-16:]]
    assert line.split()[6] == "4" and m[2] == base["sand_wall"]["friction"] and m[3] == 0.9 and m[12] == 0.9
    ym = next(ln for ln in fill.splitlines() if "youngsModulus" in ln).split()
    assert len(ym) == 6 + 4  # fix m1 all property/global youngsModulus peratomtype E1..E4
    # the floor's unset values are the walls', and the contact check probes the floor too
    assert contact_law.interaction(c, "sand_floor")["restitution"] == base["sand_wall"]["restitution"]
    assert probe_pairs(c)[-1] == "sand_floor" and probe_pairs(base)[-1] != "sand_floor"
    assert "primitive type 4" in probe_deck(c, "sand_floor", speed_m_s=0.5, duration_s=0.001).text
    # a floor of its own is bed-level: each value settles its own bed
    doe = load_doe(CASES / "diagnosis" / "doe.yaml")
    cond = next(iter(doe.conditions))
    assert doe.bed_case_for(cond, 1, {"mu_floor": 0.9})["sand_floor"]["friction"] == 0.9
    # unset, the decks are those of three types
    assert "create_box      3 domain" in fill_deck(base).text


def test_missing_user_stl_is_clear(tmp_path):
    c = smoke("sandbin").with_values({"tool.kind": "stl", "tool.file": str(tmp_path / "nosuch.stl")})
    with pytest.raises(ConfigError, match="nosuch.stl") as err:
        pass_deck(c, tmp_path / "bed.restart", 0.15)
    assert err.value.key == "tool.file"


def test_a_user_stl_under_home_is_read_as_a_shell_reads_it(tmp_path, monkeypatch):
    from calib.geometry import box, write_stl

    monkeypatch.setenv("HOME", str(tmp_path))
    write_stl(box((0, -0.01, 0), (0.01, 0.01, 0.2)), tmp_path / "blade.stl")
    c = smoke("sandbin").with_values({"tool.kind": "stl", "tool.file": "~/blade.stl"})
    assert "meshes/tool.stl" in pass_deck(c, tmp_path / "bed.restart", 0.15).text


def test_tool_must_fit_the_box(tmp_path):
    c = smoke("sandbin").with_values({"tool.travel_m": 2.0})
    with pytest.raises(ConfigError, match="end of its travel"):
        pass_deck(c, tmp_path / "bed.restart", 0.15)


def test_prime_seeds():
    s = prime_seeds(1, 4)
    assert len(set(s)) == 4 and all(p > 10000 for p in s)
    assert prime_seeds(2, 4) != s


def test_rayleigh_matches_notes():
    # lab notes: r 8 mm, E 1.7 MPa, dt 1e-4 s is 5.8 % of the Rayleigh time
    t = contact_law.rayleigh_time_s(0.008, 2650, 1.7e6, 0.3)
    assert 1e-4 / t == pytest.approx(0.058, abs=0.002)


def test_rocky_stiffness_from_E_and_size():
    # Rocky: K = 1/(1/(E d) + 1/(E_b d)); kure2021's 16 mm spheres at 2 MPa: 16 kN/m
    c = smoke("sandbin").with_values({"E": 2e6, "contact.law": "rocky"})
    t = contact_law.target(c, "sand_sand")
    assert t.k_load_N_m == pytest.approx(2e6 * 0.016 / 2)
    assert t.k_unload_N_m == pytest.approx(t.k_load_N_m / 0.09)
    assert t.restitution == pytest.approx(0.3)
    tool = contact_law.target(c, "sand_tool")  # PET-G 2.2 GPa: nearly rigid, K ~ E d
    assert tool.k_load_N_m == pytest.approx(2e6 * 0.016, rel=2e-3)


def test_edem_stiffness_from_yield_strength():
    c = smoke("plough").with_values({"contact.law": "edem", "Y": 2e6, "cohesion": 0.0})
    r = c["particles"]["radius_m"]
    assert contact_law.target(c, "sand_sand").k_load_N_m == pytest.approx(5 * (r / 2) * 2e6)
    assert contact_law.target(c, "sand_wall").k_load_N_m == pytest.approx(5 * r * 2e6)


def test_paper_laws_have_no_viscous_term_and_scale_rolling():
    c = smoke("sandbin")
    cs = contact_law.contact_setup(c)
    assert "edinburgh/stiffness" in cs.model and cs.settings == "fixKc on"
    assert set(cs.restitution) == {1.0}  # restitution from k1/k2 alone
    # epsd2 limits the torque at mu R* Fn; type C at mu_r r Fn: R* = r/2 for two spheres
    assert cs.rolling_friction[0] == pytest.approx(2 * 0.14)
    assert cs.rolling_friction[2] == pytest.approx(0.14)


def test_cohesion_lowers_the_target_restitution():
    c = smoke("plough").with_values({"contact.law": "edem", "Y": 2e6})
    t = contact_law.target(c, "sand_sand")
    assert 0.25 < t.restitution < 0.3


def test_edem_law_needs_a_yield_strength(tmp_path):
    c = smoke("sandbin")
    with pytest.raises(ConfigError, match="yield_strength_Pa"):
        c.with_values({"contact.law": "edem"})


def test_liggghts_law_keeps_hooke_hysteresis():
    c = smoke("sandbin").with_values({"contact.law": "liggghts"})
    cs = contact_law.contact_setup(c)
    assert cs.model.startswith("model hooke/hysteresis") and cs.settings == ""
    assert set(cs.stiffness_ratio) == {1.0}  # auto: the viscous term alone


def test_auto_timestep_resolves_the_unloading_branch():
    c = smoke("sandbin")
    dt = contact_law.timestep_s(c)
    t = contact_law.target(c, "sand_wall")
    m = contact_law.sphere_mass_kg(0.008, 2650)
    assert dt <= 0.35 * math.sqrt(m / t.k_unload_N_m) + 1e-15
    assert dt < 0.15 * contact_law.rayleigh_time_s(0.008, 2650, 1.7e6, 0.3)
    assert math.isfinite(dt)


def test_an_explicit_timestep_is_refused_only_beyond_the_contact_bounds():
    """auto passes; a step just inside the bound passes; just beyond it, the sentence names
    the step, the bound and the largest step that passes."""
    c = smoke("sandbin")
    s = contact_law.TIMESTEP
    limit = min(
        s.refuse_fraction_of_sqrt_m_over_k * contact_law.oscillation_time_s(c),
        s.refuse_rayleigh_fraction * contact_law.smallest_rayleigh_time_s(c),
    )
    assert contact_law.timestep_problem(c) is None
    assert contact_law.timestep_problem(c.with_values({"run.timestep_s": 0.99 * limit})) is None
    why = contact_law.timestep_problem(c.with_values({"run.timestep_s": 1.01 * limit}))
    assert why is not None and f"at most {limit:.3g} s" in why and "sqrt(m*/k_unload)" in why
    # between the automatic fraction and the bound: a warning, not a refusal
    t_osc = contact_law.oscillation_time_s(c)
    assert contact_law.timestep_caution(c) is None
    assert contact_law.timestep_caution(c.with_values({"run.timestep_s": 0.3 * t_osc})) is None
    assert "0.60 x sqrt" in contact_law.timestep_caution(c.with_values({"run.timestep_s": 0.6 * t_osc}))
    assert contact_law.timestep_caution(c.with_values({"run.timestep_s": 1.01 * limit})) is None


def test_an_auto_timeout_follows_the_decks_size():
    """'auto' allows TIMEOUT_FACTOR times the estimate, never under the floor; a number
    is used as set."""
    from calib.decks import Deck, deck_timeout_s, estimated_s
    from calib.decks.base import PARTICLE_STEPS_PER_S, TIMEOUT_FACTOR, TIMEOUT_FLOOR_S

    small = Deck("s", "", meta={"steps": 1000, "particles": 1000})
    big = Deck("b", "", meta={"steps": 200_000, "particles": 40_000})
    assert estimated_s(big) == pytest.approx(200_000 * 40_000 / PARTICLE_STEPS_PER_S)
    assert deck_timeout_s(small, "auto") == TIMEOUT_FLOOR_S
    assert deck_timeout_s(big, "auto") == pytest.approx(TIMEOUT_FACTOR * estimated_s(big))
    assert deck_timeout_s(big, 120.0) == 120.0


def test_probe_decks_write_signed_numbers_whole_and_refuse_an_overlap_past_a_radius():
    import re

    import pytest

    from calib.decks import probe_deck
    from calib.errors import ConfigError

    case = smoke("aor")
    for pair in ("sand_sand", "sand_wall"):
        for kw in ({"speed_m_s": 0.5}, {"load_N": 1e-3}):
            text = probe_deck(case, pair, duration_s=0.001, **kw).text
            # a '-' before a placeholder gives '--x' for a negative value: LIGGGHTS reads 0
            assert not re.search(r"--\d", text), pair
    sand = probe_deck(case, "sand_sand", speed_m_s=0.5, duration_s=0.001).text
    assert "vx 0.25" in sand and "vx -0.25" in sand
    wall = probe_deck(case, "sand_wall", speed_m_s=0.5, duration_s=0.001).text
    assert "vz -0.5" in wall
    soft = case.with_values({"material.youngs_modulus_Pa": 1000.0})
    with pytest.raises(ConfigError, match="more than the particle radius"):
        probe_deck(soft, "sand_sand", load_N=10.0, duration_s=0.0)


def test_a_rolling_friction_of_0_is_the_decks_of_off():
    """0 is a number now, not 'off'; a rolling coefficient of 0 is no torque, so it renders
    as no rolling model, and the two are one run."""
    from calib.simulation import preflight

    base = smoke("aor")
    assert preflight(base.with_values({"rolling_resistance": 0})) == preflight(
        base.with_values({"rolling_resistance": "off"})
    )
