#!/usr/bin/env python3
"""Proof of `calib diagnose` on recordings with a concealed effect (real LIGGGHTS).

For each scenario of calib.scenarios: truth runs of the small diagnosis bin
(cases/diagnosis) at three depths, on beds the diagnosis never uses and with the lab's own
bed preparation (``--prep``, by default a fill friction of 0.4 against the model's 0.3),
an approach stretch and sensor noise; then the diagnosis from the baseline model, which
lacks the effect. Only the recordings CSV passes from one to the other. Scenarios whose
truth decks are the same (the sensor ones and the null) share one set of truth runs. The pile
scenarios do the same with the smoke angle-of-repose case and per-pour tables.

Every diagnosis of one model shares a cache, so the first pays for the baseline and the
signatures and the later ones only for their refits; the wall time of each is printed.

Prints the confusion table (hidden effect -> named verdict) and the held-out RMSE before,
after and its floor; writes rows.json and confusion.md into --out.

Usage: python bench/diagnosis_proof.py [--scenarios none,sensor_offset,...] [--pile]
       [--pile-scenarios none,rolling_resistance,...] [--jobs 2] [--out DIR]
(``--scenarios ""`` runs no bin scenario, e.g. with ``--pile`` for the pile alone.)
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from calib.diagnosis import diagnose
from calib.doe import load_doe
from calib.resources import cases_dir
from calib.scenarios import PILE_SCENARIOS, SCENARIOS, make_recording_set

LAB_PREP = {"bin.fill_friction": 0.4}


def record(doe, scens: list[str], out: Path, args, prep) -> None:
    """The truth recordings of ``scens`` into ``out/<scenario>/truth``, unless one made
    from the same scenario and bed preparation is there (``scenario.json`` says what
    made it); scenarios whose truth decks are the same share one set of truth runs."""
    specs = PILE_SCENARIOS if doe.case.test == "angle_of_repose" else SCENARIOS
    made = {s: {"scenario": specs[s], "prep": prep} for s in scens}

    def current(s: str) -> bool:
        d = out / s / "truth"
        stamp = d / "scenario.json"
        return (
            (d / "recordings.csv").is_file() and stamp.is_file() and json.loads(stamp.read_text()) == made[s]
        )

    todo = [s for s in scens if not current(s)]
    if todo:
        make_recording_set(doe, todo, {s: out / s / "truth" for s in todo}, prep=prep, jobs=args.jobs)
        for s in todo:
            (out / s / "truth" / "scenario.json").write_text(json.dumps(made[s], indent=1))


def run(doe, scen: str, out: Path, args) -> dict:
    rec = out / "truth" / "recordings.csv"
    t0 = time.monotonic()
    res = diagnose(
        doe, rec, out / "diagnosis", replicates=args.replicates, jobs=args.jobs, cache=args.out / "cache"
    )
    f = res["fit"]
    return {
        "scenario": scen,
        "named": res["missing_physics"][0]["effect"],
        "detected": res["mismatch"]["detected"],
        "mismatch_p": res["mismatch"].get("p"),
        "parameters": res["model"]["parameters"],
        "held_out_before": f["before"]["held_out_rmse"],
        "held_out_after": f["after"]["held_out_rmse"],
        "held_out_floor": f["before"]["held_out_rmse_floor"],
        "units": f["before"]["units"],
        "simulations_started": res["cost"]["simulations_started"],
        "diagnosis_wall_min": (time.monotonic() - t0) / 60,
        "note": res["note"],
    }


def expected(scen: str) -> str:
    """The right verdict: the hidden effect (a set in forward-selection order may list its
    members either way), or 'unexplained' for the drift, which no entry models."""
    return "unexplained" if scen == "sensor_drift" else scen


def right(named: str, scen: str, prep: bool = False) -> bool:
    """Whether ``named`` is a right verdict. With the lab's own bed preparation (``prep``)
    the recording also differs in how its bed was made, so naming that too
    (``bed_preparation``, which models a pour of another friction) is right as well."""
    want = expected(scen)
    named_set = sorted(named.split("+"))
    ok = [sorted(want.split("+"))]
    if prep and want != "unexplained":
        ok.append(["bed_preparation"] if want == "none" else sorted([*want.split("+"), "bed_preparation"]))
    return named_set in ok


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--pile", action="store_true", help="also the pile scenarios (per-pour tables)")
    ap.add_argument("--pile-scenarios", default=",".join(PILE_SCENARIOS), help="with --pile: which ones")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--replicates", type=int, default=2)
    ap.add_argument("--no-prep", action="store_true", help="the truth prepares its bed as the model does")
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-diagnosis"))
    args = ap.parse_args()
    prep = {} if args.no_prep else LAB_PREP
    plan = [("bin", s) for s in args.scenarios.split(",") if s]  # "": the pile only
    if args.pile:
        plan += [("pile", s) for s in args.pile_scenarios.split(",") if s]
    does = {
        "bin": load_doe(cases_dir() / "diagnosis" / "doe.yaml"),
        "pile": load_doe(cases_dir() / "diagnosis" / "doe_aor.yaml"),
    }
    for model, scen in plan:
        if scen not in (SCENARIOS if model == "bin" else PILE_SCENARIOS):
            known = SCENARIOS if model == "bin" else PILE_SCENARIOS
            raise SystemExit(f"unknown {model} scenario {scen}; known: {', '.join(known)}")
    for model in does:
        scens = [s for m, s in plan if m == model]
        if scens:
            record(does[model], scens, args.out / model, args, prep if model == "bin" else {})
    rows = []
    for model, scen in plan:
        row = {
            "model": model,
            **run(does[model], scen, args.out / model / scen, args),
            "prep": prep if model == "bin" else {},
        }
        rows.append(row)
        print(json.dumps(row, default=str), flush=True)
        (args.out / "rows.json").write_text(json.dumps(rows, indent=1, default=str))
    (args.out / "confusion.md").write_text(confusion(rows))
    print(confusion(rows))


def confusion(rows: list[dict]) -> str:
    """The confusion table as Markdown, with the tally. A hidden effect whose recording
    the baseline already matches within the scatter (mismatch p > 0.05: not detected) is
    counted apart: there the data hold no evidence to name it from."""
    lines = [
        "| model | hidden | named | right | mismatch p | held-out RMSE before -> after (floor) | sims | min |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = r.get("mismatch_p")
        # a pile has one condition: nothing is held out, so it has no held-out RMSE
        held = (
            "-"
            if math.isnan(float(r["held_out_before"]))
            else f"{r['held_out_before']:.3g} -> {r['held_out_after']:.3g} ({r['held_out_floor']:.3g}) {r['units']}"
        )
        lines.append(
            f"| {r['model']} | {r['scenario']} | {r['named']} | {'yes' if right(r['named'], r['scenario'], bool(r.get('prep'))) else 'no'} "
            f"| {'-' if p is None else f'{p:.3g}'} | {held} "
            f"| {r['simulations_started']} | {r['diagnosis_wall_min']:.1f} |"
        )
    n_right = sum(right(r["named"], r["scenario"], bool(r.get("prep"))) for r in rows)
    silent = [r for r in rows if r["scenario"] != "none" and not r["detected"]]
    lines.append(f"\n{n_right} of {len(rows)} named right.")
    if silent:
        lines.append(
            f"{len(silent)} hidden effect(s) left no detectable mismatch ({', '.join(r['scenario'] for r in silent)}): "
            "the baseline matches those recordings within their scatter, so 'none' is what the data support; "
            "a larger effect or more pours would test the naming there."
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
