"""Helpers shared by the real-LIGGGHTS tests."""

from __future__ import annotations

from pathlib import Path

from calib.resources import cases_dir

TINY_DOE = """\
name: tiny
case: {case}
set:
  particles.count: 500
  cylinder.settle_s: 0.12
  cylinder.lift_height_m: 0.07
  cylinder.rest_s: 0.15
parameters:
  mu_r: {{bounds: [0.05, 0.5], start: 0.1, step: 0.1}}
targets:
  - {{measure: angle_deg, mean: 24.0, sd: 1.0, n: 5}}
design: {{kind: lhs, runs: 2, seed: 3}}
optimiser: {{kind: surrogate, replicates: 1, verify_replicates: 2, seed: 0}}
budget: {budget}
jobs: {jobs}
"""


def tiny_doe(folder: Path, budget: int = 4, jobs: int = 1) -> Path:
    """A doe.yaml of tiny angle-of-repose piles (about 5 s a run)."""
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / "doe.yaml"
    p.write_text(
        TINY_DOE.format(case=(cases_dir() / "smoke" / "aor.yaml").resolve(), budget=budget, jobs=jobs)
    )
    return p
