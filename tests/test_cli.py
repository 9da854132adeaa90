"""The command line: a thin layer, clear errors, exit code 2 for bad input."""

from __future__ import annotations

from typer.testing import CliRunner

from calib.cli import app

runner = CliRunner()


def test_render_writes_decks_and_meshes(tmp_path):
    res = runner.invoke(app, ["render", "smoke/sandbin", "--out", str(tmp_path), "--set", "depth=0.06"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "bed" / "in.fill").is_file() and (tmp_path / "pass" / "meshes" / "tool.stl").is_file()
    assert "bed.restart" in (tmp_path / "pass" / "in.pass").read_text()


def test_missing_case_file(tmp_path):
    res = runner.invoke(app, ["render", str(tmp_path / "nosuch.yaml"), "--out", str(tmp_path)])
    assert res.exit_code == 2 and "nosuch.yaml" in res.output and "not found" in res.output


def test_bad_override_names_the_parameter(tmp_path):
    res = runner.invoke(app, ["render", "smoke/aor", "--out", str(tmp_path), "--set", "mu_rr=0.3"])
    assert res.exit_code == 2 and "mu_rr" in res.output and "did you mean" in res.output


def test_missing_stl_fails_before_liggghts(tmp_path):
    stl = tmp_path / "tool.stl"
    res = runner.invoke(
        app,
        [
            "simulate",
            "smoke/sandbin",
            "--out",
            str(tmp_path / "run"),
            "--set",
            "tool.kind=stl",
            "--set",
            f"tool.file={stl}",
        ],
    )
    assert res.exit_code == 2 and "tool.stl" in res.output
    assert not (tmp_path / "run" / "beds").exists()  # nothing ran


def test_bad_doe_is_refused_before_anything_runs(tmp_path):
    doe = tmp_path / "doe.yaml"
    doe.write_text("case: smoke/aor\nbudgett: 3\n")
    res = runner.invoke(app, ["run", str(doe), "--out", str(tmp_path / "c")])
    assert res.exit_code == 2 and "doe.yaml:2" in res.output and "budgett" in res.output
    assert not (tmp_path / "c").exists()


def test_version_and_short_help():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.startswith("calib ")
    res = runner.invoke(app, ["simulate", "-h"])
    assert res.exit_code == 0 and "Example: calib simulate" in res.output


def test_render_says_what_the_run_will_cost(tmp_path):
    res = runner.invoke(app, ["render", "smoke/sandbin", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "tool pass: dt" in res.output and "min on one core" in res.output and "bed height" in res.output


def test_shipped_names_work_in_python_too():
    import calib

    assert calib.load_case("smoke/aor").test == "angle_of_repose"
    assert calib.load_doe("smoke/doe_aor").name == "smoke-aor-mu_r"
    assert calib.load_doe("kure2021/doe", case="kure2021/smoke").case["name"] == "kure2021-smoke"


def test_read_campaign_flat_table(tmp_path):
    import calib
    from calib.store import Store

    s = Store(tmp_path / "campaign.sqlite")
    s.claim("k", trial=0, phase="design", condition="c", replicate=1, params={"mu_r": 0.1}, run_dir="r")
    s.finish("k", "completed", {"angle_deg": 25.0}, "", 1.0, 1.0)
    t = calib.read_campaign(tmp_path)
    assert list(t["param:mu_r"]) == [0.1] and list(t["angle_deg"]) == [25.0]


def test_every_command_has_quiet_and_verbose():
    from typer.testing import CliRunner

    from calib.cli import app

    runner = CliRunner()
    for cmd in ("render", "simulate", "contact", "run", "report", "paper", "diagnose"):
        out = runner.invoke(app, [cmd, "--help"], env={"COLUMNS": "200"}).output
        assert "--quiet" in out and "--verbose" in out, cmd


def test_a_published_store_finds_its_doe_in_this_checkout(tmp_path):
    # a store names the doe of the checkout (or deleted worktree) it ran in
    from calib.resources import cases_dir, find_stored_doe

    here = tmp_path / "checkout"
    (here / "cases" / "kure2021").mkdir(parents=True)
    (here / "cases" / "kure2021" / "doe.yaml").write_text("name: x\n")
    gone = "/tmp/flowGone/cases/kure2021/doe.yaml"
    assert find_stored_doe(gone, here) == here / "cases" / "kure2021" / "doe.yaml"
    assert find_stored_doe(gone, tmp_path) == cases_dir() / "kure2021" / "doe.yaml"  # the shipped one
    assert find_stored_doe("/tmp/flowGone/mine/doe.yaml", here) is None
    assert find_stored_doe("", here) is None
    store = tmp_path / "pub"
    store.mkdir()
    from calib.store import Store

    Store(store / "campaign.sqlite").set_meta("doe", {"name": "x", "source": "/gone/my/doe.yaml"})
    res = CliRunner().invoke(app, ["report", str(store)])
    assert res.exit_code == 2 and "give it with --doe" in res.output and "Traceback" not in res.output


def test_the_stored_resume_command_drops_this_sessions_deadline_and_keeps_its_folder(tmp_path, monkeypatch):
    from calib.cli.campaigns import _resume_command

    monkeypatch.chdir(tmp_path)
    argv = ["run", "doe.yaml", "--out", "out/x", "--until", "14:55", "--params-from", "a b", "--walltime=2h"]
    assert _resume_command(argv) == f"cd {tmp_path} && calib run doe.yaml --out out/x --params-from 'a b'"


def test_a_bug_writes_its_traceback_to_a_fresh_log_of_its_own(tmp_path, monkeypatch, capsys):
    import pytest

    import calib.cli as cli

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(cli, "app", broken)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # TMPDIR is read afresh
    logs = []
    for _ in range(2):  # two crashes in the same second keep both logs
        with pytest.raises(SystemExit) as e:
            cli.main(["render", "x"])
        assert e.value.code == 1
        err = capsys.readouterr().err
        assert "Traceback" not in err and "ZeroDivisionError: a bug" in err
        logs.append(next(w for w in err.split() if w.startswith(str(tmp_path))).rstrip(";"))
    assert len(set(logs)) == 2 and all("ZeroDivisionError" in open(p).read() for p in logs)


def test_more_jobs_than_cores_are_said_and_priced_at_what_the_cores_hold(monkeypatch):
    import os

    from calib.runner import local_concurrency

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert local_concurrency(2, 1) == (2, None)
    fits, note = local_concurrency(16, 1)
    assert fits == 2 and "16 LIGGGHTS processes on this machine's 2 cores" in note
    fits, note = local_concurrency(2, 2)  # 4 ranks on 2 cores: one run at a time
    assert fits == 1 and "--jobs 1" in note


def test_calib_stop_now_stops_the_running_simulation_and_leaves_the_store_stopped(tmp_path):
    # a stand-in LIGGGHTS that tells its version and then runs 'for hours': stopped at
    # once, not at its end, and the campaign exits with the store saying so
    import os
    import stat
    import subprocess
    import sys
    import time

    from tests_support import tiny_doe

    from calib.store import CampaignState, Store

    exe = tmp_path / "fake_liggghts"
    exe.write_text(
        f"#!{sys.executable}\nimport sys, time\n"
        "print('LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, a stand-in)', flush=True)\n"
        "if '-in' in sys.argv:\n    print('Step Time Atoms', flush=True)\n    time.sleep(300)\n"
    )
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    out = tmp_path / "campaign"
    env = {**os.environ, "CALIB_LIGGGHTS": str(exe)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "calib", "run", str(tiny_doe(tmp_path)), "--out", str(out), "--jobs", "1"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        t0 = time.monotonic()

        def started() -> bool:
            return any("Step" in p.read_text() for p in out.glob("runs/*/stdout.txt"))

        while not started() and time.monotonic() - t0 < 120 and proc.poll() is None:
            time.sleep(0.2)
        assert started(), (
            proc.communicate(timeout=60)[0] if proc.poll() is not None else "no simulation started"
        )
        res = CliRunner().invoke(app, ["stop", str(out), "--now"])
        assert res.exit_code == 0 and f"(pid {proc.pid})" in res.output, res.output
        said, _ = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, said
    assert "interrupted: its running simulations were stopped" in said, said
    st = Store(out / "campaign.sqlite", readonly=True)
    assert st.state() is CampaignState.STOPPED and st.get_meta("stopped_by") == "interrupt"
    assert "no calib run is working" in CliRunner().invoke(app, ["stop", str(out), "--now"]).output
    assert "stopped by an interrupt" in CliRunner().invoke(app, ["status", str(out)]).output


def test_calib_stop_now_on_a_campaign_run_by_another_host_writes_the_stop_and_says_where(tmp_path):
    # the lock names a process on another machine (a shared folder): no pid here to signal
    import fcntl

    from calib.campaign.lock import LOCK_FILE
    from calib.executors import stop_requested
    from calib.store import CampaignState, Store

    out = tmp_path / "campaign"
    out.mkdir()
    Store(out / "campaign.sqlite").set_state(CampaignState.RUNNING)
    with open(out / LOCK_FILE, "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        fh.write("pid 4242 on node-17\n")
        fh.flush()
        res = CliRunner().invoke(app, ["stop", str(out), "--now"])
    assert res.exit_code == 0, res.output
    assert "runs on node-17, not here" in res.output and "stop requested" in res.output
    assert stop_requested(out)


def test_report_leaves_a_committed_store_as_it_is(tmp_path):
    # a mirror under results/ is committed: report only reads it (no WAL switch, no -wal file)
    import hashlib

    from calib.resources import cases_dir
    from calib.store import Store, copy_store

    live = tmp_path / "live.sqlite"
    doe = {"name": "smoke-aor-mu_r", "source": str(cases_dir() / "smoke" / "doe_aor.yaml")}
    Store(live).set_meta("doe", doe)
    store = tmp_path / "pub"
    copy_store(live, store / "campaign.sqlite")  # as a mirror or calib publish writes it
    db = store / "campaign.sqlite"
    before = hashlib.sha1(db.read_bytes()).hexdigest()
    res = CliRunner().invoke(app, ["report", str(store), "-v"])
    assert res.exit_code == 0, res.output
    assert hashlib.sha1(db.read_bytes()).hexdigest() == before
    assert sorted(p.name for p in store.iterdir() if p.name.startswith("campaign")) == ["campaign.sqlite"]


def test_a_mirror_that_is_a_dangling_link_is_refused_before_any_run(tmp_path):
    import pytest

    from calib.cli.app import _check_mirror
    from calib.errors import CalibError

    link = tmp_path / "m"
    link.symlink_to(tmp_path / "gone" / "x")
    with pytest.raises(CalibError, match="is a link to .*which does not exist"):
        _check_mirror(link, False)
    _check_mirror(tmp_path / "new" / "mirror", False)  # a folder still to make is fine
    assert not (tmp_path / "new").exists()  # and the check leaves nothing behind
