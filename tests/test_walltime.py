"""calib run --walltime: no run starts whose estimate would end after the walltime; the
campaign stops, says why, and resumes (fast tests: the pile model stands in for LIGGGHTS)."""

from __future__ import annotations

import pytest
from tests_support import StopAfter, completed

from calib.errors import CalibError


@pytest.mark.parametrize(
    ("text", "seconds"),
    [("2h45m", 9900), ("165m", 9900), ("2.5h", 9000), ("90s", 90), ("02:45:00", 9900), ("1h", 3600)],
)
def test_a_walltime_reads_as_hours_minutes_or_seconds(text, seconds):
    from calib.cli.app import _walltime_s

    assert _walltime_s(text) == seconds


@pytest.mark.parametrize("text", ["2:45", "", "0m", "soon", "2h-5m", "45"])
def test_an_unclear_walltime_is_refused_with_the_forms_it_takes(text):
    from calib.cli.app import _walltime_s

    with pytest.raises(CalibError, match="--walltime .*2h45m, 165m, 2.5h or 02:45:00"):
        _walltime_s(text)


def test_a_window_counts_the_bed_only_while_it_is_not_made(tmp_path):
    from calib.executors import StartWindow

    w = StartWindow(ends_at=1000.0, run_s=300.0, bed_s=400.0, bed_dir=str(tmp_path))
    assert w.allows(600.0) is False  # 600 + 300 + 400 > 1000
    assert w.allows(300.0) is True
    (tmp_path / "bed.json").write_text("{}")
    assert w.allows(600.0) is False  # a record without its restart: the bed is poured again
    (tmp_path / "bed.restart").write_text("")
    assert w.allows(600.0) is True  # the bed is made: only the run is left
    assert StartWindow(ends_at=1000.0, run_s=300.0).allows(701.0) is False


class _Clock:
    """Stands in for time.time in the campaign and on the worker: each run takes 10 min."""

    def __init__(self):
        self.now = 1.0e9

    def time(self):
        return self.now

    def strftime(self, fmt, t=None):
        import time

        return time.strftime(fmt, t) if t is not None else time.strftime(fmt)

    def localtime(self, t=None):
        import time

        return time.localtime(t)


def test_a_campaign_starts_only_the_runs_that_end_within_its_walltime_and_resumes(tmp_path, monkeypatch):
    import calib.campaign.checks as checks_mod
    import calib.campaign.loop as loop_mod
    import calib.campaign.walltime as walltime_mod
    import calib.executors as executors_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir
    from calib.status import campaign_status, format_status

    clock = _Clock()
    ran = []

    def run(case_data, *rest):  # a run of 10 min of wall time, 2x its estimate
        clock.now += 600.0
        ran.append(case_data["particles"]["seed"])
        return completed(600.0)

    monkeypatch.setattr(checks_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(walltime_mod, "run_estimate_min", lambda *a: 5.0)  # 5 min by the decks
    monkeypatch.setattr(walltime_mod, "time", clock)
    monkeypatch.setattr(loop_mod, "time", clock)
    monkeypatch.setattr(executors_mod, "time", clock)
    monkeypatch.setattr(executors_mod, "execute_run", run)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    # the design's runs are claimed as one batch before any is stored, so each is priced
    # at CostSettings.unmeasured_ratio (2.5) x 5 min: under a 35 min walltime the fourth,
    # reaching its slot at 30 min, would end too late
    camp = Campaign(doe, tmp_path, quiet=True, executor=StopAfter(tmp_path, 10**6), walltime_s=35 * 60)
    with pytest.raises(CampaignStopped, match="reached its walltime .* would have ended after") as e:
        camp.run()
    assert len(ran) == 3 and camp.started == 3
    assert e.value.not_started == doe.design["runs"] - 3
    text = format_status(campaign_status(tmp_path))
    assert "stopped at its walltime (calib run --walltime), not finished" in text
    # resumed without a walltime: the three stored runs are reused, the rest run
    res = Campaign(doe, tmp_path, quiet=True, executor=StopAfter(tmp_path, 10**6)).run()
    assert res.started == res.total - 3 and len(ran) == 3 + res.started
    assert "walltime" not in format_status(campaign_status(tmp_path))


def test_a_run_longer_than_the_whole_walltime_is_named_with_what_to_do(tmp_path, monkeypatch):
    import calib.campaign.checks as checks_mod
    import calib.campaign.walltime as walltime_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir

    monkeypatch.setattr(checks_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(walltime_mod, "run_estimate_min", lambda *a: 60.0)  # 2.5 h with the ratio
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    camp = Campaign(doe, tmp_path, quiet=True, executor=StopAfter(tmp_path, 10**6), walltime_s=3600)
    with pytest.raises(CampaignStopped) as e:
        camp.run()
    assert e.value.by_walltime and camp.started == 0
    assert "would not end within a whole walltime this long (fast_lift seed 1, 2.5 h" in str(e.value)
    assert "give a longer --walltime, or none" in str(e.value)


def test_calib_run_exits_3_when_it_stops_at_its_walltime(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    import calib.campaign as campaign_mod
    from calib.cli import app
    from calib.errors import CampaignStopped

    def stopped(*a, **kw):
        assert 0 < kw["walltime_s"] <= 600
        raise CampaignStopped("campaign x reached its walltime", 2, by_walltime=True)

    monkeypatch.setattr(campaign_mod, "run_campaign", stopped)
    monkeypatch.setattr("calib.report.write_report", lambda doe, folder: tmp_path / "report.html")
    res = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--out", str(tmp_path), "--walltime", "10m"])
    assert res.exit_code == 3, res.output
    assert "reached its walltime" in res.output


def test_a_walltime_counts_from_the_commands_start(tmp_path):
    from calib.campaign.walltime import Walltime
    from calib.doe import load_doe
    from calib.resources import cases_dir

    w = Walltime(600.0, load_doe(cases_dir() / "smoke" / "doe_aor.yaml"), tmp_path, since=1000.0)
    w.start([])
    assert w.ends_at == 1600.0


def test_calib_run_exits_1_when_a_run_left_is_longer_than_the_whole_walltime(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    import calib.campaign as campaign_mod
    from calib.cli import app
    from calib.errors import CampaignStopped

    def stopped(*a, **kw):
        raise CampaignStopped("x would not end within a whole walltime", 1, by_walltime=True, never_fits=True)

    monkeypatch.setattr(campaign_mod, "run_campaign", stopped)
    monkeypatch.setattr("calib.report.write_report", lambda doe, folder: tmp_path / "report.html")
    res = CliRunner().invoke(app, ["run", "smoke/doe_aor", "--out", str(tmp_path), "--walltime", "10m"])
    assert res.exit_code == 1, res.output
    assert "would not end within a whole walltime" in res.output


def test_the_wall_ratio_reads_only_runs_of_the_case_as_it_is_now():
    # a run of an older case (other decks, other steps) would skew what runs are priced at
    from calib.cost import run_estimate_min, wall_ratios
    from calib.doe import load_doe
    from calib.identity import run_key
    from calib.resources import cases_dir
    from calib.store import RunRecord

    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    point = {"mu_r": 0.2}
    key = run_key(doe.case_for("fast_lift", point, 1))
    est_s = run_estimate_min(doe, "fast_lift", point, 1) * 60

    def row(k, params=point):
        return RunRecord(k, 0, "design", "fast_lift", 1, params, "completed", {}, "", 2 * est_s, "r")

    assert wall_ratios(doe, [row(key)]) == pytest.approx([2.0])
    assert wall_ratios(doe, [row("a-key-of-an-older-case"), row(key, {"E": 1e6})]) == []


def test_a_queued_run_is_priced_at_the_ratio_the_batch_has_learnt_by_its_slot(tmp_path):
    # a batch is queued at one ratio (2.5 before any run ended); its first runs may show
    # that runs take less (or more): the later ones are priced by what they showed
    import json

    from calib.executors import StartWindow

    ratio = tmp_path / ".wall_ratio.json"
    w = StartWindow(ends_at=1000.0, run_s=300.0, ratio=2.5, ratio_file=str(ratio))
    assert w.allows(0.0) is True and w.allows(300.0) is False  # 300 + 750 > 1000
    ratio.write_text(json.dumps({"ratio": 1.5, "runs": 1}))
    assert w.allows(300.0) is True  # 300 + 450
    ratio.write_text("half-written")
    assert w.current_ratio() == 2.5


def test_until_gives_one_deadline_for_a_chain_of_campaigns():
    from datetime import datetime

    from calib.cli.app import _until

    now = datetime(2026, 12, 22, 12, 15).timestamp()
    assert _until("14:55", now) - now == pytest.approx(160 * 60)
    assert _until("2026-12-23T09:00", now) - now == pytest.approx((20 * 60 + 45) * 60)
    assert _until("11:00", now) - now == pytest.approx(-75 * 60)  # past: the chain starts nothing
    assert _until(None, now) is None
    late = datetime(2026, 12, 23, 23, 6).timestamp()  # a session that runs past midnight
    assert _until("01:45", late) - late == pytest.approx((2 * 60 + 39) * 60)
    assert _until("22:50", late) - late == pytest.approx(-16 * 60)
    with pytest.raises(CalibError, match="give a clock time"):
        _until("teatime", now)


def test_a_deadline_stops_a_campaign_with_exit_3_and_never_calls_a_run_too_long(tmp_path, monkeypatch):
    # 10 min left of a chain's deadline is not a walltime too short for a 25 min run
    import calib.campaign.checks as checks_mod
    import calib.campaign.walltime as walltime_mod
    from calib.campaign import Campaign
    from calib.doe import load_doe
    from calib.errors import CampaignStopped
    from calib.resources import cases_dir

    monkeypatch.setattr(checks_mod, "preflight_doe", lambda doe: None)
    monkeypatch.setattr(walltime_mod, "run_estimate_min", lambda *a: 10.0)
    doe = load_doe(cases_dir() / "smoke" / "doe_aor.yaml")
    now = 1.0e9
    camp = Campaign(
        doe,
        tmp_path,
        quiet=True,
        executor=StopAfter(tmp_path, 10**6),
        walltime_from=now,
        walltime_until=now + 600.0,
    )
    assert camp.walltime.deadline and camp.walltime.seconds == 600.0
    with pytest.raises(CampaignStopped) as e:
        camp.run()
    assert e.value.by_walltime and not e.value.never_fits


def test_calib_run_takes_a_walltime_or_a_deadline_not_both(tmp_path):
    from typer.testing import CliRunner

    from calib.cli import app
    from calib.resources import cases_dir

    doe = cases_dir() / "smoke" / "doe_aor.yaml"
    res = CliRunner().invoke(
        app, ["run", str(doe), "--out", str(tmp_path), "--walltime", "1h", "--until", "23:59"]
    )
    assert res.exit_code != 0 and "--walltime and --until both given" in res.output
