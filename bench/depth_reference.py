#!/usr/bin/env python3
"""How deep did the tool really cut? The tool's depth taken from the whole bed's mean
surface against the surface under the tool's own path, on settled beds (no LIGGGHTS).

Until 2026-12-24 the tool's bottom went to (whole-bed mean surface - depth_m). A poured
bed's surface sinks by the side walls and at the ends, so the soil in the tool's path
stands higher than that mean, and the tool cut deeper than its test asks. This reads each
packed bed of a campaign mirror and, for each condition of its doe, the surface both ways
(``calib.beds.bed_surface_m`` and ``calib.simulation.bin.tool_path_surface_m``), and how
steady the path's reading is: its sd over the footprint shifted across the travel by up to
two sphere diameters each way (``SHIFTS_D``), a depth gauge set a little to one side.

Usage: python bench/depth_reference.py DOE BEDS_DIR [DOE BEDS_DIR ...]
       [--pour] [--out results/bench/depth_reference]
  DOE: a doe file (its case and conditions); BEDS_DIR: a folder of beds (``<id>/final.dump``
  or ``final.dump.xz``, as ``calib run --mirror-beds`` packs them). With ``--pour``, a
  BEDS_DIR without a bed gets the one the doe's campaign pours first (its first condition,
  seed 1, the parameters' start values: real LIGGGHTS, one core, 6-25 min).
Writes rows.jsonl (one bed and condition a row) and summary.md there.
"""

from __future__ import annotations

import argparse
import json
import lzma
import statistics
import tempfile
from pathlib import Path

import numpy as np

from calib.beds import bed_surface_m, compatible_bed_case, prepare_bed
from calib.decks import tool_footprint_m
from calib.doe import load_doe
from calib.parsers import read_dump
from calib.simulation.bin import tool_path_surface_m
from calib.surface import mean_surface_m

#: footprint shifts across the travel (y), in sphere diameters, for the reading's steadiness
SHIFTS_D = np.arange(-2.0, 2.01, 0.5)


def bed_atoms(bed_dir: Path):
    """The settled bed's particles (atom table), from its dump, packed or not."""
    plain = bed_dir / "final.dump"
    for p in (plain, bed_dir / "post" / "final.dump"):
        if p.exists():
            return read_dump(p).atoms
    packed = bed_dir / "final.dump.xz"
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "final.dump"
        out.write_bytes(lzma.decompress(packed.read_bytes()))
        return read_dump(out).atoms


def has_bed(bed_dir: Path) -> bool:
    return any((bed_dir / f).exists() for f in ("final.dump", "final.dump.xz", "post/final.dump"))


def pour_first_bed(doe_path: Path, beds: Path) -> None:
    """Pour the bed a campaign of ``doe_path`` starts from into ``beds`` (once)."""
    doe = load_doe(doe_path)
    cond = next(iter(doe.conditions))
    params = {p.name: p.start if p.start is not None else p.from_unit(0.5) for p in doe.parameters}
    case = doe.case_for(cond, params, 1)
    bed = prepare_bed(compatible_bed_case(case, doe.bed_case_for(cond, 1, params)), beds)
    print(f"{doe_path}: bed {bed.id} ({bed.outcome.status.value}, {bed.outcome.wall_s:.0f} s)")


def shifted_sd_m(atoms, case) -> float:
    """sd (m) of the path's surface over the footprint shifted by ``SHIFTS_D`` diameters in y."""
    d = 2 * case["particles"]["radius_m"]
    xs, (y0, y1) = tool_footprint_m(case)
    z = [mean_surface_m(atoms, xs, (y0 + k * d, y1 + k * d), cell_m=d) for k in SHIFTS_D]
    return float(np.std(z, ddof=1))


def rows_for(doe_path: Path, beds: Path) -> list[dict]:
    doe = load_doe(doe_path)
    rows = []
    for bed_dir in sorted(p for p in beds.iterdir() if p.is_dir()):
        if not has_bed(bed_dir):
            continue
        atoms = bed_atoms(bed_dir)
        for cond in doe.all_conditions():
            case = doe.case_for(cond, {}, 1)
            whole, path = bed_surface_m(atoms, case), tool_path_surface_m(atoms, case)
            depth = case["tool"]["depth_m"]
            (y0, y1), d = tool_footprint_m(case)[1], 2 * case["particles"]["radius_m"]
            rows.append(
                {
                    "doe": str(doe_path),
                    "bed": bed_dir.name,
                    "condition": cond,
                    "depth_m": depth,
                    "bed_mean_surface_m": whole,
                    "path_surface_m": path,
                    "extra_depth_m": path - whole,
                    "extra_depth_pct": 100 * (path - whole) / depth,
                    "footprint_width_d": (y1 - y0) / d,
                    "path_shift_sd_m": shifted_sd_m(atoms, case),
                }
            )
    return rows


def summary(rows: list[dict]) -> str:
    lines = [
        "# The tool's depth from the whole bed's mean surface against its own path",
        "",
        "`extra depth`: how much deeper than `depth_m` the tool cut when placed from the whole "
        "bed's mean surface (before 2026-12-24), the path's surface less that mean. Medians over "
        "the beds (one bed per seed). `shifted sd`: how far the path's reading moves when the "
        "footprint shifts across the travel by up to two sphere diameters each way (its sd over "
        "nine shifts, median over the beds), against the footprint's width in sphere diameters.",
        "",
        "| doe | condition | depth (m) | beds | extra depth (mm), median (min-max) | extra depth, % of depth_m "
        "| footprint width (d) | shifted sd (mm) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(r["doe"], r["condition"]) for r in rows}, key=lambda k: (k[0], k[1]))
    for doe, cond in keys:
        rs = [r for r in rows if (r["doe"], r["condition"]) == (doe, cond)]
        mm = [1e3 * r["extra_depth_m"] for r in rs]
        pct = statistics.median(r["extra_depth_pct"] for r in rs)
        lines.append(
            f"| {doe} | {cond} | {rs[0]['depth_m']:.3f} | {len(rs)} | "
            f"{statistics.median(mm):.1f} ({min(mm):.1f} to {max(mm):.1f}) | {pct:+.1f} % | "
            f"{rs[0]['footprint_width_d']:.1f} | {statistics.median(1e3 * r['path_shift_sd_m'] for r in rs):.2f} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+", help="DOE BEDS_DIR pairs")
    ap.add_argument("--pour", action="store_true", help="pour a missing bed (real LIGGGHTS)")
    ap.add_argument("--out", type=Path, default=Path("results/bench/depth_reference"))
    a = ap.parse_args()
    if len(a.pairs) % 2:
        ap.error("give DOE BEDS_DIR pairs")
    rows = []
    for doe, beds in zip(a.pairs[0::2], a.pairs[1::2], strict=True):
        beds = Path(beds)
        if a.pour and not (beds.is_dir() and any(has_bed(p) for p in beds.iterdir())):
            beds.mkdir(parents=True, exist_ok=True)
            pour_first_bed(Path(doe), beds)
        rows += rows_for(Path(doe), beds)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (a.out / "summary.md").write_text(summary(rows))
    print(summary(rows))


if __name__ == "__main__":
    main()
