"""Bad input through real LIGGGHTS: each applicable row of the lab notes' bad-input table (docs/architecture.md) comes back
classified, with LIGGGHTS's own message."""

from __future__ import annotations

import pytest

from calib.config import load_case
from calib.decks import Deck, aor_deck
from calib.resources import cases_dir
from calib.runner import Status, run_deck

CASES = cases_dir()

pytestmark = pytest.mark.liggghts


def tiny() -> Deck:
    c = load_case(CASES / "smoke" / "aor.yaml").with_values(
        {
            "particles.count": 50,
            # a low pour, so that a short settle still lets the spheres land (the case check)
            "cylinder.fill_height_m": 0.03,
            "cylinder.settle_s": 0.04,
            "cylinder.lift_height_m": 0.001,
            "cylinder.rest_s": 0.01,
        }
    )
    return aor_deck(c)


def edited(old: str, new: str, count: int = 1) -> Deck:
    d = tiny()
    assert old in d.text, old
    d.text = d.text.replace(old, new, count)
    return d


ROWS = [
    ("ok", lambda: tiny(), Status.COMPLETED, ""),
    (
        "unknown fix style",
        lambda: edited("nve/sphere", "nve/spheer"),
        Status.LIGGGHTS_ERROR,
        "Invalid fix style",
    ),
    (
        "unknown model",
        lambda: edited("gran model edinburgh/stiffness", "gran model edinburgh/stifness"),
        Status.LIGGGHTS_ERROR,
        "Invalid model",
    ),
    (
        "unknown command",
        lambda: edited("neigh_modify", "neigh_modifyy"),
        Status.LIGGGHTS_ERROR,
        "Unknown command",
    ),
    (
        "missing property",
        lambda: edited("fix m6 all", "#fix m6 all"),
        Status.LIGGGHTS_ERROR,
        "UnloadingStiffness",
    ),
    (
        "missing STL",
        lambda: edited("file meshes/cylinder.stl", "file meshes/nosuch.stl"),
        Status.LIGGGHTS_ERROR,
        "Cannot open mesh file",
    ),
    ("no soft_particles", lambda: edited("soft_particles  yes", "#"), Status.LIGGGHTS_ERROR, "youngsModulus"),
    ("undefined variable", lambda: edited("${natoms}", "${natomz}"), Status.LIGGGHTS_ERROR, "variable"),
]


@pytest.mark.parametrize("name, make, status, words", ROWS, ids=[r[0] for r in ROWS])
def test_real_bad_input(tmp_path, name, make, status, words):
    out = run_deck(make(), tmp_path, timeout_s=120)
    assert out.status == status, f"{name}: {out.status} {out.message}"
    assert words in out.message


def test_all_particles_lost_exit_zero(tmp_path):
    # no plate: everything falls out of the box; LIGGGHTS exits 0 and says nothing
    d = edited("fix plate all", "#fix plate all")
    d.text = d.text.replace("run             0\n", "run             4000\nrun             0\n", 1)
    out = run_deck(d, tmp_path, timeout_s=120)
    assert out.returncode == 0 and out.status == Status.PARTICLES_LOST


def test_mpi_two_ranks_keeps_the_error_line(tmp_path):
    d = edited("file meshes/cylinder.stl", "file meshes/nosuch.stl")
    out = run_deck(d, tmp_path, np=2, timeout_s=120)
    assert out.status == Status.LIGGGHTS_ERROR and "Cannot open mesh file" in out.message


def test_mpi_two_ranks_completes(tmp_path):
    out = run_deck(tiny(), tmp_path, np=2, timeout_s=120)
    assert out.status == Status.COMPLETED, out.message
