from __future__ import annotations

import math
from pathlib import Path

import pytest

from calib import materials
from calib.config import load_case
from calib.decks import aor_deck, fill_deck, pass_deck, prime_seeds, render_template
from calib.errors import GeometryError, TemplateError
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
        render_template("common/wall.in", {"id": "w", "model": "m", "plane": "zplane"})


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


def test_missing_user_stl_is_clear(tmp_path):
    c = smoke("sandbin").with_values({"tool.kind": "stl", "tool.file": str(tmp_path / "nosuch.stl")})
    with pytest.raises(GeometryError, match="nosuch.stl"):
        pass_deck(c, tmp_path / "bed.restart", 0.15)


def test_tool_must_fit_the_box(tmp_path):
    c = smoke("sandbin").with_values({"tool.travel_m": 2.0})
    with pytest.raises(GeometryError, match="end of its travel"):
        pass_deck(c, tmp_path / "bed.restart", 0.15)


def test_prime_seeds():
    s = prime_seeds(1, 4)
    assert len(set(s)) == 4 and all(p > 10000 for p in s)
    assert prime_seeds(2, 4) != s


def test_rayleigh_matches_notes():
    # NOTES.md: r 8 mm, E 1.7 MPa, dt 1e-4 s is 5.8 % of the Rayleigh time
    t = materials.rayleigh_time_s(0.008, 2650, 1.7e6, 0.3)
    assert 1e-4 / t == pytest.approx(0.058, abs=0.002)


def test_edem_yield_mapping_roundtrip():
    m = materials.edem_yield_to_hooke(2e6, 0.3, 0.01, 2600, 1e8, 0.3)
    assert m["stiffness_ratio"] == pytest.approx(1 / 0.09)
    r, rho = 0.01, 2600
    meff = materials.sphere_mass_kg(r, rho) / 2
    k1 = materials.hooke_k1_N_m(
        materials.effective_modulus(1e8, 0.3, 1e8, 0.3), r / 2, meff, m["characteristic_velocity_m_s"]
    )
    assert k1 == pytest.approx(5 * (r / 2) * 2e6, rel=1e-9)


def test_auto_timestep_is_stable_fraction():
    c = smoke("sandbin")
    dt = materials.timestep_s(c)
    t_r = materials.rayleigh_time_s(0.008, 2650, 1.7e6, 0.3)
    assert 0.01 < dt / t_r <= 0.06 + 1e-12
    assert math.isfinite(dt)
