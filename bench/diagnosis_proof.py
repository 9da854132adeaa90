#!/usr/bin/env python3
"""Proof of `calib diagnose` on recordings with a concealed effect (real LIGGGHTS).

For each scenario: truth runs of the small diagnosis bin (cases/diagnosis) at three depths
on two beds the diagnosis never uses, with the effect switched on (or a measurement-chain
effect applied), sensor noise added; then the diagnosis from the baseline model, which
lacks the effect. Only the recordings CSV passes from one to the other.

Prints per scenario: hidden effect, named effect, held-out RMSE before -> after (N), and
the wall time of the diagnosis.

Usage: python bench/diagnosis_proof.py [--scenarios none,tool_friction,...] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from calib.diagnosis import diagnose
from calib.doe import load_doe
from calib.resources import cases_dir
from calib.scenarios import SCENARIOS, make_recordings


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--scenarios", default="none,tool_friction,bulk_density,sensor_offset,sensor_lag,cohesion"
    )
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--replicates", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-diagnosis"))
    args = ap.parse_args()
    doe = load_doe(cases_dir() / "diagnosis" / "doe.yaml")
    rows = []
    for scen in args.scenarios.split(","):
        if scen not in SCENARIOS:
            raise SystemExit(f"unknown scenario {scen}; known: {', '.join(SCENARIOS)}")
        out = args.out / scen
        rec = make_recordings(doe, scen, out / "scenario", jobs=args.jobs)
        t0 = time.monotonic()
        res = diagnose(doe, rec, out / "diagnosis", replicates=args.replicates, jobs=args.jobs)
        wall = time.monotonic() - t0
        f = res["fit"]
        row = {
            "scenario": scen,
            "named": res["missing_physics"][0]["effect"],
            "detected": res["mismatch"]["detected"],
            "parameters": res["model"]["parameters"],
            "held_out_before_N": f["before"]["held_out_rmse"],
            "held_out_after_N": f["after"]["held_out_rmse"],
            "fitted_before_N": f["before"]["rmse"],
            "fitted_after_N": f["after"]["rmse"],
            "diagnosis_wall_min": wall / 60,
            "note": res["note"],
        }
        rows.append(row)
        print(json.dumps(row, default=str), flush=True)
        (args.out / "rows.json").write_text(json.dumps(rows, indent=1, default=str))
    print()
    print(
        f"{'scenario (hidden)':22} {'named':26} {'held-out RMSE before -> after (N)':34} {'diagnosis min':>13}"
    )
    for r in rows:
        print(
            f"{r['scenario']:22} {r['named']:26} {r['held_out_before_N']:10.2f} -> {r['held_out_after_N']:<20.2f} "
            f"{r['diagnosis_wall_min']:13.1f}"
        )


if __name__ == "__main__":
    main()
