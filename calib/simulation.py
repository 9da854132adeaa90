"""One simulation of a case, end to end: render -> run LIGGGHTS -> parse -> measure.

:func:`simulate` is what ``calib simulate`` calls and what a campaign calls per run.
Bin tests run in two stages: a *bed* (pour and settle, ``bed.restart``; :mod:`calib.beds`)
that is made once and reused by every pass whose bed inputs are equal, then the *pass* of
the tool.

Results are a flat dict of measures with units in the key names (``angle_deg``,
``draught_N``...), written to ``result.json``; a tool pass also writes ``force.csv``
with ``t_s,x_m,Fx_N,Fy_N,Fz_N`` (x_m = travel since the pass started, Fx_N the
draught, positive against the travel; Fz_N the soil's force on the tool, +z up).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from calib import measures, paraview, surface
from calib.beds import BED_RESTART, Progress, compatible_bed_case, prepare_bed
from calib.checkpoint import CheckpointSettings, run_pass
from calib.config import Case, estimated_bed_height_m
from calib.contact_law import timestep_s
from calib.decks import (
    TIMEOUT_FACTOR,
    Deck,
    annotate_time_step,
    aor_deck,
    deck_timeout_s,
    estimated_s,
    fill_deck,
    pass_deck,
)
from calib.errors import CalibError, ConfigError
from calib.jsonable import json_default
from calib.parsers import read_dump, read_fix_print, read_log
from calib.runner import Outcome, run_deck

if TYPE_CHECKING:
    from calib.doe import Doe


@dataclass
class SimResult:
    """``measures`` are the lab quantities; ``outcome`` says how the (last) run ended."""

    outcome: Outcome
    measures: dict[str, Any] = field(default_factory=dict)
    run_dir: Path | None = None
    trace: pd.DataFrame | None = None
    bed_reused: bool = False

    @property
    def ok(self) -> bool:
        return self.outcome.ok and "error" not in self.measures


def render_case(case: Case, out_dir: Path, bed_surface_m: float | None = None) -> list[Path]:
    """Write the decks and meshes of a case without running (``calib render``)."""
    out_dir = Path(out_dir)
    if case.test == "angle_of_repose":
        return [aor_deck(case).write(out_dir)]
    fill = fill_deck(case).write(out_dir / "bed")
    surface = bed_surface_m if bed_surface_m is not None else _guess_surface(case)
    passd = pass_deck(case, out_dir / "bed" / BED_RESTART, surface).write(out_dir / "pass")
    return [fill, passd]


def render_summary(case: Case) -> list[str]:
    """What a user wants to know before starting a run: time step, steps, particles, the
    estimated bed height (bins) and an estimated wall time on one core."""
    lines = []
    for label, d in case_decks(case):
        m = d.meta
        est = estimated_s(d)
        lines.append(
            f"{label}: dt {m['dt_s']:.3g} s, {m['steps']} steps, {m['particles']} particles, "
            f"about {est / 60:.1f} min on one core"
        )
    if case.test != "angle_of_repose":
        bed = _guess_surface(case)
        lines.append(
            f"estimated bed height {bed:.3f} m (tool bottom at {bed - case['tool']['depth_m']:.3f} m)"
        )
    return lines


def _guess_surface(case: Case) -> float:
    """Bed height estimate (m) before the bed exists (config.estimated_bed_height_m)."""
    return estimated_bed_height_m(case.data)


# -------------------------------------------------------------------- simulate


def simulate(
    case: Case,
    out_dir: Path,
    np_ranks: int | None = None,
    beds_dir: Path | None = None,
    bed_case: Case | None = None,
    progress: Progress | None = None,
    checkpoints: CheckpointSettings | None = None,
) -> SimResult:
    """Run ``case`` in ``out_dir`` and measure it. Writes result.json (and force.csv).

    ``bed_case`` is the case whose bed a tool pass starts from (default: ``case``):
    a campaign passes its base case so that every trial shares one bed, re-settled
    for ``bin.resettle_s`` with the trial's own parameters. A long tool pass writes
    checkpoints, and a pass killed in ``out_dir`` earlier goes on from its last one
    (:mod:`calib.checkpoint`; ``checkpoints`` says when).
    """
    preflight(case)  # a missing or broken STL fails here, before any LIGGGHTS starts
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    np_ranks = np_ranks or case["run"]["np"]
    if case.test == "angle_of_repose":
        result = _simulate_aor(case, out_dir, np_ranks, progress)
    else:
        result = _simulate_bin(
            case, out_dir, np_ranks, beds_dir or out_dir / "beds", bed_case or case, progress, checkpoints
        )
    write_result(result, out_dir)
    return result


def case_decks(case: Case) -> list[tuple[str, Deck]]:
    """(label, deck) of every deck ``case`` renders, before any run: a bin's pass deck
    takes the estimated bed height (the real one follows from the fill deck)."""
    if case.test == "angle_of_repose":
        return [("angle of repose", aor_deck(case))]
    return [
        ("bed fill", fill_deck(case)),
        ("tool pass", pass_deck(case, Path(BED_RESTART), _guess_surface(case))),
    ]


#: a timeout set under this many times a deck's estimate is refused before any run
#: (measured passes have taken 1.5-2.3 times the estimate)
TIMEOUT_MARGIN = 2.0


def relative_cost(case: Case) -> float:
    """What a run's wall time scales with from one point of a condition to another (1/s):
    its particles over its time step, LIGGGHTS's cost being particles x steps. A stiffer
    unloading spring (ucgul2020's low restitution) shortens the step and raises it."""
    return case["particles"]["count"] / timestep_s(case)


def preflight(case: Case) -> None:
    """Checks that need no LIGGGHTS: the tool mesh loads and fits the box at both ends of
    its travel (with the bed height estimated), and a timeout set below a deck's estimate
    would kill it. Raises ConfigError / TemplateError."""
    limit = case["run"]["timeout_s"]
    for label, deck in case_decks(case):
        est = estimated_s(deck) / case["run"]["np"]  # as if the ranks shared it perfectly
        if limit != "auto" and float(limit) < TIMEOUT_MARGIN * est:
            raise ConfigError(
                f"run.timeout_s is {float(limit):.0f} s, but the {label} deck ({deck.meta['steps']} steps "
                f"of {deck.meta['particles']} particles) is estimated at {est:.0f} s on {case['run']['np']} core(s), and "
                f"measured runs take up to twice that: LIGGGHTS may be killed before it ends. Set "
                f"run.timeout_s to auto ({TIMEOUT_FACTOR:g}x the estimate) or to at least {TIMEOUT_MARGIN * est:.0f}",
                case.source,
                None,
                "run.timeout_s",
            )


def preflight_doe(doe: Doe) -> None:
    """A doe's checks that need the decks, before any simulation: one case per
    condition renders (its meshes load and fit the box), at every end of every
    parameter's range (the others at their midpoint). Raises ConfigError naming the
    doe.yaml, the condition or the parameter and its line."""
    mid = {p.name: p.from_unit(0.5) for p in doe.parameters}
    cname = ""
    try:
        for cname in doe.all_conditions():
            preflight(doe.case_for(cname, mid, 1))
    except CalibError as exc:
        raise ConfigError(f"condition '{cname}': {exc}", doe.source, None, f"conditions.{cname}") from None
    for p in doe.parameters:
        for value in p.levels if p.discrete else list(p.bounds):
            try:
                for cname in doe.all_conditions():
                    preflight(doe.case_for(cname, {**mid, p.name: value}, 1))
            except CalibError as exc:
                what = exc.message if isinstance(exc, ConfigError) else str(exc)
                raise ConfigError(
                    f"at {p.name} = {value!r} (an end of its range): {what}",
                    doe.source,
                    doe.parameter_lines.get(p.name),
                    f"parameters.{p.name}",
                ) from None


def input_digest(case: Case) -> str:
    """sha256 of every deck and mesh that ``case`` renders (:func:`case_decks`)."""
    h = hashlib.sha256()
    for _, d in case_decks(case):
        h.update(d.digest().encode())
    return h.hexdigest()


def write_result(result: SimResult, out_dir: Path) -> None:
    payload = {
        "status": result.outcome.status.value,
        "message": result.outcome.message,
        "measures": result.measures,
        "outcome": result.outcome.to_json(),
        "bed_reused": result.bed_reused,
    }
    (out_dir / "result.json").write_text(json.dumps(payload, indent=1, default=json_default))
    if result.trace is not None:
        result.trace.to_csv(out_dir / "force.csv", index=False, float_format="%.6g")


def _simulate_aor(case: Case, out_dir: Path, np_ranks: int, progress: Progress | None) -> SimResult:
    deck = annotate_time_step(aor_deck(case), case)
    cb = (lambda s, n: progress("aor", s, n)) if progress else None
    out = run_deck(
        deck, out_dir, np=np_ranks, timeout_s=deck_timeout_s(deck, case["run"]["timeout_s"]), progress=cb
    )
    res = SimResult(out, run_dir=out_dir)
    if not out.ok:
        return res
    _paraview(out_dir, deck, case)
    try:
        atoms = read_dump(out_dir / "post" / "final.dump").atoms
        # particles held up in the lifted cylinder are not part of the pile
        pa = measures.pile_angle(atoms, max_z=case["cylinder"]["height_m"])
    except (ValueError, Exception) as exc:  # no pile formed is a result, not a crash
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


def steady_window(case: Case) -> tuple[float, float]:
    """The steady window (m of travel) from ``measure``: window_m, the last
    active_length_m, or by default 40-95 % of the travel."""
    m, travel = case["measure"], case["tool"]["travel_m"]
    if m["window_m"]:
        return float(m["window_m"][0]), float(m["window_m"][1])
    if m["active_length_m"]:
        return max(0.0, travel - m["active_length_m"]), travel
    return 0.4 * travel, 0.95 * travel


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


def _paraview(out_dir: Path, deck: Deck, case: Case) -> None:
    """Index the run's ParaView frames, with its moving mesh at each (run.vtk_every_s)."""
    if case["run"]["vtk_every_s"] <= 0:
        return
    log = read_log(Path(out_dir) / "stdout.txt")
    first = int(log.runs[0].data["Step"].iloc[0]) if log.runs and len(log.runs[0].data) else 0
    meta = deck.meta
    if case.test == "angle_of_repose":
        v, t0, t1 = case["cylinder"]["lift_speed_m_s"], meta["lift_start_s"], meta["lift_end_s"]
        paraview.write_series(
            out_dir,
            meta["dt_s"],
            first,
            Path(out_dir) / "meshes" / "cylinder.stl",
            lambda t: (0.0, 0.0, v * min(max(t - t0, 0.0), t1 - t0)),
            "cylinder",
        )
        return
    t, x0, z0, ts = case["tool"], meta["tool_x0_m"], meta["tool_z_m"], meta["pass_start_s"]
    travel = t["travel_m"] / t["speed_m_s"]
    paraview.write_series(
        out_dir,
        meta["dt_s"],
        first,
        Path(out_dir) / "meshes" / "tool.stl",
        lambda time: (x0 + t["speed_m_s"] * min(max(time - ts, 0.0), travel), 0.0, z0),
        "tool",
    )


def _simulate_bin(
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
    deck = annotate_time_step(pass_deck(case, bed.dir / BED_RESTART, bed.surface_m, bed.id), case)
    cb = (lambda s, n: progress("pass", s, n)) if progress else None
    out = run_pass(deck, out_dir, np_ranks, case["run"]["timeout_s"], cb, checkpoints)
    res = SimResult(out, run_dir=out_dir, bed_reused=bed.reused)
    if not out.ok:
        return res
    _paraview(out_dir, deck, case)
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
            "bed_bulk_density_kg_m3": bed.bulk_density_kg_m3,
            "tool_bottom_z_m": deck.meta["tool_z_m"],
            "bed_id": bed.id,
            "wall_s": out.wall_s,
            "loop_s": out.loop_s,
        }
        rear = case["tool"]["travel_m"] - case["tool"]["start_gap_m"] + deck.meta["tool_bounds_m"][0][0]
        bounds = deck.meta["tool_bounds_m"]
        # the surface after the pass and the same bed's before it, read once for both
        surfaces = _Surfaces(Path(out_dir) / "post" / "final.dump", Path(bed.dir) / "post" / "final.dump")
        if case["measure"]["furrow"] or case.test == "plough":
            res.measures.update(_furrow(surfaces.after, surfaces.before, case, rear, win, bounds))
        try:
            res.measures.update(_side_walls(surfaces.after, surfaces.before, case, rear, bounds))
        except Exception as exc:  # a check on the case, not a measure of it: the run still stands
            res.measures["side_wall_error"] = f"{type(exc).__name__}: {exc}"
    except (ValueError, Exception) as exc:
        res.measures = {"error": f"{type(exc).__name__}: {exc}"}
    return res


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


__all__ = ["simulate", "render_case", "prepare_bed", "preflight", "preflight_doe", "SimResult"]
