"""calib status: a campaign's state read from a store filled by hand."""

from __future__ import annotations

import json
import os
import socket

import pytest
from typer.testing import CliRunner

from calib.cli import app
from calib.status import campaign_status, format_status
from calib.store import Store


def _claim(st: Store, key: str, cond: str = "test11", rep: int = 1, params: dict | None = None) -> None:
    st.claim(
        key,
        trial=0,
        phase="design",
        condition=cond,
        replicate=rep,
        params=params or {},
        run_dir=f"runs/{key}",
    )


def _campaign(tmp_path, *, live: bool):
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("doe", {"name": "demo", "source": "doe.yaml"})
    _claim(st, "done")
    st.finish("done", "completed", {"draught_N": 1.0}, "", 600.0, 590.0)
    _claim(st, "bad", rep=2)
    st.finish("bad", "failed", {}, "particles lost\nat step 100", 60.0, 59.0, failure="particles_lost")
    _claim(st, "now", rep=3, params={"e": 0.3, "Y": 6.25e6})
    # a pid that is this process (alive) or one past the largest possible (gone)
    st.start("now", f"{socket.gethostname()}:{os.getpid() if live else 2**22 + 1}")
    (tmp_path / "runs" / "now").mkdir(parents=True)
    progress = {"stage": "pass", "step": 30, "total": 60, "t": 1000.0, "stage_t": 880.0, "stage_step": 0}
    (tmp_path / "runs" / "now" / "progress.json").write_text(json.dumps(progress))
    _claim(st, "later", rep=4)
    return st


def test_a_live_campaign_shows_its_running_job_and_what_is_left(tmp_path):
    _campaign(tmp_path, live=True)
    s = campaign_status(tmp_path)
    assert s.counts == {"completed": 1, "failed": 1, "running": 1, "pending": 1}
    assert s.waiting == 1 and s.mean_run_min == 10.0 and s.wall_min == 11.0
    text = format_status(s)
    assert text.startswith(f"campaign demo ({tmp_path}): running")
    assert "1 completed, 1 failed, 1 running, 1 to run on resume" in text
    assert (
        "the 1 to run: about 10 min of one core (each run at its phase's mean; the runs asked for so far"
        in text
    )
    # 30 steps in 120 s: the 30 left take 2 min
    assert (
        "running: test11 s3 (design) at e 0.3, Y 6.25e+06: pass 50 %, about 2 min left in it, 0 min in"
        in text
    )
    assert "failed: test11 s2 (design): particles_lost: particles lost" in text
    assert "to go on" not in text


def test_a_killed_campaign_counts_its_orphaned_run_as_left_and_says_how_to_go_on(tmp_path):
    _campaign(tmp_path, live=False)
    text = format_status(campaign_status(tmp_path))
    assert ": not finished" in text
    assert "0 running, 2 to run on resume" in text
    assert "left unfinished: test11 s3 (design) at e 0.3, Y 6.25e+06: pass 50 %" in text
    assert "(its process is gone: a resumed campaign runs it again if its replay asks for it)" in text
    assert f"to go on: calib run <its doe.yaml> --out {tmp_path}" in text


def test_a_killed_pass_with_a_checkpoint_is_said_to_go_on_from_it(tmp_path):
    _campaign(tmp_path, live=False)
    run = tmp_path / "runs" / "now"
    (run / "checkpoint").mkdir()
    (run / "checkpoint" / "pass.1024.restart").write_bytes(b"x")
    (run / "checkpoint" / "attempt.json").write_text('{"deck_steps": 60, "started_s": 0}')
    rows = "\n".join(f"{s} 0.1 3000" for s in (1000, 1024, 1030))
    (run / "stdout.txt").write_text(f"Memory usage per processor = 1 Mbytes\nStep Time Atoms\n{rows}\n")
    text = format_status(campaign_status(tmp_path))  # 24 of the deck's 60 steps: 40 %
    assert "a resumed campaign goes on from its checkpoint at 40 % if its replay asks for it" in text


def test_a_finished_campaign_names_its_declaration(tmp_path):
    st = _campaign(tmp_path, live=False)
    st.set_meta("state", "finished")
    st.set_meta("declared", {"point": {"mu_s": 0.62886, "mu_r": 0.099}, "runs_used": 30})
    text = format_status(campaign_status(tmp_path))
    assert ": finished" in text and "2 claimed and never run" in text
    assert "declared: mu_s 0.6289, mu_r 0.099 after 30 runs" in text
    assert "running:" not in text and "to go on" not in text


def test_the_cli_reads_several_folders_and_names_a_missing_store(tmp_path):
    _campaign(tmp_path / "a", live=True)
    res = CliRunner().invoke(app, ["status", str(tmp_path / "a")])
    assert res.exit_code == 0 and "campaign demo" in res.output
    res = CliRunner().invoke(app, ["status", str(tmp_path / "nothing")])
    assert res.exit_code == 2
    assert "no campaign store here" in res.output and "Traceback" not in res.output
    # a bad folder among good ones: the good ones are still shown
    res = CliRunner().invoke(app, ["status", str(tmp_path / "nothing"), str(tmp_path / "a")])
    assert res.exit_code == 2 and "no campaign store here" in res.output and "campaign demo" in res.output


def test_params_from_takes_a_best_yaml_or_a_campaign_folder(tmp_path):
    from calib.best import calibrated_parameters as _params_from
    from calib.errors import CalibError

    st = Store(tmp_path / "aor" / "campaign.sqlite")
    with pytest.raises(CalibError, match="has not concluded"):
        _params_from(tmp_path / "aor")
    st.set_meta("best_point", {"mu_s": 0.629, "mu_r": 0.099})
    with pytest.warns(UserWarning, match="not declared within its campaign's budget: an estimate"):
        assert _params_from(tmp_path / "aor") == {"mu_s": 0.629, "mu_r": 0.099}  # a store alone
    (tmp_path / "aor" / "best.yaml").write_text("parameters: {mu_s: 0.7, mu_r: 0.14}\n")
    assert _params_from(tmp_path / "aor") == {"mu_s": 0.7, "mu_r": 0.14}  # its best.yaml first
    assert _params_from(tmp_path / "aor" / "best.yaml") == {"mu_s": 0.7, "mu_r": 0.14}
    with pytest.raises(CalibError, match="no such best.yaml"):
        _params_from(tmp_path / "elsewhere")
    # a point no test on fresh seeds backs is handed on with a warning that says so
    best = tmp_path / "aor" / "best.yaml"
    best.write_text("declared: true\nverified: false\nparameters: {mu_s: 0.7}\n")
    with pytest.warns(UserWarning, match="a candidate, not verified on fresh seeds"):
        _params_from(best)
    best.write_text("declared: false\nout_of_reach: target x is out of reach\nparameters: {mu_s: 0.7}\n")
    with pytest.warns(UserWarning, match=r"not declared \(target x is out of reach\)"):
        _params_from(best)
    import warnings

    best.write_text("declared: true\nverified: true\nparameters: {mu_s: 0.7}\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _params_from(best) == {"mu_s": 0.7}


def test_the_latest_runs_are_shown_against_their_targets(tmp_path):
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("targets", [{"measure": "draught_N", "condition": "test11", "mean": 5500.0, "sd": 330.0}])
    for i, f in enumerate((5000.0, 5100.0, 5200.0, 5300.0)):
        key = f"r{i}"
        st.claim(
            key, trial=i, phase="design", condition="test11", replicate=1, params={"Y": 1e6 + i}, run_dir=key
        )
        st.start(key, "elsewhere:1")
        st.finish(key, "completed", {"draught_N": f, "furrow_area_mm2": 110615.0}, "", 660.0, 650.0)
    s = campaign_status(tmp_path)
    assert [r.values[0][1] for r in s.latest] == [5100.0, 5200.0, 5300.0]  # the last three
    text = format_status(s)
    # a target's measure only; the furrow is not a target here
    assert "done: test11 s1 (design) at Y 1e+06 (11 min): draught_N 5300 (target 5500 ± 330)" in text
    assert "furrow" not in text


def test_a_store_without_targets_shows_the_headline_measures(tmp_path):
    _campaign(tmp_path, live=True)
    assert "done: test11 s1 (design) (10 min): draught_N 1" in format_status(campaign_status(tmp_path))


def test_calib_stop_asks_a_running_campaign_to_start_no_more_runs(tmp_path):
    _campaign(tmp_path, live=True)
    r = CliRunner().invoke(app, ["stop", str(tmp_path)])
    assert r.exit_code == 0 and "starts no more simulations" in r.output
    assert (tmp_path / "STOP").is_file()
    assert "stop requested" in format_status(campaign_status(tmp_path))
    r = CliRunner().invoke(app, ["stop", str(tmp_path / "nowhere")])
    assert r.exit_code == 2 and "campaign.sqlite: no campaign store here" in r.output


def test_a_superseded_claim_is_neither_left_nor_running(tmp_path):
    """A replay that ran trial 5 elsewhere supersedes the row an earlier invocation
    claimed for it: status counts it apart, not as a run left to do."""
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("doe", {"name": "demo", "source": "doe.yaml"})
    for key, params in (("old", {"e": 0.11}), ("new", {"e": 0.14})):
        st.claim(key, trial=5, phase="search", condition="test11", replicate=1, params=params, run_dir="r")
    st.start("old", f"{socket.gethostname()}:{2**22 + 1}")  # its process is gone
    assert st.supersede(5, "search", {"new"}) == 1
    st.finish("new", "completed", {"draught_N": 1.0}, "", 60.0, 59.0)
    s = campaign_status(tmp_path)
    assert s.waiting == 0 and not s.running
    assert "1 superseded (claimed by an earlier invocation, never needed: not left to run)" in format_status(
        s
    )
    # asked again, a superseded row is claimed like any unfinished one
    assert st.claim("old", trial=7, phase="search", condition="test11", replicate=1, params={}, run_dir="r")


def test_a_run_on_a_condition_no_stored_target_is_on_shows_its_headline_measures(tmp_path):
    # a validation run in a store that lists the fitting targets only (before 2026-12-22)
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("targets", [{"measure": "draught_N", "condition": "wing0", "mean": 57.3, "sd": 2.9}])
    st.claim("v", trial=-1, phase="validate", condition="wing3", replicate=1001, params={}, run_dir="v")
    st.start("v", "elsewhere:1")
    st.finish("v", "completed", {"draught_N": 57.5}, "", 1200.0, 1190.0)
    text = format_status(campaign_status(tmp_path))
    assert "done: wing3 s1001 (validate) (20 min): draught_N 57.5" in text


def test_to_go_on_repeats_the_last_command_with_its_flags(tmp_path):
    _campaign(tmp_path, live=False)
    cmd = "calib run doe_sandbin.yaml --out out/x --params-from results/aor --until 18:00"
    Store(tmp_path / "campaign.sqlite").set_meta("command", cmd)
    assert f"to go on: {cmd} (its last command" in format_status(campaign_status(tmp_path))


def test_rows_left_that_a_deck_twin_answers_are_not_priced(tmp_path):
    # katinas2025's O2 takes O1's run on each seed: its pending rows cost no core time
    st = _campaign(tmp_path, live=True)
    st.set_meta("deck_twins", {"O2": "test11"})
    _claim(st, "twin", cond="O2", rep=4)
    s = campaign_status(tmp_path)
    assert s.counts["pending"] == 2 and s.shared == 1 and s.waiting == 1
    text = format_status(s)
    assert "1 to run on resume (and 1 that take an earlier condition's run: the same decks)" in text
    assert "the 1 to run: about 10 min of one core" in text


def test_runs_left_on_seeds_without_a_bed_are_priced_with_one(tmp_path):
    # a bin test: the verification's fresh seeds each pour a bed before their pass
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("doe", {"name": "bin", "source": "doe.yaml"})
    _claim(st, "done")
    st.finish("done", "completed", {"draught_N": 1.0, "bed_id": "b1"}, "", 1200.0, 1190.0)
    for key, rep in (("same", 1), ("fresh", 501), ("fresh2", 502)):
        _claim(st, key, rep=rep)
    (tmp_path / "beds" / "b1").mkdir(parents=True)
    # poured twice (the first restart lost with a machine): one more bed costs the last pour
    record = {"bed_id": "b1", "outcome": {"wall_s": 600.0}, "earlier_pours_wall_s": [900.0]}
    (tmp_path / "beds" / "b1" / "bed.json").write_text(json.dumps(record))
    s = campaign_status(tmp_path)
    assert (s.waiting, s.new_bed_seeds, s.mean_bed_min) == (3, 2, 10.0)
    text = format_status(s)
    assert "the 3 to run: about 80 min of one core with 2 bed(s) to pour first (10 min each" in text


def test_a_pile_campaign_has_no_beds_to_price(tmp_path):
    _campaign(tmp_path, live=True)
    s = campaign_status(tmp_path)
    assert s.new_bed_seeds == 0 and "bed(s)" not in format_status(s)


def test_calib_stop_on_a_campaign_nothing_runs_says_so_and_writes_no_stop(tmp_path):
    _campaign(tmp_path, live=False)  # its running row's process is gone
    r = CliRunner().invoke(app, ["stop", str(tmp_path)])
    assert r.exit_code == 0 and "there is nothing to stop" in r.output
    assert not (tmp_path / "STOP").exists()


def test_params_from_a_campaign_of_other_particles_is_said(tmp_path):
    from calib.best import handed_on_mismatch

    here = {"particles": {"radius_m": 0.008, "density_kg_m3": 2650}, "contact": {"law": "rocky"}}
    finer = {**here, "particles": {"radius_m": 0.006, "density_kg_m3": 2650}}
    st = Store(tmp_path / "aor" / "campaign.sqlite")
    assert handed_on_mismatch(tmp_path / "aor", [here]) is None  # the store keeps no case: unknown
    st.set_meta("case", {**here, "particles": {"radius_m": 0.004, "density_kg_m3": 2650}})
    why = handed_on_mismatch(tmp_path / "aor" / "best.yaml", [here, finer])
    assert "particles.radius_m 0.004 there, 0.006 and 0.008 here" in why and "need not hold" in why
    st.set_meta("case", here)  # an angle of repose handed to a bin of the same spheres: the flow
    assert handed_on_mismatch(tmp_path / "aor", [here]) is None
    # a condition of its own spheres (katinas2025's sphere test) is said too
    assert "0.006 here" in handed_on_mismatch(tmp_path / "aor", [here, finer])


def test_the_time_left_prices_each_run_at_its_phases_completed_runs(tmp_path):
    """Validation passes at new conditions run longer than the search's: a run left is
    priced at its phase's mean, not at the mean of every run."""
    st = Store(tmp_path / "campaign.sqlite")
    st.set_meta("doe", {"name": "demo", "source": "doe.yaml"})
    for key, phase, wall_s in (("s1", "search", 900.0), ("s2", "search", 900.0), ("v1", "validate", 3600.0)):
        st.claim(key, trial=0, phase=phase, condition="test1", replicate=1, params={}, run_dir=f"runs/{key}")
        st.finish(key, "completed", {"draught_N": 1.0}, "", wall_s, wall_s)
    st.claim("v2", trial=0, phase="validate", condition="test2", replicate=1, params={}, run_dir="runs/v2")
    st.claim("x1", trial=0, phase="verify", condition="test1", replicate=2, params={}, run_dir="runs/x1")
    s = campaign_status(tmp_path)
    # v2 at the validation's 60 min, x1 (no verification yet) at the mean of all three, 30 min
    assert s.mean_run_min == 30.0 and s.ahead_min == 90.0
    assert "the 2 to run: about 90 min of one core" in format_status(s)
