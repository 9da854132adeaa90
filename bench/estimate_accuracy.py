#!/usr/bin/env python3
"""How far the deck estimate that `calib run --dry-run` prices runs with is from what the
committed reduced-scale runs really took.

For every committed store under results/reduced/ whose doe is still in cases/, each
completed run's case is rebuilt from the doe (condition, parameters, seed). Only runs
whose key still matches (the same decks, meshes, LIGGGHTS build and measures) are
compared: for them the estimate is of the very deck that ran. The ratio is LIGGGHTS's
wall time over calib.cost.run_estimate_min (steps x particles at
calib.decks.base.PARTICLE_STEPS_PER_S). Nothing is run.

Usage: python bench/estimate_accuracy.py [--results results/reduced] [--out results/bench/estimates]
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import statistics
from pathlib import Path

from calib.config.case import case_from_dict
from calib.cost import run_estimate_min
from calib.doe import load_doe
from calib.errors import CalibError
from calib.resources import cases_dir
from calib.store import RunState, Store, run_key

FIELDS = ["store", "doe", "phase", "condition", "replicate", "point", "wall_min", "estimate_min", "ratio"]


def _doe_file(source: str) -> Path | None:
    """The doe a store ran, in this checkout: its recorded path's part from 'cases/' on
    (campaigns ran from worktrees that are gone)."""
    parts = Path(source).parts
    if "cases" not in parts:
        return None
    path = cases_dir().joinpath(*parts[len(parts) - parts[::-1].index("cases") :])
    return path if path.is_file() else None


def _matching_estimate(does: list, r) -> float | None:
    """The deck estimate (min) of run ``r`` from the first doe that rebuilds its key."""
    for doe in does:
        try:
            case = doe.case_for(r.condition, dict(r.params), r.replicate)
            if run_key(case) == r.key:
                return run_estimate_min(doe, r.condition, dict(r.params))
        except (CalibError, KeyError, ValueError):
            continue
    return None


def store_rows(db: Path, root: Path) -> tuple[list[dict], int]:
    """The compared rows of one store, and how many completed runs no longer match."""
    st = Store(db, readonly=True)
    doe_file = _doe_file((st.get_meta("doe") or {}).get("source", ""))
    if doe_file is None:
        return [], 0
    try:
        doe = load_doe(doe_file)
        does = [doe]
        if st.get_meta("case"):  # the case as it last ran: with --params-from, --set or --case
            does.append(dataclasses.replace(doe, case=case_from_dict(st.get_meta("case"), doe.case.source)))
    except CalibError:  # a doe or recorded case that no longer validates: none of its runs match
        return [], len(st.records())
    rows, stale = [], 0
    for r in st.records():
        if r.status != RunState.COMPLETED or not r.wall_s:
            continue
        est = _matching_estimate(does, r)
        if est is None:
            stale += 1
            continue
        rows.append(
            {
                "store": str(db.parent.relative_to(root)),
                "doe": str(doe_file.relative_to(cases_dir())),
                "phase": r.phase,
                "condition": r.condition,
                "replicate": r.replicate,
                "point": ";".join(
                    f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.params.items()
                ),
                "wall_min": round(r.wall_s / 60, 2),
                "estimate_min": round(est, 2),
                "ratio": round(r.wall_s / 60 / est, 3),
            }
        )
    return rows, stale


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("results/reduced"))
    ap.add_argument("--out", type=Path, default=Path("results/bench/estimates"))
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    every = []
    print("| store | runs compared | stale keys | wall / estimate: median (range) |")
    print("|---|---|---|---|")
    for db in sorted(a.results.glob("*/*/campaign.sqlite")):
        rows, stale = store_rows(db, a.results)
        if not rows and not stale:
            continue
        every += rows
        ratios = [r["ratio"] for r in rows]
        spread = f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})" if ratios else "n/a"
        print(f"| {db.parent.relative_to(a.results)} | {len(rows)} | {stale} | {spread} |")
    with (a.out / "ratios.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(every)
    print(f"\n{len(every)} runs; rows in {a.out / 'ratios.csv'}")


if __name__ == "__main__":
    main()
