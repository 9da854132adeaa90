#!/usr/bin/env python3
"""What a run costs here: particle count, bed depth (or pile height) and wall time, from
the run folders of finished campaigns.

Reads every ``runs/*/result.json`` under the folders given (campaign folders or a
diagnosis cache) and writes one CSV row per run, then a Markdown table with the median
per case: particles, bed surface height (m) or pile height (m), steps, wall time (min)
and throughput (million particle-steps per second of one core).

Usage: python scripts/cost_table.py OUT.csv OUT.md [LABEL=]FOLDER [...]
"""

from __future__ import annotations

import csv
import json
import statistics
import sys
from pathlib import Path


def rows(folder: Path) -> list[dict]:
    """One row per completed run (runs/*/result.json) and bed fill (beds/*/bed.json)."""
    out = []
    for kind, pattern in (("bed fill", "**/beds/*/bed.json"), ("run", "**/runs/*/result.json")):
        for f in sorted(folder.glob(pattern)):
            d = json.loads(f.read_text())
            o = d.get("outcome", {})
            if o.get("status") != "completed" or not o.get("steps") or not o.get("loop_s"):
                continue
            m = d.get("measures", {})
            out.append(
                {
                    "folder": str(folder),
                    "kind": kind,
                    "run": f.parent.name,
                    "particles": o.get("natoms_start"),
                    "bed_surface_m": d.get("surface_m", m.get("bed_surface_m", "")),
                    "pile_height_m": m.get("pile_height_m", ""),
                    "steps": o["steps"],
                    "wall_s": o.get("wall_s"),
                    "loop_s": o["loop_s"],
                    "mpsps": o["natoms_start"] * o["steps"] / o["loop_s"] / 1e6,
                    "bed_reused": d.get("bed_reused", ""),
                }
            )
    return out


def main() -> None:
    csv_path, md_path, *specs = sys.argv[1:]
    labels = {}
    folders = []
    for s in specs:
        label, _, folder = s.rpartition("=")
        folders.append(folder)
        labels[folder] = label or Path(folder).name
    all_rows = [r for f in folders for r in rows(Path(f))]
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(all_rows[0]))
        w.writeheader()
        w.writerows(all_rows)
    lines = [
        "| runs from | runs | particles | bed surface (m) | pile height (m) | steps | wall (min), median | M particle-steps/s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for f, kind in ((f, k) for f in folders for k in ("bed fill", "run")):
        rs = [r for r in all_rows if r["folder"] == f and r["kind"] == kind]
        if not rs:
            continue

        def med(k: str, rs: list[dict] = rs) -> str:
            v = [float(r[k]) for r in rs if r[k] not in ("", None)]
            return f"{statistics.median(v):.3g}" if v else ""

        lines.append(
            f"| {labels[f]} ({kind}) | {len(rs)} | {med('particles')} | {med('bed_surface_m')} | {med('pile_height_m')} "
            f"| {med('steps')} | {statistics.median(float(r['wall_s']) for r in rs) / 60:.1f} | {med('mpsps')} |"
        )
    Path(md_path).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
