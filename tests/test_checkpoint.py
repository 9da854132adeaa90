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


def _attempt(ck: Path, **note) -> None:
    import json

    (ck / checkpoint.ATTEMPT).write_text(json.dumps({"deck_sha256": "abc", "started_s": 0.0, **note}))


def test_the_resume_takes_the_newest_whole_checkpoint(tmp_path):
    ck = tmp_path / "checkpoint"
    ck.mkdir()
    _attempt(ck, deck_steps=9000, started_s=1.0)
    for s in (3000, 5000, 7000):
        (ck / f"pass.{s}.restart").write_bytes(b"x")
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 3000, 5000, 6500]))
    r = checkpoint.plan_resume(tmp_path, "abc")
    # 7000: the newest, and no output past it: maybe cut short by the kill
    assert r is not None and (r.step, r.first_step, r.deck_steps) == (5000, 1000, 9000)
    assert r.restart == ck / "pass.5000.restart" and r.earlier_wall_s > 0
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 8000]))
    assert checkpoint.plan_resume(tmp_path, "abc").step == 7000  # output went past it
    # thermo sparser than the checkpoints: one newer than another was written whole
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 2000]))
    assert checkpoint.plan_resume(tmp_path, "abc").step == 5000
    assert checkpoint.plan_resume(tmp_path, "another deck") is None  # not this deck's
    (tmp_path / "stdout.txt").write_text(_thermo([1000, 3000, 5000, 6500], end=True))
    assert checkpoint.plan_resume(tmp_path, "abc") is None  # it finished: nothing to resume


def test_a_second_resume_counts_from_the_beds_step_and_adds_the_earlier_attempts_time(tmp_path):
    ck = tmp_path / "checkpoint"
    ck.mkdir()
    _attempt(ck, earlier_wall_s=600.0)
    (ck / "pass.9000.restart").write_bytes(b"x")
    (tmp_path / checkpoint.PART1).write_text(_thermo([1000, 5000, 9500]))
    (tmp_path / "stdout.txt").write_text(_thermo([9000, 9400]))
    r = checkpoint.plan_resume(tmp_path)
    assert r is not None and (r.step, r.first_step) == (9000, 1000) and r.earlier_wall_s >= 600
    # a resume killed before its first thermo row: the checkpoint it read is still whole
    (tmp_path / "stdout.txt").write_text("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\n")
    r = checkpoint.plan_resume(tmp_path)
    assert r is not None and (r.step, r.first_step) == (9000, 1000)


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


def _killed_attempt(run: Path, deck) -> None:
    """A run folder as a pass killed at step 9000 leaves it (checkpoints at 4160 and 8320)."""
    ck = run / "checkpoint"
    ck.mkdir(parents=True)
    _attempt(
        ck, deck_sha256=checkpoint.deck_sha256(deck), deck_steps=deck.meta["steps"], earlier_wall_s=100.0
    )
    for s in (4160, 8320):
        (ck / f"pass.{s}.restart").write_bytes(b"x")
    (run / "stdout.txt").write_text(_thermo([1000, 4000, 9000]))
    (run / "post").mkdir()
    (run / "post" / "force.txt").write_text("# t_s xref_m fx_N fy_N fz_N\n0.1 0 1 2 3\n")


@pytest.mark.parametrize(
    ("resumed_as", "runs", "left"),
    [
        ("liggghts_error", ["resume", "pass"], False),  # refused: the pass runs again whole
        ("timeout", ["resume"], True),  # kept for --retry-timeouts
        ("killed", ["resume"], True),  # killed again from outside: the next resume goes on from them
        ("particles_lost", ["resume"], False),  # failed as the whole pass would: no rerun
    ],
)
def test_after_a_resume_the_pass_reruns_only_when_liggghts_refused_it(
    tmp_path, monkeypatch, resumed_as, runs, left
):
    from calib.runner import Outcome, Status

    settings = CheckpointSettings(every_min=0.05, min_pass_min=0.0)
    deck = _deck()
    every = checkpoint.every_steps(deck, settings)
    _killed_attempt(tmp_path, checkpoint.with_checkpoints(deck, every))
    ran = []

    def fake_run_deck(d, run_dir, np, timeout_s, progress):
        ran.append(d.name)
        refused = d.name == "resume" and resumed_as == "liggghts_error"
        error = "ERROR: Cannot open restart file checkpoint/pass.8320.restart\n" if refused else ""
        (run_dir / "stdout.txt").write_text(error + _thermo([8320, 9000]))
        status = Status(resumed_as) if d.name == "resume" else Status.COMPLETED
        return Outcome(status, "boom" if d.name == "resume" else "", returncode=0, wall_s=50.0)

    monkeypatch.setattr(checkpoint, "run_deck", fake_run_deck)
    out = checkpoint.run_pass(deck, tmp_path, 1, "auto", None, settings)
    assert ran == runs
    assert bool(checkpoint.checkpoints(tmp_path)) is left
    if resumed_as == "liggghts_error":
        assert out.ok and out.wall_s == pytest.approx(200.0)  # the killed, the refused and the whole
        assert "failed (ERROR: Cannot open restart file" in out.warnings[-1]
        assert out.warnings[-1].endswith("the pass ran again whole")


def test_a_resumed_pass_reports_its_share_of_the_whole_pass(tmp_path, monkeypatch):
    from calib.runner import Outcome, Status

    settings = CheckpointSettings(every_min=0.05, min_pass_min=0.0)
    deck = _deck()
    _killed_attempt(tmp_path, checkpoint.with_checkpoints(deck, checkpoint.every_steps(deck, settings)))
    left = deck.meta["steps"] - (8320 - 1000)  # the resume runs from the checkpoint at 8320 on

    def fake_run_deck(d, run_dir, np, timeout_s, progress):
        progress(0, left)  # the runner counts this run's own steps
        progress(left, left)
        (run_dir / "stdout.txt").write_text(_thermo([8320, 9000]))
        return Outcome(Status.COMPLETED, "", returncode=0, wall_s=50.0)

    seen = []
    monkeypatch.setattr(checkpoint, "run_deck", fake_run_deck)
    checkpoint.run_pass(deck, tmp_path, 1, "auto", lambda s, n: seen.append((s, n)), settings)
    assert seen == [(7320, deck.meta["steps"]), (deck.meta["steps"], deck.meta["steps"])]


def test_a_liggghts_killed_from_outside_is_not_a_result_and_runs_again_on_resume(tmp_path, monkeypatch):
    import calib.simulation as simulation_mod
    from calib.executors import execute_run
    from calib.runner import Outcome, Status
    from calib.simulation import SimResult

    def killed(*a, **kw):
        return SimResult(Outcome(Status.KILLED, "LIGGGHTS was killed by signal 9", returncode=-9))

    monkeypatch.setattr(simulation_mod, "simulate", killed)
    out = execute_run({}, None, str(tmp_path / "run"), str(tmp_path / "beds"), {}, 1)
    assert (out["status"], out["failure"]) == ("errored", "killed")  # RunState.ERRORED: not FINISHED


def test_a_file_named_like_a_checkpoint_around_a_newline_is_no_checkpoint(tmp_path):
    # its name goes into the resumed deck's read_restart line: the middle line would run
    from calib.checkpoint import FOLDER, checkpoints

    folder = tmp_path / FOLDER
    folder.mkdir()
    (folder / "pass.x\nshell touch PWNED\npass.999.restart").write_bytes(b"")
    (folder / "pass.400.restart").write_bytes(b"")
    assert [step for step, _ in checkpoints(tmp_path)] == [400]
