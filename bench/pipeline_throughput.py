#!/usr/bin/env python3
"""Throughput of each smoke case and calib's overhead around LIGGGHTS.

For every smoke case, one real run (serial, one at a time) through calib.simulate:
- particle-timesteps per second = steps x atoms / LIGGGHTS's own loop time;
- LIGGGHTS start-up share = (process wall - loop time) / loop time (reading meshes,
  inserting, neighbour setup: LIGGGHTS's, not calib's);
- calib overhead share = (calib's total - process wall) / loop time: rendering, meshes,
  writing, polling, parsing and measuring (goal: under 2 %).
The same deck is also run directly with `liggghts -in` (no calib) for a second view.

Usage: python bench/pipeline_throughput.py [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import time
from pathlib import Path

from calib.config import load_case
from calib.parsers import read_log
from calib.resources import cases_dir
from calib.simulation import simulate


def direct(run_dir: Path, deck: str) -> float:
    """Wall time of the same deck run by hand (a copy of the run folder)."""
    copy = run_dir.parent / (run_dir.name + "_direct")
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(run_dir, copy, symlinks=True)
    t0 = time.monotonic()
    subprocess.run(
        ["liggghts", "-in", deck, "-log", "log.direct"], cwd=copy, check=True, stdout=subprocess.DEVNULL
    )
    return time.monotonic() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-throughput"))
    args = ap.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    rows = []
    for name in ("aor", "sandbin", "plough"):
        case = load_case(cases_dir() / "smoke" / f"{name}.yaml")
        run_dir = args.out / name
        t0 = time.monotonic()
        res = simulate(case, run_dir)
        total = time.monotonic() - t0
        assert res.ok, res.outcome.message
        stages = [(run_dir, res.outcome)]
        if case.test != "angle_of_repose":
            bed = json.loads(next((run_dir / "beds").glob("*/bed.json")).read_text())
            from calib.runner import Outcome

            stages.insert(0, (Path(bed["outcome"]["run_dir"]), Outcome.from_json(bed["outcome"])))
        proc_wall = sum(o.wall_s for _, o in stages)
        loop = sum(o.loop_s for _, o in stages)
        psteps = 0.0
        for d, _ in stages:
            log = read_log(d / "stdout.txt")
            psteps += sum((r.nsteps or 0) * (r.natoms or 0) for r in log.runs)
        deck = "in.aor" if name == "aor" else "in.pass"
        dwall = direct(run_dir, deck)
        rows.append(
            {
                "case": name,
                "particles": case["particles"]["count"],
                "p_steps_per_s": psteps / loop,
                "loop_s": loop,
                "liggghts_wall_s": proc_wall,
                "startup_share_pct": 100 * (proc_wall - loop) / loop,
                "calib_overhead_pct": 100 * (total - proc_wall) / loop,
                "last_stage_direct_wall_s": dwall,
                "last_stage_calib_wall_s": stages[-1][1].wall_s,
            }
        )
    # a pass from a reused bed against a cold one (pour + settle + pass)
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    t0 = time.monotonic()
    simulate(case, args.out / "cold", beds_dir=args.out / "cold_beds")
    cold = time.monotonic() - t0
    t0 = time.monotonic()
    warm = simulate(
        case.with_values({"depth": 0.07}), args.out / "warm", beds_dir=args.out / "cold_beds", bed_case=case
    )
    reused = time.monotonic() - t0
    assert warm.bed_reused
    print(
        f"{'case':8} {'particles':>9} {'p-steps/s':>11} {'loop s':>7} {'LIGGGHTS s':>10} "
        f"{'startup %':>9} {'calib %':>8} {'direct s':>8} {'via calib s':>11}"
    )
    for r in rows:
        print(
            f"{r['case']:8} {r['particles']:9d} {r['p_steps_per_s']:11.3g} {r['loop_s']:7.1f} "
            f"{r['liggghts_wall_s']:10.1f} {r['startup_share_pct']:9.2f} {r['calib_overhead_pct']:8.2f} "
            f"{r['last_stage_direct_wall_s']:8.1f} {r['last_stage_calib_wall_s']:11.1f}"
        )
    print(
        f"sand-bin pass from a reused bed: {reused:.1f} s; cold (pour, settle, pass): {cold:.1f} s "
        f"({cold / reused:.2f}x)"
    )
    (args.out / "throughput.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
