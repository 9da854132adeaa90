"""A tool pass through a settled bed (sand bin and plough bin): the bed is made once
(:mod:`calib.beds`), the pass starts from its restart, and the force trace, the furrow
and the side walls' heave are measured."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import pandas as pd

from calib import measures, surface
from calib.beds import BED_DUMP, BED_RESTART, Progress, compatible_bed_case, prepare_bed
from calib.checkpoint import CheckpointSettings, run_pass
from calib.config import Case
from calib.decks import Deck, annotate_time_step, pass_deck, steady_window, tool_footprint_m
from calib.errors import is_machine_fault
from calib.parsers import read_dump, read_fix_print
from calib.runner import Outcome, Status
from calib.simulation.output import SimResult, write_paraview


def read_trace(run_dir: Path, deck: Deck, case: Case) -> pd.DataFrame:
    """force.txt -> DataFrame t_s, x_m, Fx_N (draught, + against travel), Fy_N, Fz_N.

    Columns are read by the names the deck's ``fix print`` title gives them
    (templates/tool_pass.in); t_s counts from the start of the pass (after the re-settle)."""
    raw = read_fix_print(Path(run_dir) / "post" / "force.txt")
    missing = [c for c in ("t_s", "fx_N", "fy_N", "fz_N") if c not in raw.columns]
    if missing:
        raise ValueError(f"force.txt lacks the column(s) {missing}; it has {list(raw.columns)}")
    t = raw["t_s"].to_numpy() - deck.meta["pass_start_s"]
    trace = pd.DataFrame(
        {
            "t_s": t,
            "x_m": case["tool"]["speed_m_s"] * t,
            "Fx_N": -raw["fx_N"].to_numpy(),
            "Fy_N": raw["fy_N"].to_numpy(),
            "Fz_N": raw["fz_N"].to_numpy(),
        }
    )
    return trace[trace["t_s"] > 0].reset_index(drop=True)


def simulate_bin(
    case: Case,
    out_dir: Path,
    np_ranks: int,
    beds_dir: Path,
    bed_case: Case,
    progress: Progress | None,
    checkpoints: CheckpointSettings | None = None,
) -> SimResult:
    bed = prepare_bed(compatible_bed_case(case, bed_case), beds_dir, progress=progress)
    if not bed.outcome.ok:
        bad = Outcome(
            bed.outcome.status,
            f"bed: {bed.outcome.message}",
            **{k: v for k, v in bed.outcome.to_json().items() if k not in ("status", "message")},
        )
        return SimResult(bad, run_dir=out_dir)
    # the surface after the pass and the same bed's before it, each read once
    surfaces = _Surfaces(Path(out_dir) / "post" / "final.dump", Path(bed.dir) / BED_DUMP)
    path_surface = bed.surface_m
    if case["tool"]["depth_from"] == "path":
        try:
            path_surface = tool_path_surface_m(surfaces.before, case)
        except (OSError, ValueError) as exc:  # the bed's dump is gone or holds no soil there
            msg = f"the tool's depth could not be taken from its bed ({bed.dir}): {exc}; delete that bed folder to pour it again"
            return SimResult(Outcome(Status.BED_UNREADABLE, msg), run_dir=out_dir)
    deck = annotate_time_step(pass_deck(case, bed.dir / BED_RESTART, path_surface, bed.id), case)
    cb = (lambda s, n: progress("pass", s, n)) if progress else None
    out = run_pass(deck, out_dir, np_ranks, case["run"]["timeout_s"], cb, checkpoints)
    res = SimResult(out, run_dir=out_dir, bed_reused=bed.reused)
    if not out.ok:
        return res
    viewer = write_paraview(out_dir, deck, case)
    try:
        trace = read_trace(out_dir, deck, case)
        res.trace = trace
        win = steady_window(case)
        sf = measures.steady_force(trace, window_m=win)
        res.measures = {
            "draught_N": sf.draught_N,
            "draught_sd_N": sf.draught_sd_N,
            "draught_se_N": sf.draught_se_N,
            "vertical_N": sf.vertical_N,
            "vertical_sd_N": sf.vertical_sd_N,
            "vertical_se_N": sf.vertical_se_N,
            "lateral_N": sf.lateral_N,
            "total_force_N": measures.total_force(sf.draught_N, sf.vertical_N),
            "energy_J": measures.energy_J(trace, win),
            "window_m": list(win),
            "samples": sf.n_samples,
            "bed_surface_m": bed.surface_m,
            "tool_surface_m": path_surface,
            "depth_from": case["tool"]["depth_from"],
            "bed_bulk_density_kg_m3": bed.bulk_density_kg_m3,
            "tool_bottom_z_m": deck.meta["tool_z_m"],
            "bed_id": bed.id,
            "wall_s": out.wall_s,
            "loop_s": out.loop_s,
            **viewer,
        }
        rear = case["tool"]["travel_m"] - case["tool"]["start_gap_m"] + deck.meta["tool_bounds_m"][0][0]
        bounds = deck.meta["tool_bounds_m"]
        if case["measure"]["furrow"] or case.test == "plough":
            res.measures.update(_furrow(surfaces.after, surfaces.before, case, rear, win, bounds))
        try:
            res.measures.update(_side_walls(surfaces.after, surfaces.before, case, rear, bounds))
        except Exception as exc:  # a check on the case, not a measure of it: the run still stands
            res.measures["side_wall_error"] = f"{type(exc).__name__}: {exc}"
    except Exception as exc:
        if is_machine_fault(exc):
            raise  # the run is stored as errored and runs again
        res.measures = {"error": f"{type(exc).__name__}: {exc}"}
    return res


#: how a pass places its tool (``tool.depth_from: path``), part of such a run's key: raise
#: it when the placement changes, so runs placed the old way are not taken for new ones
#: (the decks' digest renders with an estimated bed, so it does not show the tool's height)
PLACEMENT_VERSION = 2  # 2: the front's stretch and the tool's bottom (1 swept its whole length)


def tool_path_surface_m(before: pd.DataFrame, case: Case) -> float:
    """Mean surface height (m) of the bed before the pass where the tool's bottom meets it
    while steady (:func:`calib.decks.tool_footprint_m`: the x its front crosses in the
    steady window, the y span of its bottom). The tool's depth is taken from it
    (``tool.depth_from: path``), as a depth gauge set on the soil in the tool's path would
    read it. A poured bed's surface sinks at the walls and ends, so the whole bed's mean
    sits lower than the soil the tool cuts (ucgul2020's beds: 32 mm,
    results/bench/depth_reference/). ``before``: the bed's particles (atom table).
    Raises ValueError if no particle lies there."""
    d = 2 * case["particles"]["radius_m"]
    xs, ys = tool_footprint_m(case)
    z = surface.mean_surface_m(before, xs, ys, cell_m=d)
    if z != z:  # NaN: no particle under the tool's path
        raise ValueError(f"no particle of the bed lies where the tool meets it (x {xs[0]:.3f}-{xs[1]:.3f} m)")
    return z


@dataclass
class _Surfaces:
    """The particles after a pass and in its bed before it (atom tables), each read from
    its dump the first time it is asked for."""

    after_dump: Path
    before_dump: Path

    @cached_property
    def after(self) -> pd.DataFrame:
        return read_dump(self.after_dump).atoms

    @cached_property
    def before(self) -> pd.DataFrame:
        return read_dump(self.before_dump).atoms


def _furrow(
    atoms: pd.DataFrame,
    before: pd.DataFrame,
    case: Case,
    tool_rear_x_m: float,
    window_m: tuple[float, float],
    tool_bounds_m: list[list[float]],
) -> dict[str, Any]:
    """Furrow profile across y at the end of the pass, against the same bed's surface
    before the pass, column by column: both profiles are averaged along x over the
    stretch the tool cut while steady (``window_m``, the front's travel) that it has
    fully left (two particle diameters before its rear, ``tool_rear_x_m``). A pass too
    short to leave such a stretch is measured over all it left (``furrow_stretch`` says which).

    The area is also given as a share of the tool's cut (width x depth): a furrow much
    larger than the cut says the reference surface moved, not the tool. ``atoms`` and
    ``before``: the particles after the pass and in the bed before it."""
    b, t = case["bin"], case["tool"]
    d = 2 * case["particles"]["radius_m"]
    lo = max(2 * d, window_m[0] - t["start_gap_m"])
    hi = min(tool_rear_x_m - 2 * d, window_m[1] - t["start_gap_m"])
    stretch = "steady window"
    if hi - lo < 2 * d:
        # a short pass: the tool never left soil it cut while steady; take what it left
        lo, hi, stretch = 2 * d, tool_rear_x_m - 2 * d, "behind the tool (no steady stretch was left)"
    if hi - lo < 2 * d:
        return {
            "furrow_error": f"no stretch behind the tool to measure (x {lo:.3f}-{hi:.3f} m): "
            "lengthen tool.travel_m or move measure.window_m earlier"
        }
    ys = (-b["width_m"] / 2 + d, b["width_m"] / 2 - d)
    # one grid for both profiles: cells sized from each side's own mean radius differ
    # when the spheres are polydisperse, and the columns would not line up
    y, z = surface.furrow_profile(atoms, (lo, hi), ys, cell_m=d)
    y0, z0 = surface.furrow_profile(before, (lo, hi), ys, cell_m=d)
    area = surface.furrow_area_m2(y, z, z0)
    cut = (tool_bounds_m[1][1] - tool_bounds_m[0][1]) * t["depth_m"]
    out = {
        "furrow_area_m2": area,
        "furrow_area_mm2": area * 1e6,
        "furrow_over_cut": area / cut if cut > 0 else float("nan"),
        "furrow_x_range_m": [lo, hi],
        "furrow_stretch": stretch,
        "furrow_y_m": [float(v) for v in y],
        "furrow_z_m": [float(v) for v in z],
        "furrow_z_before_m": [float(v) for v in z0],
    }
    if cut > 0 and area > 1.1 * cut:
        out["furrow_warning"] = (
            f"the furrow ({area * 1e6:.0f} mm2) is larger than the tool's cut ({cut * 1e6:.0f} mm2): "
            "the bed settled during the pass (raise bin.resettle_s) or the stretch is too short"
        )
    return out


# the surface beside the tool may rise this many particle radii at a side wall before the
# wall is said to confine the tool (below it, the rise is within the surface's roughness)
SIDE_HEAVE_RADII = 1.0


def _side_walls(
    atoms: pd.DataFrame,
    before: pd.DataFrame,
    case: Case,
    tool_rear_x_m: float,
    tool_bounds_m: list[list[float]],
) -> dict[str, Any]:
    """How far the surface rose next to each side wall beside the tool at the end of the
    pass (from one depth behind its rear to its front), against the same bed before the
    pass, in the cell column one particle diameter in from each wall. A rise there says
    the soil the tool lifts reaches the walls, which may then carry part of the load
    (``confinement_warning``). ``atoms`` and ``before``: as for :func:`_furrow`."""
    b, t = case["bin"], case["tool"]
    r = case["particles"]["radius_m"]
    d = 2 * r
    front = tool_rear_x_m + tool_bounds_m[1][0] - tool_bounds_m[0][0]
    x_range = (max(2 * d, tool_rear_x_m - t["depth_m"]), front)
    half = b["width_m"] / 2
    heave = max(surface.side_heave_m(atoms, before, x_range, (-half + d, half - d), d))
    gap = half - max(abs(tool_bounds_m[0][1]), abs(tool_bounds_m[1][1]))
    out: dict[str, Any] = {"side_wall_heave_m": heave, "side_wall_gap_m": gap}
    if heave > SIDE_HEAVE_RADII * r:
        out["confinement_warning"] = (
            f"the surface rose {heave * 1e3:.0f} mm at a side wall beside the tool (particle radius "
            f"{r * 1e3:.0f} mm): the soil the tool lifts reaches walls {gap * 1e3:.0f} mm from it, so they "
            "may carry part of the load: a pass in a wider bin (bin.width_m) tells how much"
        )
    return out
