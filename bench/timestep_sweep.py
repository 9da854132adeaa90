#!/usr/bin/env python3
"""What an explicit time step does to the contact law: two-body LIGGGHTS impacts at
fractions of sqrt(m*/k_unload), the bound `calib` refuses an explicit ``run.timestep_s``
beyond (``contact_law.TimestepSettings.refuse_fraction_of_sqrt_m_over_k``).

For each case and interaction, the step is set to each fraction of sqrt(m*/k_unload) of
that interaction at its nominal sphere (the probe's sphere), and the head-on impacts of
``calib contact`` are run at its speeds. Each row: the case, pair, fraction, step (s),
speed (m/s), measured and target restitution, their difference (%), and the run's status.
Two-body runs are deterministic, so one run per row (no seeds). Serial, one LIGGGHTS at a
time.

Usage: python bench/timestep_sweep.py --csv results/contact_law/timestep_sweep.csv \
           [--cases ucgul2020/case,kure2021/case] [--fractions 0.35,0.7,1,1.4,2]
"""

from __future__ import annotations

import argparse
import csv
import math
import tempfile
from pathlib import Path

import numpy as np

from calib.config import load_case
from calib.contact_law import PairGeometry, target
from calib.contact_probe import PROBE, _duration_s, impact_figures
from calib.decks import probe_deck
from calib.resources import find_case
from calib.runner import run_deck

FIELDS = [
    "case",
    "pair",
    "fraction_of_sqrt_m_over_k",
    "dt_s",
    "speed_m_s",
    "restitution",
    "target_restitution",
    "error_pct",
    "status",
]


def sweep(case_name: str, pair: str, fractions: list[float], work: Path) -> list[dict]:
    """One row per (fraction, speed) for ``pair`` of the shipped case ``case_name``."""
    case = load_case(find_case(case_name))
    p = case["particles"]
    tgt = target(case, pair)
    meff = PairGeometry.of(pair, p["radius_m"], p["density_kg_m3"]).meff_kg
    t_osc = math.sqrt(meff / tgt.k_unload_N_m)
    rows = []
    for f in fractions:
        c = case.with_values({"run.timestep_s": f * t_osc})
        for v in PROBE.speeds_m_s:
            deck = probe_deck(c, pair, speed_m_s=v, duration_s=_duration_s(c, pair, v, PROBE))
            run_dir = work / f"{case_name.replace('/', '_')}_{pair}_f{f:g}_v{v:g}"
            outcome = run_deck(deck, run_dir, timeout_s=PROBE.timeout_s)
            e = math.nan
            if outcome.ok:
                table = np.loadtxt(run_dir / "post" / "probe.txt", comments="#", ndmin=2)
                e = impact_figures(table)["restitution"]
            rows.append(
                {
                    "case": case_name,
                    "pair": pair,
                    "fraction_of_sqrt_m_over_k": f,
                    "dt_s": f"{f * t_osc:.4g}",
                    "speed_m_s": v,
                    "restitution": f"{e:.4f}",
                    "target_restitution": f"{tgt.restitution:.4f}",
                    "error_pct": f"{100 * (e - tgt.restitution) / tgt.restitution:+.1f}",
                    "status": outcome.status.value,
                }
            )
            print(*(rows[-1][k] for k in FIELDS), sep="\t", flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", type=Path, required=True)
    ap.add_argument("--cases", default="ucgul2020/case,kure2021/case")
    ap.add_argument("--pairs", default="sand_sand,sand_wall")
    ap.add_argument("--fractions", default="0.35,0.7,1,1.4,2")
    a = ap.parse_args()
    fractions = [float(x) for x in a.fractions.split(",")]
    rows = []
    with tempfile.TemporaryDirectory(prefix="calib_dt_") as tmp:
        for name in a.cases.split(","):
            for pair in a.pairs.split(","):
                rows += sweep(name, pair, fractions, Path(tmp))
    a.csv.parent.mkdir(parents=True, exist_ok=True)
    with a.csv.open("w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS)
        w.writeheader()
        w.writerows(rows)
    # the summary: the worst restitution error over the speeds, per case, pair and fraction
    print("\ncase\tpair\tfraction\tworst |error| % over the speeds")
    for name in a.cases.split(","):
        for pair in a.pairs.split(","):
            for f in fractions:
                errs = [
                    abs(float(r["error_pct"]))
                    for r in rows
                    if r["case"] == name and r["pair"] == pair and r["fraction_of_sqrt_m_over_k"] == f
                ]
                worst = max(errs) if errs and all(map(math.isfinite, errs)) else math.nan
                print(f"{name}\t{pair}\t{f:g}\t{worst:.1f}")


if __name__ == "__main__":
    main()
