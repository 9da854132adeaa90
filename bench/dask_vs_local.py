#!/usr/bin/env python3
"""A campaign of short real LIGGGHTS runs through Dask (LocalCluster, 2 workers) against
the local pool (2 threads) on this machine: wall time of each, their ratio (goal: Dask
within 5 %) and the scheduling overhead per run. Also the wall time of the same batch
with --jobs 1 against --jobs 2.

Usage: python bench/dask_vs_local.py [--runs 8] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

from calib.campaign import run_campaign
from calib.config import load_case
from calib.doe import Doe, Parameter
from calib.executors import DaskExecutor
from calib.resources import cases_dir


def doe_for(n: int, out: Path, jobs: int) -> Doe:
    case = load_case(cases_dir() / "smoke" / "aor.yaml").with_values(
        {
            "particles.count": 500,
            "cylinder.settle_s": 0.12,
            "cylinder.lift_height_m": 0.07,
            "cylinder.rest_s": 0.15,
        }
    )
    p = Parameter("mu_r", "sand_sand.rolling_friction", bounds=(0.05, 0.5))
    rows = [{"mu_r": 0.05 + 0.45 * k / max(n - 1, 1)} for k in range(n)]
    return Doe(
        source=out / "doe.yaml",
        name="dask-bench",
        case=case,
        parameters=[p],
        conditions={"default": {}},
        targets=[],
        design={"kind": "table", "table": rows, "runs": 0, "levels": 3, "seed": 0},
        optimiser={"kind": "none", "replicates": 1, "verify_replicates": 0, "seed": 0, "batch": 0},
        budget=n,
        tolerance=2.0,
        jobs=jobs,
        np=1,
    )


def timed(n: int, out: Path, jobs: int, executor=None) -> float:
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.monotonic()
    res = run_campaign(doe_for(n, out, jobs), out, jobs=jobs, quiet=True, executor=executor)
    wall = time.monotonic() - t0
    assert res.started == n and all(r.ok for r in res.records), [r.message for r in res.records]
    return wall


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=3, help="alternating local/Dask batches")
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-dask"))
    ap.add_argument(
        "--results", type=Path, default=Path(__file__).resolve().parents[1] / "results" / "bench" / "dask"
    )
    args = ap.parse_args()
    n = args.runs
    t_start = time.monotonic()
    local1 = timed(n, args.out / "local1", 1)
    t0 = time.monotonic()
    ex = DaskExecutor(jobs=2)
    startup = time.monotonic() - t0
    rows = []
    try:
        # alternate, so a slow minute of the machine hits both sides alike
        for k in range(args.repeats):
            local2 = timed(n, args.out / "local2", 2)
            dask2 = timed(n, args.out / "dask2", 2, executor=ex)
            rows.append({"repeat": k, "local2_s": local2, "dask2_s": dask2, "ratio": dask2 / local2})
            print(
                f"repeat {k}: local {local2:.1f} s, Dask {dask2:.1f} s, ratio {dask2 / local2:.3f}",
                flush=True,
            )
    finally:
        ex.shutdown()
    ratios = sorted(r["ratio"] for r in rows)
    med = ratios[len(ratios) // 2]
    med_local = sorted(r["local2_s"] for r in rows)[len(rows) // 2]
    med_dask = sorted(r["dask2_s"] for r in rows)[len(rows) // 2]
    print(f"{n} runs of a 500-sphere pile, {args.repeats} alternating repeats")
    print(f"local pool --jobs 1: {local1:7.1f} s")
    print(f"local pool --jobs 2: {med_local:7.1f} s median   (speed-up {local1 / med_local:.2f}x)")
    print(
        f"Dask, 2 workers    : {med_dask:7.1f} s median   (median ratio to local --jobs 2: {med:.3f}, "
        f"range {ratios[0]:.3f}-{ratios[-1]:.3f}; overhead {(med_dask - med_local) / n * 1000:+.0f} ms per run; "
        f"cluster start-up {startup:.1f} s, not included)"
    )
    args.results.mkdir(parents=True, exist_ok=True)
    summary = {
        "command": f"python bench/dask_vs_local.py --runs {n} --repeats {args.repeats}",
        "runs_per_batch": n,
        "local1_s": local1,
        "repeats": rows,
        "median_ratio": med,
        "cluster_startup_s": startup,
        "wall_min": (time.monotonic() - t_start) / 60,
        "goal": "Dask within 5 % of the local pool at 2 workers",
    }
    (args.results / "dask_vs_local.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
