"""A killed tool pass goes on from its checkpoint: the deck edits and the choice of
checkpoint (fast; the real resume is in test_liggghts_checkpoint.py)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from calib import checkpoint
from calib.checkpoint import CheckpointSettings, Resume
from calib.config import load_case
from calib.decks import pass_deck
from calib.resources import cases_dir


def _deck(name: str = "sandbin"):
    return pass_deck(load_case(cases_dir() / "smoke" / f"{name}.yaml"), Path("bed.restart"), 0.15)


def _commands(text: str) -> list[str]:
    return [
        " ".join(ln.split()) for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")
    ]


def test_a_long_pass_checkpoints_every_few_minutes_of_its_estimate_on_a_sampled_step():
    d = _deck()
    assert checkpoint.every_steps(d, CheckpointSettings()) is None  # the smoke pass: under 10 min
    every = checkpoint.every_steps(d, CheckpointSettings(every_min=0.1, min_pass_min=0.0))
    assert every is not None and every % d.meta["print_every"] == 0
    assert every == pytest.approx(0.1 * 60 * 3e6 / d.meta["particles"], rel=0.1)


@pytest.mark.parametrize("name", ["sandbin", "plough"])
def test_the_restart_line_goes_just_before_the_pass_run_and_nothing_else_moves(name):
    d = _deck(name)
    c = checkpoint.with_checkpoints(d, 2080)
    before, after = _commands(d.text), _commands(c.text)
    i = after.index("restart 2080 checkpoint/pass.*.restart")
    assert after[:i] + after[i + 1 :] == before
    assert after[i - 1].startswith("fix pr all print") and re.fullmatch(r"run\s+\d+", after[i + 1])


def test_the_resumed_deck_reads_the_checkpoint_skips_the_settle_and_runs_up_to_the_same_last_step():
    d = checkpoint.with_checkpoints(_deck(), 2080)
    text = d.text
    settle, n_pass = (int(m) for m in re.findall(r"^run\s+(\d+)\s*$", text, re.M)[:2])
    r = checkpoint.resumed_deck(d, Resume(Path("/x/run/checkpoint/pass.9400.restart"), 9400, 1200, 30.0))
    cmds = _commands(r.text)
    assert "read_restart checkpoint/pass.9400.restart" in cmds and "read_restart bed.restart" not in cmds
    assert f"run {1200 + settle + n_pass} upto" in cmds
    runs = [c for c in cmds if c.startswith("run ")]
    assert runs == [f"run {1200 + settle + n_pass} upto", "run 0"]  # no re-settle; the final snapshot
    t0 = (9400 - 1200) * d.meta["dt_s"]
    assert f"variable t equal time+{t0!r}" in cmds
    pr = next(c for c in cmds if c.startswith("fix pr all print"))
    assert " append post/force.txt " in pr and pr.endswith("title none") and " file " not in pr
    assert not any("CALIB_NATOMS ${natoms}" in c for c in cmds)
    assert "restart 2080 checkpoint/pass.*.restart" in cmds  # it checkpoints again
    assert cmds[-1] == 'print "CALIB_END ok"'
    assert r.meta["steps"] == 1200 + settle + n_pass - 9400 and r.needs == {}


def _thermo(steps: list[int], end: bool = False) -> str:
    rows = "\n".join(f"{s} {s * 1e-4:.4f} 3000 0.1" for s in steps)
    tail = "Loop time of 1.0 on 1 procs\nCALIB_END ok\n" if end else ""
    return f"Memory usage per processor = 10 Mbytes\nStep Time Atoms KinEng\n{rows}\n{tail}"


def test_the_resume_takes_the_newest_checkpoint_that_the_killed_run_went_past(tmp_path):
    ck = tmp_path / "checkpoint"
    ck.mkdir()
    for s in (3000, 5000, 7000):
        (ck / f"pass.{s}.restart").write_bytes(b"x")
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 3000, 5000, 6500]))
    (ck / checkpoint.STARTED).write_text("0\n")
    r = checkpoint.plan_resume(tmp_path)
    assert r is not None and (r.step, r.first_step) == (5000, 1000)  # 7000: maybe cut short
    assert r.restart == ck / "pass.5000.restart" and r.earlier_wall_s > 0
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 3000, 5000, 6500], end=True))
    assert checkpoint.plan_resume(tmp_path) is None  # it finished: nothing to resume
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 2000]))
    assert checkpoint.plan_resume(tmp_path) is None  # killed before its first checkpoint


def test_a_second_resume_counts_from_the_beds_step_and_adds_the_earlier_attempts_time(tmp_path):
    ck = tmp_path / "checkpoint"
    ck.mkdir()
    (ck / "pass.9000.restart").write_bytes(b"x")
    (tmp_path / checkpoint.PART1).write_text(_thermo([1000, 5000, 6000]))
    (tmp_path / "stdout.txt").write_text(_thermo([5000, 9000, 9500]))
    (ck / checkpoint.EARLIER).write_text("600\n")
    r = checkpoint.plan_resume(tmp_path)
    assert r is not None and (r.step, r.first_step) == (9000, 1000) and r.earlier_wall_s == 600


def test_the_trace_is_cut_back_to_the_checkpoint_and_a_row_cut_short_is_dropped(tmp_path):
    f = tmp_path / "force.txt"
    f.write_text("# t_s xref_m fx_N fy_N fz_N\n0.1 0 1 2 3\n0.2 0 1 2 3\n0.3 0 1 2 3\n0.4 0 1")
    checkpoint.trim_trace(f, 0.25)
    assert f.read_text() == "# t_s xref_m fx_N fy_N fz_N\n0.1 0 1 2 3\n0.2 0 1 2 3\n"


def test_pruning_keeps_the_two_newest_checkpoints(tmp_path):
    ck = tmp_path / "checkpoint"
    ck.mkdir()
    for s in (100, 2000, 300, 40000):
        (ck / f"pass.{s}.restart").write_bytes(b"x")
    checkpoint.prune(tmp_path)
    assert [s for s, _ in checkpoint.checkpoints(tmp_path)] == [2000, 40000]
