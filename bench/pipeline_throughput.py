#!/usr/bin/env python3
"""Throughput of each smoke case and calib's overhead around LIGGGHTS.

For every smoke case, one real run (serial, one at a time) through calib.simulate:
- particle-timesteps per second = steps x atoms / LIGGGHTS's own loop time;
- LIGGGHTS start-up share = (process wall - loop time) / loop time (reading meshes,
  inserting, neighbour setup: LIGGGHTS's, not calib's);
- calib overhead share = (calib's total - process wall) / loop time: rendering, meshes,
  writing, polling, parsing and measuring (goal: under 2 %).
The same deck is also run directly with `liggghts -in` (no calib) for a second view.
Every case runs on ``--seeds`` seeds (1..N, each from cold); the table gives the median
over them and the rows, with the command, go to ``--results`` (results/bench/throughput).

Usage: python bench/pipeline_throughput.py [--seeds 3] [--out DIR] [--results DIR]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import time
from pathlib import Path

from calib.config import load_case
from calib.parsers import read_log
from calib.resources import cases_dir
from calib.runner import Outcome, liggghts_version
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


def measure_case(name: str, seed: int, out: Path) -> dict:
    """One cold run of smoke case ``name`` at ``seed`` in ``out``: its throughput and the
    shares of LIGGGHTS start-up and of calib around LIGGGHTS's loop (a row)."""
    case = load_case(cases_dir() / "smoke" / f"{name}.yaml").with_values({"particles.seed": seed})
    t0 = time.monotonic()
    res = simulate(case, out)
    total = time.monotonic() - t0
    assert res.ok, res.outcome.message
    stages = [(out, res.outcome)]
    if case.test != "angle_of_repose":
        bed = json.loads(next((out / "beds").glob("*/bed.json")).read_text())
        stages.insert(0, (Path(bed["outcome"]["run_dir"]), Outcome.from_json(bed["outcome"])))
    proc_wall = sum(o.wall_s for _, o in stages)
    loop = sum(o.loop_s for _, o in stages)
    psteps = 0.0
    for d, _ in stages:
        log = read_log(d / "stdout.txt")
        psteps += sum((r.nsteps or 0) * (r.natoms or 0) for r in log.runs)
    return {
        "case": name,
        "seed": seed,
        "particles": case["particles"]["count"],
        "p_steps_per_s": psteps / loop,
        "loop_s": loop,
        "liggghts_wall_s": proc_wall,
        "startup_share_pct": 100 * (proc_wall - loop) / loop,
        "calib_overhead_pct": 100 * (total - proc_wall) / loop,
        "last_stage_direct_wall_s": direct(out, "in.aor" if name == "aor" else "in.pass"),
        "last_stage_calib_wall_s": stages[-1][1].wall_s,
    }


def reused_bed(seed: int, out: Path) -> dict:
    """A sand-bin pass from a reused bed against a cold one (pour, settle and pass), s."""
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml").with_values({"particles.seed": seed})
    t0 = time.monotonic()
    simulate(case, out / "cold", beds_dir=out / "beds")
    cold = time.monotonic() - t0
    t0 = time.monotonic()
    warm = simulate(case.with_values({"depth": 0.07}), out / "warm", beds_dir=out / "beds", bed_case=case)
    reused = time.monotonic() - t0
    assert warm.bed_reused
    return {"seed": seed, "cold_s": cold, "reused_s": reused, "ratio": cold / reused}


def _median(rows: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3, help="cold runs per case, seeds 1..N")
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-throughput"))
    ap.add_argument(
        "--results",
        type=Path,
        default=Path(__file__).resolve().parents[1] / "results" / "bench" / "throughput",
    )
    args = ap.parse_args()
    shutil.rmtree(args.out, ignore_errors=True)
    t_start = time.monotonic()
    rows, beds = [], []
    # seed by seed, so a slow minute of the machine hits every case alike
    for seed in range(1, args.seeds + 1):
        for name in ("aor", "sandbin", "plough"):
            rows.append(measure_case(name, seed, args.out / f"{name}_s{seed}"))
            print(f"{name} seed {seed}: calib {rows[-1]['calib_overhead_pct']:.2f} %", flush=True)
        beds.append(reused_bed(seed, args.out / f"reuse_s{seed}"))
    print(f"median over {args.seeds} seeds (1-{args.seeds}):")
    print(
        f"{'case':8} {'particles':>9} {'p-steps/s':>11} {'loop s':>7} {'LIGGGHTS s':>10} "
        f"{'startup %':>9} {'calib %':>8} {'direct s':>8} {'via calib s':>11}"
    )
    for name in ("aor", "sandbin", "plough"):
        mine = [r for r in rows if r["case"] == name]
        print(
            f"{name:8} {mine[0]['particles']:9d} {_median(mine, 'p_steps_per_s'):11.3g} "
            f"{_median(mine, 'loop_s'):7.1f} {_median(mine, 'liggghts_wall_s'):10.1f} "
            f"{_median(mine, 'startup_share_pct'):9.2f} {_median(mine, 'calib_overhead_pct'):8.2f} "
            f"{_median(mine, 'last_stage_direct_wall_s'):8.1f} {_median(mine, 'last_stage_calib_wall_s'):11.1f}"
        )
    print(
        f"sand-bin pass from a reused bed: {_median(beds, 'reused_s'):.1f} s; cold (pour, settle, "
        f"pass): {_median(beds, 'cold_s'):.1f} s (median ratio {_median(beds, 'ratio'):.2f}x, "
        f"range {min(b['ratio'] for b in beds):.2f}-{max(b['ratio'] for b in beds):.2f})"
    )
    args.results.mkdir(parents=True, exist_ok=True)
    summary = {
        "command": f"python bench/pipeline_throughput.py --seeds {args.seeds}",
        "liggghts_version": liggghts_version(),
        "seeds": list(range(1, args.seeds + 1)),
        "rows": rows,
        "reused_bed": beds,
        "wall_min": (time.monotonic() - t_start) / 60,
        "goal": "calib's overhead under 2 % of LIGGGHTS's loop time",
    }
    (args.results / "throughput.json").write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
