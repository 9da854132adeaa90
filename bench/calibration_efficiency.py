#!/usr/bin/env python3
"""How many real LIGGGHTS runs each method needs to declare a calibrated parameter set,
and whether that set holds up on seeds it never saw.

Targets (real reduced-scale LIGGGHTS):
- ``aor``: a small lifting-cylinder pile (600 spheres, fast lift); (mu_s, mu_r) against
  an angle of 27 +- 0.5 deg. One run's seed-to-seed noise is ~1.5-2 deg.
- ``draught``: the small diagnosis bin, 0.07 m deep; (mu_tool, E) against 30 +- 1.5 N.

Methods: calib's surrogate (noise-aware GP) and trial-and-error (the papers' practice),
ACCES (coexist) and GrainLearning at their defaults (bench/peers.py). Every simulation a
method starts counts (replicates and its own verification included). The declared set is
then verified with ``--verify`` fresh seeds the method never saw: a success if the
verified mean lies within k x sqrt(sd_target^2 + se_verify^2), k = 2 (also k = 1).
Medians over optimiser seeds. The papers' manual sequences: 18 (kure2021), 8 (ucgul2020).

Usage: python bench/calibration_efficiency.py [--targets aor,draught] [--seeds 3]
       [--peer-seeds 1] [--acces-cap 200] [--verify 5] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from calib.campaign import Campaign  # noqa: E402
from calib.config import load_case  # noqa: E402
from calib.doe import Doe, Parameter, Target  # noqa: E402
from calib.resources import cases_dir  # noqa: E402
from calib.simulation import simulate  # noqa: E402

ROOT = Path("/tmp/calib-bench-calibration")

TARGETS = {
    "aor": {
        "case": (
            "smoke/aor.yaml",
            {
                "particles.count": 600,
                "cylinder.settle_s": 0.12,
                "cylinder.lift_height_m": 0.07,
                "cylinder.rest_s": 0.15,
            },
        ),
        "params": [("mu_s", 0.3, 0.9), ("mu_r", 0.05, 0.5)],
        "measure": "angle_deg",
        "mean": 27.0,
        "sd": 0.5,
    },
    "draught": {
        "case": ("diagnosis/case.yaml", {"tool.depth_m": 0.07}),
        "params": [("mu_tool", 0.1, 0.9), ("E", 1.0e6, 6.0e6)],
        "measure": "draught_N",
        "mean": 30.0,
        "sd": 1.5,
    },
}


def base_case(name: str):
    rel, over = TARGETS[name]["case"]
    return load_case(cases_dir() / rel).with_values(over)


def _seed_of(run_id: int) -> int:
    return 1 + run_id % 49000


def _evaluate(name: str, params: dict[str, float], run_id: int) -> float:
    t = TARGETS[name]
    case = base_case(name)
    vals = {k: float(v) for k, v in params.items()}
    c = case.with_values({**vals, "particles.seed": _seed_of(run_id)})
    out = ROOT / "peer_runs" / name / str(run_id)
    res = simulate(
        c,
        out,
        beds_dir=ROOT / "peer_beds" / name,
        bed_case=case.with_values({"particles.seed": _seed_of(run_id)}),
    )
    v = res.measures.get(t["measure"]) if res.ok else None
    shutil.rmtree(out, ignore_errors=True)  # keep the disk small: the value is all a peer needs
    return float(v) if v is not None else math.nan


def run_aor(params: dict[str, float], run_id: int) -> float:
    return _evaluate("aor", params, run_id)


def run_draught(params: dict[str, float], run_id: int) -> float:
    return _evaluate("draught", params, run_id)


def calib_method(name: str, kind: str, seed: int, out: Path) -> tuple[dict, int, bool]:
    t = TARGETS[name]
    case = base_case(name)
    params = [
        Parameter(p, p, bounds=(lo, hi), start=(lo + hi) / 2, step=(hi - lo) / 5) for p, lo, hi in t["params"]
    ]
    target = Target(f"{t['measure']}@default", t["measure"], "default", t["mean"], t["sd"], 5)
    doe = Doe(
        source=out / "doe.yaml",
        name=f"{name}-{kind}-{seed}",
        case=case,
        parameters=params,
        conditions={"default": {}},
        targets=[target],
        design={
            "kind": "lhs" if kind == "surrogate" else "none",
            "runs": 4,
            "levels": 3,
            "table": None,
            "seed": seed,
        },
        optimiser={"kind": kind, "replicates": 1, "verify_replicates": 3, "seed": seed, "batch": 2},
        budget=60,
        tolerance=2.0,
        jobs=2,
        np=1,
    )
    camp = Campaign(doe, out, jobs=2, quiet=True)
    res = camp.run()
    point = res.best_point or {}
    return point, res.total, res.declared is not None


def verify(name: str, point: dict, n: int) -> tuple[float, float]:
    vals = [_evaluate(name, point, 4_000_000 + k) for k in range(n)]  # seeds no method used
    v = np.array([x for x in vals if math.isfinite(x)])
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan


def main() -> None:
    global ROOT
    ap = argparse.ArgumentParser()
    ap.add_argument("--targets", default="aor,draught")
    ap.add_argument("--seeds", type=int, default=3, help="optimiser seeds for calib's methods")
    ap.add_argument("--peer-seeds", type=int, default=1)
    ap.add_argument("--acces-cap", type=int, default=200)
    ap.add_argument("--verify", type=int, default=5)
    ap.add_argument("--methods", default="surrogate,trial_and_error,acces,grainlearning")
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-bench-calibration"))
    args = ap.parse_args()
    ROOT = args.out
    import peers  # bench/peers.py

    rows = []
    for name in args.targets.split(","):
        t = TARGETS[name]
        for method in args.methods.split(","):
            nseeds = args.seeds if method in ("surrogate", "trial_and_error") else args.peer_seeds
            for seed in range(nseeds):
                t0 = time.monotonic()
                work = ROOT / name / f"{method}_{seed}"
                if work.exists():
                    shutil.rmtree(work)
                if method in ("surrogate", "trial_and_error"):
                    point, runs, declared = calib_method(name, method, seed, work)
                else:
                    fn = getattr(peers, method)
                    r = fn(
                        f"bench.calibration_efficiency:run_{name}",
                        t["params"],
                        t["mean"],
                        t["sd"],
                        seed + 1,
                        work,
                        max_runs=args.acces_cap if method == "acces" else 400,
                        slots=2,
                    )
                    point, runs, declared = r.point, r.runs, r.declared
                mean, se = verify(name, point, args.verify)
                err = abs(mean - t["mean"])
                band2 = 2 * math.sqrt(t["sd"] ** 2 + se**2)
                band1 = band2 / 2
                row = {
                    "target": name,
                    "method": method,
                    "seed": seed,
                    "runs": runs,
                    "declared": declared,
                    "point": point,
                    "verified_mean": mean,
                    "verified_se": se,
                    "error": err,
                    "success_k2": err <= band2,
                    "success_k1": err <= band1,
                    "wall_min": (time.monotonic() - t0) / 60,
                }
                rows.append(row)
                print(json.dumps(row, default=str), flush=True)
                (ROOT / "rows.json").write_text(json.dumps(rows, indent=1, default=str))
    print()
    print(
        f"{'target':8} {'method':16} {'seeds':>5} {'runs (median)':>13} {'declared':>8} "
        f"{'success k=2':>11} {'success k=1':>11} {'verified error (median)':>23}"
    )
    for name in args.targets.split(","):
        for method in args.methods.split(","):
            rs = [r for r in rows if r["target"] == name and r["method"] == method]
            if not rs:
                continue
            print(
                f"{name:8} {method:16} {len(rs):5d} {statistics.median(r['runs'] for r in rs):13.1f} "
                f"{sum(r['declared'] for r in rs):>5}/{len(rs):<2} "
                f"{sum(r['success_k2'] for r in rs):>8}/{len(rs):<2} {sum(r['success_k1'] for r in rs):>8}/{len(rs):<2} "
                f"{statistics.median(r['error'] for r in rs):23.2f}"
            )
    print("papers' manual sequences: kure2021 18 runs, ucgul2020 8 runs (one run each, no verification)")


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
