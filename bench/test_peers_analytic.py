#!/usr/bin/env python3
"""Quick self-check of bench/peers.py on an analytic noisy "simulation" (no LIGGGHTS).

measure = 15 + 25 mu_r + 5 mu_s + N(0, 1.5) seeded by run_id; target 27 +- 0.5, so every
point of the line 25 mu_r + 5 mu_s = 12 is a solution. Both drivers run with max_runs 200,
2 slots; prints runs, declared, point and the noise-free measure at the point.

Usage: cd /work/main && python bench/test_peers_analytic.py [--out DIR]
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

PARAMS = [("mu_s", 0.3, 0.9), ("mu_r", 0.05, 0.5)]
TARGET, TARGET_SD, NOISE_SD = 27.0, 0.5, 1.5


def truth(params: dict[str, float]) -> float:
    """Noise-free measure."""
    return 15.0 + 25.0 * params["mu_r"] + 5.0 * params["mu_s"]


def fake(params: dict[str, float], run_id: int) -> float:
    """One noisy evaluation, reproducible for a given run_id."""
    return truth(params) + random.Random(run_id).gauss(0.0, NOISE_SD)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=Path("/tmp/calib-peers-selfcheck"))
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from bench import peers

    for name, driver in (("acces", peers.acces), ("grainlearning", peers.grainlearning)):
        t0 = time.monotonic()
        res = driver(
            "bench.test_peers_analytic:fake",
            PARAMS,
            TARGET,
            TARGET_SD,
            seed=args.seed,
            workdir=args.out / name,
            max_runs=200,
            slots=2,
        )
        point = {k: round(v, 4) for k, v in res.point.items()}
        print(
            f"{res.method}: runs={res.runs} declared={res.declared} point={point} "
            f"true={truth(res.point):.3f} (target {TARGET}) in {time.monotonic() - t0:.0f} s"
        )
        print(f"  note: {res.note}")


if __name__ == "__main__":
    main()
