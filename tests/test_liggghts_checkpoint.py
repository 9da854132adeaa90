"""A tool pass killed after a checkpoint goes on from it in real LIGGGHTS: the trace
keeps one clock with no row twice or missing, the tool goes on from where it stood, and
the draught agrees with the uninterrupted pass's within its noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from calib import checkpoint
from calib.checkpoint import CheckpointSettings
from calib.config import load_case
from calib.parsers import read_fix_print
from calib.resources import cases_dir
from calib.simulation import simulate

pytestmark = pytest.mark.liggghts

# a checkpoint every 3 s of estimate, on the smoke pass of under a minute
OFTEN = CheckpointSettings(every_min=0.05, min_pass_min=0.0)


class _Killed(Exception):
    """Stands in for a kill: raised from the progress callback, it makes the runner stop
    LIGGGHTS's process group mid-pass, as a batch job's end would."""


def test_a_pass_killed_after_a_checkpoint_goes_on_from_it_with_the_same_clock_and_draught(tmp_path):
    case = load_case(cases_dir() / "smoke" / "sandbin.yaml")
    beds = tmp_path / "beds"
    whole = simulate(case, tmp_path / "whole", beds_dir=beds, checkpoints=OFTEN)
    assert whole.outcome.ok, whole.outcome.message
    assert not checkpoint.checkpoints(tmp_path / "whole")  # a finished pass leaves none

    run = tmp_path / "killed"

    def kill_past_half(stage, step, total):
        if stage == "pass" and step > 0.6 * total and checkpoint.checkpoints(run):
            raise _Killed

    with pytest.raises(_Killed):
        simulate(case, run, beds_dir=beds, progress=kill_past_half, checkpoints=OFTEN)
    assert checkpoint.plan_resume(run) is not None
    resumed = simulate(case, run, beds_dir=beds, checkpoints=OFTEN)
    assert resumed.outcome.ok, resumed.outcome.message
    assert any("resumed from the checkpoint" in w for w in resumed.outcome.warnings)
    assert (run / "in.resume").is_file() and not checkpoint.checkpoints(run)
    assert not list(run.glob("restart_forced_liggghts_*"))  # written as it was killed; cleared

    a, b = whole.trace, resumed.trace
    assert len(a) == len(b) and np.allclose(a["t_s"], b["t_s"])  # one clock, no row twice or missing
    # the tool goes on from where it stood: its reference x follows the same line
    for folder in (tmp_path / "whole", run):
        raw = read_fix_print(folder / "post" / "force.txt")
        assert np.allclose(raw["xref_m"].diff().dropna(), raw["xref_m"].diff().dropna().iloc[-1], atol=1e-9)
    # up to the checkpoint the serial runs are the same bits; after it the same physics
    ck_t = float(np.asarray(b["t_s"])[len(b) // 3])
    early = a["t_s"] <= ck_t
    assert np.array_equal(a.loc[early, "Fx_N"].to_numpy(), b.loc[early, "Fx_N"].to_numpy())
    se = math.hypot(whole.measures["draught_se_N"], resumed.measures["draught_se_N"])
    assert abs(resumed.measures["draught_N"] - whole.measures["draught_N"]) < 3 * se + 0.05 * abs(
        whole.measures["draught_N"]
    )
    assert resumed.outcome.wall_s > 0 and resumed.measures["samples"] == whole.measures["samples"]
