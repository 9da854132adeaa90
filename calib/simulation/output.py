"""What a simulation leaves in its run folder: the result (result.json, force.csv) and
the ParaView index of its frames."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from calib import paraview
from calib.config import Case
from calib.decks import Deck
from calib.jsonable import json_default
from calib.parsers import read_log
from calib.runner import Outcome


@dataclass
class SimResult:
    """``measures`` are the lab quantities; ``outcome`` says how the (last) run ended."""

    outcome: Outcome
    measures: dict[str, Any] = field(default_factory=dict)
    run_dir: Path | None = None
    trace: pd.DataFrame | None = None
    bed_reused: bool = False

    @property
    def ok(self) -> bool:
        return self.outcome.ok and "error" not in self.measures


def write_result(result: SimResult, out_dir: Path) -> None:
    payload = {
        "status": result.outcome.status.value,
        "message": result.outcome.message,
        "measures": result.measures,
        "outcome": result.outcome.to_json(),
        "bed_reused": result.bed_reused,
    }
    (out_dir / "result.json").write_text(json.dumps(payload, indent=1, default=json_default))
    if result.trace is not None:
        result.trace.to_csv(out_dir / "force.csv", index=False, float_format="%.6g")


def write_paraview(out_dir: Path, deck: Deck, case: Case) -> dict[str, str]:
    """Index the run's ParaView frames, with its moving mesh at each (run.vtk_every_s).
    Returns {} or ``{"paraview_error": why}``: the pictures failing (a full disk, an
    unreadable frame) leaves the simulation a result, never a run to do again."""
    try:
        _write_paraview(out_dir, deck, case)
    except Exception as exc:
        return {"paraview_error": f"{type(exc).__name__}: {exc}"}
    return {}


def _write_paraview(out_dir: Path, deck: Deck, case: Case) -> None:
    if case["run"]["vtk_every_s"] <= 0:
        return
    log = read_log(Path(out_dir) / "stdout.txt")
    first = int(log.runs[0].data["Step"].iloc[0]) if log.runs and len(log.runs[0].data) else 0
    meta = deck.meta
    if case.test == "angle_of_repose":
        v, t0, t1 = case["cylinder"]["lift_speed_m_s"], meta["lift_start_s"], meta["lift_end_s"]
        paraview.write_series(
            out_dir,
            meta["dt_s"],
            first,
            Path(out_dir) / "meshes" / "cylinder.stl",
            lambda t: (0.0, 0.0, v * min(max(t - t0, 0.0), t1 - t0)),
            "cylinder",
        )
        return
    t, x0, z0, ts = case["tool"], meta["tool_x0_m"], meta["tool_z_m"], meta["pass_start_s"]
    travel = t["travel_m"] / t["speed_m_s"]
    paraview.write_series(
        out_dir,
        meta["dt_s"],
        first,
        Path(out_dir) / "meshes" / "tool.stl",
        lambda time: (x0 + t["speed_m_s"] * min(max(time - ts, 0.0), travel), 0.0, z0),
        "tool",
    )
