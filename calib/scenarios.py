"""Recordings with a concealed effect, made by real LIGGGHTS, to prove a diagnosis.

A scenario takes a baseline doe (the model the diagnosis starts from), switches effects
on in a *truth* copy of its case (or applies measurement-chain effects to the truth's
traces), runs the truth at every condition on its own beds (seeds the diagnosis never
uses) and writes only a recordings CSV. Nothing of the truth reaches the diagnosis: it
sees the CSV and the baseline doe.

Like a real lab, the truth may prepare its bed its own way (``prep``: e.g. another
fill friction) and records an approach stretch before the tool touches the bed, with
sensor noise throughout. Tool tests give force traces; a pile gives a per-run table
(``run, seed, angle_deg``), one row per pour.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from calib.diagnosis.chain import apply as apply_chain
from calib.diagnosis.chain import with_approach
from calib.doe import Doe
from calib.simulation import simulate

# effect -> what the truth changes: case overrides ("set") and/or chain parameters
SCENARIOS: dict[str, dict[str, Any]] = {
    "none": {},
    "tool_friction": {"set": {"sand_tool.friction": 0.8}},
    "cohesion": {"set": {"cohesion": 2.0e4}},
    "rolling_resistance": {"set": {"rolling_resistance": 0.45}},
    "sliding_friction": {"set": {"sand_sand.friction": 0.95}},
    "wall_friction": {"set": {"sand_wall.friction": 0.85}},
    "floor_friction": {"set": {"sand_floor.friction": 0.9}},  # the side walls as the model's
    "bulk_density": {"set": {"bin.bed_density_kg_m3": 3500.0}},  # a more compacted bed
    "bed_preparation": {"set": {"bin.fill_friction": 0.3}},  # poured denser than the model's bed
    "particle_size_distribution": {"set": {"psd_spread": 0.3}},
    "stiffness": {"set": {"material.youngs_modulus_Pa": 6.0e6}},
    "restitution": {"set": {"restitution": 0.8}},
    "sensor_lag": {"chain": {"tau_s": 0.25}},
    "sensor_offset": {"chain": {"offset_Fx_N": 12.0}},
    "sensor_gain": {"chain": {"gain": 1.3}},
    # two effects at once: the diagnosis should name both. (Tool friction on the box
    # tine's vertical faces moves the draught less than the seeds do, so tool_friction
    # alone is "none" here, and so is its share in tool_friction+sensor_offset.)
    "tool_friction+sensor_offset": {"set": {"sand_tool.friction": 0.8}, "chain": {"offset_Fx_N": 12.0}},
    "bulk_density+sensor_offset": {"set": {"bin.bed_density_kg_m3": 3500.0}, "chain": {"offset_Fx_N": 12.0}},
    # two effects each named right alone: the pair should be the named set
    "rolling_resistance+sensor_offset": {"set": {"rolling_resistance": 0.45}, "chain": {"offset_Fx_N": 12.0}},
    "sensor_lag+sensor_offset": {"chain": {"tau_s": 0.25, "offset_Fx_N": 12.0}},
    # outside the catalogue: a load cell whose zero drifts along the pass (N per m of
    # travel). No entry models a drift, so the right answer is "unexplained".
    "sensor_drift": {"drift_N_per_m": 150.0},
}

# the pile's scenarios: the same entries where they have meaning
PILE_SCENARIOS: dict[str, dict[str, Any]] = {
    "none": {},
    "rolling_resistance": {"set": {"rolling_resistance": 0.45}},
    # lower, not higher, than the model's 0.7: above about 0.6 the pile's angle saturates
    # in friction (0.95 and 0.85 left no detectable mismatch on 2 pours, p 0.89 and 0.94),
    # while 0.4 moved the angle by -2.2 deg and the fill by +35 kg/m3 (the signature runs)
    "sliding_friction": {"set": {"sand_sand.friction": 0.35}},
    "cohesion": {"set": {"cohesion": 2.0e4}},
    # a smooth base plate (the model's is 0.7; 0.4 left no mark on the signature runs)
    "wall_friction": {"set": {"sand_wall.friction": 0.15}},
    "particle_size_distribution": {"set": {"psd_spread": 0.3}},
    # heavier grains (a mineral of another density): the weighed fill shows it directly
    "particle_density": {"set": {"particles.density_kg_m3": 3200.0}},
    # the bin's stiffness and restitution scenarios, where the pile may not show them
    "stiffness": {"set": {"material.youngs_modulus_Pa": 6.0e6}},
    "restitution": {"set": {"restitution": 0.8}},
}

TRUTH_SEEDS = (7001, 7002)  # beds the diagnosis (seeds 1, 2, ...) never sees
APPROACH_M = 0.05  # travel recorded before the tool touches the bed


def make_recordings(
    doe: Doe,
    scenario: str,
    out: Path,
    noise_N: float = 1.5,
    seed: int = 0,
    beds: tuple[int, ...] = TRUTH_SEEDS,
    prep: dict[str, Any] | None = None,
    jobs: int = 1,
) -> Path:
    """Run the truth of ``scenario`` at every condition of ``doe`` on ``beds``; write
    ``out/recordings.csv`` and return its path. ``prep`` are the lab's own case
    differences (bed preparation), applied to the truth only."""
    return make_recording_set(doe, [scenario], {scenario: Path(out)}, noise_N, seed, beds, prep, jobs)[
        scenario
    ]


def make_recording_set(
    doe: Doe,
    scenarios: list[str],
    outs: dict[str, Path],
    noise_N: float = 1.5,
    seed: int = 0,
    beds: tuple[int, ...] = TRUTH_SEEDS,
    prep: dict[str, Any] | None = None,
    jobs: int = 1,
) -> dict[str, Path]:
    """:func:`make_recordings` for several scenarios at once, each written to
    ``outs[scenario]/recordings.csv``. Scenarios whose truth decks are the same (the
    measurement-chain ones, the drift and the null differ only after the simulation)
    share one set of truth runs, simulated once in the first one's folder."""
    spec_of = PILE_SCENARIOS if doe.case.test == "angle_of_repose" else SCENARIOS
    groups: dict[str, tuple[dict[str, Any], list[str]]] = {}
    for name in scenarios:
        truth_set = {**(prep or {}), **spec_of[name].get("set", {})}
        groups.setdefault(repr(sorted(truth_set.items())), (truth_set, []))[1].append(name)
    paths = {}
    for truth_set, members in groups.values():
        results = _truth_runs(doe, truth_set, Path(outs[members[0]]), beds, jobs)
        for name in members:
            paths[name] = _write_recordings(doe, spec_of[name], results, Path(outs[name]), noise_N, seed)
    return paths


def _truth_runs(
    doe: Doe, truth_set: dict[str, Any], out: Path, beds: tuple[int, ...], jobs: int
) -> list[tuple[str, int, Any]]:
    """The truth simulated at every condition on every bed: (condition, bed, SimResult)."""

    def one(item: tuple[str, int]) -> tuple[str, int, Any]:
        cond, bed = item
        truth = doe.case_for(cond, truth_set, bed)
        res = simulate(truth, out / "truth" / f"{cond}_{bed}", beds_dir=out / "truth" / "beds")
        if not res.ok:
            raise RuntimeError(f"truth run {cond} bed {bed} failed: {res.outcome.message}")
        return cond, bed, res

    with ThreadPoolExecutor(max_workers=jobs) as ex:
        return list(ex.map(one, [(c, b) for c in doe.conditions for b in beds]))


def _write_recordings(
    doe: Doe, spec: dict[str, Any], results: list[tuple[str, int, Any]], out: Path, noise_N: float, seed: int
) -> Path:
    """A lab's file from the truth runs: a per-pour table for a pile; for a tool pass the
    force traces with an approach stretch, the scenario's measurement chain, its drift
    and sensor noise (``noise_N``, from ``seed``)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "recordings.csv"
    if doe.case.test == "angle_of_repose":
        # a lab's per-pour sheet: the angle, the pile's height and base radius, and the
        # weighed fill's bulk density where the deck weighs it
        cols = ("angle_deg", "pile_height_m", "base_radius_m", "fill_bulk_density_kg_m3")
        rows = [
            {"condition": c, "run": i + 1, "seed": b, **{m: r.measures[m] for m in cols if m in r.measures}}
            for i, (c, b, r) in enumerate(results)
        ]
        pd.DataFrame(rows).to_csv(path, index=False, float_format="%.6g")
        return path
    rng = np.random.default_rng(seed)
    frames = []
    for cond, bed, res in results:
        speed = doe.case_for(cond, {}, bed)["tool"]["speed_m_s"]
        dx = float(np.median(np.diff(res.trace.x_m)))
        tr = with_approach(res.trace.copy(), -APPROACH_M, speed, int(APPROACH_M / dx))
        tr = apply_chain(tr, spec.get("chain", {}))
        if "drift_N_per_m" in spec:
            tr["Fx_N"] = tr["Fx_N"] + spec["drift_N_per_m"] * (tr.x_m - tr.x_m.min())
        for col in ("Fx_N", "Fz_N"):
            tr[col] = tr[col] + rng.normal(0.0, noise_N, len(tr))
        frames.append(tr.assign(condition=cond, bed=bed)[["condition", "bed", "t_s", "x_m", "Fx_N", "Fz_N"]])
    pd.concat(frames).to_csv(path, index=False, float_format="%.6g")
    return path
