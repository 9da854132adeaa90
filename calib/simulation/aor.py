"""The angle of repose by a lifting cylinder: one deck, run and measured on its pile."""

from __future__ import annotations

from pathlib import Path

from calib import measures
from calib.beds import Progress
from calib.config import Case
from calib.decks import annotate_time_step, aor_deck, deck_timeout_s
from calib.errors import is_machine_fault
from calib.parsers import read_dump, read_log
from calib.runner import run_deck
from calib.simulation.output import SimResult, write_paraview


def simulate_aor(case: Case, out_dir: Path, np_ranks: int, progress: Progress | None) -> SimResult:
    deck = annotate_time_step(aor_deck(case), case)
    cb = (lambda s, n: progress("aor", s, n)) if progress else None
    out = run_deck(
        deck, out_dir, np=np_ranks, timeout_s=deck_timeout_s(deck, case["run"]["timeout_s"]), progress=cb
    )
    res = SimResult(out, run_dir=out_dir)
    if not out.ok:
        return res
    viewer = write_paraview(out_dir, deck, case)
    try:
        atoms = read_dump(out_dir / "post" / "final.dump").atoms
        # particles held up in the lifted cylinder are not part of the pile
        pa = measures.pile_angle(atoms, max_z=case["cylinder"]["height_m"])
    except Exception as exc:  # no pile formed is a result, not a crash
        if is_machine_fault(exc):
            raise  # a full disk is no result: stored as errored, it runs again
        res.measures = {"error": str(exc)}
        return res
    res.measures = {
        "angle_deg": pa.angle_deg,
        "angle_sd_deg": pa.sector_sd_deg,
        "angle_all_azimuth_deg": pa.angle_all_deg,
        "cone_angle_deg": pa.cone_deg,
        "pile_height_m": pa.height_m,
        "base_radius_m": pa.base_radius_m,
        "particles": pa.n_particles,
        "sector_angles_deg": list(pa.sector_deg),
        "pile_profile_r_m": pa.profile_r_m,
        "pile_profile_h_m": pa.profile_h_m,
        "pile_flank_m": [pa.flank_intercept_m, pa.flank_slope],  # h = a + b r
        **_fill_measures(out_dir, case),
        "wall_s": out.wall_s,
        "loop_s": out.loop_s,
        **viewer,
    }
    return res


def _fill_measures(out_dir: Path, case: Case) -> dict[str, float]:
    """The settled fill's bulk density before the lift, from the CALIB_FILL_* markers of
    a deck that weighs its fill (``cylinder.weigh_fill``; empty otherwise)."""
    if not case["cylinder"]["weigh_fill"]:
        return {}  # no markers to find: the log is not read again
    mk = read_log(out_dir / "log.liggghts").markers
    try:
        mass, zcm = float(mk["FILL_MASS_KG"]), float(mk["FILL_ZCM_M"])
    except (KeyError, ValueError):
        return {}
    r_in = case["cylinder"]["inner_diameter_m"] / 2
    rho = measures.fill_bulk_density(mass, zcm, r_in)
    return {"fill_bulk_density_kg_m3": rho, "fill_height_m": 2.0 * zcm}
