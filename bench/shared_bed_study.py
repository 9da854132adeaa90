#!/usr/bin/env python3
"""What one shared bed does to a model-based declaration, on a stand-in (no LIGGGHTS).

A bin test pours one bed per seed, and with ``replicates: 1`` every search run stands on
seed 1's bed: all of them carry that bed's offset d1. The verification seeds (501, ...)
stand on fresh beds. The surrogate's 'model' evidence treats the search runs as
independent samples of the bed-averaged response, so near the point it reads d1 as part
of the response. This study measures how often that lets a declaration through whose true
(bed-averaged) mean misses the target by its margin or more.

Stand-in: response = 15 + 25 x + bed offset + run noise, x in [0, 1], target 26 with a
margin of 1 (the units of the pile's angle); bed offsets ~ N(0, sd_bed), run noise
~ N(0, sd_run). The real SurrogateOptimiser runs its ask/tell loop against it (3 starting
runs, one run at a time, 3 verification seeds, at most 12, budget 40).

``--search-beds 0,1`` runs each campaign twice on the same draws: with the optimiser told
nothing of the shared bed (0, as before 2026-12-24) and told that its search runs stand on
one bed (1, as a bin test's campaign now tells it: ``shared_bed_interval``).

Usage: python bench/shared_bed_study.py [--seeds 20] [--bed-sd 0,0.5,1] [--run-sd 0.5]
       [--search-beds 0,1] [--out results/bench/declaration/shared_bed]
Writes rows.jsonl (one campaign a row) and summary.md there.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from calib.doe import Parameter, Target
from calib.optimisers import SurrogateOptimiser, SurrogateSettings

TARGET, MARGIN, BUDGET = 26.0, 1.0, 40


def truth(x: float) -> float:
    """The bed-averaged mean response at x."""
    return 15.0 + 25.0 * x


def campaign(seed: int, bed_sd: float, run_sd: float, search_beds: int = 1) -> dict:
    """One campaign on the stand-in: its declared point's true miss, or no declaration."""
    rng = np.random.default_rng(seed)
    search_bed = float(rng.normal(0.0, bed_sd))
    target = Target("y", "angle_deg", "default", TARGET, 0.5, 5, tolerance=MARGIN)
    opt = SurrogateOptimiser(
        [Parameter("x", "x", bounds=(0.0, 1.0))],
        [target],
        verify=3,
        max_verify=12,
        seed=seed,
        settings=SurrogateSettings(equivalence="model"),
    )
    opt.search_beds = search_beds

    def run(x: float, phase: str) -> dict[str, float]:
        bed = float(rng.normal(0.0, bed_sd)) if phase == "verify" else search_bed
        return {"y": truth(x) + bed + float(rng.normal(0.0, run_sd))}

    for x in (0.1, 0.5, 0.9):
        opt.tell({"x": x}, run(x, "search"))
    while opt.declared is None and opt.runs < BUDGET:
        asks = opt.ask(1)
        if not asks:
            break
        for a in asks:
            for _ in range(a.replicates):
                opt.tell(a.point, run(a.point["x"], a.phase))
    row = {
        "seed": seed,
        "bed_sd": bed_sd,
        "run_sd": run_sd,
        "search_beds": search_beds,
        "search_bed": search_bed,
        "runs": opt.runs,
    }
    if opt.declared is not None:
        miss = abs(truth(opt.declared.point["x"]) - TARGET)
        row.update(declared=True, true_miss=miss, holds=miss < MARGIN)
    else:
        row.update(declared=False)
    return row


def summary(rows: list[dict], command: str, seconds: float) -> str:
    lines = [
        "# One shared search bed and the model-based declaration (stand-in, no LIGGGHTS)",
        "",
        f"Command: `{command}`, {seconds:.0f} s. Margin {MARGIN}; a declaration holds when the "
        "true bed-averaged mean at its point is inside the margin.",
        "",
        "`search beds`: 0 = the optimiser is told nothing of the shared bed; 1 = it is told its "
        "search runs stand on one bed.",
        "",
        "| bed sd | run sd | search beds | campaigns | declared | false (of declared) | runs, median |",
        "|---|---|---|---|---|---|---|",
    ]
    for bed_sd, beds in sorted({(r["bed_sd"], r.get("search_beds", 0)) for r in rows}):
        rs = [r for r in rows if r["bed_sd"] == bed_sd and r.get("search_beds", 0) == beds]
        dec = [r for r in rs if r["declared"]]
        false = sum(not r["holds"] for r in dec)
        share = f"{false} ({100 * false / len(dec):.0f} %)" if dec else "n/a"
        lines.append(
            f"| {bed_sd:g} | {rs[0]['run_sd']:g} | {beds} | {len(rs)} | {len(dec)} | {share} | "
            f"{np.median([r['runs'] for r in dec]) if dec else 'n/a'} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--bed-sd", default="0,0.5,1")
    ap.add_argument("--run-sd", type=float, default=0.5)
    ap.add_argument("--search-beds", default="0,1")
    ap.add_argument("--out", type=Path, default=Path("results/bench/declaration/shared_bed"))
    a = ap.parse_args()
    t0 = time.time()
    rows = [
        campaign(seed, float(b), a.run_sd, int(k))
        for b in a.bed_sd.split(",")
        for k in a.search_beds.split(",")
        for seed in range(a.seeds)
    ]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    command = (
        f"python bench/shared_bed_study.py --seeds {a.seeds} --bed-sd {a.bed_sd} --run-sd {a.run_sd} "
        f"--search-beds {a.search_beds}"
    )
    text = summary(rows, command, time.time() - t0)
    (a.out / "summary.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
